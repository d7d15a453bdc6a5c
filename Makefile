# dexmon: one Makefile for firmware (C11), host (C++17), LCM types, tests and demo.
# make | make test | make demo | make bench | make spy | make install | make firmware-arm | make fuzz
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
# bus monitor and the sample assembler, separate units; inlined across them a fast replay of
# the 1-hour soak log took ~4 % less time (3.18-3.29 s against 3.34-3.56 s, alternated).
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

# Dependencies: installed once, again only when the list changes or the venv is gone.
DEPS_STAMP := $(BUILD)/.deps.stamp
$(DEPS_STAMP): tools/deps.sh tests/requirements.txt
	BUILD=$(BUILD) tools/deps.sh
	@mkdir -p $(@D) && touch $@
.PHONY: deps
deps:
	BUILD=$(BUILD) tools/deps.sh
	@mkdir -p $(BUILD) && touch $(DEPS_STAMP)
ifeq ($(wildcard $(VENV)/bin/python),)
$(DEPS_STAMP): FORCE
endif
FORCE:

# Generic compile rules; every object waits for the dependencies.
$(OUT)/obj/%.c.o: %.c | $(DEPS_STAMP) $(BUILD)/lcm/.stamp
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -c $< -o $@
$(OUT)/obj/%.cpp.o: %.cpp | $(DEPS_STAMP) $(BUILD)/lcm/.stamp
	@mkdir -p $(@D)
	$(CXX) $(CPPFLAGS) $(CXXFLAGS) -c $< -o $@

obj = $(patsubst %,$(OUT)/obj/%.o,$(1))

# Base modules first (others use their variables in rules), then every other
# */build.mk and */*/build.mk, and tests last (it collects UNIT_TESTS).
BASE_MODULES := lcm_types/build.mk firmware/build.mk host/build.mk
MODULES := $(wildcard $(BASE_MODULES)) \
           $(filter-out $(BASE_MODULES) tests/build.mk,$(sort $(wildcard */build.mk */*/build.mk))) \
           tests/build.mk
include $(MODULES)

.PHONY: all test clean
all: $(ALL_BINS)

test: $(ALL_BINS) $(UNIT_TESTS) $(TEST_DEPS)
	OUT=$(OUT) BUILD=$(BUILD) SAN=$(SAN) $(PYTHON) tests/run_all.py $(UNIT_TESTS)

clean:
	rm -rf $(BUILD)/default $(BUILD)/san

-include $(shell find $(OUT)/obj -name '*.d' 2>/dev/null)
