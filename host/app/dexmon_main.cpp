// dexmon: the offline command-line tool (dexmon eval | study | ...); one table of subcommands.
// Example: dexmon eval --q 0,30,-30,0,45,0 --pressure-mpa 110 --json
#include <cstdio>
#include <cstring>

#include "dexmon/config/install_paths.hpp"

// debian/changelog's version (pkg/build.mk).
#ifndef DEXMON_VERSION
#error "DEXMON_VERSION is not defined (pkg/build.mk passes it)"
#endif

// X(name, one-line help): each subcommand is a function `int cmd_<name>(int argc, char** argv)`
// (argv[0] is the subcommand name) defined in host/app/<name>.cpp. Adding one is one line here.
#define DEXMON_SUBCOMMANDS(X)                                                                                          \
    X(eval, "evaluate the dexterity model at one state (--help for options)")                                          \
    X(config, "the configuration: --describe every key, --check FILE")                                                 \
    X(study, "oil study: I_mean against pressure per oil, Table 2, ranking, plots")                                    \
    X(alarm, "an operator's command to dexmond: ack, shelve, unshelve, oos, rts (HMAC-signed)")                        \
    X(alarms, "dexmond's alarm journal: list, history, report (EEMUA 191 figures)")                                    \
    X(keygen, "a new operator key for `dexmon alarm` and dexmond's keys file")                                         \
    X(calibrate, "fit c_v, f_c (and K_t's scale) per joint from a recorded tank run")                                  \
    X(report, "one HTML page of a recorded dive (LCM event log): I_mean, oil, torque, alarms, bus")

#define DEXMON_DECLARE(name, help) int cmd_##name(int argc, char** argv);
DEXMON_SUBCOMMANDS(DEXMON_DECLARE)

namespace {
struct Subcommand {
    const char* name;
    int (*fn)(int argc, char** argv);
    const char* help;
};
#define DEXMON_ENTRY(name, help) {#name, cmd_##name, help},
const Subcommand kSubcommands[] = {DEXMON_SUBCOMMANDS(DEXMON_ENTRY)};

int usage(FILE* to)
{
    std::fprintf(to, "usage: dexmon <command> [options] | dexmon --version\ncommands:\n");
    for (const Subcommand& s : kSubcommands) std::fprintf(to, "  %-10s %s\n", s.name, s.help);
    return to == stderr ? 2 : 0;
}
} // namespace

int main(int argc, char** argv)
{
    if (argc < 2) return usage(stderr);
    if (!std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "--help")) return usage(stdout);
    if (!std::strcmp(argv[1], "--version")) {
        std::printf("dexmon %s\ndefault configuration: %s\n", DEXMON_VERSION,
                    dexmon::install::default_config().c_str());
        return 0;
    }
    for (const Subcommand& s : kSubcommands)
        if (!std::strcmp(argv[1], s.name)) return s.fn(argc - 1, argv + 1);
    std::fprintf(stderr, "dexmon: unknown command '%s'\n", argv[1]);
    return usage(stderr);
}
