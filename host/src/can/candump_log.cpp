// candump -l parser and the replay FrameSource (zlib, real-time or fast pacing; the log is
// read and parsed ahead on a reader thread).
#include "dexmon/can/candump_log.hpp"

#include <pthread.h>
#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <unistd.h>

#include "dexmon/can/clock_guard.hpp"
#include "dexmon/util/clock.hpp"
#include "dexmon/util/file_read.hpp"
#include "dexmon/util/log_throttle.hpp"
#include "dexmon/util/signals.hpp"
#include "dexmon/util/spsc_ring.hpp"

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

void sleep_us(int64_t us) noexcept
{
    timespec ts{time_t(us / 1000000), long(us % 1000000) * 1000};
    nanosleep(&ts, nullptr); // a signal cuts it short; the caller loops
}

using util::mono_us;

} // namespace

namespace {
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

namespace {

// Reads and parses the log on its own thread, ahead of the consumer, into a ring of frame
// batches: a fast replay parses on one core while the daemon evaluates on the other.
class LogReader {
public:
    struct Batch {
        int64_t malformed_lines;  // so far (cumulative), count
        int64_t timestamp_faults; // so far, count (ClockGuard)
        int64_t clock_steps;      // so far, count (ClockGuard)
        int64_t read_errors;      // 1 once the file could not be read to its end
        uint32_t n;               // frames that follow
        uint32_t end;             // 1: the log ended after these frames
        Frame f[kReplayBatch];
    };

    LogReader(const std::string& path) : path_(path)
    {
        // "-" is stdin (a pipe: zcat dive.log.gz | dexmond --replay -); anything else must be a
        // regular file (util/file_read.hpp): a device or FIFO never ends, a directory never reads
        const int fd = path == "-" ? ::dup(0) : util::open_regular<std::runtime_error>(path, util::kCandumpLog);
        if (fd < 0) throw std::runtime_error("stdin: cannot read the replay log: " + std::string(std::strerror(errno)));
        gz_ = gzdopen(fd, "rb");
        if (!gz_) {
            ::close(fd);
            throw std::runtime_error(path + ": cannot open the replay log (zlib)");
        }
        gzbuffer(gz_, 1 << 17);
        gzdirect(gz_);              // zlib allocates its buffers now, on this thread: the reader thread
                                    // allocates nothing (no malloc arena of its own, RSS flat)
        util::SignalsBlocked quiet; // signals go to the daemon's main thread
        thread_ = std::thread([this] { run(); });
    }
    ~LogReader()
    {
        {
            std::lock_guard<std::mutex> lock(mu_);
            stop_.store(true);
        }
        stopped_.notify_one();
        thread_.join();
        gzclose(gz_);
    }
    // The consumer: the oldest batch, waiting for the reader if none is ready (it is
    // released by the next call).
    const Batch& next()
    {
        if (held_) ring_.release();
        uint32_t tag;
        const void* data;
        size_t size;
        // the reader is usually far ahead; when it is not (start, a slow disk), yield a few
        // times before sleeping, so a short log is not paced by timer slack
        for (int spins = 0; !ring_.peek(tag, data, size); ++spins)
            if (spins < 200)
                std::this_thread::yield();
            else
                sleep_us(20);
        held_ = true;
        return *static_cast<const Batch*>(data);
    }

private:
    void run()
    {
        pthread_setname_np(pthread_self(), "dxm-log-reader"); // for top -H, /proc/PID/task/*/comm
        bool end = false;
        while (!end) {
            void* at;
            while (!(at = ring_.reserve(sizeof(Batch))))
                if (stop_.load())
                    return;
                else
                    sleep_us(100);
            auto* b = static_cast<Batch*>(at);
            b->n = 0;
            while (b->n < kReplayBatch && !(end = !read_next(b->f[b->n]))) ++b->n;
            b->end = end;
            b->malformed_lines = malformed_;
            b->timestamp_faults = guard_.faults();
            b->clock_steps = guard_.steps();
            b->read_errors = read_errors_;
            ring_.commit(0, offsetof(Batch, f) + b->n * sizeof(Frame));
        }
        // the thread ends with the source, not at the end of the log: its exit pages in
        // libc code, which would show as RSS growth in the middle of a run
        std::unique_lock<std::mutex> lock(mu_);
        stopped_.wait(lock, [this] { return stop_.load(); });
    }

    // Next line into line_ (without its newline); false at the end of the file. A line
    // longer than kMaxLineChars is consumed to its newline and reported as oversized.
    bool next_line(std::string_view& line, bool& oversized)
    {
        oversized = false;
        size_t have = 0; // bytes of the current line copied into line_
        for (;;) {
            if (pos_ == len_) {
                if (eof_) break;
                int n = gzread(gz_, blk_, sizeof blk_);
                if (n <= 0) {
                    int err = 0;
                    const char* msg = gzerror(gz_, &err);
                    if (n < 0 || (err != Z_OK && err != Z_STREAM_END)) read_error(have, msg);
                    eof_ = true; // closed with the source: zlib's buffers stay, so RSS stays flat
                    break;
                }
                pos_ = 0;
                len_ = size_t(n);
                text_bytes_ += uint64_t(n);
            }
            const char* b = blk_ + pos_;
            const void* nl = std::memchr(b, '\n', len_ - pos_);
            size_t take = nl ? size_t(static_cast<const char*>(nl) - b) : len_ - pos_;
            if (nl && have == 0 && take <= kMaxLineChars) { // whole in the block: no copy
                pos_ += take + 1;
                ++line_no_;
                line = std::string_view(b, take);
                return true;
            }
            if (!oversized) {
                if (have + take > kMaxLineChars) {
                    oversized = true;
                } else {
                    std::memcpy(line_ + have, b, take);
                    have += take;
                }
            }
            pos_ += take;
            if (nl) {
                ++pos_;
                ++line_no_;
                line = std::string_view(line_, have);
                return true;
            }
        }
        if (have == 0 && !oversized) return false;
        ++line_no_; // a last line without newline
        line = std::string_view(line_, have);
        return true;
    }

    // The log could not be read to its end (a gzip cut short or corrupt, an I/O error): said
    // once, with where it stopped; the source reports it (read_errors) and dexmond exits 1.
    void read_error(size_t line_bytes, const char* msg)
    {
        read_errors_ = 1;
        if (std::strncmp(msg, "<fd:", 4) == 0 && std::strstr(msg, ": "))
            msg = std::strstr(msg, ": ") + 2; // gzdopen's name
        std::fprintf(stderr,
                     "dexmond: %s: read error in line %lld (%zu bytes into it), at byte %llu of the log's text "
                     "(byte %lld of the file): %s; the replay stops here\n",
                     path_.c_str(), line_no_ + 1, line_bytes, (unsigned long long)text_bytes_, (long long)gzoffset(gz_),
                     msg);
    }

    // The next frame the clock guard has decided (its stamp corrected), reading and parsing
    // lines as it needs them; false at the end of the file and of the frames held.
    bool read_next(Frame& f)
    {
        while (!guard_.pop(f)) {
            if (input_done_) return false;
            Frame g;
            if (parse_next(g)) {
                guard_.push(g, line_no_);
            } else {
                guard_.finish();
                input_done_ = true;
            }
            report_guard();
        }
        return true;
    }

    // What the guard found, on stderr: each step and gap, and the timestamp faults at most 20
    // a second of log time (each line says how many so far).
    void report_guard()
    {
        ClockGuard::Event e;
        while (guard_.pop_event(e)) {
            const double s = double(e.jump_us) * 1e-6;
            if (e.kind == ClockGuard::Kind::FAULT) {
                ++faults_seen_;
                if (!fault_log_.admit(log_time_us_)) continue;
                std::fprintf(stderr,
                             "dexmond: %s:%lld: timestamp fault: its stamp is %+.6f s off the frames' time; taken at "
                             "the time of the frame before (%lld so far)\n",
                             path_.c_str(), (long long)e.where, s, (long long)faults_seen_);
            } else if (e.kind == ClockGuard::Kind::STEP) {
                std::fprintf(stderr,
                             "dexmond: %s:%lld: clock step: from this line on every stamp is %+.6f s off; bridged, the "
                             "replay's time runs on without it\n",
                             path_.c_str(), (long long)e.where, s);
            } else {
                std::fprintf(stderr,
                             "dexmond: %s:%lld: no frame for %.6f s before this line and the SYNC counter does not run "
                             "on: the bus was silent; stamps taken as they are\n",
                             path_.c_str(), (long long)e.where, s);
            }
        }
    }

    // Reads lines until one parses (true) or the file ends (false).
    bool parse_next(Frame& f)
    {
        std::string_view line;
        bool oversized = false;
        while (next_line(line, oversized)) {
            if (oversized) {
                malformed("longer than the line limit");
                continue;
            }
            LineKind k = parse_candump_line(line, f);
            if (k == LineKind::IGNORED) continue;
            if (k == LineKind::MALFORMED) {
                malformed("does not parse");
                continue;
            }
            log_time_us_ = f.rx_us;
            return true;
        }
        return false;
    }
    void malformed(const char* why)
    {
        ++malformed_;
        if (malformed_log_.admit(log_time_us_))
            std::fprintf(stderr, "dexmond: %s:%lld: malformed line dropped (%s; %lld so far)\n", path_.c_str(),
                         line_no_, why, (long long)malformed_);
    }

    std::string path_;
    gzFile gz_ = nullptr;
    bool eof_ = false;
    char blk_[65536];
    size_t pos_ = 0, len_ = 0;
    char line_[kMaxLineChars];
    long long line_no_ = 0;
    int64_t malformed_ = 0;
    uint64_t text_bytes_ = 0; // bytes of text gzread has given
    int64_t read_errors_ = 0, faults_seen_ = 0;
    int64_t log_time_us_ = 0; // the stamp of the last line that parsed: the throttles' clock
    util::LogThrottle malformed_log_{20, 1000000}, fault_log_{20, 1000000};
    ClockGuard guard_;
    bool input_done_ = false;
    util::SpscRing ring_{size_t(256) << 10}; // ~40 batches, ~10 k frames ahead
    bool held_ = false;                      // the consumer holds the oldest batch
    std::atomic<bool> stop_{false};
    std::mutex mu_;
    std::condition_variable stopped_;
    std::thread thread_;
};

class CandumpLogSource final : public FrameSource {
public:
    CandumpLogSource(const std::string& path, const ReplayOptions& opt)
        : opt_(opt), name_("replay:" + path), path_(path), reader_(path)
    {
        if (!(opt_.speed > 0.0)) opt_.speed = 1.0;
        stats_.interface_up = true;
        read_next();
    }

    size_t next_batch(Frame* out, size_t max, int timeout_ms) override
    {
        size_t n = 0;
        if (!have_next_) {
            mark_end();
            at_end_wait(timeout_ms);
            return 0;
        }
        if (!opt_.fast) {
            if (start_mono_us_ < 0) {
                start_mono_us_ = mono_us();
                start_log_us_ = next_.rx_us;
            }
            int64_t due = due_mono_us(next_.rx_us);
            int64_t wait = due - mono_us();
            if (wait > 0) {
                int64_t cap = int64_t(timeout_ms) * 1000;
                sleep_us(wait < cap ? wait : cap);
                if (due > mono_us()) return 0;
            }
        }
        while (n < max && have_next_) {
            if (!opt_.fast && due_mono_us(next_.rx_us) > mono_us()) break;
            out[n++] = next_;
            if (opt_.fast) { // the rest of the reader's batch at once
                const size_t k = std::min(max - n, size_t(batch_n_ - at_));
                std::memcpy(out + n, batch_ + at_, k * sizeof(Frame));
                n += k;
                at_ += uint32_t(k);
            }
            last_us_ = out[n - 1].rx_us;
            read_next();
        }
        stats_.frames_read += int64_t(n);
        if (!have_next_) mark_end();
        return n;
    }

    int64_t now_us() const override
    {
        if (stats_.at_end) // after the end the bus is silent: log time runs on with the wall clock
            return last_us_ + int64_t(double(mono_us() - end_mono_us_) * (opt_.fast ? 1.0 : opt_.speed));
        if (opt_.fast || start_mono_us_ < 0) return last_us_;
        int64_t t = start_log_us_ + int64_t(double(mono_us() - start_mono_us_) * opt_.speed);
        if (have_next_ && t > next_.rx_us) t = next_.rx_us; // never ahead of an undelivered frame
        return t > last_us_ ? t : last_us_;
    }
    const SourceStats& stats() const override { return stats_; }
    const std::string& name() const override { return name_; }

private:
    int64_t due_mono_us(int64_t log_us) const
    {
        return start_mono_us_ + int64_t(double(log_us - start_log_us_) / opt_.speed);
    }
    void mark_end()
    {
        if (stats_.at_end) return;
        stats_.at_end = true;
        end_mono_us_ = mono_us();
        std::fprintf(stderr, "dexmond: %s: end of log after %lld frames, %lld malformed lines\n", path_.c_str(),
                     (long long)stats_.frames_read, (long long)stats_.malformed_lines);
    }
    void at_end_wait(int timeout_ms) { sleep_us(int64_t(timeout_ms) * 1000); }

    // The next frame from the reader's batches into next_ (have_next_ false at the end).
    void read_next()
    {
        while (at_ == batch_n_) {
            if (batch_end_) {
                have_next_ = false;
                return;
            }
            const LogReader::Batch& b = reader_.next();
            batch_ = b.f;
            batch_n_ = b.n;
            batch_end_ = b.end != 0;
            at_ = 0;
            stats_.malformed_lines = b.malformed_lines;
            stats_.timestamp_faults = b.timestamp_faults;
            stats_.clock_steps = b.clock_steps;
            stats_.read_errors = b.read_errors;
        }
        next_ = batch_[at_++];
        have_next_ = true;
    }

    ReplayOptions opt_;
    std::string name_, path_;
    LogReader reader_;
    const Frame* batch_ = nullptr;
    uint32_t batch_n_ = 0, at_ = 0;
    bool batch_end_ = false;
    Frame next_;
    bool have_next_ = false;
    int64_t last_us_ = 0;
    int64_t start_mono_us_ = -1, start_log_us_ = 0, end_mono_us_ = 0;
    SourceStats stats_;
};

} // namespace

std::unique_ptr<FrameSource> open_candump_log(const std::string& path, const ReplayOptions& opt)
{
    return std::make_unique<CandumpLogSource>(path, opt);
}

} // namespace dexmon::can
