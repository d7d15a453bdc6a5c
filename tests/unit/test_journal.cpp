/* Unit test of journal/: the SQLite journal written, read back by the reader and restored (the
 * same fields), a journal that cannot be written (no directory, not a database, a full disk:
 * RLIMIT_FSIZE) failing with a reason and recovering by its retry, retention, and the EEMUA 191
 * figures of report.hpp on made-up transitions against values counted by hand. */
#include <glob.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "dexmon/journal/journal_reader.hpp"
#include "dexmon/journal/report.hpp"
#include "dexmon/journal/sqlite_journal.hpp"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cstdint>
extern "C" {
#include <cmocka.h>
}

using namespace dexmon;
using namespace dexmon::journal;

namespace {

constexpr int64_t T = 1765000000000000, S = 1000000;

std::string tmp_dir()
{
    char t[] = "/tmp/dxm-journal.XXXXXX";
    assert_non_null(mkdtemp(t));
    return t;
}

dexmon_alarm_t msg(int64_t t, int64_t seq, int32_t code, const char* name, int32_t inst, int8_t state, bool active,
                   const char* op = "")
{
    dexmon_alarm_t m{};
    m.utime = t;
    m.seq = seq;
    m.code = code;
    m.name = const_cast<char*>(name);
    m.instance = inst;
    m.severity = DEXMON_ALARM_T_SEVERITY_WARNING;
    m.state = state;
    m.active = active;
    m.value = 0.25;
    m.threshold = 0.3;
    m.unit = const_cast<char*>("m");
    m.text = const_cast<char*>("text");
    m.operator_id = const_cast<char*>(op);
    return m;
}

alarm::Snapshot snap(alarm::State base, bool active, int64_t until = 0)
{
    alarm::Snapshot s;
    s.base = base;
    s.active = active;
    s.shelved_until_us = until;
    s.value = 0.25;
    return s;
}

// Written, read back (reader and restore), seqs kept, commands and events in order.
void test_journal_write_read_restore(void**)
{
    const std::string d = tmp_dir(), path = d + "/j.sqlite";
    {
        SqliteJournal j({path, 90, false});
        assert_int_equal(int(j.health()), int(Health::OK));
        assert_true(j.load_states().empty() && j.loaded());
        assert_true(j.transition(msg(T, 1, 1, "DEXTERITY_LOW", 1, 1, true), snap(alarm::State::UNACKED, true)));
        assert_true(j.transition(msg(T + S, 2, 1, "DEXTERITY_LOW", 1, 5, true, "alice"),
                                 snap(alarm::State::UNACKED, true, T + 3600 * S)));
        assert_true(j.transition(msg(T + 2 * S, 3, 8, "DEPTH_RATING", -1, 1, true), snap(alarm::State::UNACKED, true)));
        CommandRecord c;
        c.recv_us = T + S;
        c.operator_id = "alice";
        c.seq = 41;
        c.action = 2;
        c.code = 1;
        c.instance = 1;
        c.verdict = "applied";
        c.authenticated = true;
        c.changed = 1;
        assert_true(j.command(c));
        c.seq = 40; // an older one never lowers the kept seq
        assert_true(j.command(c));
        c.authenticated = false;
        c.operator_id = "mallory";
        c.verdict = "rejected: bad mac";
        assert_true(j.command(c));
        assert_true(j.event(T, "start", "dexmond started"));
        assert_int_equal(j.writes(), 7);
    }
    SqliteJournal j({path, 90, false});
    const std::vector<AlarmState> st = j.load_states();
    assert_int_equal(st.size(), 2);
    assert_true(st[0].code == 1 && st[0].instance == 1 && st[0].seq == 2 && st[0].state == 5);
    assert_true(st[0].snap.shelved_until_us == T + 3600 * S && st[0].snap.active && st[0].operator_id == "alice");
    assert_true(st[0].snap.changed_us == T + S && st[0].snap.base == alarm::State::UNACKED);
    assert_true(st[1].code == 8 && st[1].seq == 3);
    const std::vector<OperatorSeq> seqs = j.load_seqs();
    assert_true(seqs.size() == 1 && seqs[0].operator_id == "alice" && seqs[0].seq == 41);
    Reader r(path);
    assert_int_equal(r.states().size(), 2);
    Filter f;
    assert_int_equal(r.transitions(f).size(), 3);
    f.code = 1;
    assert_int_equal(r.transitions(f).size(), 2);
    f.operator_id = "alice";
    assert_int_equal(r.transitions(f).size(), 1);
    Filter by_time;
    by_time.from_us = T + S;
    by_time.to_us = T + 2 * S;
    assert_int_equal(r.transitions(by_time).size(), 1);
    Filter mallory;
    mallory.operator_id = "mallory";
    const std::vector<CommandRow> cmds = r.commands(mallory);
    assert_true(cmds.size() == 1 && cmds[0].verdict == "rejected: bad mac");
    assert_true(r.events(Filter{}).size() == 1 && r.events(Filter{})[0].kind == "start");
    assert_int_equal(std::system(("rm -rf " + d).c_str()), 0);
}

// No directory: FAILED naming the file; once it exists, the retry (every 5 s of the core's
// time) makes it OK again and journals how many records were lost.
void test_journal_fails_and_recovers(void**)
{
    const std::string d = tmp_dir(), path = d + "/sub/j.sqlite";
    SqliteJournal j({path, 90, false});
    assert_int_equal(int(j.health()), int(Health::FAILED));
    assert_non_null(std::strstr(j.error(), (path + ": cannot open").c_str()));
    assert_false(j.loaded());
    assert_false(j.event(T, "x", "lost 1"));
    assert_false(j.transition(msg(T, 1, 1, "DEXTERITY_LOW", 1, 1, true), snap(alarm::State::UNACKED, true)));
    assert_int_equal(mkdir((d + "/sub").c_str(), 0700), 0);
    j.maintain(T); // the first retry is due at once
    assert_int_equal(int(j.health()), int(Health::OK));
    assert_string_equal(j.error(), "");
    Reader r(path);
    const std::vector<EventRow> ev = r.events(Filter{});
    assert_true(ev.size() == 1 && ev[0].text == "writable again: 2 records were not written meanwhile");
    // not a database: FAILED; the retry keeps failing, no records count as written
    const std::string junk = d + "/junk.sqlite";
    FILE* f = std::fopen(junk.c_str(), "w");
    std::fputs("this is not an SQLite database, it is a text file long enough to have a header......", f);
    std::fclose(f);
    SqliteJournal k({junk, 90, false});
    assert_int_equal(int(k.health()), int(Health::FAILED));
    assert_non_null(std::strstr(k.error(), "file is not a database"));
    k.maintain(T);
    k.maintain(T + SqliteJournal::kRetryUs);
    assert_int_equal(int(k.health()), int(Health::FAILED));
    assert_int_equal(k.writes(), 0);
    assert_int_equal(std::system(("rm -rf " + d).c_str()), 0);
}

// A full disk (the file may not grow: RLIMIT_FSIZE, EFBIG): writes fail, FAILED with the
// reason; space again and the next retry recovers.
void test_journal_full_disk(void**)
{
    const std::string d = tmp_dir(), path = d + "/j.sqlite";
    SqliteJournal j({path, 90, false});
    assert_true(j.event(T, "start", "x"));
    signal(SIGXFSZ, SIG_IGN);
    rlimit old{};
    getrlimit(RLIMIT_FSIZE, &old);
    rlimit small = old;
    small.rlim_cur = 4096;
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &small), 0);
    bool failed = false;
    const std::string big(2000, 'x');
    for (int i = 0; i < 200 && !failed; ++i) failed = !j.event(T + i, "fill", big.c_str());
    setrlimit(RLIMIT_FSIZE, &old);
    assert_true(failed);
    assert_int_equal(int(j.health()), int(Health::FAILED));
    assert_true(j.failures() >= 1);
    assert_non_null(std::strstr(j.error(), path.c_str()));
    j.maintain(T + 10 * S);
    assert_int_equal(int(j.health()), int(Health::OK));
    assert_true(j.event(T + 11 * S, "after", "room again"));
    assert_int_equal(std::system(("rm -rf " + d).c_str()), 0);
}

// Retention: transitions, commands and events older than retention_days go (once an hour),
// alarm states and operator seqs stay.
void test_journal_retention(void**)
{
    const std::string d = tmp_dir(), path = d + "/j.sqlite";
    const int64_t day = 86400 * S;
    SqliteJournal j({path, 2, false});
    j.transition(msg(T - 3 * day, 1, 1, "DEXTERITY_LOW", 1, 1, true), snap(alarm::State::UNACKED, true));
    j.transition(msg(T - day, 2, 1, "DEXTERITY_LOW", 2, 1, true), snap(alarm::State::UNACKED, true));
    CommandRecord c;
    c.recv_us = T - 3 * day;
    c.operator_id = "alice";
    c.seq = 9;
    c.verdict = "applied";
    c.authenticated = true;
    j.command(c);
    j.event(T - 3 * day, "start", "old");
    j.event(T, "start", "new");
    j.maintain(T);
    Reader r(path);
    const std::vector<TransitionRow> t = r.transitions(Filter{});
    assert_true(t.size() == 1 && t[0].seq == 2);
    assert_true(r.commands(Filter{}).empty());
    assert_true(r.events(Filter{}).size() == 1 && r.events(Filter{})[0].text == "new");
    assert_int_equal(r.states().size(), 2);
    assert_true(j.load_seqs().size() == 1);
    assert_int_equal(std::system(("rm -rf " + d).c_str()), 0);
}

// The journals kept aside for path: their file names (PATH.kept-T, PATH.damaged-T, ...).
std::vector<std::string> aside(const std::string& path, const char* kind)
{
    glob_t g{};
    std::vector<std::string> out;
    if (glob((path + "." + kind + "-*").c_str(), 0, nullptr, &g) == 0)
        for (size_t i = 0; i < g.gl_pathc; ++i)
            if (!std::strstr(g.gl_pathv[i], "-wal") && !std::strstr(g.gl_pathv[i], "-shm"))
                out.push_back(g.gl_pathv[i]);
    globfree(&g);
    return out;
}

enum class Harm { DELETE, RENAME_AND_LINK, REPLACE, TRUNCATE, OVERWRITE };

// What is done to the journal's file while it is open, by another process's hand.
void harm(const std::string& path, Harm h)
{
    const std::string other = path + ".other";
    switch (h) {
    case Harm::DELETE: assert_int_equal(unlink(path.c_str()), 0); break;
    case Harm::RENAME_AND_LINK:
        assert_int_equal(rename(path.c_str(), other.c_str()), 0);
        assert_int_equal(symlink(other.c_str(), path.c_str()), 0);
        break;
    case Harm::REPLACE:
        assert_int_equal(std::system(("cp " + path + " " + other + " && mv " + other + " " + path).c_str()), 0);
        break;
    case Harm::TRUNCATE: assert_int_equal(truncate(path.c_str(), 0), 0); break;
    case Harm::OVERWRITE: {
        FILE* f = std::fopen(path.c_str(), "r+");
        assert_non_null(f);
        std::fputs("not a journal any more", f);
        std::fclose(f);
        break;
    }
    }
}

// Each harm to the open file is noticed by the next check (maintain, 100 ms of the core's
// clock later): FAILED naming it, the old journal kept aside with its records, a fresh one at
// the path that takes the next record; OK again once the fault's hold is over.
void test_journal_damage_noticed(void**)
{
    const struct {
        Harm h;
        const char* why;
        const char* kind; // where the old records are kept
    } cases[] = {
        {Harm::DELETE, "was deleted", "kept"},
        {Harm::RENAME_AND_LINK, "was replaced by a symbolic link", "kept"},
        {Harm::REPLACE, "was replaced by another file", "kept"},
        {Harm::TRUNCATE, "was truncated", "damaged"},
        {Harm::OVERWRITE, "was overwritten", "damaged"},
    };
    for (const auto& c : cases) {
        const std::string d = tmp_dir(), path = d + "/j.sqlite";
        SqliteJournal j({path, 90, false});
        j.maintain(T);
        for (int i = 0; i < 20; ++i) assert_true(j.event(T + i, "before", "a record of before"));
        assert_int_equal(int(j.health()), int(Health::OK));
        harm(path, c.h);
        j.maintain(T + SqliteJournal::kCheckUs);
        assert_int_equal(int(j.health()), int(Health::FAILED));
        if (!std::strstr(j.error(), c.why)) fail_msg("%s: error '%s'", c.why, j.error());
        const std::vector<std::string> kept = aside(path, c.kind);
        assert_int_equal(kept.size(), 1);
        assert_non_null(std::strstr(j.error(), kept[0].c_str()));
        if (std::strcmp(c.kind, "kept") == 0) { // copied out of the open connection: every record
            Reader old(kept[0]);
            assert_int_equal(old.events(Filter{}).size(), 20);
        }
        assert_true(j.event(T + 2 * S, "after", "into the fresh journal"));
        struct stat st {};
        assert_int_equal(lstat(path.c_str(), &st), 0);
        assert_true(S_ISREG(st.st_mode) && (st.st_mode & 0777) == 0600);
        Reader fresh(path);
        const std::vector<EventRow> ev = fresh.events(Filter{});
        assert_int_equal(ev.size(), 2);
        assert_true(ev[0].kind == "journal" && ev[0].text.find(c.why) != std::string::npos);
        assert_true(ev[1].text == "into the fresh journal");
        j.maintain(T + SqliteJournal::kCheckUs + SqliteJournal::kFaultHoldUs);
        assert_int_equal(int(j.health()), int(Health::OK));
        assert_int_equal(std::system(("rm -rf " + d).c_str()), 0);
    }
}

// At start: a symbolic link at the path is refused (FAILED, nothing created through it); a
// damaged SQLite file is kept aside and a fresh journal opened; a new file is made 0600.
void test_journal_start_checks(void**)
{
    const std::string d = tmp_dir(), path = d + "/j.sqlite", target = d + "/target";
    assert_int_equal(symlink(target.c_str(), path.c_str()), 0);
    {
        SqliteJournal j({path, 90, false});
        assert_int_equal(int(j.health()), int(Health::FAILED));
        assert_non_null(std::strstr(j.error(), "is a symbolic link"));
        struct stat st {};
        assert_int_equal(stat(target.c_str(), &st), -1);
    }
    unlink(path.c_str());
    {
        SqliteJournal j({path, 90, false});
        for (int i = 0; i < 200; ++i)
            assert_true(j.event(T + i, "x", "a record long enough to fill some pages ......"));
    }
    assert_int_equal(truncate(path.c_str(), 4096 + 100), 0); // a page and a bit: SQLite, damaged
    SqliteJournal j({path, 90, false});
    assert_int_equal(int(j.health()), int(Health::FAILED));
    assert_int_equal(aside(path, "damaged").size(), 1);
    assert_non_null(std::strstr(j.error(), "writing a fresh journal"));
    assert_true(j.event(T, "start", "fresh"));
    struct stat st {};
    assert_int_equal(stat(path.c_str(), &st), 0);
    assert_int_equal(st.st_mode & 0777, 0600);
    assert_int_equal(std::system(("rm -rf " + d).c_str()), 0);
}

// Every record not written while the disk is full is counted, and the event of the journal
// writable again says how many: the failing write and the 31 after it, 32.
void test_journal_lost_counted_exactly(void**)
{
    const std::string d = tmp_dir(), path = d + "/j.sqlite";
    SqliteJournal j({path, 90, false});
    assert_true(j.event(T, "start", "x"));
    signal(SIGXFSZ, SIG_IGN);
    rlimit old{};
    getrlimit(RLIMIT_FSIZE, &old);
    rlimit small = old;
    small.rlim_cur = 8192;
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &small), 0);
    const std::string big(2000, 'x');
    int written = 0;
    while (j.event(T + written, "fill", big.c_str())) assert_true(++written < 200);
    for (int i = 0; i < 31; ++i) assert_false(j.event(T + S + i, "lost", "while full"));
    setrlimit(RLIMIT_FSIZE, &old);
    assert_int_equal(j.lost(), 32);
    j.maintain(T + 10 * S);
    assert_int_equal(int(j.health()), int(Health::OK));
    assert_int_equal(j.lost(), 0);
    Reader r(path);
    const std::vector<EventRow> ev = r.events(Filter{});
    assert_int_equal(ev.size(), size_t(2 + written));
    assert_string_equal(ev.back().text.c_str(), "writable again: 32 records were not written meanwhile");
    assert_int_equal(std::system(("rm -rf " + d).c_str()), 0);
}

TransitionRow row(int64_t t, int32_t code, int32_t inst, int8_t state, bool active, int8_t sev = 2)
{
    TransitionRow r;
    r.utime_us = t;
    r.code = code;
    r.instance = inst;
    r.name = "A" + std::to_string(code);
    r.state = state;
    r.active = active;
    r.severity = sev;
    return r;
}

// The figures on an hour of made-up changes, counted by hand: alarm 1 raised 12 times 5 s
// apart in the first 10 minutes (a flood, chattering), alarm 2 once at 30 min (critical), alarm
// 3 active from 26 h before the hour to its end (stale, never raised within it).
void test_journal_report_figures(void**)
{
    const int64_t m = 60 * S, h = 60 * m;
    std::vector<TransitionRow> rows;
    rows.push_back(row(T - 26 * h, 3, -1, 1, true));
    for (int i = 0; i < 12; ++i) {
        rows.push_back(row(T + i * 5 * S, 1, -1, 1, true));
        rows.push_back(row(T + i * 5 * S + 2 * S, 1, -1, 3, false));
    }
    rows.push_back(row(T + 30 * m, 2, 4, 1, true, 3));
    rows.push_back(row(T + 31 * m, 2, 4, 2, true, 3)); // an ack: no new annunciation
    const Figures f = report(rows, T, T + h);
    assert_int_equal(f.activations, 13);
    assert_int_equal(f.bins_10min.size(), 6);
    assert_int_equal(f.bins_10min[0], 12);
    assert_int_equal(f.bins_10min[3], 1);
    assert_true(f.per_10min == 13.0 / 6 && f.per_hour == 13.0);
    assert_int_equal(f.peak_10min, 12);
    assert_true(f.flood_share == 1.0 / 6);
    assert_int_equal(f.chattering.size(), 1);
    assert_true(f.chattering[0].id.code == 1 && f.chattering[0].n == 12); // all 12 within 55 s
    assert_int_equal(f.stale.size(), 1);
    assert_true(f.stale[0].id.code == 3 && f.stale[0].n == 27 * h); // since 26 h before the period
    assert_int_equal(f.bad_actors.size(), 2);
    assert_true(f.bad_actors[0].id.code == 1 && f.bad_actors[0].n == 12 && f.bad_actors[0].share == 12.0 / 13);
    assert_true(f.by_severity[2] == 12 && f.by_severity[3] == 1);
    // 3 raises 30 s apart: 2 within any 60 s (not chattering); 25 s apart: 3 (chattering)
    std::vector<TransitionRow> slow, fast;
    for (int i = 0; i < 3; ++i) {
        slow.push_back(row(T + i * 30 * S, 5, 1, 1, true));
        fast.push_back(row(T + i * 25 * S, 5, 1, 1, true));
    }
    assert_true(report(slow, T, T + h).chattering.empty());
    assert_int_equal(report(fast, T, T + h).chattering.size(), 1);
}

} // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_journal_write_read_restore), cmocka_unit_test(test_journal_fails_and_recovers),
        cmocka_unit_test(test_journal_full_disk),          cmocka_unit_test(test_journal_retention),
        cmocka_unit_test(test_journal_report_figures),     cmocka_unit_test(test_journal_damage_noticed),
        cmocka_unit_test(test_journal_start_checks),       cmocka_unit_test(test_journal_lost_counted_exactly),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
