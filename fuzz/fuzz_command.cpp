// fuzz_command: dexmond's operator-command input (command/command.hpp) on any bytes: decode()
// against lcm-gen's decoder (same verdict and fields where lcm-gen's is safe to call), encode()
// giving back the very bytes, and the verifier, whose OK must mean a MAC recomputed here by
// OpenSSL's incremental EVP_MAC over the same span (another code path) and an advancing seq.
#include <openssl/core_names.h>
#include <openssl/evp.h>

#include <cctype>
#include <cstring>

#include "dexmon/command/command.hpp"
#include "dexmon_alarm_command_t.h"
#include "fuzz_util.hpp"

using namespace dexmon::command;

namespace {

const char kChannel[] = "FUZZ_ALARM_COMMAND";

// The three strings as declared in the raw bytes (the harness's own reading of the layout:
// fingerprint, utime, seq, operator_id, arm_id, action, code, instance, duration_us, comment,
// mac).
struct Raw {
    bool fit = false;        // every length >= 1 and within the input
    bool terminated = false; // each string's last byte is NUL
    bool inner_nul = false;  // a NUL before a string's last byte
    uint32_t len[3] = {0, 0, 0};
    size_t at[3] = {0, 0, 0}; // where each string's bytes start
    size_t action_at = 0;
};

Raw raw(const uint8_t* p, size_t n)
{
    Raw r;
    size_t at = 24;
    r.terminated = true;
    for (int s = 0; s < 3; ++s) {
        if (n < at + 4) return r;
        const uint32_t len = uint32_t(p[at]) << 24 | uint32_t(p[at + 1]) << 16 | uint32_t(p[at + 2]) << 8 | p[at + 3];
        at += 4;
        if (len < 1 || len > n - at) return r;
        r.len[s] = len;
        r.at[s] = at;
        r.terminated &= p[at + len - 1] == 0;
        r.inner_nul |= std::memchr(p + at, 0, len - 1) != nullptr;
        at += len;
        if (s == 1) {
            r.action_at = at;
            at += 1 + 4 + 4 + 8;
        }
    }
    r.fit = true;
    return r;
}

// The identifiers' characters as command.hpp documents them: operator_id 1..31 of
// A-Z a-z 0-9 _ . @ -, arm_id 1..63 printable ASCII without space.
bool operator_chars(const uint8_t* s, uint32_t len)
{
    if (len < 2) return false;
    for (uint32_t i = 0; i + 1 < len; ++i)
        if (!std::isalnum(s[i]) && !std::strchr("_.@-", s[i])) return false;
    return true;
}
bool arm_chars(const uint8_t* s, uint32_t len)
{
    if (len < 2) return false;
    for (uint32_t i = 0; i + 1 < len; ++i)
        if (s[i] < 0x21 || s[i] > 0x7e) return false;
    return true;
}

// lcm-gen's decoder runs only where it is safe (fuzz findings 3, 4: it mallocs a declared length
// before checking it and trusts the NUL); where it runs, decode() must agree with it exactly.
void check_against_lcm_gen(const uint8_t* data, size_t n, bool ours, const Command& c)
{
    const Raw r = raw(data, n);
    if (n > kMaxWire || !r.fit || !r.terminated) {
        FUZZ_CHECK(!ours, "decode() accepted what lcm-gen cannot safely read");
        return;
    }
    dexmon_alarm_command_t m{};
    const int used = dexmon_alarm_command_t_decode(data, 0, int(n), &m);
    const bool strict = used == int(n) && !r.inner_nul && r.len[0] <= kMaxOperator && r.len[1] <= kMaxArm &&
                        r.len[2] <= kMaxComment && data[r.action_at] >= 1 && data[r.action_at] <= 5 &&
                        operator_chars(data + r.at[0], r.len[0]) && arm_chars(data + r.at[1], r.len[1]);
    FUZZ_CHECK(ours == strict, "decode() %d, lcm-gen and the limits say %d", int(ours), int(strict));
    if (ours)
        FUZZ_CHECK(std::strcmp(m.operator_id, c.operator_id) == 0 && std::strcmp(m.arm_id, c.arm_id) == 0 &&
                       std::strcmp(m.comment, c.comment) == 0 && m.utime == c.utime_us && m.seq == c.seq &&
                       m.action == c.action && m.code == c.code && m.instance == c.instance &&
                       m.duration_us == c.duration_us && std::memcmp(m.mac, c.mac, kMacBytes) == 0,
                   "fields differ from lcm-gen's");
    dexmon_alarm_command_t_decode_cleanup(&m); // also after a failed decode: m was zeroed (finding 3)
}

void reference_mac(const uint8_t key[kKeyBytes], const uint8_t* data, size_t n, uint8_t out[kMacBytes])
{
    EVP_MAC* mac = EVP_MAC_fetch(nullptr, "HMAC", nullptr);
    EVP_MAC_CTX* ctx = EVP_MAC_CTX_new(mac);
    char digest[] = "SHA256";
    OSSL_PARAM params[] = {OSSL_PARAM_construct_utf8_string(OSSL_MAC_PARAM_DIGEST, digest, 0), OSSL_PARAM_END};
    const uint8_t zeros[kMacBytes] = {};
    size_t len = 0;
    FUZZ_CHECK(EVP_MAC_init(ctx, key, kKeyBytes, params) == 1, "EVP_MAC_init");
    EVP_MAC_update(ctx, reinterpret_cast<const uint8_t*>(kChannel), sizeof kChannel); // with its NUL
    EVP_MAC_update(ctx, data, n - kMacBytes);
    EVP_MAC_update(ctx, zeros, kMacBytes);
    EVP_MAC_final(ctx, out, &len, kMacBytes);
    EVP_MAC_CTX_free(ctx);
    EVP_MAC_free(mac);
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    Command c;
    const bool ours = decode(data, size, c);
    check_against_lcm_gen(data, size, ours, c);
    if (ours) {
        uint8_t back[kMaxWire];
        const int n = encode(c, back, sizeof back);
        FUZZ_CHECK(n == int(size) && std::memcmp(back, data, size) == 0, "encode(decode(x)) != x");
    }
    // the verifier: the operator "fuzz" has key 0x5a.., the arm is "fuzz-arm"; the seq must rise,
    // the time is the input's
    static Verifier v;
    static bool init = false;
    if (!init) {
        KeySet ks;
        set(ks.keys[0].operator_id, "fuzz");
        std::memset(ks.keys[0].key, 0x5a, kKeyBytes);
        ks.n = 1;
        v.set_keys(ks);
        v.set_window(int64_t(1) << 62);
        v.set_arm("fuzz-arm");
        init = true;
    }
    const int64_t before = v.last_seq("fuzz");
    Command out;
    const Verdict verdict = v.verify(data, size, kChannel, ours ? c.utime_us : 0, out);
    if (verdict == Verdict::OK) {
        FUZZ_CHECK(ours && std::strcmp(out.operator_id, "fuzz") == 0, "OK for a command that does not decode");
        uint8_t key[kKeyBytes], want[kMacBytes];
        std::memset(key, 0x5a, sizeof key);
        reference_mac(key, data, size, want);
        FUZZ_CHECK(std::memcmp(want, out.mac, kMacBytes) == 0, "OK with a MAC the reference does not give");
        FUZZ_CHECK(out.seq > before && v.last_seq("fuzz") == out.seq, "OK without a higher seq");
    } else {
        FUZZ_CHECK(v.last_seq("fuzz") == before, "a rejected command moved the seq");
    }
    return 0;
}
