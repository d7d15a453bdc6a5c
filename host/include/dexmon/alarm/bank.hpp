// The alarm bank: one ISA-18.2 machine per instance of every row of an alarm table, set up
// from the YAML's sections, driven by a clock, the rules' inputs and operators' commands. Pure.
//
// Example: Bank b(table(), listener); b.configure(cfg.alarms); then per sample set
// b.update(kOnSet, inputs, set.t_us), per alarm tick b.update(kOnTick, inputs, t); every state
// change calls listener.alarm_changed(slot, t) with the slot's new seq (1, 2, ... over the bank).
// An operator's shelve of DEXTERITY_LOW #1 for an hour: if (!b.check(Action::SHELVE, 1, 1,
// 3600e6, max)) b.apply(Action::SHELVE, 1, 1, t + 3600e6, t, "alice").
#pragma once
#include <array>
#include <cstdint>

#include "dexmon/alarm/table.hpp"

namespace dexmon::alarm {

struct Slot {
    const Descriptor* row = nullptr;
    int index = 0;         // into row->instances.id
    int32_t instance = -1; // alarm_t.instance
    Machine m;
    std::array<double, 2> k{};  // the rule's constants (Setting::k)
    double threshold = 0;       // for the message
    int64_t seq = 0;            // seq of its last change
    double change_value = 0;    // the monitored value at that change
    bool change_active = false; // the condition at that change
    uint8_t suppress = 0;       // SuppressWhen bits of its section
    int first_out = -1;         // slot of its row's first-out row, -1 if none
    char operator_id[32] = "";  // the operator whose command made the last change, "" if none
    int64_t command_seq = 0;    // and that command's seq (0: none, or a legacy ack)
};

class Listener {
public:
    virtual ~Listener() = default;
    virtual void alarm_changed(const Slot& s, int64_t t_us) noexcept = 0;
};

// alarm_command_t.ACTION_*.
enum class Action : int8_t { ACK = 1, SHELVE = 2, UNSHELVE = 3, OUT_OF_SERVICE = 4, RETURN_TO_SERVICE = 5 };

class Bank {
public:
    static constexpr int kMaxSlots = 64;
    // Throws std::length_error if the table has more than kMaxSlots instances in all.
    Bank(const Table& table, Listener& listener);

    // Parameters of every slot from its row's section (a row's `fixed` settings if it has
    // them; a row without a section is disabled). States are kept, delays restart.
    void configure(const AlarmsConfig& cfg) noexcept;
    // On a tick first ends every shelve that is due (Machine::tick), then runs, in slot order,
    // every slot whose row has a bit of `clock`: its suppression by design (from its
    // suppressed_when and the inputs' plant states: the slot's own node for a per-node row,
    // any node otherwise) and its rule (unavailable while its first-out row's condition holds).
    void update(uint8_t clock, const Inputs& in, int64_t t_us) noexcept;
    // Acknowledges code/instance (-1: every code / every instance); returns how many changed.
    int ack(int32_t code, int32_t instance, int64_t t_us, const char* operator_id = "",
            int64_t command_seq = 0) noexcept;

    // Why an operator's command cannot be applied, nullptr if it can: an unknown code or
    // instance; code -1 for anything but ACK; a shelve of duration outside (0, max]; a shelve
    // or out-of-service of no alarm that takes it (disabled, suppressed, out of service).
    const char* check(Action a, int32_t code, int32_t instance, int64_t duration_us,
                      int64_t max_duration_us) const noexcept;
    // Applies it to every matching slot (a shelve until until_us); returns how many changed.
    int apply(Action a, int32_t code, int32_t instance, int64_t until_us, int64_t t_us, const char* operator_id,
              int64_t command_seq = 0) noexcept;
    // How many apply() would change now; changes nothing (the journal records a command, with
    // what it does, before it is applied).
    int preview(Action a, int32_t code, int32_t instance, int64_t until_us, int64_t t_us) const noexcept;
    // Puts back a slot's journaled state (no event); later changes number on from seq.
    void restore(int slot, const Snapshot& s, int64_t seq, const char* operator_id) noexcept;

    int size() const noexcept { return n_; }
    const Slot& slot(int i) const noexcept { return slots_[size_t(i)]; }
    int find(int32_t code, int32_t instance) const noexcept; // slot index or -1
    int64_t seq() const noexcept { return seq_; }

private:
    bool matches(const Slot& s, int32_t code, int32_t instance) const noexcept;
    bool suppressed(const Slot& s, const Inputs& in) const noexcept;
    static bool run(Action a, Machine& m, int64_t until_us, int64_t t_us) noexcept;
    void changed(Slot& s, int64_t t_us, const char* operator_id = "", int64_t command_seq = 0) noexcept;

    Listener& listener_;
    std::array<Slot, kMaxSlots> slots_{};
    int n_ = 0;
    // per value of update()'s clock argument, the slots it runs, in slot order
    std::array<std::array<uint8_t, kMaxSlots>, 1u << kClocks> by_clock_{};
    std::array<int, 1u << kClocks> n_by_clock_{};
    int64_t seq_ = 0;
};

} // namespace dexmon::alarm
