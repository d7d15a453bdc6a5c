# The host's layers, bottom up, and the one link set of each (the programs' and tests' fragments
# link these; defined here, read first, so that every later fragment's rules can name them):
# - model (libdexmon_model.a: URDF model, oil, dexterity evaluator; no YAML, no alarms) with the
#   schema's engine, the alarm library, the forecast and the configuration: $(DEXMON_MODEL_LIBS)
#   with $(DEXMON_MODEL_LDLIBS);
# - operations (commands, journal): $(DEXMON_OPS_LIBS) with $(DEXMON_OPS_LDLIBS);
# - input adapters' pure parts (host/src/adapter/build.mk): $(DEXMON_ADAPTER_LIB);
# - the daemon (host/src/daemon/build.mk: CAN, sample sets, estimator, publisher, core, the
#   protocols' adapters): $(DAEMON_LIB) over the firmware's protocol, $(DAEMON_FW);
# - the programs (host/app/build.mk): dexmon and dexmond link $(DEXMON_APP_LIBS) with
#   $(DEXMON_APP_LDLIBS) (dexmon calibrate replays a log through the daemon's core).
# This file builds the libraries of host/src but the adapter's and the daemon's.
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
DEXMON_ADAPTER_LIB  := $(OUT)/lib/libdexmon_adapter.a
DAEMON_LIB          := $(OUT)/lib/libdexmon_daemon.a
DAEMON_FW           := $(FW_LIB)
DEXMON_APP_LIBS     := $(DAEMON_LIB) $(DEXMON_OPS_LIBS) $(DEXMON_MODEL_LIBS) $(DAEMON_FW) $(LCM_C_LIB)
DEXMON_APP_LDLIBS   := $(DEXMON_MODEL_LDLIBS) $(DEXMON_OPS_LDLIBS) -lz -lm
$(DEXMON_COMMAND_LIB): $(call obj,$(DEXMON_COMMAND_SRCS))
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^
$(DEXMON_JOURNAL_LIB): $(call obj,$(DEXMON_JOURNAL_SRCS))
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

ALL_BINS += $(DEXMON_MODEL_LIBS) $(DEXMON_OPS_LIBS)

# Unit tests of the model: each links the library; they find the shipped files by path.
DEXMON_MODEL_TESTS := $(patsubst tests/unit/%.cpp,%,$(wildcard tests/unit/test_model_*.cpp \
                        tests/unit/test_oil.cpp tests/unit/test_dexterity.cpp tests/unit/test_config.cpp \
                        tests/unit/test_forecast.cpp))
$(foreach t,$(DEXMON_MODEL_TESTS),$(eval TEST_LIBS_$(t) := $(DEXMON_MODEL_LIBS)) \
                                  $(eval TEST_LDLIBS_$(t) := $(DEXMON_MODEL_LDLIBS)))
$(call obj,$(patsubst %,tests/unit/%.cpp,$(DEXMON_MODEL_TESTS))): \
  CPPFLAGS += -DDEXMON_SOURCE_DIR='"$(CURDIR)"'
