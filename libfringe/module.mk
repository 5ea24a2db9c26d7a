# libfringe: the C99 core. Builds with a C compiler alone (no pkg-config, no C++).

LIB_SRCS := $(sort $(wildcard libfringe/src/*.c))
LIB_OBJS := $(LIB_SRCS:%.c=$(B)/%.o)
LIB_A := $(B)/libfringe.a
LIB_SO := $(B)/libfringe.so.$(VERSION)
LIB_SONAME := libfringe.so.$(VER_MAJOR)
LIB_HDRS := $(sort $(wildcard libfringe/include/fringe/*.h))
# The per-pixel row kernels are written as plain loops over a line; let GCC
# vectorise them at -O2 too (clang does by default). Not with DEBUG=1.
LIB_VECT := $(if $(filter 1,$(DEBUG)),,$(if $(findstring clang,$(CC)),,-ftree-vectorize -fvect-cost-model=dynamic))

# 32-bit ARM: the NEON kernels get -mfpu=neon (only their file; the library
# picks them at run time where the CPU reports NEON).
ifneq ($(filter arm%,$(ARCH)),)
CFLAGS_LIB += -DFRINGE_ARM_NEON
$(B)/libfringe/src/simd_neon.o: CFLAGS_LIB += -mfpu=neon
endif

## lib: libfringe alone (static libfringe.a and the versioned shared library)
lib: $(LIB_A) $(LIB_SO) $(B)/libfringe.pc

$(B)/libfringe/%.o: libfringe/%.c
	$(call say,CC,$<)
	@mkdir -p $(@D)
	$(Q)$(CC) $(CFLAGS_LIB) $(LIB_VECT) $(DEPFLAGS) -c $< -o $@

$(LIB_A): $(LIB_OBJS)
	$(call say,AR,$@)
	$(Q)rm -f $@ && $(AR) rcs $@ $^

$(LIB_SO): $(LIB_OBJS)
	$(call say,LD,$@)
	$(Q)$(CC) -shared -Wl,-soname,$(LIB_SONAME) $(LDFLAGS_SAN) -o $@ $^
	$(Q)ln -sf $(notdir $@) $(B)/$(LIB_SONAME) && ln -sf $(LIB_SONAME) $(B)/libfringe.so

# Install layout (lz4 / kissfft convention). Nothing is written outside DESTDIR.
PREFIX ?= /usr/local
LIBDIR ?= $(PREFIX)/lib
INCLUDEDIR ?= $(PREFIX)/include
PKGCONFIGDIR ?= $(LIBDIR)/pkgconfig
BINDIR ?= $(PREFIX)/bin
DATADIR ?= $(PREFIX)/share
CMAKEDIR ?= $(LIBDIR)/cmake/libfringe
MANDIR ?= $(DATADIR)/man
BASHCOMPDIR ?= $(DATADIR)/bash-completion/completions
# The CMake package finds the prefix relative to itself (relocatable).
relpath = $(shell realpath -m --relative-to=$(1) $(2))
CMAKE_SUBST := -e 's|@CMAKE_TO_PREFIX@|$(call relpath,$(CMAKEDIR),$(PREFIX))|' \
	-e 's|@PREFIX_TO_LIBDIR@|$(call relpath,$(PREFIX),$(LIBDIR))|' \
	-e 's|@PREFIX_TO_INCLUDEDIR@|$(call relpath,$(PREFIX),$(INCLUDEDIR))|' \
	-e 's|@VERSION@|$(VERSION)|g' -e 's|@VER_MAJOR@|$(VER_MAJOR)|g'

$(B)/libfringe.pc: libfringe/libfringe.pc.in $(VERSION_H)
	@mkdir -p $(@D)
	$(Q)sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@LIBDIR@|$(LIBDIR)|' -e 's|@INCLUDEDIR@|$(INCLUDEDIR)|' \
		-e 's|@VERSION@|$(VERSION)|' $< > $@

## install: install the library, headers (include/fringe/), libfringe.pc, the CMake package, the fringe command, its man page, bash completion and the sim scenes under DESTDIR/PREFIX
install: lib
	install -d $(DESTDIR)$(LIBDIR) $(DESTDIR)$(INCLUDEDIR)/fringe $(DESTDIR)$(PKGCONFIGDIR) $(DESTDIR)$(CMAKEDIR)
	install -m 644 $(LIB_A) $(DESTDIR)$(LIBDIR)/
	install -m 755 $(LIB_SO) $(DESTDIR)$(LIBDIR)/
	ln -sf libfringe.so.$(VERSION) $(DESTDIR)$(LIBDIR)/$(LIB_SONAME)
	ln -sf $(LIB_SONAME) $(DESTDIR)$(LIBDIR)/libfringe.so
	install -m 644 $(LIB_HDRS) $(DESTDIR)$(INCLUDEDIR)/fringe/
	install -m 644 $(B)/libfringe.pc $(DESTDIR)$(PKGCONFIGDIR)/
	sed $(CMAKE_SUBST) libfringe/cmake/libfringe-config.cmake.in > $(DESTDIR)$(CMAKEDIR)/libfringe-config.cmake
	sed $(CMAKE_SUBST) libfringe/cmake/libfringe-config-version.cmake.in > $(DESTDIR)$(CMAKEDIR)/libfringe-config-version.cmake
ifeq ($(CROSS_COMPILE),)
	install -d $(DESTDIR)$(BINDIR) $(DESTDIR)$(MANDIR)/man1 $(DESTDIR)$(BASHCOMPDIR) $(DESTDIR)$(DATADIR)/fringe
	install -m 755 $(FRINGE_BIN) $(DESTDIR)$(BINDIR)/
	install -m 644 $(FRINGE_MAN) $(DESTDIR)$(MANDIR)/man1/fringe.1
	install -m 644 $(FRINGE_BASHCOMP) $(DESTDIR)$(BASHCOMPDIR)/fringe
	rm -rf $(DESTDIR)$(DATADIR)/fringe/scenes && cp -R platform/sim/scenes $(DESTDIR)$(DATADIR)/fringe/scenes
	find $(DESTDIR)$(DATADIR)/fringe/scenes -type d -exec chmod 755 {} + -o -type f -exec chmod 644 {} +
endif

## uninstall: remove what install wrote
uninstall:
	rm -f $(DESTDIR)$(LIBDIR)/libfringe.a $(DESTDIR)$(LIBDIR)/libfringe.so* $(DESTDIR)$(PKGCONFIGDIR)/libfringe.pc
	rm -f $(addprefix $(DESTDIR)$(INCLUDEDIR)/fringe/,$(notdir $(LIB_HDRS))) $(DESTDIR)$(BINDIR)/fringe
	rm -f $(DESTDIR)$(CMAKEDIR)/libfringe-config.cmake $(DESTDIR)$(CMAKEDIR)/libfringe-config-version.cmake
	rm -f $(DESTDIR)$(MANDIR)/man1/fringe.1 $(DESTDIR)$(BASHCOMPDIR)/fringe
	rm -rf $(DESTDIR)$(DATADIR)/fringe/scenes
	-rmdir $(DESTDIR)$(INCLUDEDIR)/fringe $(DESTDIR)$(CMAKEDIR) $(DESTDIR)$(DATADIR)/fringe 2>/dev/null

# Generated tables: the generator is checked in; `make tables` regenerates
# and fails if the checked-in file differs.
TABLES_C := libfringe/src/tables.c
$(B)/gen_tables: libfringe/tools/gen_tables.c
	@mkdir -p $(@D)
	$(Q)$(if $(CROSS_COMPILE),gcc,$(CC)) -std=c99 -O2 -Wall -o $@ $< -lm

## tables: regenerate libfringe's const tables and check them against the checked-in copy
tables: $(B)/gen_tables
	$(Q)$(B)/gen_tables > $(B)/tables.c
	$(Q)diff -u $(TABLES_C) $(B)/tables.c && echo "tables: $(TABLES_C) is up to date"

-include $(LIB_OBJS:.o=.d)
