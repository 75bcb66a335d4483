#pragma once
// One step of the whole kinematic analysis: loop closure, loop velocities and accelerations, then
// the velocities and accelerations of every link (points: pointState, kinematics.hpp).

#include <mixedloop/loop_closure.hpp>

namespace mixedloop {

/// Reads the driven entries of q, qd, qdd (and, on a cold Data, the unknown entries of q as the
/// start: see solveLoopClosure); writes the unknown entries of q, qd, qdd; fills data
/// (placements, twists, link velocities and accelerations, loop reports). On a failed closure,
/// the velocity and acceleration stages are skipped, qd and qdd are left as they were, and
/// data.closed is false (so the dynamics refuses the step).
template <typename S, typename VecQ, typename VecQd, typename VecQdd>
[[nodiscard]] LoopClosureResultTpl<S> analyzeKinematics(const ModelTpl<S>& model,
                                                        const ActuationTpl<S>& task, DataTpl<S>& data,
                                                        Eigen::MatrixBase<VecQ>& q,
                                                        Eigen::MatrixBase<VecQd>& qd,
                                                        Eigen::MatrixBase<VecQdd>& qdd,
                                                        const SolverSettingsTpl<S>& settings = {})
{
  const LoopClosureResultTpl<S> res = solveLoopClosure(model, task, data, q, settings);
  if (!res) return res;
  solveLoopVelocity(model, task, data, qd);
  updateVelocities(model, data, qd);
  solveLoopAcceleration(model, task, data, qd, qdd);
  updateAccelerations(model, data, qd, qdd);
  return res;
}

}  // namespace mixedloop
