// Recorder: LCM's event-log writer behind a mutex, a preallocated stdio buffer, time-based
// flushes and lcm-logger's split/rotate naming.
#include "dexmon/publish/recorder.hpp"

#include <lcm/eventlog.h>
#include <time.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "dexmon/util/clock.hpp"

namespace dexmon::publish {
namespace {
using util::mono_us;
using util::realtime_us;

// What lcm_eventlog_write_event puts in the file for one event: sync word, event number,
// timestamp, channel length, data length, the channel, the data.
constexpr int64_t event_bytes(size_t channel_len, size_t size)
{
    return 4 + 8 + 8 + 4 + 4 + int64_t(channel_len) + int64_t(size);
}

std::string numbered(const std::string& path, int k) { return path + "." + std::to_string(k); }
} // namespace

Recorder::Recorder(const RecordOptions& opt, ClockUs mono, ClockUs wall)
    : opt_(opt), mono_(mono ? mono : mono_us), wall_(wall ? wall : realtime_us), buf_(new char[kBufferBytes])
{
    if (opt_.path.empty()) throw std::runtime_error("record: no path");
    if (opt_.rotate < 0) throw std::runtime_error("record.rotate: " + std::to_string(opt_.rotate) + " is negative");
    if (!(opt_.split_mb >= 0)) throw std::runtime_error("record.split_mb: is negative");
    if (opt_.split_mb > 0 && opt_.rotate == 0)
        throw std::runtime_error("record.split_mb: splitting needs record.rotate > 0 (the files PATH.0, PATH.1, ...)");
    open_next();
    last_flush_us_ = mono_();
}

Recorder::~Recorder()
{
    std::lock_guard<std::mutex> lock(mu_);
    close_file();
}

// lcm-logger's rotate_logfiles(): drop the oldest, move every other one up by one.
void Recorder::open_next()
{
    if (opt_.rotate > 0) {
        std::remove(numbered(opt_.path, opt_.rotate - 1).c_str());
        for (int k = opt_.rotate - 1; k >= 1; --k)
            std::rename(numbered(opt_.path, k - 1).c_str(), numbered(opt_.path, k).c_str());
        current_ = numbered(opt_.path, 0);
    } else {
        current_ = opt_.path;
    }
    log_ = lcm_eventlog_create(current_.c_str(), "w");
    if (!log_) throw std::runtime_error("record: cannot write " + current_ + ": " + std::strerror(errno));
    std::setvbuf(log_->f, buf_.get(), _IOFBF, kBufferBytes);
    file_bytes_ = 0;
    ++files_;
}

void Recorder::close_file() noexcept
{
    if (!log_) return;
    if (std::fflush(log_->f) != 0 && !stopped_)
        std::fprintf(stderr, "dexmond: record %s: flush failed (%s); its last events are lost\n", current_.c_str(),
                     std::strerror(errno));
    lcm_eventlog_destroy(log_);
    log_ = nullptr;
}

void Recorder::stop(const char* what) noexcept
{
    std::fprintf(stderr, "dexmond: record %s: %s failed (%s); recording stopped after %lld events\n", current_.c_str(),
                 what, std::strerror(errno), (long long)events_);
    stopped_ = true;
    close_file();
}

void Recorder::write(const char* channel, const void* data, size_t size) noexcept
{
    std::lock_guard<std::mutex> lock(mu_);
    if (stopped_) return;
    const size_t channel_len = std::strlen(channel);
    if (opt_.split_mb > 0 && double(file_bytes_) > opt_.split_mb * double(1 << 20)) {
        close_file();
        try {
            open_next();
        } catch (const std::exception& e) {
            std::fprintf(stderr, "dexmond: %s; recording stopped after %lld events\n", e.what(), (long long)events_);
            stopped_ = true;
            return;
        }
    }
    lcm_eventlog_event_t ev;
    ev.eventnum = 0; // set by the writer: the event's number in this file
    ev.timestamp = wall_();
    ev.channellen = int32_t(channel_len);
    ev.datalen = int32_t(size);
    ev.channel = const_cast<char*>(channel); // read only
    ev.data = const_cast<void*>(data);       // read only
    if (lcm_eventlog_write_event(log_, &ev) != 0) return stop("write");
    file_bytes_ += event_bytes(channel_len, size);
    ++events_;
    dirty_ = true;
    const int64_t now = mono_();
    if (now - last_flush_us_ >= opt_.flush_after_us) flush_locked(now);
}

void Recorder::tick() noexcept
{
    std::lock_guard<std::mutex> lock(mu_);
    if (stopped_ || !dirty_) return;
    const int64_t now = mono_();
    if (now - last_flush_us_ >= opt_.flush_after_us) flush_locked(now);
}

void Recorder::flush_locked(int64_t now_us) noexcept
{
    last_flush_us_ = now_us;
    if (!dirty_) return;
    dirty_ = false;
    if (std::fflush(log_->f) != 0) stop("flush");
}

int64_t Recorder::events() const noexcept
{
    std::lock_guard<std::mutex> lock(mu_);
    return events_;
}
int64_t Recorder::files() const noexcept
{
    std::lock_guard<std::mutex> lock(mu_);
    return files_;
}
bool Recorder::stopped() const noexcept
{
    std::lock_guard<std::mutex> lock(mu_);
    return stopped_;
}

} // namespace dexmon::publish
