#pragma once
// Independent rigid-body mechanics for the dynamics tests: the motion of each link's centre of
// mass, momentum rates, gravity and load wrenches about any point, kinetic and potential energy,
// the power of the loads. Written from the textbook definitions (Newton-Euler about the centre of
// mass), not from dynamics.hpp: they read only the kinematic state (data.oMi, data.v, data.a) and
// the robot as the test described it (dynamics_models.hpp).

#include "support/dynamics_models.hpp"

#include <algorithm>
#include <cmath>

namespace mixedloop {
namespace test {
namespace dyn {

/// The motion of one link, base frame.
struct Body {
  double m = 0;
  Vector3 c, vc, ac;  // centre of mass: position, velocity, acceleration
  Vector3 w, alpha;   // angular velocity and acceleration
  Matrix3 I;          // inertia tensor about the centre of mass, base axes
};

/// `link` is a model index (1 ...). data.v is (velocity of the point at the base origin, w),
/// data.a its time derivative (spatial acceleration): the centre of mass moves with
/// v_c = v_o + w x c, a_c = a_o + alpha x c + w x v_c.
inline Body body(const Robot& r, const Data& data, int link)
{
  const auto l = static_cast<std::size_t>(link);
  const Inertia& in = r.links[l - 1].inertia;
  Body b;
  b.m = in.mass;
  const Matrix3 R = data.oMi[l].linear();
  b.c = data.oMi[l].translation() + R * in.com;
  b.w = data.v[l].tail<3>();
  b.alpha = data.a[l].tail<3>();
  b.vc = data.v[l].head<3>() + b.w.cross(b.c);
  b.ac = data.a[l].head<3>() + b.alpha.cross(b.c) + b.w.cross(b.vc);
  b.I = R * in.inertia * R.transpose();
  return b;
}

/// (force, moment about p) as a 6-vector.
inline Vector6 wrench(const Vector3& f, const Vector3& m_about_p)
{
  Vector6 w;
  w << f, m_about_p;
  return w;
}

/// Rate of change of the link's momentum: (m a_c, I alpha + w x I w + (c - p) x m a_c), the
/// angular part about the fixed point p.
inline Vector6 momentumRate(const Body& b, const Vector3& p)
{
  const Vector3 f = b.m * b.ac;
  return wrench(f, b.I * b.alpha + b.w.cross(b.I * b.w) + (b.c - p).cross(f));
}

/// The weight of the link as a wrench about p.
inline Vector6 weight(const Body& b, const Vector3& g, const Vector3& p)
{
  const Vector3 f = b.m * g;
  return wrench(f, (b.c - p).cross(f));
}

/// Base-frame position of the load's point, and the load as a wrench about p.
inline Vector6 loadAbout(const Load& load, const Data& data, const Vector3& p)
{
  const Transform& T = data.oMi[static_cast<std::size_t>(load.link)];
  const Vector3 x = T * load.point;
  const Vector3 f = load.in_link_frame ? Vector3(T.linear() * load.force) : load.force;
  const Vector3 mo = load.in_link_frame ? Vector3(T.linear() * load.moment) : load.moment;
  return wrench(f, mo + (x - p).cross(f));
}

/// Power of the loads: f . v(point) + moment . w.
inline double loadPower(const std::vector<Load>& loads, const Data& data)
{
  double p = 0;
  for (const auto& load : loads) {
    const auto l = static_cast<std::size_t>(load.link);
    const Transform& T = data.oMi[l];
    const Vector3 x = T * load.point;
    const Vector3 w = data.v[l].tail<3>();
    const Vector3 vx = data.v[l].head<3>() + w.cross(x);
    const Vector3 f = load.in_link_frame ? Vector3(T.linear() * load.force) : load.force;
    const Vector3 mo = load.in_link_frame ? Vector3(T.linear() * load.moment) : load.moment;
    p += f.dot(vx) + mo.dot(w);
  }
  return p;
}

struct Energy {
  double kinetic = 0, potential = 0;
  double total() const { return kinetic + potential; }
};

/// Kinetic energy (1/2 m v_c^2 + 1/2 w . I w) and potential energy (-m g . c) of all links.
inline Energy energy(const Robot& r, const Data& data)
{
  Energy e;
  for (int l = 1; l < r.model.nlinks(); ++l) {
    const Body b = body(r, data, l);
    e.kinetic += 0.5 * b.m * b.vc.squaredNorm() + 0.5 * b.w.dot(b.I * b.w);
    e.potential -= b.m * r.model.gravity.dot(b.c);
  }
  return e;
}

/// Base-frame origin of the joint frame fixed in the parent (where the reaction's moment is taken).
inline Vector3 jointOrigin(const Robot& r, const Data& data, int joint)
{
  const JointSpec& js = r.joints[static_cast<std::size_t>(joint)];
  const int p = r.model.findLink(js.parent);
  return data.oMi[static_cast<std::size_t>(p)] * js.originInParent();
}

/// Base-frame direction of the joint's axis.
inline Vector3 jointAxis(const Robot& r, const Data& data, int joint)
{
  const JointSpec& js = r.joints[static_cast<std::size_t>(joint)];
  const int p = r.model.findLink(js.parent);
  return data.oMi[static_cast<std::size_t>(p)].linear() * js.axisInParent();
}

/// A wrench (force, moment about a) moved to the reference point b.
inline Vector6 moveTo(const Vector6& w_about_a, const Vector3& a, const Vector3& b)
{
  Vector6 out = w_about_a;
  out.tail<3>() += (a - b).cross(w_about_a.head<3>());
  return out;
}

/// Newton-Euler residual of one link about its centre of mass: the wrenches of its joints
/// (data.reaction: + where it is the child, - where it is the parent), its weight and its loads,
/// minus the rate of change of its momentum. Also returns, in `scale`, the largest of the norms
/// involved.
inline Vector6 linkResidual(const Robot& r, const Data& data, int link, double* scale = nullptr)
{
  const Body b = body(r, data, link);
  const Vector6 dp = momentumRate(b, b.c);
  Vector6 sum = weight(b, r.model.gravity, b.c);
  double big = std::max(dp.norm(), sum.norm());
  for (int j = 0; j < r.model.njoints(); ++j) {
    const auto& jt = r.model.joints[static_cast<std::size_t>(j)];
    if (jt.child != link && jt.parent != link) continue;
    const Vector6 w = moveTo(data.reaction[static_cast<std::size_t>(j)], jointOrigin(r, data, j), b.c);
    big = std::max(big, w.norm());
    sum += jt.child == link ? w : Vector6(-w);
  }
  for (const auto& load : r.loads)
    if (load.link == link) {
      const Vector6 w = loadAbout(load, data, b.c);
      big = std::max(big, w.norm());
      sum += w;
    }
  if (scale) *scale = big;
  return sum - dp;
}

/// Links in the subtree of the spanning tree rooted at `link` (itself included).
inline std::vector<int> subtree(const Model& model, int link)
{
  std::vector<int> out{link};
  for (std::size_t k = 0; k < out.size(); ++k)
    for (int l = 1; l < model.nlinks(); ++l) {
      const int tj = model.links[static_cast<std::size_t>(l)].tree_joint;
      if (tj >= 0 && model.joints[static_cast<std::size_t>(tj)].parent == out[k]) out.push_back(l);
    }
  return out;
}

/// For an open chain (or a tree): the wrench that joint j's parent must apply to its child, moment
/// about point p: the rate of change of the momentum of everything outboard of j, minus the
/// weights of and the loads on those links.
inline Vector6 outboardWrench(const Robot& r, const Data& data, int joint, const Vector3& p)
{
  const int child = r.model.joints[static_cast<std::size_t>(joint)].child;
  Vector6 w = Vector6::Zero();
  for (int l : subtree(r.model, child)) {
    const Body b = body(r, data, l);
    w += momentumRate(b, p) - weight(b, r.model.gravity, p);
    for (const auto& load : r.loads)
      if (load.link == l) w -= loadAbout(load, data, p);
  }
  return w;
}

/// |a - b| / max(|b|, floor), the comparisons' relative error.
inline double relativeError(double a, double b, double floor)
{
  return std::abs(a - b) / std::max(std::abs(b), floor);
}

}  // namespace dyn
}  // namespace test
}  // namespace mixedloop
