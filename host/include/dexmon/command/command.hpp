// Operator commands to dexmond's alarms (lcm_types/dexmon/alarm_command_t.lcm): the wire format
// decoded without the heap, HMAC-SHA256 by OpenSSL's libcrypto, a time window, per-operator seqs.
//
// Example: an operator "alice" with key K shelves DEXTERITY_LOW #1 of arm "arm7" for an hour on DEXMON_:
//   Command c{}; c.utime_us = now; c.seq = 17; set(c.operator_id, "alice"); set(c.arm_id, "arm7");
//   c.action = DEXMON_ALARM_COMMAND_T_ACTION_SHELVE; c.code = 1; c.instance = 1;
//   c.duration_us = 3600000000; uint8_t wire[kMaxWire]; int n = sign(c, K, "DEXMON_ALARM_COMMAND", wire, sizeof wire);
// dexmond: Verifier v; v.set_keys(keys); v.set_arm("arm7"); v.verify(wire, n, "DEXMON_ALARM_COMMAND", recv_us, c)
//   -> OK once; the same bytes again -> REPLAYED; another key -> BAD_MAC; a byte less -> MALFORMED;
//   signed for "arm8" -> OTHER_ARM; seq 2^62 -> SEQ_AHEAD.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>

namespace dexmon::command {

constexpr size_t kMaxWire = 1024;   // longest accepted command encoding, bytes
constexpr size_t kMaxSigned = 2048; // longest message mac() covers (a command, a result), bytes
constexpr size_t kKeyBytes = 32;    // HMAC-SHA256 key
constexpr size_t kMacBytes = 32;    // HMAC-SHA256 output
constexpr size_t kMaxOperator = 32; // operator_id with its NUL
constexpr size_t kMaxArm = 64;      // arm_id with its NUL
constexpr size_t kMaxComment = 256; // comment with its NUL
constexpr int kMaxKeys = 64;
// A seq more than this above both the operator's last accepted seq and dexmond's clock (in us:
// `dexmon alarm` stamps seq = max(now_us, last + 1)) is SEQ_AHEAD: one stolen key's seq of
// INT64_MAX would lock its operator out for good. 2^32 us is 71 minutes.
constexpr int64_t kSeqAhead = int64_t(1) << 32;

// Sets dst (a char array) to src, cut to fit; true if it fitted.
template <size_t N> bool set(char (&dst)[N], const char* src) noexcept
{
    size_t i = 0;
    for (; src[i] && i + 1 < N; ++i) dst[i] = src[i];
    dst[i] = 0;
    return src[i] == 0;
}

// What a key's holder may do (the keys file's third field). OPERATOR: ack, shelve for at most
// commands.shelve_max_s, unshelve; ENGINEER: also out of service and return to service, and
// shelves up to commands.engineer_shelve_max_s.
enum class Role : int8_t { OPERATOR = 1, ENGINEER = 2 };
const char* role_name(Role r) noexcept; // "operator", "engineer"

// A decoded alarm_command_t (the strings NUL-terminated, without a NUL inside).
struct Command {
    int64_t utime_us = 0, seq = 0;
    char operator_id[kMaxOperator] = "";
    char arm_id[kMaxArm] = "";
    int8_t action = 0; // alarm_command_t.ACTION_* (1..5)
    int32_t code = -1, instance = -1;
    int64_t duration_us = 0;
    char comment[kMaxComment] = "";
    uint8_t mac[kMacBytes] = {};
    Role role = Role::OPERATOR; // not on the wire: the signer's role, set by Verifier::verify
};

// Why a command is rejected (or OK): the STATUS counters and the journal's verdicts.
enum class Verdict { OK, MALFORMED, UNKNOWN_OPERATOR, BAD_MAC, EXPIRED, REPLAYED, OTHER_ARM, SEQ_AHEAD };
constexpr int kVerdicts = 8;
const char* verdict_name(Verdict v) noexcept;    // "ok", "malformed", "unknown operator", ...
const char* action_name(int8_t action) noexcept; // "ack", "shelve", "unshelve", "oos", "rts", "?"

// Operator ids: 1..31 of [A-Za-z0-9_.@-]; arm ids: 1..63 printable ASCII (0x21..0x7e). Neither
// can carry a control character into a log or a terminal.
bool valid_operator_id(const char* id) noexcept;
bool valid_arm_id(const char* id) noexcept;

// The LCM encoding of alarm_command_t (fingerprint first, big-endian, strings as length with
// NUL then bytes). decode is true only for exactly one whole message of this type: the right
// fingerprint, every string within its limit, NUL-terminated with no NUL inside, the operator
// and arm ids valid (above), action 1..5, nothing after `mac`; false for anything else (never
// reads past data + n).
bool decode(const uint8_t* data, size_t n, Command& out) noexcept;
// Encodes c into out; the size, or -1 if it does not fit cap (or a string has no NUL within
// its limit).
int encode(const Command& c, uint8_t* out, size_t cap) noexcept;
// HMAC-SHA256 under key of: channel, one NUL byte, wire[0..n) with its last kMacBytes (the
// mac field) taken as zero. n must be at least kMacBytes.
void mac(const uint8_t key[kKeyBytes], const char* channel, const uint8_t* wire, size_t n,
         uint8_t out[kMacBytes]) noexcept;
// Encodes c with its MAC under key for channel (c.mac is set too); the size, or -1.
int sign(Command& c, const uint8_t key[kKeyBytes], const char* channel, uint8_t* out, size_t cap) noexcept;
// Sets the last kMacBytes of wire[0..n) (an encoding whose last field is `mac`, as
// alarm_result_t's) to mac() of it; false if n < kMacBytes or n > kMaxSigned.
bool sign_wire(const uint8_t key[kKeyBytes], const char* channel, uint8_t* wire, size_t n) noexcept;
// True if the last kMacBytes of wire[0..n) are mac() of it under key (constant time).
bool wire_mac_ok(const uint8_t key[kKeyBytes], const char* channel, const uint8_t* wire, size_t n) noexcept;
void sha256(const uint8_t* data, size_t n, uint8_t out[32]) noexcept;

struct Key {
    char operator_id[kMaxOperator] = "";
    uint8_t key[kKeyBytes] = {};
    Role role = Role::OPERATOR;
};
// The keys are wiped (OPENSSL_cleanse) when a set is destroyed or overwritten.
struct KeySet {
    std::array<Key, kMaxKeys> keys{};
    int n = 0;
    KeySet() = default;
    KeySet(const KeySet& o) = default;
    KeySet& operator=(const KeySet& o) noexcept;
    ~KeySet();
    const Key* find(const char* operator_id) const noexcept;
};

// Checks, in this order: decode (MALFORMED), the operator has a key (UNKNOWN_OPERATOR), the
// MAC, compared in constant time (BAD_MAC), arm_id is this arm's (OTHER_ARM), utime within
// [now - window, now + window] and not before not_before (EXPIRED), seq above the operator's
// last accepted one (REPLAYED) and at most kSeqAhead above both it and now (SEQ_AHEAD). Only
// an OK command moves the operator's last seq. Overflow-free for any int64 field. Fixed
// storage, no heap; keys may change (SIGHUP), seqs are kept.
class Verifier {
public:
    void set_keys(const KeySet& k) noexcept { keys_ = k; }
    void set_arm(const char* arm_id) noexcept { set(arm_id_, arm_id); }
    const char* arm() const noexcept { return arm_id_; }
    void set_window(int64_t window_us) noexcept { window_us_ = window_us; }
    // Commands stamped before this are EXPIRED (a restart whose seqs are not known).
    void set_not_before(int64_t t_us) noexcept { not_before_us_ = t_us; }
    // The last accepted seq of an operator (from the journal at start); false if full.
    bool set_last_seq(const char* operator_id, int64_t seq) noexcept;
    int64_t last_seq(const char* operator_id) const noexcept; // 0 if none
    Verdict verify(const uint8_t* data, size_t n, const char* channel, int64_t now_us, Command& out) noexcept;
    // The key whose MAC the last verify() checked and found right (any verdict after BAD_MAC),
    // else null: what the verdict's result is signed with. Valid until the next set_keys.
    const Key* signer() const noexcept { return signer_; }
    const KeySet& keys() const noexcept { return keys_; }

private:
    struct Seq {
        char operator_id[kMaxOperator] = "";
        int64_t seq = 0;
    };
    Verdict check_signed(const Command& c, int64_t now_us) const noexcept;
    KeySet keys_;
    const Key* signer_ = nullptr;
    char arm_id_[kMaxArm] = "";
    std::array<Seq, 2 * kMaxKeys> seqs_{}; // operators of earlier key files too (journal)
    int n_seqs_ = 0;
    int64_t window_us_ = 30000000, not_before_us_ = 0;
};

} // namespace dexmon::command
