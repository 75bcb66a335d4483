#pragma once
// Parallel robots and a rod-driven leg whose loops close through spherical joints, built with
// ModelBuilder (dynamics_models.hpp's Robot), each closed at q = 0 in its design pose:
// - a 6-UPS and a 6-SPS Gough-Stewart platform (leg lengths driven; the SPS legs spin idly);
// - a delta robot (three motors driven, three parallelograms of balls: six idle rod spins);
// - a leg whose knee is driven through an S-S rod, with its balls `spherical` or built from three
//   revolute joints with massless links (the spin of the rod at its first ball then driven at 0).
// Leg parts and rods are thin (their mass on the line through their balls, no moment of inertia
// about it), so that two balls can balance them: no joint carries a moment about a rod's axis.

#include "dynamics_models.hpp"

#include <array>
#include <cmath>
#include <string>

namespace mixedloop {
namespace test {
namespace dyn {

/// A thin rod's inertia: its mass m at `com` on the line `dir`, a moment of inertia
/// m length^2 / 12 about every axis normal to the line and none about it.
inline Inertia thinRod(double m, const Vector3& com, const Vector3& dir, double length)
{
  Inertia in;
  in.mass = m;
  in.com = com;
  const Vector3 u = dir.normalized();
  in.inertia = m * length * length / 12.0 * (Matrix3::Identity() - u * u.transpose());
  return in;
}

/// Roll, pitch, yaw of a rotation (R = Rz(yaw) Ry(pitch) Rx(roll)).
inline Vector3 rpyOf(const Matrix3& r)
{
  const Vector3 ypr = r.eulerAngles(2, 1, 0);
  return {ypr[2], ypr[1], ypr[0]};
}

// ---------------------------------------------------------------------------------------------
// Gough-Stewart platform
// ---------------------------------------------------------------------------------------------

/// Six legs from base points b_i (radius 1, in pairs at 120 k +- 15 deg) to platform points p_i
/// (radius 0.5, at 60 + 120 k -+ 15 deg, so that the legs cross), the platform's frame at
/// (0, 0, 0.9) in the design pose. Leg i: a universal (UPS) or spherical (SPS) joint at b_i, a
/// cylinder, a driven prismatic joint along the leg, a piston, a spherical joint at p_i.
struct StewartGeometry {
  static constexpr int kLegs = 6;
  double base_radius = 1.0, platform_radius = 0.5, height = 0.9;
  Vector3 base(int i) const
  {
    const double a = (120.0 * (i / 2) + (i % 2 == 0 ? -15.0 : 15.0)) * kDeg;
    return base_radius * Vector3(std::cos(a), std::sin(a), 0);
  }
  /// p_i in the platform's frame.
  Vector3 platformPoint(int i) const
  {
    const double a = (120.0 * (i / 2) + (i % 2 == 0 ? -45.0 : 45.0)) * kDeg;
    return platform_radius * Vector3(std::cos(a), std::sin(a), 0);
  }
  Vector3 home() const { return Vector3(0, 0, height); }
  Vector3 legVector(int i) const { return home() + platformPoint(i) - base(i); }
  double homeLength(int i) const { return legVector(i).norm(); }
};

inline Robot stewartRobot(bool spherical_base)
{
  const StewartGeometry g;
  Robot r;
  const Vector3 zero = Vector3::Zero();
  for (int i = 0; i < StewartGeometry::kLegs; ++i) {
    const std::string n = std::to_string(i + 1);
    const Vector3 w = g.legVector(i).normalized();
    const double l0 = g.homeLength(i);
    r.link("cylinder" + n, thinRod(1.2, 0.25 * w, w, 0.5));
    r.link("piston" + n, thinRod(0.8, (l0 - 0.25) * w, w, 0.5));
    const Vector3 a1 = Vector3::UnitZ().cross(w).normalized(), a2 = w.cross(a1);
    r.originAxis("base" + n, spherical_base ? JointType::Spherical : JointType::Universal, "ground", "cylinder" + n,
                 g.base(i), zero, spherical_base ? Vector3(Vector3::UnitZ()) : a1, zero, zero, a2);
    r.originAxis("leg" + n, JointType::Prismatic, "cylinder" + n, "piston" + n, zero, zero, w);
    r.driven.push_back("leg" + n);
  }
  r.link("platform", inertia(6.0, Vector3(0.01, -0.02, 0.05), 0.40, 0.38, 0.70, 0.01, -0.02, 0.015));
  for (int i = 0; i < StewartGeometry::kLegs; ++i) {
    const std::string n = std::to_string(i + 1);
    r.originAxis("top" + n, JointType::Spherical, "piston" + n, "platform", g.homeLength(i) * g.legVector(i).normalized(),
                 zero, Vector3::UnitZ(), g.platformPoint(i), zero);
  }
  r.builder.setGravity(Vector3(0.0, 0.0, -9.81));
  return r;
}

/// A platform motion with an analytic derivative: centre c(t) = home + sines, rotation
/// exp(phi(t) k) about a fixed tilted axis k.
struct PlatformMotion {
  Vector3 c, cd, cdd;  // centre
  Matrix3 rot;
  Vector3 w, wd;  // angular velocity and acceleration
};

inline PlatformMotion platformMotion(const StewartGeometry& g, double t)
{
  PlatformMotion m;
  m.c = g.home() + Vector3(0.05 * std::sin(1.1 * t), 0.04 * std::sin(0.7 * t + 0.3), 0.06 * std::sin(0.9 * t));
  m.cd = Vector3(0.055 * std::cos(1.1 * t), 0.028 * std::cos(0.7 * t + 0.3), 0.054 * std::cos(0.9 * t));
  m.cdd = Vector3(-0.0605 * std::sin(1.1 * t), -0.0196 * std::sin(0.7 * t + 0.3), -0.0486 * std::sin(0.9 * t));
  const Vector3 k = Vector3(0.3, -0.5, 1.0).normalized();
  const double phi = 0.15 * std::sin(0.8 * t), phid = 0.12 * std::cos(0.8 * t), phidd = -0.096 * std::sin(0.8 * t);
  m.rot = Eigen::AngleAxisd(phi, k).toRotationMatrix();
  m.w = k * phid;
  m.wd = k * phidd;
  return m;
}

/// The leg lengths of a platform motion and their rates (the inverse kinematics, closed form):
/// d = c + R p - b, l = |d|, l' = d . d' / l, l'' = (d' . d' + d . d'' - l'^2) / l.
struct LegState {
  std::array<double, 6> l, ld, ldd;
};

inline LegState legLengths(const StewartGeometry& g, const PlatformMotion& m)
{
  LegState s;
  for (int i = 0; i < StewartGeometry::kLegs; ++i) {
    const Vector3 rp = m.rot * g.platformPoint(i);
    const Vector3 d = m.c + rp - g.base(i);
    const Vector3 dd = m.cd + m.w.cross(rp);
    const Vector3 ddd = m.cdd + m.wd.cross(rp) + m.w.cross(m.w.cross(rp));
    const double l = d.norm(), ld = d.dot(dd) / l;
    s.l[static_cast<std::size_t>(i)] = l;
    s.ld[static_cast<std::size_t>(i)] = ld;
    s.ldd[static_cast<std::size_t>(i)] = (dd.dot(dd) + d.dot(ddd) - ld * ld) / l;
  }
  return s;
}

/// Legs extending and retracting at different rates from the design pose (for the balance tests).
inline Run stewartRun(const Robot& r)
{
  Run run;
  run.steps = 10;
  const std::array<double, 6> inc = {0.010, -0.008, 0.012, 0.004, -0.006, 0.009};
  for (int i = 0; i < 6; ++i) {
    const double k = inc[static_cast<std::size_t>(i)];
    run.driven.push_back({r.var("leg" + std::to_string(i + 1), true), 0.0, k, 4 * k, -0.5 + 0.2 * i});
  }
  run.q_start = VectorX::Zero(r.model.nv());
  return run;
}

// ---------------------------------------------------------------------------------------------
// Delta robot
// ---------------------------------------------------------------------------------------------

/// Three legs at 0, 120, 240 deg about ground z: a motor at b_i = R_b r_i turning an arm of
/// length L1 about the tangent t_i (angle theta below the horizontal, theta0 in the design pose),
/// and a parallelogram of two rods of length L2, w apart along t_i, with balls at both ends, to
/// the platform's points R_p r_i +- (w / 2) t_i. The platform only translates.
struct DeltaGeometry {
  double base_radius = 0.2, platform_radius = 0.05, arm = 0.25, rod = 0.6, width = 0.08;
  double theta0 = 20 * kDeg;
  static Vector3 radial(int i) { return Vector3(std::cos(i * 120 * kDeg), std::sin(i * 120 * kDeg), 0); }
  static Vector3 tangent(int i) { return Vector3(-std::sin(i * 120 * kDeg), std::cos(i * 120 * kDeg), 0); }
  Vector3 armDirection(int i, double theta) const { return std::cos(theta) * radial(i) - std::sin(theta) * Vector3::UnitZ(); }
  /// The elbow (the middle of the parallelogram's upper side) at motor angle theta.
  Vector3 elbow(int i, double theta) const { return base_radius * radial(i) + arm * armDirection(i, theta); }
  /// The platform's centre in the design pose, (0, 0, -z0).
  Vector3 home() const
  {
    const double h = base_radius + arm * std::cos(theta0) - platform_radius;
    return Vector3(0, 0, -(arm * std::sin(theta0) + std::sqrt(rod * rod - h * h)));
  }
};

inline Robot deltaRobot()
{
  const DeltaGeometry g;
  Robot r;
  const Vector3 zero = Vector3::Zero();
  const Vector3 p0 = g.home();
  for (int i = 0; i < 3; ++i) {
    const std::string n = std::to_string(i + 1);
    const Vector3 u0 = g.armDirection(i, g.theta0);
    r.link("arm" + n, inertia(0.3, 0.5 * g.arm * u0, 0.002, 0.0021, 0.0022, 0.0001, -0.0002, 0.00015));
    r.originAxis("motor" + n, JointType::Revolute, "ground", "arm" + n, g.base_radius * DeltaGeometry::radial(i), zero,
                 DeltaGeometry::tangent(i));
    r.driven.push_back("motor" + n);
    for (int side = 0; side < 2; ++side) {
      const std::string rod = "rod" + n + (side == 0 ? "a" : "b");
      const Vector3 off = (side == 0 ? 0.5 : -0.5) * g.width * DeltaGeometry::tangent(i);
      const Vector3 d = p0 + g.platform_radius * DeltaGeometry::radial(i) - g.elbow(i, g.theta0);
      r.link(rod, thinRod(0.1, 0.5 * d, d, g.rod));
      r.originAxis("elbow" + n + (side == 0 ? "a" : "b"), JointType::Spherical, "arm" + n, rod, g.arm * u0 + off, zero,
                   Vector3::UnitZ());
    }
  }
  r.link("platform", inertia(0.5, Vector3(0.0, 0.0, -0.01), 0.001, 0.001, 0.002));
  for (int i = 0; i < 3; ++i)
    for (int side = 0; side < 2; ++side) {
      const std::string tag = std::to_string(i + 1) + (side == 0 ? "a" : "b");
      const Vector3 off = (side == 0 ? 0.5 : -0.5) * g.width * DeltaGeometry::tangent(i);
      const Vector3 d = p0 + g.platform_radius * DeltaGeometry::radial(i) - g.elbow(i, g.theta0);
      r.originAxis("wrist" + tag, JointType::Spherical, "rod" + tag, "platform", d, zero, Vector3::UnitZ(),
                   g.platform_radius * DeltaGeometry::radial(i) + off, zero);
    }
  r.builder.setGravity(Vector3(0.0, 0.0, -9.81));
  return r;
}

inline Run deltaRun(const Robot& r)
{
  Run run;
  run.steps = 10;
  const std::array<double, 3> inc = {0.03, -0.02, 0.01};
  for (int i = 0; i < 3; ++i) {
    const double k = inc[static_cast<std::size_t>(i)];
    run.driven.push_back({r.var("motor" + std::to_string(i + 1)), 0.0, k, 5 * k, 0.7 - 0.6 * i});
  }
  run.q_start = VectorX::Zero(r.model.nv());
  return run;
}

// ---------------------------------------------------------------------------------------------
// A leg whose knee is driven through an S-S rod
// ---------------------------------------------------------------------------------------------

/// Hip (revolute about ground x, driven) - thigh - knee (revolute about x, passive) - shin; a
/// motor on the ground (revolute about a tilted axis, driven) turns a crank, and a rod from a
/// ball A on the crank to a ball B on the shin closes the loop. With `three_revolute`, each ball
/// is three revolute joints about z, y, x of the rod's frame (x along the rod in the design pose)
/// with two massless links between them; the last at A, the rod's spin, is then driven at 0.
struct SsLegGeometry {
  Vector3 knee = Vector3(0, 0, -0.45);          // in the thigh's frame
  Vector3 motor = Vector3(0.05, 0.1, -0.05);    // on the ground
  Vector3 motor_axis = Vector3(1.0, 0.2, 0.1);  // on the ground
  Vector3 ball_a = Vector3(0, 0.08, -0.03);     // in the crank's frame
  Vector3 ball_b = Vector3(0.03, 0.06, -0.1);   // in the shin's frame
  Vector3 rodVector() const { return (knee + ball_b) - (motor + ball_a); }
};

inline Robot ssLegRobot(bool three_revolute)
{
  const SsLegGeometry g;
  const Vector3 zero = Vector3::Zero();
  const Vector3 d = g.rodVector();
  const double len = d.norm();
  const Matrix3 rod_rot = Eigen::Quaterniond::FromTwoVectors(Vector3::UnitX(), d).toRotationMatrix();
  const Vector3 rpy_rod = rpyOf(rod_rot);
  Robot r;
  r.link("thigh", inertia(3.0, Vector3(0.01, 0.02, -0.2), 0.05, 0.052, 0.01, 0.001, -0.002, 0.0015));
  r.link("shin", inertia(2.0, Vector3(0.0, 0.03, -0.2), 0.03, 0.031, 0.006, -0.001, 0.0005, 0.001));
  r.link("crank", inertia(0.5, Vector3(0.0, 0.04, -0.01), 0.0004, 0.0003, 0.0005, 0.00002, 0.0, -0.00001));
  r.link("rod", thinRod(0.3, Vector3(0.5 * len, 0, 0), Vector3::UnitX(), len));
  r.originAxis("hip", JointType::Revolute, "ground", "thigh", zero, zero, Vector3::UnitX());
  r.originAxis("knee", JointType::Revolute, "thigh", "shin", g.knee, zero, Vector3::UnitX());
  r.originAxis("motor", JointType::Revolute, "ground", "crank", g.motor, zero, g.motor_axis);
  r.driven = {"hip", "motor"};
  if (!three_revolute) {
    r.originAxis("ball_a", JointType::Spherical, "crank", "rod", g.ball_a, rpy_rod, Vector3::UnitZ());
    r.originAxis("ball_b", JointType::Spherical, "rod", "shin", Vector3(len, 0, 0), zero, Vector3::UnitZ(), g.ball_b,
                 rpy_rod);
  } else {
    const Inertia none = inertia(0.0, zero, 0, 0, 0);
    for (const char* l : {"a1", "a2", "b1", "b2"}) r.link(l, none);
    r.originAxis("ball_a_z", JointType::Revolute, "crank", "a1", g.ball_a, rpy_rod, Vector3::UnitZ());
    r.originAxis("ball_a_y", JointType::Revolute, "a1", "a2", zero, zero, Vector3::UnitY());
    r.originAxis("ball_a_x", JointType::Revolute, "a2", "rod", zero, zero, Vector3::UnitX());
    r.originAxis("ball_b_z", JointType::Revolute, "rod", "b1", Vector3(len, 0, 0), zero, Vector3::UnitZ());
    r.originAxis("ball_b_y", JointType::Revolute, "b1", "b2", zero, zero, Vector3::UnitY());
    r.originAxis("ball_b_x", JointType::Revolute, "b2", "shin", zero, zero, Vector3::UnitX(), g.ball_b, rpy_rod);
    r.driven.push_back("ball_a_x");
  }
  r.builder.setGravity(Vector3(0.0, 0.0, -9.81));
  r.load("shin", Vector3(0.02, 0.0, -0.4), Vector3(5.0, -3.0, 20.0), Vector3(0.3, -0.2, 0.1));
  return r;
}

/// The hip and the motor swing; in the three-revolute leg the rod's spin at A stays at 0.
inline Run ssLegRun(const Robot& r)
{
  Run run;
  run.steps = 16;
  run.driven.push_back({r.var("hip"), 0.0, -1.0 * kDeg, 0.8, -1.5});
  run.driven.push_back({r.var("motor"), 0.0, 1.5 * kDeg, -1.1, 2.0});
  if (r.model.findJoint("ball_a_x") >= 0) run.driven.push_back({r.var("ball_a_x"), 0.0, 0.0, 0.0, 0.0});
  run.q_start = VectorX::Zero(r.model.nv());
  return run;
}

}  // namespace dyn
}  // namespace test
}  // namespace mixedloop
