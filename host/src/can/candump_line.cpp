// The candump -l line grammar (candump_line.hpp): a fast path for the common shape and the
// general parser it falls back to.
#include "dexmon/can/candump_line.hpp"

#include <cstdint>
#include <cstring>

namespace dexmon::can {
namespace {

// Hex digit value by table (-1: not a hex digit): the parser's inner loop.
struct HexTable {
    int8_t v[256];
    constexpr HexTable() : v()
    {
        for (int c = 0; c < 256; ++c)
            v[c] = int8_t(c >= '0' && c <= '9'   ? c - '0'
                          : c >= 'a' && c <= 'f' ? c - 'a' + 10
                          : c >= 'A' && c <= 'F' ? c - 'A' + 10
                                                 : -1);
    }
};
constexpr HexTable kHex;
inline int hexval(char c) noexcept { return kHex.v[uint8_t(c)]; }

bool is_blank(char c) noexcept { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

// The decimal number in s[at, at + count), all digits; false if one is not.
bool fixed_digits(std::string_view s, size_t at, size_t count, int64_t& v) noexcept
{
    v = 0;
    for (size_t k = at; k < at + count; ++k) {
        const unsigned d = unsigned(s[k]) - '0';
        if (d > 9) return false;
        v = v * 10 + d;
    }
    return true;
}

// The shape candump -L and dexmon-sim write, `(1765000129.636300) can0 182#55550100FBFF22D3`
// (10 + 6 timestamp digits, one space each side of the interface, 11-bit id, no blanks
// around), read at fixed positions: false for any other line, which the general parser then
// takes. It accepts a subset of what that parser accepts, with the same frame (tests:
// test_candump_log_fast_path_equals_general), without the general parser's scan per field.
bool parse_common_line(std::string_view s, Frame& out) noexcept
{
    const size_t n = s.size();
    if (n < 26 || s[0] != '(' || s[11] != '.' || s[18] != ')' || s[19] != ' ') return false;
    int64_t sec, us;
    if (!fixed_digits(s, 1, 10, sec) || !fixed_digits(s, 12, 6, us)) return false;
    size_t i = 20;
    while (i < n && s[i] != ' ') {
        if (is_blank(s[i])) return false;
        ++i;
    }
    if (i == 20 || i - 20 > 15 || i + 5 > n) return false; // interface 1..15, " III#" after
    const int a = hexval(s[i + 1]), b = hexval(s[i + 2]), c = hexval(s[i + 3]);
    if ((a | b | c) < 0 || s[i + 4] != '#') return false;
    const uint32_t id = uint32_t(a) << 8 | uint32_t(b) << 4 | uint32_t(c);
    if (id > 0x7FF) return false;
    i += 5;
    const size_t nhex = n - i;
    if ((nhex & 1u) || nhex > 16) return false;
    uint8_t data[8] = {};
    for (size_t k = 0; k < nhex / 2; ++k) {
        const int hi = hexval(s[i + 2 * k]), lo = hexval(s[i + 2 * k + 1]);
        if ((hi | lo) < 0) return false;
        data[k] = uint8_t(hi << 4 | lo);
    }
    // field by field: a local Frame copied whole would be read back 16 bytes at a time right
    // after its byte stores, and stall on store forwarding
    out.id = id;
    out.dlc = uint8_t(nhex / 2);
    std::memcpy(out.data, data, sizeof data);
    out.is_error = false;
    out.is_extended = false;
    out.rx_us = sec * 1000000 + us;
    return true;
}
} // namespace

LineKind parse_candump_line(std::string_view s, Frame& out) noexcept
{
    return parse_common_line(s, out) ? LineKind::FRAME : parse_candump_line_general(s, out);
}

LineKind parse_candump_line_general(std::string_view s, Frame& out) noexcept
{
    if (s.size() > kMaxLineChars) return LineKind::MALFORMED;
    size_t e = s.size();
    while (e > 0 && is_blank(s[e - 1])) --e;
    size_t i = 0;
    while (i < e && is_blank(s[i])) ++i;
    if (i == e) return LineKind::IGNORED;

    // (SEC.FRAC)
    if (s[i] != '(') return LineKind::MALFORMED;
    ++i;
    int64_t sec = 0;
    size_t nd = 0;
    while (i < e && s[i] >= '0' && s[i] <= '9') {
        sec = sec * 10 + (s[i] - '0');
        ++i;
        if (++nd > 12) return LineKind::MALFORMED;
    }
    if (nd == 0 || i >= e || s[i] != '.') return LineKind::MALFORMED;
    ++i;
    int64_t frac = 0;
    size_t nf = 0;
    while (i < e && s[i] >= '0' && s[i] <= '9') {
        frac = frac * 10 + (s[i] - '0');
        ++i;
        if (++nf > 9) return LineKind::MALFORMED;
    }
    if (nf == 0 || i >= e || s[i] != ')') return LineKind::MALFORMED;
    ++i;
    for (size_t k = nf; k < 6; ++k) frac *= 10;
    for (size_t k = 6; k < nf; ++k) frac /= 10;
    // blank, IFACE, blank
    if (i >= e || s[i] != ' ') return LineKind::MALFORMED;
    while (i < e && s[i] == ' ') ++i;
    size_t ifs = i;
    while (i < e && !is_blank(s[i])) ++i;
    if (i == ifs || i - ifs > 15 || i >= e) return LineKind::MALFORMED;
    while (i < e && s[i] == ' ') ++i;
    // ID#
    size_t ids = i;
    uint32_t id = 0;
    while (i < e && s[i] != '#') {
        int v = hexval(s[i]);
        if (v < 0) return LineKind::MALFORMED;
        id = (id << 4) | uint32_t(v);
        ++i;
        if (i - ids > 8) return LineKind::MALFORMED;
    }
    size_t idlen = i - ids;
    if (i >= e || (idlen != 3 && idlen != 8)) return LineKind::MALFORMED;
    ++i;                                                                                  // '#'
    if (i < e && (s[i] == '#' || s[i] == 'R' || s[i] == 'r')) return LineKind::MALFORMED; // FD, RTR
    Frame f;
    if (idlen == 3) {
        if (id > 0x7FF) return LineKind::MALFORMED;
    } else if (id & 0x20000000u) {
        f.is_error = true;
        id &= 0x1FFFFFFFu;
    } else {
        if (id & 0xC0000000u) return LineKind::MALFORMED;
        f.is_extended = true;
    }
    size_t hs = i;
    while (i < e && hexval(s[i]) >= 0) ++i;
    size_t nhex = i - hs;
    if (i != e || (nhex & 1u) || nhex > 16) return LineKind::MALFORMED;
    f.id = id;
    f.dlc = uint8_t(nhex / 2);
    for (size_t b = 0; b < f.dlc; ++b) f.data[b] = uint8_t(hexval(s[hs + 2 * b]) << 4 | hexval(s[hs + 2 * b + 1]));
    f.rx_us = sec * 1000000 + frac;
    out = f;
    return LineKind::FRAME;
}

} // namespace dexmon::can
