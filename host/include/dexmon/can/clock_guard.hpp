// Between a CAN source's receive stamps and the daemon's clock: a lone stamp far from its
// neighbours' is a timestamp fault, a step of the source's clock is bridged once. Pure.
//
// Example (a bus at ~4 kHz, stamps in s; kMaxJumpUs = 2 s):
//   0.0001 0.0002 10.0003 0.0004 ...   -> the third frame is a FAULT: delivered at 0.0002
//                                          (the latest good time), the time never jumps
//   0.0001 0.0002 3600.0003 3600.0004 ... (8 frames on, the SYNC counter running on)
//                                       -> a STEP of +3600 s bridged: 0.0001 0.0002 0.0003 ...
//   the same jump with the SYNC counter not running on -> a GAP: the bus really was silent,
//                                          the stamps are taken as they are
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>

#include "dexmon/can/frame_source.hpp"

namespace dexmon::can {

// Rules (tests/unit/test_clock_guard.cpp has them as a table):
// - The reference is the latest accepted (corrected) time: the last frame's, or what
//   observe() reported (a live source's clock while it read everything stamped before).
// - A frame within kMaxJumpUs of the reference either way is accepted as it is (a small step
//   back stays a late frame for the core, as before). A frame further away is held, with
//   the frames after it, until one of:
//   * a frame is back within kMaxJumpUs of the reference: every held frame is a FAULT,
//     delivered at the reference time (so it neither advances nor rewinds the time);
//   * kConfirm frames lie on the held one's time base: a jump back is a STEP (time does not
//     run backwards); a jump forward is a STEP when the first SYNC held continues the SYNC
//     counter of the last one before (counter + 1; a clock step does not interrupt the bus)
//     and a GAP otherwise (the counter jumped, or no SYNC to tell within kHold frames: the
//     bus really was silent; the stamps are kept, the run's latest is the reference). A
//     STEP moves every later stamp by the step: the first held SYNC lands one SYNC period
//     (the median of the last 8; one per step of its counter) after the last SYNC, if that
//     puts the first held frame within kMaxJumpUs after the reference; else the first held
//     frame lands the last inter-frame gap after it;
//   * a frame far from both: the held frames are FAULTs, this one is held anew.
//   finish() (end of input) decides a held run of kConfirm frames or more as above, a
//   shorter one as FAULTs.
// - Without step bridging (a live source: the system clock's steps are RealtimeSteps'
//   business, and a run of stamps far behind is frames the kernel queued late under load,
//   not a step), a run of kConfirm is released as it is, as a GAP either way.
// - Every frame comes out once, in the order it went in, never more than kMaxJumpUs before
//   the latest stamp out before it; pop() every ready frame before the next push() (at most
//   kHold + 1 become ready at once). No allocation.
class ClockGuard {
public:
    // Twice the HEARTBEAT period (doc/PROTOCOL.md: 1 s): a bus with any node alive never pauses
    // longer, and a jump below it moves no timeout of the protocol's by much.
    static constexpr int64_t kMaxJumpUs = 2000000;
    static constexpr int kConfirm = 8; // frames on a new time base that make it a step
    static constexpr int kHold = 64;   // frames held at most while deciding
    static constexpr uint32_t kSyncId = 0x080;

    // bridge_steps: a log's guard (true) or a live socket's (false, see the rules above).
    explicit ClockGuard(bool bridge_steps = true) : bridge_steps_(bridge_steps) {}

    enum class Kind : uint8_t { FAULT, STEP, GAP };
    struct Event {
        Kind kind;
        int64_t where;   // the caller's tag of the (first) frame concerned: a log line, a frame number
        int64_t jump_us; // its stamp minus the reference (FAULT, GAP) or the step bridged (STEP)
    };

    // One frame in arrival order, its raw stamp in f.rx_us; `where` comes back in its Event.
    void push(const Frame& f, int64_t where) noexcept;
    // The source's clock (corrected) reached now_us and every frame stamped before it was
    // pushed (a live socket seen empty): the reference moves up to it. Ignored while holding.
    void observe(int64_t now_us) noexcept;
    // No more input: decide the frames held.
    void finish() noexcept;
    // The next decided frame, its stamp corrected; false if none is ready.
    bool pop(Frame& out) noexcept;
    // The next event (an event beyond kEvents not yet popped is counted, not kept).
    bool pop_event(Event& e) noexcept;

    bool holding() const noexcept { return n_held_ > 0; }
    size_t ready() const noexcept { return n_ready_; }
    int64_t reference_us() const noexcept { return ref_us_; }
    int64_t offset_us() const noexcept { return offset_us_; } // raw - corrected
    int64_t faults() const noexcept { return faults_; }
    int64_t steps() const noexcept { return steps_; }
    int64_t gaps() const noexcept { return gaps_; }

private:
    struct Item {
        Frame f;
        int64_t where;
    };
    static constexpr size_t kCap = 256; // ring of ready + held frames (>= 2 kHold + 2)
    static constexpr size_t kEvents = 256;

    Item& at(size_t i) noexcept { return q_[(head_ + i) % kCap]; }
    void accept(Frame f, int64_t where) noexcept; // f.rx_us corrected
    void hold(const Frame& f, int64_t where) noexcept;
    void fault_held() noexcept;
    void decide(bool at_end) noexcept;
    void release_held(int64_t offset_change) noexcept;
    int first_held_sync() noexcept;
    void event(Kind k, int64_t where, int64_t jump) noexcept;
    int64_t sync_period_us() const noexcept;

    bool bridge_steps_;
    std::array<Item, kCap> q_{};
    size_t head_ = 0, n_ready_ = 0, n_held_ = 0;
    bool started_ = false;
    int64_t ref_us_ = 0, offset_us_ = 0, last_gap_us_ = 0;
    int64_t cand_last_raw_ = 0;        // the latest raw stamp of the held run
    int last_sync_counter_ = -1;       // of the last SYNC accepted (or faulted), -1: none yet
    std::array<int64_t, 9> sync_us_{}; // corrected times of the last accepted SYNCs (a ring)
    size_t n_sync_ = 0;
    std::array<Event, kEvents> ev_{};
    size_t ev_head_ = 0, n_ev_ = 0;
    int64_t faults_ = 0, steps_ = 0, gaps_ = 0;
};

// Steps of the system clock (CLOCK_REALTIME, which kernel rx stamps use) seen against
// CLOCK_MONOTONIC: their difference changes only when the clock is set (NTP's slewing moves it
// by ppm). A change above ClockGuard::kMaxJumpUs between two readings is a step; it is
// bridged: corrected times are realtime - bridged_us(), so a live source's time runs on
// without it. Example: realtime set back 1 h at mono 10 s -> bridged_us() = -3600 s from then.
class RealtimeSteps {
public:
    // realtime and monotonic read back to back; true when this reading found a step.
    bool update(int64_t realtime_us, int64_t mono_us) noexcept;
    // What update() would make of the reading, without recording it (for const readers).
    int64_t correct(int64_t realtime_us, int64_t mono_us) const noexcept;
    int64_t bridged_us() const noexcept { return bridged_us_; }
    int64_t steps() const noexcept { return steps_; }
    int64_t last_step_us() const noexcept { return last_step_us_; }

private:
    bool init_ = false;
    int64_t last_off_us_ = 0, bridged_us_ = 0, steps_ = 0, last_step_us_ = 0;
};

} // namespace dexmon::can
