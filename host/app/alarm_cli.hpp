// What `dexmon alarm`, `dexmon alarms` and `dexmon keygen` share: options, alarm names, times and
// durations as an operator types them. Throws UsageError naming the option that is wrong.
//
// Examples: alarm_code("DEXTERITY_LOW") = 1, alarm_code("all") = -1; duration_us("30m") =
// 1800000000; time_us("2025-12-06T10:00:00", now) = 1765015200000000, time_us("-1h", now) =
// now - 3600000000; utc(1765015200123456) = "2025-12-06 10:00:00.123".
#pragma once
#include <cstdint>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace dexmon::cli {

class UsageError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct Options {
    std::vector<std::string> positional;
    std::map<std::string, std::string> values; // "--key" -> value
    std::set<std::string> flags;               // "--json", ...
    std::string get(const std::string& k, const std::string& dflt = "") const
    {
        const auto it = values.find(k);
        return it == values.end() ? dflt : it->second;
    }
    bool has(const std::string& k) const { return values.count(k) || flags.count(k); }
};
// argv[0] is the subcommand; "--help"/"-h" is a flag always known.
Options parse(int argc, char** argv, const std::set<std::string>& with_value, const std::set<std::string>& flags);

int32_t alarm_code(const std::string& s);              // a name of the alarm table or its code; "all" -> -1
int32_t instance(const std::string& s);                // a number, or "all" -> -1
int64_t duration_us(const std::string& s);             // N, Ns, Nm, Nh, Nd (N > 0, a number)
int64_t time_us(const std::string& s, int64_t now_us); // epoch s, YYYY-MM-DD[THH:MM[:SS]] UTC, -N{s,m,h,d}
std::string utc(int64_t us);                           // "YYYY-MM-DD HH:MM:SS.mmm"
std::string alarm_label(const std::string& name, int32_t instance); // "NAME #i", or "NAME"
std::string config_path(const Options& o);                          // --config, $DEXMON_CONFIG, the shipped YAML

} // namespace dexmon::cli
