#pragma once
// Finite-difference checks of the kinematics: run the whole analysis at t = -h, 0, +h along a
// prescribed driven motion q_d(t) = q_d + qd_d t + qdd_d t^2 / 2 (so qd_d(t) = qd_d + qdd_d t),
// and difference what comes out.
//
// Error model of the central difference D(h) = (f(h) - f(-h)) / (2 h) of a quantity f computed
// to an absolute accuracy delta at each point:
//   |D(h) - f'(0)| <= M3 h^2 / 6 + delta / h,
// M3 a bound on |f'''| near t = 0 (truncation), delta / h the roundoff. The second difference
// (f(h) - 2 f(0) + f(-h)) / h^2 has  |. - f''(0)| <= M4 h^2 / 12 + 4 delta / h^2.

#include "common.hpp"

#include <mixedloop/mixedloop.hpp>

#include <string>
#include <vector>

namespace mixedloop {
namespace test {

inline double centralDifferenceBound(double h, double m3, double delta)
{
  return m3 * h * h / 6 + delta / h;
}

inline double secondDifferenceBound(double h, double m4, double delta)
{
  return m4 * h * h / 12 + 4 * delta / (h * h);
}

/// Everything the analysis produces at one instant, kept for differencing.
template <typename S> struct Snapshot {
  LoopClosureResultTpl<S> result;
  VectorXTpl<S> q, qd, qdd;
  std::vector<TransformTpl<S>> oMi;
  std::vector<Vector6Tpl<S>> v, a;
  std::vector<Vector3Tpl<S>> point_position, point_velocity, point_acceleration;
};

/// The driven state (q0, qd0, qdd0: only the driven entries matter) and a starting point for the
/// unknowns (q_start's unknown entries).
template <typename S> struct DrivenPath {
  const ModelTpl<S>* model = nullptr;
  const ActuationTpl<S>* task = nullptr;
  const std::vector<PointTpl<S>>* points = nullptr;
  VectorXTpl<S> q0, qd0, qdd0;

  /// Runs analyzeKinematics at time t on a new Data, starting the unknowns from `start`.
  Snapshot<S> at(S t, const VectorXTpl<S>& start, const SolverSettingsTpl<S>& settings = {}) const
  {
    const ModelTpl<S>& m = *model;
    DataTpl<S> data(m, *task);
    Snapshot<S> s;
    s.q = start;
    s.qd = VectorXTpl<S>::Zero(m.nv());
    s.qdd = VectorXTpl<S>::Zero(m.nv());
    for (int v : task->driven_variables) {
      s.q[v] = q0[v] + qd0[v] * t + qdd0[v] * t * t / S(2);
      s.qd[v] = qd0[v] + qdd0[v] * t;
      s.qdd[v] = qdd0[v];
    }
    s.result = analyzeKinematics(m, *task, data, s.q, s.qd, s.qdd, settings);
    s.oMi = data.oMi;
    s.v = data.v;
    s.a = data.a;
    for (const auto& p : *points) {
      const PointStateTpl<S> ps = pointState(m, data, p);
      s.point_position.push_back(ps.position);
      s.point_velocity.push_back(ps.velocity);
      s.point_acceleration.push_back(ps.acceleration);
    }
    return s;
  }
};

/// Spatial angular velocity from orientations at -h and +h: (R(h) - R(-h)) / (2 h) R(0)^T is
/// hat(w) + O(h^2); its skew part is taken.
template <typename S>
Vector3Tpl<S> angularVelocityDifference(const Matrix3Tpl<S>& rm, const Matrix3Tpl<S>& r0,
                                        const Matrix3Tpl<S>& rp, S h)
{
  const Matrix3Tpl<S> w = (rp - rm) / (S(2) * h) * r0.transpose();
  return Vector3Tpl<S>(w(2, 1) - w(1, 2), w(0, 2) - w(2, 0), w(1, 0) - w(0, 1)) / S(2);
}

/// Spatial angular acceleration from orientations: R'' R^T = hat(alpha) + hat(w)^2, whose skew
/// part is hat(alpha) (hat(w)^2 is symmetric).
template <typename S>
Vector3Tpl<S> angularAccelerationSecondDifference(const Matrix3Tpl<S>& rm, const Matrix3Tpl<S>& r0,
                                                  const Matrix3Tpl<S>& rp, S h)
{
  const Matrix3Tpl<S> w = (rp - S(2) * r0 + rm) / (h * h) * r0.transpose();
  return Vector3Tpl<S>(w(2, 1) - w(1, 2), w(0, 2) - w(2, 0), w(1, 0) - w(0, 1)) / S(2);
}

}  // namespace test
}  // namespace mixedloop

namespace mixedloop {
namespace test {

/// One finite-difference comparison at step h and at h / 2 (for the h^2 law).
struct FdSample {
  std::string what;
  double at_h = 0, at_half = 0;
  bool second = false;  ///< a second difference (its own error model)
};

/// A mechanism in a state to be differentiated: `start` has the driven positions at t = 0 and
/// estimates of the unknowns; qd0, qdd0 the driven rates and accelerations.
struct FdCase {
  std::string name;
  Model model;
  Actuation task;
  std::vector<Point> points;
  VectorX start, qd0, qdd0;
};

/// Positions for the finite differences are closed to 1e-14 (not the default 1e-12), so that the
/// roundoff term of the error model is delta ~ 1e-13 (1e-14 over sigma_min ~ 0.1).
inline SolverSettings fdSettings()
{
  SolverSettings s;
  s.tolerance = 1e-14;
  return s;
}

inline double maxAbs(const Eigen::Ref<const Eigen::VectorXd>& v) { return v.cwiseAbs().maxCoeff(); }

/// Loop velocities (from positions along the linear drive at +-h) and accelerations (from the
/// velocities along the quadratic drive at +-h), every unknown variable.
inline std::vector<FdSample> loopDifferences(const FdCase& c, double h)
{
  std::vector<FdSample> out;
  DrivenPath<double> lin{&c.model, &c.task, &c.points, c.start, c.qd0, VectorX::Zero(c.model.nv())};
  DrivenPath<double> quad{&c.model, &c.task, &c.points, c.start, c.qd0, c.qdd0};
  const Snapshot<double> s0 = quad.at(0, c.start, fdSettings());
  REQUIRE(s0.result.status == SolveStatus::Ok);
  for (int v : c.task.unknown_variables) {
    const auto& var = c.model.variables[static_cast<std::size_t>(v)];
    const std::string name = c.name + ": joint " + c.model.joints[static_cast<std::size_t>(var.joint)].name +
                             " " + toString(var.kind);
    out.push_back({name + " velocity"});
    out.push_back({name + " acceleration"});
  }
  for (int pass = 0; pass < 2; ++pass) {
    const double k = pass == 0 ? h : h / 2;
    const auto lp = lin.at(k, s0.q, fdSettings()), lm = lin.at(-k, s0.q, fdSettings());
    const auto qp = quad.at(k, s0.q, fdSettings()), qm = quad.at(-k, s0.q, fdSettings());
    REQUIRE(lp.result.status == SolveStatus::Ok);
    REQUIRE(lm.result.status == SolveStatus::Ok);
    REQUIRE(qp.result.status == SolveStatus::Ok);
    REQUIRE(qm.result.status == SolveStatus::Ok);
    std::size_t i = 0;
    for (int v : c.task.unknown_variables) {
      const double ev = (lp.q[v] - lm.q[v]) / (2 * k) - s0.qd[v];
      const double ea = (qp.qd[v] - qm.qd[v]) / (2 * k) - s0.qdd[v];
      (pass == 0 ? out[i].at_h : out[i].at_half) = ev;
      (pass == 0 ? out[i + 1].at_h : out[i + 1].at_half) = ea;
      i += 2;
    }
  }
  return out;
}

/// Tree kinematics: angular velocity of every link from its orientations, angular acceleration
/// from the angular velocities (and, as a second difference, from the orientations); velocity of
/// every link origin (through pointVelocity of the spatial twist) and of every point from their
/// positions, their accelerations from the velocities (and as second differences of positions).
/// Second differences use step h2. Errors are the largest absolute component.
inline std::vector<FdSample> treeDifferences(const FdCase& c, double h, double h2)
{
  const Model& m = c.model;
  DrivenPath<double> lin{&m, &c.task, &c.points, c.start, c.qd0, VectorX::Zero(m.nv())};
  DrivenPath<double> quad{&m, &c.task, &c.points, c.start, c.qd0, c.qdd0};
  const Snapshot<double> s0 = quad.at(0, c.start, fdSettings());
  REQUIRE(s0.result.status == SolveStatus::Ok);
  std::vector<FdSample> out;
  const auto set = [&](std::size_t i, int pass, double e) { (pass == 0 ? out[i].at_h : out[i].at_half) = e; };
  for (int l = 1; l < m.nlinks(); ++l) {
    const std::string n = c.name + ": link " + m.links[static_cast<std::size_t>(l)].name;
    out.push_back({n + " angular velocity"});
    out.push_back({n + " angular acceleration"});
    out.push_back({n + " origin velocity"});
    out.push_back({n + " origin acceleration"});
    out.push_back({n + " angular acceleration (second difference)", 0, 0, true});
  }
  for (const auto& p : c.points) {
    const std::string n = c.name + ": point " + p.name;
    out.push_back({n + " velocity"});
    out.push_back({n + " acceleration"});
    out.push_back({n + " acceleration (second difference)", 0, 0, true});
  }
  for (int pass = 0; pass < 2; ++pass) {
    const double k = pass == 0 ? h : h / 2, k2 = pass == 0 ? h2 : h2 / 2;
    const auto lp = lin.at(k, s0.q, fdSettings()), lm = lin.at(-k, s0.q, fdSettings());
    const auto qp = quad.at(k, s0.q, fdSettings()), qm = quad.at(-k, s0.q, fdSettings());
    const auto sp = quad.at(k2, s0.q, fdSettings()), sm = quad.at(-k2, s0.q, fdSettings());
    for (const auto* s : {&lp, &lm, &qp, &qm, &sp, &sm}) REQUIRE(s->result.status == SolveStatus::Ok);
    std::size_t i = 0;
    for (int l = 1; l < m.nlinks(); ++l) {
      const auto L = static_cast<std::size_t>(l);
      const Vector3 w = angularVelocityDifference<double>(lm.oMi[L].linear(), s0.oMi[L].linear(),
                                                          lp.oMi[L].linear(), k);
      set(i++, pass, maxAbs(w - s0.v[L].tail<3>()));
      const Vector3 al = (qp.v[L].tail<3>() - qm.v[L].tail<3>()) / (2 * k);
      set(i++, pass, maxAbs(al - s0.a[L].tail<3>()));
      // Origin of the link frame: velocity from positions, acceleration from its velocities.
      const Vector3 x0 = s0.oMi[L].translation();
      const Vector3 v0 = pointVelocity<double>(s0.v[L], x0);
      const Vector3 vd = (lp.oMi[L].translation() - lm.oMi[L].translation()) / (2 * k);
      set(i++, pass, maxAbs(vd - v0));
      const Vector3 vp = pointVelocity<double>(qp.v[L], qp.oMi[L].translation());
      const Vector3 vm = pointVelocity<double>(qm.v[L], qm.oMi[L].translation());
      const Vector3 a0 = pointAcceleration<double>(s0.v[L], s0.a[L], x0, v0);
      set(i++, pass, maxAbs((vp - vm) / (2 * k) - a0));
      const Vector3 al2 = angularAccelerationSecondDifference<double>(
          sm.oMi[L].linear(), s0.oMi[L].linear(), sp.oMi[L].linear(), k2);
      set(i++, pass, maxAbs(al2 - s0.a[L].tail<3>()));
    }
    for (std::size_t p = 0; p < c.points.size(); ++p) {
      const Vector3 vd = (lp.point_position[p] - lm.point_position[p]) / (2 * k);
      set(i++, pass, maxAbs(vd - s0.point_velocity[p]));
      const Vector3 ad = (qp.point_velocity[p] - qm.point_velocity[p]) / (2 * k);
      set(i++, pass, maxAbs(ad - s0.point_acceleration[p]));
      const Vector3 a2 =
          (sp.point_position[p] - 2 * s0.point_position[p] + sm.point_position[p]) / (k2 * k2);
      set(i++, pass, maxAbs(a2 - s0.point_acceleration[p]));
    }
  }
  return out;
}

}  // namespace test
}  // namespace mixedloop
