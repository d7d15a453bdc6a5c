// Option parsing, alarm names, times and durations of the alarm commands (alarm_cli.hpp).
#include "alarm_cli.hpp"

#include <time.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "dexmon/alarm/table.hpp"
#include "dexmon/config/config.hpp"
#include "dexmon/config/install_paths.hpp"

namespace dexmon::cli {
namespace {

double number(const std::string& s, const std::string& what)
{
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || errno || end != s.c_str() + s.size() || !std::isfinite(v))
        throw UsageError("'" + s + "' is not " + what);
    return v;
}

int64_t unit_us(char c)
{
    switch (c) {
    case 's': return 1000000LL;
    case 'm': return 60000000LL;
    case 'h': return 3600000000LL;
    case 'd': return 86400000000LL;
    }
    return 0;
}

} // namespace

Options parse(int argc, char** argv, const std::set<std::string>& with_value, const std::set<std::string>& flags)
{
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--help" || a == "-h") {
            o.flags.insert("--help");
        } else if (with_value.count(a)) {
            if (i + 1 >= argc) throw UsageError(a + " needs a value");
            o.values[a] = argv[++i];
        } else if (flags.count(a)) {
            o.flags.insert(a);
        } else if (a.size() > 1 && a[0] == '-' && !std::isdigit(static_cast<unsigned char>(a[1]))) {
            throw UsageError("unknown option '" + a + "'");
        } else {
            o.positional.push_back(a);
        }
    }
    return o;
}

int32_t alarm_code(const std::string& s)
{
    if (s == "all") return -1;
    for (const alarm::Descriptor& row : alarm::table())
        if (s == row.name || s == std::to_string(row.code)) return row.code;
    std::string names;
    for (const alarm::Descriptor& row : alarm::table()) names += std::string(names.empty() ? "" : ", ") + row.name;
    throw UsageError("'" + s + "' is not an alarm (" + names + ")");
}

int32_t instance(const std::string& s)
{
    if (s == "all" || s == "-1") return -1; // alarm_t.instance of a single-instance alarm
    const double v = number(s, "an instance (a number or all)");
    if (v != std::floor(v) || v < 0 || v > 1e6) throw UsageError("'" + s + "' is not an instance (a number or all)");
    return int32_t(v);
}

int64_t duration_us(const std::string& s)
{
    const int64_t u = s.empty() ? 0 : unit_us(s.back());
    const double v = number(u ? s.substr(0, s.size() - 1) : s, "a duration (e.g. 3600, 90s, 30m, 2h)");
    const double us = v * double(u ? u : 1000000LL);
    if (!(v > 0) || us > 1e17) throw UsageError("'" + s + "' is not a positive duration");
    return int64_t(std::llround(us));
}

int64_t time_us(const std::string& s, int64_t now_us)
{
    if (!s.empty() && s[0] == '-' && unit_us(s.back())) return now_us - duration_us(s.substr(1));
    tm t{};
    const char* end = strptime(s.c_str(), "%Y-%m-%dT%H:%M:%S", &t);
    if (!end || *end) end = (t = tm{}, strptime(s.c_str(), "%Y-%m-%d %H:%M:%S", &t));
    if (!end || *end) end = (t = tm{}, strptime(s.c_str(), "%Y-%m-%dT%H:%M", &t));
    if (!end || *end) end = (t = tm{}, strptime(s.c_str(), "%Y-%m-%d", &t));
    if (end && !*end) return int64_t(timegm(&t)) * 1000000LL;
    return std::llround(number(s, "a time (epoch seconds, YYYY-MM-DD[THH:MM[:SS]] UTC, or -1h)") * 1e6);
}

std::string utc(int64_t us)
{
    const time_t s = time_t(us >= 0 ? us / 1000000 : (us - 999999) / 1000000);
    tm t{};
    gmtime_r(&s, &t);
    char b[48];
    std::snprintf(b, sizeof b, "%04d-%02d-%02d %02d:%02d:%02d.%03d", t.tm_year + 1900, t.tm_mon + 1, t.tm_mday,
                  t.tm_hour, t.tm_min, t.tm_sec, int((us - int64_t(s) * 1000000) / 1000));
    return b;
}

std::string alarm_label(const std::string& name, int32_t instance)
{
    return instance < 0 ? name : name + " #" + std::to_string(instance);
}

std::string config_path(const Options& o)
{
    if (o.values.count("--config")) return o.get("--config");
    if (const char* env = std::getenv("DEXMON_CONFIG")) return env;
    return install::default_config();
}

} // namespace dexmon::cli
