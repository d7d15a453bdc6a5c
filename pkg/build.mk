# The installed programs: where they find their files (host/src/config/install_paths.cpp).
TEST_LIBS_test_install_paths := $(DEXMON_CONFIG_LIB)
