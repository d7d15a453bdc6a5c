// dexmond's operations edge: the journal (SQLite) and the operators' keys named by the YAML,
// restore at start, ALARM_ACK and ALARM_COMMAND from LCM into the core, reload and stop.
#pragma once
#include <cstdint>
#include <memory>
#include <string>

#include "dexmon/config/config.hpp"
#include "dexmon/daemon/core.hpp"
#include "dexmon/journal/sqlite_journal.hpp"
#include "dexmon/publish/lcm_publisher.hpp"
#include "dexmon/util/log_throttle.hpp"

namespace dexmond {

class Operations {
public:
    explicit Operations(dexmon::daemon::Core& core) : core_(core) {}

    // Before the first frame: opens the journal (journal.path; one that cannot be written
    // raises JOURNAL_FAILED, dexmond goes on), restores the alarm states and the operators'
    // seqs (and whatever it holds, commands stamped before wall_us are refused), reads the keys file
    // (throws KeyFileError naming it: dexmond does not start); start and config are journaled
    // at the core's start (the data's first time).
    void start(const dexmon::Config& cfg, const std::string& config_path, const std::string& source, int64_t wall_us);
    // SIGHUP with a valid new YAML: the keys file again (kept as they were if it is bad: the
    // error is returned, "" when fine); the journal gets a "config" event.
    std::string reload(const dexmon::Config& cfg, const std::string& config_path, int64_t now_us);
    // Every turn: the acks and commands that are due into the core; the journal's upkeep.
    void turn(dexmon::publish::LcmPublisher& pub, bool live, int64_t src_now_us);
    void stop(int64_t now_us, const char* how); // "by Terminated", "at the end of the replay"

private:
    int drain(dexmon::publish::LcmPublisher& pub, bool live, int64_t due, int64_t src_now_us);
    dexmon::daemon::Core& core_;
    std::unique_ptr<dexmon::journal::SqliteJournal> journal_;
    dexmon::util::LogThrottle ack_log_{10, 1000000}; // applied legacy acks' lines: 10 a second
};

} // namespace dexmond
