// LCM edge of dexmond: lcm_publish()es the core's messages on <prefix>JOINT_STATE / DEXTERITY /
// STATUS / ALARM / ACTUATOR / ALARM_RESULT, inline or through its own thread; receives
// <prefix>ALARM_ACK and ALARM_COMMAND.
#pragma once
#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

#include "dexmon/publish/recorder.hpp"
#include "dexmon/publish/sink.hpp"
#include "dexmon/util/log_throttle.hpp"
#include "dexmon/util/spsc_ring.hpp"
#include "dexmon_alarm_ack_t.h"

typedef struct _lcm_t lcm_t;

namespace dexmon::publish {

struct Ack {
    int32_t code;     // alarm_t.CODE_*, -1 = every alarm
    int32_t instance; // -1 = every instance
    char operator_name[64];
    int64_t recv_us; // LCM receive time (wall clock), us since epoch
};

// An ALARM_COMMAND as received: its bytes (a longer one is cut to kMaxCommand and so
// rejected as malformed by the verifier: size keeps its real length).
struct RawCommand {
    static constexpr size_t kMaxCommand = 1024;
    uint8_t data[kMaxCommand];
    size_t size;     // as received
    int64_t recv_us; // LCM receive time (wall clock), us since epoch
};

// Two ways out, in one order. While the caller keeps up with its input (set_backlog(false))
// and nothing is queued, a message is encoded and lcm_publish()ed at once on the caller's
// thread: the lowest latency, no hand-off. While the caller works off a backlog (a full read
// batch: a fast replay, a live bus it fell behind on), messages are copied into a ring (8 MiB,
// allocated once) that the publisher's thread encodes and publishes in order, so reading never waits on
// LCM; only a full ring makes the caller wait (ring_full_waits()). A message goes inline only
// when the ring is empty, so the order is kept (LCM functions are thread-safe: lcm.h; the
// caller handles incoming acks, poll_incoming()). The publisher's thread runs at the caller's
// priority: at a lower one it can starve beside a busy peer (a real-time lcm-logger on the
// same CPU), never empty the ring, and hold the reader up. Messages are never dropped; the
// destructor publishes every queued message before LCM stops. A Recorder, if given, gets every message
// just before lcm_publish() (same channel, same bytes, same order: one thread publishes at a
// time) and is ticked by the publisher's thread while it is idle (its flush timing).
class LcmPublisher final : public Sink {
public:
    // Throws std::runtime_error naming the URL if LCM cannot start. latency may be null;
    // both threads add to it (LatencyWindow is thread-safe). record may be null; it must
    // outlive the publisher.
    LcmPublisher(const std::string& url, const std::string& prefix, LatencyWindow* latency, Recorder* record = nullptr);
    ~LcmPublisher() override;
    LcmPublisher(const LcmPublisher&) = delete;
    LcmPublisher& operator=(const LcmPublisher&) = delete;

    // SIGHUP: waits until the queued messages are out, then the next go to the new channels;
    // ALARM_ACK is resubscribed there.
    void set_prefix(const std::string& prefix);
    // For the messages of the caller's next turn: true when it read a full batch (more input
    // waits), false when it has caught up.
    void set_backlog(bool backlog) { backlog_ = backlog; }
    // At the end of the caller's turn: wakes the publisher's thread if messages are queued
    // and it sleeps; while working off a backlog only once 256 KiB (~500 messages) are queued
    // or an ALARM is (a wake-up is an eventfd write, microseconds of the caller's time: once per
    // turn would be a noticeable share of a fast replay; an alarm must not wait behind a backlog).
    void flush();
    // Handle pending incoming messages (acks, commands) without blocking, on the caller's
    // thread, every turn of its loop, until the queues are full or nothing more waits (what
    // does not fit stays in LCM's and the kernel's buffers for the next call, and is neither
    // lost nor counted); returns how many acks and commands wait. (Here rather than on the
    // LCM thread, which under load reaches LCM's notification late.)
    int poll_incoming();
    // Pop the oldest received ack if it was received at or before not_after_us (a live
    // daemon still working off a backlog applies an ack where it falls in the bus time
    // line, not ahead of the frames before it); false when none is due.
    bool pop_ack(Ack& out, int64_t not_after_us);
    // The same for <prefix>ALARM_COMMAND (64 waiting at most; more, received all the same in
    // one LCM dispatch, are dropped and counted: commands_dropped, in STATUS).
    bool pop_command(RawCommand& out, int64_t not_after_us);
    const std::string& command_channel() const { return ch_cmd_; }
    int64_t commands_dropped() const { return cmd_dropped_; }

    void joint_state(const dexmon_joint_state_t& m, int64_t trigger_rx_us) override;
    void dexterity(const dexmon_dexterity_t& m, int64_t trigger_rx_us) override;
    void status(const dexmon_monitor_status_t& m) override;
    void alarm(const dexmon_alarm_t& m) override;
    void actuator(const dexmon_actuator_health_t& m) override;
    void result(const uint8_t* data, size_t n) override;

    // Times a message found the ring full and waited for the publisher's thread, count.
    int64_t ring_full_waits() const { return full_waits_; }

private:
    enum Tag : uint32_t { JOINT_STATE, DEXTERITY, STATUS, ALARM, ACTUATOR, RESULT, kChannels };
    template <class M, class Enc> void queue(Tag tag, const M& m, Enc encode, int64_t trigger_rx_us);
    void* reserve(size_t size);
    void wake();
    void publish(Tag tag, const uint8_t* data, size_t size, int64_t trigger_rx_us); // either thread
    void too_large();                                                               // either thread
    // publisher's thread
    void run();
    bool drain();
    void apply_prefix(const std::string& prefix);
    static void on_ack_raw(const lcm_recv_buf_t* rbuf, const char* channel, void* user);
    static void on_command_raw(const lcm_recv_buf_t* rbuf, const char* channel, void* user);
    void push_ack(const dexmon_alarm_ack_t& m, int64_t recv_us);
    bool may_log();
    void flush_log(); // the summary of the lines held back, once their second is over

    static constexpr size_t kMaxMessage = 16384;
    util::SpscRing ring_{size_t(8) << 20};
    int64_t full_waits_ = 0;
    bool backlog_ = false;
    bool alarm_queued_ = false; // an ALARM went into the ring this turn
    uint8_t buf_[kMaxMessage];  // the caller's inline encoding
    uint8_t enc_[kMaxMessage];  // the publisher's thread's encoding of flat records
    lcm_t* lcm_ = nullptr;
    void* ack_sub_ = nullptr;
    void* cmd_sub_ = nullptr;
    LatencyWindow* latency_;
    Recorder* record_;
    std::string url_;
    std::string ch_[kChannels], ch_ack_, ch_cmd_; // changed by the caller only with the ring empty
    int wake_fd_ = -1;                            // eventfd: the caller wakes a sleeping publisher
    std::atomic<bool> sleeping_{false}, stop_{false};
    std::mutex log_mu_;
    util::LogThrottle log_{10, 1000000}; // error lines: at most 10 a second
    static constexpr int kAcks = 32;     // the caller's thread only (poll_incoming, pop_ack)
    Ack acks_[kAcks];
    int ack_head_ = 0, ack_count_ = 0;
    static constexpr int kCommands = 64; // the caller's thread only, like the acks
    // ALARM_COMMANDs liblcm holds for poll_incoming: 6.5 s of 10,000 a second (each its size
    // in liblcm's ring); more are lost uncounted (liblcm tells nobody)
    static constexpr int kLcmCommandQueue = 65536;
    RawCommand cmds_[kCommands];
    int cmd_head_ = 0, cmd_count_ = 0;
    int64_t cmd_dropped_ = 0;
    std::thread thread_;
};

// True if an encoded alarm_ack_t is safe to hand to lcm-gen's decoder: at most 4 KiB, both
// strings within the buffer and NUL-terminated, nothing after them (fuzz findings 3 and 4).
bool ack_wire_ok(const uint8_t* data, size_t size);

} // namespace dexmon::publish
