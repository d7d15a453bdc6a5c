// `make bench`: median time of one dexmon evaluation and of each stage, heap allocations per
// evaluation, and Pinocchio's crba + jacobian + rnea on the same URDF in the same run (the ratio);
// what the viscous-drag estimator and the re-evaluation from the measured oil add to a set;
// the forecast's calls (gradient, crossing search, suggestions) in evaluate() calls.
//
// Usage: dexmon_bench [--config YAML] [--batches N] [--calls N] [--out FILE.md] [--readme README.md]
//                     [--instr-run | --instr-from CALLGRIND_OUT]
// Batches of --calls calls each, interleaved across measurements; the per-call median over batches.
// Under `valgrind --tool=callgrind --callgrind-out-file=F`, --instr-run dumps one profile per
// measurement (F.1, F.2, ...); a native run given --instr-from F adds instructions per call.
#include <sched.h>
#include <valgrind/callgrind.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "alloc_count.hpp"
#include "dexmon/config/config.hpp"
#include "dexmon/config/install_paths.hpp"
#include "dexmon/daemon/health.hpp"
#include "dexmon/daemon/validity.hpp"
#include "dexmon/dexterity/evaluator.hpp"
#include "dexmon/forecast/crossing.hpp"
#include "dexmon/forecast/guidance.hpp"
#include "dexmon/model/arm_model.hpp"
#include "dxm_frames.h"
#include "pin_ref.hpp"

namespace {

using namespace dexmon;
using dexmon_bench::PinRef;

constexpr int kPool = 64;  // distinct inputs cycled through by every measurement
constexpr int kStates = 8; // prepared workspaces for the stage-alone timings

struct Options {
    std::string config = dexmon::install::default_config(), out, readme, instr_from;
    int batches = 1001, calls = 200;
    bool instr_run = false;
};

struct Measure {
    std::string name;
    std::function<double(int)> call; // runs one call on input i, returns something to keep
    std::vector<double> ns;          // per-call time of each batch
    double allocs_per_call = 0;
    double instr_per_call = -1; // from callgrind (--instr-from), -1 if not measured
    bool ref = false, key = false;
    int div = 1; // a call costs about div evaluations: every loop runs 1/div as many (at least 1)
    int n(int calls) const { return std::max(1, calls / div); }
};

volatile double g_sink;

// What the viscous-drag estimator adds to a sample set: ActuatorHealth::on_set as
// Core::process_set calls it, on sets one SYNC period apart of which every
// DXM_MOTOR_EVERY_N_SYNC-th brings a JOINT_MOTOR round of all six joints (sampled at the
// previous set, as the nodes send it). The states are the pool's, slowed so that every sample
// passes the estimator's speed and acceleration gates (the costly path), with the currents of
// the configured oil and seal friction in JOINT_MOTOR's 1-mA steps.
class EstimatorBench {
public:
    EstimatorBench(const Config& cfg, Evaluator& ev, const std::vector<EvalInput>& pool)
        : period_us_(std::llround(cfg.bus.sync_period_s * 1e6)), st_(pool.size())
    {
        health_.configure(cfg);
        const estimate::Params p = estimate::params_of(cfg);
        for (size_t k = 0; k < pool.size(); ++k) {
            State& x = st_[k];
            x.in = pool[k];
            for (int j = 0; j < kJoints; ++j) {
                x.in.qd_rad_s[j] = (x.in.qd_rad_s[j] < 0 ? -0.05 : 0.05) + x.in.qd_rad_s[j];
                x.in.qdd_rad_s2[j] *= 0.4;
            }
            ev.evaluate(x.in, x.r);
            const Vec6 load = joint_load_nm(x.r, x.in.qdd_rad_s2);
            for (int j = 0; j < kJoints; ++j) {
                const double I = p.ratio[j], ieta = I * p.efficiency[j], qd = x.in.qd_rad_s[j];
                const double y = p.c_v_m3[j] * x.r.mu_table_pa_s * I * qd + (qd > 0 ? 1 : -1) * p.coulomb_nm[j] / ieta;
                x.current_a[size_t(j)] = std::round((y + load[j] / ieta) / p.k_t_nm_a[j] * 1e3) * 1e-3; // 1 mA
            }
        }
        v_.joint_valid.fill(true);
        set_.pressure_seen = true;
        set_.pressure_stale = false;
        for (state::JointSample& q : set_.joints) q.present = q.seen = true;
    }

    double set() noexcept
    {
        ++n_;
        const State& x = st_[size_t(n_) % st_.size()];
        set_.t_us = n_ * period_us_;
        set_.pressure_pa = x.in.pressure_pa;
        if (n_ % DXM_MOTOR_EVERY_N_SYNC == 1)
            for (int j = 0; j < kJoints; ++j) {
                state::JointSample& q = set_.joints[size_t(j)];
                q.motor_seen = true;
                q.motor_rx_us = set_.t_us - period_us_ / 2;
                q.motor_current_a = st_[size_t(n_ - 1) % st_.size()].current_a[size_t(j)];
            }
        health_.on_set(set_, v_, x.in, x.r);
        return health_.estimate().k;
    }
    const estimate::Estimate& estimate() const noexcept { return health_.estimate(); }

private:
    struct State {
        EvalInput in;
        EvalResult r;
        std::array<double, kJoints> current_a{};
    };
    int64_t period_us_, n_ = 0;
    std::vector<State, Eigen::aligned_allocator<State>> st_;
    daemon::ActuatorHealth health_;
    daemon::Validity v_;
    state::SampleSet set_;
};

double median_of(std::vector<double> v, double q = 0.5)
{
    std::sort(v.begin(), v.end());
    return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

std::string cpu_name()
{
    std::ifstream f("/proc/cpuinfo");
    for (std::string line; std::getline(f, line);)
        if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
    return "unknown CPU";
}

std::string affinity()
{
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof set, &set) != 0) return "unknown";
    std::string cpus;
    for (int c = 0; c < CPU_SETSIZE; ++c)
        if (CPU_ISSET(c, &set)) cpus += (cpus.empty() ? "" : ",") + std::to_string(c);
    return CPU_COUNT(&set) == static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)) ? "not pinned (CPUs " + cpus + ")"
                                                                              : "pinned to CPU " + cpus;
}

std::string loadavg()
{
    std::ifstream f("/proc/loadavg");
    std::string a;
    f >> a;
    return a;
}

Options parse(int argc, char** argv)
{
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto val = [&]() -> std::string {
            if (i + 1 >= argc) throw ConfigError("dexmon_bench: " + a + ": needs a value");
            return argv[++i];
        };
        if (a == "--config")
            o.config = val();
        else if (a == "--batches")
            o.batches = std::max(3, std::stoi(val()));
        else if (a == "--calls")
            o.calls = std::max(1, std::stoi(val()));
        else if (a == "--out")
            o.out = val();
        else if (a == "--readme")
            o.readme = val();
        else if (a == "--instr-run")
            o.instr_run = true;
        else if (a == "--instr-from")
            o.instr_from = val();
        else
            throw ConfigError("dexmon_bench: unknown option '" + a + "'");
    }
    return o;
}

// Callgrind dumps F.1, F.2, ...: "desc: Trigger: Client Request: m<k> <calls>" and "totals: N".
void read_instr(const std::string& base, std::vector<Measure>& ms)
{
    for (int n = 1;; ++n) {
        std::ifstream f(base + "." + std::to_string(n));
        if (!f) {
            if (n == 1) throw ConfigError(base + ".1: no callgrind dump (run with --instr-run under callgrind)");
            return;
        }
        long k = -1, calls = 0;
        double total = -1;
        const std::string trig = "desc: Trigger: Client Request: m";
        for (std::string line; std::getline(f, line);) {
            if (line.rfind(trig, 0) == 0) std::sscanf(line.c_str() + trig.size(), "%ld %ld", &k, &calls);
            if (line.rfind("totals:", 0) == 0 || (total < 0 && line.rfind("summary:", 0) == 0))
                total = std::strtod(line.c_str() + line.find(':') + 1, nullptr);
        }
        if (k >= 0 && k < static_cast<long>(ms.size()) && calls > 0 && total >= 0)
            ms[static_cast<size_t>(k)].instr_per_call = total / static_cast<double>(calls);
    }
}

// The forecast's rows in evaluate() calls (row 0), and the share of one core all four take at
// one forecast a second.
void forecast_summary(std::ostringstream& t, const std::vector<Measure>& ms, size_t first, size_t last, bool instr)
{
    const double full = median_of(ms[0].ns);
    double sum_ns = 0;
    t << "Forecast, in evaluate() calls (by time" << (instr ? "; by instructions in brackets" : "") << "):";
    for (size_t k = first; k <= last; ++k) {
        char b[160];
        static const char* const label[] = {"gradient", "crossing search", "suggest_free", "suggest_tool_fixed"};
        std::snprintf(b, sizeof b, "%s %s %.1f", k == first ? "" : ";", label[std::min<size_t>(k - first, 3)],
                      median_of(ms[k].ns) / full);
        t << b;
        if (instr) {
            std::snprintf(b, sizeof b, " (%.1f)", ms[k].instr_per_call / ms[0].instr_per_call);
            t << b;
        }
        sum_ns += median_of(ms[k].ns);
    }
    char b[200];
    std::snprintf(b, sizeof b, ". All four once a second: %.3f %% of one core (goal <= 2 %%: **%s**).\n", sum_ns * 1e-7,
                  sum_ns * 1e-7 <= 2 ? "yes" : "no");
    t << b;
}

// Replace the text between the bench markers of README.md with the table.
void update_readme(const std::string& path, const std::string& table)
{
    std::ifstream in(path);
    if (!in) throw ConfigError(path + ": cannot read");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string s = ss.str();
    const std::string b = "<!-- bench:begin -->\n", e = "<!-- bench:end -->";
    const size_t i = s.find(b), j = s.find(e);
    if (i == std::string::npos || j == std::string::npos || j < i)
        throw ConfigError(path + ": markers '<!-- bench:begin -->' / '<!-- bench:end -->' missing");
    s = s.substr(0, i + b.size()) + table + s.substr(j);
    std::ofstream(path) << s;
}

} // namespace

int main(int argc, char** argv)
{
    try {
        const Options opt = parse(argc, argv);
        const Config cfg = load_config(opt.config);
        const ArmModel model = load_arm_model(cfg.urdf_path, cfg);
        const EvalParams params = make_params(cfg);
        Evaluator ev(model, params);
        PinRef pin(cfg.urdf_path, cfg.tool_link);

        // Inputs within the joint limits, moving, at depth (every stage does real work).
        std::mt19937_64 rng(20220876);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        std::vector<EvalInput> in(kPool);
        for (EvalInput& x : in) {
            for (int j = 0; j < kJoints; ++j) {
                x.q_rad[j] = model.q_min_rad[j] + u(rng) * (model.q_max_rad[j] - model.q_min_rad[j]);
                x.qd_rad_s[j] = (2 * u(rng) - 1) * 0.3;
                x.qdd_rad_s2[j] = (2 * u(rng) - 1) * 1.0;
            }
            x.pressure_pa = u(rng) * 110e6;
        }
        EvalResult r;

        // Same model: dexmon's M, J_v and rnea against the Pinocchio reference on the pool.
        double err_m = 0, err_j = 0, err_t = 0;
        for (const EvalInput& x : in) {
            ev.evaluate(x, r);
            pin.three(x.q_rad, x.qd_rad_s, x.qdd_rad_s2);
            err_m = std::max(err_m, (r.M - pin.M()).norm() / pin.M().norm());
            err_j = std::max(err_j, (r.J_v - pin.J_v()).cwiseAbs().maxCoeff());
            const Vec6 tau = r.M * x.qdd_rad_s2 + r.nqd_nm + r.g_nm;
            err_t = std::max(err_t, (tau - pin.tau_nm()).norm() / pin.tau_nm().norm());
        }

        // Prepared states for timing one stage alone (each stage only reads what earlier ones wrote).
        struct State {
            Workspace ws;
            EvalResult r;
            EvalInput in;
        };
        std::vector<State, Eigen::aligned_allocator<State>> st(kStates);
        auto prepare = [&](State& s) {
            stage_kinematics(model, s.in.q_rad, s.ws, s.r);
            stage_velocities(model, s.in.qd_rad_s, s.in.qdd_rad_s2, s.ws, s.r);
            stage_crba(model, s.ws, s.r);
            stage_rnea_bias(model, s.ws, s.r);
            stage_gravity_buoyancy(model, params, s.ws, s.r);
            stage_morison(model, params, s.ws, s.r);
            stage_oil(params, s.in, s.r);
            stage_bounds(params, s.in.qd_rad_s, s.r);
            stage_ellipsoid(params, s.ws, s.r);
        };
        for (int k = 0; k < kStates; ++k) {
            st[k].in = in[k];
            prepare(st[k]);
        }
        auto S = [&](int i) -> State& { return st[i & (kStates - 1)]; };

        std::vector<Measure> ms;
        auto add = [&](const std::string& name, std::function<double(int)> f, bool key = false, bool ref = false) {
            Measure m;
            m.name = name;
            m.call = std::move(f);
            m.key = key;
            m.ref = ref;
            ms.push_back(std::move(m));
        };
        auto P = [&](int i) -> const EvalInput& { return in[i & (kPool - 1)]; };
        add(
            "**dexmon full evaluation** (`Evaluator::evaluate`)",
            [&](int i) {
                ev.evaluate(P(i), r);
                return r.i_mean_m;
            },
            true);
        add("&nbsp;&nbsp;stage_kinematics (FK, J_v, spatial inertias)", [&](int i) {
            State& s = S(i);
            stage_kinematics(model, s.in.q_rad, s.ws, s.r);
            return s.r.J_v(0, 0);
        });
        add("&nbsp;&nbsp;stage_velocities (spatial v, a; J̇q̇)", [&](int i) {
            State& s = S(i);
            stage_velocities(model, s.in.qd_rad_s, s.in.qdd_rad_s2, s.ws, s.r);
            return s.r.Jdot_qd_m_s2[0];
        });
        add("&nbsp;&nbsp;stage_crba (M and its LLT)", [&](int i) {
            State& s = S(i);
            stage_crba(model, s.ws, s.r);
            return s.r.M(0, 5);
        });
        add("&nbsp;&nbsp;stage_rnea_bias (N q̇)", [&](int i) {
            State& s = S(i);
            stage_rnea_bias(model, s.ws, s.r);
            return s.r.nqd_nm[1];
        });
        add("&nbsp;&nbsp;stage_gravity_buoyancy (g, O)", [&](int i) {
            State& s = S(i);
            stage_gravity_buoyancy(model, params, s.ws, s.r);
            return s.r.g_nm[1];
        });
        add("&nbsp;&nbsp;stage_morison (W_R, W_M: 6 links x 8 Gauss points)", [&](int i) {
            State& s = S(i);
            stage_morison(model, params, s.ws, s.r);
            return s.r.W_nm[1];
        });
        add("&nbsp;&nbsp;stage_oil (ν(p), μ, depth)", [&](int i) {
            State& s = S(i);
            stage_oil(params, s.in, s.r);
            return s.r.mu_pa_s;
        });
        add("&nbsp;&nbsp;stage_bounds (τ_V, q̇_lim, τ_mod)", [&](int i) {
            State& s = S(i);
            stage_bounds(params, s.in.qd_rad_s, s.r);
            return s.r.tau_mod_nm[0];
        });
        add("&nbsp;&nbsp;stage_ellipsoid (M⁻¹J_vᵀ, 3x3 eigen, v_max, Dis, I_mean, manipulability)", [&](int i) {
            State& s = S(i);
            stage_ellipsoid(params, s.ws, s.r);
            return s.r.i_mean_m;
        });
        const size_t first_stage = 1, last_stage = ms.size() - 1;
        add("dexmon rigid-body part: kinematics + velocities + crba + rnea_bias + gravity", [&](int i) {
            State& s = S(i);
            s.in.q_rad = P(i).q_rad;
            stage_kinematics(model, s.in.q_rad, s.ws, s.r);
            stage_velocities(model, s.in.qd_rad_s, s.in.qdd_rad_s2, s.ws, s.r);
            stage_crba(model, s.ws, s.r);
            stage_rnea_bias(model, s.ws, s.r);
            stage_gravity_buoyancy(model, params, s.ws, s.r);
            return s.r.M(0, 5) + s.r.nqd_nm[1];
        });
        EstimatorBench estimator(cfg, ev, in);
        const size_t estimator_row = ms.size();
        add("viscous-drag estimator per sample set (`ActuatorHealth::on_set`; a JOINT_MOTOR round every " +
                std::to_string(DXM_MOTOR_EVERY_N_SYNC) + " sets: six RLS updates and the pool)",
            [&](int) { return estimator.set(); });
        struct Evaluated { // an evaluator with its workspace after evaluate(in, r)
            Evaluator ev;
            EvalInput in;
            EvalResult r;
        };
        std::vector<Evaluated, Eigen::aligned_allocator<Evaluated>> evd;
        for (int k = 0; k < kStates; ++k) {
            evd.push_back(Evaluated{Evaluator(model, params), in[k], EvalResult{}});
            evd.back().ev.evaluate(evd.back().in, evd.back().r);
            evd.back().in.viscosity_factor = 1.4;
        }
        add("re-evaluation from the measured oil per set (`Evaluator::evaluate_viscosity`: oil, bounds, "
            "ellipsoid; `viscosity_source: measured` once steady)",
            [&](int i) {
                Evaluated& e = evd[size_t(i & (kStates - 1))];
                e.ev.evaluate_viscosity(e.in, e.r);
                return e.r.i_mean_m;
            });
        Evaluator fev(model, params);
        const double thr[2] = {cfg.alarms.at("DEXTERITY_LOW").value[0], cfg.alarms.at("DEXTERITY_LOW").value[1]};
        const forecast::GuidanceParams gp;
        const size_t first_forecast = ms.size();
        add("forecast: gradient of I_mean over q (`i_mean_gradient`: central differences, 12 evaluations)",
            [&](int i) { return forecast::i_mean_gradient(fev, P(i), gp.gradient_step_rad)[1]; });
        ms.back().div = 12;
        add("forecast: crossing search, DEXTERITY_LOW warning + critical from the input's pressure to 110 MPa "
            "(`find_crossings`)",
            [&](int i) { return forecast::find_crossings(fev, P(i), thr, 2, forecast::CrossingParams{}).evaluations; });
        ms.back().div = 30;
        add("forecast: suggestion, free (`suggest_free`: up to 20 ascent steps)",
            [&](int i) { return forecast::suggest_free(fev, P(i), gp).i_mean_m; });
        ms.back().div = 300;
        add("forecast: suggestion, tool fixed (`suggest_tool_fixed`: up to 20 null-space steps)",
            [&](int i) { return forecast::suggest_tool_fixed(fev, P(i), gp).i_mean_m; });
        ms.back().div = 300;
        const size_t last_forecast = ms.size() - 1;
        add("Pinocchio `crba`", [&](int i) {
            pin.crba(P(i).q_rad);
            return pin.checksum();
        });
        add("Pinocchio `computeJointJacobians` + `getFrameJacobian` (tool, LOCAL_WORLD_ALIGNED)", [&](int i) {
            pin.jacobian(P(i).q_rad);
            return pin.checksum();
        });
        add("Pinocchio `rnea`", [&](int i) {
            const EvalInput& x = P(i);
            pin.rnea(x.q_rad, x.qd_rad_s, x.qdd_rad_s2);
            return pin.checksum();
        });
        add(
            "**Pinocchio crba + jacobian + rnea** (the ratio's denominator)",
            [&](int i) {
                const EvalInput& x = P(i);
                pin.three(x.q_rad, x.qd_rad_s, x.qdd_rad_s2);
                return pin.checksum();
            },
            true, true);

        if (opt.instr_run) { // under callgrind: one dump per measurement, nothing else
            if (!RUNNING_ON_VALGRIND) throw ConfigError("dexmon_bench: --instr-run wants valgrind --tool=callgrind");
            for (size_t k = 0; k < ms.size(); ++k) {
                double s = 0;
                for (int i = 0; i < ms[k].n(200); ++i) s += ms[k].call(i);
                CALLGRIND_ZERO_STATS;
                for (int i = 0; i < ms[k].n(opt.calls); ++i) s += ms[k].call(i);
                const std::string tag = "m" + std::to_string(k) + " " + std::to_string(ms[k].n(opt.calls));
                CALLGRIND_DUMP_STATS_AT(tag.c_str());
                g_sink = s;
            }
            return 0;
        }
        if (!opt.instr_from.empty()) read_instr(opt.instr_from, ms);

        // Warm-up, then allocations per call (after warm-up: steady state), then interleaved batches.
        for (Measure& m : ms) {
            double s = 0;
            for (int i = 0; i < m.n(2000); ++i) s += m.call(i);
            const std::uint64_t a0 = dexmon_bench::alloc_count();
            for (int i = 0; i < m.n(10000); ++i) s += m.call(i);
            m.allocs_per_call = static_cast<double>(dexmon_bench::alloc_count() - a0) / m.n(10000);
            g_sink = s;
        }
        for (int b = 0; b < opt.batches; ++b)
            for (Measure& m : ms) {
                double s = 0;
                const auto t0 = std::chrono::steady_clock::now();
                for (int i = 0; i < m.n(opt.calls); ++i) s += m.call(i + b);
                const auto t1 = std::chrono::steady_clock::now();
                g_sink = s;
                m.ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / m.n(opt.calls));
            }

        const Measure& ref = *std::find_if(ms.begin(), ms.end(), [](const Measure& m) { return m.ref; });
        const double ref_ns = median_of(ref.ns);
        double stage_sum = 0;
        for (size_t k = first_stage; k <= last_stage; ++k) stage_sum += median_of(ms[k].ns);
        const bool hook = dexmon_bench::alloc_count_active();
        std::ostringstream t;
        char line[512];
        t << "dexmon bench: " << cpu_name() << ", " << affinity() << ", load average " << loadavg() << " at start; "
          << opt.batches << " interleaved batches x " << opt.calls << " calls, " << kPool
          << " inputs (random q within the limits, q̇, q̈, p in 0-110 MPa); g++ " << __VERSION__ << "\n\n";
        const bool instr = ref.instr_per_call > 0;
        t << "| measurement | median ns/call | p10-p90 ns | x Pinocchio's three calls | heap allocations/call |"
          << (instr ? " instructions/call (callgrind) | x Pinocchio (instructions) |" : "") << "\n"
          << "|---|---:|---:|---:|---:|" << (instr ? "---:|---:|" : "") << "\n";
        for (size_t k = 0; k < ms.size(); ++k) {
            const Measure& m = ms[k];
            const double med = median_of(m.ns);
            std::snprintf(line, sizeof line, "| %s | %s%.0f%s | %.0f-%.0f | %s%.2f%s | %s |", m.name.c_str(),
                          m.key ? "**" : "", med, m.key ? "**" : "", median_of(m.ns, 0.1), median_of(m.ns, 0.9),
                          m.key ? "**" : "", med / ref_ns, m.key ? "**" : "",
                          hook ? std::to_string(static_cast<long>(m.allocs_per_call + 0.5)).c_str()
                               : "n/a (sanitizer)");
            t << line;
            if (instr) {
                std::snprintf(line, sizeof line, " %.0f | %.2f |", m.instr_per_call,
                              m.instr_per_call / ref.instr_per_call);
                t << line;
            }
            t << "\n";
            if (k == last_stage) {
                double isum = 0;
                for (size_t j = first_stage; j <= last_stage; ++j) isum += ms[j].instr_per_call;
                std::snprintf(line, sizeof line, "| &nbsp;&nbsp;sum of the stage medians | %.0f | | %.2f | |",
                              stage_sum, stage_sum / ref_ns);
                t << line;
                if (instr) {
                    std::snprintf(line, sizeof line, " %.0f | %.2f |", isum, isum / ref.instr_per_call);
                    t << line;
                }
                t << "\n";
            }
        }
        const double full = median_of(ms[0].ns);
        std::snprintf(
            line, sizeof line,
            "\nGoal: full evaluation under 2000 ns: **%s** (%.0f ns); no slower than Pinocchio's three calls: "
            "**%s** (%.2fx). Same model: dexmon vs Pinocchio over the %d inputs, M %.1e relative, "
            "J_v %.1e m, M q̈ + N q̇ + g vs rnea %.1e relative.\n",
            full < 2000 ? "yes" : "no", full, full <= ref_ns ? "yes" : "no", full / ref_ns, kPool, err_m, err_j, err_t);
        t << line;
        const Measure& est = ms[estimator_row];
        const double est_ns = median_of(est.ns);
        std::snprintf(line, sizeof line,
                      "Estimator: %.0f ns per sample set, %.1f %% of the full evaluation (goal <= 10 %%: **%s**); "
                      "its pooled viscosity against the table at the end %.6f (currents of the table's oil: 1), %d "
                      "joints identified.\n",
                      est_ns, 100 * est_ns / full, est_ns <= 0.1 * full ? "yes" : "no", estimator.estimate().k,
                      estimator.estimate().joints_identified);
        t << line;
        if (instr) {
            std::snprintf(
                line, sizeof line,
                "By instructions (callgrind, load-independent): full evaluation %.0f, Pinocchio's three calls %.0f "
                "(%.2fx); estimator per set %.0f (%.1f %% of the evaluation).\n",
                ms[0].instr_per_call, ref.instr_per_call, ms[0].instr_per_call / ref.instr_per_call, est.instr_per_call,
                100 * est.instr_per_call / ms[0].instr_per_call);
            t << line;
        }
        forecast_summary(t, ms, first_forecast, last_forecast, instr);
        const std::string table = t.str();
        std::fputs(table.c_str(), stdout);
        if (!opt.out.empty()) {
            std::ofstream f(opt.out);
            if (!(f << table)) throw ConfigError(opt.out + ": cannot write");
            std::printf("\nwritten: %s\n", opt.out.c_str());
        }
        if (!opt.readme.empty()) {
            update_readme(opt.readme, table);
            std::printf("updated: %s\n", opt.readme.c_str());
        }
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
    }
}
