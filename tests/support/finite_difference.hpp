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
  VectorXTpl<S> q0, qd0, qdd0;

  /// Runs analyzeKinematics at time t, starting the unknowns from `start`.
  Snapshot<S> at(S t, const VectorXTpl<S>& start, const SolverSettingsTpl<S>& settings = {}) const
  {
    const ModelTpl<S>& m = *model;
    DataTpl<S> data(m);
    Snapshot<S> s;
    s.q = start;
    s.qd = VectorXTpl<S>::Zero(m.nv());
    s.qdd = VectorXTpl<S>::Zero(m.nv());
    for (int v : m.driven_variables) {
      s.q[v] = q0[v] + qd0[v] * t + qdd0[v] * t * t / S(2);
      s.qd[v] = qd0[v] + qdd0[v] * t;
      s.qdd[v] = qdd0[v];
    }
    s.result = analyzeKinematics(m, data, s.q, s.qd, s.qdd, settings);
    s.oMi = data.oMi;
    s.v = data.v;
    s.a = data.a;
    s.point_position = data.point_position;
    s.point_velocity = data.point_velocity;
    s.point_acceleration = data.point_acceleration;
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
