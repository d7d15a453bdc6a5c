// Reading a YAML document after the schema (schema.hpp): keys, types and the line of every
// field; yaml-cpp's nodes stay in this file.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>

#include "dexmon/config/schema.hpp"

namespace dexmon::config {
namespace {

std::string join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

std::string alternatives(const std::vector<Name>& names, const char* last) // "a, b or c"
{
    std::string s;
    for (size_t i = 0; i < names.size(); ++i)
        s += (i == 0 ? "" : i + 1 == names.size() ? last : ", ") + std::string(names[i].name);
    return s;
}

class Reader {
public:
    Reader(const std::string& file, std::map<std::string, int>& lines) : file_(file), lines_(lines) {}

    void section(const Section& s, const YAML::Node& n, void* parent, const std::string& path)
    {
        if (s.presence != Section::Presence::map) return entry(s, n, s.at(parent, s.name), path);
        mark(n, path);
        if (!n.IsMap() || n.size() == 0) fail(n, path, "must be a non-empty mapping of " + s.name);
        for (const auto& kv : n) {
            const std::string k = kv.first.as<std::string>();
            entry(s, kv.second, s.at(parent, k), join(path, k));
        }
    }

private:
    [[noreturn]] void fail(const YAML::Node& at, const std::string& path, const std::string& msg)
    {
        std::string where = file_;
        if (at.IsDefined() && at.Mark().line >= 0) where += ":" + std::to_string(at.Mark().line + 1);
        throw ConfigError(where + ": " + path + ": " + msg);
    }

    void mark(const YAML::Node& n, const std::string& path)
    {
        if (n.IsDefined() && n.Mark().line >= 0) lines_[path] = n.Mark().line + 1;
    }

    // A mapping whose keys are exactly the section's required ones plus any of its optional.
    void entry(const Section& s, const YAML::Node& n, void* self, const std::string& path)
    {
        if (!path.empty()) mark(n, path);
        std::set<std::string> required, optional;
        for (const Field& f : s.fields) (f.optional ? optional : required).insert(f.key);
        for (const Section& c : s.children)
            (c.presence == Section::Presence::optional ? optional : required).insert(c.name);
        if (!n.IsMap()) fail(n, path.empty() ? "(top level)" : path, "must be a mapping");
        for (const auto& kv : n) {
            const std::string k = kv.first.as<std::string>();
            if (!required.count(k) && !optional.count(k)) fail(kv.first, join(path, k), "unknown field");
        }
        for (const std::string& k : required)
            if (!n[k]) fail(n, join(path, k), "missing field");
        for (const Field& f : s.fields)
            if (const YAML::Node v = n[f.key]) field(f, v, self, join(path, f.key));
        for (const Section& c : s.children)
            if (const YAML::Node v = n[c.name]) section(c, v, self, join(path, c.name));
    }

    double number(const YAML::Node& n, const std::string& path)
    {
        mark(n, path);
        if (!n.IsScalar()) fail(n, path, "must be a number");
        double v = 0;
        try {
            v = n.as<double>();
        } catch (const YAML::Exception&) {
            fail(n, path, "'" + n.Scalar() + "' is not a number");
        }
        if (!std::isfinite(v)) fail(n, path, "'" + n.Scalar() + "' is not finite");
        return v;
    }

    // An integer in r. Every integer field is read this way: a number too large for any
    // integer type (99999999999999999999) is outside the range like any other.
    int integer(const YAML::Node& n, const std::string& path, const Range& r)
    {
        mark(n, path);
        if (!n.IsScalar()) fail(n, path, "must be an integer");
        const std::string& s = n.Scalar();
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (s.empty() || end == s.c_str() || *end != '\0') fail(n, path, "'" + s + "' is not an integer");
        if (!(v >= r.lo && v <= r.hi))
            fail(n, path,
                 s + " is outside " + std::to_string((long long)r.lo) + ".." + std::to_string((long long)r.hi));
        if (v != std::floor(v)) fail(n, path, "'" + s + "' is not an integer");
        return int(v);
    }

    bool boolean(const YAML::Node& n, const std::string& path)
    {
        mark(n, path);
        if (!n.IsScalar()) fail(n, path, "must be true or false");
        try {
            return n.as<bool>();
        } catch (const YAML::Exception&) {
            fail(n, path, "'" + n.Scalar() + "' is not true or false");
        }
    }

    std::string string(const YAML::Node& n, const std::string& path)
    {
        mark(n, path);
        if (!n.IsScalar() || n.Scalar().empty()) fail(n, path, "must be a non-empty string");
        return n.Scalar();
    }

    // A file name relative to the YAML's directory; "" (none) where allowed.
    std::string file_name(const YAML::Node& n, const std::string& path, bool none_allowed)
    {
        std::string f;
        if (none_allowed) {
            mark(n, path);
            if (!n.IsScalar()) fail(n, path, "must be a file name or \"\"");
            f = n.Scalar();
        } else {
            f = string(n, path);
        }
        return f.empty() || f[0] == '/' ? f : dir_of(file_) + f;
    }

    std::vector<double> list(const YAML::Node& n, const std::string& path)
    {
        mark(n, path);
        if (!n.IsSequence()) fail(n, path, "must be a list of numbers");
        std::vector<double> out;
        for (size_t i = 0; i < n.size(); ++i) out.push_back(number(n[i], path + "[" + std::to_string(i) + "]"));
        return out;
    }

    Arr6 joints(const YAML::Node& n, const std::string& path)
    {
        const std::vector<double> v = list(n, path);
        if (v.size() != kJoints) fail(n, path, "has " + std::to_string(v.size()) + " values, needs 6 (one per joint)");
        Arr6 a{};
        std::copy(v.begin(), v.end(), a.begin());
        return a;
    }

    std::array<int, kJoints> signs(const YAML::Node& n, const std::string& path)
    {
        mark(n, path);
        if (!n.IsSequence() || n.size() != kJoints) fail(n, path, "needs a list of 6 values (+1 or -1)");
        std::array<int, kJoints> a{};
        for (int j = 0; j < kJoints; ++j)
            a[size_t(j)] = integer(n[j], path + "[" + std::to_string(j) + "]", {-1000000, 1000000});
        return a;
    }

    int name_of(const Field& f, const YAML::Node& n, const std::string& path)
    {
        const std::string s = string(n, path);
        for (const Name& c : f.names)
            if (s == c.name) return c.value;
        fail(n, path, "'" + s + "' is not " + alternatives(f.names, " or "));
    }

    uint8_t bits(const Field& f, const YAML::Node& n, const std::string& path)
    {
        mark(n, path);
        if (!n.IsSequence()) fail(n, path, "must be a list of " + alternatives(f.names, ", "));
        int v = 0;
        for (size_t i = 0; i < n.size(); ++i) v |= name_of(f, n[i], path + "[" + std::to_string(i) + "]");
        return uint8_t(v);
    }

    std::array<double, 2> pair(const Field& f, const YAML::Node& n, const std::string& path)
    {
        const std::vector<double> v = list(n, path);
        if (v.size() != 2) fail(n, path, std::string("needs [min, max] (") + f.unit + ")");
        return {v[0], v[1]};
    }

    void field(const Field& f, const YAML::Node& n, void* self, const std::string& path)
    {
        void* p = f.m.at(self);
        switch (f.m.kind) {
        case Kind::number: *static_cast<double*>(p) = number(n, path); break;
        case Kind::integer: *static_cast<int*>(p) = integer(n, path, f.range); break;
        case Kind::boolean: *static_cast<bool*>(p) = boolean(n, path); break;
        case Kind::text: *static_cast<std::string*>(p) = string(n, path); break;
        case Kind::path: *static_cast<std::string*>(p) = file_name(n, path, false); break;
        case Kind::path_or_none: *static_cast<std::string*>(p) = file_name(n, path, true); break;
        case Kind::choice: set_choice(f.m, p, name_of(f, n, path)); break;
        case Kind::flags: *static_cast<uint8_t*>(p) = bits(f, n, path); break;
        case Kind::joints: *static_cast<Arr6*>(p) = joints(n, path); break;
        case Kind::opt_joints: *static_cast<std::optional<Arr6>*>(p) = joints(n, path); break;
        case Kind::joint_signs: *static_cast<std::array<int, kJoints>*>(p) = signs(n, path); break;
        case Kind::numbers: *static_cast<std::vector<double>*>(p) = list(n, path); break;
        case Kind::pair: *static_cast<std::array<double, 2>*>(p) = pair(f, n, path); break;
        }
    }

    const std::string& file_;
    std::map<std::string, int>& lines_;
};

} // namespace

void read(const Section& s, const YAML::Node& root, void* self, const std::string& file,
          std::map<std::string, int>& lines)
{
    try {
        Reader(file, lines).section(s, root, self, "");
    } catch (const YAML::Exception& e) {
        throw ConfigError(file + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
    }
}

} // namespace dexmon::config
