// The alarm journal in SQLite (Debian's libsqlite3), WAL mode: dexmond's writer edge behind
// journal::Port, restore at start, retention, and the retry of a journal that cannot be written.
//
// Tables (schema version 1; `dexmon alarms` reads them, journal_reader.hpp):
//   transitions(utime_us, seq, code, name, instance, severity, state, active, value, threshold,
//               unit, cause, operator_id, command_seq, shelved_until_us, text)  every published ALARM change
//   alarm_state(code, instance, ...)   each alarm's last change: what restore puts back
//   commands(recv_us, apply_us, operator_id, seq, utime_us, action, code, instance, duration_us,
//            comment, verdict, changed)                        every command and legacy ack
//   operator_seq(operator_id, seq)     the last accepted seq of each operator (replay window)
//   events(utime_us, kind, text)       start, stop, config, first_frame, journal
// A transition's row and its alarm_state row are one transaction. synchronous NORMAL (the
// default): a commit survives a crash of dexmond (kill -9) by construction, a power cut may
// lose the last ones; FULL: an fsync per commit, a power cut loses none. Retention deletes
// transitions, commands and events older than retention_days, never alarm_state or
// operator_seq.
//
// The file: created 0600 (its -wal and -shm take its mode), never through a symbolic link (one
// at the path at start is refused), PRAGMA quick_check'ed when opened. While open, before each
// write and every 100 ms of the caller's clock, it is checked to be still the file opened (not
// deleted, renamed, replaced, a link put in its place, its -wal deleted or replaced), no
// shorter than it was (truncated) and still headed "SQLite format 3" (overwritten); a write
// that fails as corrupt counts the same. A journal found so is kept aside for forensics: one
// no longer at the path is copied out of the open connection (SQLite's backup) to
// PATH.kept-T and whatever took its place renamed PATH.foreign-T; a damaged one at the path is
// renamed PATH.damaged-T (with its -wal); then a fresh journal is opened at PATH, the record
// that was being written goes into it, an event says what happened, and the journal reports
// FAILED with the reason for kFaultHoldUs (JOURNAL_FAILED is raised) while it writes. A file at
// the path at start that is a damaged SQLite database is kept aside the same way; one that is
// not SQLite at all is refused and left alone (FAILED). Every record that could not be
// written is counted, and the journal's event once it is writable again says how many.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "dexmon/journal/journal.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace dexmon::journal {

struct OperatorSeq {
    std::string operator_id;
    int64_t seq = 0;
};

class SqliteJournal final : public Port {
public:
    struct Options {
        std::string path;
        double retention_days = 90;
        bool synchronous_full = false;
    };
    // Opens (creates) the file; a file that cannot be opened, written or is not a journal leaves
    // the journal FAILED with the reason in error() (never throws).
    explicit SqliteJournal(const Options& o);
    ~SqliteJournal() override;
    SqliteJournal(const SqliteJournal&) = delete;
    SqliteJournal& operator=(const SqliteJournal&) = delete;

    // The journal's state at start (empty, loaded() false, when it cannot be read).
    std::vector<AlarmState> load_states();
    std::vector<OperatorSeq> load_seqs();
    bool loaded() const noexcept { return loaded_; }

    // From the daemon's loop, at the core's time now_us: the file checks (above) every 100 ms;
    // a FAILED journal is reopened at most every 5 s (retry_us) and, writable again, writes an
    // event saying how many records were lost; once an hour records older than the retention
    // are deleted (10000 a call).
    void maintain(int64_t now_us) noexcept;

    bool transition(const dexmon_alarm_t& m, const alarm::Snapshot& s) noexcept override;
    bool command(const CommandRecord& c) noexcept override;
    bool event(int64_t t_us, const char* kind, const char* text) noexcept override;
    Health health() const noexcept override { return failed_ || fault_until_us_ ? Health::FAILED : Health::OK; }
    const char* error() const noexcept override { return error_.c_str(); }
    int64_t writes() const noexcept override { return writes_; }
    int64_t failures() const noexcept override { return failures_; }
    int64_t lost() const noexcept { return lost_; }                   // records not written since the last report
    const std::string& kept_aside() const noexcept { return aside_; } // the last journal kept aside, "" if none

    static constexpr int64_t kRetryUs = 5000000;
    static constexpr int64_t kCheckUs = 100000;
    static constexpr int64_t kFaultHoldUs = 10000000;

private:
    bool open() noexcept;
    bool open_file() noexcept;
    bool watch() noexcept;
    void close() noexcept;
    bool fail(const char* what) noexcept; // records the error, rolls back; false
    bool exec(const char* sql) noexcept;
    bool commit() noexcept;
    bool step_reset(sqlite3_stmt* st) noexcept;
    void prune(int64_t now_us) noexcept;
    const char* damage() noexcept; // why the open file is no longer the journal, or null
    bool corrupt_error() const noexcept;
    void recover(const char* why) noexcept;
    void keep_copy(const std::string& to, bool& ok) noexcept;
    void set_aside(const std::string& from, const std::string& to) noexcept;
    void hold_fault() noexcept; // FAILED for kFaultHoldUs from now (from the first maintain at start)
    template <class F> bool write(F body) noexcept;
    template <class F> bool try_write(F body) noexcept;

    Options o_;
    sqlite3* db_ = nullptr;
    enum Stmt { TRANSITION, STATE, COMMAND, SEQ, EVENT, BEGIN, COMMIT, kStmts };
    sqlite3_stmt* st_[kStmts] = {};
    bool failed_ = false, loaded_ = false;
    std::string error_, aside_;
    int64_t writes_ = 0, failures_ = 0, lost_ = 0;
    int64_t last_retry_us_ = 0, last_prune_us_ = 0, last_check_us_ = 0, now_us_ = 0, fault_until_us_ = 0;
    int fd_ = -1; // the file opened, watched: its identity and size
    uint64_t dev_ = 0, ino_ = 0, wal_dev_ = 0, wal_ino_ = 0;
    int64_t size_ = 0;
    char why_[320] = "";
};

} // namespace dexmon::journal
