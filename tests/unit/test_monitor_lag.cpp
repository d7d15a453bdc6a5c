/* dexmond behind the bus, through daemon::Core on a fake model and a simulated bus, one turn
 * a SYNC period with a made-up source lag (a closed loop: the turn's lag is set, then its
 * frames go in): STATUS lag_us and lag_max_us are the turns' lags, the sets shed and the
 * sets published are those an independent model of the rule gives (lagging from a lag above
 * live.lag_bound_s until a lag of 0; meanwhile one set per 0.1 s kept), MONITOR_LAGGING goes
 * active and back at the ticks and delay that rule implies; alarms judged from frames name
 * the kernel's drops of the last seconds in their text, the others do not. */
#include <functional>
#include <string>
#include <vector>

#include "daemon_bus.hpp"
#include "dexmon/daemon/core.hpp"

// CMocka last: its fail() macro would clash with the C++ headers.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cstdint>
extern "C" {
#include <cmocka.h>
}

using namespace dexmon;
using namespace dexmon::test;

namespace {

constexpr int64_t kTick = daemon::Timeline::kTickUs, kPeriod = 2000;
constexpr int64_t kBoundUs = 500000, kKeepUs = 100000, kOffDelayUs = 1000000;
constexpr int32_t LAGGING = DEXMON_ALARM_T_CODE_MONITOR_LAGGING, STALE = DEXMON_ALARM_T_CODE_SENSOR_STALE;

struct FakeModel : daemon::ModelPort {
    EvalResult r;
    int64_t calls = 0;
    FakeModel()
    {
        r.M.setZero();
        r.i_mean_m = 0.5;
        r.tau_mod_nm.setConstant(10.0);
        r.tau_mod_dry_nm.setConstant(10.0);
        r.manipulability_m3 = 0.05;
        r.condition_number = 5;
    }
    void evaluate(const EvalInput&, EvalResult& out) noexcept override
    {
        ++calls;
        out = r;
    }
    void evaluate_viscosity(const EvalInput&, EvalResult&) noexcept override {}
};

Config config()
{
    Config c;
    c.live.lag_bound_s = double(kBoundUs) * 1e-6;
    const double n = std::nan("");
    using S = alarm::Severity;
    c.alarms = {
        {"MONITOR_LAGGING", {true, S::WARNING, 0.0, double(kOffDelayUs) * 1e-6, {n, n, n}}},
        {"SENSOR_STALE", {true, S::WARNING, 0.0, 0.5, {n, n, n}}},
        {"DEXTERITY_LOW", {true, S::WARNING, 0.2, 1.0, {0.30, 0.15, 0.02}}},
    };
    return c;
}

struct Env {
    FakeModel model;
    Recorder rec;
    NoLog log;
    Arm arm;
    daemon::Core core;
    Env() : core(config(), model, rec, log, "test") {}
    int64_t now() const { return T0 + kPeriod * arm.k; }
    // One turn: the source's stats (its lag, its drops), then the period's frames.
    void turn(int64_t lag_us, int64_t drops = 0)
    {
        can::SourceStats s;
        s.lag_us = lag_us;
        s.kernel_drops = drops;
        core.set_source_stats(s);
        for (const Frame& f : arm.period()) core.on_frame(f);
    }
};

int64_t tick_at_or_after(int64_t t) { return T0 + (t - T0 + kTick - 1) / kTick * kTick; }

// The rule written out: per turn k (its set's sample instant T0 + 2 ms k), lagging, and the
// sets kept.
struct Expect {
    std::vector<bool> lagging;
    std::vector<int64_t> kept_us;
    int64_t shed = 0;
};
Expect expect(const std::function<int64_t(int64_t)>& lag, int64_t turns)
{
    Expect e;
    bool lagging = false;
    int64_t last_kept = T0 - 1000000000;
    for (int64_t k = 0; k < turns; ++k) {
        const int64_t l = lag(k), t = T0 + kPeriod * k;
        lagging = l > kBoundUs || (lagging && l != 0);
        e.lagging.push_back(lagging);
        if (lagging && t - last_kept < kKeepUs) {
            ++e.shed;
        } else {
            last_kept = t;
            e.kept_us.push_back(t);
        }
    }
    return e;
}

struct Case {
    const char* name;
    std::function<int64_t(int64_t k)> lag; // the source's lag at turn k, us
};

void test_monitor_lag_shed_and_alarm(void**)
{
    constexpr int64_t kTurns = 4000; // 8 s of data
    const Case cases[] = {
        {"never behind", [](int64_t) { return int64_t(0); }},
        {"0.3 s behind for 2 s: within the bound",
         [](int64_t k) { return k >= 500 && k < 1500 ? int64_t(300000) : int64_t(0); }},
        {"falling behind 1 ms a turn, drained at 4 s",
         [](int64_t k) { return k >= 500 && k < 2000 ? (k - 500) * 1000 : int64_t(0); }},
        {"0.6 s, then 0.1 s (still behind), drained at 3 s",
         [](int64_t k) {
             return k < 500 ? 0 : k < 1000 ? int64_t(600000) : k < 1500 ? int64_t(100000) : int64_t(0);
         }},
        {"behind past the bound twice",
         [](int64_t k) { return (k >= 400 && k < 600) || (k >= 2000 && k < 2100) ? int64_t(700000) : int64_t(0); }},
    };
    for (const Case& c : cases) {
        Env e;
        for (int64_t k = 0; k < kTurns; ++k) e.turn(c.lag(k));
        const Expect x = expect(c.lag, kTurns);
        // STATUS: the lag of the turn it went out in, the largest since the previous one
        int64_t prev = 0;
        for (const StatusRec& s : e.rec.statuses) {
            const int64_t k = (s.utime - T0) / kPeriod;
            int64_t mx = 0;
            for (int64_t i = prev; i <= k && i < kTurns; ++i) mx = std::max(mx, c.lag(i));
            if (s.lag_us != c.lag(k) || s.lag_max_us != mx)
                fail_msg("%s: STATUS at turn %lld: lag %lld max %lld us, want %lld, %lld", c.name, (long long)k,
                         (long long)s.lag_us, (long long)s.lag_max_us, (long long)c.lag(k), (long long)mx);
            prev = k;
        }
        e.core.publish_status(e.now());
        const StatusRec& last = e.rec.statuses.back();
        if (last.sets_shed != x.shed || e.core.sets_shed() != x.shed)
            fail_msg("%s: %lld sets shed, want %lld", c.name, (long long)last.sets_shed, (long long)x.shed);
        if (last.sets != kTurns || e.model.calls != kTurns - x.shed)
            fail_msg("%s: %lld sets, %lld evaluated, want %lld, %lld", c.name, (long long)last.sets,
                     (long long)e.model.calls, (long long)kTurns, (long long)(kTurns - x.shed));
        std::vector<int64_t> published;
        for (const JsRec& j : e.rec.js) published.push_back(j.utime);
        if (published != x.kept_us)
            fail_msg("%s: %zu JOINT_STATEs, want the %zu kept sets'", c.name, published.size(), x.kept_us.size());
        // MONITOR_LAGGING: active at the first tick of each lagging run, back off-delay after
        // the first tick of the turn that ended it
        std::vector<int64_t> want_on, want_off;
        for (int64_t k = 0; k < kTurns; ++k) {
            const bool was = k > 0 && x.lagging[size_t(k - 1)];
            if (x.lagging[size_t(k)] && !was) want_on.push_back(tick_at_or_after(T0 + kPeriod * k));
            if (!x.lagging[size_t(k)] && was) want_off.push_back(tick_at_or_after(T0 + kPeriod * k) + kOffDelayUs);
        }
        std::vector<int64_t> on, off;
        for (const AlarmRec& a : changes(e.rec, LAGGING, -1)) (a.active ? on : off).push_back(a.utime);
        if (on != want_on || off != want_off)
            fail_msg(
                "%s: MONITOR_LAGGING raised %zu, cleared %zu times (first %lld / %lld), want %zu, %zu (%lld / %lld)",
                c.name, on.size(), off.size(), on.empty() ? -1LL : (long long)(on[0] - T0),
                off.empty() ? -1LL : (long long)(off[0] - T0), want_on.size(), want_off.size(),
                want_on.empty() ? -1LL : (long long)(want_on[0] - T0),
                want_off.empty() ? -1LL : (long long)(want_off[0] - T0));
    }
}

// A joint silent for 0.5 s; the kernel dropped `drops` frames from the socket 3 s before (and
// `early` 20 s before, outside the 10 s the text counts): SENSOR_STALE's text names the
// recent ones; DEXTERITY_LOW (judged from the model, not from frames that must arrive) never.
struct DropCase {
    const char* name;
    int64_t early, drops;
    const char* suffix; // after "SENSOR_STALE #3: active"
};

void test_monitor_lag_drops_in_cause(void**)
{
    const DropCase cases[] = {
        {"no drops", 0, 0, ""},
        {"100 drops 3 s before", 0, 100,
         "; 100 frames dropped by the kernel from dexmond's socket in the last 10 s: the lost frames may be "
         "dexmond's, not the bus's"},
        {"40 drops 20 s before, none since", 40, 0, ""},
    };
    for (const DropCase& c : cases) {
        Env e;
        int64_t drops = 0;
        for (int64_t k = 0; k < 15000; ++k) { // 30 s: the early drops at 10 s, the recent at 27 s
            if (k == 5000) drops += c.early;
            if (k == 13500) drops += c.drops;
            if (k == 14000) e.model.r.i_mean_m = 0.25; // DEXTERITY_LOW from 28 s on
            if (k == 15000 - 250) e.arm.silent_joint = 3;
            e.turn(0, drops);
        }
        std::vector<AlarmRec> ch = changes(e.rec, STALE, 3);
        const std::string want = std::string("SENSOR_STALE #3: active") + c.suffix;
        if (ch.empty() || ch[0].text != want)
            fail_msg("%s: SENSOR_STALE text '%s', want '%s'", c.name, ch.empty() ? "(none)" : ch[0].text.c_str(),
                     want.c_str());
        std::vector<AlarmRec> dex = changes(e.rec, DEXMON_ALARM_T_CODE_DEXTERITY_LOW, 1);
        if (dex.empty() || dex[0].text.find("kernel") != std::string::npos)
            fail_msg("%s: DEXTERITY_LOW text '%s' (want one, without the kernel's drops)", c.name,
                     dex.empty() ? "(none)" : dex[0].text.c_str());
    }
}

} // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_monitor_lag_shed_and_alarm),
        cmocka_unit_test(test_monitor_lag_drops_in_cause),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
