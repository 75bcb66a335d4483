#pragma once
// Robots of the dynamics tests, built with ModelBuilder, together with the raw description each
// was built from (so that a test can rebuild the same robot in another library, or find the point
// where a reaction's moment is taken, without reading the Model's internals), and their motions.
//
// Every robot here carries mass on every moving link; the spatial ones have full inertia tensors
// (products of inertia) and centres of mass off every axis.

#include "thesis_robot.hpp"

#include <mixedloop/mixedloop.hpp>

#include <cmath>
#include <string>
#include <vector>

namespace mixedloop {
namespace test {
namespace dyn {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

using Load = LoadTpl<double>;

/// One joint as the test wrote it: DH (thesis eq. 1) or origin / axis (URDF).
struct JointSpec {
  std::string name;
  JointType type = JointType::Revolute;
  std::string parent, child;
  bool dh = true;
  double a = 0, alpha = 0, theta = 0, s = 0;  // DH: A = Rz(theta) Tz(s) Tx(a) Rx(alpha), plus the variable
  Vector3 xyz = Vector3::Zero(), rpy = Vector3::Zero(), axis = Vector3::UnitZ();  // origin / axis
  Vector3 child_xyz = Vector3::Zero(), child_rpy = Vector3::Zero();             // child_origin
  Vector3 axis2 = Vector3::UnitX();  // a universal joint's second axis (after the first rotation)

  /// Origin of the joint frame fixed in the parent, in the parent's frame: where DESIGN.md puts
  /// the reference point of the reaction's moment (DH: Rz(theta) Tz(s) moves it to (0, 0, s);
  /// origin / axis: origin.xyz).
  Vector3 originInParent() const { return dh ? Vector3(0, 0, s) : xyz; }
  /// The joint axis in the parent's frame.
  Vector3 axisInParent() const
  {
    return dh ? Vector3::UnitZ() : Vector3(spatial::rpy(rpy.x(), rpy.y(), rpy.z()) * axis.normalized());
  }
};

struct LinkSpec {
  std::string name;
  Inertia inertia;
};

/// A robot under construction: the builder, and what was given to it; then the built Model, the
/// task driving `driven`, and the loads on it.
struct Robot {
  ModelBuilder builder;
  std::vector<LinkSpec> links;   // moving links, in the order added (model index = position + 1)
  std::vector<JointSpec> joints; // in the order added (= model.joints indices)
  std::vector<std::string> driven;
  struct LoadSpec {
    std::string link;
    Load load;
  };
  std::vector<LoadSpec> load_specs;
  Model model;
  Actuation task;
  std::vector<Load> loads;

  /// A load on the named link (point in its frame; force and moment in the base frame, or in the
  /// link's frame when `in_link_frame`).
  void load(const std::string& link, const Vector3& point, const Vector3& force, const Vector3& moment,
            bool in_link_frame = false)
  {
    Load l;
    l.point = point;
    l.force = force;
    l.moment = moment;
    l.in_link_frame = in_link_frame;
    load_specs.push_back({link, l});
  }

  void link(const std::string& name, const Inertia& in)
  {
    builder.addLink(name, in);
    links.push_back({name, in});
  }
  void dh(const std::string& name, JointType type, const std::string& parent, const std::string& child,
          double a, double alpha, double theta = 0, double s = 0)
  {
    JointSpec j;
    j.name = name;
    j.type = type;
    j.parent = parent;
    j.child = child;
    j.dh = true;
    j.a = a;
    j.alpha = alpha;
    j.theta = theta;
    j.s = s;
    const auto pl = dhPlacement(a, alpha, theta, s);
    builder.addJoint(name, type, parent, child, pl.first, pl.second);
    joints.push_back(j);
  }
  void originAxis(const std::string& name, JointType type, const std::string& parent,
                  const std::string& child, const Vector3& xyz, const Vector3& rpy, const Vector3& axis,
                  const Vector3& child_xyz = Vector3::Zero(), const Vector3& child_rpy = Vector3::Zero(),
                  const Vector3& axis2 = Vector3::UnitX())
  {
    JointSpec j;
    j.name = name;
    j.type = type;
    j.parent = parent;
    j.child = child;
    j.dh = false;
    j.xyz = xyz;
    j.rpy = rpy;
    j.axis = axis;
    j.child_xyz = child_xyz;
    j.child_rpy = child_rpy;
    j.axis2 = axis2;
    const auto pl = originAxisPlacement(xyzRpy(xyz, rpy), axis, xyzRpy(child_xyz, child_rpy));
    builder.addJoint(name, type, parent, child, pl.first, pl.second, secondAxisInJointFrame(axis, axis2));
    joints.push_back(j);
  }
  void build()
  {
    model = builder.build();
    task = makeActuation(model, driven);
    loads.clear();
    for (const auto& s : load_specs) {
      loads.push_back(s.load);
      loads.back().link = model.findLink(s.link);
    }
    checkLoads(model, loads);
  }

  int var(const std::string& joint, bool s = false) const
  {
    const auto& j = model.joints[static_cast<std::size_t>(model.findJoint(joint))];
    return s ? j.var_s : j.var_theta;
  }
};

/// The prescribed motion of a run and the step-1 estimates of the unknowns.
struct Run {
  std::vector<DrivenMotion> driven;
  VectorX q_start;
  int steps = 1;
};

inline Inertia inertia(double m, const Vector3& com, double ixx, double iyy, double izz, double ixy = 0,
                       double ixz = 0, double iyz = 0)
{
  Inertia in;
  in.mass = m;
  in.com = com;
  in.inertia << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
  return in;
}

// ---------------------------------------------------------------------------------------------
// Open chains.

/// A 6-joint spatial arm: DH joints with twist, offset and link length, origin / axis joints with
/// rotated origins, tilted axes and a child_origin, one prismatic joint; full inertia tensors and
/// off-axis centres of mass on every link.
inline Robot spatialArm()
{
  Robot r;
  r.link("L1", inertia(3.2, Vector3(-0.05, 0.12, 0.03), 0.061, 0.052, 0.031, 0.004, -0.003, 0.002));
  r.link("L2", inertia(2.7, Vector3(-0.31, 0.02, -0.04), 0.018, 0.094, 0.089, -0.006, 0.005, 0.001));
  r.link("L3", inertia(1.9, Vector3(0.04, -0.07, 0.11), 0.027, 0.021, 0.012, 0.002, 0.003, -0.004));
  r.link("L4", inertia(1.4, Vector3(0.02, 0.03, -0.15), 0.011, 0.013, 0.006, -0.001, 0.0015, 0.002));
  r.link("L5", inertia(0.9, Vector3(-0.06, 0.01, 0.04), 0.004, 0.005, 0.003, 0.0005, -0.0007, 0.0004));
  r.link("L6", inertia(0.6, Vector3(-0.08, 0.02, 0.01), 0.002, 0.003, 0.0025, 0.0003, 0.0002, -0.0004));
  r.dh("J1", JointType::Revolute, "ground", "L1", 0.10, kPi / 2 - 0.1, 0.3, 0.40);
  r.dh("J2", JointType::Revolute, "L1", "L2", 0.70, 0.2, -0.4, 0.05);
  r.originAxis("J3", JointType::Prismatic, "L2", "L3", Vector3(0.1, 0.2, -0.05), Vector3(0.3, -0.2, 0.5),
               Vector3(0.2, 1.0, 0.3), Vector3(0.05, -0.1, 0.2), Vector3(0.1, 0.2, -0.3));
  r.dh("J4", JointType::Revolute, "L3", "L4", 0.05, -kPi / 2 + 0.1, 0.2, 0.60);
  r.originAxis("J5", JointType::Revolute, "L4", "L5", Vector3(0.0, 0.15, 0.1), Vector3(-0.4, 0.3, 0.2),
               Vector3(1.0, -0.5, 0.2));
  r.dh("J6", JointType::Revolute, "L5", "L6", 0.20, 0.7, 0.0, 0.10);
  r.driven = {"J1", "J2", "J3", "J4", "J5", "J6"};
  r.builder.setGravity(Vector3(0.3, -0.2, -9.81));
  return r;
}

/// Links 6, 7, 8 of the thesis's robot (Appendix B) as an open chain on a fixed base: mass 10,
/// centre of mass (-2, 0, 0) in the distal frame, Izz 1, 1, 0, gravity (0, +32.2, 0) (inch lengths).
inline Robot thesisOpenChain()
{
  Robot r;
  Inertia in = inertia(10, Vector3(-2, 0, 0), 0, 0, 1);
  Inertia in8 = inertia(10, Vector3(-2, 0, 0), 0, 0, 0);
  r.link("6", in);
  r.link("7", in);
  r.link("8", in8);
  r.dh("6", JointType::Revolute, "ground", "6", 3.45, 0);
  r.dh("7", JointType::Revolute, "6", "7", 2.00, 0);
  r.dh("8", JointType::Revolute, "7", "8", 2.50, 0);
  r.driven = {"6", "7", "8"};
  r.builder.setGravity(Vector3(0, 32.2, 0));
  return r;
}

// ---------------------------------------------------------------------------------------------
// The thesis's robot (Appendix B, reference/appendix_b/README.md): a five-bar whose "ground" is
// link 1, driven by joints 2 and 11, carrying the open chain 6, 7, 8 at joint 6.

/// The mechanism of thesis_robot.hpp (inertial data as in data/kulkarni1985/config.json), with
/// the specs of every joint recorded.
inline Robot thesisRobot()
{
  Robot r;
  for (const auto& n : thesisLinkNames()) r.link(n, thesisInertia<double>(n));
  for (const auto& j : thesisJointSpecs()) r.dh(j.name, j.type, j.parent, j.child, j.a, 0);
  r.driven = thesisDrivenJoints();
  r.builder.setGravity(thesisGravity());
  return r;
}

/// The thesis's five steps (appendix_b/README.md): positions in degrees, rates in rad/s, no
/// accelerations; estimates of the loop unknowns within 20 degrees.
inline Run thesisRun(const Robot& r)
{
  Run run;
  run.steps = 5;
  auto add = [&](const char* j, double p, double inc, double v) {
    run.driven.push_back({r.var(j), p * kDeg, inc * kDeg, v, 0.0});
  };
  add("1", 160, 2, 10);
  add("2", 80, 1, 5);
  add("11", 88, 1.1, 1);
  add("6", 40, 0.5, 6);
  add("7", 64, 0.8, -4.5);
  add("8", 72, 0.9, 5);
  run.q_start = VectorX::Zero(r.model.nv());
  run.q_start[r.var("3")] = -5 * kDeg;
  run.q_start[r.var("4")] = 130 * kDeg;
  run.q_start[r.var("10")] = 60 * kDeg;
  return run;
}

// ---------------------------------------------------------------------------------------------
// Planar mechanisms, described in absolute terms for the hand-derived Newton-Euler systems.
//
// Each moving body has a "hand frame" at its first pin with x along the line to its second pin;
// centres of mass and loads are given there. The library's link frames differ (DH puts them at the
// distal pin); the builders convert.

/// Four-bar A (crank pivot, origin) - B - C - D (rocker pivot, (d, 0)), crank AB = r1, coupler
/// BC = r2, rocker DC = r3. Hand frames: crank at A along AB, coupler at B along BC, rocker at D
/// along DC.
struct FourBar {
  double r1 = 1.0, r2 = 3.0, r3 = 2.5, d = 3.0;
  double m[3] = {2.0, 5.0, 3.5};
  Vector3 g[3] = {Vector3(0.4, 0.1, 0), Vector3(1.6, -0.3, 0), Vector3(1.1, 0.2, 0)};  // hand frames
  double izz[3] = {0.3, 4.1, 2.2};
  Vector3 gravity = Vector3(0, -9.81, 0);
  // A load on the coupler: force and moment in the base frame, at a point of its hand frame.
  Vector3 load_point = Vector3(2.2, 0.5, 0);
  Vector3 load_force = Vector3(15.0, -40.0, 0);
  double load_moment = 6.0;
  // A load on the rocker given in the rocker's library link frame (in_link_frame).
  Vector3 rocker_load_point_lib = Vector3(0.5, -0.2, 0);  // library frame of the rocker
  Vector3 rocker_load_force_lib = Vector3(-8.0, 3.0, 0);
  double rocker_load_moment = -2.5;
  int branch = +1;  // C on the left (+1) or right (-1) of the line B -> D
};

/// `cut_at_ground`: joints A, B, C are DH tree joints and the loop is closed by D from the rocker
/// to the ground (origin / axis, child_origin at (d, 0, 0)); otherwise A, B and D are tree joints
/// (D by origin / axis from the ground) and the loop is closed by C from the coupler to the rocker.
inline Robot fourBarRobot(const FourBar& fb, bool cut_at_ground)
{
  Robot r;
  // Library frames: crank at B along AB; coupler at C along BC; rocker at D along CD (DH, cut at
  // ground: a half turn from the hand frame) or along DC (origin / axis).
  const Vector3 gc = fb.g[0] - Vector3(fb.r1, 0, 0);
  const Vector3 gk = fb.g[1] - Vector3(fb.r2, 0, 0);
  const Vector3 gr = cut_at_ground ? Vector3(-fb.g[2].x(), -fb.g[2].y(), 0) : fb.g[2];
  // In-plane products of inertia and in-plane moments do not enter planar dynamics (Ixz = Iyz = 0).
  r.link("crank", inertia(fb.m[0], gc, 0.05, 0.07, fb.izz[0], 0.01));
  r.link("coupler", inertia(fb.m[1], gk, 0.2, 1.3, fb.izz[1], -0.05));
  r.link("rocker", inertia(fb.m[2], gr, 0.1, 0.9, fb.izz[2], 0.02));
  r.dh("A", JointType::Revolute, "ground", "crank", fb.r1, 0);
  r.dh("B", JointType::Revolute, "crank", "coupler", fb.r2, 0);
  if (cut_at_ground) {
    r.dh("C", JointType::Revolute, "coupler", "rocker", fb.r3, 0);
    r.originAxis("D", JointType::Revolute, "rocker", "ground", Vector3::Zero(), Vector3::Zero(),
                 Vector3::UnitZ(), Vector3(fb.d, 0, 0));
  } else {
    r.originAxis("D", JointType::Revolute, "ground", "rocker", Vector3(fb.d, 0, 0), Vector3::Zero(),
                 Vector3::UnitZ());
    r.originAxis("C", JointType::Revolute, "coupler", "rocker", Vector3::Zero(), Vector3::Zero(),
                 Vector3::UnitZ(), Vector3(fb.r3, 0, 0));
  }
  r.driven = {"A"};
  r.builder.setGravity(fb.gravity);
  const Vector3 lp = fb.load_point - Vector3(fb.r2, 0, 0);
  r.load("coupler", lp, fb.load_force, Vector3(0, 0, fb.load_moment));
  r.load("rocker", fb.rocker_load_point_lib, fb.rocker_load_force_lib,
                    Vector3(0, 0, fb.rocker_load_moment), true);
  return r;
}

/// Slider-crank: crank A (origin) - B, rod B - C, slider at C on the line y = e, sliding along x.
/// Hand frames: crank at A along AB, rod at B along BC, slider at C with the base's axes.
struct SliderCrank {
  double r = 1.2, l = 3.5, e = 0.4;
  double m[3] = {1.5, 2.5, 4.0};
  Vector3 g[3] = {Vector3(0.5, -0.08, 0), Vector3(1.4, 0.12, 0), Vector3(0.3, -0.25, 0)};
  double izz[3] = {0.25, 2.6, 0.8};
  Vector3 gravity = Vector3(0, -9.81, 0);
  // A load on the slider (base frame; e.g. gas pressure), at a point of its frame.
  Vector3 load_point = Vector3(0.6, 0.3, 0);
  Vector3 load_force = Vector3(-120.0, 25.0, 0);
  double load_moment = 4.0;
};

/// Tree: A (DH) ground -> crank, B (DH) crank -> rod, P (prismatic, origin (0, e, 0), axis x)
/// ground -> slider; the loop is closed by the revolute C from the rod to the slider.
inline Robot sliderCrankRobot(const SliderCrank& sc)
{
  Robot r;
  r.link("crank", inertia(sc.m[0], sc.g[0] - Vector3(sc.r, 0, 0), 0.02, 0.1, sc.izz[0], 0.01));
  r.link("rod", inertia(sc.m[1], sc.g[1] - Vector3(sc.l, 0, 0), 0.05, 1.2, sc.izz[1], -0.03));
  r.link("slider", inertia(sc.m[2], sc.g[2], 0.3, 0.4, sc.izz[2], 0.05));
  r.dh("A", JointType::Revolute, "ground", "crank", sc.r, 0);
  r.dh("B", JointType::Revolute, "crank", "rod", sc.l, 0);
  r.originAxis("P", JointType::Prismatic, "ground", "slider", Vector3(0, sc.e, 0), Vector3::Zero(),
               Vector3::UnitX());
  r.originAxis("C", JointType::Revolute, "rod", "slider", Vector3::Zero(), Vector3::Zero(), Vector3::UnitZ());
  r.driven = {"A"};
  r.builder.setGravity(sc.gravity);
  r.load("slider", sc.load_point, sc.load_force, Vector3(0, 0, sc.load_moment));
  return r;
}

/// A crank drive (angle on step 1, increment, rate, acceleration) and step-1 estimates of the
/// loop's unknowns from the position closed form, a few degrees off.
inline Run fourBarRun(const Robot& r, const FourBar& fb, bool cut_at_ground, int steps)
{
  Run run;
  run.steps = steps;
  const double phi = 20 * kDeg;
  run.driven.push_back({r.var("A"), phi, 20 * kDeg, 3.0, 2.0});
  const Vector3 B(fb.r1 * std::cos(phi), fb.r1 * std::sin(phi), 0), D(fb.d, 0, 0);
  const Vector3 bd = D - B;
  const double L = bd.norm();
  const double x = (fb.r2 * fb.r2 - fb.r3 * fb.r3 + L * L) / (2 * L);
  const double h = std::sqrt(fb.r2 * fb.r2 - x * x);
  const Vector3 C = B + x * bd / L + fb.branch * h * Vector3(-bd.y(), bd.x(), 0) / L;
  const double p2 = std::atan2((C - B).y(), (C - B).x()), p3 = std::atan2((C - D).y(), (C - D).x());
  run.q_start = VectorX::Zero(r.model.nv());
  run.q_start[r.var("B")] = p2 - phi + 0.05;
  if (cut_at_ground) {
    run.q_start[r.var("C")] = p3 + kPi - p2 - 0.04;
    run.q_start[r.var("D")] = -(p3 + kPi) + 0.03;
  } else {
    run.q_start[r.var("D")] = p3 - 0.04;
    run.q_start[r.var("C")] = p3 - p2 + 0.03;
  }
  return run;
}

inline Run sliderCrankRun(const Robot& r, const SliderCrank& sc, int steps)
{
  Run run;
  run.steps = steps;
  const double phi = 30 * kDeg;
  run.driven.push_back({r.var("A"), phi, 25 * kDeg, 3.0, -2.0});
  const double bx = sc.r * std::cos(phi), by = sc.r * std::sin(phi);
  const double cx = bx + std::sqrt(sc.l * sc.l - (sc.e - by) * (sc.e - by));
  const double psi = std::atan2(sc.e - by, cx - bx);
  run.q_start = VectorX::Zero(r.model.nv());
  run.q_start[r.var("B")] = psi - phi + 0.05;
  run.q_start[r.var("P", true)] = cx - 0.1;
  run.q_start[r.var("C")] = -psi + 0.04;
  return run;
}

// ---------------------------------------------------------------------------------------------
// A spatial 7R loop: seven revolute joints with axes in general directions (mobility 1, statically
// determinate: six passive joints hold the six components of the cut joint's wrench).

/// At the reference configuration (q = 0) every link frame coincides with the base frame, so that
/// each joint's origin and child_origin are the same pose: the loop is closed at q = 0 whatever
/// the poses. Tree: ground - R1 - L1 - R2 - L2 - R3 - L3 and ground - R7 - L6 - R6 - L5 - R5 - L4;
/// R4 from L3 to L4 closes the loop.
inline Robot spatial7R()
{
  Robot r;
  r.link("L1", inertia(1.3, Vector3(0.12, -0.05, 0.31), 0.021, 0.034, 0.017, 0.003, -0.002, 0.004));
  r.link("L2", inertia(0.9, Vector3(0.42, 0.18, 0.25), 0.012, 0.009, 0.015, -0.002, 0.001, 0.0015));
  r.link("L3", inertia(1.1, Vector3(0.61, 0.33, 0.05), 0.014, 0.019, 0.011, 0.0025, 0.002, -0.001));
  r.link("L4", inertia(0.8, Vector3(0.55, 0.62, -0.12), 0.008, 0.007, 0.01, -0.001, -0.0012, 0.0009));
  r.link("L5", inertia(1.6, Vector3(0.21, 0.71, -0.2), 0.03, 0.022, 0.027, 0.004, 0.003, -0.002));
  r.link("L6", inertia(1.0, Vector3(-0.05, 0.38, -0.1), 0.011, 0.016, 0.013, 0.001, -0.002, 0.0007));
  struct Pose {
    const char* name;
    const char* parent;
    const char* child;
    Vector3 xyz, rpy, axis;  // axis in the joint frame
  };
  const Pose poses[7] = {
      {"R1", "ground", "L1", Vector3(0.0, 0.0, 0.0), Vector3(0.1, -0.2, 0.3), Vector3(0.1, 0.2, 1.0)},
      {"R2", "L1", "L2", Vector3(0.3, -0.1, 0.5), Vector3(0.4, 0.1, -0.2), Vector3(1.0, 0.3, -0.2)},
      {"R3", "L2", "L3", Vector3(0.7, 0.3, 0.4), Vector3(-0.3, 0.5, 0.1), Vector3(-0.2, 1.0, 0.4)},
      {"R5", "L5", "L4", Vector3(0.4, 0.9, -0.1), Vector3(0.6, 0.2, -0.4), Vector3(0.5, -0.3, 1.0)},
      {"R6", "L6", "L5", Vector3(0.1, 0.7, -0.3), Vector3(-0.1, -0.3, 0.2), Vector3(1.0, 0.6, 0.3)},
      {"R7", "ground", "L6", Vector3(-0.2, 0.4, 0.0), Vector3(0.2, 0.2, 0.6), Vector3(0.3, -1.0, 0.2)},
      {"R4", "L3", "L4", Vector3(0.8, 0.7, 0.1), Vector3(0.3, -0.4, 0.5), Vector3(0.7, 0.2, 0.6)},
  };
  for (const Pose& p : poses)
    r.originAxis(p.name, JointType::Revolute, p.parent, p.child, p.xyz, p.rpy, p.axis, p.xyz, p.rpy);
  r.driven = {"R1"};
  r.builder.setGravity(Vector3(0.5, -9.81, 0.8));
  r.load("L3", Vector3(0.7, 0.4, 0.1), Vector3(3.0, -2.0, 5.0), Vector3(0.4, 0.2, -0.3));
  r.load("L5", Vector3(0.2, 0.1, -0.1), Vector3(-1.0, 4.0, 2.0), Vector3(-0.2, 0.5, 0.1), true);
  return r;
}

inline Run spatial7RRun(const Robot& r)
{
  Run run;
  run.steps = 8;
  run.driven.push_back({r.var("R1"), 0.0, 0.03, 1.7, -2.3});
  run.q_start = VectorX::Zero(r.model.nv());
  return run;
}

/// A spatial RCCC loop: a driven revolute joint and three passive cylindrical joints (angle and
/// slide each) on axes in general directions, built like spatial7R (closed at q = 0): ground - R1 -
/// L1 - C2 - L2 - C3 - L3, and C4 from L3 to the ground closes the loop. Statically determinate.
inline Robot spatialRccc()
{
  Robot r;
  r.link("L1", inertia(1.2, Vector3(0.2, 0.1, 0.3), 0.02, 0.03, 0.015, 0.002, -0.003, 0.001));
  r.link("L2", inertia(0.7, Vector3(0.5, 0.4, 0.1), 0.01, 0.008, 0.012, -0.001, 0.002, 0.0015));
  r.link("L3", inertia(0.9, Vector3(0.3, 0.6, -0.2), 0.015, 0.011, 0.009, 0.001, 0.001, -0.002));
  r.originAxis("R1", JointType::Revolute, "ground", "L1", Vector3(0, 0, 0), Vector3(0.2, 0.1, -0.1),
               Vector3(0.1, -0.2, 1.0), Vector3(0, 0, 0), Vector3(0.2, 0.1, -0.1));
  r.originAxis("C2", JointType::Cylindrical, "L1", "L2", Vector3(0.4, 0.1, 0.5), Vector3(-0.3, 0.2, 0.4),
               Vector3(1.0, 0.2, 0.3), Vector3(0.4, 0.1, 0.5), Vector3(-0.3, 0.2, 0.4));
  r.originAxis("C3", JointType::Cylindrical, "L2", "L3", Vector3(0.6, 0.7, 0.2), Vector3(0.1, -0.5, 0.3),
               Vector3(-0.3, 1.0, 0.5), Vector3(0.6, 0.7, 0.2), Vector3(0.1, -0.5, 0.3));
  r.originAxis("C4", JointType::Cylindrical, "L3", "ground", Vector3(0.1, 0.8, -0.3), Vector3(0.5, 0.3, -0.2),
               Vector3(0.4, -0.3, 1.0), Vector3(0.1, 0.8, -0.3), Vector3(0.5, 0.3, -0.2));
  r.driven = {"R1"};
  r.builder.setGravity(Vector3(0.0, 0.0, -9.81));
  r.load("L2", Vector3(0.3, 0.2, 0.1), Vector3(2.0, 1.0, -3.0), Vector3(0.1, -0.2, 0.3));
  return r;
}

inline Run spatialRcccRun(const Robot& r)
{
  Run run;
  run.steps = 8;
  run.driven.push_back({r.var("R1"), 0.0, 0.04, 1.3, 1.1});
  run.q_start = VectorX::Zero(r.model.nv());
  return run;
}

/// An RSUR spatial four-bar: crank A0-A on a revolute joint about ground z through A0 = 0
/// (driven), a coupler A-B with a spherical joint at A and a universal joint at B (first axis
/// fixed in the coupler, across it; second in the rocker), a rocker B-B0 on a revolute joint about
/// ground x through B0. Its input-output equation is the RSSR's, |B - A| = b (RsurGeometry), the
/// universal joint taking away the coupler's spin about AB. Built closed at q = 0 in the design
/// pose (crank angle 0, rocker angle phi0). Cut at the rocker's revolute joint, or at the
/// universal joint (then the rocker hangs from the ground in the tree).
struct RsurGeometry {
  double a = 0.3, c = 0.6;
  Vector3 b0 = Vector3(0.1, 1.0, 0.5);
  double phi0 = -100 * kDeg;
  /// The rocker pin at rocker angle phi: B = B0 + c (0, cos phi, sin phi).
  Vector3 rockerPin(double phi) const { return b0 + c * Vector3(0, std::cos(phi), std::sin(phi)); }
  Vector3 crankPin(double theta) const { return a * Vector3(std::cos(theta), std::sin(theta), 0); }
  double coupler() const { return (rockerPin(phi0) - crankPin(0)).norm(); }
  /// The coupler's orientation in the design pose: x along A-B.
  Matrix3 couplerRotation() const
  {
    const Vector3 ab = (rockerPin(phi0) - crankPin(0)).normalized();
    return Eigen::Quaterniond::FromTwoVectors(Vector3::UnitX(), ab).toRotationMatrix();
  }
};

/// With `spherical_at_b`, the RSSR: a spherical joint at B instead of the universal joint, and
/// the coupler a thin rod (its mass on A-B, no moment of inertia about it), which spins about AB
/// without moving anything else (an idle spin, held by the solver).
inline Robot rsurRobot(bool cut_at_universal, bool spherical_at_b = false)
{
  const RsurGeometry g;
  const double b = g.coupler();
  const Matrix3 rc = g.couplerRotation();
  const Vector3 ypr = rc.eulerAngles(2, 1, 0);  // rc = Rz(yaw) Ry(pitch) Rx(roll)
  const Vector3 rpy_c(ypr[2], ypr[1], ypr[0]);
  const Vector3 pin_b = g.rockerPin(g.phi0);
  const Vector3 p_r = rc.transpose() * (g.b0 - pin_b);  // B0 in the rocker's frame (at B)
  const Vector3 u_r = rc.transpose() * Vector3::UnitX();  // the rocker's axis in its frame
  Robot r;
  r.link("crank", inertia(0.8, Vector3(0.15, 0.02, 0.01), 0.002, 0.01, 0.011, 0.0003, -0.0002, 0.0001));
  if (spherical_at_b)
    r.link("coupler", inertia(1.5, Vector3(0.45, 0, 0), 0, 0.09, 0.09));
  else
    r.link("coupler", inertia(1.5, Vector3(0.45, 0.03, -0.02), 0.004, 0.09, 0.092, 0.001, 0.0005, -0.0004));
  const JointType at_b = spherical_at_b ? JointType::Spherical : JointType::Universal;
  r.link("rocker", inertia(1.1, Vector3(0.01, 0.2, -0.05), 0.03, 0.01, 0.031, -0.0006, 0.0002, 0.0009));
  const Vector3 zero = Vector3::Zero();
  r.originAxis("j1", JointType::Revolute, "ground", "crank", zero, zero, Vector3::UnitZ());
  r.originAxis("j2", JointType::Spherical, "crank", "coupler", Vector3(g.a, 0, 0), rpy_c, Vector3::UnitZ());
  if (cut_at_universal) {
    r.originAxis("j4", JointType::Revolute, "ground", "rocker", g.b0, rpy_c, u_r, p_r, zero);
    r.originAxis("j3", at_b, "coupler", "rocker", Vector3(b, 0, 0), zero, Vector3::UnitY(), zero,
                 zero, Vector3::UnitZ());
  } else {
    r.originAxis("j3", at_b, "coupler", "rocker", Vector3(b, 0, 0), zero, Vector3::UnitY(), zero,
                 zero, Vector3::UnitZ());
    r.originAxis("j4", JointType::Revolute, "rocker", "ground", p_r, zero, u_r, g.b0, rpy_c);
  }
  r.driven = {"j1"};
  r.builder.setGravity(Vector3(0.0, 0.0, -9.81));
  if (spherical_at_b)  // a force through the rod's axis: two balls carry no moment about it
    r.load("coupler", Vector3(0.5, 0, 0), Vector3(1.0, -2.0, 3.0), Vector3::Zero());
  else
    r.load("coupler", Vector3(0.5, 0.02, 0.01), Vector3(1.0, -2.0, 3.0), Vector3(0.2, 0.1, -0.3));
  return r;
}

/// A full turn of the crank in 24 steps of 15 degrees from the design pose.
inline Run rsurRun(const Robot& r)
{
  Run run;
  run.steps = 25;
  run.driven.push_back({r.var("j1"), 0.0, 15 * kDeg, 1.3, 1.1});
  run.q_start = VectorX::Zero(r.model.nv());
  return run;
}

/// Runs one step's kinematics (driven state of `step`, warm start from q); false on failure.
inline bool runKinematics(const Robot& r, const Run& run, int step, Data& data, VectorX& q, VectorX& qd,
                          VectorX& qdd, const SolverSettings& settings = {})
{
  setDrivenState(run.driven, step, q, qd, qdd);
  const auto res = analyzeKinematics(r.model, r.task, data, q, qd, qdd, settings);
  return static_cast<bool>(res);
}

}  // namespace dyn
}  // namespace test
}  // namespace mixedloop
