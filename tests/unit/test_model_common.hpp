// Shared by the model unit tests: the shipped files, an independent DH forward kinematics
// straight from paper Table 1, doc/MODEL.md §2 cylinder inertias, and table-driven CMocka glue.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <vector>

#include "dexmon/config/config.hpp"
#include "dexmon/dexterity/evaluator.hpp"
#include "dexmon/model/arm_model.hpp"

// cmocka last: its fail() macro would clash with <ios>.
// clang-format off
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cstdint>
extern "C" {
#include <cmocka.h>
}
// clang-format on

namespace dexmon_test {

using dexmon::Mat3;
using dexmon::Vec3;
using dexmon::Vec6;

inline std::string src(const std::string& rel) { return std::string(DEXMON_SOURCE_DIR) + "/" + rel; }
inline std::string default_yaml() { return src("host/config/deepsea_arm.yaml"); }

// Paper Table 1 (doc/paper/table1_dh.csv), SI units: d, alpha, a.
constexpr double kD[6] = {0, 0.1382, 0, 0.4426, 0, 0.2396};
constexpr double kAlphaDeg[6] = {90, 0, 90, -90, 90, 0};
constexpr double kA[6] = {0.1304, 0.6418, 0.2202, 0.0215, -0.0481, 0};
constexpr double kQminDeg[6] = {-30, -30, -90, -90, 0, -180};
constexpr double kQmaxDeg[6] = {90, 90, 30, 90, 90, 180};
// doc/MODEL.md §2.
constexpr double kMass[6] = {14, 18, 10, 11, 6, 6};
constexpr double kRadius[6] = {0.080, 0.070, 0.065, 0.060, 0.055, 0.050};
constexpr double kVolume[6] = {4.0e-3, 9.0e-3, 4.0e-3, 4.5e-3, 1.5e-3, 2.0e-3};

inline double rad(double deg) { return deg * M_PI / 180.0; }

// Standard DH: frame i = A_1 ... A_i, A_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i).
// Link i (0-based k) frame = frame k turned by q: returns its rotation and origin.
struct DhFrames {
    Mat3 R[6]; // link k frame (DH frame k-1 rotated by q_k)
    Vec3 o[6]; // its origin
    Vec3 tool;
};
inline DhFrames dh_fk(const Vec6& q)
{
    DhFrames f;
    Mat3 R = Mat3::Identity();
    Vec3 p = Vec3::Zero();
    for (int k = 0; k < 6; ++k) {
        R = R * Eigen::AngleAxisd(q[k], Vec3::UnitZ()).toRotationMatrix();
        f.R[k] = R;
        f.o[k] = p;
        p += R * Vec3(kA[k], 0, kD[k]);
        R = R * Eigen::AngleAxisd(rad(kAlphaDeg[k]), Vec3::UnitX()).toRotationMatrix();
    }
    f.tool = p;
    return f;
}
// A point of link k given in its frame, in world coordinates.
inline Vec3 dh_point(const Vec6& q, int k, const Vec3& local)
{
    const DhFrames f = dh_fk(q);
    return f.o[k] + f.R[k] * local;
}
inline Vec3 segment_end(int k) { return Vec3(kA[k], 0, kD[k]); }
inline Mat3 cylinder_inertia(int k)
{
    const Vec3 seg = segment_end(k);
    const double l = seg.norm();
    const Vec3 u = seg / l;
    const double m = kMass[k], r = kRadius[k];
    const double Ia = m * r * r / 2, It = m * (3 * r * r + l * l) / 12;
    return It * (Mat3::Identity() - u * u.transpose()) + Ia * u * u.transpose();
}

inline double rel_err(double a, double b) { return std::fabs(a - b) / std::fmax(1.0, std::fabs(b)); }

template <typename A, typename B> double max_abs_diff(const A& a, const B& b) { return (a - b).cwiseAbs().maxCoeff(); }

// Pseudo-random but reproducible postures.
inline Vec6 posture(int i)
{
    Vec6 q;
    for (int j = 0; j < 6; ++j) q[j] = 1.7 * std::sin(1.3 * i + 0.7 * j + 0.1 * i * j);
    return q;
}

#define ASSERT_NEAR_MSG(a, b, tol, ...)                                                                                \
    do {                                                                                                               \
        const double a_ = (a), b_ = (b);                                                                               \
        if (!(std::fabs(a_ - b_) <= (tol))) {                                                                          \
            print_error("%s = %.17g, expected %.17g (tol %g): ", #a, a_, b_, (double)(tol));                           \
            print_error(__VA_ARGS__);                                                                                  \
            print_error("\n");                                                                                         \
            fail();                                                                                                    \
        }                                                                                                              \
    } while (0)

// Table-driven tests: one CMUnitTest per row, each with its own name.
struct NamedTests {
    std::vector<std::string> names;
    std::vector<CMUnitTest> tests;
    void add(const std::string& name, CMUnitTestFunction fn, void* state = nullptr)
    {
        names.push_back(name);
        tests.push_back(CMUnitTest{nullptr, fn, nullptr, nullptr, state});
    }
    int run(const char* group)
    {
        for (size_t i = 0; i < tests.size(); ++i) tests[i].name = names[i].c_str();
        return _cmocka_run_group_tests(group, tests.data(), tests.size(), nullptr, nullptr);
    }
};

} // namespace dexmon_test
