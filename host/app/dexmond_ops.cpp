// dexmond's operations edge (dexmond_ops.hpp).
#include "dexmond_ops.hpp"

#include <cinttypes>
#include <cstdio>

#include "dexmon/command/keys_file.hpp"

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
    std::snprintf(text, sizeof text, "%s %s: oil %s, channels %s*, keys %s, legacy ALARM_ACK %s", what, path.c_str(),
                  cfg.oil.c_str(), cfg.publish.channel_prefix.c_str(),
                  cfg.commands.keys_file.empty() ? "(none)" : cfg.commands.keys_file.c_str(),
                  cfg.commands.legacy_ack ? "applied" : "ignored");
    return text;
}

} // namespace

void Operations::start(const dexmon::Config& cfg, const std::string& config_path, const std::string& source,
                       int64_t wall_us)
{
    core_.set_keys(read_keys(cfg));
    bool seqs_known = false;
    if (!cfg.journal.path.empty()) {
        journal_ = std::make_unique<dexmon::journal::SqliteJournal>(dexmon::journal::SqliteJournal::Options{
            cfg.journal.path, cfg.journal.retention_days, cfg.journal.synchronous == dexmon::Synchronous::full});
        const auto states = journal_->load_states();
        const auto seqs = journal_->load_seqs();
        seqs_known = journal_->loaded();
        for (const auto& s : seqs) core_.verifier().set_last_seq(s.operator_id.c_str(), s.seq);
        core_.attach_journal(journal_.get());
        const int n = core_.restore(states);
        if (journal_->health() == dexmon::journal::Health::FAILED)
            std::fprintf(stderr, "dexmond: journal: %s; JOURNAL_FAILED is raised, monitoring goes on\n",
                         journal_->error());
        else
            std::fprintf(stderr, "dexmond: journal %s: %d alarm states restored, %zu operators' seqs\n",
                         cfg.journal.path.c_str(), n, seqs.size());
    }
    if (!seqs_known) core_.verifier().set_not_before(wall_us); // a restart reopens no replay window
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
    dexmon::publish::Ack a;
    while (pub.pop_ack(a, due)) {
        const int k = core_.legacy_ack(a.code, a.instance, a.operator_name, a.recv_us, live ? a.recv_us : src_now_us);
        if (k >= 0)
            std::fprintf(stderr, "dexmond: ALARM_ACK code %d instance %d by '%s': %d alarm(s) acknowledged\n",
                         int(a.code), int(a.instance), a.operator_name, k);
    }
    static dexmon::publish::RawCommand c;
    while (pub.pop_command(c, due))
        core_.command(c.data, c.size, pub.command_channel().c_str(), c.recv_us, live ? c.recv_us : src_now_us);
    if (journal_) journal_->maintain(core_.now_us());
}

void Operations::stop(int64_t now_us, const char* how)
{
    char text[128];
    std::snprintf(text, sizeof text, "dexmond stopped %s", how);
    core_.journal_event(now_us, "stop", text);
}

} // namespace dexmond
