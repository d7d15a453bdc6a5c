# The installed programs: where they find their files (host/src/config/install_paths.cpp).
TEST_LIBS_test_install_paths := $(DEXMON_CONFIG_LIB)

# The version: debian/changelog's top entry, the package's; `dexmon --version`, `dexmond
# --version` print it (compiled into the programs' edge, host/app), dexmond also at start.
DEXMON_VERSION := $(shell sed -n '1{s/.*(//;s/).*//;p;}' debian/changelog)
$(call obj,$(wildcard host/app/*.cpp)): CPPFLAGS += -DDEXMON_VERSION='"$(DEXMON_VERSION)"'
$(call obj,$(wildcard host/app/*.cpp)): debian/changelog

# make install [PREFIX=/usr/local] [DESTDIR=]: the files of pkg/install.list, the package's
# (pkg/install.sh; debian/rules runs it with DESTDIR=debian/dexmon PREFIX=/usr). Without
# DESTDIR, as root, it also makes the service's user, /var/lib/dexmond and the keys file.
# INSTALL_BUILT: what the list takes from the build (dexmon.yaml(5): host/build.mk, the schema's).
INSTALL_LIST  := pkg/install.list
INSTALL_BUILT := $(DEXMOND) $(DEXMON_CLI) $(LCM_STAMP) $(LCM_JAR) $(DEXMON_MAN_YAML)
INSTALL_ENV    = PREFIX='$(PREFIX)' DESTDIR='$(DESTDIR)' OUT='$(OUT)' BUILD='$(BUILD)' VERSION='$(DEXMON_VERSION)'
TEST_DEPS     += $(INSTALL_BUILT)

.PHONY: install
install: $(INSTALL_BUILT)
	$(INSTALL_ENV) pkg/install.sh install $(INSTALL_LIST)
