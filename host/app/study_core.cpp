// `dexmon study` core: the grid of evaluations, the viscosity sweep, ellipsoids, Table 2 and
// the ranking (pure: model, config and spec in, StudyResult out; no files, no clock).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "dexmon/util/file_read.hpp"
#include "study.hpp"

namespace dexmon::study {

namespace {

constexpr double kDegToRad = M_PI / 180.0;

ConfigError bad(const std::string& what) { return ConfigError("dexmon study: " + what); }

double parse_number(const std::string& s, const std::string& field)
{
    size_t used = 0;
    double v = 0;
    try {
        v = std::stod(s, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used == 0 || used != s.size() || !std::isfinite(v)) throw bad(field + ": '" + s + "' is not a number");
    return v;
}

Point to_point(const std::string& oil, const Posture& post, double p_mpa, const EvalResult& r)
{
    Point pt;
    pt.oil = oil;
    pt.posture = post.name;
    pt.pressure_mpa = p_mpa;
    pt.depth_m = r.depth_m;
    pt.nu_cst = r.nu_cst;
    pt.mu_pa_s = r.mu_pa_s;
    pt.nu_extrapolated = r.nu_extrapolated;
    pt.i_mean_m = r.i_mean_m;
    pt.dis_m = r.dis_m;
    pt.axes_m_s2 = r.axes_m_s2;
    pt.v_max_m_s = r.v_max_m_s;
    return pt;
}

const OilConfig& oil_config(const Config& cfg, const std::string& name)
{
    const auto it = cfg.oils.find(name);
    if (it == cfg.oils.end()) {
        std::string known;
        for (const auto& kv : cfg.oils) known += (known.empty() ? "" : ", ") + kv.first;
        throw bad("--oils: unknown oil '" + name + "' (" + cfg.source_path + " oils: " + known + ")");
    }
    return it->second;
}

// One evaluator per oil, all else from the config.
Evaluator evaluator_for(const ArmModel& model, const Config& cfg, const OilTable& oil)
{
    EvalParams p = make_params(cfg);
    p.oil = oil;
    return Evaluator(model, p);
}

EvalResult eval_at(Evaluator& ev, const Posture& post, double p_mpa, double temp_c)
{
    EvalInput in;
    in.q_rad = post.q_rad;
    in.pressure_pa = p_mpa * 1e6;
    in.oil_temp_c = temp_c;
    EvalResult r;
    ev.evaluate(in, r);
    return r;
}

} // namespace

Posture parse_posture(const std::string& spec)
{
    if (spec == "q_typ") return {spec, (Vec6() << 0, 30, -30, 0, 45, 0).finished() * kDegToRad};
    if (spec == "q_zero") return {spec, Vec6::Zero()};
    std::vector<std::string> parts;
    std::stringstream ss(spec);
    for (std::string s; std::getline(ss, s, '/');) parts.push_back(s);
    if (parts.size() != kJoints)
        throw bad("--postures: '" + spec + "' is neither q_typ, q_zero nor six degrees a/b/c/d/e/f");
    Posture p{spec, Vec6::Zero()};
    for (int j = 0; j < kJoints; ++j) p.q_rad[j] = parse_number(parts[j], "--postures") * kDegToRad;
    return p;
}

std::vector<double> parse_pressure_range(const std::string& spec)
{
    std::vector<std::string> parts;
    std::stringstream ss(spec);
    for (std::string s; std::getline(ss, s, ':');) parts.push_back(s);
    if (parts.size() != 3) throw bad("--pressure: '" + spec + "' is not from:to:step (MPa)");
    const double from = parse_number(parts[0], "--pressure");
    const double to = parse_number(parts[1], "--pressure");
    const double step = parse_number(parts[2], "--pressure");
    if (from < 0 || to < from || step <= 0) throw bad("--pressure: '" + spec + "' needs 0 <= from <= to and step > 0");
    const long n = static_cast<long>(std::floor((to - from) / step + 1e-9)) + 1;
    if (n > 100000) throw bad("--pressure: '" + spec + "' has more than 100000 points");
    std::vector<double> p;
    for (long k = 0; k < n; ++k) p.push_back(from + static_cast<double>(k) * step);
    return p;
}

std::vector<PaperRow> load_paper_table2(const std::string& csv_path)
{
    // bounded: a regular file of at most 1 MiB (util/file_read.hpp), not a stream read forever
    std::istringstream f(util::read_regular<ConfigError>(csv_path, util::kCsvTable));
    std::vector<PaperRow> rows;
    std::string line;
    for (int n = 1; std::getline(f, line); ++n) {
        if (n == 1 || line.empty()) continue; // header depth_m,compensating_oil,dynamic_dexterity_measure_m
        std::vector<std::string> c;
        std::stringstream ss(line);
        for (std::string s; std::getline(ss, s, ',');) c.push_back(s);
        const std::string where = csv_path + ":" + std::to_string(n) + ": ";
        if (c.size() != 3 || (c[1] != "yes" && c[1] != "no"))
            throw ConfigError(where + "want depth_m,yes|no,dexterity_m");
        try {
            rows.push_back({parse_number(c[0], "depth_m"), c[1] == "yes", parse_number(c[2], "dexterity_m")});
        } catch (const ConfigError& e) {
            throw ConfigError(where + e.what());
        }
    }
    if (rows.empty()) throw ConfigError(csv_path + ": no rows");
    return rows;
}

namespace {

OilTable dry_table()
{
    OilTable dry;
    dry.n = 1;
    dry.dry = true;
    return dry;
}

// The grid (paper Fig. 8): I_mean of every oil at every posture and pressure.
void grid(const ArmModel& model, const Config& cfg, const StudySpec& spec, StudyResult& res)
{
    for (const std::string& oil : spec.oils) {
        Evaluator ev = evaluator_for(model, cfg, make_oil_table(oil_config(cfg, oil)));
        for (const Posture& post : spec.postures)
            for (double p : spec.pressures_mpa)
                res.grid.push_back(to_point(oil, post, p, eval_at(ev, post, p, spec.oil_temp_c)));
    }
}

// The dry ceiling per posture ("none", or nu = 0 if the config has no such oil).
std::vector<double> dry_ceiling(const ArmModel& model, const Config& cfg, const StudySpec& spec)
{
    std::vector<double> dry_i;
    Evaluator ev = evaluator_for(model, cfg, dry_table());
    for (const Posture& post : spec.postures) dry_i.push_back(eval_at(ev, post, 0, spec.oil_temp_c).i_mean_m);
    return dry_i;
}

// The constant-viscosity sweep with the config oil's density (paper Fig. 6).
void viscosity_sweep(const ArmModel& model, const Config& cfg, const StudySpec& spec, StudyResult& res)
{
    res.sweep_oil = cfg.oil;
    const OilConfig& base = oil_config(cfg, cfg.oil);
    for (const Posture& post : spec.postures)
        for (double nu : spec.sweep_nu_cst) {
            // a one-knot table, built as every table is: constant nu at every pressure
            const OilConfig constant{base.density_kg_m3, {0.0}, {nu}, base.beta_per_k};
            Evaluator ev = evaluator_for(model, cfg, make_oil_table(constant));
            Point pt = to_point("sweep", post, 0, eval_at(ev, post, 0, cfg.oil_temperature.t_ref_c));
            res.sweep.push_back(pt);
        }
}

// The ellipsoids by depth (paper Fig. 5): no oil at the first depth, then the config's oil.
void ellipsoids(const ArmModel& model, const Config& cfg, const StudySpec& spec, StudyResult& res)
{
    if (spec.ellipsoid_depths_m.empty()) return;
    const Posture& post = spec.postures.front();
    Evaluator ev_dry = evaluator_for(model, cfg, dry_table());
    Evaluator ev_oil = evaluator_for(model, cfg, make_oil_table(oil_config(cfg, cfg.oil)));
    for (size_t k = 0; k <= spec.ellipsoid_depths_m.size(); ++k) {
        const bool oil = k > 0;
        const double depth = spec.ellipsoid_depths_m[oil ? k - 1 : 0];
        const double p = depth * cfg.depth.mpa_per_m;
        const EvalResult r = eval_at(oil ? ev_oil : ev_dry, post, p, spec.oil_temp_c);
        std::ostringstream label;
        label << depth << " m, " << (oil ? cfg.oil : std::string("no oil"));
        res.ellipsoids.push_back({label.str(), oil ? cfg.oil : "none", post.name, depth, p, r.i_mean_m, r.axes_m_s2,
                                  r.dis_m, r.v_max_m_s, r.centre_m_s2, r.axis_dirs});
    }
}

// Table 2: the paper against dexmon at the first posture.
void table2(const ArmModel& model, const Config& cfg, const StudySpec& spec, const std::vector<PaperRow>& paper,
            StudyResult& res)
{
    const Posture& post = spec.postures.front();
    Evaluator ev_dry = evaluator_for(model, cfg, dry_table());
    Evaluator ev_oil = evaluator_for(model, cfg, make_oil_table(oil_config(cfg, cfg.oil)));
    for (const PaperRow& row : paper) {
        const double p = row.depth_m * cfg.depth.mpa_per_m;
        const EvalResult r = eval_at(row.oil ? ev_oil : ev_dry, post, p, spec.oil_temp_c);
        res.table2.push_back({row, row.oil ? cfg.oil : "none", post.name, p, r.i_mean_m});
    }
}

// One oil's score from the grid: its I_mean against pressure averaged over the postures.
OilScore score(const Config& cfg, const StudySpec& spec, const StudyResult& res, const std::string& oil, double ref_p,
               double dry_mean)
{
    const double n_post = static_cast<double>(spec.postures.size());
    OilScore s;
    s.oil = oil;
    s.ref_pressure_mpa = ref_p;
    s.dry_i_m = dry_mean;
    s.min_i_m = INFINITY;
    s.nu_min_cst = INFINITY;
    s.nu_max_cst = 0;
    std::vector<double> by_p(spec.pressures_mpa.size(), 0.0);
    for (const Point& pt : res.grid) {
        if (pt.oil != oil) continue;
        const size_t k =
            static_cast<size_t>(std::find(spec.pressures_mpa.begin(), spec.pressures_mpa.end(), pt.pressure_mpa) -
                                spec.pressures_mpa.begin());
        by_p[k] += pt.i_mean_m / n_post;
        s.nu_min_cst = std::min(s.nu_min_cst, pt.nu_cst);
        s.nu_max_cst = std::max(s.nu_max_cst, pt.nu_cst);
    }
    for (size_t k = 0; k < by_p.size(); ++k) {
        s.mean_i_m += by_p[k] / static_cast<double>(by_p.size());
        s.min_i_m = std::min(s.min_i_m, by_p[k]);
        if (spec.pressures_mpa[k] == ref_p) s.ref_i_m = by_p[k];
    }
    s.ref_loss_pct = dry_mean > 0 ? 100.0 * (1.0 - s.ref_i_m / dry_mean) : 0;
    s.mean_loss_pct = dry_mean > 0 ? 100.0 * (1.0 - s.mean_i_m / dry_mean) : 0;
    s.barus_alpha_per_mpa = barus_fit(make_oil_table(oil_config(cfg, oil))).alpha_per_mpa;
    return s;
}

// The ranking: mean I_mean over the range (averaged over postures), then I_mean at depth.
void ranking(const Config& cfg, const StudySpec& spec, const std::vector<double>& dry_i, StudyResult& res)
{
    double ref_p = spec.pressures_mpa.front();
    for (double p : spec.pressures_mpa)
        if (std::fabs(p - spec.ref_pressure_mpa) < std::fabs(ref_p - spec.ref_pressure_mpa)) ref_p = p;
    double dry_mean = 0;
    for (double d : dry_i) dry_mean += d / static_cast<double>(spec.postures.size());
    for (const std::string& oil : spec.oils) res.ranking.push_back(score(cfg, spec, res, oil, ref_p, dry_mean));
    std::stable_sort(res.ranking.begin(), res.ranking.end(), [](const OilScore& a, const OilScore& b) {
        return a.mean_i_m != b.mean_i_m ? a.mean_i_m > b.mean_i_m : a.ref_i_m > b.ref_i_m;
    });
    for (size_t k = 0; k < res.ranking.size(); ++k) res.ranking[k].rank = static_cast<int>(k) + 1;
}

} // namespace

StudyResult run_study(const ArmModel& model, const Config& cfg, const StudySpec& spec,
                      const std::vector<PaperRow>& paper)
{
    if (spec.oils.empty()) throw bad("--oils: empty");
    if (spec.postures.empty()) throw bad("--postures: empty");
    if (spec.pressures_mpa.empty()) throw bad("--pressure: empty");
    StudyResult res;
    grid(model, cfg, spec, res);
    const std::vector<double> dry_i = dry_ceiling(model, cfg, spec);
    viscosity_sweep(model, cfg, spec, res);
    ellipsoids(model, cfg, spec, res);
    table2(model, cfg, spec, paper, res);
    ranking(cfg, spec, dry_i, res);
    return res;
}

} // namespace dexmon::study
