#pragma once
// The mechanisms of the core tests, built directly with ModelBuilderTpl<S> (no files): a planar
// four-bar (DH and origin/axis placement), an offset slider-crank (both placements, driven from
// either side), a spatial RCCC loop, a Watt II six-bar (two loops sharing unknowns) and the
// thesis's Appendix B robot. Dimensions are given in double; `S` is the scalar of the model.
//
// Each planar mechanism also says how its joint variables follow from the absolute angles of its
// closed form (closed_forms.hpp): variable = sum_k coeff_k * angle_k + constant.

#include "closed_forms.hpp"
#include "common.hpp"
#include "thesis_robot.hpp"

#include <mixedloop/mixedloop.hpp>

#include <string>
#include <utility>
#include <vector>

namespace mixedloop {
namespace test {

/// Dh and OriginAxis as described with each mechanism; OriginAxisFromGround (four-bar only): a
/// serial origin/axis tree whose cut joint runs from ground to the last link, so that every tree
/// joint of the loop is on the child side (sign -1) and most have a moving parent.
enum class Placement { Dh, OriginAxis, OriginAxisFromGround };

/// A mechanism with the task the test analyses it in and its points of interest.
template <typename S> struct Mechanism {
  ModelTpl<S> model;
  ActuationTpl<S> task;
  std::vector<PointTpl<S>> points;
};

/// A point of interest on the named link.
template <typename S>
PointTpl<S> pointOn(const ModelTpl<S>& m, const std::string& name, const std::string& link,
                    const Vector3Tpl<S>& position)
{
  const int l = m.findLink(link);
  REQUIRE(l >= 0);
  return PointTpl<S>{name, l, position};
}

/// The mechanism built by `b` with the points `points` (name, link, position) and `driven`.
template <typename S>
Mechanism<S> finish(const ModelBuilderTpl<S>& b, const std::vector<std::string>& driven,
                    const std::vector<std::pair<std::string, std::pair<std::string, Vector3Tpl<S>>>>& points)
{
  Mechanism<S> m;
  m.model = b.build();
  m.task = makeActuation(m.model, driven);
  for (const auto& p : points) m.points.push_back(pointOn(m.model, p.first, p.second.first, p.second.second));
  return m;
}

inline const char* toString(Placement p)
{
  switch (p) {
    case Placement::Dh: return "DH";
    case Placement::OriginAxis: return "origin/axis";
    case Placement::OriginAxisFromGround: return "origin/axis, cut joint from ground";
  }
  return "?";
}

template <typename S>
void addDh(ModelBuilderTpl<S>& b, const std::string& name, JointType type, const std::string& parent,
           const std::string& child, double a, double alpha = 0, double theta = 0, double s = 0)
{
  const auto pl = dhPlacement<S>(S(a), S(alpha), S(theta), S(s));
  b.addJoint(name, type, parent, child, pl.first, pl.second);
}

template <typename S>
void addOriginAxis(ModelBuilderTpl<S>& b, const std::string& name, JointType type,
                   const std::string& parent, const std::string& child, const Transform& origin,
                   const Vector3& axis, const Transform& child_origin = Transform::Identity())
{
  const auto pl = originAxisPlacement<S>(origin.cast<S>(), axis.cast<S>(), child_origin.cast<S>());
  b.addJoint(name, type, parent, child, pl.first, pl.second);
}

inline Transform translationXyz(double x, double y, double z)
{
  Transform t = Transform::Identity();
  t.translation() = Vector3(x, y, z);
  return t;
}

/// Index in q of a joint's angle (or distance, `s = true`).
template <typename S> int var(const ModelTpl<S>& m, const std::string& joint, bool s = false)
{
  const int j = m.findJoint(joint);
  REQUIRE(j >= 0);
  const auto& jt = m.joints[static_cast<std::size_t>(j)];
  return s ? jt.var_s : jt.var_theta;
}

/// One joint variable as a linear function of the closed form's absolute coordinates.
struct VariableMap {
  std::string joint;
  bool s;                      ///< the distance variable (prismatic) rather than the angle
  std::vector<double> coeff;   ///< per closed-form coordinate
  double constant;
  bool angle() const { return !s; }
};

// ---------------------------------------------------------------------------------------------
// Four-bar (closed_forms.hpp: FourBarDims, coordinates t2, t3, t4).
//
// DH: a serial chain closing into ground, every link frame at its distal end:
//   O2: ground -> crank  (a = a),  A: crank -> coupler (a = b),  B: coupler -> rocker (a = c),
//   O4: rocker -> ground (a = -d), the cut joint; the rocker's frame sits at O4 with x from B to O4,
//   so the last DH translation runs back along -x to O2.
// Origin/axis: the mechanism in the x-z plane of the base (angles from x towards z, i.e. about -y),
//   two branches from ground, the cut joint between two moving links (so the loop has joints on
//   both sides, with signs -1 and +1), and one joint axis reversed:
//   O2: ground -> crank (axis -y), A: crank -> coupler (origin a x, axis -y),
//   O4: ground -> rocker (origin d x, axis +y: its variable is -t4),
//   B: coupler -> rocker, the cut joint (origin b x in the coupler, child_origin c x in the rocker).
// Origin/axis from ground: in the x-y plane, link frames at their proximal joints,
//   O2: ground -> crank, A: crank -> coupler (origin a x), B: coupler -> rocker (origin b x; the
//   rocker's x runs from B to O4), O4: ground -> rocker, the cut joint (origin d x in ground,
//   child_origin c x in the rocker; its variable is t4 + pi).
// Points: "P" on the coupler, off the line AB.

template <typename S>
Mechanism<S> fourBar(const FourBarDims& m, Placement p, const std::vector<std::string>& driven = {"O2"})
{
  ModelBuilderTpl<S> b;
  Vector3Tpl<S> point;
  b.setName("four-bar");
  for (const char* l : {"crank", "coupler", "rocker"}) b.addLink(l);
  if (p == Placement::Dh) {
    addDh(b, "O2", JointType::Revolute, "ground", "crank", m.a);
    addDh(b, "A", JointType::Revolute, "crank", "coupler", m.b);
    addDh(b, "B", JointType::Revolute, "coupler", "rocker", m.c);
    addDh(b, "O4", JointType::Revolute, "rocker", "ground", -m.d);
    point = Vector3Tpl<S>(S(-0.4 * m.b), S(0.7), S(0.2));
  } else if (p == Placement::OriginAxisFromGround) {
    const Vector3 z = Vector3::UnitZ();
    addOriginAxis(b, "O2", JointType::Revolute, "ground", "crank", Transform::Identity(), z);
    addOriginAxis(b, "A", JointType::Revolute, "crank", "coupler", translationXyz(m.a, 0, 0), z);
    addOriginAxis(b, "B", JointType::Revolute, "coupler", "rocker", translationXyz(m.b, 0, 0), z);
    addOriginAxis(b, "O4", JointType::Revolute, "ground", "rocker", translationXyz(m.d, 0, 0), z,
                  translationXyz(m.c, 0, 0));
    point = Vector3Tpl<S>(S(0.6 * m.b), S(0.5), S(-0.3));
  } else {
    const Vector3 about(0, -1, 0);
    addOriginAxis(b, "O2", JointType::Revolute, "ground", "crank", Transform::Identity(), about);
    addOriginAxis(b, "A", JointType::Revolute, "crank", "coupler", translationXyz(m.a, 0, 0), about);
    addOriginAxis(b, "O4", JointType::Revolute, "ground", "rocker", translationXyz(m.d, 0, 0), -about);
    addOriginAxis(b, "B", JointType::Revolute, "coupler", "rocker", translationXyz(m.b, 0, 0), about,
                  translationXyz(m.c, 0, 0));
    point = Vector3Tpl<S>(S(0.6 * m.b), S(0.2), S(0.7));
  }
  return finish<S>(b, driven, {{"P", {"coupler", point}}});
}

/// Joint variables of the four-bar in terms of (t2, t3, t4).
inline std::vector<VariableMap> fourBarVariables(Placement p)
{
  if (p == Placement::Dh)
    return {{"O2", false, {1, 0, 0}, 0},
            {"A", false, {-1, 1, 0}, 0},
            {"B", false, {0, -1, 1}, kPi},
            {"O4", false, {0, 0, -1}, -kPi}};
  if (p == Placement::OriginAxisFromGround)
    return {{"O2", false, {1, 0, 0}, 0},
            {"A", false, {-1, 1, 0}, 0},
            {"B", false, {0, -1, 1}, kPi},
            {"O4", false, {0, 0, 1}, kPi}};
  return {{"O2", false, {1, 0, 0}, 0},
          {"A", false, {-1, 1, 0}, 0},
          {"O4", false, {0, 0, -1}, 0},
          {"B", false, {0, -1, 1}, 0}};
}

// ---------------------------------------------------------------------------------------------
// Slider-crank (closed_forms.hpp: SliderCrankDims, coordinates th, ph, x).
//
// DH: the slider is a tree chain from ground through a fixed guide, the cut joint is the pin B:
//   O: ground -> crank (a = r),  A: crank -> rod (a = l),
//   guide: ground -> guide, fixed (theta = pi/2, a = e, alpha = pi/2: z of the guide along base x,
//          through (0, e)),  slide: guide -> slider, prismatic (its s is x),
//   B: rod -> slider, the cut joint (alpha = pi/2 turns the rod's z onto the guide's; its
//      variable is pi/2 - ph).
// Origin/axis: the cut joint is the prismatic one, between the slider and ground:
//   O: ground -> crank, A: crank -> rod (origin r x), B: rod -> slider (origin l x; variable -ph),
//   slide: slider -> ground, prismatic, axis -x, child_origin (0, e, 0): its s is x.
// Points: "P" on the rod.

template <typename S>
Mechanism<S> sliderCrank(const SliderCrankDims& m, Placement p, const std::string& driven = "O")
{
  ModelBuilderTpl<S> b;
  Vector3Tpl<S> point;
  b.setName("slider-crank");
  if (p == Placement::Dh) {
    for (const char* l : {"crank", "rod", "guide", "slider"}) b.addLink(l);
    addDh(b, "O", JointType::Revolute, "ground", "crank", m.r);
    addDh(b, "A", JointType::Revolute, "crank", "rod", m.l);
    addDh(b, "guide", JointType::Fixed, "ground", "guide", m.e, kPi / 2, kPi / 2, 0);
    addDh(b, "slide", JointType::Prismatic, "guide", "slider", 0);
    addDh(b, "B", JointType::Revolute, "rod", "slider", 0, kPi / 2);
    point = Vector3Tpl<S>(S(-0.3 * m.l), S(0.25), S(0));
  } else {
    for (const char* l : {"crank", "rod", "slider"}) b.addLink(l);
    addOriginAxis(b, "O", JointType::Revolute, "ground", "crank", Transform::Identity(), Vector3::UnitZ());
    addOriginAxis(b, "A", JointType::Revolute, "crank", "rod", translationXyz(m.r, 0, 0), Vector3::UnitZ());
    addOriginAxis(b, "B", JointType::Revolute, "rod", "slider", translationXyz(m.l, 0, 0), Vector3::UnitZ());
    addOriginAxis(b, "slide", JointType::Prismatic, "slider", "ground", Transform::Identity(),
                  -Vector3::UnitX(), translationXyz(0, m.e, 0));
    point = Vector3Tpl<S>(S(0.7 * m.l), S(-0.25), S(0));
  }
  return finish<S>(b, {driven}, {{"P", {"rod", point}}});
}

/// Joint variables of the slider-crank in terms of (th, ph, x).
inline std::vector<VariableMap> sliderCrankVariables(Placement p)
{
  if (p == Placement::Dh)
    return {{"O", false, {1, 0, 0}, 0},
            {"A", false, {-1, 1, 0}, 0},
            {"slide", true, {0, 0, 1}, 0},
            {"B", false, {0, -1, 0}, kPi / 2}};
  return {{"O", false, {1, 0, 0}, 0},
          {"A", false, {-1, 1, 0}, 0},
          {"B", false, {0, -1, 0}, 0},
          {"slide", true, {0, 0, 1}, 0}};
}

// ---------------------------------------------------------------------------------------------
// Spatial RCCC loop (one revolute, three cylindrical joints, general skew axes): mobility
// 6 * 3 - 5 - 3 * 4 = 1. Every joint by origin/axis with non-trivial rotations; the cut joint's
// child_origin is computed so that the loop is closed at the reference configuration, using only
// the product below (not the library).

struct SpatialJointSpec {
  std::string name;
  JointType type;
  std::string parent, child;
  Transform origin;
  Vector3 axis;
  Transform child_origin;
  double theta0, s0;  ///< the reference configuration
};

/// parent_T_child of one joint from its specification: origin * (rotation about the unit axis by
/// theta, translation along it by s) * child_origin^-1, written out with Eigen's AngleAxis.
inline Transform specTransform(const SpatialJointSpec& j, double theta, double s)
{
  const Vector3 u = j.axis.normalized();
  Transform m = Transform::Identity();
  m.linear() = Eigen::AngleAxisd(theta, u).toRotationMatrix();
  m.translation() = s * u;
  return j.origin * m * j.child_origin.inverse();
}

struct SpatialLoop {
  std::vector<SpatialJointSpec> joints;  ///< R1, C2, C3 (tree), C4 (cut: l3 -> ground)

  /// The loop product 0_T_l3 * (l3_T_ground of the cut joint), from the specification: the
  /// identity when the loop is closed. `theta`, `s` per joint in order.
  Transform loopProduct(const std::vector<double>& theta, const std::vector<double>& s) const
  {
    Transform t = Transform::Identity();
    for (std::size_t i = 0; i < joints.size(); ++i) t = t * specTransform(joints[i], theta[i], s[i]);
    return t;
  }
};

inline SpatialLoop rcccSpec()
{
  SpatialLoop l;
  const auto place = [](Vector3 xyz, Vector3 rpy) { return xyzRpy<double>(xyz, rpy); };
  l.joints = {
      {"R1", JointType::Revolute, "ground", "l1", place({0, 0, 0}, {0.1, -0.2, 0.3}),
       Vector3(0.2, 0.1, 1.0), Transform::Identity(), 0.3, 0.0},
      {"C2", JointType::Cylindrical, "l1", "l2", place({1.0, 0.2, -0.1}, {0.4, 0.3, -0.2}),
       Vector3(1.0, 0.3, -0.2), Transform::Identity(), 0.5, 0.2},
      {"C3", JointType::Cylindrical, "l2", "l3", place({0.8, -0.5, 0.6}, {-0.3, 0.5, 0.2}),
       Vector3(0.1, 1.0, 0.4), Transform::Identity(), -0.4, 0.1},
      {"C4", JointType::Cylindrical, "l3", "ground", place({0.6, 0.9, -0.4}, {0.2, -0.1, 0.5}),
       Vector3(0.3, -0.6, 1.0), Transform::Identity(), 0.7, -0.3},
  };
  // Close the loop at the reference: 0_T_l3 * origin * M(q0) * child_origin^-1 = I.
  Transform o_T_l3 = Transform::Identity();
  for (int i = 0; i < 3; ++i) o_T_l3 = o_T_l3 * specTransform(l.joints[i], l.joints[i].theta0, l.joints[i].s0);
  auto& c = l.joints[3];
  c.child_origin = o_T_l3 * specTransform(c, c.theta0, c.s0);  // child_origin still the identity here
  return l;
}

template <typename S>
Mechanism<S> spatialLoop(const SpatialLoop& spec, const std::vector<std::string>& driven = {"R1"})
{
  ModelBuilderTpl<S> b;
  b.setName("RCCC");
  for (const char* l : {"l1", "l2", "l3"}) b.addLink(l);
  for (const auto& j : spec.joints)
    addOriginAxis(b, j.name, j.type, j.parent, j.child, j.origin, j.axis, j.child_origin);
  return finish<S>(b, driven,
                   {{"P2", {"l2", Vector3Tpl<S>(S(0.3), S(-0.4), S(0.5))}},
                    {"P3", {"l3", Vector3Tpl<S>(S(-0.2), S(0.6), S(0.1))}}});
}

/// q at the reference configuration of the spatial loop.
template <typename S> VectorXTpl<S> spatialReference(const ModelTpl<S>& m, const SpatialLoop& spec)
{
  VectorXTpl<S> q = VectorXTpl<S>::Zero(m.nv());
  for (const auto& j : spec.joints) {
    const auto& jt = m.joints[static_cast<std::size_t>(m.findJoint(j.name))];
    if (jt.var_theta >= 0) q[jt.var_theta] = S(j.theta0);
    if (jt.var_s >= 0) q[jt.var_s] = S(j.s0);
  }
  return q;
}

// ---------------------------------------------------------------------------------------------
// Watt II six-bar: four-bar O2 A B O4 whose rocker is a ternary link O4 B C, driving a second
// four-bar O4 C D O6. Both loops close into ground; the second loop's tree path runs through the
// first loop's unknown joints A and B, so the two loops form one group. Planar in x-y, by
// origin/axis placement, link frames at the proximal joint (URDF style):
//   O2: ground -> crank, A: crank -> coupler1 (origin a x), B: coupler1 -> ternary (origin b x;
//   the ternary's x runs from B to O4), O4: ternary -> ground, cut (origin c x, child_origin O4),
//   C: ternary -> coupler2 (origin C in the ternary frame), D: coupler2 -> rocker2 (origin f x;
//   x from D to O6), O6: rocker2 -> ground, cut (origin g x, child_origin O6).
// Closed-form coordinates: (t2 | t3, t4, t5, t6), t4 the angle of O4 -> B, t6 of O6 -> D.

struct WattSixBar {
  Eigen::Vector2d O2{0, 0}, O4{4, 0}, O6{7, 1};
  double t2_ref = kPi / 3;
  Eigen::Vector2d A, B{3.2, 2.6}, C{5.0, 2.9}, D{7.8, 3.2};
  double a = 1, b, c, e, beta, f, g;
  Eigen::Vector2d c_local;  ///< C in the ternary's frame
  Eigen::VectorXd t_ref;    ///< (t2, t3, t4, t5, t6) at the reference

  WattSixBar()
  {
    A = O2 + a * Eigen::Vector2d(std::cos(t2_ref), std::sin(t2_ref));
    b = (B - A).norm();
    c = (B - O4).norm();
    e = (C - O4).norm();
    f = (D - C).norm();
    g = (D - O6).norm();
    const auto arg = [](const Eigen::Vector2d& v) { return std::atan2(v.y(), v.x()); };
    beta = arg(C - O4) - arg(B - O4);
    t_ref.resize(5);
    t_ref << t2_ref, arg(B - A), arg(B - O4), arg(D - C), arg(D - O6);
    const double ternary = t_ref[2] + kPi;  // orientation of the ternary's frame
    c_local = Eigen::Rotation2Dd(-ternary) * (C - B);
  }

  /// The vector loops of the closed form, independently of the library.
  PlanarVectorLoops loops() const
  {
    PlanarVectorLoops p;
    p.n_angles = 5;
    p.n_driven = 1;
    p.loops.push_back({{{a, 0, 0, 1}, {b, 1, 0, 1}, {c, 2, 0, -1}}, {-O4.x(), -O4.y()}});
    p.loops.push_back({{{e, 2, beta, 1}, {f, 3, 0, 1}, {g, 4, 0, -1}},
                       {O4.x() - O6.x(), O4.y() - O6.y()}});
    return p;
  }

  std::vector<VariableMap> variables() const
  {
    return {{"O2", false, {1, 0, 0, 0, 0}, 0},        {"A", false, {-1, 1, 0, 0, 0}, 0},
            {"B", false, {0, -1, 1, 0, 0}, kPi},      {"O4", false, {0, 0, -1, 0, 0}, -kPi},
            {"C", false, {0, 0, -1, 1, 0}, -kPi},     {"D", false, {0, 0, 0, -1, 1}, kPi},
            {"O6", false, {0, 0, 0, 0, -1}, -kPi}};
  }

  template <typename S> Mechanism<S> mechanism(const std::vector<std::string>& driven = {"O2"}) const
  {
    ModelBuilderTpl<S> bld;
    bld.setName("Watt II six-bar");
    for (const char* l : {"crank", "coupler1", "ternary", "coupler2", "rocker2"}) bld.addLink(l);
    const Vector3 z = Vector3::UnitZ();
    addOriginAxis(bld, "O2", JointType::Revolute, "ground", "crank", translationXyz(O2.x(), O2.y(), 0), z);
    addOriginAxis(bld, "A", JointType::Revolute, "crank", "coupler1", translationXyz(a, 0, 0), z);
    addOriginAxis(bld, "B", JointType::Revolute, "coupler1", "ternary", translationXyz(b, 0, 0), z);
    addOriginAxis(bld, "O4", JointType::Revolute, "ternary", "ground", translationXyz(c, 0, 0), z,
                  translationXyz(O4.x(), O4.y(), 0));
    addOriginAxis(bld, "C", JointType::Revolute, "ternary", "coupler2",
                  translationXyz(c_local.x(), c_local.y(), 0), z);
    addOriginAxis(bld, "D", JointType::Revolute, "coupler2", "rocker2", translationXyz(f, 0, 0), z);
    addOriginAxis(bld, "O6", JointType::Revolute, "rocker2", "ground", translationXyz(g, 0, 0), z,
                  translationXyz(O6.x(), O6.y(), 0));
    return finish<S>(bld, driven,
                     {{"P1", {"coupler1", Vector3Tpl<S>(S(0.5 * b), S(0.3), S(0))}},
                      {"P2", {"coupler2", Vector3Tpl<S>(S(0.5 * f), S(-0.4), S(0))}},
                      {"P3", {"ternary", Vector3Tpl<S>(S(0.5), S(0.5), S(0))}}});
  }
};

// ---------------------------------------------------------------------------------------------
// The thesis's Appendix B robot (thesis_robot.hpp): driven joints 1, 2, 11 (the cut joint), 6, 7,
// 8; unknowns 3, 4, 10; joint 5 fixed. Angles in radians here.

template <typename S> struct ThesisRobot {
  ModelTpl<S> model;
  ActuationTpl<S> task;
  std::vector<PointTpl<S>> points;
  std::vector<DrivenMotionTpl<S>> motion;
  VectorXTpl<S> q0;  ///< zero, with the step-1 estimates of the unknowns
};

template <typename S> ThesisRobot<S> thesisRobot(bool points_on_every_link = false)
{
  ThesisRobot<S> r;
  r.model = thesisMechanism<S>();
  r.task = makeActuation(r.model, thesisDrivenJoints());
  const auto point = [&](const std::string& name, const char* link, double x) {
    r.points.push_back(pointOn(r.model, name, link, Vector3Tpl<S>(S(x), S(0), S(0))));
  };
  point("1", "8", 0);
  point("2", "7", -1);
  point("3", "6", -1.5);
  point("4", "5", -1);
  point("5", "2", -1.5);
  if (points_on_every_link)
    for (const char* n : {"1", "2", "3", "4", "10", "5", "6", "7", "8"})
      r.points.push_back(pointOn(r.model, std::string("on ") + n, n, Vector3Tpl<S>(S(-0.7), S(0.4), S(0.3))));
  const double deg = kPi / 180;
  const auto add = [&](const char* j, double p, double inc, double v) {
    r.motion.push_back({var(r.model, j), S(p * deg), S(inc * deg), S(v), S(0)});
  };
  add("1", 160, 2, 10);
  add("2", 80, 1, 5);
  add("11", 88, 1.1, 1);
  add("6", 40, .5, 6);
  add("7", 64, .8, -4.5);
  add("8", 72, .9, 5);
  r.q0 = VectorXTpl<S>::Zero(r.model.nv());
  r.q0[var(r.model, "3")] = S(0);
  r.q0[var(r.model, "4")] = S(180 * deg);
  r.q0[var(r.model, "10")] = S(90 * deg);
  return r;
}

}  // namespace test
}  // namespace mixedloop
