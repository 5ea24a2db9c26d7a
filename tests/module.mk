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

# 3. The C examples in README.md and libfringe/README.md compile and run.
README_EXAMPLES := $(B)/readme/top $(B)/readme/lib
$(B)/readme/top.c: README.md
$(B)/readme/lib.c: libfringe/README.md
$(B)/readme/%.c:
	@mkdir -p $(@D)
	$(Q)sed -n '/^```c$$/,/^```$$/{/^```/d;p}' $< > $@
$(README_EXAMPLES): %: %.c $(LIB_A)
	$(Q)$(CC) -std=c99 -Wall -Wextra -Werror -Ilibfringe/include $(SAN_FLAGS) -o $@ $< $(LIB_A) -pthread \
		$(if $(CROSS_COMPILE),-static)
check-readme: $(README_EXAMPLES)
	$(Q)for e in $(README_EXAMPLES); do $(EXEC) $$e > $$e.out || { echo "check-readme: $$e.c failed"; exit 1; }; done; \
		echo "check-readme: the C examples of README.md and libfringe/README.md compile and run"

# 4. Every reference points inside the repository (docs/ sections, links,
#    paths); the checker first proves it fails on bad references.
check-references:
	$(Q)/usr/bin/python3 tests/check_references.py --self-test && /usr/bin/python3 tests/check_references.py && \
		echo "check-references: every document, section and path cited is in the repository"

# --- the test target -------------------------------------------------------
E2E_SCRIPTS := $(sort $(wildcard tests/e2e/*.sh))

## test: every Check suite, the mechanical checks and the end-to-end tests (runs deps first)
test:
	$(Q)$(MAKE) --no-print-directory deps
	$(Q)$(MAKE) --no-print-directory test-run

# The fault injector preloaded by tests/e2e/kill_at_every_write.sh.
FAULT_SHIM := $(B)/tests/faults/inject.so
$(FAULT_SHIM): tests/faults/inject.c
	$(call say,CC,$<)
	@mkdir -p $(@D)
	$(Q)$(CC) -std=c11 -O1 -Wall -Wextra -fPIC -shared -o $@ $< -ldl

## faults: the kill-at-every-write test at every injection point with every fault (make test runs a subset)
faults: $(FRINGE_BIN) $(FAULT_SHIM)
	$(Q)FRINGE=$(abspath $(FRINGE_BIN)) BUILD=$(abspath $(B)) FAULTS_FULL=1 bash tests/e2e/kill_at_every_write.sh
.PHONY: faults

test-run: $(TEST_C_BINS) $(TEST_CXX_BINS) check-nomalloc check-headers check-readme check-references check-fuzz-corpus $(if $(CROSS_COMPILE),,$(FRINGE_BIN) $(FAULT_SHIM)) $(if $(CROSS_COMPILE)$(SANITIZE),,python)
	$(Q)fail=0; for t in $(abspath $(TEST_C_BINS) $(TEST_CXX_BINS)); do \
		echo "== $$t"; (cd tests && $(EXEC) $$t) || { echo "FAILED: $$t"; fail=1; }; done; \
	$(if $(CROSS_COMPILE),,for s in $(E2E_SCRIPTS); do echo "== $$s"; \
		FRINGE=$(abspath $(FRINGE_BIN)) BUILD=$(abspath $(B)) SAN_FLAGS="$(SAN_FLAGS)" SANITIZE="$(SANITIZE)" bash $$s || { echo "FAILED: $$s"; fail=1; }; done;) \
	$(if $(CROSS_COMPILE)$(SANITIZE),,echo "== python/tests"; \
		$(MAKE) --no-print-directory test-python || { echo "FAILED: python/tests"; fail=1; };) \
	[ $$fail = 0 ] && echo "test: all passed ($(ARCH))"

.PHONY: test-run check-nomalloc check-headers check-readme check-references

-include $(TEST_C_BINS:=.d) $(TEST_COMMON_C_OBJS:.o=.d) $(TEST_CXX_BINS:=.d) $(TEST_COMMON_CXX_OBJS:.o=.d)

# --- valgrind: the core suites, unforked, leak-checked -------------------------
## valgrind: run the core's Check suites under valgrind (memcheck, leaks are errors)
valgrind: $(TEST_C_BINS)
	$(Q)fail=0; for t in $(abspath $(TEST_C_BINS)); do echo "== valgrind $$t"; \
		(cd tests && CK_FORK=no FRINGE_QUICK=1 valgrind -q --error-exitcode=99 --leak-check=full \
			--errors-for-leak-kinds=definite $$t) || { echo "FAILED: valgrind $$t"; fail=1; }; done; \
	[ $$fail = 0 ] && echo "valgrind: clean"
.PHONY: valgrind

# --- fuzzers (tests/fuzz/fuzz_<name>.c|cpp, corpus in tests/fuzz/corpus/<name>/) ----
# In `make test` each target is linked with replay_main.c and runs its corpus;
# `make fuzz` rebuilds everything with clang + libFuzzer + ASan and fuzzes each
# target for FUZZ_SECONDS.
FUZZ_C_SRCS := $(sort $(wildcard tests/fuzz/fuzz_*.c))
FUZZ_CXX_SRCS := $(if $(CROSS_COMPILE),,$(sort $(wildcard tests/fuzz/fuzz_*.cpp)))
FUZZ_NAMES := $(basename $(notdir $(FUZZ_C_SRCS) $(FUZZ_CXX_SRCS)))
REPLAY_BINS := $(FUZZ_NAMES:%=$(B)/tests/fuzz/replay_%)
FUZZ_ENGINE ?= $(B)/tests/fuzz/replay_main.o

$(B)/tests/fuzz/replay_fuzz_%: $(B)/tests/fuzz/fuzz_%.o $(FUZZ_ENGINE) $(LIB_A)
	$(call say,LD,$@)
	$(Q)$(if $(wildcard tests/fuzz/fuzz_$*.cpp),$(CXX),$(CC)) $(LDFLAGS_SAN) $(FUZZ_LDFLAGS) -o $@ $< \
		$(filter %.o,$(FUZZ_ENGINE)) $(if $(wildcard tests/fuzz/fuzz_$*.cpp),$(HOST_LINK),$(LIB_A)) \
		$(if $(CROSS_COMPILE),-static) -lm

ifeq ($(CROSS_COMPILE),)
$(REPLAY_BINS): $(PLATFORM_AS) $(HOST_A)
endif

check-fuzz-corpus: $(REPLAY_BINS)
	$(Q)for n in $(FUZZ_NAMES); do \
		$(EXEC) $(B)/tests/fuzz/replay_$$n tests/fuzz/corpus/$${n#fuzz_} > /dev/null || \
			{ echo "check-fuzz-corpus: $$n crashed or failed on its corpus"; exit 1; }; done; \
	echo "check-fuzz-corpus: $(words $(FUZZ_NAMES)) fuzz targets replayed their corpora"

FUZZ_SECONDS ?= 60
# FUZZ_ONLY="decode calib" fuzzes only those targets (names without fuzz_);
# FUZZ_ARGS adds libFuzzer options. Memory: 2 GB RSS per target at most, one
# allocation at most 1 GB (an image header announcing more is a finding).
FUZZ_ONLY ?=
FUZZ_ARGS ?=
FUZZ_RUN_NAMES := $(if $(FUZZ_ONLY),$(filter $(FUZZ_ONLY:%=fuzz_%),$(FUZZ_NAMES)),$(FUZZ_NAMES))
FUZZ_UNKNOWN := $(filter-out $(FUZZ_NAMES),$(FUZZ_ONLY:%=fuzz_%))
## fuzz: build the fuzz targets with clang's libFuzzer + ASan and fuzz each for FUZZ_SECONDS (default 60; FUZZ_ONLY=names)
fuzz:
	$(if $(FUZZ_UNKNOWN),$(error FUZZ_ONLY: no target $(FUZZ_UNKNOWN:fuzz_%=%); the targets are $(FUZZ_NAMES:fuzz_%=%)))
	$(Q)platform/deps.sh fuzz $(PLATFORM) test
	$(Q)$(MAKE) --no-print-directory CC=clang CXX=clang++ BUILDDIR=build/fuzz \
		EXTRA_CFLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all" \
		FUZZ_ENGINE= FUZZ_LDFLAGS="-fsanitize=fuzzer,address,undefined" $(if $(filter 0,$(FUZZ_SECONDS)),fuzz-bins,fuzz-run)

# FUZZ_SECONDS=0 only builds the targets (then several `make fuzz FUZZ_ONLY=x`
# can run side by side on the same build folder).
fuzz-bins: $(FUZZ_RUN_NAMES:%=$(B)/tests/fuzz/replay_%)

fuzz-run: $(FUZZ_RUN_NAMES:%=$(B)/tests/fuzz/replay_%)
	$(Q)for n in $(FUZZ_RUN_NAMES); do d=$(B)/corpus/$${n#fuzz_}; mkdir -p $$d; \
		echo "== fuzzing $$n for $(FUZZ_SECONDS) s"; \
		OPENCV_LOG_LEVEL=SILENT $(B)/tests/fuzz/replay_$$n -max_total_time=$(FUZZ_SECONDS) -print_final_stats=1 \
			-rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=20 $(FUZZ_ARGS) \
			-artifact_prefix=$(B)/$$n- $$d tests/fuzz/corpus/$${n#fuzz_} 2>&1 | \
			grep -E 'stat::number_of_executed_units|ERROR|SUMMARY|crash-|timeout-|oom-|leak-|invariant|terminate|what\(\)' ; \
		[ $${PIPESTATUS[0]} = 0 ] || { echo "fuzz: $$n found a failure (artifacts in $(B)/)"; exit 1; }; \
	done
.PHONY: check-fuzz-corpus fuzz fuzz-run fuzz-bins

# --- benchmark (native only) ------------------------------------------------
BENCH_BIN := $(B)/tests/bench/bench_decode
A64_LIB_DIR := $(B)-aarch64-size
# OpenCV (cvtColor, the outside reference) is linked into the benchmark only.
# The end-to-end run (e2e.cpp) links the host library.
BENCH_OBJS := $(B)/tests/bench/opencv_hsv.o $(B)/tests/bench/e2e.o $(B)/tests/common/synth_calib.o
$(BENCH_BIN): $(B)/tests/bench/bench_decode.o $(BENCH_OBJS) $(TEST_COMMON_C_OBJS) $(HOST_A) $(LIB_A)
	$(call say,LD,$@)
	$(Q)$(CXX) $(LDFLAGS_SAN) -o $@ $< $(BENCH_OBJS) $(TEST_COMMON_C_OBJS) $(HOST_LINK) -lm

## bench: decode benchmark at 1024x768 .. 4056x3040 per SIMD path, against memcpy and OpenCV's HSV (native only; BENCH_ARGS=--json)
bench: $(BENCH_BIN)
	$(Q)text=-1; if [ -z "$(CROSS_COMPILE)" ] && command -v aarch64-linux-gnu-gcc >/dev/null; then \
		$(MAKE) --no-print-directory -s BUILDDIR=$(A64_LIB_DIR) CROSS_COMPILE=aarch64-linux-gnu- \
			$(A64_LIB_DIR)/libfringe.a >/dev/null && \
		text=$$(aarch64-linux-gnu-size -t $(A64_LIB_DIR)/libfringe.a | awk 'END {print $$1}'); fi; \
	$(BENCH_BIN) --text-aarch64 $$text $(BENCH_ARGS)

CALIB_LOAD_BIN := $(B)/tests/bench/bench_calib_load
$(CALIB_LOAD_BIN): $(B)/tests/bench/bench_calib_load.o $(PLATFORM_AS) $(HOST_A) $(LIB_A)
	$(call say,LD,$@)
	$(Q)$(CXX) $(LDFLAGS_SAN) -o $@ $< $(HOST_LINK)

## bench-calib: calibration file size and load time, YAML and compact, 1280x960 and 4056x3040, s map codings, exact and cell rays (minutes; SIZES, RUNS, OUT)
bench-calib: $(FRINGE_BIN) $(CALIB_LOAD_BIN)
	$(Q)FRINGE=$(abspath $(FRINGE_BIN)) LOADER=$(abspath $(CALIB_LOAD_BIN)) \
		OUT=$(if $(filter command line environment,$(origin OUT)),$(OUT),out/bench-calib) \
		$(if $(SIZES),SIZES="$(SIZES)") $(if $(RUNS),RUNS=$(RUNS)) bash tests/bench/calib_files.sh
.PHONY: bench-calib

# Coverage, mean-abs, gross, wrong-order rate and worst pixel per scene and over the random set.
## bench-accuracy: accuracy on the harder sim head, thesis scenes + N=50 random ones, JOBS=2 at once, set-up and frames reused from OUT (QUICK=1: 3; SEED, OUT)
bench-accuracy: $(FRINGE_BIN)
	$(Q)FRINGE=$(FRINGE_BIN) N=$(or $(N),50) SEED=$(or $(SEED),1) QUICK=$(or $(QUICK),0) JOBS=$(or $(JOBS),2) \
		OUT=$(or $(OUT),out/bench-accuracy) bash tests/bench/accuracy.sh
.PHONY: bench-accuracy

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

-include $(EMUHEAD_CHECKS_OBJ:.o=.d)

## emulated-head: the real device backends in a qemu guest on emulated camera, GPIO, USB projector, display
emulated-head:
	$(Q)platform/deps.sh emulated-head $(PLATFORM)
	$(Q)$(MAKE) --no-print-directory $(EMUHEAD_EMU) $(EMUHEAD_CHECKS) $(FRINGE_BIN)
	$(Q)tests/emulated-head/prepare.sh $(EMUHEAD)/guest
	$(Q)tests/emulated-head/run.sh $(EMUHEAD)/guest $(EMUHEAD)/run $(EMUHEAD_CHECKS) $(EMUHEAD_EMU) $(FRINGE_BIN)

# Keep the fuzz targets' objects (make would delete them as intermediates and
# relink every target on the next run).
.SECONDARY: $(FUZZ_NAMES:%=$(B)/tests/fuzz/%.o) $(B)/tests/fuzz/replay_main.o
# header dependencies of the fuzz targets and the benchmark (without them a
# changed header left their objects stale)
-include $(FUZZ_NAMES:%=$(B)/tests/fuzz/%.d) $(B)/tests/fuzz/replay_main.d $(B)/tests/bench/bench_decode.d \
	$(B)/tests/bench/opencv_hsv.d $(B)/tests/bench/e2e.d $(B)/tests/bench/bench_calib_load.d
