# host libraries, bottom up: the model (URDF model, oil, dexterity evaluator: no YAML, no
# alarms), the configuration schema's engine, the alarm library (machines, the alarm table and
# its settings' part of the schema, the bank), the configuration (the YAML's schema and its
# loading); and the `dexmon` CLI. A program that loads a configuration and evaluates the model
# links $(DEXMON_MODEL_LIBS) with $(DEXMON_MODEL_LDLIBS).
INCLUDE_DIRS += host/include

DEXMON_MODEL_SRCS   := $(sort $(wildcard host/src/model/*.cpp host/src/oil/*.cpp host/src/dexterity/*.cpp))
DEXMON_MODEL_LIB    := $(OUT)/lib/libdexmon_model.a
DEXMON_SCHEMA_SRCS  := $(sort $(wildcard host/src/config/schema*.cpp))
DEXMON_SCHEMA_LIB   := $(OUT)/lib/libdexmon_schema.a
DEXMON_CONFIG_SRCS  := $(filter-out $(DEXMON_SCHEMA_SRCS),$(sort $(wildcard host/src/config/*.cpp)))
DEXMON_CONFIG_LIB   := $(OUT)/lib/libdexmon_config.a
DEXMON_MODEL_LDLIBS := -lurdfdom_model -lconsole_bridge -lyaml-cpp

# The evaluator runs on every CAN sample set: -O3, and Eigen's index asserts off as in the
# Pinocchio it is benchmarked against (make bench).
$(call obj,$(DEXMON_MODEL_SRCS)): CXXFLAGS += -O3 -DEIGEN_NO_DEBUG
# Not link-time optimised: the evaluator's stages are one unit already, and LTO makes them
# slower (dexmon_bench's stage_kinematics counts more instructions through it).
$(call obj,$(DEXMON_MODEL_SRCS)): LTO :=

$(DEXMON_MODEL_LIB): $(call obj,$(DEXMON_MODEL_SRCS))
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

# The forecast (crossings over pressure, descent rate, guidance): pure, over the evaluator;
# compiled like it, as it runs the evaluator hundreds of times a forecast.
DEXMON_FORECAST_SRCS := $(sort $(wildcard host/src/forecast/*.cpp))
DEXMON_FORECAST_LIB  := $(OUT)/lib/libdexmon_forecast.a
$(call obj,$(DEXMON_FORECAST_SRCS)): CXXFLAGS += -O3 -DEIGEN_NO_DEBUG
$(call obj,$(DEXMON_FORECAST_SRCS)): LTO :=
$(DEXMON_FORECAST_LIB): $(call obj,$(DEXMON_FORECAST_SRCS))
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

DEXMON_ALARM_SRCS := $(sort $(wildcard host/src/alarm/*.cpp))
DEXMON_ALARM_LIB  := $(OUT)/lib/libdexmon_alarm.a
DEXMON_MODEL_LIBS := $(DEXMON_CONFIG_LIB) $(DEXMON_ALARM_LIB) $(DEXMON_SCHEMA_LIB) $(DEXMON_FORECAST_LIB) $(DEXMON_MODEL_LIB)
$(DEXMON_ALARM_LIB): $(call obj,$(DEXMON_ALARM_SRCS))
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^
$(DEXMON_SCHEMA_LIB): $(call obj,$(DEXMON_SCHEMA_SRCS))
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^
$(DEXMON_CONFIG_LIB): $(call obj,$(DEXMON_CONFIG_SRCS))
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

# Operator commands (decode, HMAC-SHA256 by OpenSSL's libcrypto, replay window, keys file) and
# the alarm journal (SQLite): dexmond's edges, and what `dexmon alarm` / `dexmon alarms` use.
# Users link $(DEXMON_OPS_LIBS) $(LCM_C_LIB) with $(DEXMON_OPS_LDLIBS) (the command decoder
# takes the alarm_command_t fingerprint from the generated C).
DEXMON_COMMAND_SRCS := $(sort $(wildcard host/src/command/*.cpp))
DEXMON_JOURNAL_SRCS := $(sort $(wildcard host/src/journal/*.cpp))
DEXMON_COMMAND_LIB  := $(OUT)/lib/libdexmon_command.a
DEXMON_JOURNAL_LIB  := $(OUT)/lib/libdexmon_journal.a
DEXMON_OPS_LIBS     := $(DEXMON_COMMAND_LIB) $(DEXMON_JOURNAL_LIB)
DEXMON_OPS_LDLIBS   := -lsqlite3 -lcrypto -llcm
$(DEXMON_COMMAND_LIB): $(call obj,$(DEXMON_COMMAND_SRCS))
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^
$(DEXMON_JOURNAL_LIB): $(call obj,$(DEXMON_JOURNAL_SRCS))
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

# The CLI: its table of subcommands is in dexmon_main.cpp; host/app/study*.cpp and
# host/app/alarm*.cpp join by name. DEXMON_CLI_LIBS: host/daemon/build.mk puts the daemon's
# library in front (dexmon calibrate replays a log through the daemon's core).
DEXMON_CLI_SRCS := host/app/dexmon_main.cpp host/app/eval.cpp host/app/eval_args.cpp host/app/eval_forecast.cpp host/app/python_tool.cpp \
                   host/app/config_cmd.cpp \
                   host/app/calibrate.cpp host/app/report.cpp $(sort $(wildcard host/app/study*.cpp host/app/alarm*.cpp))
DEXMON_CLI      := $(OUT)/bin/dexmon
DEXMON_CLI_LIBS  = $(DEXMON_OPS_LIBS) $(DEXMON_MODEL_LIBS) $(LCM_C_LIB)
$(DEXMON_CLI): $(call obj,$(DEXMON_CLI_SRCS)) $(DEXMON_OPS_LIBS) $(DEXMON_MODEL_LIBS) $(LCM_C_LIB)
	@mkdir -p $(@D)
	$(CXX) $(LDFLAGS) -o $@ $(filter %.o,$^) $(DEXMON_CLI_LIBS) $(DEXMON_MODEL_LDLIBS) $(DEXMON_OPS_LDLIBS)
$(call obj,$(filter host/app/alarm%,$(DEXMON_CLI_SRCS))): CPPFLAGS += -DDEXMON_SOURCE_DIR='"$(CURDIR)"'

ALL_BINS += $(DEXMON_MODEL_LIBS) $(DEXMON_OPS_LIBS) $(DEXMON_CLI)

# dexmon.yaml(5) is the schema's (dexmon config --describe --man); `make docs` rewrites the
# READMEs' generated parts from it (tools/update_docs.sh; tests/py/test_config_schema.py).
DEXMON_MAN_YAML := $(OUT)/man/dexmon.yaml.5
$(DEXMON_MAN_YAML): $(DEXMON_CLI)
	@mkdir -p $(@D)
	$(DEXMON_CLI) config --describe --man > $@
ALL_BINS += $(DEXMON_MAN_YAML)
.PHONY: docs
docs: $(DEXMON_CLI)
	tools/update_docs.sh $(DEXMON_CLI)

# Unit tests of the model: each links the library; they find the shipped files by path.
DEXMON_MODEL_TESTS := $(patsubst tests/unit/%.cpp,%,$(wildcard tests/unit/test_model_*.cpp \
                        tests/unit/test_oil.cpp tests/unit/test_dexterity.cpp tests/unit/test_config.cpp \
                        tests/unit/test_forecast.cpp))
$(foreach t,$(DEXMON_MODEL_TESTS),$(eval TEST_LIBS_$(t) := $(DEXMON_MODEL_LIBS)) \
                                  $(eval TEST_LDLIBS_$(t) := $(DEXMON_MODEL_LDLIBS)))
$(call obj,$(patsubst %,tests/unit/%.cpp,$(DEXMON_MODEL_TESTS))): \
  CPPFLAGS += -DDEXMON_SOURCE_DIR='"$(CURDIR)"'
