// dexmon config: the configuration's schema (--describe) and a check of a file (--check).
// Example: dexmon config --check /etc/dexmon/dexmon.yaml -> "...: ok", exit 0; a bad field:
// one line naming the file, the line and the field, exit 2.
#include <cstdio>
#include <cstring>
#include <string>

#include "dexmon/config/config.hpp"
#include "dexmon/model/arm_model.hpp"

namespace {

const char kUsage[] = "usage: dexmon config --describe [--json | --markdown | --man]\n"
                      "       dexmon config --check FILE\n"
                      "  --describe  every key of the YAML with its type, range, unit, default and meaning\n"
                      "              (text; --json for scripts, --markdown for README.md, --man for dexmon.yaml(5))\n"
                      "  --check     parse and validate FILE and load its URDF as dexmond would, start nothing\n"
                      "Exit 0; 2 with one line naming the file, line and field that is wrong, or a usage error.\n";

int usage(FILE* to)
{
    std::fputs(kUsage, to);
    return to == stdout ? 0 : 2;
}

int check(const char* path)
{
    try {
        const dexmon::Config cfg = dexmon::load_config(path);
        (void)dexmon::load_arm_model(cfg.urdf_path, cfg);
        std::printf("%s: ok (URDF %s)\n", path, cfg.urdf_path.c_str());
        return 0;
    } catch (const dexmon::ConfigError& e) {
        std::fprintf(stderr, "dexmon config: %s\n", e.what());
        return 2;
    }
}

} // namespace

int cmd_config(int argc, char** argv)
{
    if (argc == 2 && (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h"))) return usage(stdout);
    if (argc == 3 && !std::strcmp(argv[1], "--check")) return check(argv[2]);
    if (argc < 2 || argc > 3 || std::strcmp(argv[1], "--describe") != 0) return usage(stderr);
    dexmon::config::Format f = dexmon::config::Format::text;
    if (argc == 3) {
        const std::string o = argv[2];
        if (o == "--json")
            f = dexmon::config::Format::json;
        else if (o == "--markdown")
            f = dexmon::config::Format::markdown;
        else if (o == "--man")
            f = dexmon::config::Format::man;
        else
            return usage(stderr);
    }
    std::fputs(dexmon::describe(f).c_str(), stdout);
    return 0;
}
