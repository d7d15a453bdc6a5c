// The replay FrameSource (candump_log.hpp): frames from the reader thread's batches, paced
// in real time, scaled time or as fast as possible, and the log's time as the source's clock.
#include "dexmon/can/candump_log.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>

#include "dexmon/can/log_reader.hpp"
#include "dexmon/util/clock.hpp"

namespace dexmon::can {
namespace {

using util::mono_us;
using util::sleep_us;

class CandumpLogSource final : public FrameSource {
public:
    CandumpLogSource(const std::string& path, const ReplayOptions& opt)
        : opt_(opt), name_("replay:" + path), path_(path), reader_(path)
    {
        if (!(opt_.speed > 0.0)) opt_.speed = 1.0;
        stats_.interface_up = true;
    }

    size_t next_batch(Frame* out, size_t max, int timeout_ms) override
    {
        // the reader is waited for until the timeout at most (stdin may be idle for long)
        const int64_t until = mono_us() + int64_t(timeout_ms) * 1000;
        size_t n = 0;
        if (!have_next_ && !read_next(until)) return 0;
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
            // more when the reader has it; what a drained input gave goes out at once
            read_next(drained_ ? 0 : until);
        }
        stats_.frames_read += int64_t(n);
        if (!have_next_ && batch_end_) mark_end();
        return n;
    }

    int64_t now_us() const override
    {
        if (stats_.at_end) // after the end the bus is silent: log time runs on with the wall clock
            return last_us_ + us_of(double(mono_us() - end_mono_us_) * (opt_.fast ? 1.0 : opt_.speed));
        // before the first frame, fast, or while the reader has no next frame yet (stdin idle):
        // the time of the last frame, never ahead of one not yet read
        if (opt_.fast || start_mono_us_ < 0 || !have_next_) return last_us_;
        int64_t t = start_log_us_ + us_of(double(mono_us() - start_mono_us_) * opt_.speed);
        if (have_next_ && t > next_.rx_us) t = next_.rx_us; // never ahead of an undelivered frame
        return t > last_us_ ? t : last_us_;
    }
    const SourceStats& stats() const override { return stats_; }
    const std::string& name() const override { return name_; }

private:
    int64_t due_mono_us(int64_t log_us) const
    {
        return start_mono_us_ + us_of(double(log_us - start_log_us_) / opt_.speed);
    }
    // A pacing product or quotient in us, clamped to +-2^62 (added to a clock it cannot
    // overflow): --speed 1e-300 waits "for ever" between frames, as asked, never wraps round.
    static int64_t us_of(double v)
    {
        constexpr double kMax = 4611686018427387904.0; // 2^62
        return v >= kMax ? int64_t(kMax) : v <= -kMax ? -int64_t(kMax) : int64_t(v);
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

    // The next frame from the reader's batches into next_ (have_next_ false at the end, when
    // batch_end_); false when the reader had none by until (mono us).
    bool read_next(int64_t until)
    {
        while (at_ == batch_n_) {
            have_next_ = false;
            if (batch_end_) return true;
            const LogReader::Batch* b = reader_.next(until);
            if (!b) return false;
            batch_ = b->f;
            batch_n_ = b->n;
            batch_end_ = b->end != 0;
            drained_ = b->drained != 0;
            at_ = 0;
            stats_.malformed_lines = b->malformed_lines;
            stats_.timestamp_faults = b->timestamp_faults;
            stats_.clock_steps = b->clock_steps;
            stats_.read_errors = b->read_errors;
        }
        next_ = batch_[at_++];
        have_next_ = true;
        return true;
    }

    ReplayOptions opt_;
    std::string name_, path_;
    LogReader reader_;
    const Frame* batch_ = nullptr;
    uint32_t batch_n_ = 0, at_ = 0;
    bool batch_end_ = false, drained_ = false;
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
