// The replay's reader thread (log_reader.hpp): the log's text (log_input.hpp) split into
// lines, each parsed by the candump grammar and passed through the clock guard, then handed
// over in batches.
#include "dexmon/can/log_reader.hpp"

#include <pthread.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <string_view>
#include <thread>

#include "dexmon/can/candump_line.hpp"
#include "dexmon/can/clock_guard.hpp"
#include "dexmon/can/log_guess.hpp"
#include "dexmon/can/log_input.hpp"
#include "dexmon/util/clock.hpp"
#include "dexmon/util/log_throttle.hpp"
#include "dexmon/util/signals.hpp"
#include "dexmon/util/spsc_ring.hpp"

namespace dexmon::can {

using util::sleep_us;

class LogReader::Impl {
public:
    explicit Impl(const std::string& path) : path_(path), input_(path)
    {
        util::SignalsBlocked quiet; // signals go to the daemon's main thread
        thread_ = std::thread([this] { run(); });
    }
    ~Impl()
    {
        {
            std::lock_guard<std::mutex> lock(mu_);
            stop_.store(true);
        }
        input_.interrupt();
        stopped_.notify_one();
        thread_.join();
    }
    // The consumer: the oldest batch, waiting for the reader until `until` (mono us) if none
    // is ready (it is released by the next call).
    const Batch* next(int64_t until)
    {
        if (held_) ring_.release();
        held_ = false;
        uint32_t tag;
        const void* data;
        size_t size;
        // the reader is usually far ahead; when it is not (start, a slow disk), yield a few
        // times before sleeping, so a short log is not paced by timer slack
        for (int spins = 0; !ring_.peek(tag, data, size); ++spins) {
            if (util::mono_us() >= until) return nullptr;
            if (spins < 200)
                std::this_thread::yield();
            else
                sleep_us(20);
        }
        held_ = true;
        return static_cast<const Batch*>(data);
    }

private:
    enum class Step { FRAME, WAIT, END }; // a frame; no input now; the end of the log

    void run()
    {
        pthread_setname_np(pthread_self(), "dxm-log-reader"); // for top -H, /proc/PID/task/*/comm
        for (bool end = false; !end;) {
            void* at;
            while (!(at = ring_.reserve(sizeof(Batch))))
                if (stop_.load())
                    return;
                else
                    sleep_us(100);
            auto* b = static_cast<Batch*>(at);
            b->n = 0;
            // the first frame of a batch waits for input, the others are taken while there is
            // some: what a pipe had is handed over now, not when a batch is full
            Step s = Step::FRAME;
            while (b->n < kReplayBatch && (s = read_next(b->f[b->n], b->n == 0)) == Step::FRAME) ++b->n;
            end = s == Step::END;
            b->end = end;
            b->drained = s == Step::WAIT;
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

    // The next text from the input into blk_ (TEXT), none now (WAIT), or the end (END; a read
    // error said there).
    LogInput::Read fill(bool block)
    {
        const char* text;
        size_t n;
        const LogInput::Read r = input_.read(text, n, block);
        if (r == LogInput::Read::TEXT) {
            blk_ = text;
            pos_ = 0;
            len_ = n;
            if (text_bytes_ < kGuessBytes) {
                const size_t k = std::min(n, size_t(kGuessBytes - text_bytes_));
                std::memcpy(head_ + text_bytes_, text, k);
            }
            text_bytes_ += n;
        } else if (r == LogInput::Read::END && input_.error()) {
            read_error(input_.error());
        }
        return r;
    }

    // The line in line_ so far as the next line.
    bool finish_line(std::string_view& line, bool& oversized)
    {
        ++line_no_;
        line = std::string_view(line_, have_);
        oversized = oversized_;
        have_ = 0;
        oversized_ = false;
        return true;
    }

    // The next line (without its newline): true, or false with *wait set when there is no
    // input now (block false) or clear at the end of the input. A line longer than
    // kMaxLineChars is consumed to its newline and reported as oversized; before the first
    // frame, one that runs past kProbeBytes of text is reported there.
    bool next_line(std::string_view& line, bool& oversized, bool block, bool& wait)
    {
        wait = false;
        for (;;) {
            if (pos_ == len_) {
                if (eof_) break;
                const LogInput::Read r = fill(block);
                if (r == LogInput::Read::WAIT) {
                    wait = true;
                    return false;
                }
                if (r == LogInput::Read::END) {
                    eof_ = true;
                    break;
                }
            }
            const char* b = blk_ + pos_;
            const void* nl = std::memchr(b, '\n', len_ - pos_);
            size_t take = nl ? size_t(static_cast<const char*>(nl) - b) : len_ - pos_;
            if (nl && have_ == 0 && !oversized_ && take <= kMaxLineChars) { // whole in the block: no copy
                pos_ += take + 1;
                ++line_no_;
                line = std::string_view(b, take);
                oversized = false;
                return true;
            }
            if (!oversized_) {
                if (have_ + take > kMaxLineChars) {
                    oversized_ = true;
                } else {
                    std::memcpy(line_ + have_, b, take);
                    have_ += take;
                }
            }
            pos_ += take;
            if (nl) {
                ++pos_;
                return finish_line(line, oversized);
            }
            if (oversized_ && frames_ == 0 && text_bytes_ >= kProbeBytes) return finish_line(line, oversized);
        }
        if (have_ == 0 && !oversized_) return false;
        return finish_line(line, oversized); // a last line without newline
    }

    // The log could not be read to its end (a gzip cut short or corrupt, an I/O error): said
    // once, with where it stopped; the source reports it (read_errors) and dexmond exits 1.
    void read_error(const char* msg)
    {
        read_errors_ = 1;
        std::fprintf(stderr,
                     "dexmond: %s: read error in line %lld (%zu bytes into it), at byte %llu of the log's text "
                     "(byte %llu of %s): %s; the replay stops here\n",
                     path_.c_str(), line_no_ + 1, have_, (unsigned long long)text_bytes_,
                     (unsigned long long)input_.file_offset(), path_ == "-" ? "stdin" : "the file", msg);
    }

    // No frame in the first lines: not a candump log. Said once, what it looks like and what to do.
    void not_candump()
    {
        read_errors_ = 1;
        const LogGuess g = guess_log_format(std::string_view(head_, std::min<uint64_t>(text_bytes_, kGuessBytes)));
        const bool stdin_log = path_ == "-";
        std::fprintf(stderr,
                     "dexmond: %s: this is not a candump log (%lld lines, none parsed; looks like %s%s): %s%s%s; the "
                     "replay stops here\n",
                     path_.c_str(), line_no_, input_.gzip() ? "gzip-compressed " : "", g.what, g.todo,
                     g.with_path ? (stdin_log ? "FILE" : path_.c_str()) : "", g.todo_tail);
    }

    // The next frame the clock guard has decided (its stamp corrected), reading and parsing
    // lines as it needs them (waiting for input if block).
    Step read_next(Frame& f, bool block)
    {
        while (!guard_.pop(f)) {
            if (input_done_) return Step::END;
            Frame g;
            const Step s = parse_next(g, block);
            if (s == Step::WAIT) return s;
            if (s == Step::FRAME) {
                guard_.push(g, line_no_);
            } else {
                guard_.finish();
                input_done_ = true;
            }
            report_guard();
        }
        return Step::FRAME;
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

    // Reads lines until one parses (FRAME), there is no input now (WAIT) or the log ends (END).
    Step parse_next(Frame& f, bool block)
    {
        std::string_view line;
        bool oversized = false, wait = false;
        while (next_line(line, oversized, block, wait)) {
            const LineKind k = oversized ? LineKind::MALFORMED : parse_candump_line(line, f);
            if (k == LineKind::IGNORED) continue;
            if (k == LineKind::FRAME) {
                ++frames_;
                log_time_us_ = f.rx_us;
                return Step::FRAME;
            }
            malformed(oversized ? "longer than the line limit" : "does not parse");
            if (frames_ == 0 && (malformed_ >= kProbeLines || text_bytes_ - (len_ - pos_) >= kProbeBytes)) {
                not_candump();
                return Step::END;
            }
        }
        if (wait) return Step::WAIT;
        if (frames_ == 0 && malformed_ > 0 && !read_errors_) not_candump(); // a short log of none
        return Step::END;
    }
    void malformed(const char* why)
    {
        ++malformed_;
        if (frames_ == 0 ? malformed_ <= kProbeSaid : malformed_log_.admit(log_time_us_))
            std::fprintf(stderr, "dexmond: %s:%lld: malformed line dropped (%s; %lld so far)\n", path_.c_str(),
                         line_no_, why, (long long)malformed_);
    }

    std::string path_;
    LogInput input_;
    bool eof_ = false;
    const char* blk_ = nullptr; // the input's text, [pos_, len_) not yet split
    size_t pos_ = 0, len_ = 0;
    char line_[kMaxLineChars]; // a line across two blocks
    size_t have_ = 0;          // bytes of the current line copied into line_
    bool oversized_ = false;   // the current line is longer than kMaxLineChars
    long long line_no_ = 0;
    int64_t malformed_ = 0, frames_ = 0;
    uint64_t text_bytes_ = 0; // bytes of text read
    char head_[kGuessBytes];  // the first of them, for not_candump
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
const LogReader::Batch* LogReader::next(int64_t until_mono_us) { return impl_->next(until_mono_us); }

} // namespace dexmon::can
