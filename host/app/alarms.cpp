// dexmon alarms list|history|report: dexmond's alarm journal read (journal_reader.hpp), the
// EEMUA 191 / ISA-18.2 figures (report.hpp) and a PNG of the alarm rate (tools/plot_alarms.py).
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "alarm_cli.hpp"
#include "dexmon/util/clock.hpp"
#include "dexmon/util/escape.hpp"
#include "dexmon/alarm/alarm.hpp"
#include "dexmon/command/command.hpp"
#include "dexmon/config/config.hpp"
#include "dexmon/journal/journal_reader.hpp"
#include "dexmon/journal/report.hpp"

using namespace dexmon;

namespace {

const char kUsage[] =
    "usage: dexmon alarms list|history|report [--journal FILE | --config YAML] [options]\n"
    "  list      alarms not NORMAL now (active, acknowledged, latched, shelved, suppressed, out of\n"
    "            service) as the journal has them; --all: every alarm\n"
    "  history   alarm changes and operator commands in time order; --events adds start, stop,\n"
    "            configuration loads; filters --from TIME --to TIME --alarm ALARM --instance N\n"
    "            --operator ID\n"
    "  report    EEMUA 191 / ISA-18.2 figures over --from .. --to (default: the journal's first to\n"
    "            last record): alarms per 10 min and per hour, time in flood (> 10 in 10 min),\n"
    "            chattering (>= 3 in 60 s), stale (active > 24 h), the top ten, the priority mix;\n"
    "            --out DIR writes report.json, rate.csv and alarm_rate.png (--no-plot: not the PNG;\n"
    "            --python EXE: python with matplotlib, default $DEXMON_PYTHON, the build venv, python3)\n"
    "  --journal FILE  the journal (default: journal.path of --config, $DEXMON_CONFIG or the shipped YAML)\n"
    "  TIME: epoch seconds, YYYY-MM-DD[THH:MM[:SS]] (UTC) or -30m, -2h, -1d (before now).\n"
    "Exit 0, 1 if the journal cannot be read, 2 bad arguments.\n";

std::string journal_path(const cli::Options& o)
{
    if (o.values.count("--journal")) return o.get("--journal");
    const std::string p = load_config(cli::config_path(o)).journal.path;
    if (p.empty()) throw cli::UsageError(cli::config_path(o) + ": journal.path is \"\": give --journal FILE");
    return p;
}

journal::Filter filter(const cli::Options& o)
{
    journal::Filter f;
    const int64_t now = util::realtime_us();
    if (o.values.count("--from")) f.from_us = cli::time_us(o.get("--from"), now);
    if (o.values.count("--to")) f.to_us = cli::time_us(o.get("--to"), now);
    if (o.values.count("--alarm")) f.code = cli::alarm_code(o.get("--alarm"));
    if (f.code == -1) f.code = journal::Filter::kAny;
    if (o.values.count("--instance")) f.instance = cli::instance(o.get("--instance"));
    f.operator_id = o.get("--operator");
    return f;
}

const char* state_name(int8_t s) { return alarm::state_name(alarm::State(s)); }

// Every string of a journal is untrusted (an ALARM_ACK's operator name, a comment, a crafted file).
std::string esc(const std::string& s) { return util::escaped(s); }

int list(const journal::Reader& r, const cli::Options& o)
{
    int n = 0;
    std::printf("%-26s %-15s %-6s %-23s %s\n", "alarm", "state", "active", "since (UTC)", "text");
    for (const journal::TransitionRow& s : r.states()) {
        if (s.state == DEXMON_ALARM_T_STATE_NORMAL && !o.has("--all")) continue;
        std::printf("%-26s %-15s %-6s %-23s %s\n", esc(cli::alarm_label(s.name, s.instance)).c_str(),
                    state_name(s.state), s.active ? "yes" : "no", cli::utc(s.utime_us).c_str(), esc(s.text).c_str());
        ++n;
    }
    std::printf("%d alarm(s)\n", n);
    return 0;
}

struct Line {
    int64_t t;
    std::string text;
};

int history(const journal::Reader& r, const cli::Options& o)
{
    const journal::Filter f = filter(o);
    std::vector<Line> lines;
    for (const journal::TransitionRow& t : r.transitions(f))
        lines.push_back({t.utime_us, "alarm   " + std::string(state_name(t.state)) + " " + esc(t.text) +
                                         (t.operator_id.empty() ? "" : " [" + esc(t.operator_id) + "]")});
    for (const journal::CommandRow& c : r.commands(f)) {
        char b[2048];
        std::snprintf(b, sizeof b, "command %s %s code %d instance %d by '%s' (seq %" PRId64 "): %s, %d changed%s%s",
                      c.action ? command::action_name(c.action) : "ALARM_ACK", c.action ? "" : "(legacy)", int(c.code),
                      int(c.instance), esc(c.operator_id).c_str(), c.seq, esc(c.verdict).c_str(), c.changed,
                      c.comment.empty() ? "" : ": ", esc(c.comment).c_str());
        lines.push_back({c.apply_us ? c.apply_us : c.recv_us, b}); // a replay applies it at the log's time
    }
    if (o.has("--events"))
        for (const journal::EventRow& e : r.events(f))
            lines.push_back({e.utime_us, "event   " + esc(e.kind) + ": " + esc(e.text)});
    std::stable_sort(lines.begin(), lines.end(), [](const Line& a, const Line& b) { return a.t < b.t; });
    for (const Line& l : lines) std::printf("%s  %s\n", cli::utc(l.t).c_str(), l.text.c_str());
    std::printf("%zu record(s)\n", lines.size());
    return 0;
}

// Annunciations between each start and the first frame after it (the nuisance check).
int64_t before_first_frame(const std::vector<journal::EventRow>& ev, const std::vector<journal::TransitionRow>& rows)
{
    int64_t n = 0;
    for (size_t i = 0; i < ev.size(); ++i) {
        if (ev[i].kind != "start") continue;
        int64_t first = INT64_MAX;
        for (size_t j = i + 1; j < ev.size() && ev[j].kind != "start"; ++j)
            if (ev[j].kind == "first_frame") first = std::min(first, ev[j].utime_us);
        for (const journal::TransitionRow& t : rows)
            n += t.state == DEXMON_ALARM_T_STATE_UNACKED && t.utime_us < first && t.utime_us >= ev[i].utime_us;
    }
    return n;
}

void print_counts(const char* title, const std::vector<journal::Figures::Count>& v, bool duration)
{
    std::printf("%s: %zu\n", title, v.size());
    for (const auto& c : v) {
        if (duration)
            std::printf("  %-26s active %.1f h\n", esc(cli::alarm_label(c.id.name, c.id.instance)).c_str(),
                        double(c.n) / 3.6e9);
        else
            std::printf("  %-26s %5" PRId64 "  %5.1f %%\n", esc(cli::alarm_label(c.id.name, c.id.instance)).c_str(),
                        c.n, 100 * c.share);
    }
}

void print_report(const journal::Figures& f, int64_t early)
{
    const double hours = double(f.to_us - f.from_us) / 3.6e9;
    std::printf("period %s .. %s UTC (%.2f h)\n", cli::utc(f.from_us).c_str(), cli::utc(f.to_us).c_str(), hours);
    std::printf("annunciated alarms: %" PRId64 "\n", f.activations);
    std::printf("per 10 min: %.2f average, %" PRId64 " peak (ISA-18.2: ~1 acceptable, ~2 manageable)\n", f.per_10min,
                f.peak_10min);
    std::printf("per hour: %.2f (ISA-18.2: ~6 acceptable, ~12 manageable)\n", f.per_hour);
    std::printf("time in flood (> %d in 10 min): %.1f %% (ISA-18.2: < 1 %%)\n", journal::kFloodAbove,
                100 * f.flood_share);
    print_counts("chattering alarms (>= 3 in 60 s)", f.chattering, false);
    print_counts("stale alarms (active > 24 h)", f.stale, true);
    print_counts("top ten bad actors", f.bad_actors, false);
    const int64_t all = std::max<int64_t>(f.activations, 1);
    std::printf("priority mix: critical %.1f %%, warning %.1f %%, advisory %.1f %% (%" PRId64 " / %" PRId64
                " / %" PRId64 ")\n",
                100.0 * double(f.by_severity[3]) / double(all), 100.0 * double(f.by_severity[2]) / double(all),
                100.0 * double(f.by_severity[1]) / double(all), f.by_severity[3], f.by_severity[2], f.by_severity[1]);
    std::printf("annunciated before the first frame after a start: %" PRId64 "\n", early);
}

void write_json_counts(FILE* out, const char* key, const std::vector<journal::Figures::Count>& v)
{
    std::fprintf(out, ",\"%s\":[", key);
    for (size_t i = 0; i < v.size(); ++i)
        std::fprintf(out, "%s{\"name\":\"%s\",\"instance\":%d,\"n\":%" PRId64 ",\"share\":%.6g}", i ? "," : "",
                     v[i].id.name.c_str(), int(v[i].id.instance), v[i].n, v[i].share);
    std::fprintf(out, "]");
}

void write_files(const std::string& dir, const journal::Figures& f, int64_t early)
{
    mkdir(dir.c_str(), 0755);
    FILE* csv = std::fopen((dir + "/rate.csv").c_str(), "w");
    FILE* js = std::fopen((dir + "/report.json").c_str(), "w");
    if (!csv || !js) throw std::runtime_error(dir + ": cannot write report.json / rate.csv: " + std::strerror(errno));
    std::fprintf(csv, "start_utime_us,alarms_per_10min\n");
    for (size_t i = 0; i < f.bins_10min.size(); ++i)
        std::fprintf(csv, "%" PRId64 ",%" PRId64 "\n", f.from_us + int64_t(i) * journal::k10MinUs, f.bins_10min[i]);
    std::fprintf(js,
                 "{\"from_us\":%" PRId64 ",\"to_us\":%" PRId64 ",\"activations\":%" PRId64
                 ",\"per_10min\":%.6g,\"per_hour\":%.6g,\"peak_10min\":%" PRId64
                 ",\"flood_share\":%.6g,\"before_first_frame\":%" PRId64 ",\"by_severity\":[%" PRId64 ",%" PRId64
                 ",%" PRId64 ",%" PRId64 "]",
                 f.from_us, f.to_us, f.activations, f.per_10min, f.per_hour, f.peak_10min, f.flood_share, early,
                 f.by_severity[0], f.by_severity[1], f.by_severity[2], f.by_severity[3]);
    write_json_counts(js, "chattering", f.chattering);
    write_json_counts(js, "stale", f.stale);
    write_json_counts(js, "bad_actors", f.bad_actors);
    std::fprintf(js, "}\n");
    std::fclose(csv);
    std::fclose(js);
}

std::string exe_dir()
{
    char buf[4096];
    const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
    if (n <= 0) return ".";
    buf[n] = 0;
    std::string p = buf;
    return p.substr(0, p.find_last_of('/'));
}

bool exists(const std::string& p)
{
    struct stat st {};
    return stat(p.c_str(), &st) == 0;
}

int plot(const std::string& dir, const cli::Options& o)
{
    const std::string bin = exe_dir();
    std::string script, py = o.get("--python");
    for (const std::string& c : {bin + "/../../../tools/plot_alarms.py", bin + "/../share/dexmon/plot_alarms.py"})
        if (script.empty() && exists(c)) script = c;
    if (py.empty() && std::getenv("DEXMON_PYTHON")) py = std::getenv("DEXMON_PYTHON");
    if (py.empty() && exists(bin + "/../../venv/bin/python")) py = bin + "/../../venv/bin/python";
    if (py.empty()) py = "python3";
    if (script.empty()) throw std::runtime_error("plot_alarms.py not found");
    std::fflush(stdout);
    const pid_t pid = fork();
    if (pid == 0) {
        execlp(py.c_str(), py.c_str(), script.c_str(), dir.c_str(), static_cast<char*>(nullptr));
        _exit(127);
    }
    int status = 0;
    if (pid < 0 || waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        std::fprintf(stderr, "dexmon alarms: the plotter failed (%s %s %s)\n", py.c_str(), script.c_str(), dir.c_str());
        return 1;
    }
    std::printf("wrote %s/alarm_rate.png\n", dir.c_str());
    return 0;
}

int report(const journal::Reader& r, const cli::Options& o)
{
    journal::Filter all = filter(o);
    const int64_t from = all.from_us, to = all.to_us;
    all.from_us = INT64_MIN; // earlier changes tell which alarms are active at the start
    all.to_us = INT64_MAX;
    all.code = all.instance = journal::Filter::kAny;
    const auto rows = r.transitions(all);
    const auto ev = r.events(all);
    int64_t lo = INT64_MAX, hi = INT64_MIN;
    for (const auto& t : rows) lo = std::min(lo, t.utime_us), hi = std::max(hi, t.utime_us);
    for (const auto& e : ev) lo = std::min(lo, e.utime_us), hi = std::max(hi, e.utime_us);
    if (lo > hi) lo = hi = util::realtime_us();
    const int64_t a = o.values.count("--from") ? from : lo, b = o.values.count("--to") ? to : hi + 1;
    if (!(a < b)) throw cli::UsageError("--from is not before --to");
    const journal::Figures f = journal::report(rows, a, b);
    const int64_t early = before_first_frame(ev, rows);
    print_report(f, early);
    if (!o.values.count("--out")) return 0;
    write_files(o.get("--out"), f, early);
    return o.has("--no-plot") ? 0 : plot(o.get("--out"), o);
}

} // namespace

int cmd_alarms(int argc, char** argv)
{
    try {
        const cli::Options o = cli::parse(
            argc, argv,
            {"--journal", "--config", "--from", "--to", "--alarm", "--instance", "--operator", "--out", "--python"},
            {"--all", "--events", "--no-plot"});
        if (o.has("--help")) {
            std::fputs(kUsage, stdout);
            return 0;
        }
        if (o.positional.size() != 1) throw cli::UsageError("needs one of list, history, report");
        const std::string what = o.positional[0];
        if (what != "list" && what != "history" && what != "report")
            throw cli::UsageError("'" + what + "' is not list, history or report");
        const journal::Reader r(journal_path(o));
        return what == "list" ? list(r, o) : what == "history" ? history(r, o) : report(r, o);
    } catch (const cli::UsageError& e) {
        std::fprintf(stderr, "dexmon alarms: %s\n%s", e.what(), kUsage);
        return 2;
    } catch (const ConfigError& e) {
        std::fprintf(stderr, "dexmon alarms: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "dexmon alarms: %s\n", e.what());
        return 1;
    }
}
