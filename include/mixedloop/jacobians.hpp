#pragma once
// Jacobians at the current placements: of the loop equations, of every joint variable with
// respect to the driven ones (S, with qd = S qd_d), and of points and link frames, with respect
// to all variables of the tree (for open trees, or to compose with another S) or to the driven
// variables of a task (the loops' passive joints following). Outputs are written into the
// caller's matrices, which must have the documented size (J_out_in naming, as in manif).
//
// Twist layout as everywhere (spatial.hpp): (linear, angular).

#include <mixedloop/loop_closure.hpp>

namespace mixedloop {

/// The axes a Jacobian's rows are resolved along: the base frame's, or the link's own.
enum class ReferenceFrame { Base, Link };

/// J_loops_q (6 nloops x nv): the rows of loop l are the rate of its loop transform E (thesis
/// eq. 15, 22: the B_j matrices as 6-vectors), as (translation rate, rotation rate) in the frame of
/// the cut joint's child link k; at a closed configuration, the derivative of the loop residual
/// (translation, rotation vector of E) with respect to every variable, so that J qd = 0 for every
/// admissible qd. Unscaled (lengths and angles as in q). Needs the placements (updatePlacements
/// or solveLoopClosure).
template <typename S, typename Mat>
void computeLoopJacobian(const ModelTpl<S>& model, const DataTpl<S>& data, Eigen::MatrixBase<Mat>& J)
{
  detail::checkData("computeLoopJacobian", model, data);
  detail::checkShape("computeLoopJacobian", "J", J.rows(), J.cols(), 6 * model.nloops(), model.nv());
  J.setZero();
  for (int l = 0; l < model.nloops(); ++l) {
    const auto& loop = model.loops[static_cast<std::size_t>(l)];
    const TransformTpl<S> k_T_0 = data.oMi[static_cast<std::size_t>(loop.child_link)].inverse();
    for (std::size_t vi = 0; vi < loop.variables.size(); ++vi) {
      const int var = loop.variables[vi];
      J.col(var).template segment<6>(6 * l) +=
          S(loop.variable_signs[vi]) * spatial::adjoint<S>(k_T_0, data.axis[static_cast<std::size_t>(var)]);
    }
  }
}

/// S_q_d (nv x nd): the rates of all variables from those of the driven ones, qd = S qd_d, with
/// S = [I; -J_u^+ J_d] in the rows of the driven and the unknown variables (thesis eq. 21-28 for
/// every driven rate at once). Column i belongs to task.driven_variables[i]. Needs a successful
/// solveLoopClosure at the current q (it reuses its factorization of J_u).
template <typename S, typename Mat>
void computeDrivenJacobian(const ModelTpl<S>& model, const ActuationTpl<S>& task, DataTpl<S>& data,
                           Eigen::MatrixBase<Mat>& S_q_d)
{
  detail::checkLoopArguments("computeDrivenJacobian", model, task, data);
  detail::checkShape("computeDrivenJacobian", "S", S_q_d.rows(), S_q_d.cols(), model.nv(), task.nd());
  S_q_d.setZero();
  for (int i = 0; i < task.nd(); ++i) {
    auto column = S_q_d.col(i);
    column[task.driven_variables[static_cast<std::size_t>(i)]] = S(1);
    for (std::size_t gi = 0; gi < task.groups.size(); ++gi)
      detail::solveGroupRates(model, task.groups[gi], data.groups[gi], column, false);
  }
}

/// J_point_q (3 x nv): the velocity of the material point of `link` at `position` (in the link's
/// frame), base frame, from the rates of all variables of the tree (zero columns for the variables
/// that do not support the link). Needs the placements.
template <typename S, typename Mat>
void computeTreePointJacobian(const ModelTpl<S>& model, const DataTpl<S>& data, int link,
                              const NonDeduced<Vector3Tpl<S>>& position, Eigen::MatrixBase<Mat>& J)
{
  detail::checkData("computeTreePointJacobian", model, data);
  detail::checkIndex("computeTreePointJacobian", "link", link, model.nlinks());
  detail::checkShape("computeTreePointJacobian", "J", J.rows(), J.cols(), 3, model.nv());
  J.setZero();
  const Vector3Tpl<S> x = data.oMi[static_cast<std::size_t>(link)] * position;
  forEachSupportingJoint(model, link, [&](int tj) {
    const auto& jt = model.joints[static_cast<std::size_t>(tj)];
    for (int var = jt.var_first; var < jt.varEnd(); ++var) {
      const Vector6Tpl<S>& xi = data.axis[static_cast<std::size_t>(var)];
      J.col(var) = xi.template head<3>() + xi.template tail<3>().cross(x);
    }
  });
}

/// J_frame_q (6 x nv): the velocity of the origin of `link`'s frame and the link's angular
/// velocity, (linear, angular), resolved along the base axes or the link's own (`frame`), from
/// the rates of all variables of the tree. Needs the placements.
template <typename S, typename Mat>
void computeTreeFrameJacobian(const ModelTpl<S>& model, const DataTpl<S>& data, int link,
                              Eigen::MatrixBase<Mat>& J, ReferenceFrame frame = ReferenceFrame::Base)
{
  detail::checkData("computeTreeFrameJacobian", model, data);
  detail::checkIndex("computeTreeFrameJacobian", "link", link, model.nlinks());
  detail::checkShape("computeTreeFrameJacobian", "J", J.rows(), J.cols(), 6, model.nv());
  J.setZero();
  const TransformTpl<S>& oMl = data.oMi[static_cast<std::size_t>(link)];
  const Vector3Tpl<S> o = oMl.translation();
  const Matrix3Tpl<S> rt = frame == ReferenceFrame::Link ? Matrix3Tpl<S>(oMl.linear().transpose())
                                                         : Matrix3Tpl<S>::Identity();
  forEachSupportingJoint(model, link, [&](int tj) {
    const auto& jt = model.joints[static_cast<std::size_t>(tj)];
    for (int var = jt.var_first; var < jt.varEnd(); ++var) {
      const Vector6Tpl<S>& xi = data.axis[static_cast<std::size_t>(var)];
      J.col(var).template head<3>() = rt * (xi.template head<3>() + xi.template tail<3>().cross(o));
      J.col(var).template tail<3>() = rt * xi.template tail<3>();
    }
  });
}

namespace detail {
/// data.driven_jacobian, sized nv x nd on the first call (the one allocation; none after it).
template <typename S>
MatrixXTpl<S>& drivenJacobianWorkspace(const ModelTpl<S>& model, const ActuationTpl<S>& task, DataTpl<S>& data)
{
  if (data.driven_jacobian.rows() != model.nv() || data.driven_jacobian.cols() != task.nd())
    data.driven_jacobian.setZero(model.nv(), task.nd());
  return data.driven_jacobian;
}
}  // namespace detail

/// J_point_d (3 x nd): the velocity of a point of `link` (base frame) from the rates of the
/// driven variables, the loops' passive joints following: J_point_q S_q_d. Needs a successful
/// solveLoopClosure at the current q; fills data.driven_jacobian on the way.
template <typename S, typename Mat>
void computePointJacobian(const ModelTpl<S>& model, const ActuationTpl<S>& task, DataTpl<S>& data,
                          int link, const NonDeduced<Vector3Tpl<S>>& position, Eigen::MatrixBase<Mat>& J)
{
  detail::checkShape("computePointJacobian", "J", J.rows(), J.cols(), 3, task.nd());
  computeDrivenJacobian(model, task, data, detail::drivenJacobianWorkspace(model, task, data));
  auto tree = data.tree_jacobian.topRows(3);
  computeTreePointJacobian(model, data, link, position, tree);
  J.noalias() = tree * data.driven_jacobian;
}

/// J_frame_d (6 x nd): the frame Jacobian of `link` (as computeTreeFrameJacobian) with respect to
/// the driven variables: J_frame_q S_q_d. Needs a successful solveLoopClosure at the current q;
/// fills data.driven_jacobian on the way.
template <typename S, typename Mat>
void computeFrameJacobian(const ModelTpl<S>& model, const ActuationTpl<S>& task, DataTpl<S>& data,
                          int link, Eigen::MatrixBase<Mat>& J, ReferenceFrame frame = ReferenceFrame::Base)
{
  detail::checkShape("computeFrameJacobian", "J", J.rows(), J.cols(), 6, task.nd());
  computeDrivenJacobian(model, task, data, detail::drivenJacobianWorkspace(model, task, data));
  computeTreeFrameJacobian(model, data, link, data.tree_jacobian, frame);
  J.noalias() = data.tree_jacobian * data.driven_jacobian;
}

}  // namespace mixedloop
