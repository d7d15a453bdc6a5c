# host model library (config, URDF model, oil, dexterity evaluator) and the `dexmon` CLI.
# Users link $(DEXMON_MODEL_LIB) with $(DEXMON_MODEL_LDLIBS).
INCLUDE_DIRS += host/include

DEXMON_MODEL_SRCS   := $(sort $(wildcard host/src/config/*.cpp host/src/model/*.cpp \
                                         host/src/oil/*.cpp host/src/dexterity/*.cpp))
DEXMON_MODEL_LIB    := $(OUT)/lib/libdexmon_model.a
DEXMON_MODEL_LDLIBS := -lurdfdom_model -lconsole_bridge -lyaml-cpp
DEXMON_CONFIG_DEFAULT := $(CURDIR)/host/config/deepsea_arm.yaml

# The evaluator runs on every CAN sample set: -O3 (~1.7 us instead of ~2.5 us a call here), and
# Eigen's index asserts off as in the Pinocchio it is benchmarked against (~570 of 15.3k
# instructions a call).
$(call obj,$(DEXMON_MODEL_SRCS)): CXXFLAGS += -O3 -DEIGEN_NO_DEBUG
# Not link-time optimised (the evaluator's stages are one unit already): through LTO
# stage_kinematics took 4315 instructions instead of 3372 (dexmon_bench).
$(call obj,$(DEXMON_MODEL_SRCS)): LTO :=

$(DEXMON_MODEL_LIB): $(call obj,$(DEXMON_MODEL_SRCS))
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

# The CLI: its table of subcommands is in dexmon_main.cpp; host/app/study*.cpp join by name.
DEXMON_CLI_SRCS := host/app/dexmon_main.cpp host/app/eval.cpp host/app/eval_args.cpp \
                   $(sort $(wildcard host/app/study*.cpp))
DEXMON_CLI      := $(OUT)/bin/dexmon
$(call obj,host/app/eval.cpp): CPPFLAGS += -DDEXMON_CONFIG_DEFAULT='"$(DEXMON_CONFIG_DEFAULT)"'
$(DEXMON_CLI): $(call obj,$(DEXMON_CLI_SRCS)) $(DEXMON_MODEL_LIB)
	@mkdir -p $(@D)
	$(CXX) $(LDFLAGS) -o $@ $^ $(DEXMON_MODEL_LDLIBS)

ALL_BINS += $(DEXMON_MODEL_LIB) $(DEXMON_CLI)

# Unit tests of the model: each links the library; they find the shipped files by path.
DEXMON_MODEL_TESTS := $(patsubst tests/unit/%.cpp,%,$(wildcard tests/unit/test_model_*.cpp \
                        tests/unit/test_oil.cpp tests/unit/test_dexterity.cpp tests/unit/test_config.cpp))
$(foreach t,$(DEXMON_MODEL_TESTS),$(eval TEST_LIBS_$(t) := $(DEXMON_MODEL_LIB)) \
                                  $(eval TEST_LDLIBS_$(t) := $(DEXMON_MODEL_LDLIBS)))
$(call obj,$(patsubst %,tests/unit/%.cpp,$(DEXMON_MODEL_TESTS))): \
  CPPFLAGS += -DDEXMON_SOURCE_DIR='"$(CURDIR)"'
