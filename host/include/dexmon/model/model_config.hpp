// The model's settings: the arm's links, actuators, friction, the water, the payload, the oils
// and the depth convention, as the YAML gives them (config/sections.cpp: their keys and ranges).
//
// Plain data the model library is built from; SI inside, cSt and MPa where the name says so.
// Parsing and range checks live in config/ (load_config), which fills a Config derived from it.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "dexmon/model/joints.hpp"
#include "dexmon/util/config_error.hpp"

namespace dexmon {

constexpr int kMaxQuadraturePoints = 16;
constexpr int kMaxOilKnots = 16;

struct LinksConfig {
    std::optional<Arr6> mass_kg; // optional override of the URDF masses (inertia scaled)
    Arr6 radius_m{};             // Morison cylinder radius
    Arr6 volume_m3{};            // displaced volume, buoyancy at the link's centre of mass
};

struct ActuatorsConfig {
    Arr6 ratio{};                 // reduction ratio I
    Arr6 efficiency{};            // eta
    Arr6 motor_peak_torque_nm{};  // tau_mot_max at the motor shaft
    Arr6 rated_speed_rad_s{};     // joint-side rated speed
    Arr6 c_v_m3{};                // Couette coefficient: b = c_v * mu (N m s / rad, motor side)
    Arr6 torque_constant_nm_a{};  // K_t: motor torque per ampere of current (doc/MODEL.md §9)
    double no_load_factor = 1.15; // omega_0 = no_load_factor * I * qd_rated
};

struct FrictionConfig {
    Arr6 coulomb_nm{}; // f_c, seal friction f_j = f_c,j * sign(qd_j)
};

struct HydrodynamicsConfig {
    double rho_w_kg_m3 = 1025;
    double g_m_s2 = 9.81;
    double c_r = 1.1;          // drag coefficient of Eq. 3
    double c_m = 1.0;          // added-mass coefficient of Eq. 3
    int quadrature_points = 8; // Gauss-Legendre points per link
};

struct PayloadConfig {
    double mass_kg = 0;   // point mass at the tool frame
    double volume_m3 = 0; // its displaced volume
};

struct OilConfig {
    double density_kg_m3 = 0;   // unused (may be 0) when every nu is 0 ("none": dry joint)
    std::vector<double> p_mpa;  // strictly increasing
    std::vector<double> nu_cst; // one per pressure, all > 0, or all 0 for a dry joint
    double beta_per_k = 0;      // temperature coefficient of nu
};

struct OilTemperatureConfig {
    double t_ref_c = 2.0;    // temperature at which the oil tables hold
    bool correction = false; // apply nu(p,T) = nu(p,T_ref) exp(-beta (T - T_ref))
};

struct DepthConfig {
    double mpa_per_m = 0.01; // depth_m = p_mpa / mpa_per_m
};

enum class SpeedMode : int { limit, measured };

struct ModelConfig {
    std::string urdf_path; // resolved: relative to the YAML's directory
    std::string tool_link = "tool";
    LinksConfig links;
    ActuatorsConfig actuators;
    FrictionConfig friction;
    HydrodynamicsConfig hydrodynamics;
    PayloadConfig payload;
    std::map<std::string, OilConfig> oils;
    std::string oil = "hydraulic_22"; // selected oil (a key of oils)
    OilTemperatureConfig oil_temperature;
    DepthConfig depth;
    SpeedMode speed_mode = SpeedMode::limit;
};

// The selected oil; throws ConfigError if cfg.oil names no oil.
const OilConfig& selected_oil(const ModelConfig& cfg);

const char* to_string(SpeedMode m);

} // namespace dexmon
