// LcmPublisher: encode and lcm_publish inline, or into the ring for the publisher's thread (the
// generated *_publish() would malloc per message); ALARM_ACK into a small fixed queue.
#include "dexmon/publish/lcm_publisher.hpp"

#include <lcm/lcm.h>
#include <poll.h>
#include <pthread.h>
#include <sys/eventfd.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <new>
#include <stdexcept>
#include <type_traits>

#include "dexmon/publish/message_arrays.hpp"
#include "dexmon/publish/udpm_filter.hpp"
#include "dexmon/util/clock.hpp"
#include "dexmon/util/signals.hpp"

#include "dexmon_alarm_ack_t.h"

namespace dexmon::publish {
using util::realtime_us;

LcmPublisher::LcmPublisher(const std::string& url, const std::string& prefix, LatencyWindow* latency, Recorder* record)
    : latency_(latency), record_(record), url_(url)
{
    lcm_ = lcm_create(url.empty() ? nullptr : url.c_str());
    if (!lcm_) throw std::runtime_error("--lcm-url '" + url + "': LCM could not start on it");
    wake_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    if (wake_fd_ < 0) {
        lcm_destroy(lcm_);
        throw std::runtime_error(std::string("eventfd: ") + std::strerror(errno));
    }
    // LCM's udpm receive thread is created by the first subscription; it and the publisher's
    // thread start with the signals blocked (and the caller's priority: it carries the acks)
    util::SignalsBlocked quiet;
    apply_prefix(prefix);
    thread_ = std::thread([this] { run(); });
}

LcmPublisher::~LcmPublisher()
{
    stop_.store(true, std::memory_order_seq_cst);
    uint64_t one = 1;
    if (write(wake_fd_, &one, sizeof one) < 0) {
    } // the thread also wakes by its poll timeout
    thread_.join();
    if (ack_sub_) lcm_unsubscribe(lcm_, static_cast<lcm_subscription_t*>(ack_sub_));
    if (cmd_sub_) lcm_unsubscribe(lcm_, static_cast<lcm_subscription_t*>(cmd_sub_));
    lcm_destroy(lcm_);
    close(wake_fd_);
}

void LcmPublisher::set_prefix(const std::string& p)
{
    while (!ring_.empty()) { // the publisher's thread reads ch_ while it publishes
        wake();
        timespec ts{0, 200000};
        nanosleep(&ts, nullptr);
    }
    apply_prefix(p);
}

void LcmPublisher::apply_prefix(const std::string& p)
{
    ch_[JOINT_STATE] = p + "JOINT_STATE";
    ch_[DEXTERITY] = p + "DEXTERITY";
    ch_[STATUS] = p + "STATUS";
    ch_[ALARM] = p + "ALARM";
    ch_[ACTUATOR] = p + "ACTUATOR";
    ch_[RESULT] = p + "ALARM_RESULT";
    ch_ack_ = p + "ALARM_ACK";
    ch_cmd_ = p + "ALARM_COMMAND";
    if (ack_sub_) lcm_unsubscribe(lcm_, static_cast<lcm_subscription_t*>(ack_sub_));
    if (cmd_sub_) lcm_unsubscribe(lcm_, static_cast<lcm_subscription_t*>(cmd_sub_));
    ack_sub_ = lcm_subscribe(lcm_, ch_ack_.c_str(), &LcmPublisher::on_ack_raw, this);
    cmd_sub_ = lcm_subscribe(lcm_, ch_cmd_.c_str(), &LcmPublisher::on_command_raw, this);
    // liblcm drops what a subscription has queued beyond its capacity (30 by default) and tells
    // nobody: under a flood a stall of the main thread of a few ms would lose commands,
    // legitimate ones among them, that no counter sees; kLcmCommandQueue holds seconds of one.
    lcm_subscription_set_queue_capacity(static_cast<lcm_subscription_t*>(cmd_sub_), kLcmCommandQueue);
    // udpm: the kernel hands the receive socket ALARM_ACK and ALARM_COMMAND only
    // (udpm_filter.hpp), not every message on the group, dexmond's own included;
    // lcm_get_fileno creates the socket
    lcm_get_fileno(lcm_);
    if (filter_udpm_channels(url_, {ch_ack_, ch_cmd_}) == 0)
        std::fprintf(stderr,
                     "dexmond: note: LCM's udpm receive socket not found: it reads every message on the group\n");
}

// Checks an encoded alarm_ack_t before lcm-gen's decoder sees it: that decoder mallocs a
// string's declared length before checking it fits (a 4-byte packet could cost 2 GiB) and
// does not check the terminating NUL. Layout: fingerprint 8, utime 8, code 4, instance 4,
// then two strings, each int32 big-endian length (with the NUL) and the bytes.
bool ack_wire_ok(const uint8_t* p, size_t n)
{
    constexpr size_t kMaxAck = 4096;
    if (n > kMaxAck || n < 24) return false;
    size_t at = 24;
    for (int s = 0; s < 2; ++s) {
        if (n - at < 4) return false;
        const uint32_t len = uint32_t(p[at]) << 24 | uint32_t(p[at + 1]) << 16 | uint32_t(p[at + 2]) << 8 | p[at + 3];
        at += 4;
        if (len < 1 || len > n - at || p[at + len - 1] != 0) return false;
        at += len;
    }
    return at == n;
}

void LcmPublisher::on_ack_raw(const lcm_recv_buf_t* rbuf, const char*, void* user)
{
    auto* self = static_cast<LcmPublisher*>(user);
    const auto* p = static_cast<const uint8_t*>(rbuf->data);
    if (!ack_wire_ok(p, rbuf->data_size)) {
        if (self->may_log())
            std::fprintf(stderr, "dexmond: malformed ALARM_ACK (%u bytes), dropped\n", rbuf->data_size);
        return;
    }
    dexmon_alarm_ack_t m;
    std::memset(&m, 0, sizeof m);
    if (dexmon_alarm_ack_t_decode(p, 0, int(rbuf->data_size), &m) < 0) {
        if (self->may_log()) std::fprintf(stderr, "dexmond: ALARM_ACK of another type, dropped\n");
        return; // the fingerprint is checked before anything is allocated
    }
    self->push_ack(m, rbuf->recv_utime);
    dexmon_alarm_ack_t_decode_cleanup(&m);
}

void LcmPublisher::push_ack(const dexmon_alarm_ack_t& m, int64_t recv_us)
{
    if (ack_count_ == kAcks) {
        if (may_log()) std::fprintf(stderr, "dexmond: ALARM_ACK queue full, ack of code %d dropped\n", m.code);
        return;
    }
    Ack& a = acks_[(ack_head_ + ack_count_) % kAcks];
    a.code = m.code;
    a.instance = m.instance;
    a.recv_us = recv_us;
    std::snprintf(a.operator_name, sizeof a.operator_name, "%s", m.operator_name ? m.operator_name : "");
    ++ack_count_;
}

void LcmPublisher::on_command_raw(const lcm_recv_buf_t* rbuf, const char*, void* user)
{
    auto* self = static_cast<LcmPublisher*>(user);
    if (self->cmd_count_ == kCommands) {
        ++self->cmd_dropped_;
        return;
    }
    RawCommand& c = self->cmds_[(self->cmd_head_ + self->cmd_count_) % kCommands];
    c.size = rbuf->data_size;
    c.recv_us = rbuf->recv_utime;
    std::memcpy(c.data, rbuf->data, c.size < RawCommand::kMaxCommand ? c.size : RawCommand::kMaxCommand);
    ++self->cmd_count_;
}

bool LcmPublisher::pop_command(RawCommand& out, int64_t not_after_us)
{
    if (cmd_count_ == 0 || cmds_[cmd_head_].recv_us > not_after_us) return false;
    out = cmds_[cmd_head_];
    cmd_head_ = (cmd_head_ + 1) % kCommands;
    --cmd_count_;
    return true;
}

bool LcmPublisher::pop_ack(Ack& out, int64_t not_after_us)
{
    if (ack_count_ == 0 || acks_[ack_head_].recv_us > not_after_us) return false;
    out = acks_[ack_head_];
    ack_head_ = (ack_head_ + 1) % kAcks;
    --ack_count_;
    return true;
}

// --- the caller's side -------------------------------------------------------------------

void* LcmPublisher::reserve(size_t size)
{
    void* at = ring_.reserve(size);
    if (at) return at;
    ++full_waits_;
    do { // the publisher is behind by the whole ring: wait for its room
        wake();
        timespec ts{0, 50000};
        nanosleep(&ts, nullptr);
    } while (!(at = ring_.reserve(size)));
    return at;
}

void LcmPublisher::flush()
{
    if (ring_.empty() || (backlog_ && !alarm_queued_ && ring_.used() < (size_t(256) << 10))) return;
    alarm_queued_ = false;
    wake();
}

void LcmPublisher::wake()
{
    // Pairs with run(): it sets sleeping_ and then looks at the ring (seq_cst); we committed
    // (release), fence, and then look at sleeping_: so one of us sees the other. One fence per
    // wake-up decision, not one per record.
    std::atomic_thread_fence(std::memory_order_seq_cst);
    if (sleeping_.load(std::memory_order_seq_cst) && sleeping_.exchange(false)) {
        uint64_t one = 1;
        if (write(wake_fd_, &one, sizeof one) < 0) {
        } // EAGAIN: the counter is already non-zero, the thread wakes anyway
    }
}

namespace {

// A record: trigger_rx_us (int64), then the encoded message (STATUS, ALARM: rare) or, for the
// per-set messages, a flat copy: the struct with its arrays after it and pointing at them
// (records do not move until released), which the publisher's thread encodes, so that the
// main thread does not spend its time encoding.
template <class M> size_t flat_size(const M& m)
{
    size_t n = pad8(sizeof(M));
    each_array(const_cast<M&>(m), [&](auto* p, int count) { n += pad8(sizeof *p * size_t(count)); });
    return n;
}
template <class M> void flatten(const M& m, uint8_t* at)
{
    M& copy = *new (at) M(m);
    uint8_t* data = at + pad8(sizeof(M));
    each_array(copy, [&](auto*& p, int count) {
        const size_t bytes = sizeof *p * size_t(count);
        std::memcpy(data, p, bytes);
        p = reinterpret_cast<std::remove_reference_t<decltype(p)>>(data);
        data += pad8(bytes);
    });
}
constexpr uint32_t kFlat = 0x100; // record tag bit: a flat copy to encode
} // namespace

// Inline when caught up and nothing is queued; else a record.
template <class M, class Enc> void LcmPublisher::queue(Tag tag, const M& m, Enc encode, int64_t trigger_rx_us)
{
    const bool now = !backlog_ && ring_.empty();
    if (now) {
        const int n = encode(buf_, 0, int(kMaxMessage), &m);
        if (n < 0) return too_large();
        publish(tag, buf_, size_t(n), trigger_rx_us);
        return;
    }
    constexpr bool flat = std::is_same_v<M, dexmon_joint_state_t> || std::is_same_v<M, dexmon_dexterity_t>;
    size_t size = sizeof(int64_t);
    if constexpr (flat)
        size += flat_size(m);
    else
        size += kMaxMessage;
    auto* rec = static_cast<uint8_t*>(reserve(size));
    std::memcpy(rec, &trigger_rx_us, sizeof trigger_rx_us);
    if constexpr (flat) {
        flatten(m, rec + sizeof(int64_t));
        ring_.commit(tag | kFlat, size);
        if (tag == DEXTERITY) ring_.prefetch_next(1024); // the next set's two records
    } else {
        const int n = encode(rec + sizeof(int64_t), 0, int(kMaxMessage), &m);
        if (n < 0) return too_large(); // reserved, never committed: the next reserve reuses it
        ring_.commit(tag, sizeof(int64_t) + size_t(n));
    }
}

void LcmPublisher::joint_state(const dexmon_joint_state_t& m, int64_t trigger_rx_us)
{
    queue(JOINT_STATE, m, dexmon_joint_state_t_encode, trigger_rx_us);
}
void LcmPublisher::dexterity(const dexmon_dexterity_t& m, int64_t trigger_rx_us)
{
    queue(DEXTERITY, m, dexmon_dexterity_t_encode, trigger_rx_us);
}
void LcmPublisher::status(const dexmon_monitor_status_t& m) { queue(STATUS, m, dexmon_monitor_status_t_encode, 0); }
void LcmPublisher::alarm(const dexmon_alarm_t& m)
{
    queue(ALARM, m, dexmon_alarm_t_encode, 0);
    alarm_queued_ = !ring_.empty(); // out at the end of this turn, not behind 256 KiB of backlog
}
void LcmPublisher::actuator(const dexmon_actuator_health_t& m)
{
    queue(ACTUATOR, m, dexmon_actuator_health_t_encode, 0);
}

// Already encoded and signed: copied as it is (its MAC covers these bytes).
void LcmPublisher::result(const uint8_t* data, size_t n)
{
    struct Raw {
        const uint8_t* p;
        size_t n;
    };
    const auto copy = [](void* buf, int, int cap, const Raw* r) -> int {
        if (r->n > size_t(cap)) return -1;
        std::memcpy(buf, r->p, r->n);
        return int(r->n);
    };
    const Raw r{data, n};
    queue(RESULT, r, copy, 0);
    alarm_queued_ = !ring_.empty(); // the operator waits for it
}

// Either thread: one throttle for every error line of the publisher, by the wall clock.
bool LcmPublisher::may_log()
{
    std::lock_guard<std::mutex> lock(log_mu_);
    return log_.admit(realtime_us());
}

// The publisher's thread, idle or not, at least every 200 ms.
void LcmPublisher::flush_log()
{
    int64_t n;
    {
        std::lock_guard<std::mutex> lock(log_mu_);
        n = log_.flush(realtime_us());
    }
    if (n > 0)
        std::fprintf(stderr, "dexmond: %lld more LCM input or output errors (more than 10 a second)\n", (long long)n);
}

// Either thread: an encoder refused the message (longer than kMaxMessage); it is dropped.
void LcmPublisher::too_large()
{
    if (may_log()) std::fprintf(stderr, "dexmond: message larger than %zu bytes, dropped\n", kMaxMessage);
}

// Either thread: the caller inline, the publisher's thread from the ring.
void LcmPublisher::publish(Tag tag, const uint8_t* data, size_t size, int64_t trigger_rx_us)
{
    const std::string& ch = ch_[tag];
    if (record_) record_->write(ch.c_str(), data, size);
    if (lcm_publish(lcm_, ch.c_str(), data, unsigned(size)) != 0) {
        if (may_log()) std::fprintf(stderr, "dexmond: %s: lcm_publish failed\n", ch.c_str());
    } else if (latency_ && trigger_rx_us > 0) {
        latency_->add(double(realtime_us() - trigger_rx_us));
    }
}

int LcmPublisher::poll_incoming()
{
    for (int i = 0; i < 256 && ack_count_ < kAcks && cmd_count_ < kCommands && lcm_handle_timeout(lcm_, 0) > 0; ++i) {
    }
    return ack_count_ + cmd_count_;
}

// --- the publisher's thread ----------------------------------------------------------------

// Publishes every queued record; false if there was none.
bool LcmPublisher::drain()
{
    uint32_t tag;
    const void* data;
    size_t size;
    bool any = false;
    while (ring_.peek(tag, data, size)) {
        any = true;
        const auto* p = static_cast<const uint8_t*>(data);
        int64_t trigger_rx_us;
        std::memcpy(&trigger_rx_us, p, sizeof trigger_rx_us);
        p += sizeof trigger_rx_us;
        size -= sizeof trigger_rx_us;
        if (tag & kFlat) {
            tag &= ~kFlat;
            const int n = tag == JOINT_STATE
                              ? dexmon_joint_state_t_encode(enc_, 0, int(kMaxMessage),
                                                            reinterpret_cast<const dexmon_joint_state_t*>(p))
                              : dexmon_dexterity_t_encode(enc_, 0, int(kMaxMessage),
                                                          reinterpret_cast<const dexmon_dexterity_t*>(p));
            if (n >= 0)
                publish(Tag(tag), enc_, size_t(n), trigger_rx_us);
            else
                too_large();
        } else {
            publish(Tag(tag), p, size, trigger_rx_us);
        }
        ring_.release();
    }
    return any;
}

void LcmPublisher::run()
{
    pthread_setname_np(pthread_self(), "dxm-lcm-pub"); // for top -H, /proc/PID/task/*/comm
    pollfd fd = {wake_fd_, POLLIN, 0};
    for (;;) {
        if (drain()) continue;
        if (stop_.load(std::memory_order_seq_cst)) {
            if (ring_.empty()) break;
            continue;
        }
        sleeping_.store(true, std::memory_order_seq_cst);
        if (!ring_.empty()) {
            sleeping_.store(false, std::memory_order_seq_cst);
            continue;
        }
        fd.revents = 0;
        poll(&fd, 1, 200);
        sleeping_.store(false, std::memory_order_seq_cst);
        if (record_) record_->tick(); // idle: what waits in its buffer reaches the file in time
        flush_log();
        if (fd.revents) {
            uint64_t v;
            if (read(wake_fd_, &v, sizeof v) < 0) {
            } // EAGAIN: another wake already took it
        }
    }
}

} // namespace dexmon::publish
