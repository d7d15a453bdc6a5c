// dexmon alarm ack|shelve|unshelve|oos|rts and dexmon keygen: an operator's authenticated command
// to dexmond on <prefix>ALARM_COMMAND (command/command.hpp), and a new operator key.
#include <fcntl.h>
#include <lcm/lcm.h>
#include <sys/file.h>
#include <sys/select.h>
#include <unistd.h>

#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "alarm_cli.hpp"
#include "dexmon/alarm/table.hpp"
#include "dexmon/command/keys_file.hpp"
#include "dexmon/config/config.hpp"
#include "dexmon/util/clock.hpp"
#include "dexmon/util/escape.hpp"
#include "dexmon/alarm/alarm.hpp"
#include "dexmon_alarm_command_t.h"
#include "dexmon_alarm_result_t.h"
#include "dexmon_alarm_t.h"

using namespace dexmon;

namespace {

const char kAlarmUsage[] =
    "usage: dexmon alarm ack|shelve|unshelve|oos|rts ALARM [INSTANCE] [options]\n"
    "  ALARM            an alarm name (DEXTERITY_LOW) or code (1); `ack all` acknowledges every alarm\n"
    "  INSTANCE         joint, node id or level (1 warning, 2 critical); all (default) = every one\n"
    "  --for DURATION   shelve: how long (3600, 90s, 30m, 2h), at most dexmond's commands.shelve_max_s\n"
    "  --comment TEXT   for the journal\n"
    "  --key FILE       the operator's key (dexmon keygen; mode 0600): default $DEXMON_KEY,\n"
    "                   else ~/.config/dexmon/operator.key\n"
    "  --operator ID    which operator of the key file (default: its only one)\n"
    "  --config YAML    for publish.channel_prefix (default $DEXMON_CONFIG, the shipped YAML)\n"
    "  --prefix P       the channel prefix (instead of --config)\n"
    "  --lcm-url URL    LCM provider (default $LCM_DEFAULT_URL, LCM's default)\n"
    "  --arm ID         the arm dexmond monitors (default: commands.arm_id of --config, else this\n"
    "                   machine's id: give it where dexmond runs on another machine)\n"
    "  --wait SECONDS   wait for dexmond's verdict on <prefix>ALARM_RESULT, signed with the same key,\n"
    "                   and print it: applied (and the alarms it changed), refused or rejected, why\n"
    "oos = out of service, rts = return to service (both need a key of role engineer). The command is\n"
    "HMAC-SHA256 signed with the key, stamped with the time and the next sequence number of FILE.seq\n"
    "(dexmond refuses old or replayed commands). A verdict whose MAC does not verify is not dexmond's:\n"
    "it is ignored (and counted). Exit 0 sent (with --wait: applied), 1 not sent or no verdict within\n"
    "--wait (dexmond not running, another prefix, a key dexmond does not hold: such a command gets no\n"
    "verdict), 2 bad arguments, 3 refused (not applicable: its reason printed), 4 rejected (expired,\n"
    "replayed, for another arm, seq too far ahead: its reason printed).\n";

const char kKeygenUsage[] =
    "usage: dexmon keygen OPERATOR [--out FILE] [--keys-file FILE] [--role operator|engineer]\n"
    "  Makes a random 32-byte HMAC-SHA256 key for OPERATOR and writes \"OPERATOR HEXKEY [ROLE]\" to\n"
    "  FILE (default OPERATOR.key; created mode 0600, never overwritten, its missing folders made\n"
    "  0700): the operator's --key for `dexmon alarm`. --keys-file appends the same line to\n"
    "  dexmond's keys file (commands.keys_file; created 0600 if missing), which must be readable by\n"
    "  dexmond's user only. --role: operator (default: ack, shelve up to commands.shelve_max_s,\n"
    "  unshelve) or engineer (also out of service, return to service, shelves up to\n"
    "  commands.engineer_shelve_max_s).\n";

int8_t action_of(const std::string& a)
{
    if (a == "ack") return DEXMON_ALARM_COMMAND_T_ACTION_ACK;
    if (a == "shelve") return DEXMON_ALARM_COMMAND_T_ACTION_SHELVE;
    if (a == "unshelve") return DEXMON_ALARM_COMMAND_T_ACTION_UNSHELVE;
    if (a == "oos") return DEXMON_ALARM_COMMAND_T_ACTION_OUT_OF_SERVICE;
    if (a == "rts") return DEXMON_ALARM_COMMAND_T_ACTION_RETURN_TO_SERVICE;
    throw cli::UsageError("'" + a + "' is not ack, shelve, unshelve, oos or rts");
}

std::string default_key()
{
    if (const char* k = std::getenv("DEXMON_KEY")) return k;
    const char* home = std::getenv("HOME");
    return std::string(home ? home : ".") + "/.config/dexmon/operator.key";
}

const command::Key& pick_key(const command::KeySet& ks, const std::string& op, const std::string& file)
{
    if (!op.empty()) {
        if (const command::Key* k = ks.find(op.c_str())) return *k;
        throw cli::UsageError(file + ": no key for operator '" + op + "'");
    }
    if (ks.n != 1) throw cli::UsageError(file + ": " + std::to_string(ks.n) + " operators: name one with --operator");
    return ks.keys[0];
}

// max(now, last + 1), the last one kept in KEYFILE.seq under a lock: strictly increasing across
// invocations even if the clock steps back.
int64_t next_seq(const std::string& key_file, int64_t now_us)
{
    const std::string path = key_file + ".seq";
    const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
    if (fd < 0 || flock(fd, LOCK_EX) != 0) {
        std::fprintf(stderr, "dexmon alarm: %s: %s; using the time as seq\n", path.c_str(), std::strerror(errno));
        if (fd >= 0) close(fd);
        return now_us;
    }
    char buf[32] = {};
    const ssize_t n = pread(fd, buf, sizeof buf - 1, 0);
    const int64_t last = n > 0 ? std::strtoll(buf, nullptr, 10) : 0;
    const int64_t seq = now_us > last ? now_us : last + 1;
    const int len = std::snprintf(buf, sizeof buf, "%" PRId64 "\n", seq);
    if (ftruncate(fd, 0) != 0 || pwrite(fd, buf, size_t(len), 0) != len)
        std::fprintf(stderr, "dexmon alarm: %s: cannot write the seq\n", path.c_str());
    close(fd);
    return seq;
}

// The verdict awaited: the command's digest, the key its MAC must verify under.
struct Wait {
    command::Command c;
    const command::Key* key = nullptr;
    std::string channel; // <prefix>ALARM_RESULT
    uint8_t digest[32] = {};
    int outcome = 0, forged = 0;
    std::string text, changes;
};

std::string alarm_name(int32_t code)
{
    for (const alarm::Descriptor& row : alarm::table())
        if (row.code == code) return row.name;
    return "code " + std::to_string(code);
}

void on_result(const lcm_recv_buf_t* rbuf, const char*, void* user)
{
    auto* w = static_cast<Wait*>(user);
    const auto* p = static_cast<const uint8_t*>(rbuf->data);
    if (w->outcome || rbuf->data_size > command::kMaxSigned) return;
    if (!command::wire_mac_ok(w->key->key, w->channel.c_str(), p, rbuf->data_size)) {
        ++w->forged; // not signed with this key: not dexmond's answer to us
        return;
    }
    dexmon_alarm_result_t m;
    if (dexmon_alarm_result_t_decode(p, 0, int(rbuf->data_size), &m) < 0) return;
    if (std::memcmp(m.command_sha256, w->digest, 32) == 0 && m.seq == w->c.seq &&
        std::strcmp(m.operator_id, w->c.operator_id) == 0) {
        w->outcome = m.outcome;
        w->text = util::escaped(m.text);
        for (int i = 0; i < m.num_changed; ++i)
            w->changes += "  " + cli::alarm_label(alarm_name(m.changed_code[i]), m.changed_instance[i]) + " now " +
                          alarm::state_name(alarm::State(m.changed_state[i])) + "\n";
    }
    dexmon_alarm_result_t_decode_cleanup(&m);
}

// Exit 0 applied, 3 refused, 4 rejected, 1 no verdict of dexmond's within `seconds`.
int wait_for_verdict(lcm_t* lcm, Wait& w, double seconds)
{
    const int64_t end = util::realtime_us() + int64_t(seconds * 1e6);
    while (!w.outcome && util::realtime_us() < end) lcm_handle_timeout(lcm, 50);
    if (w.forged)
        std::fprintf(stderr, "dexmon alarm: ignored %d answer(s) on %s not signed with this key (not dexmond's)\n",
                     w.forged, w.channel.c_str());
    if (!w.outcome) {
        std::fprintf(stderr,
                     "dexmon alarm: no verdict from dexmond within %g s (not running, another channel prefix or "
                     "arm, or a key it does not hold: see its STATUS and journal)\n",
                     seconds);
        return 1;
    }
    std::printf("dexmond: %s\n%s", w.text.c_str(), w.changes.c_str());
    if (w.outcome == DEXMON_ALARM_RESULT_T_OUTCOME_APPLIED) return 0;
    return w.outcome == DEXMON_ALARM_RESULT_T_OUTCOME_REFUSED ? 3 : 4;
}

command::Command build(const cli::Options& o, const command::Key& key, const std::string& key_file,
                       const std::string& arm)
{
    command::Command c;
    c.action = action_of(o.positional[0]);
    c.code = cli::alarm_code(o.positional[1]);
    c.instance = o.positional.size() > 2 ? cli::instance(o.positional[2]) : -1;
    if (c.code == -1 && c.action != DEXMON_ALARM_COMMAND_T_ACTION_ACK)
        throw cli::UsageError("only ack takes every alarm (all)");
    if (c.action == DEXMON_ALARM_COMMAND_T_ACTION_SHELVE) {
        if (!o.values.count("--for")) throw cli::UsageError("shelve needs --for DURATION");
        c.duration_us = cli::duration_us(o.get("--for"));
    } else if (o.values.count("--for")) {
        throw cli::UsageError("--for is for shelve");
    }
    if (!command::set(c.comment, o.get("--comment").c_str())) throw cli::UsageError("--comment: longer than 255 bytes");
    command::set(c.operator_id, key.operator_id);
    c.utime_us = util::realtime_us();
    if (!command::set(c.arm_id, arm.c_str()) || !command::valid_arm_id(c.arm_id))
        throw cli::UsageError("--arm / commands.arm_id '" + util::escaped(arm) + "' is not 1..63 of ASCII 0x21..0x7e");
    c.seq = next_seq(key_file, c.utime_us);
    return c;
}

int send(const cli::Options& o)
{
    if (o.positional.size() < 2 || o.positional.size() > 3) throw cli::UsageError("needs ACTION ALARM [INSTANCE]");
    const std::string key_file = o.get("--key", default_key());
    const command::KeySet ks = command::load_keys(key_file);
    const command::Key& key = pick_key(ks, o.get("--operator"), key_file);
    std::string prefix = o.get("--prefix"), arm = o.get("--arm");
    if (prefix.empty() || arm.empty()) {
        const Config cfg = load_config(cli::config_path(o));
        if (prefix.empty()) prefix = cfg.publish.channel_prefix;
        if (arm.empty()) arm = command::arm_id_or_machine(cfg.commands.arm_id);
    }
    const double wait_s = o.values.count("--wait") ? cli::duration_us(o.get("--wait")) * 1e-6 : 0;
    Wait w;
    w.c = build(o, key, key_file, arm);
    w.key = &key;
    w.channel = prefix + "ALARM_RESULT";
    uint8_t wire[command::kMaxWire];
    const std::string channel = prefix + "ALARM_COMMAND";
    const int n = command::sign(w.c, key.key, channel.c_str(), wire, sizeof wire);
    if (n < 0) throw cli::UsageError("the command does not fit 1024 bytes");
    command::sha256(wire, size_t(n), w.digest);
    const std::string url = o.get("--lcm-url");
    lcm_t* lcm = lcm_create(url.empty() ? nullptr : url.c_str());
    if (!lcm) throw std::runtime_error("--lcm-url '" + url + "': LCM could not start on it");
    lcm_subscription_t* sub = wait_s > 0 ? lcm_subscribe(lcm, w.channel.c_str(), on_result, &w) : nullptr;
    const int rc = lcm_publish(lcm, channel.c_str(), wire, unsigned(n));
    if (rc == 0)
        std::printf("sent %s %s%s as %s (seq %" PRId64 ") on %s\n", command::action_name(w.c.action),
                    o.positional[1].c_str(), o.positional.size() > 2 ? (" #" + o.positional[2]).c_str() : "",
                    w.c.operator_id, w.c.seq, channel.c_str());
    int status = rc == 0 ? 0 : 1;
    if (rc == 0 && wait_s > 0) status = wait_for_verdict(lcm, w, wait_s);
    if (sub) lcm_unsubscribe(lcm, sub);
    lcm_destroy(lcm);
    return status;
}

} // namespace

int cmd_alarm(int argc, char** argv)
{
    try {
        const cli::Options o = cli::parse(
            argc, argv,
            {"--for", "--comment", "--key", "--operator", "--config", "--prefix", "--lcm-url", "--wait", "--arm"}, {});
        if (o.has("--help")) {
            std::fputs(kAlarmUsage, stdout);
            return 0;
        }
        return send(o);
    } catch (const cli::UsageError& e) {
        std::fprintf(stderr, "dexmon alarm: %s\n%s", e.what(), kAlarmUsage);
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "dexmon alarm: %s\n", e.what());
        return 2;
    }
}

int cmd_keygen(int argc, char** argv)
{
    try {
        const cli::Options o = cli::parse(argc, argv, {"--out", "--keys-file", "--role"}, {});
        if (o.has("--help")) {
            std::fputs(kKeygenUsage, stdout);
            return 0;
        }
        if (o.positional.size() != 1) throw cli::UsageError("needs one OPERATOR");
        const std::string op = o.positional[0];
        const std::string out = o.get("--out", op + ".key"), role = o.get("--role", "operator");
        if (role != "operator" && role != "engineer")
            throw cli::UsageError("--role: '" + role + "' is not operator or engineer");
        command::make_key(op, out, o.get("--keys-file"),
                          role == "engineer" ? command::Role::ENGINEER : command::Role::OPERATOR);
        std::printf("key of '%s' (role %s) written to %s (mode 0600)%s%s\n", op.c_str(), role.c_str(), out.c_str(),
                    o.has("--keys-file") ? ", appended to " : "", o.get("--keys-file").c_str());
        return 0;
    } catch (const cli::UsageError& e) {
        std::fprintf(stderr, "dexmon keygen: %s\n%s", e.what(), kKeygenUsage);
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "dexmon keygen: %s\n", e.what());
        return 2;
    }
}
