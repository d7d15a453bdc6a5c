// SQLite journal: schema, prepared statements, one transaction per record (sqlite_journal.hpp).
#include "dexmon/journal/sqlite_journal.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <time.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace dexmon::journal {
namespace {

const char kSchema[] =
    "CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);"
    "INSERT OR IGNORE INTO meta VALUES('schema', '1');"
    "CREATE TABLE IF NOT EXISTS transitions(id INTEGER PRIMARY KEY, utime_us INTEGER NOT NULL,"
    " seq INTEGER NOT NULL, code INTEGER NOT NULL, name TEXT NOT NULL, instance INTEGER NOT NULL,"
    " severity INTEGER NOT NULL, state INTEGER NOT NULL, active INTEGER NOT NULL, value REAL, threshold REAL,"
    " unit TEXT NOT NULL, cause INTEGER NOT NULL, operator_id TEXT NOT NULL, command_seq INTEGER NOT NULL,"
    " shelved_until_us INTEGER NOT NULL, text TEXT NOT NULL);"
    "CREATE INDEX IF NOT EXISTS transitions_by_time ON transitions(utime_us);"
    "CREATE TABLE IF NOT EXISTS alarm_state(code INTEGER NOT NULL, instance INTEGER NOT NULL, name TEXT NOT NULL,"
    " seq INTEGER NOT NULL, utime_us INTEGER NOT NULL, state INTEGER NOT NULL, base INTEGER NOT NULL,"
    " active INTEGER NOT NULL, out_of_service INTEGER NOT NULL, suppressed INTEGER NOT NULL,"
    " shelved_until_us INTEGER NOT NULL, value REAL, severity INTEGER NOT NULL, operator_id TEXT NOT NULL,"
    " text TEXT NOT NULL, PRIMARY KEY(code, instance));"
    "CREATE TABLE IF NOT EXISTS commands(id INTEGER PRIMARY KEY, recv_us INTEGER NOT NULL,"
    " apply_us INTEGER NOT NULL, operator_id TEXT NOT NULL, seq INTEGER NOT NULL, utime_us INTEGER NOT NULL,"
    " action INTEGER NOT NULL, code INTEGER NOT NULL, instance INTEGER NOT NULL, duration_us INTEGER NOT NULL,"
    " comment TEXT NOT NULL, verdict TEXT NOT NULL, changed INTEGER NOT NULL);"
    "CREATE INDEX IF NOT EXISTS commands_by_time ON commands(recv_us);"
    "CREATE TABLE IF NOT EXISTS operator_seq(operator_id TEXT PRIMARY KEY, seq INTEGER NOT NULL);"
    "CREATE TABLE IF NOT EXISTS events(id INTEGER PRIMARY KEY, utime_us INTEGER NOT NULL, kind TEXT NOT NULL,"
    " text TEXT NOT NULL);"
    "CREATE INDEX IF NOT EXISTS events_by_time ON events(utime_us);";

const char* const kSql[] = {
    "INSERT INTO transitions(utime_us, seq, code, name, instance, severity, state, active, value, threshold,"
    " unit, cause, operator_id, command_seq, shelved_until_us, text) VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
    "INSERT OR REPLACE INTO alarm_state(code, instance, name, seq, utime_us, state, base, active, out_of_service,"
    " suppressed, shelved_until_us, value, severity, operator_id, text) VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
    "INSERT INTO commands(recv_us, apply_us, operator_id, seq, utime_us, action, code, instance, duration_us,"
    " comment, verdict, changed) VALUES(?,?,?,?,?,?,?,?,?,?,?,?)",
    "INSERT INTO operator_seq(operator_id, seq) VALUES(?, ?)"
    " ON CONFLICT(operator_id) DO UPDATE SET seq = max(seq, excluded.seq)",
    "INSERT INTO events(utime_us, kind, text) VALUES(?,?,?)",
    "BEGIN",
    "COMMIT",
};

constexpr int64_t kHourUs = 3600000000LL;

// Binds in order: one call per value.
struct Bind {
    sqlite3_stmt* st;
    int i = 0;
    Bind& operator()(int64_t v)
    {
        sqlite3_bind_int64(st, ++i, v);
        return *this;
    }
    Bind& operator()(double v)
    {
        sqlite3_bind_double(st, ++i, v);
        return *this;
    }
    Bind& operator()(const char* s)
    {
        sqlite3_bind_text(st, ++i, s ? s : "", -1, SQLITE_STATIC);
        return *this;
    }
};

} // namespace

SqliteJournal::SqliteJournal(const Options& o) : o_(o) { open(); }

SqliteJournal::~SqliteJournal() { close(); }

bool SqliteJournal::fail(const char* what) noexcept
{
    char buf[512];
    std::snprintf(buf, sizeof buf, "%s: %s: %s", o_.path.c_str(), what, db_ ? sqlite3_errmsg(db_) : "no database");
    error_ = buf;
    failed_ = true;
    ++failures_;
    if (db_ && !sqlite3_get_autocommit(db_)) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    return false;
}

bool SqliteJournal::exec(const char* sql) noexcept
{
    return sqlite3_exec(db_, sql, nullptr, nullptr, nullptr) == SQLITE_OK;
}

void SqliteJournal::close() noexcept
{
    for (sqlite3_stmt*& s : st_) {
        sqlite3_finalize(s);
        s = nullptr;
    }
    if (db_) sqlite3_close_v2(db_);
    db_ = nullptr;
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
}

namespace {

// File names of journals kept aside: the wall clock (a replay's time may be years old).
std::string stamp()
{
    timespec ts{};
    clock_gettime(CLOCK_REALTIME, &ts);
    return std::to_string(int64_t(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000);
}

bool sqlite_header(int fd) noexcept
{
    char head[16];
    return pread(fd, head, sizeof head, 0) == ssize_t(sizeof head) && std::memcmp(head, "SQLite format 3", 16) == 0;
}

} // namespace

// The file at the path: made 0600 if missing, refused if a link or not a regular file; then
// SQLite, WAL, the schema, the statements, quick_check.
bool SqliteJournal::open_file() noexcept
{
    const char* path = o_.path.c_str();
    struct stat st {};
    if (lstat(path, &st) == 0) {
        if (S_ISLNK(st.st_mode)) return fail("is a symbolic link: refused (give the file's own path)");
        if (!S_ISREG(st.st_mode)) return fail("is not a regular file: refused");
        if ((st.st_mode & 077) && chmod(path, 0600) != 0) return fail("cannot make it private (chmod 600)");
    } else {
        const int fd = ::open(path, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
        if (fd < 0) return fail((std::string("cannot open: ") + std::strerror(errno)).c_str());
        ::close(fd);
    }
    if (sqlite3_open_v2(path, &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX | SQLITE_OPEN_NOFOLLOW, nullptr) !=
        SQLITE_OK)
        return fail("cannot open");
    sqlite3_busy_timeout(db_, 200);
    sqlite3_stmt* wal = nullptr;
    bool is_wal = sqlite3_prepare_v2(db_, "PRAGMA journal_mode=WAL", -1, &wal, nullptr) == SQLITE_OK &&
                  sqlite3_step(wal) == SQLITE_ROW &&
                  std::strcmp(reinterpret_cast<const char*>(sqlite3_column_text(wal, 0)), "wal") == 0;
    sqlite3_finalize(wal);
    if (!is_wal) return fail("cannot switch to WAL mode");
    if (!exec(o_.synchronous_full ? "PRAGMA synchronous=FULL" : "PRAGMA synchronous=NORMAL"))
        return fail("PRAGMA synchronous");
    if (!exec(kSchema)) return fail("cannot create the tables");
    for (int i = 0; i < kStmts; ++i)
        if (sqlite3_prepare_v3(db_, kSql[i], -1, SQLITE_PREPARE_PERSISTENT, &st_[i], nullptr) != SQLITE_OK)
            return fail("not a dexmon journal");
    sqlite3_stmt* qc = nullptr;
    const bool ok = sqlite3_prepare_v2(db_, "PRAGMA quick_check(1)", -1, &qc, nullptr) == SQLITE_OK &&
                    sqlite3_step(qc) == SQLITE_ROW &&
                    std::strcmp(reinterpret_cast<const char*>(sqlite3_column_text(qc, 0)), "ok") == 0;
    sqlite3_finalize(qc);
    if (!ok) return fail("damaged (PRAGMA quick_check)");
    return watch();
}

// Our own descriptor of the file opened, and the identities of it and its -wal.
bool SqliteJournal::watch() noexcept
{
    fd_ = ::open(o_.path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
    struct stat st {
    }, wal{};
    if (fd_ < 0 || fstat(fd_, &st) != 0) return fail("cannot watch the file");
    if (lstat((o_.path + "-wal").c_str(), &wal) != 0) return fail("has no -wal file");
    dev_ = st.st_dev, ino_ = st.st_ino, size_ = st.st_size;
    wal_dev_ = wal.st_dev, wal_ino_ = wal.st_ino;
    return true;
}

// open_file, and once more in a fresh file when the one at the path is a damaged SQLite
// database (kept aside); a file that is not SQLite is left alone.
bool SqliteJournal::open() noexcept
{
    close();
    failed_ = false;
    error_.clear();
    if (open_file()) return true;
    const int fd = ::open(o_.path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
    const bool sqlite = fd >= 0 && sqlite_header(fd);
    if (fd >= 0) ::close(fd);
    if (!sqlite || !corrupt_error()) return false;
    const std::string why = error_;
    close();
    const std::string to = o_.path + ".damaged-" + stamp();
    set_aside(o_.path, to);
    aside_ = to;
    failed_ = false;
    if (!open_file()) return false;
    error_ = why + ": kept as " + to + "; writing a fresh journal";
    hold_fault();
    return true;
}

void SqliteJournal::hold_fault() noexcept { fault_until_us_ = now_us_ ? now_us_ + kFaultHoldUs : -1; }

bool SqliteJournal::corrupt_error() const noexcept
{
    const int rc = db_ ? sqlite3_errcode(db_) & 0xff : SQLITE_OK;
    return rc == SQLITE_CORRUPT || rc == SQLITE_NOTADB || (db_ && error_.find("quick_check") != std::string::npos);
}

void SqliteJournal::set_aside(const std::string& from, const std::string& to) noexcept
{
    std::rename(from.c_str(), to.c_str());
    for (const char* ext : {"-wal", "-shm"}) std::rename((from + ext).c_str(), (to + ext).c_str());
}

// The open connection's content (the journal as it was, wherever its file went) into `to`.
void SqliteJournal::keep_copy(const std::string& to, bool& ok) noexcept
{
    sqlite3* dst = nullptr;
    ok = false;
    const int fd = ::open(to.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
    if (fd < 0) return;
    ::close(fd);
    if (sqlite3_open_v2(to.c_str(), &dst, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOFOLLOW, nullptr) == SQLITE_OK) {
        sqlite3_backup* b = sqlite3_backup_init(dst, "main", db_, "main");
        ok = b && sqlite3_backup_step(b, -1) == SQLITE_DONE;
        if (b) sqlite3_backup_finish(b);
    }
    sqlite3_close_v2(dst);
}

// Is the file still the journal opened? Identity, -wal, size, header.
const char* SqliteJournal::damage() noexcept
{
    struct stat ps {
    }, fs{}, ws{};
    const std::string& p = o_.path;
    if (fd_ < 0) return nullptr;
    if (fstat(fd_, &fs) != 0) return "cannot be checked (fstat)";
    if (lstat(p.c_str(), &ps) != 0) return fs.st_nlink == 0 ? "was deleted" : "was renamed";
    if (S_ISLNK(ps.st_mode)) return "was replaced by a symbolic link";
    if (uint64_t(ps.st_dev) != dev_ || uint64_t(ps.st_ino) != ino_) return "was replaced by another file";
    if (lstat((p + "-wal").c_str(), &ws) != 0 || uint64_t(ws.st_dev) != wal_dev_ || uint64_t(ws.st_ino) != wal_ino_)
        return "lost its -wal file (deleted or replaced)";
    if (fs.st_size < size_) {
        std::snprintf(why_, sizeof why_, "was truncated (%lld bytes, %lld before)", (long long)fs.st_size,
                      (long long)size_);
        return why_;
    }
    size_ = fs.st_size;
    if (fs.st_size > 0 && !sqlite_header(fd_)) return "was overwritten (no SQLite header)";
    return nullptr;
}

// The journal opened is gone or damaged: keep it aside, open a fresh one at the path, say so.
void SqliteJournal::recover(const char* why) noexcept
{
    const std::string t = stamp();
    const bool ours_at_path = std::strncmp(why, "was truncated", 13) == 0 || std::strncmp(why, "was overw", 9) == 0 ||
                              std::strncmp(why, "is corrupt", 10) == 0;
    std::string kept;
    if (ours_at_path) {
        close();
        kept = o_.path + ".damaged-" + t;
        set_aside(o_.path, kept);
    } else {
        bool copied = false;
        kept = o_.path + ".kept-" + t;
        if (db_) keep_copy(kept, copied);
        if (!copied) kept = "(not copied: " + std::string(db_ ? sqlite3_errmsg(db_) : "closed") + ")";
        close();
        struct stat st {};
        if (lstat(o_.path.c_str(), &st) == 0) set_aside(o_.path, o_.path + ".foreign-" + t);
        std::remove((o_.path + "-wal").c_str()); // the old journal's, if it is still there
        std::remove((o_.path + "-shm").c_str());
    }
    aside_ = kept;
    const int64_t failures = failures_;
    const bool fresh = open();
    failures_ = failures;
    char text[768];
    std::snprintf(text, sizeof text, "%s %s: kept as %s; %s", o_.path.c_str(), why, kept.c_str(),
                  fresh ? "writing a fresh journal" : "no fresh journal either");
    if (fresh) {
        try_write([&] {
            Bind{st_[EVENT]}(now_us_)("journal")(static_cast<const char*>(text));
            return step_reset(st_[EVENT]);
        });
        error_ = text;
    }
    hold_fault();
}

// One transaction of body(); false (the journal FAILED) if any step failed.
template <class F> bool SqliteJournal::try_write(F body) noexcept
{
    if (failed_ || !db_) return false;
    if (!step_reset(st_[BEGIN])) return fail("cannot begin a transaction");
    if (!body()) return fail("cannot write");
    return commit();
}

// A record: the file checked, written; on a damaged file once more into a fresh journal; a
// record that could not be written is counted (lost_).
template <class F> bool SqliteJournal::write(F body) noexcept
{
    const bool was_ok = !failed_ && db_; // a FAILED one is left to maintain()'s retry
    if (was_ok) {
        if (const char* why = damage()) recover(why);
    }
    if (try_write(body)) return true;
    if (was_ok && db_) {
        const char* why = corrupt_error() ? "is corrupt (a write failed)" : damage();
        if (why) {
            recover(why);
            if (try_write(body)) return true;
        }
    }
    ++lost_;
    return false;
}

bool SqliteJournal::step_reset(sqlite3_stmt* st) noexcept
{
    const int rc = sqlite3_step(st);
    sqlite3_reset(st);
    sqlite3_clear_bindings(st);
    return rc == SQLITE_DONE;
}

bool SqliteJournal::commit() noexcept
{
    if (!step_reset(st_[COMMIT])) return fail("cannot commit");
    ++writes_;
    return true;
}

bool SqliteJournal::transition(const dexmon_alarm_t& m, const alarm::Snapshot& s) noexcept
{
    return write([&] {
        Bind{st_[TRANSITION]}(m.utime)(m.seq)(int64_t(m.code))(m.name)(int64_t(m.instance))(int64_t(m.severity))(
            int64_t(m.state))(int64_t(m.active))(m.value)(m.threshold)(m.unit)(int64_t(m.cause))(m.operator_id)(
            m.command_seq)(m.shelved_until_us)(m.text);
        if (!step_reset(st_[TRANSITION])) return false;
        Bind{st_[STATE]}(int64_t(m.code))(int64_t(m.instance))(m.name)(m.seq)(m.utime)(int64_t(m.state))(
            int64_t(s.base))(int64_t(s.active))(int64_t(s.out_of_service))(int64_t(s.suppressed))(s.shelved_until_us)(
            s.value)(int64_t(m.severity))(m.operator_id)(m.text);
        return step_reset(st_[STATE]);
    });
}

bool SqliteJournal::command(const CommandRecord& c) noexcept
{
    return write([&] {
        Bind{st_[COMMAND]}(c.recv_us)(c.apply_us)(c.operator_id)(c.seq)(c.utime_us)(int64_t(c.action))(int64_t(c.code))(
            int64_t(c.instance))(c.duration_us)(c.comment)(c.verdict)(int64_t(c.changed));
        if (!step_reset(st_[COMMAND])) return false;
        if (!c.authenticated) return true;
        Bind{st_[SEQ]}(c.operator_id)(c.seq);
        return step_reset(st_[SEQ]);
    });
}

bool SqliteJournal::event(int64_t t_us, const char* kind, const char* text) noexcept
{
    return write([&] {
        Bind{st_[EVENT]}(t_us)(kind)(text);
        return step_reset(st_[EVENT]);
    });
}

std::vector<AlarmState> SqliteJournal::load_states()
{
    std::vector<AlarmState> out;
    loaded_ = false;
    if (failed_) return out;
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db_,
                           "SELECT code, instance, seq, state, base, active, out_of_service, suppressed,"
                           " shelved_until_us, utime_us, value, operator_id FROM alarm_state ORDER BY seq",
                           -1, &st, nullptr) != SQLITE_OK) {
        fail("cannot read the alarm states");
        return out;
    }
    int rc;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
        AlarmState a;
        a.code = sqlite3_column_int(st, 0);
        a.instance = sqlite3_column_int(st, 1);
        a.seq = sqlite3_column_int64(st, 2);
        a.state = int8_t(sqlite3_column_int(st, 3));
        a.snap.base = alarm::State(sqlite3_column_int(st, 4));
        a.snap.active = sqlite3_column_int(st, 5) != 0;
        a.snap.out_of_service = sqlite3_column_int(st, 6) != 0;
        a.snap.suppressed = sqlite3_column_int(st, 7) != 0;
        a.snap.shelved_until_us = sqlite3_column_int64(st, 8);
        a.snap.changed_us = sqlite3_column_int64(st, 9);
        a.snap.value = sqlite3_column_double(st, 10);
        const unsigned char* op = sqlite3_column_text(st, 11);
        a.operator_id = op ? reinterpret_cast<const char*>(op) : "";
        out.push_back(a);
    }
    sqlite3_finalize(st);
    if (rc != SQLITE_DONE) {
        fail("cannot read the alarm states");
        out.clear();
        return out;
    }
    loaded_ = true;
    return out;
}

std::vector<OperatorSeq> SqliteJournal::load_seqs()
{
    std::vector<OperatorSeq> out;
    if (failed_) return out;
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db_, "SELECT operator_id, seq FROM operator_seq", -1, &st, nullptr) != SQLITE_OK) {
        fail("cannot read the operators' seqs");
        loaded_ = false;
        return out;
    }
    int rc;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW)
        out.push_back({reinterpret_cast<const char*>(sqlite3_column_text(st, 0)), sqlite3_column_int64(st, 1)});
    sqlite3_finalize(st);
    if (rc != SQLITE_DONE) {
        fail("cannot read the operators' seqs");
        loaded_ = false;
        out.clear();
    }
    return out;
}

void SqliteJournal::prune(int64_t now_us) noexcept
{
    const int64_t before = now_us - int64_t(o_.retention_days * 86400e6);
    static const char* const kDelete[] = {
        "DELETE FROM transitions WHERE id IN (SELECT id FROM transitions WHERE utime_us < ? LIMIT 10000)",
        "DELETE FROM commands WHERE id IN (SELECT id FROM commands WHERE recv_us < ? LIMIT 10000)",
        "DELETE FROM events WHERE id IN (SELECT id FROM events WHERE utime_us < ? LIMIT 10000)",
    };
    for (const char* sql : kDelete) {
        sqlite3_stmt* st = nullptr;
        if (sqlite3_prepare_v2(db_, sql, -1, &st, nullptr) != SQLITE_OK) {
            fail("cannot delete old records");
            return;
        }
        sqlite3_bind_int64(st, 1, before);
        const int rc = sqlite3_step(st);
        sqlite3_finalize(st);
        if (rc != SQLITE_DONE) {
            fail("cannot delete old records");
            return;
        }
    }
}

void SqliteJournal::maintain(int64_t now_us) noexcept
{
    now_us_ = now_us;
    if (fault_until_us_ == -1) fault_until_us_ = now_us + kFaultHoldUs;
    if (fault_until_us_ && (now_us >= fault_until_us_ || now_us < fault_until_us_ - kFaultHoldUs)) {
        fault_until_us_ = 0;
        if (!failed_) error_.clear();
    }
    if (failed_) {
        if (now_us - last_retry_us_ < kRetryUs && now_us >= last_retry_us_) return;
        last_retry_us_ = now_us;
        const int64_t failures = failures_;
        if (!open()) {
            failures_ = failures; // a retry that fails is neither a write nor a lost record
            return;
        }
        char text[160];
        std::snprintf(text, sizeof text, "writable again: %lld records were not written meanwhile", (long long)lost_);
        if (try_write([&] {
                Bind{st_[EVENT]}(now_us)("journal")(static_cast<const char*>(text));
                return step_reset(st_[EVENT]);
            }))
            lost_ = 0;
        return;
    }
    if (now_us - last_check_us_ >= kCheckUs || now_us < last_check_us_) {
        last_check_us_ = now_us;
        if (const char* why = damage()) recover(why);
    }
    if (last_prune_us_ != 0 && now_us - last_prune_us_ < kHourUs && now_us >= last_prune_us_) return;
    last_prune_us_ = now_us;
    prune(now_us);
}

} // namespace dexmon::journal
