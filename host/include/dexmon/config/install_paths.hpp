// Where dexmon's programs find their files: beside their installation (PREFIX/bin, PREFIX/share/
// dexmon, SYSCONFDIR/dexmon) or, run from a source tree's build (build/default/bin), in that tree.
#pragma once
#include <string>

// What --help says of the default configuration (install::default_config, which --version prints).
#define DEXMON_CONFIG_DEFAULT_HELP "the file --version names"

namespace dexmon::install {

// The directory of the running executable (/proc/self/exe, symbolic links resolved), "." if
// it cannot be read.
std::string bin_dir();

// A program runs installed when BINDIR/../share/dexmon is a directory (/usr/share/dexmon of
// the package, PREFIX/share/dexmon of `make install`); a source tree's build has none.
bool installed(const std::string& bin_dir);

// The configuration read when none is given, for an executable in bin_dir (absolute):
// installed, SYSCONFDIR/dexmon/dexmon.yaml with SYSCONFDIR /etc for the prefix /usr (also under
// a DESTDIR: D/usr/bin -> D/etc), PREFIX/etc for any other prefix (/usr/local/bin ->
// /usr/local/etc); in a source tree (bin_dir TREE/build/default/bin, three levels below it),
// TREE/host/config/deepsea_arm.yaml.
std::string config_path(const std::string& bin_dir, bool installed);

// config_path of the running program.
std::string default_config();

} // namespace dexmon::install
