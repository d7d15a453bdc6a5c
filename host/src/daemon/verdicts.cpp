// alarm_result_t from a verified command, signed with its operator's key (verdicts.hpp).
#include "dexmon/daemon/verdicts.hpp"

#include <cstdio>
#include <cstring>

namespace dexmon::daemon {

void Verdicts::begin(const command::Command& c, const uint8_t* wire, size_t n) noexcept
{
    std::memset(&m_, 0, sizeof m_);
    command::set(op_, c.operator_id);
    m_.seq = c.seq;
    uint8_t digest[32];
    command::sha256(wire, n, digest);
    std::memcpy(m_.command_sha256, digest, sizeof digest);
    n_changed_ = 0;
    collecting_ = true;
}

void Verdicts::changed(int32_t code, int32_t instance, int8_t state) noexcept
{
    if (!collecting_ || n_changed_ == kMaxChanged) return;
    code_[n_changed_] = code;
    instance_[n_changed_] = instance;
    state_[n_changed_] = state;
    ++n_changed_;
}

int Verdicts::finish(int8_t outcome, const char* text, const char* arm_id, const command::Key& key, const char* channel,
                     int64_t t_us, uint8_t* out, size_t cap) noexcept
{
    collecting_ = false;
    command::set(arm_, arm_id);
    std::snprintf(text_, sizeof text_, "%s", text);
    m_.utime = t_us;
    m_.arm_id = arm_;
    m_.operator_id = op_;
    m_.outcome = outcome;
    m_.text = text_;
    m_.num_changed = int16_t(n_changed_);
    m_.changed_code = code_;
    m_.changed_instance = instance_;
    m_.changed_state = state_;
    std::memset(m_.mac, 0, sizeof m_.mac);
    const int n = dexmon_alarm_result_t_encode(out, 0, int(cap < kMaxResult ? cap : kMaxResult), &m_);
    if (n < 0 || !command::sign_wire(key.key, channel, out, size_t(n))) return -1;
    return n;
}

} // namespace dexmon::daemon
