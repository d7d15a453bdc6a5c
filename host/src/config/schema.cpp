// The schema's rows and the checks over them (schema.hpp): ranges and their messages.
#include "dexmon/config/schema.hpp"

#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace dexmon::config {
namespace {

Field make(const char* key, Member m, const char* unit, const char* doc)
{
    Field f;
    f.key = key;
    f.m = m;
    f.unit = unit;
    f.doc = doc;
    return f;
}

// A row whose maker does not fit its member's type is the schema's own bug, found at start.
void expect(const char* key, Member m, std::initializer_list<Kind> kinds)
{
    for (Kind k : kinds)
        if (m.kind == k) return;
    throw std::logic_error(std::string("config schema: the row '") + key + "' does not fit its member's type");
}

std::string int_range(const Range& r)
{
    return std::to_string((long long)r.lo) + ".." + std::to_string((long long)r.hi);
}

} // namespace

std::string fmt(double v)
{
    std::ostringstream s;
    s.precision(12);
    s << v;
    return s.str();
}

std::string dir_of(const std::string& path)
{
    const size_t slash = path.find_last_of('/');
    return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

int choice_value(const Member& m, const void* p)
{
    if (m.size == 1) return *static_cast<const int8_t*>(p);
    int32_t v;
    std::memcpy(&v, p, sizeof v);
    return v;
}

void set_choice(const Member& m, void* p, int v)
{
    if (m.size == 1) {
        const int8_t b = int8_t(v);
        std::memcpy(p, &b, 1);
    } else {
        const int32_t w = v;
        std::memcpy(p, &w, sizeof w);
    }
}

Field row(const char* key, Member m, Range r, const char* unit, const char* doc)
{
    expect(key, m,
           {Kind::number, Kind::integer, Kind::joints, Kind::opt_joints, Kind::joint_signs, Kind::numbers, Kind::pair});
    Field f = make(key, m, unit, doc);
    f.range = r;
    if (m.kind == Kind::opt_joints) f.optional = true;
    return f;
}

Field flag(const char* key, Member m, const char* doc)
{
    expect(key, m, {Kind::boolean});
    return make(key, m, "", doc);
}

Field text(const char* key, Member m, const char* doc)
{
    expect(key, m, {Kind::text});
    return make(key, m, "", doc);
}

Field path(const char* key, Member m, bool none_allowed, const char* doc)
{
    expect(key, m, {Kind::text});
    m.kind = none_allowed ? Kind::path_or_none : Kind::path;
    return make(key, m, "", doc);
}

Field choice(const char* key, Member m, std::vector<Name> names, const char* doc)
{
    expect(key, m, {Kind::choice});
    Field f = make(key, m, "", doc);
    f.names = std::move(names);
    return f;
}

Field flags(const char* key, Member m, std::vector<Name> names, const char* doc)
{
    expect(key, m, {Kind::flags});
    Field f = make(key, m, "", doc);
    f.names = std::move(names);
    return f;
}

void Check::reject(const std::string& key, const std::string& label, const std::string& msg) const
{
    std::string where = file_.empty() ? std::string("(config)") : file_;
    auto it = lines_.find(key);
    if (it == lines_.end()) {
        const size_t br = key.find('['); // an element of a list: the list's line
        if (br != std::string::npos) it = lines_.find(key.substr(0, br));
    }
    if (it != lines_.end()) where += ":" + std::to_string(it->second);
    throw ConfigError(where + ": " + label + ": " + msg);
}

void Check::range(const std::string& key, const std::string& label, double v, const Range& r) const
{
    const std::string s = fmt(v);
    if (!std::isfinite(v)) reject(key, label, s + " is not finite");
    const std::string must = (r.lo_open ? ", must be > " : ", must be >= ") + fmt(r.lo);
    if (r.lo_open ? !(v > r.lo) : v < r.lo) {
        if (r.lo == 0) reject(key, label, s + (v < 0 ? " is negative" : " is zero") + must);
        reject(key, label, s + (v == r.lo ? " is not above " : " is below ") + fmt(r.lo) + must);
    }
    if (v > r.hi) reject(key, label, s + " is above " + fmt(r.hi) + ", must be <= " + fmt(r.hi));
}

namespace {

std::string joint_label(const std::string& key, int j)
{
    return key + "[" + std::to_string(j) + "] (joint " + std::to_string(j + 1) + ")";
}

void check_joints(const Check& c, const std::string& key, const Arr6& a, const Range& r)
{
    for (int j = 0; j < kJoints; ++j) c.range(key + "[" + std::to_string(j) + "]", joint_label(key, j), a[j], r);
}

// One field's value against its row: ranges, +-1, not empty.
void check_field(const Field& f, void* self, const Check& c)
{
    const std::string key = c.key(f.key);
    void* p = f.m.at(self);
    switch (f.m.kind) {
    case Kind::number: c.range(key, *static_cast<double*>(p), f.range); break;
    case Kind::integer: {
        const int v = *static_cast<int*>(p);
        if (v < f.range.lo || v > f.range.hi) c.reject(key, std::to_string(v) + " is outside " + int_range(f.range));
        break;
    }
    case Kind::joints: check_joints(c, key, *static_cast<Arr6*>(p), f.range); break;
    case Kind::opt_joints:
        if (const auto& o = *static_cast<std::optional<Arr6>*>(p)) check_joints(c, key, *o, f.range);
        break;
    case Kind::joint_signs: {
        const auto& a = *static_cast<std::array<int, kJoints>*>(p);
        for (int j = 0; j < kJoints; ++j)
            if (a[size_t(j)] != 1 && a[size_t(j)] != -1)
                c.reject(key + "[" + std::to_string(j) + "]", joint_label(key, j),
                         std::to_string(a[size_t(j)]) + " is not +1 or -1");
        break;
    }
    case Kind::numbers: {
        const auto& v = *static_cast<std::vector<double>*>(p);
        for (size_t i = 0; i < v.size(); ++i) c.range(key + "[" + std::to_string(i) + "]", v[i], f.range);
        break;
    }
    case Kind::pair:
        for (double v : *static_cast<std::array<double, 2>*>(p)) c.range(key, v, f.range);
        break;
    case Kind::text:
    case Kind::path: // an optional one is "" while absent
        if (!f.optional && static_cast<std::string*>(p)->empty()) c.reject(key, "is empty");
        break;
    case Kind::boolean:
    case Kind::path_or_none:
    case Kind::choice:
    case Kind::flags: break;
    }
}

void check_entry(const Section& s, void* self, const Check& c)
{
    if (s.rules) s.rules(s, self, c);
    for (const Field& f : s.fields) check_field(f, self, c);
    for (const Section& child : s.children) {
        const Check sub = c.sub(child.name);
        // an optional section not given holds its struct's defaults
        if (child.presence == Section::Presence::optional && !sub.has_line(sub.path())) continue;
        if (child.presence == Section::Presence::map) {
            for (const std::string& k : child.entries(self)) check_entry(child, child.at(self, k), sub.sub(k));
            continue;
        }
        check_entry(child, child.at(self, child.name), sub);
    }
}

} // namespace

void check(const Section& s, const void* self, const std::string& file, const std::map<std::string, int>& lines)
{
    // the walk hands out the members as void* for both reading and checking; nothing is written
    check_entry(s, const_cast<void*>(self), Check(file, lines, ""));
}

} // namespace dexmon::config
