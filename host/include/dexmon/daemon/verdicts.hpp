// dexmond's answer to an operator's command whose MAC verified: an alarm_result_t (the outcome,
// the reason in words, the alarms it changed) encoded and signed with that operator's key.
#pragma once
#include <cstddef>
#include <cstdint>

#include "dexmon/command/command.hpp"
#include "dexmon_alarm_result_t.h"

namespace dexmon::daemon {

// Example: v.begin(c, wire, n); (apply, with v.changed(1, 1, STATE_SHELVED) per change);
// int k = v.finish(OUTCOME_APPLIED, "applied", "arm7", key, "DEXMON_ALARM_RESULT", t, buf, sizeof buf)
// -> an encoding of k bytes whose last 32 are the HMAC of alarm_result_t.lcm. Fixed storage, no heap.
class Verdicts {
public:
    static constexpr size_t kMaxResult = command::kMaxSigned;
    static constexpr int kMaxChanged = 64; // alarm::Bank::kMaxSlots
    static constexpr size_t kMaxText = 256;

    // A new result for command c (its bytes: the digest); collects changes until finish().
    void begin(const command::Command& c, const uint8_t* wire, size_t n) noexcept;
    bool collecting() const noexcept { return collecting_; }
    void changed(int32_t code, int32_t instance, int8_t state) noexcept;
    int changes() const noexcept { return n_changed_; }
    // Encodes and signs the result on `channel`; its size, or -1 (never for a valid command).
    int finish(int8_t outcome, const char* text, const char* arm_id, const command::Key& key, const char* channel,
               int64_t t_us, uint8_t* out, size_t cap) noexcept;

private:
    dexmon_alarm_result_t m_{};
    char op_[command::kMaxOperator] = "", arm_[command::kMaxArm] = "", text_[kMaxText] = "";
    int32_t code_[kMaxChanged] = {}, instance_[kMaxChanged] = {};
    int8_t state_[kMaxChanged] = {};
    int n_changed_ = 0;
    bool collecting_ = false;
};

} // namespace dexmon::daemon
