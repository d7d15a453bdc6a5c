// `dexmon study`: the paper's §4 viscous-resistance optimisation as a pure computation: I_mean
// over oils x pressures x postures, a viscosity sweep, ellipsoids by depth, Table 2, a ranking.
//
// Example: oils hydraulic_22,hydraulic_10,synthetic, pressure 0:115:5, posture q_typ ->
// synthetic first (mean I_mean 0.52 m), hydraulic_22 last (0.122 m at 110 MPa, -77 % vs dry).
#pragma once

#include <string>
#include <vector>

#include "dexmon/config/config.hpp"
#include "dexmon/dexterity/evaluator.hpp"
#include "dexmon/model/arm_model.hpp"

namespace dexmon::study {

struct Posture {
    std::string name;
    Vec6 q_rad = Vec6::Zero();
};

struct StudySpec {
    std::vector<std::string> oils;          // keys of Config::oils, in the user's order
    std::vector<double> pressures_mpa;      // ascending
    std::vector<Posture> postures;          // at rest (qd = qdd = 0)
    std::vector<double> ellipsoid_depths_m; // Figure 5: the config's oil at these depths,
                                            // plus "no oil" at the first one
    std::vector<double> sweep_nu_cst;       // Figure 6: constant-viscosity sweep
    double ref_pressure_mpa = 110;          // the depth the ranking quotes ("at 110 MPa")
    double oil_temp_c = 2;                  // used when the config's correction is on
};

// One evaluation of the grid (oil, posture, pressure), or of the sweep (oil = sweep label).
struct Point {
    std::string oil, posture;
    double pressure_mpa = 0, depth_m = 0, nu_cst = 0, mu_pa_s = 0;
    bool nu_extrapolated = false;
    double i_mean_m = 0;
    Vec3 dis_m, axes_m_s2, v_max_m_s;
};

struct EllipsoidCase {
    std::string label, oil, posture;
    double depth_m = 0, pressure_mpa = 0, i_mean_m = 0;
    Vec3 axes_m_s2, dis_m, v_max_m_s, centre_m_s2;
    Mat3 axis_dirs; // columns e_i
};

// A row of the paper's Table 2: depth, with or without the compensating oil.
struct PaperRow {
    double depth_m = 0;
    bool oil = false; // "yes": the config's oil; "no": dry joints ("none")
    double paper_m = 0;
};

struct Table2Row {
    PaperRow paper;
    std::string oil, posture;
    double pressure_mpa = 0, dexmon_m = 0;
    double error_m() const { return dexmon_m - paper.paper_m; }
};

// Per oil, averaged over the postures: what the ranking rests on.
struct OilScore {
    std::string oil;
    int rank = 0;        // 1 = recommended
    double mean_i_m = 0; // mean I_mean over the pressure range
    double min_i_m = 0;  // worst over the range
    double ref_i_m = 0;  // at ref_pressure_mpa (nearest grid pressure)
    double ref_pressure_mpa = 0;
    double dry_i_m = 0;                    // no oil ("none"), the ceiling
    double ref_loss_pct = 0;               // 100 (1 - ref_i / dry_i)
    double mean_loss_pct = 0;              // 100 (1 - mean_i / dry_i)
    double nu_min_cst = 0, nu_max_cst = 0; // over the range
    double barus_alpha_per_mpa = 0;        // least-squares nu = nu0 exp(alpha p)
};

struct StudyResult {
    std::vector<Point> grid;  // oil-major, then posture, then pressure
    std::vector<Point> sweep; // posture-major, then nu
    std::string sweep_oil;    // whose density the sweep uses (the config's oil)
    std::vector<EllipsoidCase> ellipsoids;
    std::vector<Table2Row> table2;
    std::vector<OilScore> ranking; // best first
};

// Built-in postures: q_typ = (0, 30, -30, 0, 45, 0) deg (doc/MODEL.md §7), q_zero = 0.
// A spec is a name or six degrees separated by '/', e.g. "10/20/-30/0/45/0".
// Throws ConfigError("dexmon study: --postures: ...").
Posture parse_posture(const std::string& spec);

// "from:to:step" in MPa, inclusive of `to` when on the grid. Throws ConfigError.
std::vector<double> parse_pressure_range(const std::string& spec);

// The paper's table2_dexterity_vs_depth.csv (depth_m,compensating_oil,..._m; yes/no).
// Throws ConfigError naming the file and line.
std::vector<PaperRow> load_paper_table2(const std::string& csv_path);

// Runs everything; throws ConfigError for an unknown oil. Table 2 uses the first posture.
StudyResult run_study(const ArmModel& model, const Config& cfg, const StudySpec& spec,
                      const std::vector<PaperRow>& paper);

} // namespace dexmon::study
