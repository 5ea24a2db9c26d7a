# libfringe: top-level GNU Makefile.
#
#   make            build everything for the host (library, host, platforms, the fringe command)
#   make help       list the targets
#
# Variables: V=1 (echo commands), DEBUG=1 (-O0 -g3), SANITIZE=address,undefined,
# CROSS_COMPILE=aarch64-linux-gnu- (library and its tests for another
# architecture, run under qemu-user), BUILDDIR, PREFIX, DESTDIR, LIBDIR,
# INCLUDEDIR, EXTRA_CFLAGS (CI passes -Werror there), OUT (demo output folder).

.SUFFIXES:
.DELETE_ON_ERROR:
.DEFAULT_GOAL := all
SHELL := /bin/bash

# Every core unless told otherwise (make -jN, or MAKEFLAGS=-jN); sub-makes
# share the top make's jobs.
ifeq ($(MAKELEVEL)$(filter -j% --jobserver%,$(MAKEFLAGS)),0)
MAKEFLAGS += -j$(shell nproc 2>/dev/null || echo 1)
endif

CROSS_COMPILE ?=
# Tools: CROSS_COMPILE prefixes the defaults; CC=clang and friends override them.
ifeq ($(origin CC),default)
CC := $(CROSS_COMPILE)gcc
endif
ifeq ($(origin CXX),default)
CXX := $(CROSS_COMPILE)g++
endif
ifeq ($(origin AR),default)
AR := $(CROSS_COMPILE)ar
endif
NM := $(CROSS_COMPILE)nm
SIZE := $(CROSS_COMPILE)size
PKG_CONFIG ?= pkg-config

ifeq ($(CROSS_COMPILE),)
ARCH := $(shell uname -m)
else
ARCH := $(patsubst %-,%,$(CROSS_COMPILE))
endif
# A cross build needs the cross compiler, which `make deps` installs.
ifneq ($(CROSS_COMPILE),)
ifeq ($(filter deps test clean help,$(MAKECMDGOALS)),)
ifeq ($(shell command -v $(CC) 2>/dev/null),)
$(error $(CC) not found: run `make deps CROSS_COMPILE=$(CROSS_COMPILE)` (as root) to install the cross toolchain and the target's Check)
endif
endif
endif
BUILDDIR ?= build/$(ARCH)$(if $(SANITIZE),-san)$(if $(DEBUG),-debug)
B := $(BUILDDIR)

ifeq ($(V),1)
Q :=
say = @true
else
Q := @
say = @printf '  %-6s %s\n' $(1) $(2)
endif

# Version: one source of truth, the library header.
VERSION_H := libfringe/include/fringe/common.h
ver = $(shell sed -n 's/^\#define FRINGE_VERSION_$(1) \([0-9]*\)/\1/p' $(VERSION_H))
VER_MAJOR := $(call ver,MAJOR)
VER_MINOR := $(call ver,MINOR)
VER_PATCH := $(call ver,PATCH)
VERSION := $(VER_MAJOR).$(VER_MINOR).$(VER_PATCH)

ifeq ($(DEBUG),1)
OPT := -O0 -g3
else
OPT := -O2 -g
endif
SAN_FLAGS := $(if $(SANITIZE),-fsanitize=$(SANITIZE) -fno-omit-frame-pointer -fno-sanitize-recover=all)

WARN_C := -Wall -Wextra -pedantic -Wmissing-prototypes -Wstrict-prototypes -Wshadow -Wcast-qual \
	-Wcast-align -Wundef -Wpointer-arith -Wswitch-enum -Wdouble-promotion -Wfloat-conversion \
	-Wdeclaration-after-statement
WARN_CXX := -Wall -Wextra -Wnon-virtual-dtor -Wshadow -Wundef -Wpointer-arith
DEPFLAGS := -MMD -MP

CFLAGS_LIB := -std=c99 $(OPT) $(WARN_C) -fPIC -fvisibility=hidden -DFRINGE_BUILDING \
	-Ilibfringe/include $(SAN_FLAGS) $(EXTRA_CFLAGS)
CFLAGS_TEST := -std=c99 $(OPT) -Wall -Wextra -Ilibfringe/include -Itests $(SAN_FLAGS) $(EXTRA_CFLAGS)
# -fPIC: the host library also links into the Python module (python/).
CXXFLAGS_HOST := -std=c++17 $(OPT) -fPIC $(WARN_CXX) -Ilibfringe/include -Ihost/src -I. $(SAN_FLAGS) $(EXTRA_CFLAGS)
LDFLAGS_SAN := $(SAN_FLAGS)

# The platform the demo and the default `fringe` board use.
PLATFORM ?= sim

.PHONY: all lib host python test demo bench install uninstall deps clean help tables fuzz emulated-head

include libfringe/module.mk
ifeq ($(CROSS_COMPILE),)
include platform/module.mk
include host/module.mk
include python/module.mk
endif
include tests/module.mk

## all: libfringe (static and shared), the host library, the platforms and the fringe command
all: lib $(if $(CROSS_COMPILE),,host)

## help: list the targets with one line each
help:
	@sed -n 's/^## //p' $(MAKEFILE_LIST) | sort

## deps: install the Debian packages this machine lacks (as root, non-interactive; lists in platform/packages/)
deps:
	$(Q)platform/deps.sh $(if $(CROSS_COMPILE),cross-$(ARCH),$(PLATFORM) test python)

## clean: remove the build folder
clean:
	rm -rf build
