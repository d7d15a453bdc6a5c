// The input adapter of a bus a DBC describes: frames decoded against the DBC (dbc.hpp) and
// turned into readings through the signal map (dbc_map.hpp), in SI units.
//
// Messages: those the map names, in DBC order. A frame of another id, a remote or FD frame:
// no slot (unmapped). Verdicts: fewer bytes than the message's length, a multiplexer value the
// DBC does not know, a mapped float that is not finite, an unmapped heartbeat value, a SYNC
// counter outside 1..240 -> INVALID; a rolling counter (the map's `counters`) or the SYNC
// counter: the last accepted value again -> REPEATED, +1 -> OK, else OK_SOME_LOST with the
// frames between; else OK. Readings: a frame of a joint's position message (that carries the
// position) -> JOINT; of its current's message -> MOTOR; of a pressure input's message ->
// PRESSURE; each once every input it holds has been heard, from the latest value of each
// (so inputs may come from other messages, or a multiplexed one's pages); the flags of every
// mapped flag heard so far. Example (vendor_arm.dbc): `1C0A1003#C1EFFFC400002006` -> JOINT,
// joint 3, q_rad = -29.999878 deg, qd_rad_s = -0.12 deg/s, MOTOR_ENABLED (drive_state ACTIVE).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "dexmon/adapter/dbc.hpp"
#include "dexmon/adapter/dbc_map.hpp"
#include "dexmon/adapter/input.hpp"

namespace dexmon::adapter {

class DbcAdapter final : public Adapter {
public:
    // Throws ConfigError naming the map's file and line: a message whose frame would carry
    // more readings than a Decoded holds, or inputs of two nodes that claim one message's node.
    DbcAdapter(DbcDatabase db, SignalMap map);
    DbcAdapter(const DbcAdapter&) = delete; // its inputs point into its map
    DbcAdapter& operator=(const DbcAdapter&) = delete;
    const char* name() const override { return "dbc"; }
    const std::vector<MessageInfo>& messages() const override { return messages_; }
    const std::vector<NodeInfo>& nodes() const override { return nodes_; }
    void decode(const can::Frame& f, Decoded& out) noexcept override;
    void reset() noexcept override;

    // The expected period of the message in SLOT, us (the map's period_ms, else the DBC's
    // GenMsgCycleTime; 0: none given).
    int64_t period_us(int slot) const noexcept { return slots_[size_t(slot)].period_us; }
    const DbcDatabase& database() const noexcept { return db_; }
    const SignalMap& map() const noexcept { return map_; }

private:
    // What one message's frames update and emit, precomputed.
    struct Slot {
        int message = -1;        // index into db_.messages
        int line = 0;            // the map's line of its first input
        int node = -1;           // the node slot its inputs belong to, -1: none or several
        int counter = -1;        // index into map_.counters, -1: none
        bool sync = false;       // the set trigger
        uint8_t joint_state = 0; // bit j: JOINT of joint j + 1
        uint8_t joint_motor = 0; // bit j: MOTOR of joint j + 1
        bool pressure = false;   // PRESSURE
        int heartbeat = -1;      // NMT of this node slot
        std::vector<int> inputs; // indices into inputs_ of the inputs it carries
        std::vector<int> checks; // those valid() looks at: floats, heartbeats
        int64_t period_us = 0;
    };
    enum class Role : uint8_t { kValue, kFlag, kNmt, kCounter };
    // A mapped input and its latest value (SI; 0/1 for a flag; the NMT state; a counter's raw
    // value), with what the hot path reads of its MapInput copied in.
    struct Input {
        const MapInput* in = nullptr; // into map_
        uint16_t signal = 0;          // its index in the message
        int node = -1;                // node slot, -1: none
        Role role = Role::kValue;
        bool checked = false; // a float or a heartbeat (valid() looks at it)
        double scale = 1, offset = 0;
        double value = 0;
        bool seen = false;
        // The raw value as an integer: DbcValue::raw is sign-extended (flags, states and
        // counters are integer signals of at most 64 bits).
        static int64_t raw(const DbcValue& v) noexcept { return int64_t(v.raw); }
    };
    // The indices into inputs_ of one node's inputs (-1: unmapped).
    struct NodeInputs {
        int q = -1, qd = -1, current = -1, speed = -1, winding = -1;
        int flags[kMapFlags] = {-1, -1, -1, -1, -1, -1};
        int pressure = -1, temperature = -1, fault = -1, heartbeat = -1;
    };

    int add_input(const MapInput& in, int node, Role role);
    void add_slots();
    void add_readings();
    int slot_of_input(int i) const noexcept;
    bool valid(const Slot& s) const noexcept;
    static int nmt_of(const MapInput& in, int64_t raw) noexcept;
    void sync_verdict(const Slot& s, Decoded& d) noexcept;
    void counter_verdict(const Slot& s, Decoded& d) noexcept;
    void update(const Slot& s) noexcept;
    void emit(const Slot& s, Decoded& d) noexcept;
    bool present(int i) const noexcept;
    bool heard(int i) const noexcept { return i < 0 || inputs_[size_t(i)].seen; }
    double value(int i) const noexcept { return i < 0 ? 0.0 : inputs_[size_t(i)].value; }
    void flags_of(int joint, Reading& r) const noexcept;

    DbcDatabase db_;
    SignalMap map_;
    std::vector<MessageInfo> messages_;
    std::vector<NodeInfo> nodes_;
    std::vector<Slot> slots_;
    std::vector<int> slot_of_; // per DBC message: its slot, -1
    std::vector<Input> inputs_;
    NodeInputs node_[kNodeSlots];
    std::vector<int32_t> last_counter_; // per map_.counters: the last accepted value, -1: none
    int32_t last_sync_ = 0;             // 0: none yet
    std::vector<DbcValue> values_;      // decode()'s output, sized for the widest message
};

// The adapter of DBC_PATH and the signal map MAP_PATH; throws ConfigError naming the file and line.
std::unique_ptr<Adapter> make_dbc_adapter(const std::string& dbc_path, const std::string& map_path);

} // namespace dexmon::adapter
