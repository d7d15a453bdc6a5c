// dexmond's operations edge (dexmond_ops.hpp).
#include "dexmond_ops.hpp"

#include <cinttypes>
#include <cstdio>

#include "dexmon/command/keys_file.hpp"
#include "dexmon/util/escape.hpp"

// debian/changelog's version (pkg/build.mk).
#ifndef DEXMON_VERSION
#error "DEXMON_VERSION is not defined (pkg/build.mk passes it)"
#endif

namespace dexmond {
namespace {

dexmon::command::KeySet read_keys(const dexmon::Config& cfg)
{
    if (cfg.commands.keys_file.empty()) return {};
    return dexmon::command::load_keys(cfg.commands.keys_file);
}

std::string config_text(const dexmon::Config& cfg, const std::string& path, const char* what)
{
    char text[512];
    std::snprintf(text, sizeof text, "%s %s: oil %s, channels %s*, arm %s, keys %s, legacy ALARM_ACK %s", what,
                  path.c_str(), cfg.oil.c_str(), cfg.publish.channel_prefix.c_str(),
                  dexmon::command::arm_id_or_machine(cfg.commands.arm_id).c_str(),
                  cfg.commands.keys_file.empty() ? "(none)" : cfg.commands.keys_file.c_str(),
                  cfg.commands.legacy_ack ? "applied" : "ignored");
    return text;
}

// The journaled seqs into the verifier, but one beyond the seq window of now (a seq of
// INT64_MAX accepted before the window existed would lock its operator out for good): the
// start's not-before guard refuses every command of before the start in any case.
void restore_seqs(dexmon::daemon::Core& core, const std::vector<dexmon::journal::OperatorSeq>& seqs, int64_t wall_us)
{
    for (const auto& s : seqs) {
        if (s.seq > wall_us + dexmon::command::kSeqAhead) {
            std::fprintf(stderr, "dexmond: journal: the last seq of '%s' is beyond the seq window of now; not used\n",
                         dexmon::util::escaped(s.operator_id).c_str());
            continue;
        }
        core.verifier().set_last_seq(s.operator_id.c_str(), s.seq);
    }
}

} // namespace

void Operations::start(const dexmon::Config& cfg, const std::string& config_path, const std::string& source,
                       int64_t wall_us)
{
    core_.set_keys(read_keys(cfg));
    core_.verifier().set_arm(dexmon::command::arm_id_or_machine(cfg.commands.arm_id).c_str());
    if (!cfg.journal.path.empty()) {
        journal_ = std::make_unique<dexmon::journal::SqliteJournal>(dexmon::journal::SqliteJournal::Options{
            cfg.journal.path, cfg.journal.retention_days, cfg.journal.synchronous == dexmon::Synchronous::full});
        const auto states = journal_->load_states();
        const auto seqs = journal_->load_seqs();
        restore_seqs(core_, seqs, wall_us);
        core_.attach_journal(journal_.get());
        if (!journal_->kept_aside().empty()) core_.journal_at_start("journal", journal_->error());
        const int n = core_.restore(states);
        if (journal_->health() == dexmon::journal::Health::FAILED)
            std::fprintf(stderr, "dexmond: journal: %s; JOURNAL_FAILED is raised, monitoring goes on\n",
                         journal_->error());
        else
            std::fprintf(stderr, "dexmond: journal %s: %d alarm states restored, %zu operators' seqs\n",
                         cfg.journal.path.c_str(), n, seqs.size());
    }
    // a restart reopens no replay window, whatever the journal holds (lost, new, replaced)
    core_.verifier().set_not_before(wall_us);
    core_.journal_at_start("start", "dexmond " DEXMON_VERSION " started on " + source);
    core_.journal_at_start("config", config_text(cfg, config_path, "config loaded"));
}

std::string Operations::reload(const dexmon::Config& cfg, const std::string& config_path, int64_t now_us)
{
    std::string err;
    try {
        core_.set_keys(read_keys(cfg));
    } catch (const std::exception& e) {
        err = e.what();
    }
    core_.verifier().set_arm(dexmon::command::arm_id_or_machine(cfg.commands.arm_id).c_str());
    core_.journal_event(
        now_us, "config",
        config_text(cfg, config_path, err.empty() ? "config reloaded" : "config reloaded, keys kept").c_str());
    return err;
}

void Operations::turn(dexmon::publish::LcmPublisher& pub, bool live, int64_t src_now_us)
{
    // live: an ack or command takes effect at its receive time on the bus time line (after
    // the frames received before it); a replay applies it at once, at the log's time
    const int64_t due = live ? src_now_us : INT64_MAX;
    // what waits beyond the publisher's queues is read once they are worked off, up to a bound
    // per turn (a flood delays the frames by at most that many HMACs)
    for (int k = 0; k < 64; ++k) {
        const int waiting = pub.poll_incoming();
        if (waiting == 0 || drain(pub, live, due, src_now_us) == 0) break;
    }
    core_.set_commands_dropped(pub.commands_dropped());
    if (journal_) journal_->maintain(core_.now_us());
    if (const int64_t n = ack_log_.flush(core_.now_us()))
        std::fprintf(stderr, "dexmond: %lld more ALARM_ACKs applied (lines of more than 10 a second)\n", (long long)n);
}

int Operations::drain(dexmon::publish::LcmPublisher& pub, bool live, int64_t due, int64_t src_now_us)
{
    int n = 0;
    dexmon::publish::Ack a;
    while (pub.pop_ack(a, due)) {
        ++n;
        const int k = core_.legacy_ack(a.code, a.instance, a.operator_name, a.recv_us, live ? a.recv_us : src_now_us);
        if (k >= 0 && ack_log_.admit(core_.now_us()))
            std::fprintf(stderr, "dexmond: ALARM_ACK code %d instance %d by '%s': %d alarm(s) acknowledged\n",
                         int(a.code), int(a.instance), dexmon::util::escaped(a.operator_name).c_str(), k);
    }
    static dexmon::publish::RawCommand c;
    while (pub.pop_command(c, due)) {
        ++n;
        core_.command(c.data, c.size, pub.command_channel().c_str(), c.recv_us, live ? c.recv_us : src_now_us);
    }
    return n;
}

void Operations::stop(int64_t now_us, const char* how)
{
    char text[128];
    std::snprintf(text, sizeof text, "dexmond stopped %s", how);
    core_.journal_event(now_us, "stop", text);
}

} // namespace dexmond
