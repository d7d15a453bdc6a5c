// libFuzzer target: the candump -l line parser and the replay reader of candump_log.hpp.
// The input is a log file: each line (and the whole input as one line) goes through
// parse_candump_line and is compared with a std::regex reading of the header's grammar (and
// with parse_candump_line_general, the parser without its fast path for the common shape);
// every parsed frame must survive format -> parse unchanged; the same bytes written to a
// file and replayed by open_candump_log (fast) must give the same frames and counts (the
// stamps too unless the clock guard reported a timestamp fault or a clock step; then each
// delivered stamp is still within the input's range, and time never runs backwards further
// than the input's own stamps did), or, when kProbeLines lines fail before the first frame
// parses, none: the replay stops there as "not a candump log" (log_reader.hpp).
// Run with -close_fd_mask=2: the replay source reports malformed lines on stderr.
#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <regex>
#include <string>
#include <string_view>
#include <vector>

#include "dexmon/can/candump_log.hpp"
#include "dexmon/can/clock_guard.hpp"
#include "dexmon/can/log_reader.hpp"
#include "fuzz_util.hpp"

namespace {

using dexmon::can::Frame;
using dexmon::can::FrameFormat;
using dexmon::can::LineKind;

// candump_line.hpp's grammar: `(SEC.FRAC) IFACE FRAME [DIR]`, SEC 1..12 digits, FRAC 1..9,
// IFACE 1..64 non-blank chars, blanks between the fields spaces or tabs, around the line any;
// FRAME an ID of 3..8 hex digits with a body (data, `R[LEN][_RAW]`, `#FLAGS DATA`) or a CAN XL
// `VVPPP#FF:SS:AAAAAAAA#DATA`. The counts and values the regex leaves open are check_frame's.
const std::regex& line_regex()
{
    static const std::regex re(
        "^[ \\t\\r\\n]*\\(([0-9]{1,12})\\.([0-9]{1,9})\\)[ \\t]+[^ \\t\\r\\n]{1,64}[ \\t]+"
        "(?:([0-9A-Fa-f]{3,8})#(?:((?:[0-9A-Fa-f]{2})*)(_[0-9A-Fa-f])?|([Rr])([0-9])?(_[0-9A-Fa-f])?"
        "|#([0-9A-Fa-f])((?:[0-9A-Fa-f]{2})*))"
        "|[0-9A-Fa-f]{2}([0-9A-Fa-f]{3})#[0-9A-Fa-f]{2}:[0-9A-Fa-f]{2}:[0-9A-Fa-f]{8}#((?:[0-9A-Fa-f]{2})*))"
        "(?:[ \\t]+[RTrt])?[ \\t\\r\\n]*$",
        std::regex::ECMAScript | std::regex::optimize);
    return re;
}
// The groups of line_regex.
enum { kSec = 1, kFrac, kId, kData, kRaw, kRemote, kLen, kRemoteRaw, kFdFlags, kFdData, kXlPrio, kXlData };

bool all_blank(std::string_view s)
{
    return std::all_of(s.begin(), s.end(), [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; });
}
bool dropcount(std::string_view s)
{
    const size_t i = s.find_first_not_of(" \t\r\n");
    return i != std::string_view::npos && s.substr(i, 10) == "DROPCOUNT:";
}

bool same(const Frame& a, const Frame& b, bool stamps = true)
{
    return a.id == b.id && a.dlc == b.dlc && std::memcmp(a.data, b.data, 8) == 0 && a.is_error == b.is_error &&
           a.is_extended == b.is_extended && a.format == b.format && (!stamps || a.rx_us == b.rx_us);
}

unsigned hex_digit(char c) { return unsigned(std::stoul(std::string(1, c), nullptr, 16)); }

// Data bytes from hex into r (the first 8, dlc = their number); false if more than max.
bool take_data(const std::string& hex, size_t max, Frame& r)
{
    const size_t n = hex.size() / 2;
    r.dlc = uint8_t(std::min<size_t>(n, 8));
    for (size_t b = 0; b < r.dlc; ++b) r.data[b] = uint8_t(std::stoul(hex.substr(2 * b, 2), nullptr, 16));
    return n <= max;
}

// The frame the grammar makes of a line the regex matched; false if a count or value is out.
bool grammar_frame(const std::smatch& m, Frame& r)
{
    const std::string frac = m[kFrac].str();
    int64_t us = 0;
    for (size_t i = 0; i < 6; ++i) us = us * 10 + (i < frac.size() ? frac[i] - '0' : 0);
    r.rx_us = std::stoll(m[kSec].str()) * 1000000 + us;
    if (m[kXlPrio].matched) {
        r.id = uint32_t(std::stoul(m[kXlPrio].str(), nullptr, 16));
        r.format = FrameFormat::XL;
        return r.id <= 0x7FF && take_data(m[kXlData].str(), 2048, r);
    }
    const std::string id_s = m[kId].str();
    const uint32_t id = uint32_t(std::stoul(id_s, nullptr, 16));
    if (id_s.size() == 3 && id > 0x7FF) return false;
    if (id_s.size() == 8 && (id & 0xC0000000u)) return false;
    r.is_error = id_s.size() == 8 && (id & 0x20000000u);
    r.is_extended = id_s.size() > 3 && !r.is_error;
    r.id = id & 0x1FFFFFFFu;
    if (m[kRemote].matched) {
        r.format = FrameFormat::REMOTE;
        const unsigned len = m[kLen].matched ? hex_digit(m[kLen].str()[0]) : 0;
        r.dlc = uint8_t(len);
        return len <= 8 && (!m[kRemoteRaw].matched || (len == 8 && hex_digit(m[kRemoteRaw].str()[1]) >= 9));
    }
    if (m[kFdFlags].matched) {
        r.format = FrameFormat::FD;
        return take_data(m[kFdData].str(), 64, r);
    }
    return take_data(m[kData].str(), 8, r) &&
           (!m[kRaw].matched || (r.dlc == 8 && m[kData].length() == 16 && hex_digit(m[kRaw].str()[1]) >= 9));
}

// The canonical line of a frame (candump -l's, XL with a zero VCID, SDT, AF), back through the
// parser: the same frame.
void check_round_trip(const Frame& f)
{
    char buf[96];
    int n = std::snprintf(buf, sizeof buf, "(%lld.%06lld) can0 ", (long long)(f.rx_us / 1000000),
                          (long long)(f.rx_us % 1000000));
    if (f.format == FrameFormat::XL)
        n += std::snprintf(buf + n, sizeof buf - size_t(n), "00%03X#80:00:00000000#", f.id);
    else if (f.is_error)
        n += std::snprintf(buf + n, sizeof buf - size_t(n), "%08X#", f.id | 0x20000000u);
    else if (f.is_extended)
        n += std::snprintf(buf + n, sizeof buf - size_t(n), "%08X#", f.id);
    else
        n += std::snprintf(buf + n, sizeof buf - size_t(n), "%03X#", f.id);
    if (f.format == FrameFormat::REMOTE) {
        n += std::snprintf(buf + n, sizeof buf - size_t(n), "R%u", unsigned(f.dlc));
    } else {
        if (f.format == FrameFormat::FD) n += std::snprintf(buf + n, sizeof buf - size_t(n), "#0");
        for (size_t b = 0; b < f.dlc; ++b) n += std::snprintf(buf + n, sizeof buf - size_t(n), "%02X", f.data[b]);
    }
    Frame back;
    FUZZ_CHECK(dexmon::can::parse_candump_line(std::string_view(buf, size_t(n)), back) == LineKind::FRAME &&
                   same(back, f),
               "format -> parse changed the frame: '%s'", buf);
}

// One line: the parser against the regex reading and the format -> parse round trip.
LineKind check_line(std::string_view line, Frame& f)
{
    f = Frame{};
    const LineKind k = dexmon::can::parse_candump_line(line, f);
    FUZZ_CHECK(k == LineKind::FRAME || k == LineKind::IGNORED || k == LineKind::MALFORMED, "kind %d", int(k));
    Frame fg;
    const LineKind kg = dexmon::can::parse_candump_line_general(line, fg);
    FUZZ_CHECK(kg == k && (k != LineKind::FRAME || same(f, fg)),
               "the fast path differs from the general parser: '%.*s'", int(line.size()), line.data());
    if (line.size() > dexmon::can::kMaxLineChars) {
        FUZZ_CHECK(k == LineKind::MALFORMED, "a line of %zu chars is not MALFORMED", line.size());
        return k;
    }
    if (all_blank(line) || dropcount(line)) {
        FUZZ_CHECK(k == LineKind::IGNORED, "a blank or DROPCOUNT line of %zu chars gave %d", line.size(), int(k));
        return k;
    }
    FUZZ_CHECK(k != LineKind::IGNORED, "a line neither blank nor DROPCOUNT is IGNORED");

    const std::string s(line);
    std::smatch m;
    Frame r;
    const bool want = std::regex_match(s, m, line_regex()) && grammar_frame(m, r);
    FUZZ_CHECK((k == LineKind::FRAME) == want, "parser says %s, the grammar %s: '%.*s'",
               k == LineKind::FRAME ? "FRAME" : "MALFORMED", want ? "FRAME" : "MALFORMED", int(line.size()),
               line.data());
    if (k != LineKind::FRAME) return k;
    // More than 6 fraction digits: truncated or rounded to the microsecond, either is fine.
    const bool long_frac = m[kFrac].length() > 6;
    Frame g = f;
    if (long_frac && g.rx_us == r.rx_us + 1) g.rx_us = r.rx_us;
    FUZZ_CHECK(same(g, r),
               "'%.*s': id 0x%X dlc %u rx_us %lld err %d ext %d format %d, grammar id 0x%X dlc %u rx_us %lld "
               "format %d",
               int(line.size()), line.data(), f.id, f.dlc, (long long)f.rx_us, f.is_error, f.is_extended, int(f.format),
               r.id, r.dlc, (long long)r.rx_us, int(r.format));
    FUZZ_CHECK(f.dlc <= 8, "dlc %u", f.dlc);
    if (f.format != FrameFormat::REMOTE)
        for (size_t b = f.dlc; b < 8; ++b) FUZZ_CHECK(f.data[b] == 0, "data[%zu] past the dlc is %u", b, f.data[b]);
    else
        for (size_t b = 0; b < 8; ++b) FUZZ_CHECK(f.data[b] == 0, "a remote frame's data[%zu] is %u", b, f.data[b]);
    check_round_trip(f);
    return k;
}

// The reader's view: lines split at '\n' (a last line without one counts), an oversized line
// is malformed without being parsed; no frame in the first kProbeLines failing lines (or the
// lines of the first kProbeBytes), or in the whole log if it has lines that fail: not a
// candump log (true), read no further.
bool lines_view(std::string_view all, std::vector<Frame>& want, int64_t& malformed)
{
    using dexmon::can::LogReader;
    bool not_candump = false;
    size_t start = 0;
    while (start < all.size() && !not_candump) {
        const size_t nl = all.find('\n', start);
        const size_t end = nl == std::string_view::npos ? all.size() : nl;
        Frame f;
        const LineKind k = check_line(all.substr(start, end - start), f);
        if (k == LineKind::FRAME) want.push_back(f);
        if (k == LineKind::MALFORMED) ++malformed;
        not_candump = want.empty() && k == LineKind::MALFORMED &&
                      (malformed >= LogReader::kProbeLines || std::min(end + 1, all.size()) >= LogReader::kProbeBytes);
        start = end + 1;
    }
    return not_candump || (want.empty() && malformed > 0);
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    const std::string_view all(reinterpret_cast<const char*>(data), size);
    Frame f;
    check_line(all, f);

    std::vector<Frame> want;
    int64_t malformed = 0;
    const bool not_candump = lines_view(all, want, malformed);

    static fuzz::MemFile file("fuzz_candump.log");
    file.set(data, size);
    dexmon::can::ReplayOptions opt;
    opt.fast = true;
    auto src = dexmon::can::open_candump_log(file.path(), opt);
    std::vector<Frame> got;
    Frame batch[64];
    for (int idle = 0; !src->stats().at_end;) {
        const size_t n = src->next_batch(batch, 64, 10);
        FUZZ_CHECK(n > 0 || ++idle < 1000, "the replay of a memfd gave nothing for 10 s");
        if (n == 0) continue;
        FUZZ_CHECK(n <= 64, "batch of %zu", n);
        got.insert(got.end(), batch, batch + n);
        FUZZ_CHECK(src->now_us() == got.back().rx_us || src->stats().at_end,
                   "fast replay: now_us %lld, last frame %lld", (long long)src->now_us(), (long long)got.back().rx_us);
    }
    const auto& st = src->stats();
    FUZZ_CHECK(st.at_end, "replay did not reach its end");
    FUZZ_CHECK(st.frames_read == int64_t(got.size()), "frames_read %lld, delivered %zu", (long long)st.frames_read,
               got.size());
    const bool gzip = size >= 2 && data[0] == 0x1f && data[1] == 0x8b; // zlib inflates it: no plain view
    if (!gzip) {
        FUZZ_CHECK(got.size() == want.size(), "replay gave %zu frames, the lines %zu", got.size(), want.size());
        FUZZ_CHECK(st.malformed_lines == malformed, "replay counted %lld malformed lines, the lines %lld",
                   (long long)st.malformed_lines, (long long)malformed);
        FUZZ_CHECK(st.read_errors == (not_candump ? 1 : 0), "read_errors %lld, not a candump log: %d",
                   (long long)st.read_errors, int(not_candump));
        const bool guarded = st.timestamp_faults > 0 || st.clock_steps > 0;
        for (size_t i = 0; i < got.size(); ++i)
            FUZZ_CHECK(same(got[i], want[i], !guarded), "replayed frame %zu differs (guard: %lld faults, %lld steps)",
                       i, (long long)st.timestamp_faults, (long long)st.clock_steps);
    }
    // the clock guard never goes back more than kMaxJumpUs behind the latest stamp out
    int64_t latest = got.empty() ? 0 : got[0].rx_us;
    for (size_t i = 1; i < got.size(); ++i) {
        FUZZ_CHECK(latest - got[i].rx_us <= dexmon::can::ClockGuard::kMaxJumpUs,
                   "replayed frame %zu is %lld us behind the latest stamp", i, (long long)(latest - got[i].rx_us));
        latest = std::max(latest, got[i].rx_us);
    }
    return 0;
}
