// LcmPublisher: encode into a fixed buffer, lcm_publish the bytes (the generated
// *_publish() would malloc per message); ALARM_ACK into a small fixed queue.
#include "dexmon/publish/lcm_publisher.hpp"

#include <lcm/lcm.h>
#include <time.h>

#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "dexmon_alarm_ack_t.h"

namespace dexmon::publish {
namespace {
int64_t realtime_us()
{
    timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return int64_t(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}
} // namespace

LcmPublisher::LcmPublisher(const std::string& url, const std::string& prefix, LatencyWindow* latency)
    : latency_(latency)
{
    lcm_ = lcm_create(url.empty() ? nullptr : url.c_str());
    if (!lcm_) throw std::runtime_error("--lcm-url '" + url + "': LCM could not start on it");
    set_prefix(prefix);
}

LcmPublisher::~LcmPublisher()
{
    if (ack_sub_) lcm_unsubscribe(lcm_, static_cast<lcm_subscription_t*>(ack_sub_));
    if (lcm_) lcm_destroy(lcm_);
}

void LcmPublisher::set_prefix(const std::string& p)
{
    ch_js_ = p + "JOINT_STATE";
    ch_dex_ = p + "DEXTERITY";
    ch_status_ = p + "STATUS";
    ch_alarm_ = p + "ALARM";
    ch_ack_ = p + "ALARM_ACK";
    subscribe();
}

void LcmPublisher::subscribe()
{
    if (ack_sub_) lcm_unsubscribe(lcm_, static_cast<lcm_subscription_t*>(ack_sub_));
    ack_sub_ = lcm_subscribe(lcm_, ch_ack_.c_str(), &LcmPublisher::on_ack_raw, this);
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
        if (self->errors_++ < 10) std::fprintf(stderr, "dexmond: malformed ALARM_ACK (%u bytes), dropped\n", rbuf->data_size);
        return;
    }
    dexmon_alarm_ack_t m;
    std::memset(&m, 0, sizeof m);
    if (dexmon_alarm_ack_t_decode(p, 0, int(rbuf->data_size), &m) < 0) {
        if (self->errors_++ < 10) std::fprintf(stderr, "dexmond: ALARM_ACK of another type, dropped\n");
        return;  // the fingerprint is checked before anything is allocated
    }
    self->push_ack(m, rbuf->recv_utime);
    dexmon_alarm_ack_t_decode_cleanup(&m);
}

void LcmPublisher::push_ack(const dexmon_alarm_ack_t& m, int64_t recv_us)
{
    if (ack_count_ == kAcks) {
        std::fprintf(stderr, "dexmond: ALARM_ACK queue full, ack of code %d dropped\n", m.code);
        return;
    }
    Ack& a = acks_[(ack_head_ + ack_count_) % kAcks];
    a.code = m.code;
    a.instance = m.instance;
    a.recv_us = recv_us;
    std::snprintf(a.operator_name, sizeof a.operator_name, "%s", m.operator_name ? m.operator_name : "");
    ++ack_count_;
}

int LcmPublisher::fileno() const { return lcm_get_fileno(lcm_); }

int LcmPublisher::poll_incoming()
{
    for (int i = 0; i < 64 && lcm_handle_timeout(lcm_, 0) > 0; ++i) {
    }
    return ack_count_;
}

bool LcmPublisher::pop_ack(Ack& out, int64_t not_after_us)
{
    if (ack_count_ == 0 || acks_[ack_head_].recv_us > not_after_us) return false;
    out = acks_[ack_head_];
    ack_head_ = (ack_head_ + 1) % kAcks;
    --ack_count_;
    return true;
}

void LcmPublisher::send(const std::string& channel, int n, int64_t trigger_rx_us)
{
    if (n < 0) {
        if (errors_++ < 10) std::fprintf(stderr, "dexmond: %s: message larger than %d bytes, dropped\n", channel.c_str(), kBuf);
        return;
    }
    if (lcm_publish(lcm_, channel.c_str(), buf_, unsigned(n)) != 0) {
        if (errors_++ < 10) std::fprintf(stderr, "dexmond: %s: lcm_publish failed\n", channel.c_str());
        return;
    }
    if (latency_ && trigger_rx_us > 0) latency_->add(double(realtime_us() - trigger_rx_us));
}

void LcmPublisher::joint_state(const dexmon_joint_state_t& m, int64_t trigger_rx_us)
{
    send(ch_js_, dexmon_joint_state_t_encode(buf_, 0, kBuf, &m), trigger_rx_us);
}
void LcmPublisher::dexterity(const dexmon_dexterity_t& m, int64_t trigger_rx_us)
{
    send(ch_dex_, dexmon_dexterity_t_encode(buf_, 0, kBuf, &m), trigger_rx_us);
}
void LcmPublisher::status(const dexmon_monitor_status_t& m)
{
    send(ch_status_, dexmon_monitor_status_t_encode(buf_, 0, kBuf, &m), 0);
}
void LcmPublisher::alarm(const dexmon_alarm_t& m)
{
    send(ch_alarm_, dexmon_alarm_t_encode(buf_, 0, kBuf, &m), 0);
}

} // namespace dexmon::publish
