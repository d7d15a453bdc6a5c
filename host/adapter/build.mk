# Input adapters' pure parts: the DBC reader and frame decoder (host/src/adapter), a library
# with no LCM, alarm or daemon dependency (it links alone; ConfigError is header-only).
# (The protocols' adapters, host/src/adapter/*_adapter.cpp, are the daemon library's, which
# also holds these objects: the adapters read their DCF and DBC files with them.)
DEXMON_ADAPTER_SRCS := $(filter-out %_adapter.cpp,$(sort $(wildcard host/src/adapter/*.cpp)))
DEXMON_ADAPTER_LIB  := $(OUT)/lib/libdexmon_adapter.a
ALL_BINS += $(DEXMON_ADAPTER_LIB)
# raw * factor + offset as cantools (Python) rounds it: no fused multiply-add.
$(call obj,$(DEXMON_ADAPTER_SRCS)): CXXFLAGS += -ffp-contract=off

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
