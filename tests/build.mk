# Unit tests (CMocka, one binary per tests/unit/test_<module>.c|cpp) and test tooling.
# A module's tests link the libraries listed in TEST_LIBS_<module> (set in its build.mk).
UNIT_C_SRCS   := $(wildcard tests/unit/test_*.c)
UNIT_CXX_SRCS := $(wildcard tests/unit/test_*.cpp)
UNIT_TESTS    += $(patsubst tests/unit/%.c,$(OUT)/tests/%,$(UNIT_C_SRCS)) \
                 $(patsubst tests/unit/%.cpp,$(OUT)/tests/%,$(UNIT_CXX_SRCS))
TEST_LIBS_test_lcm_types := $(LCM_C_LIB)
TEST_LDLIBS_test_lcm_types := -llcm

.SECONDEXPANSION:
$(OUT)/tests/%: $(OUT)/obj/tests/unit/%.c.o $$(TEST_LIBS_$$*)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) -o $@ $^ $(TEST_LDLIBS_$*) -lcmocka -lm
$(OUT)/tests/%: $(OUT)/obj/tests/unit/%.cpp.o $$(TEST_LIBS_$$*)
	@mkdir -p $(@D)
	$(CXX) $(LDFLAGS) -o $@ $^ $(TEST_LDLIBS_$*) -lcmocka -lm

# dexmond's ALARM_ACK wire check (fuzz findings 3, 4).
TEST_LIBS_test_lcm_ack_guard   := $(DAEMON_LIB) $(LCM_C_LIB)
TEST_LDLIBS_test_lcm_ack_guard := -llcm
# The udpm channel filter, run by the kernel on a loopback socket.
TEST_LIBS_test_udpm_filter := $(DAEMON_LIB)
# LcmPublisher's inline and ring paths, read back from LCM's log-file provider.
TEST_LIBS_test_lcm_publisher   := $(DAEMON_LIB) $(LCM_C_LIB)
TEST_LDLIBS_test_lcm_publisher := -llcm
