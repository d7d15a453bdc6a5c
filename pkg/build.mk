# The installed programs: where they find their files (host/src/config/install_paths.cpp).
TEST_LIBS_test_install_paths := $(DEXMON_CONFIG_LIB)

# The version: debian/changelog's top entry, the package's; `dexmon --version`, `dexmond
# --version` print it (compiled into the programs' edge, host/app), dexmond also at start.
DEXMON_VERSION := $(shell sed -n '1{s/.*(//;s/).*//;p;}' debian/changelog)
$(call obj,$(wildcard host/app/*.cpp)): CPPFLAGS += -DDEXMON_VERSION='"$(DEXMON_VERSION)"'
$(call obj,$(wildcard host/app/*.cpp)): debian/changelog
