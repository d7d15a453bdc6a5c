/* Unit test of command/: the hand-written alarm_command_t decoder and encoder against lcm-gen's
 * (the second implementation: same bytes, same fields, both ways), every truncation and a table
 * of malformed encodings, the verifier's verdicts in order, and the keys file (format, owner and
 * mode checks, make_key). HMAC-SHA256 itself is checked against Python's hmac in
 * tests/py/test_alarm_cli.py. */
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <functional>
#include <string>
#include <vector>

#include "dexmon/command/command.hpp"
#include "dexmon/command/keys_file.hpp"
#include "dexmon_alarm_command_t.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cstdint>
extern "C" {
#include <cmocka.h>
}

using namespace dexmon::command;

namespace {

dexmon_alarm_command_t lcm_msg(const char* op, const char* comment)
{
    dexmon_alarm_command_t m{};
    m.utime = 1765000000123456;
    m.seq = -7; // any int64 round-trips
    m.operator_id = const_cast<char*>(op);
    m.arm_id = const_cast<char*>("arm7");
    m.action = DEXMON_ALARM_COMMAND_T_ACTION_SHELVE;
    m.code = 1;
    m.instance = -1;
    m.duration_us = 3600000000;
    m.comment = const_cast<char*>(comment);
    for (int i = 0; i < 32; ++i) m.mac[i] = int8_t(i * 7 - 100);
    return m;
}

std::vector<uint8_t> lcm_encode(const dexmon_alarm_command_t& m)
{
    std::vector<uint8_t> b(size_t(dexmon_alarm_command_t_encoded_size(&m)));
    assert_int_equal(dexmon_alarm_command_t_encode(b.data(), 0, int(b.size()), &m), int(b.size()));
    return b;
}

// lcm-gen's encoding decodes to the same fields; ours re-encodes to the same bytes; lcm-gen
// decodes ours to the same fields.
void test_command_codec_equals_lcm_gen(void**)
{
    const std::string op31(31, 'o');
    const char* ops[] = {"a", "alice", "operator.name@ship-1", op31.c_str()};
    const std::string long_comment(255, 'c');
    const char* comments[] = {"", "shelved for the dive", long_comment.c_str()};
    for (const char* op : ops)
        for (const char* comment : comments) {
            const dexmon_alarm_command_t m = lcm_msg(op, comment);
            const std::vector<uint8_t> b = lcm_encode(m);
            Command c;
            assert_true(decode(b.data(), b.size(), c));
            assert_true(c.utime_us == m.utime && c.seq == m.seq && c.action == m.action && c.code == m.code &&
                        c.instance == m.instance && c.duration_us == m.duration_us);
            assert_string_equal(c.operator_id, op);
            assert_string_equal(c.comment, comment);
            assert_memory_equal(c.mac, m.mac, 32);
            uint8_t ours[kMaxWire];
            const int n = encode(c, ours, sizeof ours);
            assert_int_equal(n, int(b.size()));
            assert_memory_equal(ours, b.data(), b.size());
            dexmon_alarm_command_t back{};
            assert_int_equal(dexmon_alarm_command_t_decode(ours, 0, n, &back), n);
            assert_string_equal(back.operator_id, op);
            assert_string_equal(back.comment, comment);
            dexmon_alarm_command_t_decode_cleanup(&back);
        }
}

void put32(std::vector<uint8_t>& b, size_t at, uint32_t v)
{
    for (int i = 0; i < 4; ++i) b[at + size_t(i)] = uint8_t(v >> (24 - 8 * i));
}

// Every prefix of a good encoding, and a table of bad ones, fails to decode.
void test_command_decode_rejects(void**)
{
    const std::vector<uint8_t> good = lcm_encode(lcm_msg("alice", "ok"));
    Command c;
    for (size_t n = 0; n < good.size(); ++n)
        if (decode(good.data(), n, c)) fail_msg("a %zu-byte prefix of %zu decoded", n, good.size());
    const size_t op_len = 24, arm_len = op_len + 4 + 6, action = arm_len + 4 + 5; // "alice\0", "arm7\0"
    struct Bad {
        const char* name;
        std::function<void(std::vector<uint8_t>&)> edit;
    };
    const Bad bad[] = {
        {"fingerprint", [](std::vector<uint8_t>& b) { b[0] ^= 1; }},
        {"operator length 0", [&](std::vector<uint8_t>& b) { put32(b, op_len, 0); }},
        {"operator length past the end", [&](std::vector<uint8_t>& b) { put32(b, op_len, 0x10000000); }},
        {"operator not NUL-terminated", [&](std::vector<uint8_t>& b) { b[op_len + 4 + 5] = 'x'; }},
        {"a NUL inside the operator", [&](std::vector<uint8_t>& b) { b[op_len + 4 + 2] = 0; }},
        {"a newline in the operator", [&](std::vector<uint8_t>& b) { b[op_len + 4 + 2] = '\n'; }},
        {"an ESC in the operator", [&](std::vector<uint8_t>& b) { b[op_len + 4 + 1] = 0x1b; }},
        {"a space in the arm", [&](std::vector<uint8_t>& b) { b[arm_len + 4 + 1] = ' '; }},
        {"arm length 0", [&](std::vector<uint8_t>& b) { put32(b, arm_len, 0); }},
        {"action 0", [&](std::vector<uint8_t>& b) { b[action] = 0; }},
        {"action 6", [&](std::vector<uint8_t>& b) { b[action] = 6; }},
        {"a byte after the mac", [](std::vector<uint8_t>& b) { b.push_back(0); }},
    };
    for (const Bad& x : bad) {
        std::vector<uint8_t> b = good;
        x.edit(b);
        if (decode(b.data(), b.size(), c)) fail_msg("%s: decoded", x.name);
    }
    // an operator of 32 bytes (31 allowed) and a comment of 256 (255 allowed)
    const std::string op32(32, 'o'), com256(256, 'c');
    assert_false(decode(lcm_encode(lcm_msg(op32.c_str(), "")).data(), lcm_encode(lcm_msg(op32.c_str(), "")).size(), c));
    const std::vector<uint8_t> lc = lcm_encode(lcm_msg("a", com256.c_str()));
    assert_false(decode(lc.data(), lc.size(), c));
    assert_false(decode(nullptr, 0, c));
}

KeySet keys_of(std::initializer_list<std::pair<const char*, uint8_t>> ks)
{
    KeySet s;
    for (const auto& k : ks) {
        set(s.keys[size_t(s.n)].operator_id, k.first);
        std::memset(s.keys[size_t(s.n)].key, k.second, kKeyBytes);
        ++s.n;
    }
    return s;
}

std::vector<uint8_t> signed_wire(const char* op, uint8_t key_byte, int64_t utime, int64_t seq,
                                 const char* channel = "P_ALARM_COMMAND", const char* arm = "arm7")
{
    Command c;
    set(c.operator_id, op);
    set(c.arm_id, arm);
    c.utime_us = utime;
    c.seq = seq;
    c.action = DEXMON_ALARM_COMMAND_T_ACTION_ACK;
    uint8_t key[kKeyBytes];
    std::memset(key, key_byte, sizeof key);
    std::vector<uint8_t> w(kMaxWire);
    w.resize(size_t(sign(c, key, channel, w.data(), w.size())));
    return w;
}

// The verdicts in their order (a bad MAC wins over an expired time, an expired one over a
// replayed seq); only OK moves the seq; not_before; seqs kept across set_keys.
void test_command_verifier_order(void**)
{
    using V = Verdict;
    const int64_t now = 1765000000000000, W = 30000000;
    Verifier v;
    v.set_keys(keys_of({{"alice", 1}, {"bob", 2}}));
    v.set_window(W);
    v.set_arm("arm7");
    struct Row {
        const char* name;
        std::vector<uint8_t> w;
        V want;
    };
    const Row rows[] = {
        {"garbage", std::vector<uint8_t>(50, 7), V::MALFORMED},
        {"unknown operator", signed_wire("carol", 1, now, 5), V::UNKNOWN_OPERATOR},
        {"bad mac and expired", signed_wire("alice", 2, now - 2 * W, 5), V::BAD_MAC},
        {"expired (past)", signed_wire("alice", 1, now - W - 1, 5), V::EXPIRED},
        {"at the window's edge", signed_wire("alice", 1, now - W, 5), V::OK},
        {"same seq", signed_wire("alice", 1, now, 5), V::REPLAYED},
        {"lower seq", signed_wire("alice", 1, now, 4), V::REPLAYED},
        {"expired (future) and replayed", signed_wire("alice", 1, now + W + 1, 4), V::EXPIRED},
        {"next seq", signed_wire("alice", 1, now + W, 6), V::OK},
        {"bob's own seqs", signed_wire("bob", 2, now, 1), V::OK},
        {"another channel", signed_wire("bob", 2, now, 2, "Q_ALARM_COMMAND"), V::BAD_MAC},
        {"another arm, same prefix and key", signed_wire("bob", 2, now, 2, "P_ALARM_COMMAND", "arm8"), V::OTHER_ARM},
        {"seq INT64_MAX", signed_wire("bob", 2, now, INT64_MAX), V::SEQ_AHEAD},
        {"seq 2^32 above now", signed_wire("bob", 2, now, now + (int64_t(1) << 32) + 1), V::SEQ_AHEAD},
        {"utime INT64_MIN (no overflow)", signed_wire("bob", 2, INT64_MIN, 3), V::EXPIRED},
        {"utime now - 2^63 (no overflow)", signed_wire("bob", 2, now + INT64_MIN, 3), V::EXPIRED},
        {"utime INT64_MAX (no overflow)", signed_wire("bob", 2, INT64_MAX, 3), V::EXPIRED},
        {"seq within 2^32 of now", signed_wire("bob", 2, now, now + (int64_t(1) << 32)), V::OK},
    };
    for (const Row& r : rows) {
        Command c;
        const V got = v.verify(r.w.data(), r.w.size(), "P_ALARM_COMMAND", now, c);
        if (got != r.want) fail_msg("%s: %s, want %s", r.name, verdict_name(got), verdict_name(r.want));
    }
    assert_true(v.last_seq("alice") == 6 && v.last_seq("bob") == now + (int64_t(1) << 32) && v.last_seq("carol") == 0);
    v.set_keys(keys_of({{"alice", 1}})); // SIGHUP: seqs stay
    Command c;
    const std::vector<uint8_t> again = signed_wire("alice", 1, now, 6);
    assert_int_equal(int(v.verify(again.data(), again.size(), "P_ALARM_COMMAND", now, c)), int(V::REPLAYED));
    v.set_not_before(now + 1);
    const std::vector<uint8_t> early = signed_wire("alice", 1, now, 99);
    assert_int_equal(int(v.verify(early.data(), early.size(), "P_ALARM_COMMAND", now, c)), int(V::EXPIRED));
}

std::string tmp_dir()
{
    char t[] = "/tmp/dxm-keys.XXXXXX";
    assert_non_null(mkdtemp(t));
    return t;
}

void write_file(const std::string& path, const std::string& text, mode_t mode)
{
    unlink(path.c_str());
    const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, mode);
    assert_true(fd >= 0);
    assert_int_equal(write(fd, text.data(), text.size()), ssize_t(text.size()));
    close(fd);
    chmod(path.c_str(), mode);
}

// The keys file: lines, comments, roles, and every way it is refused, naming file and line and
// never quoting a key (whatever field it is in).
void test_command_keys_file(void**)
{
    const std::string d = tmp_dir(), f = d + "/operators.keys";
    std::string k64, kB; // 32 distinct bytes each
    for (int i = 0; i < 32; ++i) {
        char b[8];
        std::snprintf(b, sizeof b, "%02x", i * 7 + 3);
        k64 += b;
        std::snprintf(b, sizeof b, "%02X", 255 - i * 5);
        kB += b;
    }
    write_file(f, "# keys\n\nalice " + k64 + "\n  bob   " + kB + "  engineer\n", 0600);
    const KeySet ks = load_keys(f);
    assert_int_equal(ks.n, 2);
    assert_non_null(ks.find("bob"));
    assert_int_equal(ks.find("alice")->key[0], 0x03);
    assert_int_equal(ks.find("bob")->key[31], 255 - 31 * 5);
    assert_true(ks.find("alice")->role == Role::OPERATOR && ks.find("bob")->role == Role::ENGINEER);
    struct Bad {
        std::string text;
        mode_t mode;
        std::string want;
    };
    const Bad bad[] = {
        {"alice " + k64 + "\n", 0640, f + ": readable or writable by group or others (mode 0640): chmod 600 " + f},
        {"alice " + k64 + "\n", 0604, "(mode 0604)"},
        {"alice " + k64.substr(1) + "\n", 0600, f + ":1: the key of 'alice' is not 64 hex digits"},
        {"alice " + k64.substr(1) + "g\n", 0600, ":1: the key of 'alice' is not 64 hex digits"},
        {"\nal!ce " + k64 + "\n", 0600, f + ":2: the first field is not an operator name"},
        {"alice\n", 0600, ":1: no key after 'alice'"},
        {"alice " + k64 + " engineer extra\n", 0600, ":1: more than an operator, a key and a role"},
        {"alice " + k64 + " admin\n", 0600, ":1: the role of 'alice' is not operator or engineer"},
        {"alice " + k64 + "\nalice " + k64 + "\n", 0600, ":2: 'alice' again"},
        {"# a key alone\n" + k64 + "\n", 0600, ":2: the first field looks like a key"},
        {k64 + " alice\n", 0600, ":1: the first field looks like a key"},
        {"alice " + std::string(64, '0') + "\n", 0600, ":1: the key of 'alice' is all zero or of too few distinct"},
        {"alice " + std::string(32, 'a') + std::string(32, 'b') + "\n", 0600, "of too few distinct bytes"},
    };
    for (const Bad& b : bad) {
        write_file(f, b.text, b.mode);
        try {
            load_keys(f);
            fail_msg("accepted: %s", b.want.c_str());
        } catch (const KeyFileError& e) {
            if (std::string(e.what()).find(b.want) == std::string::npos)
                fail_msg("'%s' lacks '%s'", e.what(), b.want.c_str());
            if (std::strstr(e.what(), k64.substr(0, 16).c_str())) fail_msg("'%s' quotes the key", e.what());
        }
    }
    // a FIFO (no writer: a blocking open would wait for ever), a directory: refused at once
    const std::string fifo = d + "/fifo.keys";
    assert_int_equal(mkfifo(fifo.c_str(), 0600), 0);
    for (const std::string& p : {fifo, d}) {
        try {
            load_keys(p);
            fail_msg("%s accepted", p.c_str());
        } catch (const KeyFileError& e) {
            assert_non_null(std::strstr(e.what(), p.c_str()));
        }
    }
    try {
        load_keys(d + "/none");
        fail_msg("a missing file was accepted");
    } catch (const KeyFileError& e) {
        assert_non_null(std::strstr(e.what(), "none: cannot open"));
    }
    // make_key: the operator's file (0600, never overwritten) and the daemon's, appended
    const std::string mine = d + "/carol.key", daemon = d + "/daemon.keys";
    make_key("carol", mine, daemon);
    struct stat st {};
    assert_int_equal(stat(mine.c_str(), &st), 0);
    assert_int_equal(st.st_mode & 0777, 0600);
    assert_int_equal(stat(daemon.c_str(), &st), 0);
    assert_int_equal(st.st_mode & 0777, 0600);
    assert_memory_equal(load_keys(mine).find("carol")->key, load_keys(daemon).find("carol")->key, kKeyBytes);
    make_key("dave", d + "/dave.key", daemon);
    assert_int_equal(load_keys(daemon).n, 2);
    try {
        make_key("carol", d + "/carol2.key", daemon);
        fail_msg("a second key for carol");
    } catch (const KeyFileError& e) {
        assert_non_null(std::strstr(e.what(), "already has a key for 'carol'"));
    }
    try {
        make_key("erin", mine, "");
        fail_msg("overwrote a key file");
    } catch (const KeyFileError& e) {
        assert_non_null(std::strstr(e.what(), "cannot create"));
    }
    make_key("frank", d + "/frank.key", daemon, Role::ENGINEER);
    assert_true(load_keys(daemon).find("frank")->role == Role::ENGINEER);
    assert_true(load_keys(daemon).find("carol")->role == Role::OPERATOR);
    // a new account: the key's missing folders are made 0700, an existing one is left alone
    assert_int_equal(chmod(d.c_str(), 0755), 0);
    make_key("gina", d + "/home/.config/dexmon/operator.key", "");
    for (const char* sub : {"/home", "/home/.config", "/home/.config/dexmon"}) {
        assert_int_equal(stat((d + sub).c_str(), &st), 0);
        assert_int_equal(st.st_mode & 0777, 0700);
    }
    assert_int_equal(stat(d.c_str(), &st), 0);
    assert_int_equal(st.st_mode & 0777, 0755);
    assert_non_null(load_keys(d + "/home/.config/dexmon/operator.key").find("gina"));
    assert_int_equal(std::system(("rm -rf " + d).c_str()), 0);
}

} // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_command_codec_equals_lcm_gen),
        cmocka_unit_test(test_command_decode_rejects),
        cmocka_unit_test(test_command_verifier_order),
        cmocka_unit_test(test_command_keys_file),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
