// The arm as an immutable rigid-body model: a 6-revolute-joint serial chain from a URDF plus
// the YAML's link geometry (Morison radius, displaced volume) and optional payload.
//
// Example: host/config/deepsea_arm.urdf -> joints joint1..joint6, tool frame "tool";
// at q = 0 the tool origin is at (0.9658, -0.1382, -0.6822) m in the root link's frame.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

#include "dexmon/model/model_config.hpp"

namespace dexmon {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat36 = Eigen::Matrix<double, 3, 6>;

constexpr int kMaxQuadPoints = 16;

// Body k (k = 0..5) is everything joint k+1 moves before joint k+2 (links rigidly attached
// by fixed joints are merged). Its frame is the child frame of joint k+1. The root link's
// frame is the world (z up, gravity -z); links before joint 1 do not move.
struct ArmModel {
    std::string urdf_path;
    std::string robot_name;
    std::array<std::string, kJoints> joint_names;
    std::array<std::string, kJoints> link_names; // child link of each joint

    // Placement of joint k's frame in body k-1 (k = 0: in the root frame), and its unit axis.
    std::array<Mat3, kJoints> joint_R;
    std::array<Vec3, kJoints> joint_p_m;
    std::array<Vec3, kJoints> axis;
    Mat3 tool_R; // tool frame in body 5
    Vec3 tool_p_m;
    Vec6 q_min_rad, q_max_rad; // URDF limits (+-inf for continuous joints)

    // Rigid body of each body k, in its frame (payload merged into body 5).
    std::array<double, kJoints> mass_kg;
    std::array<Vec3, kJoints> com_m;
    std::array<Mat3, kJoints> inertia_com_kg_m2; // about the COM, body axes

    // Buoyancy: displaced volume and its centre (= link COM; payload at the tool).
    std::array<double, kJoints> volume_m3;
    std::array<Vec3, kJoints> cob_m;

    // Morison segment of each body: from its frame origin to seg_end_m (the next joint's
    // origin, or the tool origin for body 5), a cylinder of radius radius_m.
    std::array<Vec3, kJoints> seg_end_m;
    std::array<double, kJoints> radius_m;

    // Gauss-Legendre rule on [0, 1]: points s_k, weights w_k (sum 1).
    int quad_points = 8;
    std::array<double, kMaxQuadPoints> quad_s{};
    std::array<double, kMaxQuadPoints> quad_w{};
};

// Load a URDF via urdfdom and merge cfg.links / cfg.payload / cfg.hydrodynamics.quadrature_points.
// Throws ConfigError naming the file and what is wrong: unreadable, not a regular file or over
// 16 MiB (util/file_read.hpp); not UTF-8 text (file:line:col of the first bad byte: TinyXML
// would read past its buffer, fuzz/README.md finding 6); invalid XML; a number outside its
// range (file:line of the link or joint): a link's mass in [0, 1000] kg, its inertia elements
// in [-1e4, 1e4] kg m^2, positive definite with the triangle inequality (I1 + I2 >= I3 of the
// principal moments) when it has mass and zero when it has none, every origin's xyz in
// [-100, 100] m, rpy and axes finite, joint limits in [-1000, 1000] rad (effort and velocity
// are not read); not exactly 6 revolute (or continuous) joints between the root and
// cfg.tool_link; a prismatic / floating / planar joint, a branch that moves, missing tool
// link, zero-length segment, ...
ArmModel load_arm_model(const std::string& urdf_path, const ModelConfig& cfg);

// Gauss-Legendre nodes and weights on [0, 1] (n = 1..kMaxQuadPoints), by Newton iteration.
void gauss_legendre_01(int n, double* s, double* w);

} // namespace dexmon
