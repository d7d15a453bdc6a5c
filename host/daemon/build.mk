# dexmond (issue 5): CAN sources, sample sets, alarms, LCM publisher, the daemon core and
# its main; `make install`. Uses libdxm_fw.a (firmware/build.mk) and libdexmon_model.a +
# DEXMON_MODEL_LDLIBS (host/build.mk), whose rules live in those fragments.
DAEMON_SRCS  := $(sort $(wildcard host/src/can/*.cpp host/src/state/*.cpp host/src/alarm/*.cpp \
                                  host/src/publish/*.cpp host/src/daemon/*.cpp))
DAEMON_LIB   := $(OUT)/lib/libdexmon_daemon.a
DAEMON_FW    := $(OUT)/lib/libdxm_fw.a
DAEMON_MODEL := $(OUT)/lib/libdexmon_model.a
DEXMOND      := $(OUT)/bin/dexmond
INCLUDE_DIRS += host/include firmware/protocol
ALL_BINS     += $(DAEMON_LIB) $(DEXMOND)
TEST_DEPS    += $(DEXMOND)

$(DAEMON_LIB): $(call obj,$(DAEMON_SRCS))
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

$(call obj,host/app/dexmond_main.cpp): CPPFLAGS += -DDEXMOND_CONFIG_DEFAULT='"$(CURDIR)/host/config/deepsea_arm.yaml"'
$(DEXMOND): $(call obj,host/app/dexmond_main.cpp) $(DAEMON_LIB) $(DAEMON_MODEL) $(DAEMON_FW) $(LCM_C_LIB)
	@mkdir -p $(@D)
	$(CXX) $(LDFLAGS) -o $@ $^ $(DEXMON_MODEL_LDLIBS) -llcm -lz -lm

# Unit tests of this module (tests/build.mk builds them; these say what they link).
TEST_LIBS_test_candump_log     := $(DAEMON_LIB)
TEST_LDLIBS_test_candump_log   := -lz
TEST_LIBS_test_alarm           := $(DAEMON_LIB)
TEST_LIBS_test_sample_sets     := $(DAEMON_LIB) $(DAEMON_FW)
TEST_LIBS_test_daemon_pipeline := $(DAEMON_LIB) $(DAEMON_MODEL) $(DAEMON_FW) $(LCM_C_LIB)
TEST_LDLIBS_test_daemon_pipeline = $(DEXMON_MODEL_LDLIBS) -llcm -lz

# make install [PREFIX=/usr/local] [DESTDIR=]: dexmond, dexmon, the config, the systemd unit.
DEXMON_CLI    ?= $(OUT)/bin/dexmon
SYSTEMD_UNITDIR ?= $(PREFIX)/lib/systemd/system
.PHONY: install
install: $(DEXMOND) $(DEXMON_CLI)
	install -d $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/etc/dexmon $(DESTDIR)$(SYSTEMD_UNITDIR)
	install -m 0755 $(DEXMOND) $(DEXMON_CLI) $(DESTDIR)$(PREFIX)/bin/
	install -m 0644 host/config/deepsea_arm.yaml host/config/deepsea_arm.urdf $(DESTDIR)$(PREFIX)/etc/dexmon/
	sed -e 's|@PREFIX@|$(PREFIX)|g' host/systemd/dexmond.service > $(DESTDIR)$(SYSTEMD_UNITDIR)/dexmond.service
	chmod 0644 $(DESTDIR)$(SYSTEMD_UNITDIR)/dexmond.service
