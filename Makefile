# dexmon: one Makefile for firmware (C11), host (C++17), LCM types, tests and demo.
# make | make test | make demo | make bench | make spy | make install | make deb | make firmware-arm | make fuzz
SHELL := /bin/bash
.DEFAULT_GOAL := all
.DELETE_ON_ERROR:
# Build on every core unless the caller chose (-jN); `make test` alone is what CI runs.
ifeq ($(filter -j%,$(MAKEFLAGS)),)
MAKEFLAGS += -j$(shell nproc)
endif

BUILD   ?= build
SAN     ?= 0
PREFIX  ?= /usr/local
LCM_URL ?= udpm://239.255.76.67:7667?ttl=0
export LCM_DEFAULT_URL := $(LCM_URL)

# SAN=1 builds everything with ASan + UBSan into its own tree.
# Link-time optimisation otherwise: every CAN frame runs through the C protocol library, the
# bus monitor and the sample assembler, separate units that LTO inlines across.
ifeq ($(SAN),1)
OUT      := $(BUILD)/san
SANFLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
LTO      ?=
else
OUT      := $(BUILD)/default
SANFLAGS :=
LTO      ?= -flto=auto
endif
VENV    := $(BUILD)/venv
PYTHON  := $(VENV)/bin/python

CC      := gcc
CXX     := g++
WARN    := -Wall -Wextra -Werror
OPT     ?= -O2 -g
CPPFLAGS = -MMD -MP $(addprefix -I,$(INCLUDE_DIRS))
CFLAGS   = -std=c11 $(WARN) $(OPT) $(LTO) $(SANFLAGS)
CXXFLAGS = -std=c++17 $(WARN) $(OPT) $(LTO) $(SANFLAGS) $(shell pkg-config --cflags eigen3 2>/dev/null)
LDFLAGS  = $(SANFLAGS) $(LTO)

# Every module appends: INCLUDE_DIRS, ALL_BINS (make all), UNIT_TESTS (CMocka
# binaries run by make test), TEST_DEPS (built before make test runs anything).
INCLUDE_DIRS :=
ALL_BINS     :=
UNIT_TESTS   :=
TEST_DEPS    :=

# Dependencies (tools/deps.sh: the Debian packages and build/venv) come before everything by
# construction: their stamp is a makefile this one includes, and make remakes an included
# makefile, then re-executes itself, before it builds any goal. So no rule runs while apt or pip
# still installs, and what is read at parse time from installed things (pkg-config, bench's
# PIN_PREFIX) is read again once they are there. Remade when deps.sh or the requirements
# change, when the venv is gone, and on `make deps`; `make clean` and `make format` alone
# install nothing.
DEPS_MK       := $(BUILD)/.deps.mk
NO_DEPS_GOALS := clean format
ifneq ($(if $(MAKECMDGOALS),$(filter-out $(NO_DEPS_GOALS),$(MAKECMDGOALS)),all),)
include $(DEPS_MK)
endif
$(DEPS_MK): tools/deps.sh tests/requirements.txt
	BUILD=$(BUILD) tools/deps.sh
	@mkdir -p $(@D) && echo '# tools/deps.sh succeeded; make includes this file so that it runs first' > $@
# (MAKE_RESTARTS: set once make re-executed itself, when the stamp is new already)
ifeq ($(MAKE_RESTARTS),)
ifneq ($(filter deps,$(MAKECMDGOALS))$(if $(wildcard $(VENV)/bin/python),,no-venv),)
$(DEPS_MK): FORCE
endif
endif
.PHONY: deps
deps: ; @:
FORCE:

# Generic compile rules. Every object depends on the LCM stamp, so new generated types rebuild
# it in the same run: as an order-only prerequisite, a checkout that changed a .lcm file got
# objects built against the old headers and a dexmond whose messages did not decode.
$(OUT)/obj/%.c.o: %.c $(BUILD)/lcm/.stamp
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -c $< -o $@
$(OUT)/obj/%.cpp.o: %.cpp $(BUILD)/lcm/.stamp
	@mkdir -p $(@D)
	$(CXX) $(CPPFLAGS) $(CXXFLAGS) -c $< -o $@

obj = $(patsubst %,$(OUT)/obj/%.o,$(1))

# Base modules first (others use their variables in rules), then every other build.mk up to
# three directories deep (each beside the code it builds), and tests last (it collects UNIT_TESTS).
BASE_MODULES := lcm_types/build.mk firmware/build.mk host/build.mk
MODULES := $(wildcard $(BASE_MODULES)) \
           $(filter-out $(BASE_MODULES) tests/build.mk,$(sort $(wildcard */build.mk */*/build.mk */*/*/build.mk))) \
           tests/build.mk
include $(MODULES)

.PHONY: all test clean format
all: $(ALL_BINS)

# Rewrite the C/C++ sources in .clang-format's style (make test checks it).
format:
	tools/format.sh

test: $(ALL_BINS) $(UNIT_TESTS) $(TEST_DEPS)
	OUT=$(OUT) BUILD=$(BUILD) SAN=$(SAN) $(PYTHON) tests/run_all.py $(UNIT_TESTS)

clean:
	rm -rf $(BUILD)/default $(BUILD)/san

-include $(shell find $(OUT)/obj -name '*.d' 2>/dev/null)
