// Compensating-oil viscosity: nu(p) by linear interpolation of ln(nu) over a table (clamped
// below its first pressure, the last segment extended above), temperature correction, Barus fit.
//
// Example (hydraulic_22, Table 3): nu(45 MPa) = 496 cSt; nu(57.5 MPa) = sqrt(496 * 857) cSt;
// Barus least-squares fit of ln(nu) on p: nu0 = 160.45 cSt, alpha = 0.02410 /MPa.
#pragma once

#include <array>

#include "dexmon/model/model_config.hpp"

namespace dexmon {

// Fixed-size copy of one oil, ready for evaluation without heap.
struct OilTable {
    int n = 0;       // knots (>= 1)
    bool dry = true; // every nu is 0 ("none")
    double density_kg_m3 = 0;
    double beta_per_k = 0;
    std::array<double, kMaxOilKnots> p_mpa{};
    std::array<double, kMaxOilKnots> nu_cst{}; // the table (returned exactly at a knot)
    std::array<double, kMaxOilKnots> ln_nu{};  // ln(nu_cst), unused when dry
};

struct BarusFit {
    double nu0_cst = 0;       // nu = nu0 * exp(alpha * p)
    double alpha_per_mpa = 0; // least squares of ln(nu) against p over the table knots
    double rms_ln = 0;        // RMS residual of ln(nu)
};

// From a validated OilConfig (see validate()).
OilTable make_oil_table(const OilConfig& oil);

// Kinematic viscosity (cSt) at p_mpa; *extrapolated (optional) set when p is above the
// last knot (or below the first: clamped).
double oil_nu_cst(const OilTable& oil, double p_mpa, bool* extrapolated = nullptr) noexcept;

// With the temperature correction nu(p,T) = nu(p,T_ref) exp(-beta (T - T_ref)).
double oil_nu_cst(const OilTable& oil, double p_mpa, double temp_c, double t_ref_c,
                  bool* extrapolated = nullptr) noexcept;

// Dynamic viscosity mu = rho * nu * 1e-6 (Pa s).
double oil_mu_pa_s(const OilTable& oil, double nu_cst) noexcept;

BarusFit barus_fit(const OilTable& oil) noexcept;

} // namespace dexmon
