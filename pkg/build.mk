# The installed programs: where they find their files (host/src/config/install_paths.cpp).
TEST_LIBS_test_install_paths := $(DEXMON_CONFIG_LIB)

# The version: debian/changelog's top entry, the package's; `dexmon --version`, `dexmond
# --version` print it (compiled into the programs' edge, host/app), dexmond also in STATUS.
DEXMON_VERSION := $(shell sed -n '1{s/.*(//;s/).*//;p;}' debian/changelog)
$(call obj,$(wildcard host/app/*.cpp) host/src/daemon/messages.cpp): CPPFLAGS += -DDEXMON_VERSION='"$(DEXMON_VERSION)"'
$(call obj,$(wildcard host/app/*.cpp) host/src/daemon/messages.cpp): debian/changelog

# make install [PREFIX=/usr/local] [DESTDIR=]: the files of pkg/install.list, the package's
# (pkg/install.sh; debian/rules runs it with DESTDIR=debian/dexmon PREFIX=/usr). Without
# DESTDIR, as root, it also makes the service's user, /var/lib/dexmond and the keys file.
# INSTALL_BUILT: what the list takes from the build (dexmon.yaml(5): host/build.mk, the schema's).
INSTALL_LIST  := pkg/install.list
INSTALL_BUILT := $(DEXMOND) $(DEXMON_CLI) $(LCM_STAMP) $(LCM_JAR) $(DEXMON_MAN_YAML)
INSTALL_ENV    = PREFIX='$(PREFIX)' DESTDIR='$(DESTDIR)' OUT='$(OUT)' BUILD='$(BUILD)' VERSION='$(DEXMON_VERSION)'
TEST_DEPS     += $(INSTALL_BUILT)

.PHONY: install install-built
install: $(INSTALL_BUILT)
	$(INSTALL_ENV) pkg/install.sh install $(INSTALL_LIST)
install-built: $(INSTALL_BUILT)

# make deb: build/dexmon_<version>_<arch>.deb (and its -dbgsym), by dpkg-buildpackage and
# debhelper (debian/rules: make install into debian/dexmon, built in build/deb with a job per
# core), checked by lintian: an error or a warning fails it (the justified ones are overridden
# in debian/, each with its reason). The .buildinfo and .changes go to build/ too, nothing to
# the checkout's parent. The package's build sees none of this make's command line (MAKEFLAGS).
DEB_FILE := build/dexmon_$(DEXMON_VERSION)_$(shell dpkg --print-architecture 2>/dev/null)
.PHONY: deb
deb:
	env -u MAKEFLAGS -u MFLAGS dpkg-buildpackage -b -us -uc -Jauto --post-clean \
	  --buildinfo-option=-ubuild --buildinfo-file=$(DEB_FILE).buildinfo \
	  --changes-option=-ubuild --changes-file=$(DEB_FILE).changes
	lintian --fail-on error,warning --display-info $(DEB_FILE).deb

# The package's build (DEXMON_BUILDFLAGS=dpkg, debian/rules): Debian's hardening flags
# (dpkg-buildflags: fortify, stack protector, relro, bindnow) after the project's own.
ifeq ($(DEXMON_BUILDFLAGS),dpkg)
CPPFLAGS += $(shell dpkg-buildflags --get CPPFLAGS)
CFLAGS   += $(shell dpkg-buildflags --get CFLAGS)
CXXFLAGS += $(shell dpkg-buildflags --get CXXFLAGS)
LDFLAGS  += $(shell dpkg-buildflags --get LDFLAGS)
endif
