// URDF (urdfdom) + Config -> ArmModel: walk the chain from the root to the tool link, merge
// rigidly attached links into their moving body, check it is a 6-revolute serial chain.
#include "dexmon/model/arm_model.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <mutex>
#include <vector>

#include "dexmon/util/file_read.hpp"
#include "dexmon/util/utf8.hpp"

namespace dexmon {
namespace {

// Collects urdfdom's console_bridge errors so that they end up in one ConfigError.
class CaptureErrors : public console_bridge::OutputHandler {
public:
    void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override
    {
        if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first.empty()) first = text;
    }
    std::string first;
};

struct Frame { // pose of a frame in a body: x_body = R x + p
    Mat3 R = Mat3::Identity();
    Vec3 p = Vec3::Zero();
    Frame operator*(const Frame& b) const { return {R * b.R, R * b.p + p}; }
};

Frame to_frame(const urdf::Pose& pose)
{
    Frame f;
    const Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
    f.R = q.normalized().toRotationMatrix();
    f.p = Vec3(pose.position.x, pose.position.y, pose.position.z);
    return f;
}

bool moves(const urdf::Joint& j) { return j.type != urdf::Joint::FIXED; }

const char* type_name(int t)
{
    switch (t) {
    case urdf::Joint::REVOLUTE: return "revolute";
    case urdf::Joint::CONTINUOUS: return "continuous";
    case urdf::Joint::PRISMATIC: return "prismatic";
    case urdf::Joint::FLOATING: return "floating";
    case urdf::Joint::PLANAR: return "planar";
    case urdf::Joint::FIXED: return "fixed";
    default: return "unknown";
    }
}

// Accumulates rigid bodies (mass, first moment, inertia about the body origin).
struct Accum {
    double m = 0;
    Vec3 mc = Vec3::Zero();
    Mat3 I_o = Mat3::Zero(); // about the body frame origin
    void add(double mass, const Vec3& c, const Mat3& I_c)
    {
        m += mass;
        mc += mass * c;
        I_o += I_c + mass * (c.squaredNorm() * Mat3::Identity() - c * c.transpose());
    }
    Vec3 com() const { return m > 0 ? Vec3(mc / m) : Vec3::Zero(); }
    Mat3 I_com() const
    {
        const Vec3 c = com();
        return I_o - m * (c.squaredNorm() * Mat3::Identity() - c * c.transpose());
    }
};

class Builder {
public:
    Builder(const std::string& file, const ModelConfig& cfg, const urdf::ModelInterface& urdf)
        : file_(file), cfg_(cfg), urdf_(urdf)
    {
    }

    [[noreturn]] void fail(const std::string& msg) const { throw ConfigError(file_ + ": " + msg); }

    // Adds `link` (at pose T in body `body`) and everything rigidly attached to it off the chain.
    void add_rigid(const urdf::Link& link, const Frame& T, int body, const std::vector<const urdf::Link*>& path)
    {
        if (link.inertial && body >= 0) {
            const urdf::Inertial& in = *link.inertial;
            const Frame Ti = T * to_frame(in.origin);
            Mat3 I;
            I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
            rigid_[body].add(in.mass, Ti.p, Ti.R * I * Ti.R.transpose());
            link_com_[body].add(in.mass, Ti.p, Mat3::Zero());
        }
        for (const auto& j : link.child_joints) {
            const urdf::Link* child = urdf_.getLink(j->child_link_name).get();
            bool on_path = false;
            for (const urdf::Link* l : path) on_path |= (l == child);
            if (on_path) continue;
            if (moves(*j))
                fail("joint '" + j->name + "' (" + type_name(j->type) + ") branches off the chain at link '" +
                     link.name + "': not a serial chain to '" + cfg_.tool_link + "'");
            add_rigid(*child, T * to_frame(j->parent_to_joint_origin_transform), body, path);
        }
    }

    ArmModel build()
    {
        ArmModel m;
        m.urdf_path = file_;
        m.robot_name = urdf_.getName();
        const std::vector<const urdf::Link*> path = chain();
        walk(path, m);
        for (int k = 0; k < kJoints; ++k) body_inertia(k, m);
        m.quad_points = cfg_.hydrodynamics.quadrature_points;
        gauss_legendre_01(m.quad_points, m.quad_s.data(), m.quad_w.data());
        require_finite(m);
        return m;
    }

    // The links from the root to the tool link: exactly 6 revolute (or continuous) joints
    // and otherwise fixed ones, no cycle.
    std::vector<const urdf::Link*> chain() const
    {
        const urdf::LinkConstSharedPtr tool = urdf_.getLink(cfg_.tool_link);
        if (!tool) fail("no link '" + cfg_.tool_link + "' (the tool frame, tool_link in the YAML)");
        std::vector<const urdf::Link*> path;
        for (const urdf::Link* l = tool.get(); l;) {
            for (const urdf::Link* seen : path)
                if (seen == l) // urdfdom accepts a cycle that leaves the root alone (fuzz finding 1)
                    fail("link '" + l->name + "' is its own ancestor through joint '" +
                         path.front()->parent_joint->name + "': the joints form a cycle, not a chain");
            path.insert(path.begin(), l);
            if (!l->parent_joint) break;
            l = urdf_.getLink(l->parent_joint->parent_link_name).get();
        }
        int n_moving = 0;
        for (size_t i = 1; i < path.size(); ++i) {
            const urdf::Joint& j = *path[i]->parent_joint;
            if (j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS)
                ++n_moving;
            else if (j.type != urdf::Joint::FIXED)
                fail("joint '" + j.name + "' is " + type_name(j.type) +
                     ": only revolute (or continuous) and fixed joints are supported");
        }
        if (n_moving != kJoints)
            fail(std::to_string(n_moving) + " revolute joints between root link '" + path.front()->name + "' and '" +
                 cfg_.tool_link + "', needs exactly 6");
        return path;
    }

    // Down the chain: each moving joint starts a body (its placement, axis, limits); every
    // link's rigid body is merged into the body that carries it. The tool frame at the end.
    void walk(const std::vector<const urdf::Link*>& path, ArmModel& m)
    {
        int body = -1;
        Frame T; // the current link's pose in the current body (-1: the base, the world)
        for (size_t i = 0; i < path.size(); ++i) {
            const urdf::Link& link = *path[i];
            if (i > 0) {
                const urdf::Joint& j = *link.parent_joint;
                const Frame origin = T * to_frame(j.parent_to_joint_origin_transform);
                if (moves(j)) {
                    joint(j, link, origin, ++body, m);
                    T = Frame();
                } else {
                    T = origin;
                }
            }
            add_rigid(link, T, body, path);
        }
        m.tool_R = T.R; // T is now the tool link's pose in body 5
        m.tool_p_m = T.p;
        m.seg_end_m[kJoints - 1] = T.p;
    }

    // Moving joint `body` at `origin` (in the body before it).
    void joint(const urdf::Joint& j, const urdf::Link& link, const Frame& origin, int body, ArmModel& m) const
    {
        m.joint_R[body] = origin.R;
        m.joint_p_m[body] = origin.p;
        if (body > 0) m.seg_end_m[body - 1] = origin.p;
        // stableNorm: a huge finite component (1e308) must not overflow the norm to inf and
        // normalise the axis to zero (fuzz/README.md finding 7).
        const Vec3 ax(j.axis.x, j.axis.y, j.axis.z);
        const double ax_norm = ax.stableNorm();
        if (!(ax_norm > 1e-12)) fail("joint '" + j.name + "': zero axis");
        if (!std::isfinite(ax_norm)) fail("joint '" + j.name + "': axis is not finite");
        m.axis[body] = ax.stableNormalized();
        m.joint_names[body] = j.name;
        m.link_names[body] = link.name;
        if (j.type == urdf::Joint::CONTINUOUS || !j.limits) {
            m.q_min_rad[body] = -std::numeric_limits<double>::infinity();
            m.q_max_rad[body] = std::numeric_limits<double>::infinity();
            return;
        }
        if (!(j.limits->lower <= j.limits->upper))
            fail("joint '" + j.name + "': limit lower " + std::to_string(j.limits->lower) + " is above upper " +
                 std::to_string(j.limits->upper));
        m.q_min_rad[body] = j.limits->lower;
        m.q_max_rad[body] = j.limits->upper;
    }

    // Body k's mass, centre of mass and inertia (the YAML's mass override, the payload on
    // body 5), and its buoyancy and Morison radius from the YAML.
    void body_inertia(int k, ArmModel& m) const
    {
        Accum a = rigid_[k];
        if (!(a.m > 0))
            fail("link '" + m.link_names[k] + "' (moved by joint '" + m.joint_names[k] +
                 "') has no mass: the inertia matrix would be singular");
        if (cfg_.links.mass_kg) { // override: scale mass and inertia, keep the COM
            const double s = (*cfg_.links.mass_kg)[k] / a.m;
            a.m *= s;
            a.mc *= s;
            a.I_o *= s;
        }
        m.volume_m3[k] = cfg_.links.volume_m3[k];
        m.cob_m[k] = link_com_[k].com();
        m.radius_m[k] = cfg_.links.radius_m[k];
        if (k == kJoints - 1) {
            a.add(cfg_.payload.mass_kg, m.tool_p_m, Mat3::Zero());
            const double v = m.volume_m3[k] + cfg_.payload.volume_m3;
            if (v > 0) m.cob_m[k] = (m.volume_m3[k] * m.cob_m[k] + cfg_.payload.volume_m3 * m.tool_p_m) / v;
            m.volume_m3[k] = v;
        }
        m.mass_kg[k] = a.m;
        m.com_m[k] = a.com();
        const Mat3 I = a.I_com();
        m.inertia_com_kg_m2[k] = 0.5 * (I + I.transpose());
    }

    // A finite but huge number in the URDF (an origin of 1e308 m) can overflow while links
    // are merged (m c^2 -> inf, inf - inf -> NaN): refuse the model, naming what broke.
    void require_finite(const ArmModel& m) const
    {
        auto bad = [](const auto& x) { return !x.allFinite(); };
        for (int k = 0; k < kJoints; ++k) {
            const std::string at = "link '" + m.link_names[k] + "' (moved by joint '" + m.joint_names[k] + "')";
            if (bad(m.joint_R[k]) || bad(m.joint_p_m[k]) || bad(m.axis[k]))
                fail("joint '" + m.joint_names[k] + "': origin or axis is not finite after composing the chain");
            if (!std::isfinite(m.mass_kg[k]) || bad(m.com_m[k]) || bad(m.inertia_com_kg_m2[k]))
                fail(at + ": mass, centre of mass or inertia is not finite after merging its fixed children "
                          "(a number in the URDF too large to compute with)");
            if (bad(m.cob_m[k]) || bad(m.seg_end_m[k])) fail(at + ": centre of buoyancy or segment end is not finite");
        }
        if (bad(m.tool_R) || bad(m.tool_p_m)) fail("tool link '" + cfg_.tool_link + "': pose is not finite");
    }

private:
    std::string file_;
    const ModelConfig& cfg_;
    const urdf::ModelInterface& urdf_;
    std::array<Accum, kJoints> rigid_;
    std::array<Accum, kJoints> link_com_; // mass-weighted COM of the URDF links (buoyancy centre)
};

std::mutex g_console_mutex; // console_bridge's output handler is process-global

// The 1-based line of the element `<TAG name="NAME"` in the URDF text (0 if not found), so a
// message can point at it (urdfdom keeps no line numbers).
int element_line(const std::string& xml, const char* tag, const std::string& name)
{
    for (const char q : {'"', '\''}) {
        const std::string needle = std::string("name=") + q + name + q;
        for (size_t at = xml.find(needle); at != std::string::npos; at = xml.find(needle, at + 1)) {
            const size_t open = xml.rfind('<', at);
            if (open != std::string::npos && xml.compare(open + 1, std::strlen(tag), tag) == 0)
                return 1 + int(std::count(xml.begin(), xml.begin() + long(open), '\n'));
        }
    }
    return 0;
}

std::string num(double v)
{
    char b[32];
    std::snprintf(b, sizeof b, "%.9g", v);
    return b;
}

// Every number of every link and joint in its documented range (arm_model.hpp), before any is
// used: masses, inertias (positive definite, triangle inequality), origins, axes, limits.
class UrdfNumbers {
public:
    UrdfNumbers(const std::string& file, const std::string& xml) : file_(file), xml_(xml) {}

    void check(const urdf::ModelInterface& u) const
    {
        for (const auto& kv : u.links_)
            if (kv.second->inertial) inertial(kv.first, *kv.second->inertial);
        for (const auto& kv : u.joints_) joint(*kv.second);
    }

private:
    [[noreturn]] void fail(const char* tag, const std::string& name, const std::string& msg) const
    {
        const int line = element_line(xml_, tag, name);
        throw ConfigError(file_ + (line ? ":" + std::to_string(line) : std::string()) + ": " + tag + " '" + name +
                          "': " + msg);
    }

    void pose(const char* tag, const std::string& name, const char* what, const urdf::Pose& p) const
    {
        const double xyz[3] = {p.position.x, p.position.y, p.position.z};
        for (int i = 0; i < 3; ++i)
            if (!(std::fabs(xyz[i]) <= kMaxOffset_m))
                fail(tag, name,
                     std::string(what) + " xyz[" + std::to_string(i) + "] = " + num(xyz[i]) +
                         " m is outside [-100, 100] m");
        const double q[4] = {p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w};
        for (double v : q)
            if (!std::isfinite(v)) fail(tag, name, std::string(what) + " rpy is not finite");
    }

    void inertial(const std::string& link, const urdf::Inertial& in) const
    {
        pose("link", link, "inertial origin", in.origin);
        if (!(in.mass >= 0 && in.mass <= kMaxMass_kg))
            fail("link", link, "mass " + num(in.mass) + " kg is outside [0, 1000] kg");
        const double el[6] = {in.ixx, in.ixy, in.ixz, in.iyy, in.iyz, in.izz};
        static const char* const names[6] = {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"};
        for (int i = 0; i < 6; ++i)
            if (!(std::fabs(el[i]) <= kMaxInertia_kg_m2))
                fail("link", link,
                     std::string("inertia ") + names[i] + " = " + num(el[i]) + " kg m^2 is outside [-1e4, 1e4] kg m^2");
        Mat3 I;
        I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
        const Vec3 p = Eigen::SelfAdjointEigenSolver<Mat3>(I, Eigen::EigenvaluesOnly).eigenvalues(); // ascending
        const std::string moments = " (principal moments " + num(p[0]) + ", " + num(p[1]) + ", " + num(p[2]) + ")";
        if (in.mass == 0) {
            if (I.cwiseAbs().maxCoeff() > 0) fail("link", link, "mass 0 kg but a non-zero inertia" + moments);
            return;
        }
        if (!(p[0] > 0)) fail("link", link, "inertia is not positive definite" + moments);
        if (p[0] + p[1] < p[2] * (1 - 1e-9))
            fail("link", link,
                 "inertia breaks the triangle inequality, " + num(p[0]) + " + " + num(p[1]) + " < " + num(p[2]) +
                     moments + ": no rigid body has it");
    }

    void joint(const urdf::Joint& j) const
    {
        pose("joint", j.name, "origin", j.parent_to_joint_origin_transform);
        if (!std::isfinite(j.axis.x) || !std::isfinite(j.axis.y) || !std::isfinite(j.axis.z))
            fail("joint", j.name, "axis is not finite");
        if (j.limits && !(std::fabs(j.limits->lower) <= kMaxLimit_rad && std::fabs(j.limits->upper) <= kMaxLimit_rad))
            fail("joint", j.name,
                 "limit lower " + num(j.limits->lower) + " or upper " + num(j.limits->upper) +
                     " is outside [-1000, 1000] rad");
    }

    static constexpr double kMaxOffset_m = 100, kMaxMass_kg = 1000, kMaxInertia_kg_m2 = 1e4, kMaxLimit_rad = 1000;
    const std::string& file_;
    const std::string& xml_;
};

} // namespace

// P_n'(x) by the three-term recurrence; *p_n gets P_n(x).
static double legendre_slope(int n, double x, double* p_n)
{
    double p0 = 1, p1 = x;
    for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
    }
    *p_n = p1;
    return n * (x * p1 - p0) / (x * x - 1);
}

void gauss_legendre_01(int n, double* s, double* w)
{
    // Roots of P_n by Newton from the Chebyshev guess, mapped from [-1, 1] to [0, 1].
    for (int i = 0; i < n; ++i) {
        double x = std::cos(M_PI * (i + 0.75) / (n + 0.5));
        double p = 0;
        for (int it = 0; it < 100; ++it) {
            const double slope = legendre_slope(n, x, &p);
            const double step = p / slope;
            x -= step;
            if (std::fabs(step) < 1e-16) break;
        }
        const double dp = legendre_slope(n, x, &p); // at the converged root
        s[i] = 0.5 * (1 - x);                       // ascending in s
        w[i] = 1.0 / ((1 - x * x) * dp * dp);       // = (2 / ((1-x^2) P_n'^2)) / 2
    }
}

// The file's bytes, refused unless they are UTF-8 text (util/utf8.hpp: what TinyXML needs).
static std::string read_urdf_text(const std::string& urdf_path)
{
    std::string xml = util::read_regular<ConfigError>(urdf_path, util::kUrdf); // bounded: not /dev/zero
    const size_t at = util::utf8_invalid_at(xml);
    if (at != std::string::npos) {
        const size_t nl = xml.rfind('\n', at); // the last newline before the byte (which is none)
        const size_t line = 1 + size_t(std::count(xml.begin(), xml.begin() + long(at), '\n'));
        const size_t col = at - (nl == std::string::npos ? 0 : nl + 1) + 1;
        char what[96];
        std::snprintf(what, sizeof what, ":%zu:%zu: byte 0x%02X (offset %zu) is not UTF-8 text", line, col,
                      unsigned((unsigned char)xml[at]), at);
        throw ConfigError(urdf_path + what + "; a URDF must be UTF-8 without NUL bytes");
    }
    return xml;
}

ArmModel load_arm_model(const std::string& urdf_path, const ModelConfig& cfg)
{
    const std::string xml = read_urdf_text(urdf_path);
    urdf::ModelInterfaceSharedPtr urdf;
    std::string urdf_error;
    {
        std::lock_guard<std::mutex> lock(g_console_mutex);
        CaptureErrors capture;
        console_bridge::useOutputHandler(&capture);
        urdf = urdf::parseURDF(xml);
        console_bridge::restorePreviousOutputHandler();
        urdf_error = capture.first;
    }
    // urdfdom reports some errors and still returns a model: an inertia element that is not a
    // number ("nan") is logged and left 0. Any error it reports refuses the file.
    if (!urdf || !urdf_error.empty())
        throw ConfigError(urdf_path + ": not a valid URDF" + (urdf_error.empty() ? "" : ": " + urdf_error));
    UrdfNumbers(urdf_path, xml).check(*urdf);
    return Builder(urdf_path, cfg, *urdf).build();
}

} // namespace dexmon
