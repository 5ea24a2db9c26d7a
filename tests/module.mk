# tests: Check suites (tests/check_*.c for the core, tests/check_*.cpp for
# host and platforms), mechanical checks, end-to-end scripts (tests/e2e/*.sh).
# Cross builds (CROSS_COMPILE=...) build and run only the core's suites, static,
# under qemu-user.

TEST_C_SRCS := $(sort $(wildcard tests/check_*.c))
TEST_C_BINS := $(TEST_C_SRCS:tests/%.c=$(B)/tests/%)
TEST_COMMON_C := $(sort $(wildcard tests/common/*.c))
TEST_COMMON_C_OBJS := $(TEST_COMMON_C:%.c=$(B)/%.o)

ifeq ($(CROSS_COMPILE),)
CHECK_LIBS := $(shell $(PKG_CONFIG) --libs check 2>/dev/null)
EXEC :=
TEST_CXX_SRCS := $(sort $(wildcard tests/check_*.cpp))
TEST_CXX_BINS := $(TEST_CXX_SRCS:tests/%.cpp=$(B)/tests/%)
TEST_COMMON_CXX := $(sort $(wildcard tests/common/*.cpp))
TEST_COMMON_CXX_OBJS := $(TEST_COMMON_CXX:%.cpp=$(B)/%.o)
else
CHECK_LIBS := -static -l:libcheck.a -l:libsubunit.a -lm -lpthread -lrt
QEMU_aarch64-linux-gnu := qemu-aarch64 -L /usr/aarch64-linux-gnu
QEMU_arm-linux-gnueabihf := qemu-arm -L /usr/arm-linux-gnueabihf
EXEC := $(QEMU_$(ARCH))
TEST_CXX_BINS :=
endif
# Check's per-test timeouts are generous under emulation and sanitizers.
export CK_TIMEOUT_MULTIPLIER ?= $(if $(CROSS_COMPILE)$(SANITIZE),10,1)

$(B)/tests/%.o: tests/%.c
	$(call say,CC,$<)
	@mkdir -p $(@D)
	$(Q)$(CC) $(CFLAGS_TEST) $(DEPFLAGS) -c $< -o $@

$(B)/tests/%.o: tests/%.cpp
	$(call say,CXX,$<)
	@mkdir -p $(@D)
	$(Q)$(CXX) $(CXXFLAGS_HOST) -Itests $(DEPFLAGS) -c $< -o $@

$(TEST_C_BINS): $(B)/tests/%: $(B)/tests/%.o $(TEST_COMMON_C_OBJS) $(LIB_A)
	$(call say,LD,$@)
	$(Q)$(CC) $(LDFLAGS_SAN) -o $@ $< $(TEST_COMMON_C_OBJS) $(LIB_A) $(CHECK_LIBS) -lm

$(TEST_CXX_BINS): $(B)/tests/%: $(B)/tests/%.o $(TEST_COMMON_CXX_OBJS) $(TEST_COMMON_C_OBJS) $(PLATFORM_AS) $(HOST_A) $(LIB_A)
	$(call say,LD,$@)
	$(Q)$(CXX) $(LDFLAGS_SAN) -o $@ $< $(TEST_COMMON_CXX_OBJS) $(TEST_COMMON_C_OBJS) $(HOST_LINK) $(CHECK_LIBS)

# --- mechanical checks on the core ---------------------------------------
# 1. No allocator, no stdio: fail naming the symbol and the object.
FORBIDDEN_SYMS := malloc calloc realloc free aligned_alloc posix_memalign strdup printf fprintf sprintf \
	snprintf vprintf vfprintf vsnprintf puts fputs putchar fopen fclose fread fwrite fflush perror \
	exit abort getenv
check-nomalloc: $(LIB_OBJS)
	$(Q)bad=0; for o in $(LIB_OBJS); do \
		for s in $$($(NM) -u $$o | awk '{print $$NF}' | sed 's/@.*//'); do \
			for f in $(FORBIDDEN_SYMS); do \
				if [ "$$s" = "$$f" ] || [ "$$s" = "__$${f}_chk" ]; then \
					echo "check-nomalloc: $$o references $$s (libfringe must not allocate or do I/O)"; bad=1; fi; \
			done; done; done; \
	[ $$bad = 0 ] && echo "check-nomalloc: $(words $(LIB_OBJS)) objects, no allocator or stdio symbol"

# 2. Every public header compiles on its own as C99 and as C++17.
check-headers: $(LIB_HDRS)
	$(Q)for h in $(LIB_HDRS); do \
		printf '#include "%s"\n' $${h#libfringe/include/} > $(B)/hdr.c; \
		$(CC) -std=c99 -pedantic -Wall -Wextra -Werror -Ilibfringe/include -fsyntax-only $(B)/hdr.c || exit 1; \
		if [ -z "$(CROSS_COMPILE)" ]; then cp $(B)/hdr.c $(B)/hdr.cpp; \
		$(CXX) -std=c++17 -pedantic -Wall -Wextra -Werror -Ilibfringe/include -fsyntax-only $(B)/hdr.cpp || exit 1; fi; \
	done; echo "check-headers: $(words $(LIB_HDRS)) headers compile alone as C99$(if $(CROSS_COMPILE),, and C++17)"

# 3. The example in libfringe/README.md compiles and runs.
$(B)/readme_example.c: libfringe/README.md
	@mkdir -p $(@D)
	$(Q)sed -n '/^```c$$/,/^```$$/{/^```/d;p}' $< > $@
$(B)/readme_example: $(B)/readme_example.c $(LIB_A)
	$(Q)$(CC) -std=c99 -Wall -Wextra -Werror -Ilibfringe/include -o $@ $< $(LIB_A) $(if $(CROSS_COMPILE),-static)
check-readme: $(B)/readme_example
	$(Q)$(EXEC) $(B)/readme_example > $(B)/readme_example.out && echo "check-readme: the README example compiles and runs"

# --- the test target -------------------------------------------------------
E2E_SCRIPTS := $(sort $(wildcard tests/e2e/*.sh))

## test: every Check suite, the mechanical checks and the end-to-end tests (runs deps first)
test:
	$(Q)$(MAKE) --no-print-directory deps
	$(Q)$(MAKE) --no-print-directory test-run

test-run: $(TEST_C_BINS) $(TEST_CXX_BINS) check-nomalloc check-headers check-readme $(if $(CROSS_COMPILE),,$(FRINGE_BIN))
	$(Q)fail=0; for t in $(TEST_C_BINS) $(TEST_CXX_BINS); do \
		echo "== $$t"; (cd tests && $(EXEC) ../$$t) || { echo "FAILED: $$t"; fail=1; }; done; \
	$(if $(CROSS_COMPILE),,for s in $(E2E_SCRIPTS); do echo "== $$s"; \
		FRINGE=$(abspath $(FRINGE_BIN)) BUILD=$(abspath $(B)) bash $$s || { echo "FAILED: $$s"; fail=1; }; done;) \
	[ $$fail = 0 ] && echo "test: all passed ($(ARCH))"

.PHONY: test-run check-nomalloc check-headers check-readme

-include $(TEST_C_BINS:=.d) $(TEST_COMMON_C_OBJS:.o=.d) $(TEST_CXX_BINS:=.d) $(TEST_COMMON_CXX_OBJS:.o=.d)

# --- valgrind: the core suites, unforked, leak-checked -------------------------
## valgrind: run the core's Check suites under valgrind (memcheck, leaks are errors)
valgrind: $(TEST_C_BINS)
	$(Q)fail=0; for t in $(TEST_C_BINS); do echo "== valgrind $$t"; \
		(cd tests && CK_FORK=no FRINGE_QUICK=1 valgrind -q --error-exitcode=99 --leak-check=full \
			--errors-for-leak-kinds=definite ../$$t) || { echo "FAILED: valgrind $$t"; fail=1; }; done; \
	[ $$fail = 0 ] && echo "valgrind: clean"
.PHONY: valgrind

# --- the emulated scanner head (tests/emulated-head) -------------------------
# The real device backends against kernel-emulated devices (vimc, gpio-sim,
# a DLPC350 HID gadget on dummy_hcd, vkms) in a qemu guest that runs on this
# machine's own root. The guest is prepared once into $(B)/emulated-head/guest.
EMUHEAD := $(B)/emulated-head
EMUHEAD_EMU := $(EMUHEAD)/dlpc350_emu
EMUHEAD_CHECKS := $(EMUHEAD)/hw_checks
EMUHEAD_CHECKS_OBJ := $(B)/tests/emulated-head/hw_checks.o

$(EMUHEAD_EMU): tests/emulated-head/dlpc350_emu.c
	$(call say,CC,$<)
	@mkdir -p $(@D)
	$(Q)$(CC) -std=gnu99 $(OPT) -Wall -Wextra -Wshadow -Wmissing-prototypes -Wstrict-prototypes $(EXTRA_CFLAGS) -o $@ $<

$(EMUHEAD_CHECKS): $(EMUHEAD_CHECKS_OBJ) $(PLATFORM_AS) $(HOST_A) $(LIB_A)
	$(call say,LD,$@)
	@mkdir -p $(@D)
	$(Q)$(CXX) $(LDFLAGS_SAN) -o $@ $< $(HOST_LINK)

# The session check decodes with the real libfringe when its core is in the tree.
EMUHEAD_CORE ?= $(if $(LIB_SRCS),1)
$(EMUHEAD_CHECKS_OBJ): CXXFLAGS_HOST += $(if $(EMUHEAD_CORE),-DEMUHEAD_CORE)

-include $(EMUHEAD_CHECKS_OBJ:.o=.d)

## emulated-head: the real device backends in a qemu guest on emulated camera, GPIO, USB projector, display
emulated-head:
	$(Q)platform/deps.sh emulated-head $(PLATFORM)
	$(Q)$(MAKE) --no-print-directory $(EMUHEAD_EMU) $(EMUHEAD_CHECKS) $(if $(FRINGE_SRCS),$(FRINGE_BIN))
	$(Q)$(if $(FRINGE_SRCS),,echo "emulated-head: no fringe command in the tree: 'fringe devices' is not run")
	$(Q)tests/emulated-head/prepare.sh $(EMUHEAD)/guest
	$(Q)tests/emulated-head/run.sh $(EMUHEAD)/guest $(EMUHEAD)/run $(EMUHEAD_CHECKS) $(EMUHEAD_EMU) \
		$(if $(FRINGE_SRCS),$(FRINGE_BIN))
