# make bench: dexmon's evaluation against Pinocchio's crba + jacobian + rnea (C++ from the `pin`
# wheel) on the same URDF in one run; writes build/bench/bench.md and bench/README.md's table.
# The binary is in TEST_DEPS so that it is compiled by `make test` (not run: no timing in tests);
# not by `make test SAN=1`, where a second, instrumented compile of a program no test runs checks
# nothing the first did not.
PIN_PREFIX := $(abspath $(firstword $(wildcard $(VENV)/lib/python3*/site-packages/cmeel.prefix) \
                                    $(VENV)/lib/python3.11/site-packages/cmeel.prefix))
# From the wheel's lib/cmake/pinocchio/pinocchioTargets.cmake (pinocchio_headers, pinocchio_default).
# No -march=native: the library's Eigen alignment would differ (segfaults).
PIN_DEFS := -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
            -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 \
            -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION
PIN_LDLIBS := -L$(PIN_PREFIX)/lib -lpinocchio_default -Wl,-rpath,$(PIN_PREFIX)/lib

BENCH_SRCS := bench/dexmon_bench.cpp bench/pin_ref.cpp bench/alloc_count.cpp
BENCH_BIN  := $(OUT)/bin/dexmon_bench
BENCH_OUT  := $(BUILD)/bench
TASKSET    := $(if $(shell command -v taskset 2>/dev/null),taskset -c $(shell echo $$(( $$(nproc) - 1 ))))

# -DNDEBUG: Pinocchio as released (its debug asserts run model.check(data) on every call).
$(call obj,bench/pin_ref.cpp): CPPFLAGS += -isystem $(PIN_PREFIX)/include $(PIN_DEFS) -DNDEBUG
# Nor link-time optimised: the reference is built as Pinocchio's own build compiles it, not
# with the project's LTO (which changes its instruction counts: another compile of the same code).
$(call obj,bench/pin_ref.cpp): LTO :=
# Not instrumented under SAN=1: with -fsanitize=address Eigen switches to its handmade aligned
# malloc, and freeing the library's (plain-malloc) pinocchio::Data buffers would then overflow.
$(call obj,bench/pin_ref.cpp): SANFLAGS :=
# The estimator's row runs the daemon's ActuatorHealth.
$(BENCH_BIN): $(call obj,$(BENCH_SRCS)) $(DAEMON_LIB) $(DEXMON_MODEL_LIBS)
	@mkdir -p $(@D)
	$(CXX) $(LDFLAGS) -o $@ $^ $(DEXMON_MODEL_LDLIBS) $(PIN_LDLIBS)

ifneq ($(SAN),1)
TEST_DEPS += $(BENCH_BIN)
endif

.PHONY: bench
# First instructions per call under callgrind (independent of the machine's load), then the
# timed run, which reads them into its table; then what other modules add (BENCH_AFTER:
# stress/build.mk's replay and latency rows and the one summary table).
bench: $(BENCH_BIN)
	@mkdir -p $(BENCH_OUT) && rm -f $(BENCH_OUT)/callgrind.out*
	valgrind --tool=callgrind --callgrind-out-file=$(BENCH_OUT)/callgrind.out -q \
	  $(BENCH_BIN) --instr-run --calls 2000
	$(TASKSET) $(BENCH_BIN) --instr-from $(BENCH_OUT)/callgrind.out \
	  --out $(BENCH_OUT)/bench.md --readme bench/README.md
	$(BENCH_AFTER)
