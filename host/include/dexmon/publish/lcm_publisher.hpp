// LCM edge of dexmond: encodes the core's messages into fixed buffers and lcm_publish()es
// the bytes on <prefix>JOINT_STATE / DEXTERITY / STATUS / ALARM; receives <prefix>ALARM_ACK.
#pragma once
#include <cstdint>
#include <string>

#include "dexmon/publish/sink.hpp"
#include "dexmon_alarm_ack_t.h"

typedef struct _lcm_t lcm_t;

namespace dexmon::publish {

struct Ack {
    int32_t code;      // alarm_t.CODE_*, -1 = every alarm
    int32_t instance;  // -1 = every instance
    char operator_name[64];
    int64_t recv_us;   // LCM receive time (wall clock), us since epoch
};

class LcmPublisher final : public Sink {
public:
    // Throws std::runtime_error naming the URL if LCM cannot start. latency may be null.
    LcmPublisher(const std::string& url, const std::string& prefix, LatencyWindow* latency);
    ~LcmPublisher() override;
    LcmPublisher(const LcmPublisher&) = delete;
    LcmPublisher& operator=(const LcmPublisher&) = delete;

    void set_prefix(const std::string& prefix); // SIGHUP: resubscribes ALARM_ACK
    int fileno() const;
    // Handle pending incoming messages (acks) without blocking; returns how many acks wait.
    int poll_incoming();
    // Pop the oldest received ack if it was received at or before not_after_us (a live
    // daemon still working off a backlog applies an ack where it falls in the bus time
    // line, not ahead of the frames before it); false when none is due.
    bool pop_ack(Ack& out, int64_t not_after_us);

    void joint_state(const dexmon_joint_state_t& m, int64_t trigger_rx_us) override;
    void dexterity(const dexmon_dexterity_t& m, int64_t trigger_rx_us) override;
    void status(const dexmon_monitor_status_t& m) override;
    void alarm(const dexmon_alarm_t& m) override;

    int64_t publish_errors() const { return errors_; }

private:
    static void on_ack_raw(const lcm_recv_buf_t* rbuf, const char* channel, void* user);
    void push_ack(const dexmon_alarm_ack_t& m, int64_t recv_us);
    void send(const std::string& channel, int n, int64_t trigger_rx_us);
    void subscribe();

    lcm_t* lcm_ = nullptr;
    void* ack_sub_ = nullptr;
    LatencyWindow* latency_;
    std::string ch_js_, ch_dex_, ch_status_, ch_alarm_, ch_ack_;
    static constexpr int kBuf = 16384;
    uint8_t buf_[kBuf];
    static constexpr int kAcks = 32;
    Ack acks_[kAcks];
    int ack_head_ = 0, ack_count_ = 0;
    int64_t errors_ = 0;
};

// True if an encoded alarm_ack_t is safe to hand to lcm-gen's decoder: at most 4 KiB, both
// strings within the buffer and NUL-terminated, nothing after them (fuzz findings 3 and 4).
bool ack_wire_ok(const uint8_t* data, size_t size);

} // namespace dexmon::publish
