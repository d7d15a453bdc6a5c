// The DBC reader: a file's statements (dbc_read.cpp) checked and resolved into messages and
// signals: attributes (cycle times, long names), senders, VAL_, SIG_VALTYPE_, CM_, then each
// message's multiplexers (dbc_mux.cpp), bits and decode plans; and the database's look-ups.
#include <algorithm>
#include <array>
#include <charconv>
#include <cstdio>
#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "dbc_source.hpp"

namespace dexmon::adapter {

namespace detail {

namespace {

std::string hex_id(uint64_t id)
{
    char buf[24];
    std::snprintf(buf, sizeof buf, "0x%llX", (unsigned long long)id);
    return buf;
}

// A numeric attribute value as cantools reads it (Python's Decimal of the text), or nullopt.
std::optional<double> attr_number(const Token& t)
{
    std::string s = t.text;
    s.erase(0, s.find_first_not_of(" \t"));
    s.erase(s.find_last_not_of(" \t") + 1);
    double v = 0;
    const char* b = s.data() + (!s.empty() && s[0] == '+');
    const auto r = std::from_chars(b, s.data() + s.size(), v);
    if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
    return v;
}

// BA_ and BA_DEF_DEF_ resolved: by object, the last value of each attribute.
struct Attributes {
    std::map<uint64_t, std::map<std::string, const Token*>> message;
    std::map<std::pair<uint64_t, std::string>, std::map<std::string, const Token*>> signal;
    std::map<std::string, std::string> node_long_name;
    std::map<std::string, const Token*> defaults;
};

Attributes resolve_attributes(const Source& src)
{
    Attributes a;
    for (const AttrSet& s : src.attrs) {
        const auto d = src.attr_defs.find(s.name);
        if (d == src.attr_defs.end()) fail(src.file, s.line, "attribute \"" + s.name + "\" has no BA_DEF_");
        if (d->second.type != "STRING" && !attr_number(s.value))
            fail(src.file, s.line,
                 "attribute \"" + s.name + "\": value \"" + s.value.text + "\" is not a number (it is " +
                     d->second.type + ")");
        if (s.object == Object::kMessage) a.message[s.dbc_id][s.name] = &s.value;
        if (s.object == Object::kSignal) a.signal[{s.dbc_id, s.object_name}][s.name] = &s.value;
        if (s.object == Object::kNode && s.name == "SystemNodeLongSymbol")
            a.node_long_name[s.object_name] = s.value.text;
    }
    for (const auto& [name, value] : src.attr_defaults)
        if (src.attr_defs.count(name)) a.defaults[name] = &value;
    return a;
}

// GenMsgCycleTime: the message's value, else the BA_DEF_DEF_ default; 0 is none. INT, HEX
// and ENUM values are truncated to integers, as cantools does.
std::optional<double> cycle_time_ms(const Source& src, const Attributes& a, uint64_t dbc_id, int line)
{
    const auto d = src.attr_defs.find("GenMsgCycleTime");
    if (d == src.attr_defs.end()) return std::nullopt;
    const Token* t = nullptr;
    const auto m = a.message.find(dbc_id);
    if (m != a.message.end() && m->second.count("GenMsgCycleTime")) t = m->second.at("GenMsgCycleTime");
    if (!t && a.defaults.count("GenMsgCycleTime")) t = a.defaults.at("GenMsgCycleTime");
    if (!t) return std::nullopt;
    const std::optional<double> v = attr_number(*t);
    if (!v) fail(src.file, t->line ? t->line : line, "GenMsgCycleTime \"" + t->text + "\" is not a number");
    const double ms = d->second.type == "FLOAT" ? *v : std::trunc(*v);
    if (ms == 0) return std::nullopt;
    return ms;
}

std::string long_name(const std::map<std::string, const Token*>* attrs, const char* attr, const std::string& name)
{
    if (!attrs) return name;
    const auto it = attrs->find(attr);
    return it == attrs->end() ? name : it->second->text;
}

const std::map<std::string, const Token*>* find_attrs(const Attributes& a, uint64_t id, const std::string& signal)
{
    const auto it = a.signal.find({id, signal});
    return it == a.signal.end() ? nullptr : &it->second;
}

std::string node_name(const Attributes& a, const std::string& n)
{
    const auto it = a.node_long_name.find(n);
    return it == a.node_long_name.end() ? n : it->second;
}

// One message under construction: where its signals are by their SG_ names.
struct Building {
    DbcMessage m;
    const SourceMessage* source;
    std::map<std::string, int> by_short_name;
};

void check_frame_id(const std::string& file, const SourceMessage& sm)
{
    const uint64_t id = sm.dbc_id & 0x7FFFFFFFu;
    if (sm.dbc_id & 0x80000000u) {
        if (id >> 29)
            fail(file, sm.line, "message " + sm.name + ": extended frame id " + hex_id(id) + " is more than 29 bits");
    } else if (id >> 11) {
        fail(file, sm.line,
             "message " + sm.name + ": standard frame id " + hex_id(id) +
                 " is more than 11 bits (an extended id has bit 31 set: " + std::to_string(id | 0x80000000u) + ")");
    }
    if (sm.length_bytes > kMaxFrameBytes)
        fail(file, sm.line,
             "message " + sm.name + ": length " + std::to_string(sm.length_bytes) + " is more than " +
                 std::to_string(kMaxFrameBytes) + " bytes");
}

Building start_message(const Source& src, const Attributes& a, const SourceMessage& sm)
{
    check_frame_id(src.file, sm);
    Building b{DbcMessage{}, &sm, {}};
    DbcMessage& m = b.m;
    m.id = uint32_t(sm.dbc_id & 0x7FFFFFFFu);
    m.extended = (sm.dbc_id & 0x80000000u) != 0;
    const auto attrs = a.message.find(sm.dbc_id);
    m.name = long_name(attrs == a.message.end() ? nullptr : &attrs->second, "SystemMessageLongSymbol", sm.name);
    m.line = sm.line;
    m.length_bytes = uint8_t(sm.length_bytes);
    m.senders.push_back(node_name(a, sm.sender));
    m.cycle_time_ms = cycle_time_ms(src, a, sm.dbc_id, sm.line);
    for (const SourceSignal& ss : sm.signals) {
        const auto [it, fresh] = b.by_short_name.emplace(ss.signal.name, int(m.signals.size()));
        if (!fresh)
            fail(src.file, ss.signal.line,
                 "signal " + ss.signal.name + " appears twice in " + describe(m) + " (line " +
                     std::to_string(m.signals[size_t(it->second)].line) + ")");
        DbcSignal s = ss.signal;
        s.name = long_name(find_attrs(a, sm.dbc_id, ss.signal.name), "SystemSignalLongSymbol", s.name);
        for (std::string& r : s.receivers) r = node_name(a, r);
        if (s.receivers == std::vector<std::string>{"Vector__XXX"}) s.receivers.clear();
        m.signals.push_back(std::move(s));
    }
    return b;
}

// Sorted by value; a repeated value keeps its last name, as cantools does.
DbcValueNames sorted(const DbcValueNames& names)
{
    std::map<int64_t, std::string> by_value;
    for (const DbcValueName& n : names) by_value[n.value] = n.name;
    DbcValueNames out;
    for (auto& [value, name] : by_value) out.push_back(DbcValueName{value, name});
    return out;
}

// BO_TX_BU_ senders after the BO_ one (each once), CM_ comments, VAL_ names, SIG_VALTYPE_
// types; a VAL_ or SIG_VALTYPE_ naming no signal is an error (cantools: "unused").
void attach_extras(const Source& src, const Attributes& a, std::vector<Building>& msgs,
                   const std::map<uint64_t, size_t>& by_id)
{
    const auto find = [&](uint64_t id, const std::string& sig, int line, const char* what) -> DbcSignal* {
        const auto m = by_id.find(id);
        if (m == by_id.end()) fail(src.file, line, std::string(what) + ": no message has id " + std::to_string(id));
        Building& b = msgs[m->second];
        const auto s = b.by_short_name.find(sig);
        if (s == b.by_short_name.end())
            fail(src.file, line, std::string(what) + ": " + describe(b.m) + " has no signal " + sig);
        return &b.m.signals[size_t(s->second)];
    };
    for (const TxSenders& t : src.tx_senders) {
        const auto m = by_id.find(t.dbc_id);
        if (m == by_id.end()) continue;
        for (const std::string& n : t.nodes) {
            std::vector<std::string>& senders = msgs[m->second].m.senders;
            const std::string name = node_name(a, n);
            if (std::find(senders.begin(), senders.end(), name) == senders.end()) senders.push_back(name);
        }
    }
    for (Building& b : msgs)
        if (b.m.senders == std::vector<std::string>{"Vector__XXX"}) b.m.senders.clear();
    for (const Comment& c : src.comments) {
        const auto m = by_id.find(c.dbc_id);
        if (m == by_id.end()) continue;
        Building& b = msgs[m->second];
        if (c.object == Object::kMessage) b.m.comment = c.text;
        const auto s = b.by_short_name.find(c.signal);
        if (c.object == Object::kSignal && s != b.by_short_name.end()) b.m.signals[size_t(s->second)].comment = c.text;
    }
    for (const SignalNames& v : src.value_names)
        find(v.dbc_id, v.signal, v.line, "VAL_")->value_names = sorted(v.names);
    for (const SignalType& t : src.value_types) {
        DbcSignal* s = find(t.dbc_id, t.signal, t.line, "SIG_VALTYPE_");
        if (t.type > 2)
            fail(src.file, t.line, "SIG_VALTYPE_ " + std::to_string(t.type) + " is not 0, 1 (float) or 2 (double)");
        if (t.type == 0) continue;
        if (s->length_bits != 32 && s->length_bits != 64)
            fail(src.file, t.line,
                 "signal " + s->name + ": a float (SIG_VALTYPE_ " + std::to_string(t.type) +
                     ") is 32 or 64 bits, not " + std::to_string(s->length_bits));
        s->type = s->length_bits == 32 ? ValueType::kFloat32 : ValueType::kFloat64;
    }
}

using BitMask = std::array<uint64_t, kMaxFrameBytes * 8 / 64>;

// The signal's bits as byte * 8 + bit (bit 0 the least significant), which is DBC's own
// numbering; false if one falls past the message.
bool signal_bits(const DbcSignal& s, unsigned message_bits, BitMask& mask)
{
    mask.fill(0);
    // cantools' position of the first bit in the frame's bit stream (MSB-first for @0)
    const unsigned first =
        s.byte_order == ByteOrder::kBigEndian ? 8 * (s.start_bit / 8) + 7 - s.start_bit % 8 : s.start_bit;
    if (first + s.length_bits > message_bits) return false;
    for (unsigned k = 0; k < s.length_bits; ++k) {
        const unsigned n = first + k;
        const unsigned bit = s.byte_order == ByteOrder::kBigEndian ? 8 * (n / 8) + 7 - n % 8 : n;
        mask[bit / 64] |= uint64_t(1) << (bit % 64);
    }
    return true;
}

bool ranges_meet(const std::vector<DbcMuxRange>& a, const std::vector<DbcMuxRange>& b)
{
    for (const DbcMuxRange& x : a)
        for (const DbcMuxRange& y : b)
            if (x.lo <= y.hi && y.lo <= x.hi) return true;
    return false;
}

std::vector<int> ancestry(const DbcMessage& m, int i)
{
    std::vector<int> chain;
    for (int k = i; k >= 0; k = m.signals[size_t(k)].multiplexer) chain.insert(chain.begin(), k);
    return chain;
}

// Whether two signals can be in one frame: unless they sit under one multiplexer with
// values that never select both (alternatives), they can.
bool can_coexist(const DbcMessage& m, int a, int b)
{
    const std::vector<int> ca = ancestry(m, a), cb = ancestry(m, b);
    size_t k = 0;
    while (k < ca.size() && k < cb.size() && ca[k] == cb[k]) ++k;
    if (k == 0 || k == ca.size() || k == cb.size()) return true;
    return ranges_meet(m.signals[size_t(ca[k])].multiplexer_values, m.signals[size_t(cb[k])].multiplexer_values);
}

void check_bits(const std::string& file, const DbcMessage& m)
{
    std::vector<BitMask> masks(m.signals.size());
    for (size_t i = 0; i < m.signals.size(); ++i) {
        const DbcSignal& s = m.signals[i];
        if (s.length_bits < 1 || s.length_bits > kMaxSignalBits)
            fail(file, s.line,
                 "signal " + s.name + " of " + describe(m) + ": length " + std::to_string(s.length_bits) +
                     " is not 1.." + std::to_string(kMaxSignalBits) + " bits");
        if (!signal_bits(s, 8u * m.length_bytes, masks[i]))
            fail(file, s.line,
                 "signal " + s.name + " of " + describe(m) + ": " + std::to_string(s.length_bits) +
                     " bits from start bit " + std::to_string(s.start_bit) +
                     (s.byte_order == ByteOrder::kBigEndian ? " (@0)" : " (@1)") + " end past the message's " +
                     std::to_string(m.length_bytes) + " bytes");
        for (size_t j = 0; j < i; ++j) {
            for (size_t w = 0; w < masks[i].size(); ++w) {
                const uint64_t both = masks[i][w] & masks[j][w];
                if (!both || !can_coexist(m, int(i), int(j))) continue;
                const int bit = int(w * 64) + __builtin_ctzll(both);
                fail(file, s.line,
                     "signals " + s.name + " and " + m.signals[j].name + " (line " + std::to_string(m.signals[j].line) +
                         ") of " + describe(m) + " share bit " + std::to_string(bit));
            }
        }
    }
}

void check_unique(const std::string& file, const std::vector<DbcMessage>& msgs)
{
    std::map<uint64_t, const DbcMessage*> ids;
    std::map<std::string, const DbcMessage*> names;
    for (const DbcMessage& m : msgs) {
        const auto id = ids.emplace(m.id | uint64_t(m.extended) << 31, &m);
        if (!id.second)
            fail(file, m.line,
                 describe(m) + ": the id is also message " + id.first->second->name + "'s (line " +
                     std::to_string(id.first->second->line) + ")");
        const auto n = names.emplace(m.name, &m);
        if (!n.second)
            fail(file, m.line,
                 describe(m) + ": the name is also message " + hex_id(n.first->second->id) + "'s (line " +
                     std::to_string(n.first->second->line) + ")");
        std::map<std::string, int> sig;
        for (const DbcSignal& s : m.signals) {
            const auto e = sig.emplace(s.name, s.line);
            if (!e.second)
                fail(file, s.line,
                     "signal " + s.name + " appears twice in " + describe(m) + " (line " +
                         std::to_string(e.first->second) + ")");
        }
    }
}

} // namespace

std::string describe(const DbcMessage& m)
{
    return "message " + m.name + " (" + (m.extended ? "extended " : "") + hex_id(m.id) + ")";
}

DbcDatabase build_database(Source&& src)
{
    const Attributes attrs = resolve_attributes(src);
    std::vector<Building> msgs;
    std::map<uint64_t, size_t> by_id;
    for (const SourceMessage& sm : src.messages) {
        if (sm.name == "VECTOR__INDEPENDENT_SIG_MSG") continue; // signals of no message
        msgs.push_back(start_message(src, attrs, sm));
        const auto e = by_id.emplace(sm.dbc_id, msgs.size() - 1);
        if (!e.second)
            fail(src.file, sm.line,
                 "message " + sm.name + ": id " + std::to_string(sm.dbc_id) + " is also message " +
                     msgs[e.first->second].m.name + "'s (line " + std::to_string(msgs[e.first->second].m.line) + ")");
    }
    attach_extras(src, attrs, msgs, by_id);
    std::vector<std::vector<const MuxValues*>> mux(msgs.size());
    for (const MuxValues& v : src.mux_values) {
        const auto m = by_id.find(v.dbc_id);
        if (m == by_id.end()) fail(src.file, v.line, "SG_MUL_VAL_: no message has id " + std::to_string(v.dbc_id));
        mux[m->second].push_back(&v);
    }
    for (size_t i = 0; i < msgs.size(); ++i)
        resolve_multiplexers(src.file, msgs[i].m, *msgs[i].source, msgs[i].by_short_name, mux[i]);
    DbcDatabase db;
    db.path = src.file;
    for (Building& b : msgs) {
        check_bits(src.file, b.m);
        for (size_t i = 0; i < b.m.signals.size(); ++i) {
            const SourceSignal& ss = b.source->signals[i];
            choose_scaling(b.m.signals[i], ss.factor_text);
        }
        plan_message(b.m);
        db.messages.push_back(std::move(b.m));
    }
    check_unique(src.file, db.messages);
    for (const std::string& n : src.nodes) db.nodes.push_back(node_name(attrs, n));
    for (const auto& [name, names] : src.value_tables) db.value_tables[name] = sorted(names);
    for (size_t i = 0; i < db.messages.size(); ++i)
        db.by_key.emplace_back(db.messages[i].id | uint32_t(db.messages[i].extended) << 31, int(i));
    std::sort(db.by_key.begin(), db.by_key.end());
    return db;
}

} // namespace detail

DbcDatabase parse_dbc(std::string_view text, const std::string& name)
{
    return detail::build_database(detail::parse_statements(detail::tokenize(text, name), name));
}

DbcDatabase read_dbc(const std::string& path)
{
    return parse_dbc(util::read_regular<ConfigError>(path, kDbcFile), path);
}

const DbcMessage* DbcDatabase::find(uint32_t id, bool extended) const noexcept
{
    const uint32_t key = id | uint32_t(extended) << 31;
    const auto it = std::lower_bound(by_key.begin(), by_key.end(), std::make_pair(key, -1));
    return it != by_key.end() && it->first == key ? &messages[size_t(it->second)] : nullptr;
}

int DbcDatabase::message_index(std::string_view name) const noexcept
{
    for (size_t i = 0; i < messages.size(); ++i)
        if (messages[i].name == name) return int(i);
    return -1;
}

DbcSignalRef DbcDatabase::signal_ref(std::string_view message, std::string_view signal) const noexcept
{
    const int m = message_index(message);
    if (m < 0) return {};
    const std::vector<DbcSignal>& s = messages[size_t(m)].signals;
    for (size_t i = 0; i < s.size(); ++i)
        if (s[i].name == signal) return DbcSignalRef{m, int(i)};
    return {};
}

} // namespace dexmon::adapter
