# make demo (demo/README.md) and what the dexmond integration tests need
# (tests/integration/test_dexmond_*.sh): their acknowledging operator stand-in (unauthenticated
# ALARM_ACK; the demo's operator uses dexmon alarm) and the excerpts of the bundled recordings
# that fit the VM's time budget.
DEMO_OUT        := $(BUILD)/demo
DXM_ACK_AGENT   := $(OUT)/tests/tools/dxm_ack_agent
ITEST_EXCERPTS  := $(OUT)/tests/excerpts

$(DXM_ACK_AGENT): $(call obj,tests/integration/tools/dxm_ack_agent.c) $(LCM_C_LIB)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) -o $@ $^ -llcm

# Windows (seconds of the recording) kept in each excerpt; dxm_excerpt.py joins them so that
# every E2E and SYNC counter stays continuous (ends move to the next start +- k x 2.4 s);
# timestamps floored to 1 ms, so canplayer sends each SYNC burst back to back.
# Tanks: each plateau's rest (7.5, 40, 70, 102 s), the 45 MPa fast test and the ramps where
# DEXTERITY_LOW changes for 22# oil, a 110 MPa dash for the others (about 1 s each), and (22#) a jump back to
# the 1 m plateau so that both alarm levels clear. Faults: every injected event, whole.
EXCERPT_WINDOWS_tank_hydraulic_22 := 7.5:10 40:42.5 45.5:48.5 60:62.5 70:72.5 92:94.5 102:104.5 7.5:10
EXCERPT_WINDOWS_tank_hydraulic_10 := 5:9 40:41 70:71 102:103 105:106.5
EXCERPT_WINDOWS_tank_synthetic    := 5:9 40:41 70:71 102:103 105:106.5
EXCERPT_WINDOWS_faults            := 4:16 19.5:25 27.5:29 31.5:32.5 35.5:42.5 44.5:49
ITEST_EXCERPT_NAMES := tank_hydraulic_22 tank_hydraulic_10 tank_synthetic faults
ITEST_EXCERPT_LOGS  := $(patsubst %,$(ITEST_EXCERPTS)/%.log,$(ITEST_EXCERPT_NAMES))

$(ITEST_EXCERPTS)/%.log: tests/data/%.log.gz tests/integration/tools/dxm_excerpt.py demo/build.mk
	@mkdir -p $(@D)
	$(PYTHON) tests/integration/tools/dxm_excerpt.py --quantize-us 1000 $< $@ $(@:.log=.json) $(EXCERPT_WINDOWS_$*)

TEST_DEPS += $(DXM_ACK_AGENT) $(ITEST_EXCERPT_LOGS)

# make demo: the bundled 22# tank recording through vcan0 (in the CAN micro-VM when this
# kernel has none), dexmond, LCM; live view, then the plateau table and plots in build/demo.
# DEMO_SPEED=X divides the log's timestamps by X (default 1: real time, 126 s); DEMO_SHORT=1
# replays the 20 s excerpt instead (demo/README.md).
DEMO_SPEED ?= 1
.PHONY: demo
# (Literal paths: the vcan_scripts fragment is read after this one.)
# (the 22# excerpt is what DEMO_SHORT=1 replays)
DEMO_DEPS := $(OUT)/bin/dexmond $(OUT)/bin/dexmon $(OUT)/tests/tools/dxm_status_wait \
             $(LCM_STAMP) $(BUILD)/vm/kernel/.stamp $(BUILD)/vm/initramfs.cpio.gz \
             $(ITEST_EXCERPTS)/tank_hydraulic_22.log
demo: $(DEMO_DEPS)
	OUT=$(OUT) BUILD=$(BUILD) DEMO_SPEED=$(DEMO_SPEED) DEMO_OUT=$(DEMO_OUT) \
	  LCM_DEFAULT_URL='$(LCM_URL)' demo/demo.sh
