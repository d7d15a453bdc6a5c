// Where the daemon core's messages go (LCM in dexmond, a recorder in tests), and a fixed-size
// window of latency samples with percentiles for the 1 Hz status. No heap after construction.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>

#include "dexmon_alarm_t.h"
#include "dexmon_dexterity_t.h"
#include "dexmon_joint_state_t.h"
#include "dexmon_monitor_status_t.h"

namespace dexmon::publish {

// The messages are the generated LCM C structs; their array pointers point into storage the
// core owns and reuses, so a sink must copy what it keeps. trigger_rx_us: rx time of the
// frame that completed the sample set (0 when a deadline closed it): frame->publish latency.
class Sink {
public:
    virtual ~Sink() = default;
    virtual void joint_state(const dexmon_joint_state_t& m, int64_t trigger_rx_us) = 0;
    virtual void dexterity(const dexmon_dexterity_t& m, int64_t trigger_rx_us) = 0;
    virtual void status(const dexmon_monitor_status_t& m) = 0;
    virtual void alarm(const dexmon_alarm_t& m) = 0;
};

// Latency samples (us) of the current status period: the most recent kCapacity are kept;
// percentiles by nth_element over a preallocated copy (nearest rank).
class LatencyWindow {
public:
    static constexpr size_t kCapacity = 4096;
    void add(double us) noexcept;
    // p in [0, 100]; 0 when empty.
    double percentile(double p) noexcept;
    double max() const noexcept { return n_ ? max_ : 0.0; }
    size_t size() const noexcept { return n_ < kCapacity ? n_ : kCapacity; }
    void reset() noexcept { n_ = 0; max_ = 0; }

private:
    std::array<double, kCapacity> v_{};
    std::array<double, kCapacity> scratch_{};
    size_t n_ = 0; // samples added since reset
    double max_ = 0;
};

} // namespace dexmon::publish
