// The configuration's schema: one row per YAML key (type, range, unit, default, one line of
// doc) in one table per section. The parser, the checks and their messages, `dexmon config
// --describe` and the man page dexmon.yaml(5) are all made from these tables.
//
// Example row (config/sections.cpp, the section `bus` of BusConfig):
//   row("sync_period_s", member<&BusConfig::sync_period_s>(), {1e-4, 1}, "s", "the SYNC period")
// -> bus.sync_period_s is a required number; "bus.sync_period_s: 2 is above 1, must be <= 1"
//    names the YAML's line; --describe prints "bus.sync_period_s  number  [0.0001, 1]  s ...".
// The kind comes from the member's C++ type (double: number, int: integer, Arr6: a value per
// joint, ...); a new setting is its member, one row and the code that uses it.
#pragma once
#include <array>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "dexmon/model/joints.hpp"
#include "dexmon/util/config_error.hpp"

namespace YAML {
class Node;
}

namespace dexmon::config {

// What a row holds, from its member's type; path and path_or_none are text read as a file
// name relative to the YAML's directory.
enum class Kind : uint8_t {
    number,       // double
    integer,      // int
    boolean,      // bool
    text,         // std::string, not empty
    path,         // std::string, a file name, not empty
    path_or_none, // std::string, a file name or "" (none)
    choice,       // an enum: one of the row's names
    flags,        // uint8_t: a list of the row's names, one bit each
    joints,       // Arr6: one number per joint
    opt_joints,   // std::optional<Arr6>
    joint_signs,  // std::array<int, 6>: +1 or -1 per joint
    numbers,      // std::vector<double>: a list
    pair,         // std::array<double, 2>: [min, max]
};

// The range of a number (of each element of a list): [lo, hi], lo excluded when lo_open;
// integers are checked against it as integers ("outside LO..HI").
struct Range {
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
    bool lo_open = false;
};

// A name of a choice or flags row and its value (enum value or bit).
struct Name {
    const char* name;
    int value;
};

// Where a row's value lives: a function from its section's struct to the member, and the kind
// of the member's type.
struct Member {
    void* (*at)(void* section);
    Kind kind;
    uint8_t size; // sizeof the member (a choice's enum: 1 or 4)
};

namespace detail {
template <class T> constexpr Kind kind_of()
{
    if constexpr (std::is_same_v<T, double>)
        return Kind::number;
    else if constexpr (std::is_same_v<T, int>)
        return Kind::integer;
    else if constexpr (std::is_same_v<T, bool>)
        return Kind::boolean;
    else if constexpr (std::is_same_v<T, std::string>)
        return Kind::text;
    else if constexpr (std::is_enum_v<T>) {
        static_assert(sizeof(T) == 1 || sizeof(T) == 4, "a choice is an enum of 1 or 4 bytes");
        return Kind::choice;
    } else if constexpr (std::is_same_v<T, uint8_t>)
        return Kind::flags;
    else if constexpr (std::is_same_v<T, Arr6>)
        return Kind::joints;
    else if constexpr (std::is_same_v<T, std::optional<Arr6>>)
        return Kind::opt_joints;
    else if constexpr (std::is_same_v<T, std::array<int, kJoints>>)
        return Kind::joint_signs;
    else if constexpr (std::is_same_v<T, std::vector<double>>)
        return Kind::numbers;
    else if constexpr (std::is_same_v<T, std::array<double, 2>>)
        return Kind::pair;
    else
        static_assert(sizeof(T) == 0, "a configuration member of a type the schema does not read");
}
template <class C, class T> C class_of(T C::*);
template <class C, class T> T type_of(T C::*);
template <class C, auto First, auto... Rest> void* locate(void* s)
{
    return &(((*static_cast<C*>(s)).*First).*....*Rest);
}
template <auto... M> struct Last;
template <auto M> struct Last<M> {
    using type = decltype(type_of(M));
};
template <auto M, auto... Rest> struct Last<M, Rest...> : Last<Rest...> {
};
template <auto M, int I> void* locate_element(void* s)
{
    using C = decltype(class_of(M));
    return &((*static_cast<C*>(s)).*M)[size_t(I)];
}
} // namespace detail

// The member reached by a chain of pointers to members: member<&Config::bus, &BusConfig::x>();
// member_in<Config, &ModelConfig::oil>() when the section's struct derives from the member's.
template <class C, auto... M> constexpr Member member_in()
{
    using T = typename detail::Last<M...>::type;
    return {&detail::locate<C, M...>, detail::kind_of<T>(), uint8_t(sizeof(T))};
}
template <auto First, auto... Rest> constexpr Member member()
{
    return member_in<decltype(detail::class_of(First)), First, Rest...>();
}
// Element I of an array member (alarm sections' numeric fields).
template <auto M, int I> constexpr Member element()
{
    return {&detail::locate_element<M, I>, Kind::number, uint8_t(sizeof(double))};
}

// One YAML key of a section.
struct Field {
    const char* key = nullptr;
    Member m{};
    Range range{};
    const char* unit = "";            // "" for none, "1" dimensionless
    const char* doc = "";             // one line
    bool optional = false;            // may be absent: the struct's default stands
    std::vector<Name> names{};        // choice, flags
    const char* range_note = nullptr; // said after the range in --describe ("increasing", ...)

    Field& opt()
    {
        optional = true;
        return *this;
    }
    Field& note(const char* n)
    {
        range_note = n;
        return *this;
    }
};

Field row(const char* key, Member m, Range r, const char* unit, const char* doc);
Field flag(const char* key, Member m, const char* doc);
Field text(const char* key, Member m, const char* doc);
Field path(const char* key, Member m, bool none_allowed, const char* doc);
Field choice(const char* key, Member m, std::vector<Name> names, const char* doc);
Field flags(const char* key, Member m, std::vector<Name> names, const char* doc);

class Check;

// A YAML section: its fields and its subsections. A map section (oils) takes any keys, each
// an entry with the section's fields; a group (alarms) has exactly its subsections.
struct Section {
    enum class Presence : uint8_t { required, optional, map };
    std::string name; // its key in the parent ("" for the root)
    std::string doc;  // one line
    Presence presence = Presence::required;
    // The struct of this section (of the entry `key` of a map section, made if new) in its
    // parent's struct; a map section also lists its entries' keys.
    void* (*at)(void* parent, const std::string& key) = nullptr;
    std::vector<std::string> (*entries)(const void* parent) = nullptr;
    std::vector<Field> fields;
    std::vector<Section> children;
    // Rules across fields, run before the fields' ranges are checked (may be null); its line
    // in --describe.
    void (*rules)(const Section& s, const void* self, const Check& c) = nullptr;
    const char* rules_doc = nullptr;
};

// The checks' voice: fails naming the file, the YAML line of a field and the field.
class Check {
public:
    Check(const std::string& file, const std::map<std::string, int>& lines, std::string path)
        : file_(file), lines_(lines), path_(std::move(path))
    {
    }
    // The path of a key of this section ("oils.hydraulic_22.p_mpa").
    std::string key(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
    const std::string& path() const { return path_; }
    // Throws ConfigError "FILE:LINE: LABEL: MSG", the line of key (or of its list).
    [[noreturn]] void reject(const std::string& key, const std::string& label, const std::string& msg) const;
    [[noreturn]] void reject(const std::string& key, const std::string& msg) const { reject(key, key, msg); }
    // A number in its range: "1.3 is above 1", "0 is zero, must be > 0", ...
    void range(const std::string& key, const std::string& label, double v, const Range& r) const;
    void range(const std::string& key, double v, const Range& r) const { range(key, key, v, r); }
    bool has_line(const std::string& key) const { return lines_.count(key) != 0; }
    Check sub(const std::string& name) const { return Check(file_, lines_, key(name)); }

private:
    const std::string& file_;
    const std::map<std::string, int>& lines_;
    std::string path_;
};

// A number as messages print it (12 significant digits).
std::string fmt(double v);
// A choice's value at p (an enum of m.size bytes), and storing one.
int choice_value(const Member& m, const void* p);
void set_choice(const Member& m, void* p, int v);

// Reads `root` (parsed by the caller) into the struct `self` after the section
// `s`, recording the line of every field read in `lines`: unknown, missing and repeated
// fields, wrong types, non-finite numbers and integers beyond their range are errors naming
// `file`, the line and the field. Paths are relative to dir_of(file).
void read(const Section& s, const YAML::Node& root, void* self, const std::string& file,
          std::map<std::string, int>& lines);

// Every rule and range of `s` over `self` (after read(), or after edits in code).
void check(const Section& s, const void* self, const std::string& file, const std::map<std::string, int>& lines);

// The directory part of a path with its slash ("a/b.yaml" -> "a/"), "" for none.
std::string dir_of(const std::string& path);

// --describe: the schema as text (a line a key), JSON, a Markdown table or troff (man page).
// `defaults` is a default-constructed struct of the root (entries of map sections are made in
// it to read their defaults).
enum class Format : uint8_t { text, json, markdown, man };
std::string describe(const Section& root, void* defaults, Format f);
// Every key path of the schema, map entries as NAME ("bus.sync_period_s", "oils.NAME.p_mpa",
// "alarms.DEXTERITY_LOW.warning_m"), in --describe's order.
std::vector<std::string> key_paths(const Section& root);

} // namespace dexmon::config
