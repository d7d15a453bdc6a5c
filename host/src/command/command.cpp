// alarm_command_t decode/encode, HMAC-SHA256 and the verifier (command.hpp).
#include "dexmon/command/command.hpp"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <openssl/sha.h>

#include <cstring>

#include "dexmon_alarm_command_t.h"

namespace dexmon::command {
namespace {

uint64_t fingerprint() noexcept { return uint64_t(__dexmon_alarm_command_t_get_hash()); }

// Big-endian reader over [p, end): every get fails (false) past the end.
struct Reader {
    const uint8_t* p;
    const uint8_t* end;
    bool ok = true;
    uint64_t get(int bytes) noexcept
    {
        if (!ok || end - p < bytes) {
            ok = false;
            return 0;
        }
        uint64_t v = 0;
        for (int i = 0; i < bytes; ++i) v = v << 8 | *p++;
        return v;
    }
    template <size_t N> void string(char (&dst)[N]) noexcept
    {
        const uint64_t len = get(4); // with the NUL
        if (!ok || len < 1 || len > N || uint64_t(end - p) < len || p[len - 1] != 0 ||
            std::memchr(p, 0, size_t(len - 1)) != nullptr) {
            ok = false;
            return;
        }
        std::memcpy(dst, p, size_t(len));
        p += len;
    }
};

struct Writer {
    uint8_t* p;
    uint8_t* end;
    bool ok = true;
    void put(uint64_t v, int bytes) noexcept
    {
        if (!ok || end - p < bytes) {
            ok = false;
            return;
        }
        for (int i = bytes - 1; i >= 0; --i) *p++ = uint8_t(v >> (8 * i));
    }
    template <size_t N> void string(const char (&s)[N]) noexcept
    {
        const void* nul = std::memchr(s, 0, N);
        if (!nul) {
            ok = false;
            return;
        }
        const size_t len = size_t(static_cast<const char*>(nul) - s) + 1;
        put(len, 4);
        if (!ok || size_t(end - p) < len) {
            ok = false;
            return;
        }
        std::memcpy(p, s, len);
        p += len;
    }
};

} // namespace

bool valid_operator_id(const char* id) noexcept
{
    size_t n = 0;
    for (; id[n]; ++n) {
        const char c = id[n];
        const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                        c == '.' || c == '@' || c == '-';
        if (!ok || n + 1 >= kMaxOperator) return false;
    }
    return n > 0;
}

bool valid_arm_id(const char* id) noexcept
{
    size_t n = 0;
    for (; id[n]; ++n)
        if (id[n] < 0x21 || id[n] > 0x7e || n + 1 >= kMaxArm) return false;
    return n > 0;
}

bool decode(const uint8_t* data, size_t n, Command& out) noexcept
{
    if (!data || n > kMaxWire) return false;
    Reader r{data, data + n};
    if (r.get(8) != fingerprint()) return false;
    out.utime_us = int64_t(r.get(8));
    out.seq = int64_t(r.get(8));
    r.string(out.operator_id);
    r.string(out.arm_id);
    out.action = int8_t(r.get(1));
    out.code = int32_t(uint32_t(r.get(4)));
    out.instance = int32_t(uint32_t(r.get(4)));
    out.duration_us = int64_t(r.get(8));
    r.string(out.comment);
    for (uint8_t& b : out.mac) b = uint8_t(r.get(1));
    return r.ok && r.p == r.end && out.action >= 1 && out.action <= 5 && valid_operator_id(out.operator_id) &&
           valid_arm_id(out.arm_id);
}

int encode(const Command& c, uint8_t* out, size_t cap) noexcept
{
    Writer w{out, out + cap};
    w.put(fingerprint(), 8);
    w.put(uint64_t(c.utime_us), 8);
    w.put(uint64_t(c.seq), 8);
    w.string(c.operator_id);
    w.string(c.arm_id);
    w.put(uint8_t(c.action), 1);
    w.put(uint32_t(c.code), 4);
    w.put(uint32_t(c.instance), 4);
    w.put(uint64_t(c.duration_us), 8);
    w.string(c.comment);
    for (uint8_t b : c.mac) w.put(b, 1);
    return w.ok ? int(w.p - out) : -1;
}

void mac(const uint8_t key[kKeyBytes], const char* channel, const uint8_t* wire, size_t n,
         uint8_t out[kMacBytes]) noexcept
{
    // channel, NUL, the message with its mac zeroed: one buffer for OpenSSL's one-shot HMAC
    uint8_t buf[256 + 1 + kMaxSigned];
    const size_t ch = strnlen(channel, 256);
    size_t at = 0;
    std::memcpy(buf, channel, ch);
    at += ch;
    buf[at++] = 0;
    const size_t body = n < kMaxSigned ? n : kMaxSigned;
    std::memcpy(buf + at, wire, body);
    if (body >= kMacBytes) std::memset(buf + at + body - kMacBytes, 0, kMacBytes);
    at += body;
    unsigned int len = 0;
    HMAC(EVP_sha256(), key, int(kKeyBytes), buf, at, out, &len);
}

int sign(Command& c, const uint8_t key[kKeyBytes], const char* channel, uint8_t* out, size_t cap) noexcept
{
    std::memset(c.mac, 0, sizeof c.mac);
    const int n = encode(c, out, cap);
    if (n < int(kMacBytes)) return -1;
    mac(key, channel, out, size_t(n), c.mac);
    std::memcpy(out + n - kMacBytes, c.mac, kMacBytes);
    return n;
}

bool sign_wire(const uint8_t key[kKeyBytes], const char* channel, uint8_t* wire, size_t n) noexcept
{
    if (n < kMacBytes || n > kMaxSigned) return false;
    mac(key, channel, wire, n, wire + n - kMacBytes);
    return true;
}

bool wire_mac_ok(const uint8_t key[kKeyBytes], const char* channel, const uint8_t* wire, size_t n) noexcept
{
    if (n < kMacBytes || n > kMaxSigned) return false;
    uint8_t want[kMacBytes];
    mac(key, channel, wire, n, want);
    return CRYPTO_memcmp(want, wire + n - kMacBytes, kMacBytes) == 0;
}

void sha256(const uint8_t* data, size_t n, uint8_t out[32]) noexcept { SHA256(data, n, out); }

KeySet& KeySet::operator=(const KeySet& o) noexcept
{
    if (this == &o) return *this;
    OPENSSL_cleanse(keys.data(), sizeof keys);
    keys = o.keys;
    n = o.n;
    return *this;
}

KeySet::~KeySet() { OPENSSL_cleanse(keys.data(), sizeof keys); }

const Key* KeySet::find(const char* operator_id) const noexcept
{
    for (int i = 0; i < n; ++i)
        if (std::strcmp(keys[size_t(i)].operator_id, operator_id) == 0) return &keys[size_t(i)];
    return nullptr;
}

bool Verifier::set_last_seq(const char* operator_id, int64_t seq) noexcept
{
    for (int i = 0; i < n_seqs_; ++i)
        if (std::strcmp(seqs_[size_t(i)].operator_id, operator_id) == 0) {
            seqs_[size_t(i)].seq = seq;
            return true;
        }
    if (n_seqs_ == int(seqs_.size())) return false;
    Seq& s = seqs_[size_t(n_seqs_++)];
    set(s.operator_id, operator_id);
    s.seq = seq;
    return true;
}

int64_t Verifier::last_seq(const char* operator_id) const noexcept
{
    for (int i = 0; i < n_seqs_; ++i)
        if (std::strcmp(seqs_[size_t(i)].operator_id, operator_id) == 0) return seqs_[size_t(i)].seq;
    return 0;
}

namespace {

// a + b and a - b clamped to int64's range (a, b any int64; b >= 0 for sat_sub)
int64_t sat_add(int64_t a, int64_t b) noexcept
{
    int64_t r;
    return __builtin_add_overflow(a, b, &r) ? (b > 0 ? INT64_MAX : INT64_MIN) : r;
}
int64_t sat_sub(int64_t a, int64_t b) noexcept
{
    int64_t r;
    return __builtin_sub_overflow(a, b, &r) ? (b > 0 ? INT64_MIN : INT64_MAX) : r;
}

} // namespace

// The checks after the MAC: the arm, the time window, the seq window.
Verdict Verifier::check_signed(const Command& c, int64_t now_us) const noexcept
{
    if (std::strcmp(c.arm_id, arm_id_) != 0) return Verdict::OTHER_ARM;
    if (c.utime_us < sat_sub(now_us, window_us_) || c.utime_us > sat_add(now_us, window_us_) ||
        c.utime_us < not_before_us_)
        return Verdict::EXPIRED;
    const int64_t last = last_seq(c.operator_id);
    if (c.seq <= last) return Verdict::REPLAYED;
    if (c.seq > sat_add(last > now_us ? last : now_us, kSeqAhead)) return Verdict::SEQ_AHEAD;
    return Verdict::OK;
}

Verdict Verifier::verify(const uint8_t* data, size_t n, const char* channel, int64_t now_us, Command& out) noexcept
{
    signer_ = nullptr;
    if (!decode(data, n, out)) return Verdict::MALFORMED;
    const Key* k = keys_.find(out.operator_id);
    if (!k) return Verdict::UNKNOWN_OPERATOR;
    uint8_t want[kMacBytes];
    mac(k->key, channel, data, n, want);
    if (CRYPTO_memcmp(want, out.mac, kMacBytes) != 0) return Verdict::BAD_MAC;
    signer_ = k;
    out.role = k->role;
    const Verdict v = check_signed(out, now_us);
    if (v != Verdict::OK) return v;
    if (!set_last_seq(out.operator_id, out.seq)) return Verdict::UNKNOWN_OPERATOR; // more operators than keys
    return Verdict::OK;
}

const char* verdict_name(Verdict v) noexcept
{
    switch (v) {
    case Verdict::OK: return "ok";
    case Verdict::MALFORMED: return "malformed";
    case Verdict::UNKNOWN_OPERATOR: return "unknown operator";
    case Verdict::BAD_MAC: return "bad mac";
    case Verdict::EXPIRED: return "expired";
    case Verdict::REPLAYED: return "replayed";
    case Verdict::OTHER_ARM: return "for another arm";
    case Verdict::SEQ_AHEAD: return "seq too far ahead";
    }
    return "?";
}

const char* role_name(Role r) noexcept { return r == Role::ENGINEER ? "engineer" : "operator"; }

const char* action_name(int8_t action) noexcept
{
    switch (action) {
    case DEXMON_ALARM_COMMAND_T_ACTION_ACK: return "ack";
    case DEXMON_ALARM_COMMAND_T_ACTION_SHELVE: return "shelve";
    case DEXMON_ALARM_COMMAND_T_ACTION_UNSHELVE: return "unshelve";
    case DEXMON_ALARM_COMMAND_T_ACTION_OUT_OF_SERVICE: return "oos";
    case DEXMON_ALARM_COMMAND_T_ACTION_RETURN_TO_SERVICE: return "rts";
    }
    return "?";
}

} // namespace dexmon::command
