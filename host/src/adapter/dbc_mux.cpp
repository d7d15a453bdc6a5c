// A DBC message's multiplexers, resolved as cantools resolves them. With one multiplexer (M)
// every mN signal is selected by it at N (and at the values an SG_MUL_VAL_ adds); with none or
// several (extended multiplexing: mNM is a multiplexer selected by another), SG_MUL_VAL_ alone
// says which multiplexer selects a signal and at which values. What cantools would silently
// leave undecoded or decode always (an mN signal no multiplexer claims, an SG_MUL_VAL_ on an
// unmarked signal, a cycle) is refused here.
#include <map>
#include <string>
#include <vector>

#include "dbc_source.hpp"

namespace dexmon::adapter::detail {

namespace {

struct Marker {
    bool marked = false;      // M, mN or mNM
    bool multiplexer = false; // M or mNM
    bool has_value = false;   // mN or mNM
    int64_t value = 0;
};

Marker parse_marker(const std::string& file, const SourceSignal& ss)
{
    const std::string& t = ss.marker;
    Marker mk;
    if (t.empty()) return mk;
    mk.marked = true;
    mk.multiplexer = t.back() == 'M';
    if (t == "M") return mk;
    const size_t end = t.size() - (mk.multiplexer ? 1 : 0);
    bool ok = t[0] == 'm' && end > 1 && end - 1 <= 18;
    for (size_t i = 1; ok && i < end; ++i) ok = t[i] >= '0' && t[i] <= '9';
    if (!ok)
        fail(file, ss.signal.line, "signal " + ss.signal.name + ": multiplexer marker " + t + " is not M, mN or mNM");
    mk.has_value = true;
    mk.value = std::stoll(t.substr(1, end - 1));
    return mk;
}

void check_no_cycle(const std::string& file, const DbcMessage& m)
{
    for (const DbcSignal& s : m.signals) {
        size_t steps = 0;
        for (int k = s.multiplexer; k >= 0; k = m.signals[size_t(k)].multiplexer)
            if (++steps > m.signals.size())
                fail(file, s.line,
                     "signal " + s.name + " of " + describe(m) + ": its multiplexers select each other in a cycle");
    }
}

// Each signal's SG_MUL_VAL_ entry (or nullptr) and, in MUX, the multiplexer it names.
std::vector<const MuxValues*> index_entries(const std::string& file, const DbcMessage& m, const std::vector<Marker>& mk,
                                            const std::map<std::string, int>& by_short_name,
                                            const std::vector<const MuxValues*>& values, std::vector<int>& entry_mux)
{
    std::vector<const MuxValues*> entry(m.signals.size(), nullptr);
    for (const MuxValues* v : values) {
        const auto sig = by_short_name.find(v->signal), mux = by_short_name.find(v->multiplexer);
        if (sig == by_short_name.end())
            fail(file, v->line, "SG_MUL_VAL_: " + describe(m) + " has no signal " + v->signal);
        if (mux == by_short_name.end())
            fail(file, v->line, "SG_MUL_VAL_: " + describe(m) + " has no signal " + v->multiplexer);
        const size_t si = size_t(sig->second), mi = size_t(mux->second);
        if (!mk[mi].multiplexer)
            fail(file, v->line,
                 "SG_MUL_VAL_: signal " + v->multiplexer + " of " + describe(m) + " is not a multiplexer (M or mNM)");
        if (!mk[si].marked)
            fail(file, v->line,
                 "SG_MUL_VAL_: signal " + v->signal + " of " + describe(m) + " has no multiplexer marker (mN)");
        if (si == mi) fail(file, v->line, "SG_MUL_VAL_: signal " + v->signal + " selects itself");
        if (entry[si])
            fail(file, v->line,
                 "SG_MUL_VAL_: a second entry for signal " + v->signal + " (the first: line " +
                     std::to_string(entry[si]->line) + ")");
        entry[si] = v;
        entry_mux[si] = int(mi);
    }
    return entry;
}

} // namespace

void resolve_multiplexers(const std::string& file, DbcMessage& m, const SourceMessage& source,
                          const std::map<std::string, int>& by_short_name, const std::vector<const MuxValues*>& values)
{
    const size_t n = m.signals.size();
    std::vector<Marker> mk(n);
    int count = 0, top = -1;
    for (size_t i = 0; i < n; ++i) {
        mk[i] = parse_marker(file, source.signals[i]);
        DbcSignal& s = m.signals[i];
        s.is_multiplexer = mk[i].multiplexer;
        if (s.is_multiplexer && (s.type == ValueType::kFloat32 || s.type == ValueType::kFloat64))
            fail(file, s.line,
                 "signal " + s.name + " of " + describe(m) + ": a multiplexer is an integer signal, not a float");
        if (s.is_multiplexer) ++count, top = int(i);
    }
    std::vector<int> entry_mux(n, -1);
    const std::vector<const MuxValues*> entry = index_entries(file, m, mk, by_short_name, values, entry_mux);
    for (size_t i = 0; i < n; ++i) {
        DbcSignal& s = m.signals[i];
        if (!mk[i].marked || (int(i) == top && count == 1)) continue;
        if (count == 1) {
            s.multiplexer = top;
            s.multiplexer_values.push_back(DbcMuxRange{mk[i].value, mk[i].value});
            if (entry[i])
                s.multiplexer_values.insert(s.multiplexer_values.end(), entry[i]->ranges.begin(),
                                            entry[i]->ranges.end());
        } else if (entry[i]) {
            s.multiplexer = entry_mux[i];
            s.multiplexer_values = entry[i]->ranges;
        } else if (mk[i].has_value) {
            fail(file, s.line,
                 "signal " + s.name + " of " + describe(m) + " is marked " + source.signals[i].marker + " but " +
                     (count == 0 ? std::string("the message has no multiplexer (M)")
                                 : "the message has " + std::to_string(count) +
                                       " multiplexers and no SG_MUL_VAL_ names the one that selects it"));
        }
    }
    check_no_cycle(file, m);
    m.multiplexed = count > 0;
}

} // namespace dexmon::adapter::detail
