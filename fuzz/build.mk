# Fuzzing: libFuzzer targets built with clang, code under test compiled again with
# clang (ASan + UBSan + coverage) into $(BUILD)/fuzz/ from the modules' source lists.
#   make fuzz [FUZZ_SECONDS=60] [FUZZ_TARGETS="frames urdf"]   run each target, report corpus growth
#   make fuzz-build                                            only build $(BUILD)/fuzz/bin/fuzz_*
# Seeds: fuzz/corpus/<target>/ (fuzz/make_seeds.py); the growing corpus: $(BUILD)/fuzz/corpus/<target>/;
# crashes: $(BUILD)/fuzz/artifacts/<target>/ (see fuzz/README.md).
FUZZ_OUT     := $(BUILD)/fuzz
FUZZ_CC      := clang-14
FUZZ_CXX     := clang++-14
FUZZ_SECONDS ?= 60
FUZZ_TARGETS ?= frames candump config urdf command eval
FUZZ_SAN     := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
# Code under test: warnings shown, not fatal (clang's set differs from gcc's, which gates it);
# the harnesses are ours and build with -Werror.
FUZZ_COMMON   = -g -O1 $(FUZZ_SAN) -fsanitize=fuzzer-no-link -MMD -MP \
                $(addprefix -I,$(INCLUDE_DIRS) fuzz) -DFUZZ_SOURCE_DIR='"$(CURDIR)"'
FUZZ_CFLAGS   = -std=c11 -Wall -Wextra $(FUZZ_COMMON)
FUZZ_CXXFLAGS = -std=c++17 -Wall -Wextra $(FUZZ_COMMON) $(shell pkg-config --cflags eigen3 2>/dev/null)
FUZZ_LDFLAGS := -fsanitize=fuzzer $(FUZZ_SAN)

# What each target compiles, from the owning modules' lists (firmware/build.mk FW_SRCS,
# host/build.mk DEXMON_MODEL_SRCS; the daemon's two files by name: its list is defined later).
FUZZ_SRCS_frames  := $(filter firmware/protocol/%,$(FW_SRCS)) host/src/state/bus_monitor.cpp \
                     host/src/adapter/dexmon_adapter.cpp
FUZZ_SRCS_candump := host/src/can/candump_line.cpp host/src/can/log_reader.cpp host/src/can/candump_log.cpp \
                     host/src/can/log_input.cpp host/src/can/log_guess.cpp \
                     host/src/can/clock_guard.cpp
FUZZ_SRCS_config  := $(DEXMON_CONFIG_SRCS) $(DEXMON_SCHEMA_SRCS) $(DEXMON_ALARM_SRCS) host/src/model/model_config.cpp
FUZZ_SRCS_urdf    := $(DEXMON_MODEL_SRCS) $(DEXMON_CONFIG_SRCS) $(DEXMON_SCHEMA_SRCS) $(DEXMON_ALARM_SRCS)
FUZZ_SRCS_command := $(filter host/src/command/command.cpp,$(DEXMON_COMMAND_SRCS)) $(LCM_GEN)/c/dexmon_alarm_command_t.c
FUZZ_SRCS_eval    := $(FUZZ_SRCS_urdf) host/src/daemon/validity.cpp
FUZZ_LIBS_frames  :=
FUZZ_LIBS_candump := -lz
FUZZ_LIBS_config  := -lyaml-cpp
FUZZ_LIBS_urdf    := $(DEXMON_MODEL_LDLIBS)
FUZZ_LIBS_command := -lcrypto -llcm
FUZZ_LIBS_eval    := $(DEXMON_MODEL_LDLIBS)

FUZZ_ALL_TARGETS := frames candump config urdf command eval
FUZZ_BINS := $(patsubst %,$(FUZZ_OUT)/bin/fuzz_%,$(FUZZ_ALL_TARGETS))
fuzz_obj = $(patsubst %,$(FUZZ_OUT)/obj/%.o,$(1))

# (the LCM headers first: the config's alarm table and the daemon's validity include them)
$(FUZZ_OUT)/obj/%.c.o: %.c $(BUILD)/lcm/.stamp
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -c $< -o $@
$(FUZZ_OUT)/obj/%.cpp.o: %.cpp $(BUILD)/lcm/.stamp
	@mkdir -p $(@D)
	$(FUZZ_CXX) $(FUZZ_CXXFLAGS) -c $< -o $@
$(FUZZ_OUT)/obj/fuzz/%.cpp.o: fuzz/%.cpp $(BUILD)/lcm/.stamp
	@mkdir -p $(@D)
	$(FUZZ_CXX) $(FUZZ_CXXFLAGS) -Werror -c $< -o $@

define FUZZ_TARGET_RULE
$(FUZZ_OUT)/bin/fuzz_$(1): $(call fuzz_obj,fuzz/fuzz_$(1).cpp $(FUZZ_SRCS_$(1)))
	@mkdir -p $$(@D)
	$(FUZZ_CXX) $(FUZZ_LDFLAGS) -o $$@ $$^ $(FUZZ_LIBS_$(1))
endef
$(foreach t,$(FUZZ_ALL_TARGETS),$(eval $(call FUZZ_TARGET_RULE,$(t))))

.PHONY: fuzz fuzz-build
fuzz-build: $(FUZZ_BINS)
fuzz: $(patsubst %,$(FUZZ_OUT)/bin/fuzz_%,$(FUZZ_TARGETS))
	FUZZ_OUT=$(FUZZ_OUT) fuzz/run.sh $(FUZZ_SECONDS) $(FUZZ_TARGETS)

-include $(shell find $(FUZZ_OUT)/obj -name '*.d' 2>/dev/null)

# Regression tests of the findings (tests/unit/test_fuzz_regressions.cpp, built by tests/build.mk).
TEST_LIBS_test_fuzz_regressions   := $(DEXMON_MODEL_LIBS)
TEST_LDLIBS_test_fuzz_regressions := $(DEXMON_MODEL_LDLIBS)
$(call obj,tests/unit/test_fuzz_regressions.cpp): CPPFLAGS += -DDEXMON_SOURCE_DIR='"$(CURDIR)"'

# SAN=1: every sanitized program make runs shares fuzz/lsan.supp (third-party leaks only, each
# with a reproducer in fuzz/findings/), e.g. urdfdom's leak when a test loads a cyclic URDF.
ifeq ($(SAN),1)
export LSAN_OPTIONS := suppressions=$(CURDIR)/fuzz/lsan.supp:print_suppressions=0$(if $(LSAN_OPTIONS),:$(LSAN_OPTIONS))
endif
