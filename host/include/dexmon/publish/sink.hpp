// Where the daemon core's messages go (LCM in dexmond, a recorder in tests), and a fixed-size
// window of latency samples with percentiles for the 1 Hz status. No heap after construction.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <mutex>

#include "dexmon_actuator_health_t.h"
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
    virtual void actuator(const dexmon_actuator_health_t& m) = 0;
    // An encoded, signed alarm_result_t (daemon/verdicts.hpp) for <prefix>ALARM_RESULT.
    virtual void result(const uint8_t* data, size_t n) { (void)data, (void)n; }
};

// Latency samples (us) of the current status period: the most recent kCapacity are kept;
// percentiles by nth_element over a preallocated copy (nearest rank). Thread-safe: both of
// LcmPublisher's threads add, the core takes the period's figures.
class LatencyWindow {
public:
    static constexpr size_t kCapacity = 4096;
    struct Figures {
        double p50_us = 0, p99_us = 0, max_us = 0; // 0 when no sample
    };
    void add(double us) noexcept;
    // The figures of the samples added since the last take, and a new period.
    Figures take() noexcept;

private:
    double percentile(double p, size_t n) noexcept;
    std::mutex mu_;
    std::array<double, kCapacity> v_{};
    std::array<double, kCapacity> scratch_{};
    size_t n_ = 0; // samples added since the last take
    double max_ = 0;
};

} // namespace dexmon::publish
