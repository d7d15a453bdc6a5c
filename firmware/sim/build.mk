# Plant simulator: dexmon-sim runs the node firmware (libdxm_fw.a) over a simulated arm in a
# pressure tank. Library libdxm_sim.a for the unit tests; `make recordings` regenerates tests/data.
SIM_LIB_SRCS := firmware/sim/sim.c firmware/sim/sim_bus.c firmware/sim/sim_dyn.c \
                firmware/sim/sim_kin.c firmware/sim/sim_oil.c firmware/sim/sim_plant.c \
                firmware/sim/sim_proto.c firmware/sim/sim_report.c firmware/sim/sim_rng.c \
                firmware/sim/sim_scenario.c firmware/sim/sim_socketcan.c
SIM_LIB := $(OUT)/lib/libdxm_sim.a
SIM_BIN := $(OUT)/bin/dexmon-sim
INCLUDE_DIRS += firmware/sim
ALL_BINS     += $(SIM_BIN)
TEST_DEPS    += $(SIM_BIN)

$(SIM_LIB): $(call obj,$(SIM_LIB_SRCS))
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^
$(SIM_BIN): $(call obj,firmware/sim/dexmon_sim.c) $(SIM_LIB) $(FW_LIB)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) -o $@ $^ -lm

TEST_LIBS_test_sim := $(SIM_LIB) $(FW_LIB)

# The plant's dynamics on states from stdin, for tests/py/test_sim_dynamics.py (Pinocchio).
SIM_DYN_TOOL := $(OUT)/bin/dxm_sim_dyn
$(SIM_DYN_TOOL): $(call obj,tests/py/tools/dxm_sim_dyn.c) $(SIM_LIB) $(FW_LIB)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) -o $@ $^ -lm
TEST_DEPS += $(SIM_DYN_TOOL)

# Recordings: tests/data/<name>.scenario -> <name>.log.gz (gzip -n: no name/time, so the
# bytes depend on the log only) and, for faults and the oil runs, <name>.expected (injected
# faults, the plant's truth). tests/py/test_recordings.py regenerates each log and compares
# it with the committed one.
RECORDINGS := tank_hydraulic_22 tank_hydraulic_10 tank_synthetic faults \
              oil_nominal oil_cold oil_contamination oil_seal_j2 \
              proto_dexmon proto_canopen proto_vendor
RECORDINGS_EXPECTED := faults oil_nominal oil_cold oil_contamination oil_seal_j2
.PHONY: recordings
recordings: $(SIM_BIN)
	@set -e; for r in $(RECORDINGS); do \
	    echo "recording tests/data/$$r.log.gz"; \
	    $(SIM_BIN) tests/data/$$r.scenario --log $(OUT)/recordings/$$r.log \
	        --expected $(OUT)/recordings/$$r.expected --quiet 2>&1 || exit 1; \
	    gzip -n -9 -c $(OUT)/recordings/$$r.log > tests/data/$$r.log.gz; \
	done; for r in $(RECORDINGS_EXPECTED); do cp $(OUT)/recordings/$$r.expected tests/data/; done
$(OUT)/recordings/.dir:
	@mkdir -p $(@D) && touch $@
recordings: $(OUT)/recordings/.dir
