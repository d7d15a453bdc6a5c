// Test tool of the DBC reader (tests/py/test_dbc_reader.py): `dxm_dbc_decode FILE` prints one
// JSON line per message of FILE as read (`M {...}`), then decodes each stdin line
// `HEXID EXTENDED(0|1) HEXDATA` into `D {...}` (raw integers exact, physical values as C99 hex
// floats). A file the reader refuses: its error on stderr, exit status 2.
#include <cinttypes>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "dexmon/adapter/dbc.hpp"

using namespace dexmon::adapter;

namespace {

std::string quoted(const std::string& s)
{
    std::string out = "\"";
    for (const char c : s) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if ((unsigned char)c < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", unsigned(c));
            out += buf;
        } else {
            out += c;
        }
    }
    return out + "\"";
}

std::string hexfloat(double v)
{
    char buf[40];
    std::snprintf(buf, sizeof buf, "\"%a\"", v);
    return buf;
}

std::string strings(const std::vector<std::string>& v)
{
    std::string out = "[";
    for (size_t i = 0; i < v.size(); ++i) out += (i ? "," : "") + quoted(v[i]);
    return out + "]";
}

std::string ranges(const std::vector<DbcMuxRange>& v)
{
    std::string out = "[";
    for (size_t i = 0; i < v.size(); ++i)
        out += (i ? ",[" : "[") + std::to_string(v[i].lo) + "," + std::to_string(v[i].hi) + "]";
    return out + "]";
}

std::string signal_json(const DbcMessage& m, const DbcSignal& s)
{
    static const char* types[] = {"unsigned", "signed", "float32", "float64"};
    std::string names = "[";
    for (size_t i = 0; i < s.value_names.size(); ++i)
        names += (i ? ",[" : "[") + std::to_string(s.value_names[i].value) + "," + quoted(s.value_names[i].name) + "]";
    names += "]";
    return "{\"name\":" + quoted(s.name) + ",\"start\":" + std::to_string(s.start_bit) +
           ",\"length\":" + std::to_string(s.length_bits) +
           ",\"big_endian\":" + (s.byte_order == ByteOrder::kBigEndian ? "true" : "false") + ",\"type\":\"" +
           types[int(s.type)] + "\",\"factor\":" + hexfloat(s.factor) + ",\"offset\":" + hexfloat(s.offset) +
           ",\"has_range\":" + (s.has_range ? "true" : "false") + ",\"minimum\":" + hexfloat(s.minimum) +
           ",\"maximum\":" + hexfloat(s.maximum) + ",\"unit\":" + quoted(s.unit) +
           ",\"receivers\":" + strings(s.receivers) + ",\"comment\":" + quoted(s.comment) +
           ",\"value_names\":" + names + ",\"is_multiplexer\":" + (s.is_multiplexer ? "true" : "false") +
           ",\"multiplexer\":" +
           (s.multiplexer < 0 ? std::string("null") : quoted(m.signals[size_t(s.multiplexer)].name)) +
           ",\"multiplexer_values\":" + ranges(s.multiplexer_values) + "}";
}

void describe(const DbcMessage& m)
{
    std::string sigs = "[";
    for (size_t i = 0; i < m.signals.size(); ++i) sigs += (i ? "," : "") + signal_json(m, m.signals[i]);
    sigs += "]";
    char cycle[40] = "null";
    if (m.cycle_time_ms) std::snprintf(cycle, sizeof cycle, "\"%a\"", *m.cycle_time_ms);
    std::cout << "M {\"id\":" << m.id << ",\"extended\":" << (m.extended ? "true" : "false")
              << ",\"name\":" << quoted(m.name) << ",\"length\":" << int(m.length_bytes)
              << ",\"senders\":" << strings(m.senders) << ",\"comment\":" << quoted(m.comment)
              << ",\"cycle_time_ms\":" << cycle << ",\"signals\":" << sigs << "}\n";
}

// `HEXID EXT HEXDATA` -> `D {"status": ..., "values": [[raw, "physical"] or null, ...]}`
bool decode_line(const DbcDatabase& db, const std::string& line)
{
    unsigned id = 0, ext = 0;
    std::string hex;
    std::istringstream in(line);
    if (!(in >> std::hex >> id >> std::dec >> ext)) return false;
    in >> hex;
    const DbcMessage* m = db.find(id, ext != 0);
    if (!m || hex.size() % 2 || hex.size() > 2 * kMaxFrameBytes) return false;
    uint8_t data[kMaxFrameBytes] = {};
    const size_t len = hex.size() / 2;
    for (size_t i = 0; i < len; ++i) data[i] = uint8_t(std::stoul(hex.substr(2 * i, 2), nullptr, 16));
    std::vector<DbcValue> out(m->signals.size());
    static const char* status[] = {"ok", "short_frame", "unknown_multiplexer_value"};
    const DecodeStatus st = decode(*m, data, len, out.data());
    std::string values = "[";
    for (size_t i = 0; i < out.size(); ++i) {
        values += i ? "," : "";
        if (!out[i].present) {
            values += "null";
            continue;
        }
        const __int128 raw = raw_integer(m->signals[i], out[i]);
        const std::string* name = value_name(m->signals[i], out[i]);
        char buf[48];
        if (raw < 0)
            std::snprintf(buf, sizeof buf, "%" PRId64, int64_t(raw));
        else
            std::snprintf(buf, sizeof buf, "%" PRIu64, uint64_t(raw));
        values +=
            std::string("[") + buf + "," + hexfloat(out[i].physical) + "," + (name ? quoted(*name) : "null") + "]";
    }
    std::cout << "D {\"status\":\"" << status[int(st)] << "\",\"values\":" << values << "]}\n";
    return true;
}

} // namespace

int main(int argc, char** argv)
{
    if (argc != 2) {
        std::fprintf(stderr, "usage: dxm_dbc_decode FILE.dbc < 'HEXID EXTENDED HEXDATA' lines\n");
        return 64;
    }
    DbcDatabase db;
    try {
        db = read_dbc(argv[1]);
    } catch (const dexmon::ConfigError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
    }
    for (const DbcMessage& m : db.messages) describe(m);
    std::cout << "READY\n";
    std::string line;
    while (std::getline(std::cin, line))
        if (!decode_line(db, line)) {
            std::fprintf(stderr, "bad input line: %s\n", line.c_str());
            return 65;
        }
    return 0;
}
