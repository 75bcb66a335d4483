#pragma once
// Loop closure: position analysis of the loops by Newton iteration on the matrix loop equation
// (thesis eq. 2-20, after Uicker, Denavit and Hartenberg), then their velocity (eq. 21-28) and
// acceleration (eq. 29-30, Appendix A) on the same Jacobian and factorization.
//
// For the loop closed by cut joint c from link p to link k, E = k_T_0 * 0_T_p * pre_c *
// Motion_c(q_c) * post_c must be the identity. A change dq_j of a loop variable changes E by
// hat(+-Ad(k_T_0) xi_j) E dq_j, xi_j the base-frame twist of its axis: near E = I these are the
// thesis's B_j matrices (eq. 15, 22) as 6-vectors, and the columns of the loop Jacobian. The
// residual is (translation, rotation vector) of E. Velocity: J_u qd_u = -J_d qd_d. Acceleration:
// J_u qdd_u = -J_d qdd_d - b, with b = sum of +-[V_parent(j), xi_j] qd_j (the velocity-product
// terms of the twice differentiated loop equation).

#include <mixedloop/actuation.hpp>
#include <mixedloop/kinematics.hpp>

#include <limits>

namespace mixedloop {

template <typename S> struct SolverSettingsTpl {
  /// Convergence: norm of the scaled residual (translation / L, rotation vector).
  S tolerance = std::max(S(1e-12), S(100) * std::numeric_limits<S>::epsilon());
  int max_iterations = 50;
  /// Dead point: sigma_min / sigma_max of the scaled J_u below this.
  S dead_point_tolerance = S(1e-6);
};

template <typename S> struct LoopClosureResultTpl {
  SolveStatus status = SolveStatus::Ok;
  int group = -1;  ///< the group that failed (-1 when all closed)
  int loop = -1;   ///< a loop of that group
  int iterations = 0;
  S residual = S(0);
  S sigma_min = S(0);
  explicit operator bool() const { return status == SolveStatus::Ok; }
};

using SolverSettings = SolverSettingsTpl<double>;
using LoopClosureResult = LoopClosureResultTpl<double>;

namespace detail {

/// Residual of one loop into rows [6 li, 6 li + 6) of g.rhs (scaled); returns its unscaled norm.
template <typename S>
S loopResidual(const ModelTpl<S>& model, const DataTpl<S>& data, const LoopTpl<S>& loop, S scale,
               GroupDataTpl<S>& g, int li)
{
  const auto& cut = model.joints[static_cast<std::size_t>(loop.cut_joint)];
  TransformTpl<S> closing;  // 0_T_k as the cut joint places it
  applyPost(cut.shape, data.oMj[static_cast<std::size_t>(loop.cut_joint)], cut.post, closing);
  const TransformTpl<S> e = data.oMi[static_cast<std::size_t>(loop.child_link)].inverse() * closing;
  const Vector3Tpl<S> t = e.translation();
  const Vector3Tpl<S> w = spatial::logSO3<S>(e.linear());
  g.rhs.template segment<3>(6 * li) = t / scale;
  g.rhs.template segment<3>(6 * li + 3) = w;
  return std::sqrt(t.squaredNorm() + scale * scale * w.squaredNorm());
}

/// Scaled loop-frame column of variable `var` with sign `sign`, from a base-frame twist.
template <typename S>
Vector6Tpl<S> loopColumn(const ModelTpl<S>& model, const TransformTpl<S>& k_T_0, S scale, int var,
                         int sign, const Vector6Tpl<S>& xi)
{
  Vector6Tpl<S> col = spatial::adjoint<S>(k_T_0, xi) * S(sign);
  col.template head<3>() /= scale;
  if (model.variables[static_cast<std::size_t>(var)].kind == VariableKind::S) col *= scale;
  return col;
}

/// A variable's value (or rate) in the scaled system of a group of length scale L: a distance
/// divided by L, an angle as it is.
template <typename S> S toScaled(const ModelTpl<S>& model, int var, S scale, S x)
{
  return model.variables[static_cast<std::size_t>(var)].kind == VariableKind::S ? x / scale : x;
}

/// The inverse of toScaled.
template <typename S> S fromScaled(const ModelTpl<S>& model, int var, S scale, S x)
{
  return model.variables[static_cast<std::size_t>(var)].kind == VariableKind::S ? x * scale : x;
}

template <typename V> int indexIn(const V& v, int x)
{
  for (std::size_t i = 0; i < v.size(); ++i)
    if (v[i] == x) return static_cast<int>(i);
  return -1;
}

/// Fills g.Ju and g.Jd of group mg from data.oMi and data.axis.
template <typename S>
void buildGroupJacobian(const ModelTpl<S>& model, const ActuationTpl<S>& task,
                        const LoopGroupTpl<S>& mg, const DataTpl<S>& data, GroupDataTpl<S>& g)
{
  g.Ju.setZero();
  g.Jd.setZero();
  for (std::size_t li = 0; li < mg.loops.size(); ++li) {
    const auto& loop = model.loops[static_cast<std::size_t>(mg.loops[li])];
    const TransformTpl<S> k_T_0 = data.oMi[static_cast<std::size_t>(loop.child_link)].inverse();
    for (std::size_t vi = 0; vi < loop.variables.size(); ++vi) {
      const int var = loop.variables[vi];
      const Vector6Tpl<S> col = loopColumn(model, k_T_0, mg.scale, var, loop.variable_signs[vi],
                                           data.axis[static_cast<std::size_t>(var)]);
      if (task.isDriven(var))
        g.Jd.col(indexIn(mg.driven, var)).template segment<6>(6 * static_cast<Eigen::Index>(li)) += col;
      else
        g.Ju.col(indexIn(mg.unknowns, var)).template segment<6>(6 * static_cast<Eigen::Index>(li)) += col;
    }
  }
}

/// sigma_min / sigma_max of the factorized J_u by a singular value decomposition of its
/// triangular factor (J_u P = Q R: the same singular values).
template <typename S> S sigmaRatioSvd(GroupDataTpl<S>& g)
{
  const Eigen::Index n = g.R.rows();
  const Eigen::Index rows = g.qr.matrixQR().rows();
  g.R.setZero();
  const Eigen::Index m = std::min(rows, n);
  g.R.topRows(m) = g.qr.matrixQR().topRows(m).template triangularView<Eigen::Upper>();
  g.svd.compute(g.R);
  const auto& sv = g.svd.singularValues();
  const S smax = sv.coeff(0);
  if (!(smax > S(0))) return S(0);
  return sv.coeff(n - 1) / smax;
}

/// sigma_min / sigma_max of the factorized J_u, from its triangular factor R (J_u P = Q R has the
/// singular values of R): one-sided Jacobi (Hestenes) on W = R V, V the last step's right singular
/// vectors (re-orthonormalized), so that W's columns start nearly orthogonal and a sweep or two
/// make them orthogonal to working precision; the singular values are then the column norms, to
/// about machine precision relative even when small. A non-finite R gives NaN; the SVD of R is
/// the fallback if the sweeps do not settle.
template <typename S> S sigmaRatio(GroupDataTpl<S>& g)
{
  const Eigen::Index n = g.R.rows();
  if (n == 0) return S(1);
  const auto& m = g.qr.matrixQR();
  const Eigen::Index rows = std::min(m.rows(), n);
  auto& v = g.V;
  auto& w = g.R;
  // V <- orthonormal columns again (modified Gram-Schmidt; V drifts by rounding over the steps).
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < j; ++i) {
      S d = S(0);
      for (Eigen::Index r = 0; r < n; ++r) d += v.coeff(r, i) * v.coeff(r, j);
      for (Eigen::Index r = 0; r < n; ++r) v.coeffRef(r, j) -= d * v.coeff(r, i);
    }
    S nrm = S(0);
    for (Eigen::Index r = 0; r < n; ++r) nrm += v.coeff(r, j) * v.coeff(r, j);
    nrm = std::sqrt(nrm);
    if (!(nrm > S(1e-3))) {  // V lost a direction (a degenerate last step): start from I
      v.setIdentity();
      j = -1;
      continue;
    }
    for (Eigen::Index r = 0; r < n; ++r) v.coeffRef(r, j) /= nrm;
  }
  // W = R V, R the upper trapezoid of matrixQR (zero rows below it when J_u has fewer rows).
  for (Eigen::Index r = 0; r < n; ++r)
    for (Eigen::Index j = 0; j < n; ++j) {
      S acc = S(0);
      if (r < rows)
        for (Eigen::Index k = r; k < n; ++k) acc += m.coeff(r, k) * v.coeff(k, j);
      w.coeffRef(r, j) = acc;
    }
  if (!w.allFinite()) return std::numeric_limits<S>::quiet_NaN();
  const S eps = std::numeric_limits<S>::epsilon();
  bool settled = false;
  for (int sweep = 0; sweep < 30 && !settled; ++sweep) {
    settled = true;
    for (Eigen::Index p = 0; p + 1 < n; ++p)
      for (Eigen::Index q = p + 1; q < n; ++q) {
        S alpha = S(0), beta = S(0), gamma = S(0);
        for (Eigen::Index r = 0; r < n; ++r) {
          alpha += w.coeff(r, p) * w.coeff(r, p);
          beta += w.coeff(r, q) * w.coeff(r, q);
          gamma += w.coeff(r, p) * w.coeff(r, q);
        }
        if (!(std::abs(gamma) > eps * std::sqrt(alpha * beta))) continue;
        settled = false;
        const S zeta = (beta - alpha) / (S(2) * gamma);
        const S t = (zeta >= S(0) ? S(1) : S(-1)) / (std::abs(zeta) + std::sqrt(S(1) + zeta * zeta));
        const S c = S(1) / std::sqrt(S(1) + t * t);
        const S s = c * t;
        for (Eigen::Index r = 0; r < n; ++r) {
          const S wp = w.coeff(r, p), wq = w.coeff(r, q);
          w.coeffRef(r, p) = c * wp - s * wq;
          w.coeffRef(r, q) = s * wp + c * wq;
          const S vp = v.coeff(r, p), vq = v.coeff(r, q);
          v.coeffRef(r, p) = c * vp - s * vq;
          v.coeffRef(r, q) = s * vp + c * vq;
        }
      }
  }
  if (!settled) {
    v.setIdentity();
    return sigmaRatioSvd(g);
  }
  S smax = S(0), smin = std::numeric_limits<S>::infinity();
  for (Eigen::Index j = 0; j < n; ++j) {
    S sq = S(0);
    for (Eigen::Index r = 0; r < n; ++r) sq += w.coeff(r, j) * w.coeff(r, j);
    smax = std::max(smax, sq);
    smin = std::min(smin, sq);
  }
  return smax > S(0) ? std::sqrt(smin / smax) : S(0);
}

}  // namespace detail

namespace detail {

/// Re-places what group g's loop equations read (see GroupDataTpl::place_tree).
template <typename S, typename VecQ>
void placeGroup(const ModelTpl<S>& model, DataTpl<S>& data, const Eigen::MatrixBase<VecQ>& q,
                const LoopGroupTpl<S>& mg)
{
  for (int ji : mg.place_tree) placeTreeJoint(model, data, q, ji);
  for (int ji : mg.place_cut) placeJoint(model, data, q, ji);
}

/// First-order predictor of a warm start: the unknowns start from the group's last solution,
/// moved along the solution curve by the change of the driven values, dq_u = -J_u^+ J_d dq_d, on
/// the last step's Jacobian and factorization (the loop velocity solve with dq_d for qd_d).
/// Newton then starts from a residual of second order in the step. Writes the start into the
/// unknown entries of q; returns whether the prediction moved it off the last solution.
template <typename S, typename VecQ>
bool predictUnknowns(const ModelTpl<S>& model, const LoopGroupTpl<S>& mg, GroupDataTpl<S>& g,
                     Eigen::MatrixBase<VecQ>& q)
{
  for (std::size_t ui = 0; ui < mg.unknowns.size(); ++ui)
    q[mg.unknowns[ui]] = g.last_unknown.coeff(static_cast<Eigen::Index>(ui));
  if (mg.unknowns.empty()) return false;
  bool moved = false;
  for (std::size_t di = 0; di < mg.driven.size(); ++di) {
    const int var = mg.driven[di];
    const S d = q[var] - g.last_driven.coeff(static_cast<Eigen::Index>(di));
    moved = moved || d != S(0);
    g.xd.coeffRef(static_cast<Eigen::Index>(di)) = toScaled(model, var, mg.scale, d);
  }
  if (!moved) return false;
  g.rhs.noalias() = -g.Jd * g.xd;
  qrSolveInPlace(g.qr, g.rhs, g.x);
  // A large predicted change (near a dead point, or a big jump of the driven values) is left to
  // Newton from the last solution, as without a predictor.
  if (!(g.x.cwiseAbs().maxCoeff() <= S(0.1))) return false;
  for (std::size_t ui = 0; ui < mg.unknowns.size(); ++ui) {
    const int var = mg.unknowns[ui];
    q[var] += fromScaled(model, var, mg.scale, g.x.coeff(static_cast<Eigen::Index>(ui)));
  }
  return true;
}

/// Stagnation: a Newton step (on the Jacobian at this q) of a few units in the last place of
/// every unknown cannot lower the residual further; it is then at the resolution of q itself
/// (large unwrapped angles, where eps |q| exceeds the tolerance). That counts as closed if the
/// residual is within a small multiple of that resolution; otherwise the iteration goes on to its
/// limit (a loop that cannot close). `step` is the scaled Newton step in g.x.
template <typename S, typename VecQ>
bool stagnated(const ModelTpl<S>& model, const LoopGroupTpl<S>& mg, const GroupDataTpl<S>& g,
               const Eigen::MatrixBase<VecQ>& q, S scaled_residual)
{
  const S eps = std::numeric_limits<S>::epsilon();
  S resolution = S(1);  // the largest |q| of the loop variables (lengths / L)
  for (int var : mg.driven)
    resolution = std::max(resolution, toScaled(model, var, mg.scale, S(std::abs(q[var]))));
  for (std::size_t ui = 0; ui < mg.unknowns.size(); ++ui) {
    const int var = mg.unknowns[ui];
    const S qs = toScaled(model, var, mg.scale, S(std::abs(q[var])));
    if (std::abs(g.x.coeff(static_cast<Eigen::Index>(ui))) > S(8) * eps * std::max(S(1), qs)) return false;
    resolution = std::max(resolution, qs);
  }
  return scaled_residual <= S(100) * eps * resolution;
}

/// Newton iteration of one group from the start in q; returns whether it converged and leaves
/// the iteration count in `it`.
template <typename S, typename VecQ>
bool closeGroup(const ModelTpl<S>& model, const ActuationTpl<S>& task, const LoopGroupTpl<S>& mg,
                DataTpl<S>& data, GroupDataTpl<S>& g, Eigen::MatrixBase<VecQ>& q, bool predicted,
                const SolverSettingsTpl<S>& settings, int& it)
{
  for (it = 0;; ++it) {
    placeGroup(model, data, q, mg);
    for (std::size_t li = 0; li < mg.loops.size(); ++li) {
      const int l = mg.loops[li];
      data.loops[static_cast<std::size_t>(l)].residual =
          loopResidual(model, data, model.loops[static_cast<std::size_t>(l)], mg.scale, g, static_cast<int>(li));
    }
    const S scaled = g.rhs.norm();
    if (!(scaled == scaled)) {  // NaN: diverged
      buildGroupJacobian(model, task, mg, data, g);
      g.qr.compute(g.Ju);
      return false;
    }
    // A predicted start is accepted as it is only far inside the tolerance: Newton's last
    // correction lands near machine precision, and so must the corrected prediction.
    const bool first_predicted = predicted && it == 0 && it < settings.max_iterations;
    const bool converged =
        scaled <= settings.tolerance && !(first_predicted && scaled > S(0.01) * settings.tolerance);
    // After the predictor the residual is of second order in the step: one correction on the
    // last factorization (J_u of the previous solution) gains as much as a Newton step.
    const bool chord = first_predicted && !converged && scaled <= S(1e-4);
    if (!chord) {
      buildGroupJacobian(model, task, mg, data, g);
      g.qr.compute(g.Ju);
    }
    if (converged) return true;
    if (it >= settings.max_iterations) return false;
    g.rhs = -g.rhs;
    qrSolveInPlace(g.qr, g.rhs, g.x);
    if (!chord && scaled > settings.tolerance && stagnated(model, mg, g, q, scaled)) return true;
    for (std::size_t ui = 0; ui < mg.unknowns.size(); ++ui) {
      const int var = mg.unknowns[ui];
      q[var] += fromScaled(model, var, mg.scale, g.x.coeff(static_cast<Eigen::Index>(ui)));
    }
  }
}

/// The loop velocity or acceleration solve of one group: J_u x_u = -J_d x_d - extra, x = qd or
/// qdd; reads the driven entries of x, writes the unknown ones. With `extra`, g.rhs must hold
/// -extra (scaled); without, there is none.
template <typename S, typename VecX>
void solveGroupRates(const ModelTpl<S>& model, const LoopGroupTpl<S>& mg, GroupDataTpl<S>& g,
                     Eigen::MatrixBase<VecX>& x, bool extra)
{
  for (std::size_t di = 0; di < mg.driven.size(); ++di) {
    const int var = mg.driven[di];
    g.xd.coeffRef(static_cast<Eigen::Index>(di)) = toScaled(model, var, mg.scale, S(x[var]));
  }
  if (extra)
    g.rhs.noalias() -= g.Jd * g.xd;
  else
    g.rhs.noalias() = -g.Jd * g.xd;
  qrSolveInPlace(g.qr, g.rhs, g.x);
  for (std::size_t ui = 0; ui < mg.unknowns.size(); ++ui) {
    const int var = mg.unknowns[ui];
    x[var] = fromScaled(model, var, mg.scale, g.x.coeff(static_cast<Eigen::Index>(ui)));
  }
}

/// Checks of the arguments of the closure, velocity and acceleration solves.
template <typename S>
void checkLoopArguments(const char* function, const ModelTpl<S>& model, const ActuationTpl<S>& task,
                        const DataTpl<S>& data)
{
  checkTask(function, model, task, data);
  if (!data.closed)
    throwInvalidArgument(function, "the loops of this Data are not closed (call solveLoopClosure, "
                                   "and check its result, first)");
}

}  // namespace detail

/// Closes every loop: Newton iteration on the unknown entries of q. Reads the driven entries of
/// q; writes the unknown ones; leaves data.oMi, data.oMj, data.axis at the solution, every
/// group's factorization of J_u ready for solveLoopVelocity and solveLoopAcceleration, and
/// data.closed set when every loop closed. Fills data.loops.
///
/// The start, per group of loops:
/// - a cold Data (new, after resetWarmStart, or after a failed closure): the unknown entries of q
///   as given (the estimates);
/// - a warm Data (its last closure succeeded): the last solution, moved along the solution curve
///   by a first-order predictor for the change of the driven values; the unknown entries of q are
///   not read. The first correction then reuses the last factorization (a chord step) when the
///   predicted residual is small. The tolerance and the reported residual are the same either
///   way; the iteration count (Newton corrections after the predictor) is smaller.
template <typename S, typename VecQ>
[[nodiscard]] LoopClosureResultTpl<S> solveLoopClosure(const ModelTpl<S>& model,
                                                       const ActuationTpl<S>& task, DataTpl<S>& data,
                                                       Eigen::MatrixBase<VecQ>& q,
                                                       const SolverSettingsTpl<S>& settings = {})
{
  detail::checkTask("solveLoopClosure", model, task, data);
  detail::checkVariables("solveLoopClosure", "q", model, q);
  LoopClosureResultTpl<S> result;
  data.closed = false;
  data.oMi[0].setIdentity();
  for (int gi = 0; gi < static_cast<int>(task.groups.size()); ++gi) {
    const LoopGroupTpl<S>& mg = task.groups[static_cast<std::size_t>(gi)];
    GroupDataTpl<S>& g = data.groups[static_cast<std::size_t>(gi)];
    const bool predicted = g.warm && detail::predictUnknowns(model, mg, g, q);
    int it = 0;
    const bool converged = detail::closeGroup(model, task, mg, data, g, q, predicted, settings, it);
    const S sigma = detail::sigmaRatio(g);
    for (int l : mg.loops) {
      data.loops[static_cast<std::size_t>(l)].iterations = it;
      data.loops[static_cast<std::size_t>(l)].sigma_min = sigma;
    }
    g.warm = converged && sigma >= settings.dead_point_tolerance;
    if (g.warm) {
      for (std::size_t di = 0; di < mg.driven.size(); ++di)
        g.last_driven.coeffRef(static_cast<Eigen::Index>(di)) = q[mg.driven[di]];
      for (std::size_t ui = 0; ui < mg.unknowns.size(); ++ui)
        g.last_unknown.coeffRef(static_cast<Eigen::Index>(ui)) = q[mg.unknowns[ui]];
    }
    if (result.status == SolveStatus::Ok) {
      // A rank loss is a dead point whether or not Newton reached the tolerance: at an exact fold
      // it converges only linearly.
      SolveStatus st = SolveStatus::Ok;
      if (sigma < settings.dead_point_tolerance)
        st = SolveStatus::DeadPoint;
      else if (!converged)
        st = SolveStatus::NoConvergence;
      if (st != SolveStatus::Ok) {
        result.status = st;
        result.group = gi;
        result.loop = mg.loops.front();
        result.iterations = it;
        result.residual = data.loops[static_cast<std::size_t>(mg.loops.front())].residual;
        for (int l : mg.loops)
          result.residual = std::max(result.residual, data.loops[static_cast<std::size_t>(l)].residual);
        result.sigma_min = sigma;
      }
    }
    result.iterations = std::max(result.iterations, it);
  }
  // The rest of the tree (the open chains beyond the loops), at the closed q.
  if (task.place_all_after_closure) {
    detail::placeAll(model, data, q);
  } else {
    for (int ji : task.place_rest) detail::placeTreeJoint(model, data, q, ji);
  }
  data.closed = result.status == SolveStatus::Ok;
  return result;
}

/// Makes the next solveLoopClosure start from the unknown entries of q (new estimates, or a jump
/// to another configuration) instead of continuing from the last solution. Nothing of the steps
/// before is kept (the dead-point measure's start vectors included): the next step gives the
/// numbers a new Data gives.
template <typename S> void resetWarmStart(DataTpl<S>& data)
{
  for (auto& g : data.groups) {
    g.warm = false;
    g.V.setIdentity();
  }
}

/// Solves the unknown loop velocities: J_u qd_u = -J_d qd_d. Needs a successful solveLoopClosure
/// at the same q; reads the driven entries of qd, writes the unknown ones.
template <typename S, typename VecQd>
void solveLoopVelocity(const ModelTpl<S>& model, const ActuationTpl<S>& task, DataTpl<S>& data,
                       Eigen::MatrixBase<VecQd>& qd)
{
  detail::checkLoopArguments("solveLoopVelocity", model, task, data);
  detail::checkVariables("solveLoopVelocity", "qd", model, qd);
  for (std::size_t gi = 0; gi < task.groups.size(); ++gi)
    detail::solveGroupRates(model, task.groups[gi], data.groups[gi], qd, false);
}

/// Solves the unknown loop accelerations: J_u qdd_u = -J_d qdd_d - b(q, qd). Needs a successful
/// solveLoopClosure at the same q and updateVelocities with the complete qd; reads the driven
/// entries of qdd, writes the unknown ones.
template <typename S, typename VecQd, typename VecQdd>
void solveLoopAcceleration(const ModelTpl<S>& model, const ActuationTpl<S>& task, DataTpl<S>& data,
                           const Eigen::MatrixBase<VecQd>& qd, Eigen::MatrixBase<VecQdd>& qdd)
{
  detail::checkLoopArguments("solveLoopAcceleration", model, task, data);
  detail::checkVariables("solveLoopAcceleration", "qd", model, qd);
  detail::checkVariables("solveLoopAcceleration", "qdd", model, qdd);
  for (std::size_t gi = 0; gi < task.groups.size(); ++gi) {
    const LoopGroupTpl<S>& mg = task.groups[gi];
    GroupDataTpl<S>& g = data.groups[gi];
    for (std::size_t li = 0; li < mg.loops.size(); ++li) {
      const auto& loop = model.loops[static_cast<std::size_t>(mg.loops[li])];
      const TransformTpl<S> k_T_0 = data.oMi[static_cast<std::size_t>(loop.child_link)].inverse();
      Vector6Tpl<S> b = Vector6Tpl<S>::Zero();
      for (std::size_t vi = 0; vi < loop.variables.size(); ++vi) {
        const int var = loop.variables[vi];
        const auto& j = model.joints[static_cast<std::size_t>(model.variables[static_cast<std::size_t>(var)].joint)];
        b += S(loop.variable_signs[vi]) *
             spatial::bracket<S>(data.v[static_cast<std::size_t>(j.parent)],
                                 data.axis[static_cast<std::size_t>(var)]) *
             qd[var];
      }
      Vector6Tpl<S> bk = spatial::adjoint<S>(k_T_0, b);
      bk.template head<3>() /= mg.scale;
      g.rhs.template segment<6>(6 * static_cast<Eigen::Index>(li)) = -bk;
    }
    detail::solveGroupRates(model, mg, g, qdd, true);
  }
}

}  // namespace mixedloop
