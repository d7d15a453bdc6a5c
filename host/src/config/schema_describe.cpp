// --describe (schema.hpp): the schema as text, JSON, a Markdown table or a man page, each
// from the same rows (key, type, range, unit, default, doc) in the same order.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <sstream>

#include "dexmon/config/schema.hpp"

namespace dexmon::config {
namespace {

// One line of the description: a section (kind "section") or a field.
struct Row {
    std::string key, type, range, unit, value, doc;
    bool section = false;
};

std::string names_of(const std::vector<Name>& names, const char* sep)
{
    std::string s;
    for (size_t i = 0; i < names.size(); ++i) s += (i ? sep : "") + std::string(names[i].name);
    return s;
}

std::string type_of(const Field& f)
{
    switch (f.m.kind) {
    case Kind::number: return "number";
    case Kind::integer: return "integer";
    case Kind::boolean: return "true | false";
    case Kind::text: return "text";
    case Kind::path: return "file";
    case Kind::path_or_none: return "file or \"\"";
    case Kind::choice: return names_of(f.names, " | ");
    case Kind::flags: return "list of " + names_of(f.names, ", ");
    case Kind::joints:
    case Kind::opt_joints: return "6 numbers (joints 1..6)";
    case Kind::joint_signs: return "6 of +1 | -1 (joints 1..6)";
    case Kind::numbers: return "list of numbers";
    case Kind::pair: return "[min, max]";
    }
    return "?";
}

std::string range_of(const Field& f)
{
    std::string s;
    const Range& r = f.range;
    if (f.m.kind == Kind::integer) {
        s = std::to_string((long long)r.lo) + ".." + std::to_string((long long)r.hi);
    } else if (f.m.kind == Kind::number || f.m.kind == Kind::joints || f.m.kind == Kind::opt_joints ||
               f.m.kind == Kind::numbers || f.m.kind == Kind::pair) {
        const bool lo = std::isfinite(r.lo), hi = std::isfinite(r.hi);
        if (lo && hi)
            s = (r.lo_open ? "(" : "[") + fmt(r.lo) + ", " + fmt(r.hi) + "]";
        else if (lo)
            s = (r.lo_open ? "> " : ">= ") + fmt(r.lo);
        else if (hi)
            s = "<= " + fmt(r.hi);
    }
    if (f.range_note) s += (s.empty() ? "" : ", ") + std::string(f.range_note);
    return s;
}

std::string list_of(const double* v, size_t n)
{
    std::string s = "[";
    for (size_t i = 0; i < n; ++i) s += (i ? ", " : "") + fmt(v[i]);
    return s + "]";
}

// The default a row stands at when it is absent (its struct's initial value).
std::string value_of(const Field& f, void* self)
{
    const void* p = f.m.at(self);
    switch (f.m.kind) {
    case Kind::number: return fmt(*static_cast<const double*>(p));
    case Kind::integer: return std::to_string(*static_cast<const int*>(p));
    case Kind::boolean: return *static_cast<const bool*>(p) ? "true" : "false";
    case Kind::text:
    case Kind::path:
    case Kind::path_or_none: return "\"" + *static_cast<const std::string*>(p) + "\"";
    case Kind::choice: {
        const int v = choice_value(f.m, p);
        for (const Name& n : f.names)
            if (n.value == v) return n.name;
        return "?";
    }
    case Kind::flags: {
        std::string s;
        for (const Name& n : f.names)
            if (*static_cast<const uint8_t*>(p) & n.value) s += (s.empty() ? "" : ", ") + std::string(n.name);
        return "[" + s + "]";
    }
    case Kind::joints: return list_of(static_cast<const Arr6*>(p)->data(), kJoints);
    case Kind::opt_joints: {
        const auto& o = *static_cast<const std::optional<Arr6>*>(p);
        return o ? list_of(o->data(), kJoints) : "none (the URDF's)";
    }
    case Kind::joint_signs: {
        const auto& a = *static_cast<const std::array<int, kJoints>*>(p);
        std::string s = "[";
        for (int j = 0; j < kJoints; ++j) s += (j ? ", " : "") + std::to_string(a[size_t(j)]);
        return s + "]";
    }
    case Kind::numbers: {
        const auto& v = *static_cast<const std::vector<double>*>(p);
        return list_of(v.data(), v.size());
    }
    case Kind::pair: return list_of(static_cast<const std::array<double, 2>*>(p)->data(), 2);
    }
    return "?";
}

std::string join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

void rows_of(const Section& s, void* self, const std::string& path, std::vector<Row>& out)
{
    if (!path.empty()) {
        Row r;
        r.key = path;
        r.section = true;
        r.type = s.presence == Section::Presence::map ? "section per NAME" : "section";
        r.value = s.presence == Section::Presence::optional ? "optional" : "required";
        r.doc = s.doc;
        if (s.rules_doc) r.doc += std::string(r.doc.empty() ? "" : "; ") + s.rules_doc;
        out.push_back(r);
    }
    for (const Field& f : s.fields) {
        Row r;
        r.key = join(path, f.key);
        r.type = type_of(f);
        r.range = range_of(f);
        r.unit = f.unit;
        r.value = f.optional ? value_of(f, self) : "required";
        r.doc = f.doc;
        out.push_back(r);
    }
    for (const Section& c : s.children) {
        const bool map = c.presence == Section::Presence::map;
        rows_of(c, c.at(self, map ? "NAME" : c.name), join(path, map ? c.name + ".NAME" : c.name), out);
    }
}

std::string json_string(const std::string& s)
{
    std::string o = "\"";
    for (unsigned char ch : s) {
        if (ch == '"' || ch == '\\')
            o += '\\', o += char(ch);
        else if (ch < 0x20) {
            char b[8];
            std::snprintf(b, sizeof b, "\\u%04x", ch);
            o += b;
        } else
            o += char(ch);
    }
    return o + "\"";
}

std::string md(const std::string& s) // a Markdown table cell
{
    std::string o;
    for (char ch : s) o += ch == '|' ? std::string("\\|") : std::string(1, ch);
    return o;
}

std::string troff(const std::string& s) // text of a man page line
{
    std::string o;
    for (char ch : s) o += ch == '\\' ? std::string("\\e") : ch == '-' ? std::string("\\-") : std::string(1, ch);
    if (!o.empty() && (o[0] == '.' || o[0] == '\'')) o = "\\&" + o;
    return o;
}

// One aligned block per section: the section's line, then a line per key (its last part).
std::string text_of(const std::vector<Row>& rows)
{
    std::ostringstream o;
    for (size_t i = 0; i < rows.size();) {
        size_t end = i + 1;
        while (end < rows.size() && !rows[end].section) ++end;
        const size_t first = rows[i].section ? i + 1 : i;
        if (rows[i].section)
            o << "\n" << rows[i].key << " (" << rows[i].type << ", " << rows[i].value << "): " << rows[i].doc << "\n";
        else
            o << "(top level)\n";
        size_t w[4] = {0, 0, 0, 0};
        std::vector<std::array<std::string, 4>> cells;
        for (size_t k = first; k < end; ++k) {
            const Row& r = rows[k];
            const std::string range =
                r.range + (r.unit.empty() || r.unit == "1" ? "" : (r.range.empty() ? "" : " ") + r.unit);
            cells.push_back({r.key.substr(r.key.rfind('.') == std::string::npos ? 0 : r.key.rfind('.') + 1), r.type,
                             range, r.value == "required" ? r.value : "= " + r.value});
            for (int c = 0; c < 4; ++c) w[c] = std::max(w[c], cells.back()[size_t(c)].size());
        }
        for (size_t k = first; k < end; ++k) {
            const auto& c = cells[k - first];
            o << "  ";
            for (int j = 0; j < 4; ++j) o << c[size_t(j)] << std::string(w[j] - c[size_t(j)].size() + 2, ' ');
            o << rows[k].doc << "\n";
        }
        i = end;
    }
    return o.str();
}

std::string json_of(const std::vector<Row>& rows)
{
    std::ostringstream o;
    o << "[";
    for (size_t i = 0; i < rows.size(); ++i) {
        const Row& r = rows[i];
        o << (i ? ",\n " : "\n ") << "{\"key\": " << json_string(r.key)
          << ", \"section\": " << (r.section ? "true" : "false") << ", \"type\": " << json_string(r.type)
          << ", \"range\": " << json_string(r.range) << ", \"unit\": " << json_string(r.unit)
          << ", \"required\": " << (r.value == "required" ? "true" : "false")
          << ", \"default\": " << (r.value == "required" ? "null" : json_string(r.value))
          << ", \"doc\": " << json_string(r.doc) << "}";
    }
    o << "\n]\n";
    return o.str();
}

std::string markdown_of(const std::vector<Row>& rows)
{
    std::ostringstream o;
    o << "| key | type | range | unit | default | meaning |\n|---|---|---|---|---|---|\n";
    for (const Row& r : rows) {
        if (r.section)
            o << "| **`" << r.key << "`** | " << md(r.type) << " | | | " << r.value << " | " << md(r.doc) << " |\n";
        else
            o << "| `" << r.key << "` | " << md(r.type) << " | " << md(r.range) << " | " << md(r.unit) << " | "
              << md(r.value) << " | " << md(r.doc) << " |\n";
    }
    return o.str();
}

std::string man_of(const std::vector<Row>& rows)
{
    std::ostringstream o;
    o << ".TH DEXMON.YAML 5 \"\" \"dexmon\" \"File formats\"\n"
         ".SH NAME\ndexmon.yaml \\- configuration of dexmond and dexmon\n"
         ".SH DESCRIPTION\nOne YAML document. Every key below is required unless it has a default; an unknown, "
         "missing or repeated key, a value of the wrong type or outside its range is an error naming the file, "
         "the line and the key, and the programs exit 2. Units are SI unless the key's name says otherwise; "
         "per-joint lists hold joint 1 first. "
         "\\fBdexmon config \\-\\-describe\\fR prints the same table, "
         "\\fBdexmon config \\-\\-check\\fR \\fIFILE\\fR checks a file.\n"
         ".SH KEYS\n";
    for (const Row& r : rows) {
        if (r.section) {
            o << ".SS " << troff(r.key) << "\n"
              << troff(r.type + ", " + r.value + (r.doc.empty() ? "" : ". " + r.doc)) << "\n";
            continue;
        }
        std::string what = r.type;
        if (!r.range.empty()) what += ", " + r.range;
        if (!r.unit.empty()) what += " " + r.unit;
        what += r.value == "required" ? ", required" : ", default " + r.value;
        o << ".TP\n.B " << troff(r.key) << "\n" << troff(what) << ".\n" << troff(r.doc) << "\n";
    }
    o << ".SH SEE ALSO\n.BR dexmond (8),\n.BR dexmon (1)\n";
    return o.str();
}

} // namespace

std::string describe(const Section& root, void* defaults, Format f)
{
    std::vector<Row> rows;
    rows_of(root, root.at(defaults, root.name), "", rows);
    switch (f) {
    case Format::text: return text_of(rows);
    case Format::json: return json_of(rows);
    case Format::markdown: return markdown_of(rows);
    case Format::man: return man_of(rows);
    }
    return "";
}

std::vector<std::string> key_paths(const Section& root)
{
    std::vector<std::string> keys;
    struct Walk {
        static void run(const Section& s, const std::string& path, std::vector<std::string>& out)
        {
            for (const Field& f : s.fields) out.push_back(join(path, f.key));
            for (const Section& c : s.children)
                run(c, join(path, c.presence == Section::Presence::map ? c.name + ".NAME" : c.name), out);
        }
    };
    Walk::run(root, "", keys);
    return keys;
}

} // namespace dexmon::config
