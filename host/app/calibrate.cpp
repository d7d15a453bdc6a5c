// dexmon calibrate: the actuators' viscous coefficient c_v and seal friction f_c per joint (and
// the torque constant's scale where the data allow) from a recorded tank run, by least squares.
//
// The log (candump -l, plain or .gz) runs through dexmond's own core (replay, as fast as it
// goes); every JOINT_MOTOR sample its estimator would use (daemon/health.hpp: the joint valid,
// |qd| and |qdd| in range) becomes a row of doc/MODEL.md §9's balance at the motor shaft:
//   K_t,cfg i = (1/s) L/(I eta) + (c_v/s) mu_table I qd + (f_c/s) sign(qd)/(I eta)
// fitted per joint over every plateau at once (mu_table changes with the pressure; c_v does
// not). s, the true torque constant over the configured one, is kept when its relative
// standard error is <= 1 % (the load L varies enough); otherwise s = 1 and the fit has two
// unknowns. Writes DIR/calibration.yaml (the config's `calibration:` key reads it),
// DIR/calibration.csv (every row, measured and fitted) and DIR/calibration.png.
#include <sys/stat.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "dexmon/can/candump_log.hpp"
#include "dexmon/config/config.hpp"
#include "dexmon/config/install_paths.hpp"
#include "dexmon/daemon/core.hpp"
#include "dexmon/daemon/evaluator_model.hpp"
#include "dexmon/model/arm_model.hpp"
#include "python_tool.hpp"

namespace dexmon {
namespace {

const char kUsage[] = "usage: dexmon calibrate LOG [--config YAML] [--out DIR] [--python EXE] [--no-plot]\n"
                      "  LOG        a recorded tank run, candump -l (plain or .gz)\n"
                      "  --config   the configuration it is fitted against (default: " DEXMON_CONFIG_DEFAULT_HELP ")\n"
                      "  --out      where calibration.yaml, .csv and .png go (default dexmon_calibration)\n"
                      "  --python   python with matplotlib for the PNG (default $DEXMON_PYTHON, the build venv)\n"
                      "  --no-plot  no PNG\n"
                      "Exit 0; 1 when no joint has the samples to fit; 2 on bad arguments or input.\n";

struct Args {
    std::string log, config = install::default_config(), out = "dexmon_calibration", python;
    bool plot = true;
};

struct Row {
    double t_s, p_mpa, y, x[3]; // y = K_t,cfg i; x = L/(I eta), mu_table I qd, sign/(I eta)
};

// Collects the samples the core's estimator uses, as rows of the balance.
struct Rows final : daemon::MotorSampleSink {
    const Config& cfg;
    std::vector<Row> joint[kJoints];
    explicit Rows(const Config& c) : cfg(c) {}
    void motor_sample(int j, const estimate::Sample& s, int64_t t_us) noexcept override
    {
        const double I = cfg.actuators.ratio[size_t(j)], ieta = I * cfg.actuators.efficiency[size_t(j)];
        joint[j].push_back({double(t_us) * 1e-6,
                            s.pressure_pa * 1e-6,
                            cfg.actuators.torque_constant_nm_a[size_t(j)] * s.current_a,
                            {s.load_nm / ieta, s.mu_table_pa_s * I * s.qd_rad_s, (s.qd_rad_s > 0 ? 1 : -1) / ieta}});
    }
};

struct NullSink final : publish::Sink {
    void joint_state(const dexmon_joint_state_t&, int64_t) override {}
    void dexterity(const dexmon_dexterity_t&, int64_t) override {}
    void status(const dexmon_monitor_status_t&) override {}
    void alarm(const dexmon_alarm_t&) override {}
    void actuator(const dexmon_actuator_health_t&) override {}
};
struct NullLog final : daemon::LogPort {
    void event(int64_t, const char*) noexcept override {}
};

struct Fit {
    double c_v = 0, c_v_se = 0, f_c = 0, f_c_se = 0, s = 1, s_se = 0, rms = 0;
    bool fitted = false, s_fitted = false;
    size_t n = 0;
};
constexpr size_t kMinRows = 20; // a joint with fewer usable samples keeps its configured values

// Ordinary least squares y = X b with the coefficients' covariance sigma^2 (X'X)^-1.
void ols(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, Eigen::VectorXd& b, Eigen::MatrixXd& cov, double& rms)
{
    const Eigen::MatrixXd A = X.transpose() * X;
    b = A.ldlt().solve(X.transpose() * y);
    const Eigen::VectorXd r = y - X * b;
    rms = std::sqrt(r.squaredNorm() / double(X.rows()));
    const double sigma2 = r.squaredNorm() / double(X.rows() - X.cols());
    cov = sigma2 * A.inverse();
}

Fit fit_joint(const std::vector<Row>& rows, const Config& cfg, int j)
{
    Fit f;
    f.n = rows.size();
    f.c_v = cfg.actuators.c_v_m3[size_t(j)];
    f.f_c = cfg.friction.coulomb_nm[size_t(j)];
    if (f.n < kMinRows) return f;
    f.fitted = true;
    const long n = long(rows.size());
    Eigen::MatrixXd X(n, 3);
    Eigen::VectorXd y(n), b;
    Eigen::MatrixXd cov;
    for (long i = 0; i < n; ++i) {
        y[i] = rows[size_t(i)].y;
        for (int k = 0; k < 3; ++k) X(i, k) = rows[size_t(i)].x[k];
    }
    ols(X, y, b, cov, f.rms);
    // s = 1/b0, c_v = b1/b0, f_c = b2/b0; standard errors by the delta method
    const double s = 1 / b[0], s_se = std::sqrt(cov(0, 0)) / (b[0] * b[0]);
    if (s_se <= 0.01 * s) {
        f.s = s, f.s_se = s_se, f.s_fitted = true;
        Eigen::Vector3d g1(-b[1] / (b[0] * b[0]), 1 / b[0], 0), g2(-b[2] / (b[0] * b[0]), 0, 1 / b[0]);
        f.c_v = b[1] / b[0], f.c_v_se = std::sqrt(g1.dot(cov * g1));
        f.f_c = b[2] / b[0], f.f_c_se = std::sqrt(g2.dot(cov * g2));
        return f;
    }
    Eigen::VectorXd y2 = y - X.col(0); // s = 1: K_t i - L/(I eta) = c_v (mu I qd) + f_c sign/(I eta)
    ols(X.rightCols(2), y2, b, cov, f.rms);
    f.c_v = b[0], f.c_v_se = std::sqrt(cov(0, 0));
    f.f_c = b[1], f.f_c_se = std::sqrt(cov(1, 1));
    return f;
}

Args parse(int argc, char** argv)
{
    Args a;
    for (int i = 1; i < argc; ++i) {
        const std::string k = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) throw ConfigError("dexmon calibrate: " + k + " needs a value");
            return argv[++i];
        };
        if (k == "--help" || k == "-h") {
            std::fputs(kUsage, stdout);
            std::exit(0);
        } else if (k == "--config") {
            a.config = value();
        } else if (k == "--out") {
            a.out = value();
        } else if (k == "--python") {
            a.python = value();
        } else if (k == "--no-plot") {
            a.plot = false;
        } else if (!k.empty() && k[0] != '-' && a.log.empty()) {
            a.log = k;
        } else {
            throw ConfigError("dexmon calibrate: unexpected argument '" + k + "' (see --help)");
        }
    }
    if (a.log.empty()) throw ConfigError("dexmon calibrate: no LOG given (see --help)");
    return a;
}

// The log through the core, as dexmond replays it with --fast.
void collect(const Args& a, const Config& cfg, const ArmModel& model, Rows& rows)
{
    can::ReplayOptions opt;
    opt.fast = true;
    auto src = can::open_candump_log(a.log, opt);
    daemon::EvaluatorModel eval(model, cfg);
    NullSink sink;
    NullLog log;
    daemon::Core core(cfg, eval, sink, log, src->name());
    core.observe_motor_samples(&rows);
    static can::Frame frames[can::kMaxBatch];
    while (!src->stats().at_end) {
        const size_t n = src->next_batch(frames, can::kMaxBatch, 100);
        core.set_source_stats(src->stats());
        for (size_t i = 0; i < n; ++i) core.on_frame(frames[i]);
    }
}

void print_fit(const Config& cfg, const Fit* fits, const Rows& rows)
{
    std::printf("joint  samples  c_v_m3 (+- se)          f_c_nm (+- se)        K_t scale (+- se)   rms_nm\n");
    for (int j = 0; j < kJoints; ++j) {
        const Fit& f = fits[j];
        if (!f.fitted) {
            std::printf("%5d  %7zu  not fitted: too few samples while moving (kept: c_v %.5f, f_c %.3f)\n", j + 1, f.n,
                        f.c_v, f.f_c);
            continue;
        }
        char s[48] = "1 (fixed: not identifiable)";
        if (f.s_fitted) std::snprintf(s, sizeof s, "%.4f +- %.4f", f.s, f.s_se);
        std::printf("%5d  %7zu  %.5f +- %.5f (%.2f)  %7.3f +- %.3f (%.2f)  %-27s %.4f\n", j + 1, f.n, f.c_v, f.c_v_se,
                    cfg.actuators.c_v_m3[size_t(j)], f.f_c, f.f_c_se, cfg.friction.coulomb_nm[size_t(j)], s, f.rms);
    }
    std::printf("(in parentheses: the configuration's values)\nresidual RMS per pressure plateau (N m, motor side):\n");
    std::map<long, std::pair<double, size_t>> plateau[kJoints];
    for (int j = 0; j < kJoints; ++j) {
        const Fit& f = fits[j];
        for (const Row& r : rows.joint[j]) {
            const double e = r.y - (r.x[0] + f.c_v * r.x[1] + f.f_c * r.x[2]) / f.s;
            auto& acc = plateau[j][std::lround(r.p_mpa / 5) * 5];
            acc.first += e * e;
            ++acc.second;
        }
    }
    for (const auto& kv : plateau[1]) {
        std::printf("  %4ld MPa:", kv.first);
        for (int j = 0; j < kJoints; ++j) {
            const auto it = plateau[j].find(kv.first);
            if (it == plateau[j].end() || !it->second.second)
                std::printf("       -");
            else
                std::printf("  %.4f", std::sqrt(it->second.first / double(it->second.second)));
        }
        std::printf("\n");
    }
}

void write_files(const Args& a, const Fit* fits, const Rows& rows, const Config& cfg)
{
    ::mkdir(a.out.c_str(), 0777);
    std::ofstream y(a.out + "/calibration.yaml");
    y << "# dexmon calibrate " << a.log << " against " << a.config << "\n"
      << "# the configuration reads it with `calibration: calibration.yaml` (relative to the YAML)\n";
    for (int j = 0; j < kJoints; ++j)
        if (!fits[j].fitted)
            y << "# joint " << j + 1 << ": not fitted (" << fits[j].n << " samples), configured values\n";
    auto list = [&](const char* key, auto value) {
        y << key << ": [";
        for (int j = 0; j < kJoints; ++j) y << (j ? ", " : "") << value(j);
        y << "]\n";
    };
    y.precision(6);
    list("c_v_m3", [&](int j) { return fits[j].c_v; });
    list("coulomb_nm", [&](int j) { return fits[j].f_c; });
    list("torque_constant_nm_a", [&](int j) { return fits[j].s * cfg.actuators.torque_constant_nm_a[size_t(j)]; });
    std::ofstream c(a.out + "/calibration.csv");
    c << "joint,t_s,pressure_mpa,measured_nm,fitted_nm\n";
    c.precision(9);
    for (int j = 0; j < kJoints; ++j)
        for (const Row& r : rows.joint[j]) {
            const Fit& f = fits[j];
            c << j + 1 << ',' << r.t_s << ',' << r.p_mpa << ',' << r.y << ','
              << (r.x[0] + f.c_v * r.x[1] + f.f_c * r.x[2]) / f.s << '\n';
        }
}

} // namespace
} // namespace dexmon

int cmd_calibrate(int argc, char** argv)
{
    using namespace dexmon;
    try {
        const Args a = parse(argc, argv);
        const Config cfg = load_config(a.config);
        const ArmModel model = load_arm_model(cfg.urdf_path, cfg);
        Rows rows(cfg);
        collect(a, cfg, model, rows);
        Fit fits[kJoints];
        int fitted = 0;
        for (int j = 0; j < kJoints; ++j) fitted += (fits[j] = fit_joint(rows.joint[j], cfg, j)).fitted;
        if (!fitted) {
            std::fprintf(stderr, "dexmon calibrate: %s: no joint moved enough to fit\n", a.log.c_str());
            return 1;
        }
        print_fit(cfg, fits, rows);
        write_files(a, fits, rows, cfg);
        std::printf("wrote %s/calibration.yaml, calibration.csv\n", a.out.c_str());
        if (a.plot) return run_python_tool("dexmon calibrate", "plot_calibrate.py", a.python, {a.out});
        return 0;
    } catch (const ConfigError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "dexmon calibrate: %s\n", e.what());
        return 2;
    }
}
