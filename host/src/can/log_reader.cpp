// The replay's reader thread (log_reader.hpp): zlib blocks split into lines, each parsed by
// the candump grammar and passed through the clock guard, then handed over in batches.
#include "dexmon/can/log_reader.hpp"

#include <pthread.h>
#include <zlib.h>

#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <unistd.h>

#include "dexmon/can/candump_line.hpp"
#include "dexmon/can/clock_guard.hpp"
#include "dexmon/util/clock.hpp"
#include "dexmon/util/file_read.hpp"
#include "dexmon/util/log_throttle.hpp"
#include "dexmon/util/signals.hpp"
#include "dexmon/util/spsc_ring.hpp"

namespace dexmon::can {

using util::sleep_us;

class LogReader::Impl {
public:
    explicit Impl(const std::string& path) : path_(path)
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
    ~Impl()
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

LogReader::LogReader(const std::string& path) : impl_(new Impl(path)) {}
LogReader::~LogReader() = default;
const LogReader::Batch& LogReader::next() { return impl_->next(); }

} // namespace dexmon::can
