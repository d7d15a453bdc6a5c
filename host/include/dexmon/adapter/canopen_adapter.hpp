// The input adapter of a CANopen arm, listened to only: CiA 402 drives (one per joint) and a
// CiA 404 measuring device, each described by its DCF/EDS (canopen_od.hpp), CiA 301 services.
//
// Messages (STATUS's order): SYNC 0x080, then per node (joints 1..6, the pressure device) its
// valid TPDOs, its EMCY 0x080+id and its heartbeat 0x700+id. Verdicts: SYNC: DLC 0 (no
// counter) or DLC 1 with a counter 1..240, else INVALID; with a counter, continuity as
// dexmon's SYNC (REPEATED, OK_SOME_LOST with the SYNCs lost). TPDO: fewer bytes than its
// mapping -> INVALID (more are ignored, CiA 301). EMCY: DLC 8 (error code, error register,
// 5 manufacturer bytes), else INVALID. Heartbeat: DLC 1 with 0x00, 0x04, 0x05 or 0x7F.
// Readings, in SI units, from the objects the DCF maps (any TPDO, any position, any length):
//   JOINT once a SYNC period's TPDOs mapping 0x6041, 0x6064, 0x606C have all come (the group
//     starts again at each SYNC): q = 0x6064 * 2 pi / (0x608F.1 / 0x608F.2 * 0x6091.1 /
//     0x6091.2) rad (position increments: encoder increments per motor revolution times the
//     gear's motor revolutions per shaft revolution), qd = 0x606C in the same increments per
//     second. Statusword (CiA 402): operation enabled -> MOTOR_ENABLED; FAULT or fault
//     reaction active -> fault (DRIVE_FAULT), ENCODER_FAULT and DRIVER_FAULT (the joint is not
//     valid: its drive's values are not to be trusted); bit 7 warning -> OVER_TEMPERATURE; bit
//     11 internal limit active -> LIMIT_SWITCH.
//   MOTOR when the TPDOs mapping 0x6078 have come: current = 0x6078 (per mille of the motor
//     rated current 0x6075, mA) * 0x6075 / 1e6 A; motor speed = qd times the gear ratio; no
//     winding temperature (0).
//   PRESSURE when the device's TPDOs mapping its channels' process values (0x9130 INTEGER32,
//     0x7130 INTEGER16, 0x6130 REAL32) and status (0x6150) have come: the channel whose SI
//     unit 0x6131 is a pressure (bar 0x4E, Pa 0x22, with the CiA 303-2 prefix) is the
//     pressure (gauge), the one in degC (0x2D) the oil temperature; integers times
//     10^-0x6132 (decimal digits); fault: status bit 0 (not valid), 1 or 2 (overload) of the
//     pressure channel.
//   NMT from each heartbeat; EMCY from each EMCY (counted per node, emcy_count()).
// Nodes are lost only after their first heartbeat (CiA 301), heartbeat_timeout_s after the last.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "dexmon/adapter/canopen_od.hpp"
#include "dexmon/adapter/input.hpp"
#include "dexmon/config/config.hpp"

namespace dexmon::adapter {

// The name of a CiA 301 / CiA 402 emergency error code ("incremental sensor 1 fault"), else of
// its class ("current", "device specific").
const char* emcy_name(uint16_t code) noexcept;

class CanopenAdapter final : public Adapter {
public:
    // Reads every node's DCF (paths resolved); throws ConfigError naming the file and line.
    explicit CanopenAdapter(const CanopenConfig& cfg);
    const char* name() const override { return "canopen"; }
    const std::vector<MessageInfo>& messages() const override { return messages_; }
    const std::vector<NodeInfo>& nodes() const override { return nodes_; }
    void decode(const can::Frame& f, Decoded& out) noexcept override;
    void reset() noexcept override;

    int64_t emcy_count(int slot) const noexcept { return state_[size_t(slot)].emcy; }
    uint16_t last_emcy_code(int slot) const noexcept { return state_[size_t(slot)].last_code; }

    // What a mapped object is to the monitor.
    enum class Role : uint8_t { NONE, STATUSWORD, POSITION, VELOCITY, CURRENT, PRESSURE, TEMPERATURE, STATUS };
    enum Group : uint8_t { kJointGroup, kMotorGroup, kEnvGroup, kGroups };

private:
    struct Entry {
        PdoEntry e;
        Role role = Role::NONE;
        double scale = 1; // SI per raw unit
    };
    struct Pdo {
        std::vector<Entry> entries;
        int bytes = 0;
        uint8_t groups = 0; // bit g: it carries group g's objects
    };
    struct Node {
        int joint = 0; // 1..6, 0 for the pressure device
        std::vector<Pdo> pdos;
        std::array<uint32_t, kGroups> group{};  // the PDOs (bits) each group needs
        std::array<bool, kGroups> sync_group{}; // all its PDOs synchronous: it starts at SYNC
        double gear = 1;                        // motor revolutions per joint revolution
        bool statusword = false;                // a TPDO maps 0x6041
    };
    struct Live {
        std::array<uint32_t, kGroups> got{};
        uint16_t statusword = 0;
        double q = 0, qd = 0, current = 0, pressure = 0, temperature = 0;
        uint8_t status = 0;
        int64_t emcy = 0;
        uint16_t last_code = 0;
    };
    enum class Kind : uint8_t { SYNC, TPDO, EMCY, HEARTBEAT };
    struct Ref {
        Kind kind;
        int8_t node;
        int16_t pdo;
    };

    void add_node(int slot, const std::string& name, const CanopenNodeConfig& c, int joint);
    void joint_scaling(const ObjectDictionary& od, Node& n, std::vector<Entry*>& entries);
    void env_scaling(const ObjectDictionary& od, std::vector<Entry*>& entries);
    void add_message(uint32_t id, const std::string& name, Ref r);
    void sync(const can::Frame& f, Decoded& d) noexcept;
    void tpdo(const Ref& r, const can::Frame& f, Decoded& d) noexcept;
    void emcy(const can::Frame& f, Decoded& d) noexcept;
    void heartbeat(const can::Frame& f, Decoded& d) noexcept;
    void emit(int slot, int group, Decoded& d) noexcept;

    std::vector<MessageInfo> messages_;
    std::vector<NodeInfo> nodes_;
    std::vector<Ref> refs_;               // per message slot
    std::array<int16_t, 2048> slot_of_{}; // message slot of each 11-bit id, -1 none
    std::array<Node, kNodeSlots> node_{};
    std::array<Live, kNodeSlots> state_{};
    uint8_t last_sync_ = 0; // 0: none yet
};

} // namespace dexmon::adapter
