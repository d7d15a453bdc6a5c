// The candump -l line grammar (candump_line.hpp): a fast path for the common shape and the
// general parser it falls back to.
#include "dexmon/can/candump_line.hpp"

#include <algorithm>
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
bool is_ws(char c) noexcept { return c == ' ' || c == '\t'; }
bool is_direction(char c) noexcept { return c == 'R' || c == 'T' || c == 'r' || c == 't'; }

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
// (10 + 6 timestamp digits, one space each side of the interface, an 11-bit or 8-digit 29-bit
// id, no blanks around), and python-can's, the same with ` R` or ` T` after the data, read at
// fixed positions: false for any other line, which the general parser then takes. It accepts
// a subset of what that parser accepts, with the same frame (tests:
// test_candump_log_fast_path_equals_general), without the general parser's scan per field.
// The 29-bit id and the direction are taken where the 11-bit shape fails, so that shape costs
// what it did without them. kDirection: a direction may still follow the data.
template <bool kDirection> bool parse_common_line(std::string_view s, Frame& out) noexcept;

// ` R` or ` T` at the end of s after a non-blank: s without it, the common shape again.
[[gnu::cold, gnu::noinline]] bool common_line_with_direction(std::string_view s, Frame& out) noexcept
{
    const size_t n = s.size();
    if (n < 3 || s[n - 2] != ' ' || (s[n - 1] != 'R' && s[n - 1] != 'T') || s[n - 3] == ' ') return false;
    return parse_common_line<false>(s.substr(0, n - 2), out);
}

// The common shape's data from s[i] to its end, and the frame out.
template <bool kDirection>
[[gnu::always_inline]] inline bool common_data(std::string_view s, size_t i, uint32_t id, bool extended, int64_t rx_us,
                                               Frame& out) noexcept
{
    const size_t nhex = s.size() - i;
    if ((nhex & 1u) || nhex > 16) return kDirection && common_line_with_direction(s, out);
    uint8_t data[8] = {};
    for (size_t k = 0; k < nhex / 2; ++k) {
        const int hi = hexval(s[i + 2 * k]), lo = hexval(s[i + 2 * k + 1]);
        if ((hi | lo) < 0) return kDirection && common_line_with_direction(s, out);
        data[k] = uint8_t(hi << 4 | lo);
    }
    // field by field: a local Frame copied whole would be read back 16 bytes at a time right
    // after its byte stores, and stall on store forwarding
    out.id = id;
    out.dlc = uint8_t(nhex / 2);
    std::memcpy(out.data, data, sizeof data);
    out.is_error = false;
    out.is_extended = extended;
    out.format = FrameFormat::CLASSIC;
    out.rx_us = rx_us;
    return true;
}

template <bool kDirection> bool parse_common_line(std::string_view s, Frame& out) noexcept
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
    if ((a | b | c) < 0) return false;
    uint32_t id = uint32_t(a) << 8 | uint32_t(b) << 4 | uint32_t(c);
    const int64_t rx_us = sec * 1000000 + us;
    if (s[i + 4] != '#') { // " IIIIIIII#": 29-bit; error frames and bits 30, 31 go to the general parser
        if (i + 10 > n || s[i + 9] != '#') return false;
        for (size_t k = 4; k < 9; ++k) {
            const int d = hexval(s[i + k]);
            if (d < 0) return false;
            id = id << 4 | uint32_t(d);
        }
        return id < 0x20000000u && common_data<kDirection>(s, i + 10, id, true, rx_us, out);
    }
    return id <= 0x7FF && common_data<kDirection>(s, i + 5, id, false, rx_us, out);
}

// The general parser's fields, each from s[i] on (up to e, the end without trailing blanks),
// moving i past what it read; false if the field is not there.

// `(SEC.FRAC)` -> microseconds.
bool read_stamp(std::string_view s, size_t& i, size_t e, int64_t& rx_us) noexcept
{
    if (s[i] != '(') return false;
    ++i;
    int64_t sec = 0, frac = 0;
    size_t nd = 0, nf = 0;
    for (; i < e && s[i] >= '0' && s[i] <= '9'; ++i) {
        sec = sec * 10 + (s[i] - '0');
        if (++nd > 12) return false;
    }
    if (nd == 0 || i >= e || s[i] != '.') return false;
    for (++i; i < e && s[i] >= '0' && s[i] <= '9'; ++i) {
        frac = frac * 10 + (s[i] - '0');
        if (++nf > 9) return false;
    }
    if (nf == 0 || i >= e || s[i] != ')') return false;
    ++i;
    for (size_t k = nf; k < 6; ++k) frac *= 10;
    for (size_t k = 6; k < nf; ++k) frac /= 10;
    rx_us = sec * 1000000 + frac;
    return true;
}

// One or more spaces or tabs.
bool skip_ws(std::string_view s, size_t& i, size_t e) noexcept
{
    const size_t from = i;
    while (i < e && is_ws(s[i])) ++i;
    return i > from;
}

// The interface: 1..kMaxIfaceChars non-blank characters.
bool skip_iface(std::string_view s, size_t& i, size_t e) noexcept
{
    const size_t from = i;
    while (i < e && !is_blank(s[i])) ++i;
    return i > from && i - from <= kMaxIfaceChars;
}

// Hex byte pairs up to the first non-hex character: at most max_bytes of them, the first 8
// into f.data and f.dlc; their number, -1 if odd or too many.
int read_data(std::string_view s, size_t& i, size_t e, size_t max_bytes, Frame& f) noexcept
{
    const size_t from = i;
    while (i < e && hexval(s[i]) >= 0) ++i;
    const size_t nhex = i - from;
    if ((nhex & 1u) || nhex > 2 * max_bytes) return -1;
    const size_t keep = std::min(nhex / 2, sizeof f.data);
    for (size_t b = 0; b < keep; ++b) f.data[b] = uint8_t(hexval(s[from + 2 * b]) << 4 | hexval(s[from + 2 * b + 1]));
    f.dlc = uint8_t(keep);
    return int(nhex / 2);
}

// `_X`: a classic frame's raw DLC 9..F.
bool read_raw_dlc(std::string_view s, size_t& i, size_t e) noexcept
{
    if (i + 1 >= e || s[i] != '_' || hexval(s[i + 1]) < 9) return false;
    i += 2;
    return true;
}

// After ID#: `R[LEN[_X]]`, `#FLAGS DATA{0..64}` or `DATA{0..8}[_X]`.
bool read_body(std::string_view s, size_t& i, size_t e, Frame& f) noexcept
{
    if (i < e && (s[i] == 'R' || s[i] == 'r')) {
        f.format = FrameFormat::REMOTE;
        if (++i < e && s[i] >= '0' && s[i] <= '8') f.dlc = uint8_t(s[i++] - '0');
        return f.dlc != 8 || i == e || s[i] != '_' || read_raw_dlc(s, i, e);
    }
    if (i < e && s[i] == '#') {
        f.format = FrameFormat::FD;
        if (i + 1 >= e || hexval(s[i + 1]) < 0) return false;
        i += 2;
        return read_data(s, i, e, 64, f) >= 0;
    }
    const int n = read_data(s, i, e, 8, f);
    return n >= 0 && (n != 8 || i == e || s[i] != '_' || read_raw_dlc(s, i, e));
}

// After XLID#: `FF:SS:AAAAAAAA#DATA{0..2048}`, the id the priority in the XLID's last 3 digits.
bool read_xl(std::string_view s, size_t& i, size_t e, uint32_t xlid, Frame& f) noexcept
{
    static constexpr char kShape[] = "hh:hh:hhhhhhhh#";
    constexpr size_t n = sizeof kShape - 1;
    if (e - i < n || (xlid & 0xFFFu) > 0x7FF) return false;
    for (size_t k = 0; k < n; ++k)
        if (kShape[k] == 'h' ? hexval(s[i + k]) < 0 : s[i + k] != kShape[k]) return false;
    i += n;
    f.id = xlid & 0x7FFu;
    f.format = FrameFormat::XL;
    return read_data(s, i, e, 2048, f) >= 0;
}

// ID (3..8 hex digits) -> f.id, is_extended, is_error.
bool set_id(uint32_t v, size_t digits, Frame& f) noexcept
{
    if (digits < 3) return false;
    if (digits == 3) {
        f.id = v;
        return v <= 0x7FF;
    }
    if ((v & 0xE0000000u) == 0x20000000u) { // 8 digits with CAN_ERR_FLAG
        f.is_error = true;
        f.id = v & 0x1FFFFFFFu;
        return true;
    }
    f.is_extended = true;
    f.id = v;
    return v < 0x20000000u;
}

// `ID#BODY` or `XLID#XLHDR#DATA`.
bool read_frame(std::string_view s, size_t& i, size_t e, Frame& f) noexcept
{
    const size_t from = i;
    uint32_t v = 0;
    for (; i < e && i - from < 8 && hexval(s[i]) >= 0; ++i) v = v << 4 | uint32_t(hexval(s[i]));
    const size_t digits = i - from;
    if (i >= e || s[i] != '#') return false;
    ++i;
    if (digits == 5 && i + 2 < e && s[i + 2] == ':') return read_xl(s, i, e, v, f);
    return set_id(v, digits, f) && read_body(s, i, e, f);
}

// The end of the line, or blanks and a direction letter.
bool read_direction(std::string_view s, size_t& i, size_t e) noexcept
{
    if (i == e) return true;
    return skip_ws(s, i, e) && i + 1 == e && is_direction(s[i]);
}

} // namespace

LineKind parse_candump_line(std::string_view s, Frame& out) noexcept
{
    return parse_common_line<true>(s, out) ? LineKind::FRAME : parse_candump_line_general(s, out);
}

LineKind parse_candump_line_general(std::string_view s, Frame& out) noexcept
{
    if (s.size() > kMaxLineChars) return LineKind::MALFORMED;
    size_t e = s.size();
    while (e > 0 && is_blank(s[e - 1])) --e;
    size_t i = 0;
    while (i < e && is_blank(s[i])) ++i;
    if (i == e) return LineKind::IGNORED;
    static constexpr std::string_view kDropcount = "DROPCOUNT:";
    if (s.substr(i, kDropcount.size()) == kDropcount) return LineKind::IGNORED;
    Frame f;
    if (!read_stamp(s, i, e, f.rx_us) || !skip_ws(s, i, e) || !skip_iface(s, i, e) || !skip_ws(s, i, e) ||
        !read_frame(s, i, e, f) || !read_direction(s, i, e))
        return LineKind::MALFORMED;
    out = f;
    return LineKind::FRAME;
}

} // namespace dexmon::can
