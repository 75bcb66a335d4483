#pragma once
// One step of the whole kinematic analysis: loop closure, loop velocities and accelerations, then
// the kinematics of every link and point of interest.

#include <mixedloop/loop_closure.hpp>

namespace mixedloop {

/// Reads the driven entries of q, qd, qdd and the current unknown entries of q as the starting
/// point; writes the unknown entries of q, qd, qdd; fills data (placements, twists, link
/// velocities and accelerations, points, loop reports). On a failed closure, the velocity and
/// acceleration stages are skipped and qd, qdd are left as they were.
template <typename S, typename VecQ, typename VecQd, typename VecQdd>
[[nodiscard]] LoopClosureResultTpl<S> analyzeKinematics(const ModelTpl<S>& model, DataTpl<S>& data,
                                                        Eigen::MatrixBase<VecQ>& q,
                                                        Eigen::MatrixBase<VecQd>& qd,
                                                        Eigen::MatrixBase<VecQdd>& qdd,
                                                        const SolverSettingsTpl<S>& settings = {})
{
  const LoopClosureResultTpl<S> res = solveLoopClosure(model, data, q, settings);
  if (!res) return res;
  solveLoopVelocity(model, data, qd);
  updateVelocities(model, data, qd);
  solveLoopAcceleration(model, data, qd, qdd);
  updateAccelerations(model, data, qd, qdd);
  updatePoints(model, data);
  return res;
}

}  // namespace mixedloop
