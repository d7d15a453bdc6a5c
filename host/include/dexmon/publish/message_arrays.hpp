// The variable-length members of the messages dexmond builds (lcm-gen's C structs point at
// them): one list per type, from which the builder wires them and the publisher copies them.
//
// each_array(m, f) calls f(member pointer, element count) for each array, sized by the
// struct's count field (num_joints, num_ids, num_nodes), in the struct's order, and for each
// string that a copy must carry (strlen + 1; 0 while unset). A new array field is one line here.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <type_traits>

#include "dexmon_actuator_health_t.h"
#include "dexmon_dexterity_t.h"
#include "dexmon_joint_state_t.h"
#include "dexmon_monitor_status_t.h"

namespace dexmon::publish {

inline int string_count(const char* s) { return s ? int(std::strlen(s)) + 1 : 0; }

template <class F> void each_array(dexmon_joint_state_t& m, F f)
{
    const int n = m.num_joints;
    f(m.q_rad, n), f(m.qd_rad_s, n), f(m.qdd_rad_s2, n), f(m.motor_current_a, n);
    f(m.motor_speed_rad_s, n), f(m.winding_temp_c, n), f(m.flags, n), f(m.valid, n);
}
template <class F> void each_array(dexmon_dexterity_t& m, F f)
{
    const int n = m.num_joints;
    f(m.oil, string_count(m.oil));
    f(m.tau_v_nm, n), f(m.tau_vref_nm, n), f(m.qd_lim_rad_s, n), f(m.tau_mod_nm, n), f(m.tau_mod_dry_nm, n);
}
template <class F> void each_array(dexmon_actuator_health_t& m, F f)
{
    const int n = m.num_joints;
    f(m.identified, n), f(m.friction_identified, n), f(m.viscosity_ratio_joint, n), f(m.viscosity_ratio_joint_se, n);
    f(m.b_nm_s_rad, n), f(m.tau_v_measured_nm, n), f(m.seal_friction_nm, n), f(m.seal_friction_se_nm, n);
    f(m.residual_rms_nm, n), f(m.samples, n);
}
template <class F> void each_array(dexmon_monitor_status_t& m, F f)
{
    const int i = m.num_ids, n = m.num_nodes;
    f(m.can_id, i), f(m.frames_ok, i), f(m.frames_ok_some_lost, i), f(m.frames_lost, i), f(m.frames_repeated, i);
    f(m.frames_wrong_crc, i), f(m.frames_invalid, i);
    f(m.node_id, n), f(m.node_nmt_state, n), f(m.node_lost, n), f(m.node_awaited, n), f(m.node_heartbeat_age_s, n);
}

constexpr size_t pad8(size_t n) { return (n + 7) & ~size_t(7); }

// The bytes m's arrays take (its count fields set), each part 8-byte aligned.
template <class M> size_t array_bytes(M& m)
{
    size_t n = 0;
    each_array(m, [&](auto*& p, int count) {
        using T = std::remove_pointer_t<std::remove_reference_t<decltype(p)>>;
        if constexpr (!std::is_same_v<T, char>) n += pad8(sizeof(T) * size_t(count));
    });
    return n;
}

// Points every array of m (its count fields set) at consecutive 8-byte aligned parts of
// `store` (std::array or std::vector of uint64_t), zeroed; strings are left to the caller.
// Throws std::logic_error when store is too small (the builder sizes it once, at its start).
template <class M, class Store> void wire_arrays(M& m, Store& store)
{
    std::fill(store.begin(), store.end(), uint64_t(0));
    uint8_t* at = reinterpret_cast<uint8_t*>(store.data());
    uint8_t* const end = at + store.size() * sizeof(uint64_t);
    each_array(m, [&](auto*& p, int count) {
        using T = std::remove_pointer_t<std::remove_reference_t<decltype(p)>>;
        if constexpr (!std::is_same_v<T, char>) {
            const size_t bytes = pad8(sizeof(T) * size_t(count));
            if (at + bytes > end) throw std::logic_error("message arrays: the storage is too small");
            p = reinterpret_cast<T*>(at);
            at += bytes;
        }
    });
}

} // namespace dexmon::publish
