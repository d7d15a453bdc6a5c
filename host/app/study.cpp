// `dexmon study`: options, the printed tables (grid, Table 2, ranking), the CSV/JSON files and
// the matplotlib plotter (tools/plot_study.py, run with the venv's python). Core: study_core.cpp.
// Example: dexmon study --oils hydraulic_22,hydraulic_10,synthetic --pressure 0:115:5 --out build/study
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "dexmon/config/config.hpp"
#include "dexmon/config/install_paths.hpp"
#include "dexmon/model/arm_model.hpp"
#include "dexmon/oil/oil.hpp"
#include "python_tool.hpp"
#include "study.hpp"

namespace {

using namespace dexmon;
using namespace dexmon::study;

const char* const kUsage =
    "usage: dexmon study [options]\n"
    "The paper's viscous-resistance optimisation (Bai et al. 2022, section 4): I_mean of each oil\n"
    "over a pressure range, the Table 2 comparison, a ranked oil recommendation, and plots.\n"
    "  --oils A,B,...       oils of the config (default hydraulic_22,hydraulic_10,synthetic)\n"
    "  --pressure F:T:S     pressure range in MPa, inclusive (default 0:115:5)\n"
    "  --postures P,...     q_typ (0,30,-30,0,45,0 deg), q_zero or six degrees a/b/c/d/e/f\n"
    "                       (default q_typ; Table 2 and the ellipsoids use the first)\n"
    "  --depths D,...       depths (m) of the ellipsoid plot (default 1,4500,7000,11000)\n"
    "  --ref-pressure MPA   pressure the ranking quotes (default 110)\n"
    "  --sweep-nu F:T:N     viscosity sweep, N log-spaced points in cSt (default 1:3000:41)\n"
    "  --oil-temp C         oil temperature; turns the temperature correction on\n"
    "  --paper-table CSV    the paper's Table 2 (default: table2_dexterity_vs_depth.csv\n"
    "                       beside the config, else dexmon's: share/dexmon of the installation)\n"
    "  --out DIR            output directory (default dexmon_study)\n"
    "  --config YAML        model configuration (default: " DEXMON_CONFIG_DEFAULT_HELP ")\n"
    "  --no-plot            write the data only (plots: tools/plot_study.py DIR)\n"
    "  --python EXE         python with matplotlib (default $DEXMON_PYTHON, the build venv, python3)\n"
    "Writes DIR/study.csv, viscosity_sweep.csv, ellipsoids.json, table2.csv, ranking.csv,\n"
    "summary.json and fig8_imean_vs_pressure.png, fig8_imean_vs_depth.png,\n"
    "fig6_imean_vs_viscosity.png, fig5_ellipsoids.png. Exit 2 on a bad option or config.\n";

struct Args {
    std::vector<std::string> oils{"hydraulic_22", "hydraulic_10", "synthetic"};
    std::string pressure = "0:115:5";
    std::vector<std::string> postures{"q_typ"};
    std::vector<double> depths_m{1, 4500, 7000, 11000};
    double ref_pressure_mpa = 110;
    std::string sweep = "1:3000:41";
    bool oil_temp_given = false;
    double oil_temp_c = 2;
    std::string paper_table, out = "dexmon_study", config = install::default_config(), python;
    bool plot = true, help = false;
};

ConfigError bad(const std::string& what) { return ConfigError("dexmon study: " + what); }

std::vector<std::string> split(const std::string& s, char sep)
{
    std::vector<std::string> out;
    std::stringstream ss(s);
    for (std::string part; std::getline(ss, part, sep);)
        if (!part.empty()) out.push_back(part);
    return out;
}

double number(const std::string& s, const char* opt)
{
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || *end || errno || !std::isfinite(v)) throw bad(std::string(opt) + ": '" + s + "' is not a number");
    return v;
}

Args parse_args(int argc, char** argv)
{
    Args a;
    for (int i = 1; i < argc; ++i) {
        const std::string opt = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) throw bad(opt + ": needs a value");
            return argv[++i];
        };
        if (opt == "-h" || opt == "--help")
            a.help = true;
        else if (opt == "--oils")
            a.oils = split(value(), ',');
        else if (opt == "--pressure")
            a.pressure = value();
        else if (opt == "--postures")
            a.postures = split(value(), ',');
        else if (opt == "--depths") {
            a.depths_m.clear();
            for (const std::string& d : split(value(), ',')) a.depths_m.push_back(number(d, "--depths"));
        } else if (opt == "--ref-pressure")
            a.ref_pressure_mpa = number(value(), "--ref-pressure");
        else if (opt == "--sweep-nu")
            a.sweep = value();
        else if (opt == "--oil-temp") {
            a.oil_temp_c = number(value(), "--oil-temp");
            a.oil_temp_given = true;
        } else if (opt == "--paper-table")
            a.paper_table = value();
        else if (opt == "--out")
            a.out = value();
        else if (opt == "--config")
            a.config = value();
        else if (opt == "--python")
            a.python = value();
        else if (opt == "--no-plot")
            a.plot = false;
        else
            throw bad("unknown option '" + opt + "' (--help)");
    }
    if (a.oils.empty()) throw bad("--oils: empty");
    if (a.postures.empty()) throw bad("--postures: empty");
    return a;
}

std::vector<double> parse_sweep(const std::string& spec)
{
    const auto p = split(spec, ':');
    if (p.size() != 3) throw bad("--sweep-nu: '" + spec + "' is not from:to:count (cSt)");
    const double from = number(p[0], "--sweep-nu"), to = number(p[1], "--sweep-nu");
    const double n = number(p[2], "--sweep-nu");
    if (!(from > 0) || to < from || n < 2 || n > 10000 || n != std::floor(n))
        throw bad("--sweep-nu: '" + spec + "' needs 0 < from <= to and 2 <= count <= 10000");
    std::vector<double> nu;
    for (int k = 0; k < static_cast<int>(n); ++k) nu.push_back(from * std::pow(to / from, k / (n - 1)));
    return nu;
}

std::string dir_of(const std::string& path)
{
    const size_t s = path.rfind('/');
    return s == std::string::npos ? "." : path.substr(0, s);
}

bool exists(const std::string& path) { return ::access(path.c_str(), F_OK) == 0; }

// The paper's Table 2: --paper-table, else the one beside the config (a configuration of one's
// own may bring its own), else dexmon's (find_share: the installation's, the source tree's).
std::string paper_table_path(const std::string& given, const Config& cfg)
{
    if (!given.empty()) return given;
    const std::string name = "table2_dexterity_vs_depth.csv", beside = dir_of(cfg.source_path) + "/" + name;
    if (exists(beside)) return beside;
    const std::string shared = find_share(name, "../../../host/config/" + name);
    return shared.empty() ? beside : shared;
}

void make_dirs(const std::string& dir)
{
    std::string cur;
    for (const std::string& part : split(dir, '/')) {
        cur += (cur.empty() && dir[0] != '/' ? "" : "/") + part;
        if (::mkdir(cur.c_str(), 0755) != 0 && errno != EEXIST)
            throw bad("--out: cannot create '" + cur + "': " + std::strerror(errno));
    }
}

std::ofstream open_out(const std::string& path)
{
    std::ofstream f(path);
    if (!f) throw bad("--out: cannot write '" + path + "'");
    f << std::setprecision(10);
    return f;
}

// ---- files ----

// study.csv: the grid, a row per oil, posture and pressure.
void write_grid(const std::string& dir, const StudyResult& r)
{
    auto f = open_out(dir + "/study.csv");
    f << "oil,posture,pressure_mpa,depth_m,nu_cst,mu_pa_s,nu_extrapolated,i_mean_m,"
         "dis1_m,dis2_m,dis3_m,a1_m_s2,a2_m_s2,a3_m_s2,v1_m_s,v2_m_s,v3_m_s\n";
    for (const Point& p : r.grid) {
        f << p.oil << ',' << p.posture << ',' << p.pressure_mpa << ',' << p.depth_m << ',' << p.nu_cst << ','
          << p.mu_pa_s << ',' << (p.nu_extrapolated ? 1 : 0) << ',' << p.i_mean_m;
        for (int i = 0; i < 3; ++i) f << ',' << p.dis_m[i];
        for (int i = 0; i < 3; ++i) f << ',' << p.axes_m_s2[i];
        for (int i = 0; i < 3; ++i) f << ',' << p.v_max_m_s[i];
        f << '\n';
    }
}

// viscosity_sweep.csv: I_mean against a constant viscosity.
void write_sweep(const std::string& dir, const StudyResult& r)
{
    auto f = open_out(dir + "/viscosity_sweep.csv");
    f << "oil,posture,nu_cst,mu_pa_s,i_mean_m\n";
    for (const Point& p : r.sweep)
        f << r.sweep_oil << ',' << p.posture << ',' << p.nu_cst << ',' << p.mu_pa_s << ',' << p.i_mean_m << '\n';
}

// ellipsoids.json: the ellipsoids by depth.
void write_ellipsoids(const std::string& dir, const StudyResult& r)
{
    auto f = open_out(dir + "/ellipsoids.json");
    f << "[\n";
    for (size_t k = 0; k < r.ellipsoids.size(); ++k) {
        const EllipsoidCase& e = r.ellipsoids[k];
        auto vec = [&](const Vec3& v) {
            std::ostringstream s;
            s << std::setprecision(10) << '[' << v[0] << ", " << v[1] << ", " << v[2] << ']';
            return s.str();
        };
        f << "  {\"label\": \"" << e.label << "\", \"oil\": \"" << e.oil << "\", \"posture\": \"" << e.posture
          << "\", \"depth_m\": " << e.depth_m << ", \"pressure_mpa\": " << e.pressure_mpa
          << ", \"i_mean_m\": " << e.i_mean_m << ",\n   \"axes_m_s2\": " << vec(e.axes_m_s2)
          << ", \"dis_m\": " << vec(e.dis_m) << ", \"v_max_m_s\": " << vec(e.v_max_m_s)
          << ", \"centre_m_s2\": " << vec(e.centre_m_s2) << ",\n   \"axis_dirs\": [" << vec(e.axis_dirs.col(0)) << ", "
          << vec(e.axis_dirs.col(1)) << ", " << vec(e.axis_dirs.col(2)) << "]}"
          << (k + 1 < r.ellipsoids.size() ? "," : "") << '\n';
    }
    f << "]\n";
}

// table2.csv: the paper's Table 2 against dexmon.
void write_table2(const std::string& dir, const StudyResult& r)
{
    auto f = open_out(dir + "/table2.csv");
    f << "depth_m,pressure_mpa,oil,posture,paper_m,dexmon_m,error_m\n";
    for (const Table2Row& t : r.table2)
        f << t.paper.depth_m << ',' << t.pressure_mpa << ',' << t.oil << ',' << t.posture << ',' << t.paper.paper_m
          << ',' << t.dexmon_m << ',' << t.error_m() << '\n';
}

// ranking.csv: the oils ranked.
void write_ranking(const std::string& dir, const StudyResult& r)
{
    auto f = open_out(dir + "/ranking.csv");
    f << "rank,oil,mean_i_m,min_i_m,ref_pressure_mpa,ref_i_m,dry_i_m,ref_loss_pct,mean_loss_pct,"
         "nu_min_cst,nu_max_cst,barus_alpha_per_mpa\n";
    for (const OilScore& s : r.ranking)
        f << s.rank << ',' << s.oil << ',' << s.mean_i_m << ',' << s.min_i_m << ',' << s.ref_pressure_mpa << ','
          << s.ref_i_m << ',' << s.dry_i_m << ',' << s.ref_loss_pct << ',' << s.mean_loss_pct << ',' << s.nu_min_cst
          << ',' << s.nu_max_cst << ',' << s.barus_alpha_per_mpa << '\n';
}

// summary.json: the recommendation, the ranking and Table 2.
void write_summary(const std::string& dir, const StudyResult& r, const Config& cfg)
{
    auto f = open_out(dir + "/summary.json");
    f << "{\"config\": \"" << cfg.source_path << "\", \"recommended\": \"" << r.ranking.front().oil
      << "\",\n \"ranking\": [";
    for (size_t k = 0; k < r.ranking.size(); ++k) f << (k ? ", " : "") << '"' << r.ranking[k].oil << '"';
    f << "],\n \"table2\": [";
    for (size_t k = 0; k < r.table2.size(); ++k) {
        const Table2Row& t = r.table2[k];
        f << (k ? ",\n   " : "") << "{\"depth_m\": " << t.paper.depth_m << ", \"oil\": \"" << t.oil
          << "\", \"paper_m\": " << t.paper.paper_m << ", \"dexmon_m\": " << t.dexmon_m << "}";
    }
    f << "]}\n";
}

void write_files(const Args& a, const StudyResult& r, const Config& cfg)
{
    make_dirs(a.out);
    write_grid(a.out, r);
    write_sweep(a.out, r);
    write_ellipsoids(a.out, r);
    write_table2(a.out, r);
    write_ranking(a.out, r);
    write_summary(a.out, r, cfg);
}

// ---- printing ----

void print_grid(const Args& a, const StudyResult& r)
{
    for (const std::string& post : a.postures) {
        std::printf("\nI_mean (m) and oil viscosity nu (cSt) against pressure, posture %s, at rest:\n", post.c_str());
        std::printf("  p_MPa  depth_m");
        for (const std::string& oil : a.oils) std::printf(" | %-21s", oil.c_str());
        std::printf("\n                ");
        for (size_t k = 0; k < a.oils.size(); ++k) std::printf(" |   nu_cSt  I_mean_m   ");
        std::printf("\n");
        std::vector<const Point*> rows;
        for (const Point& p : r.grid)
            if (p.posture == post && p.oil == a.oils.front()) rows.push_back(&p);
        for (const Point* row : rows) {
            std::printf("  %5.1f  %7.0f", row->pressure_mpa, row->depth_m);
            for (const std::string& oil : a.oils)
                for (const Point& p : r.grid)
                    if (p.oil == oil && p.posture == post && p.pressure_mpa == row->pressure_mpa)
                        std::printf(" | %8.1f%s %8.4f   ", p.nu_cst, p.nu_extrapolated ? "*" : " ", p.i_mean_m);
            std::printf("\n");
        }
    }
    std::printf("(* viscosity extrapolated beyond the oil table's last pressure)\n");
}

void print_table2(const StudyResult& r, const std::string& paper_path)
{
    if (r.table2.empty()) {
        std::printf("\nTable 2 comparison: no paper table (%s)\n", paper_path.c_str());
        return;
    }
    std::printf("\nTable 2 (Bai et al. 2022) against dexmon, posture %s, at rest (%s):\n",
                r.table2.front().posture.c_str(), paper_path.c_str());
    std::printf("  %-9s %-14s %7s %9s %9s %9s\n", "depth_m", "oil", "p_MPa", "paper_m", "dexmon_m", "error_m");
    double sq = 0;
    for (const Table2Row& t : r.table2) {
        std::printf("  %-9.0f %-14s %7.2f %9.3f %9.4f %+9.4f\n", t.paper.depth_m, t.oil.c_str(), t.pressure_mpa,
                    t.paper.paper_m, t.dexmon_m, t.error_m());
        sq += t.error_m() * t.error_m();
    }
    std::printf("  RMSE %.4f m over %zu cases (the paper's own model-vs-experiment RMSE: 0.03 m)\n",
                std::sqrt(sq / static_cast<double>(r.table2.size())), r.table2.size());
}

void print_ranking(const Args& a, const StudyResult& r, const std::vector<double>& p)
{
    std::printf("\nRecommendation (ranked by mean I_mean over %.0f-%.0f MPa, %zu posture%s; dry joint %.4f m):\n",
                p.front(), p.back(), a.postures.size(), a.postures.size() == 1 ? "" : "s", r.ranking.front().dry_i_m);
    for (const OilScore& s : r.ranking)
        std::printf("  %d. %-13s mean %.4f m (%+.1f %% vs dry), min %.4f m, at %.0f MPa %.4f m (%+.1f %% vs dry);"
                    " nu %.1f-%.1f cSt, Barus alpha %.4f /MPa\n",
                    s.rank, s.oil.c_str(), s.mean_i_m, -s.mean_loss_pct, s.min_i_m, s.ref_pressure_mpa, s.ref_i_m,
                    -s.ref_loss_pct, s.nu_min_cst, s.nu_max_cst, s.barus_alpha_per_mpa);
    const OilScore& best = r.ranking.front();
    std::printf("Recommended oil: %s: it keeps %.1f %% of the dry dexterity at %.0f MPa", best.oil.c_str(),
                100.0 - best.ref_loss_pct, best.ref_pressure_mpa);
    if (r.ranking.size() > 1) {
        const OilScore& next = r.ranking[1];
        std::printf(" against %.1f %% for %s (%+.4f m), and %.4f m more on average over the range",
                    100.0 - next.ref_loss_pct, next.oil.c_str(), best.ref_i_m - next.ref_i_m,
                    best.mean_i_m - next.mean_i_m);
    }
    std::printf(".\n");
}

// ---- plots ----

} // namespace

int cmd_study(int argc, char** argv)
{
    try {
        const Args a = parse_args(argc, argv);
        if (a.help) {
            std::fputs(kUsage, stdout);
            return 0;
        }
        Config cfg = load_config(a.config);
        if (a.oil_temp_given) {
            cfg.oil_temperature.correction = true;
            validate(cfg);
        }
        const ArmModel model = load_arm_model(cfg.urdf_path, cfg);

        StudySpec spec;
        spec.oils = a.oils;
        spec.pressures_mpa = parse_pressure_range(a.pressure);
        for (const std::string& p : a.postures) spec.postures.push_back(parse_posture(p));
        spec.ellipsoid_depths_m = a.depths_m;
        spec.sweep_nu_cst = parse_sweep(a.sweep);
        spec.ref_pressure_mpa = a.ref_pressure_mpa;
        spec.oil_temp_c = a.oil_temp_c;

        const std::string paper_path = paper_table_path(a.paper_table, cfg);
        std::vector<PaperRow> paper;
        if (!a.paper_table.empty() || exists(paper_path)) paper = load_paper_table2(paper_path);

        const StudyResult r = run_study(model, cfg, spec, paper);
        std::printf("dexmon study: %s, %zu oils x %zu pressures x %zu postures%s\n", cfg.source_path.c_str(),
                    a.oils.size(), spec.pressures_mpa.size(), spec.postures.size(),
                    a.oil_temp_given ? ", temperature correction on" : "");
        print_grid(a, r);
        print_table2(r, paper.empty() ? paper_path + " not found; --paper-table" : paper_path);
        print_ranking(a, r, spec.pressures_mpa);
        write_files(a, r, cfg);
        std::printf("\ndata: %s/{study.csv,viscosity_sweep.csv,ellipsoids.json,table2.csv,ranking.csv,summary.json}\n",
                    a.out.c_str());
        if (!a.plot) return 0;
        std::printf("plots:\n");
        return run_python_tool("dexmon study", "plot_study.py", a.python, {a.out});
    } catch (const ConfigError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "dexmon study: %s\n", e.what());
        return 2;
    }
}
