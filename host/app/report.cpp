// dexmon report: one self-contained HTML page of a recorded dive or tank run (an LCM event
// log from dexmond's recorder or lcm-logger), made by tools/dive_report.py.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

#include "dexmon/config/config.hpp"
#include "dexmon/config/install_paths.hpp"
#include "python_tool.hpp"

namespace dexmon {
namespace {

const char kUsage[] =
    "usage: dexmon report LOG.lcmlog [-o DIR] [--strict] [--paper-table] [--config YAML] [--python EXE]\n"
    "  LOG           an LCM event log of dexmond's messages (dexmond --record, lcm-logger)\n"
    "  -o, --out     where report.html goes (default dexmon_report)\n"
    "  --strict      exit 2 on a log cut inside an event or with a broken event header\n"
    "                (default: read it up to there, with a warning naming the byte offset)\n"
    "  --paper-table compare the plateaus with the paper's Table 2 also when the record is no\n"
    "                tank run (default: only when its plateaus hold three of Table 2's depths)\n"
    "  --config      the configuration for the plateau table's dexmon eval (default:\n"
    "                " DEXMON_CONFIG_DEFAULT_HELP ")\n"
    "  --python      python3 with numpy and matplotlib (default $DEXMON_PYTHON, the build venv,\n"
    "                /usr/bin/python3)\n"
    "Writes DIR/report.html (figures embedded) and prints its path; progress on stderr when it is a\n"
    "terminal. A channel missing from the log leaves its part out. The script, lcm-gen's Python\n"
    "types and the paper's table are in $DEXMON_SHARE, else BINDIR/../share/dexmon, else the\n"
    "source tree. Exit 0; 1 when the report could not be made; 2 on bad arguments, a log that\n"
    "cannot be read or is not an LCM log, or (--strict) a damaged one.\n";

struct Args {
    std::string log, out = "dexmon_report", config = install::default_config(), python;
    bool strict = false, paper_table = false;
};

Args parse(int argc, char** argv)
{
    Args a;
    for (int i = 1; i < argc; ++i) {
        const std::string k = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc || !*argv[i + 1]) throw ConfigError("dexmon report: " + k + " needs a value");
            return argv[++i];
        };
        if (k == "--help" || k == "-h") {
            std::fputs(kUsage, stdout);
            std::exit(0);
        } else if (k == "-o" || k == "--out") {
            a.out = value();
        } else if (k == "--config") {
            a.config = value();
        } else if (k == "--python") {
            a.python = value();
        } else if (k == "--strict") {
            a.strict = true;
        } else if (k == "--paper-table") {
            a.paper_table = true;
        } else if (!k.empty() && k[0] != '-' && a.log.empty()) {
            a.log = k;
        } else {
            throw ConfigError("dexmon report: unexpected argument '" + k + "' (see --help)");
        }
    }
    if (a.log.empty()) throw ConfigError("dexmon report: no LOG given (see --help)");
    return a;
}

} // namespace
} // namespace dexmon

int cmd_report(int argc, char** argv)
{
    using namespace dexmon;
    Args a;
    try {
        a = parse(argc, argv);
    } catch (const ConfigError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
    }
    const std::string types = find_share("python", "../../lcm/python");
    if (types.empty()) {
        std::fprintf(stderr, "dexmon report: lcm-gen's Python types not found (python/ in $DEXMON_SHARE or "
                             "BINDIR/../share/dexmon, or the build's lcm/python: run make)\n");
        return 1;
    }
    const std::string table = "table2_dexterity_vs_depth.csv";
    char self[4096];
    const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
    self[n > 0 ? n : 0] = 0;
    std::vector<std::string> args{a.log,      "--out",   a.out,
                                  "--types",  types,     "--config",
                                  a.config,   "--paper", find_share(table, "../../../host/config/" + table),
                                  "--dexmon", self};
    if (a.strict) args.push_back("--strict");
    if (a.paper_table) args.push_back("--paper-table");
    return run_python_tool("dexmon report", "dive_report.py", a.python, args);
}
