# Input adapters' pure parts: the DBC reader and frame decoder, the signal map (yaml-cpp)
# (host/src/adapter), a library with no LCM, alarm or daemon dependency (ConfigError is
# header-only; a program that reads a signal map links -lyaml-cpp). (The protocols'
# adapters, host/src/adapter/*_adapter.cpp, are the daemon library's, which also holds these
# objects: the adapters read their DCF and DBC files with them.)
DEXMON_ADAPTER_SRCS := $(filter-out %_adapter.cpp,$(sort $(wildcard host/src/adapter/*.cpp)))
ALL_BINS += $(DEXMON_ADAPTER_LIB)
# raw * factor + offset as cantools (Python) rounds it, and the map's scale to SI after it: no
# fused multiply-add.
$(call obj,$(DEXMON_ADAPTER_SRCS) host/src/adapter/dbc_adapter.cpp): CXXFLAGS += -ffp-contract=off

$(DEXMON_ADAPTER_LIB): $(call obj,$(DEXMON_ADAPTER_SRCS))
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

TEST_LIBS_test_dbc := $(DEXMON_ADAPTER_LIB)

# The reader against cantools on its own test files (tests/py/test_dbc_reader.py).
DBC_DECODE_TOOL := $(OUT)/bin/dxm_dbc_decode
$(DBC_DECODE_TOOL): $(call obj,tests/py/tools/dxm_dbc_decode.cpp) $(DEXMON_ADAPTER_LIB)
	@mkdir -p $(@D)
	$(CXX) $(LDFLAGS) -o $@ $^
TEST_DEPS += $(DBC_DECODE_TOOL)

# The DBC adapter (the daemon library's) on frames cantools encodes (tests/unit/test_dbc_adapter.cpp).
ADAPTER_DAEMON_LIBS := $(DAEMON_LIB) $(DEXMON_ADAPTER_LIB) $(DAEMON_FW)
TEST_LIBS_test_dbc_adapter   := $(ADAPTER_DAEMON_LIBS)
TEST_LDLIBS_test_dbc_adapter := -lyaml-cpp
$(call obj,tests/unit/test_dbc_adapter.cpp): CPPFLAGS += -DDEXMON_SOURCE_DIR='"$(CURDIR)"'

# The adapters over a whole recording (tests/py/test_dbc_adapter.py).
ADAPTER_DUMP_TOOL := $(OUT)/bin/dxm_adapter_dump
$(ADAPTER_DUMP_TOOL): $(call obj,tests/py/tools/dxm_adapter_dump.cpp) $(ADAPTER_DAEMON_LIBS)
	@mkdir -p $(@D)
	$(CXX) $(LDFLAGS) -o $@ $^ -lyaml-cpp -lz
TEST_DEPS += $(ADAPTER_DUMP_TOOL)
