// Oil viscosity against paper Table 3 (knots), its ln-linear interpolation in closed form,
// the clamp/extension rules, the temperature correction, mu, and a numpy Barus fit.
#include "dexmon/oil/oil.hpp"
#include "test_model_common.hpp"

using namespace dexmon;
using namespace dexmon_test;

namespace {

const Config& cfg()
{
    static const Config c = load_config(default_yaml());
    return c;
}
OilTable table(const std::string& name) { return make_oil_table(cfg().oils.at(name)); }

// Paper Table 3 (doc/paper/table3_oil_viscosity_cst.csv): 0, 45, 70, 110 MPa.
const double kP[4] = {0, 45, 70, 110};
struct Oil {
    const char* name;
    double nu[4];
    double density;
    double beta;
    double barus_alpha, barus_nu0; // numpy.polyfit(p, log(nu), 1) on the table
};
const Oil kOils[] = {
    {"hydraulic_22", {157, 496, 857, 2250}, 870, 0.035, 0.02410226669615534, 160.45022739836747},
    {"hydraulic_10", {50, 94, 135, 270}, 860, 0.035, 0.015261919237498789, 48.48578558059709},
    {"synthetic", {4, 7, 11, 20}, 820, 0.020, 0.014778586491012912, 3.8580525059196993},
};

struct Row {
    const Oil* oil;
    double p_mpa;
    double want_cst;
    bool extrapolated;
};
std::vector<Row> g_rows;

void test_oil_viscosity(void** state)
{
    const Row& r = *static_cast<Row*>(*state);
    bool ex = !r.extrapolated;
    const double nu = oil_nu_cst(table(r.oil->name), r.p_mpa, &ex);
    ASSERT_NEAR_MSG(nu, r.want_cst, 1e-12 * r.want_cst, "%s at %g MPa", r.oil->name, r.p_mpa);
    for (double knot : kP)
        if (r.p_mpa == knot) ASSERT_NEAR_MSG(nu, r.want_cst, 0, "exactly the table at a knot");
    assert_int_equal(ex, r.extrapolated);
}

void test_oil_density_and_mu(void** state)
{
    const Oil& o = *static_cast<const Oil*>(*state);
    const OilTable t = table(o.name);
    ASSERT_NEAR_MSG(t.density_kg_m3, o.density, 0, "density");
    // mu = rho nu 1e-6 Pa s: 22# at 110 MPa is 870 * 2250e-6 = 1.9575 Pa s
    ASSERT_NEAR_MSG(oil_mu_pa_s(t, oil_nu_cst(t, 110)), o.density * o.nu[3] * 1e-6, 1e-15, "mu at 110 MPa");
}

void test_oil_temperature_correction(void** state)
{
    const Oil& o = *static_cast<const Oil*>(*state);
    const OilTable t = table(o.name);
    ASSERT_NEAR_MSG(t.beta_per_k, o.beta, 0, "beta");
    for (double T : {-2.0, 2.0, 12.0, 30.0}) {
        const double want = oil_nu_cst(t, 45) * std::exp(-o.beta * (T - 2.0));
        ASSERT_NEAR_MSG(oil_nu_cst(t, 45, T, 2.0), want, 1e-12 * want, "T = %g", T);
    }
    ASSERT_NEAR_MSG(oil_nu_cst(t, 45, 2.0, 2.0), o.nu[1], 1e-12, "at T_ref");
}

void test_oil_barus_fit(void** state)
{
    const Oil& o = *static_cast<const Oil*>(*state);
    const BarusFit f = barus_fit(table(o.name));
    ASSERT_NEAR_MSG(f.alpha_per_mpa, o.barus_alpha, 1e-12, "%s alpha", o.name);
    ASSERT_NEAR_MSG(f.nu0_cst, o.barus_nu0, 1e-9 * o.barus_nu0, "%s nu0", o.name);
    assert_true(f.rms_ln > 0 && f.rms_ln < 0.2);
}

// doc/MODEL.md §4 quotes "22#: alpha ~ 0.0245 /MPa"; the least-squares fit of ln(nu) gives 0.02410.
void test_oil_barus_22_near_model_md(void**)
{
    const BarusFit f = barus_fit(table("hydraulic_22"));
    ASSERT_NEAR_MSG(f.alpha_per_mpa, 0.0245, 5e-4, "22# alpha");
}

void test_oil_none_is_dry(void**)
{
    const OilTable t = table("none");
    assert_true(t.dry);
    bool ex = true;
    for (double p : {-1.0, 0.0, 0.01, 50.0, 200.0}) {
        assert_true(oil_nu_cst(t, p, &ex) == 0.0);
        assert_false(ex);
        assert_true(oil_mu_pa_s(t, oil_nu_cst(t, p, 20.0, 2.0)) == 0.0);
    }
    const BarusFit f = barus_fit(t);
    assert_true(f.nu0_cst == 0 && f.alpha_per_mpa == 0);
}

} // namespace

int main()
{
    for (const Oil& o : kOils) {
        for (int i = 0; i < 4; ++i) g_rows.push_back({&o, kP[i], o.nu[i], false}); // knots
        for (int i = 0; i < 3; ++i) // midpoints: ln-linear -> geometric mean
            g_rows.push_back({&o, 0.5 * (kP[i] + kP[i + 1]), std::sqrt(o.nu[i] * o.nu[i + 1]), false});
        g_rows.push_back({&o, 60.0, o.nu[1] * std::pow(o.nu[2] / o.nu[1], 15.0 / 25.0), false});
        g_rows.push_back({&o, -5.0, o.nu[0], true});                                            // clamp
        g_rows.push_back({&o, 115.0, o.nu[3] * std::pow(o.nu[3] / o.nu[2], 5.0 / 40.0), true}); // extend
    }
    NamedTests t;
    for (Row& r : g_rows) {
        char name[128];
        std::snprintf(name, sizeof name, "test_oil_viscosity_%s_%gMPa", r.oil->name, r.p_mpa);
        t.add(name, test_oil_viscosity, &r);
    }
    for (const Oil& o : kOils) {
        void* s = const_cast<Oil*>(&o);
        t.add(std::string("test_oil_density_and_mu_") + o.name, test_oil_density_and_mu, s);
        t.add(std::string("test_oil_temperature_correction_") + o.name, test_oil_temperature_correction, s);
        t.add(std::string("test_oil_barus_fit_") + o.name, test_oil_barus_fit, s);
    }
    t.add("test_oil_barus_22_near_model_md", test_oil_barus_22_near_model_md);
    t.add("test_oil_none_is_dry", test_oil_none_is_dry);
    return t.run("oil");
}
