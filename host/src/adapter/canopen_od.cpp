// A CANopen EDS/DCF read into objects and TPDOs (canopen_od.hpp).
#include "dexmon/adapter/canopen_od.hpp"

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>

#include "dexmon/util/config_error.hpp"

namespace dexmon::adapter {
namespace {

std::string trim(const std::string& s)
{
    size_t a = 0, b = s.size();
    while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
    while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
    return s.substr(a, b - a);
}

std::string lower(std::string s)
{
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

bool number(const std::string& s, int64_t& out)
{
    if (s.empty()) return false;
    errno = 0;
    char* end = nullptr;
    const long long v = std::strtoll(s.c_str(), &end, 0);
    if (errno != 0 || *end != '\0') return false;
    out = v;
    return true;
}

// "6064" -> (0x6064, 0), "1800sub1" -> (0x1800, 1); false for a section of no object.
bool object_section(const std::string& name, uint16_t& index, uint8_t& sub, bool& is_sub)
{
    const std::string n = lower(name);
    if (n.size() < 4) return false;
    for (size_t i = 0; i < 4; ++i)
        if (!std::isxdigit(static_cast<unsigned char>(n[i]))) return false;
    index = uint16_t(std::strtoul(n.substr(0, 4).c_str(), nullptr, 16));
    sub = 0;
    is_sub = n.size() > 4;
    if (!is_sub) return true;
    if (n.compare(4, 3, "sub") != 0 || n.size() == 7 || n.size() > 9) return false;
    for (size_t i = 7; i < n.size(); ++i)
        if (!std::isxdigit(static_cast<unsigned char>(n[i]))) return false;
    sub = uint8_t(std::strtoul(n.substr(7).c_str(), nullptr, 16));
    return true;
}

bool signed_type(uint16_t t) { return t == 0x2 || t == 0x3 || t == 0x4 || (t >= 0x10 && t <= 0x15); }
bool float_type(uint16_t t) { return t == 0x8 || t == 0x11; }

// The bits of a basic data type, 0 for one a PDO cannot carry here (strings, domains).
int type_bits(uint16_t t)
{
    switch (t) {
    case 0x1: return 1; // BOOLEAN
    case 0x2:
    case 0x5: return 8; // INTEGER8, UNSIGNED8
    case 0x3:
    case 0x6: return 16; // INTEGER16, UNSIGNED16
    case 0x10:
    case 0x16: return 24; // INTEGER24, UNSIGNED24
    case 0x4:
    case 0x7:
    case 0x8: return 32; // INTEGER32, UNSIGNED32, REAL32
    case 0x12:
    case 0x18: return 40;
    case 0x13:
    case 0x19: return 48;
    case 0x14:
    case 0x1A: return 56;
    case 0x15:
    case 0x1B:
    case 0x11: return 64; // INTEGER64, UNSIGNED64, REAL64
    default: return 0;
    }
}

} // namespace

ObjectDictionary::ObjectDictionary(const std::string& path, int node_id) : path_(path), node_id_(node_id)
{
    read(util::read_regular<ConfigError>(path, kCanopenFile));
    if (node_id_ < 1 || node_id_ > 127)
        throw ConfigError(path_ + ": no node id (neither [DeviceComissioning] NodeID 1..127 nor node_id in the YAML)");
    read_tpdos();
}

void ObjectDictionary::read(const std::string& text)
{
    std::string section;
    OdObject* obj = nullptr;
    bool commissioning = false;
    int line_no = 0;
    size_t pos = 0;
    while (pos <= text.size()) {
        size_t eol = text.find('\n', pos);
        if (eol == std::string::npos) eol = text.size();
        const std::string line = trim(text.substr(pos, eol - pos));
        pos = eol + 1;
        ++line_no;
        if (line.empty() || line[0] == ';' || line[0] == '#') continue;
        const std::string at = path_ + ":" + std::to_string(line_no) + ": ";
        if (line[0] == '[') {
            if (line.back() != ']') throw ConfigError(at + "'" + line + "' is not a [section]");
            section = trim(line.substr(1, line.size() - 2));
            uint16_t index = 0;
            uint8_t sub = 0;
            bool is_sub = false;
            obj = nullptr;
            commissioning = lower(section) == "devicecomissioning";
            if (object_section(section, index, sub, is_sub) && (is_sub || !objects_.count(key(index, 0)))) {
                obj = &objects_[key(index, sub)];
                *obj = OdObject{};
                obj->line = line_no;
            }
            continue;
        }
        const size_t eq = line.find('=');
        if (eq == std::string::npos) throw ConfigError(at + "'" + line + "' is neither [section] nor key=value");
        const std::string k = lower(trim(line.substr(0, eq))), v = trim(line.substr(eq + 1));
        if (commissioning && k == "nodeid" && node_id_ == 0) {
            int64_t n = 0;
            if (!number(v, n) || n < 1 || n > 127) throw ConfigError(at + "NodeID '" + v + "' is not 1..127");
            node_id_ = int(n);
        }
        if (!obj) continue;
        if (k == "datatype") {
            int64_t t = 0;
            if (!number(v, t) || t < 0 || t > 0xFFFF) throw ConfigError(at + "DataType '" + v + "' is not a type");
            obj->datatype = uint16_t(t);
        } else if (k == "parametervalue" || (k == "defaultvalue" && obj->value.empty())) {
            obj->value = v;
        }
    }
}

std::string ObjectDictionary::where(uint16_t index, uint8_t sub) const
{
    char name[32];
    std::snprintf(name, sizeof name, "0x%04X sub %u", index, unsigned(sub));
    const auto it = objects_.find(key(index, sub));
    return path_ + (it == objects_.end() ? "" : ":" + std::to_string(it->second.line)) + ": object " + name;
}

int64_t ObjectDictionary::integer(uint16_t index, uint8_t sub, const char* for_what) const
{
    const auto it = objects_.find(key(index, sub));
    if (it == objects_.end()) throw ConfigError(where(index, sub) + " (" + for_what + ") is not in the file");
    std::string v = it->second.value;
    int64_t add = 0;
    const size_t n = lower(v).find("$nodeid");
    if (n != std::string::npos) {
        v = trim(v.erase(n, 7));
        if (!v.empty() && v.front() == '+') v = trim(v.substr(1));
        if (!v.empty() && v.back() == '+') v = trim(v.substr(0, v.size() - 1));
        add = node_id_;
        if (v.empty()) v = "0";
    }
    int64_t out = 0;
    if (!number(v, out))
        throw ConfigError(where(index, sub) + " (" + for_what + "): value '" + it->second.value + "' is not a number");
    return out + add;
}

void ObjectDictionary::read_tpdos()
{
    for (int k = 0; k < 512; ++k) {
        const uint16_t comm = uint16_t(0x1800 + k), mapping = uint16_t(0x1A00 + k);
        if (!has(comm, 1) || !has(mapping, 0)) continue;
        Tpdo p;
        p.number = k + 1;
        const int64_t cob = integer(comm, 1, "the TPDO's COB-ID");
        if (cob & (int64_t(1) << 31)) continue; // not valid
        if (cob & (int64_t(1) << 29)) throw ConfigError(where(comm, 1) + ": a 29-bit COB-ID is not read here");
        p.cob_id = uint32_t(cob & 0x7FF);
        p.transmission = uint8_t(has(comm, 2) ? integer(comm, 2, "the TPDO's transmission type") : 254);
        const int64_t count = integer(mapping, 0, "the number of mapped objects");
        if (count < 0 || count > 64) throw ConfigError(where(mapping, 0) + ": " + std::to_string(count) + " objects");
        int offset = 0;
        for (int i = 1; i <= count; ++i) {
            const uint32_t m = uint32_t(integer(mapping, uint8_t(i), "a mapped object"));
            PdoEntry e;
            e.index = uint16_t(m >> 16);
            e.sub = uint8_t(m >> 8);
            e.bits = uint8_t(m);
            e.offset = uint16_t(offset);
            offset += e.bits;
            if (offset > 64) throw ConfigError(where(mapping, uint8_t(i)) + ": the mapping is longer than 8 bytes");
            if (e.index >= 1 && e.index <= 7) { // dummy mapping (CiA 301)
                p.map.push_back(e);
                continue;
            }
            const auto it = objects_.find(key(e.index, e.sub));
            if (it == objects_.end()) {
                char name[24];
                std::snprintf(name, sizeof name, "0x%04X sub %u", e.index, unsigned(e.sub));
                throw ConfigError(where(mapping, uint8_t(i)) + " maps object " + name + ", which is not in the file");
            }
            const int tb = type_bits(it->second.datatype);
            if (tb == 0 || e.bits == 0 || e.bits > tb)
                throw ConfigError(where(mapping, uint8_t(i)) + " maps " + std::to_string(e.bits) +
                                  " bits of an object of " + std::to_string(tb) + " bits (DataType " +
                                  std::to_string(it->second.datatype) + ")");
            e.is_signed = signed_type(it->second.datatype);
            e.is_float = float_type(it->second.datatype) && e.bits == tb;
            p.map.push_back(e);
        }
        p.bytes = (offset + 7) / 8;
        tpdos_.push_back(std::move(p));
    }
}

} // namespace dexmon::adapter
