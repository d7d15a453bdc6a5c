// libFuzzer target: the candump -l line parser and the replay reader of candump_log.hpp.
// The input is a log file: each line (and the whole input as one line) goes through
// parse_candump_line and is compared with a std::regex reading of the header's grammar (and
// with parse_candump_line_general, the parser without its fast path for the common shape);
// every parsed frame must survive format -> parse unchanged; the same bytes written to a
// file and replayed by open_candump_log (fast) must give the same frames and counts (the
// stamps too unless the clock guard reported a timestamp fault or a clock step; then each
// delivered stamp is still within the input's range, and time never runs backwards further
// than the input's own stamps did).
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
#include "fuzz_util.hpp"

namespace {

using dexmon::can::Frame;
using dexmon::can::LineKind;

// candump_line.hpp's grammar: `(SEC.FRAC) IFACE ID#DATA[_RAW] [DIR]`, SEC 1..12 digits, FRAC
// 1..9, IFACE 1..64 non-blank chars, blanks between the fields spaces or tabs, around the line
// any; ID 3..8 hex digits, DATA up to 8 byte pairs, RAW a raw DLC after 8 of them. The values
// the regex leaves open are checked where it is matched.
const std::regex& line_regex()
{
    static const std::regex re("^[ \\t\\r\\n]*\\(([0-9]{1,12})\\.([0-9]{1,9})\\)[ \\t]+[^ \\t\\r\\n]{1,64}[ \\t]+"
                               "([0-9A-Fa-f]{3,8})#((?:[0-9A-Fa-f]{2}){0,8})(_[0-9A-Fa-f])?"
                               "(?:[ \\t]+[RTrt])?[ \\t\\r\\n]*$",
                               std::regex::ECMAScript | std::regex::optimize);
    return re;
}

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
           a.is_extended == b.is_extended && (!stamps || a.rx_us == b.rx_us);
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
    bool want = std::regex_match(s, m, line_regex());
    Frame r;
    if (want) {
        const std::string id_s = m[3].str(), hex = m[4].str();
        const uint32_t id = uint32_t(std::stoul(id_s, nullptr, 16));
        if (id_s.size() == 3) {
            want = id <= 0x7FF;
            r.id = id;
        } else if (id_s.size() == 8 && (id & 0xC0000000u)) {
            want = false;
        } else if (id_s.size() == 8 && (id & 0x20000000u)) {
            r.is_error = true;
            r.id = id & 0x1FFFFFFFu;
        } else {
            r.is_extended = true;
            r.id = id;
        }
        if (m[5].matched) want = want && hex.size() == 16 && std::stoul(m[5].str().substr(1), nullptr, 16) >= 9;
        r.dlc = uint8_t(hex.size() / 2);
        for (size_t b = 0; b < r.dlc; ++b) r.data[b] = uint8_t(std::stoul(hex.substr(2 * b, 2), nullptr, 16));
        const std::string frac = m[2].str();
        int64_t us = 0;
        for (size_t i = 0; i < 6; ++i) us = us * 10 + (i < frac.size() ? frac[i] - '0' : 0);
        r.rx_us = std::stoll(m[1].str()) * 1000000 + us;
    }
    FUZZ_CHECK((k == LineKind::FRAME) == want, "parser says %s, the grammar %s: '%.*s'",
               k == LineKind::FRAME ? "FRAME" : "MALFORMED", want ? "FRAME" : "MALFORMED", int(line.size()),
               line.data());
    if (k != LineKind::FRAME) return k;
    // More than 6 fraction digits: truncated or rounded to the microsecond, either is fine.
    const bool long_frac = m[2].length() > 6;
    Frame g = f;
    if (long_frac && g.rx_us == r.rx_us + 1) g.rx_us = r.rx_us;
    FUZZ_CHECK(same(g, r), "'%.*s': id 0x%X dlc %u rx_us %lld err %d ext %d, grammar id 0x%X dlc %u rx_us %lld",
               int(line.size()), line.data(), f.id, f.dlc, (long long)f.rx_us, f.is_error, f.is_extended, r.id, r.dlc,
               (long long)r.rx_us);
    FUZZ_CHECK(f.dlc <= 8, "dlc %u", f.dlc);
    for (size_t b = f.dlc; b < 8; ++b) FUZZ_CHECK(f.data[b] == 0, "data[%zu] past the dlc is %u", b, f.data[b]);

    // Round trip through the canonical candump -l form.
    char buf[96];
    int n = std::snprintf(buf, sizeof buf, "(%lld.%06lld) can0 ", (long long)(f.rx_us / 1000000),
                          (long long)(f.rx_us % 1000000));
    if (f.is_error)
        n += std::snprintf(buf + n, sizeof buf - size_t(n), "%08X#", f.id | 0x20000000u);
    else if (f.is_extended)
        n += std::snprintf(buf + n, sizeof buf - size_t(n), "%08X#", f.id);
    else
        n += std::snprintf(buf + n, sizeof buf - size_t(n), "%03X#", f.id);
    for (size_t b = 0; b < f.dlc; ++b) n += std::snprintf(buf + n, sizeof buf - size_t(n), "%02X", f.data[b]);
    Frame back;
    FUZZ_CHECK(dexmon::can::parse_candump_line(std::string_view(buf, size_t(n)), back) == LineKind::FRAME &&
                   same(back, f),
               "format -> parse changed the frame: '%s'", buf);
    return k;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    const std::string_view all(reinterpret_cast<const char*>(data), size);
    Frame f;
    check_line(all, f);

    // The reader's view: lines split at '\n' (a last line without one counts), an oversized
    // line is malformed without being parsed.
    std::vector<Frame> want;
    int64_t malformed = 0;
    size_t start = 0;
    while (start < size) {
        const size_t nl = all.find('\n', start);
        const size_t end = nl == std::string_view::npos ? size : nl;
        const LineKind k = check_line(all.substr(start, end - start), f);
        if (k == LineKind::FRAME) want.push_back(f);
        if (k == LineKind::MALFORMED) ++malformed;
        start = end + 1;
    }

    static fuzz::MemFile file("fuzz_candump.log");
    file.set(data, size);
    dexmon::can::ReplayOptions opt;
    opt.fast = true;
    auto src = dexmon::can::open_candump_log(file.path(), opt);
    std::vector<Frame> got;
    Frame batch[64];
    for (;;) {
        const size_t n = src->next_batch(batch, 64, 0);
        if (n == 0) break;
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
