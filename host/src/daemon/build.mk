# The daemon library, $(DAEMON_LIB) (host/build.mk names it): CAN sources, sample sets, the
# estimator, the LCM publisher, the daemon core and the protocols' input adapters, over the
# firmware's protocol library (firmware/build.mk). dexmond itself is host/app/build.mk's.
DAEMON_SRCS  := $(sort $(wildcard host/src/can/*.cpp host/src/state/*.cpp host/src/estimate/*.cpp \
                                  host/src/publish/*.cpp host/src/daemon/*.cpp host/src/adapter/*_adapter.cpp)) \
                $(DEXMON_ADAPTER_SRCS)
INCLUDE_DIRS += host/include firmware/protocol
ALL_BINS     += $(DAEMON_LIB)

$(DAEMON_LIB): $(call obj,$(DAEMON_SRCS))
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

# Unit tests of this module (tests/build.mk builds them; these say what they link).
TEST_LIBS_test_candump_log     := $(DAEMON_LIB)
TEST_LIBS_test_clock_guard     := $(DAEMON_LIB)
TEST_LIBS_test_file_read       := $(DAEMON_LIB) $(DEXMON_MODEL_LIBS)
TEST_LDLIBS_test_file_read      = $(DEXMON_MODEL_LDLIBS) -lz
$(call obj,tests/unit/test_file_read.cpp): CPPFLAGS += -DDEXMON_SOURCE_DIR='"$(CURDIR)"'
TEST_LIBS_test_invalid_numeric := $(DAEMON_LIB) $(DEXMON_OPS_LIBS) $(DEXMON_MODEL_LIBS) $(DAEMON_FW) $(LCM_C_LIB)
TEST_LDLIBS_test_invalid_numeric = $(DEXMON_MODEL_LDLIBS) $(DEXMON_OPS_LDLIBS)
$(call obj,tests/unit/test_invalid_numeric.cpp): CPPFLAGS += -DDEXMON_SOURCE_DIR='"$(CURDIR)"'

TEST_LDLIBS_test_candump_log   := -lz
TEST_LIBS_test_alarm           := $(DEXMON_ALARM_LIB)
TEST_LIBS_test_sample_sets     := $(DAEMON_LIB) $(DAEMON_FW)
TEST_LIBS_test_bus_monitor     := $(DAEMON_LIB) $(DAEMON_FW)
# The rules and the commands on a fake model: no model library. The core decodes commands
# with the generated C of alarm_command_t, whose object also holds publish helpers: -llcm
# resolves those (never called: no LCM instance); SQLite for the journal, OpenSSL's HMAC;
# yaml-cpp for the DBC adapter's signal map, which the core's adapter factory reaches.
TEST_LIBS_test_alarm_rules     := $(DAEMON_LIB) $(DEXMON_OPS_LIBS) $(DEXMON_ALARM_LIB) $(DAEMON_FW) $(LCM_C_LIB)
TEST_LDLIBS_test_alarm_rules   := -lsqlite3 -lcrypto -llcm -lyaml-cpp
TEST_LIBS_test_daemon_pipeline := $(DAEMON_LIB) $(DEXMON_OPS_LIBS) $(DEXMON_MODEL_LIBS) $(DAEMON_FW) $(LCM_C_LIB)
TEST_LDLIBS_test_daemon_pipeline = $(DEXMON_MODEL_LDLIBS) $(DEXMON_OPS_LDLIBS) -lz
# The alarm life cycle, the bank's commands and suppression, and the core's operator path.
TEST_LIBS_test_alarm_lifecycle   := $(DEXMON_ALARM_LIB)
TEST_LIBS_test_alarm_commands    := $(TEST_LIBS_test_alarm_rules)
TEST_LDLIBS_test_alarm_commands  := $(TEST_LDLIBS_test_alarm_rules)
TEST_LIBS_test_command           := $(DEXMON_COMMAND_LIB) $(LCM_C_LIB)
TEST_LDLIBS_test_command         := -lcrypto -llcm
TEST_LIBS_test_journal           := $(DEXMON_JOURNAL_LIB) $(DEXMON_ALARM_LIB)
TEST_LDLIBS_test_journal         := -lsqlite3
# The core on the 22# excerpt the live tests replay (demo/build.mk makes it), exact acks.
TEST_LIBS_test_daemon_excerpt   = $(TEST_LIBS_test_daemon_pipeline)
TEST_LDLIBS_test_daemon_excerpt = $(TEST_LDLIBS_test_daemon_pipeline)
$(call obj,tests/unit/test_daemon_excerpt.cpp): CPPFLAGS += -DDEXMON_EXCERPTS_DIR='"$(abspath $(ITEST_EXCERPTS))"'
$(OUT)/tests/test_daemon_excerpt: | $(ITEST_EXCERPTS)/tank_hydraulic_22.log
TEST_LIBS_test_recorder        := $(DAEMON_LIB)
TEST_LDLIBS_test_recorder      := -llcm

TEST_LIBS_test_estimate        := $(DAEMON_LIB)
# The CANopen adapter on the example arm's DCFs (examples/canopen).
TEST_LIBS_test_canopen_adapter := $(DAEMON_LIB) $(DAEMON_FW)
$(call obj,tests/unit/test_canopen_adapter.cpp): CPPFLAGS += -DDEXMON_EXAMPLES_DIR='"$(abspath examples)"'
# The core behind the bus: its lag in STATUS, whole sets shed, MONITOR_LAGGING, kernel drops
# named in the causes (a fake model, like the rules').
TEST_LIBS_test_monitor_lag     := $(TEST_LIBS_test_alarm_rules)
TEST_LDLIBS_test_monitor_lag   := $(TEST_LDLIBS_test_alarm_rules)
