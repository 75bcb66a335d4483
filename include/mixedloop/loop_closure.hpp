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
// terms of the twice differentiated loop equation; detail::jointVelocityProduct for the joints of
// several axes).

#include <mixedloop/actuation.hpp>
#include <mixedloop/fixed_size.hpp>
#include <mixedloop/kinematics.hpp>

#include <algorithm>
#include <cmath>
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
  int substeps = 0;  ///< continuation substeps over every group
  /// A failure of a warm step: it happened between the last solution and this step's driven
  /// values, `fraction` of the way (the last closed point; a limit position when status is
  /// DeadPoint), with sigma_min / sigma_max `sigma_before` at the last solution and sigma_min at
  /// the last closed point.
  bool between_steps = false;
  S fraction = S(1);
  S sigma_before = S(0);
  /// The failed step moved its driven values too far to be followed (more than
  /// detail::kMaxPieceTries tries of a piece).
  bool too_far = false;
  explicit operator bool() const { return status == SolveStatus::Ok; }
};

using SolverSettings = SolverSettingsTpl<double>;
using LoopClosureResult = LoopClosureResultTpl<double>;

namespace detail {

/// Residual of one loop into rows [6 li, 6 li + 6) of g.rhs (scaled); returns its unscaled norm.
/// The translation is the displacement of the cut joint's origin (loop.cut_point, fixed in the
/// closing link k) by the loop transform E: E p - p, so that it does not depend on where k's frame
/// is drawn; the rotation is E's rotation vector.
template <typename S>
S loopResidual(const ModelTpl<S>& model, const DataTpl<S>& data, const LoopTpl<S>& loop, S scale,
               GroupDataTpl<S>& g, int li)
{
  const auto& cut = model.joints[static_cast<std::size_t>(loop.cut_joint)];
  TransformTpl<S> closing;  // 0_T_k as the cut joint places it
  applyPost(cut.shape, data.oMj[static_cast<std::size_t>(loop.cut_joint)], cut.post, closing);
  const TransformTpl<S> e = data.oMi[static_cast<std::size_t>(loop.child_link)].inverse() * closing;
  const Vector3Tpl<S> t = e.translation() + (e.linear() * loop.cut_point - loop.cut_point);
  const Vector3Tpl<S> w = spatial::logSO3<S>(e.linear());
  g.rhs.template segment<3>(6 * li) = t / scale;
  g.rhs.template segment<3>(6 * li + 3) = w;
  return std::sqrt(t.squaredNorm() + scale * scale * w.squaredNorm());
}

/// The linear change of a loop's rows from the velocity of k's frame origin to that of the cut
/// point p (v_p = v + w x p); `p_scaled` is p / L, for rows already scaled.
template <typename S> void shiftToCutPoint(Vector6Tpl<S>& rows, const Vector3Tpl<S>& p_scaled)
{
  rows.template head<3>() += rows.template tail<3>().cross(p_scaled);
}

/// Scaled loop-frame column of variable `var` with sign `sign`, from a base-frame twist: the
/// velocity of the cut point (p_scaled = cut point / L) and the angular velocity, in k's frame.
template <typename S>
Vector6Tpl<S> loopColumn(const ModelTpl<S>& model, const TransformTpl<S>& k_T_0, S scale,
                         const Vector3Tpl<S>& p_scaled, int var, int sign, const Vector6Tpl<S>& xi)
{
  Vector6Tpl<S> col = spatial::adjoint<S>(k_T_0, xi) * S(sign);
  col.template head<3>() /= scale;
  shiftToCutPoint(col, p_scaled);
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

/// log(exp(r) exp(d)): the rotation vector r moved by the local increment d (about the axes of
/// the frame after the rotation, as a spherical joint's Jacobian columns and rates are).
template <typename S> Vector3Tpl<S> composeRotation(const Vector3Tpl<S>& r, const Vector3Tpl<S>& d)
{
  return spatial::logSO3<S>(spatial::expSO3<S>(r) * spatial::expSO3<S>(d));
}

/// The local increment d with exp(a) exp(d) = exp(b).
template <typename S> Vector3Tpl<S> rotationDifference(const Vector3Tpl<S>& a, const Vector3Tpl<S>& b)
{
  return spatial::logSO3<S>(Matrix3Tpl<S>(spatial::expSO3<S>(a).transpose() * spatial::expSO3<S>(b)));
}

/// The rotation vector of the spherical joint whose first variable is `var`, from q.
template <typename S, typename VecQ> Vector3Tpl<S> rotationOf(const Eigen::MatrixBase<VecQ>& q, int var)
{
  return Vector3Tpl<S>(q[var], q[var + 1], q[var + 2]);
}

/// Moves the group's spherical unknowns from `base` (per unknown) by alpha times the local
/// increments in x, on the rotation group; the other unknowns are moved by the caller.
template <typename S, typename VecQ, typename VecB>
void stepRotations(const LoopGroupTpl<S>& mg, const GroupDataTpl<S>& g, const VecB& base, S alpha,
                   Eigen::MatrixBase<VecQ>& q)
{
  for (int ui : mg.unknown_rotations) {
    const Vector3Tpl<S> r = composeRotation<S>(base.template segment<3>(ui),
                                               Vector3Tpl<S>(alpha * g.x.template segment<3>(ui)));
    const int var = mg.unknowns[static_cast<std::size_t>(ui)];
    for (int k = 0; k < 3; ++k) q[var + k] = r[k];
  }
}

template <typename V> int indexIn(const V& v, int x)
{
  for (std::size_t i = 0; i < v.size(); ++i)
    if (v[i] == x) return static_cast<int>(i);
  return -1;
}

/// The hold of an idle spin (IdleSpin, GroupDataTpl::spin_e) in the base frame, at the placement
/// in data: e carried by the spherical joint's rotation, n by its parent.
template <typename S>
void spinVectors(const ModelTpl<S>& model, const DataTpl<S>& data, const IdleSpin& spin, const Vector3Tpl<S>& e,
                 const Vector3Tpl<S>& n, Vector3Tpl<S>& e0, Vector3Tpl<S>& n0)
{
  const auto& j = model.joints[static_cast<std::size_t>(spin.joint)];
  e0 = data.oMj[static_cast<std::size_t>(spin.joint)].linear() * e;
  n0 = data.oMi[static_cast<std::size_t>(j.parent)].linear() * (j.pre.linear() * n);
}

/// Sets the holds of group mg's idle spins at the placement in data (where a cold step starts):
/// with u the direction from the joint's centre to the other ball's in the frame after the
/// joint's rotation, e is the unit vector normal to u nearest that frame's axis least along u,
/// and n = R (u x e) in the frame before it, so that the hold (R e) . n = 0 holds there and its
/// gradient is the spin about u.
template <typename S>
void setSpinHolds(const ModelTpl<S>& model, const LoopGroupTpl<S>& mg, const DataTpl<S>& data, GroupDataTpl<S>& g)
{
  for (std::size_t k = 0; k < mg.idle_spins.size(); ++k) {
    const IdleSpin& spin = mg.idle_spins[k];
    const auto& j = model.joints[static_cast<std::size_t>(spin.joint)];
    const TransformTpl<S>& after = data.oMj[static_cast<std::size_t>(spin.joint)];
    const Vector3Tpl<S> d = data.oMj[static_cast<std::size_t>(spin.other_joint)].translation() - after.translation();
    Vector3Tpl<S> u = after.linear().transpose() * d;
    u = u.norm() > S(0) ? Vector3Tpl<S>(u.normalized()) : Vector3Tpl<S>::UnitX();
    Eigen::Index axis = 0;
    u.cwiseAbs().minCoeff(&axis);
    Vector3Tpl<S> e = Vector3Tpl<S>::Unit(axis);
    e = (e - e.dot(u) * u).normalized();
    const Matrix3Tpl<S> before = data.oMi[static_cast<std::size_t>(j.parent)].linear() * j.pre.linear();
    g.spin_e[k] = e;
    g.spin_n[k] = before.transpose() * (after.linear() * u.cross(e));
  }
}

/// Fills g.Ju and g.Jd of group mg from data.oMi and data.axis: the loops' rows, then one row
/// per idle spin, the gradient of its hold (R e) . n over the joint's rotation, (e x R^T n) in
/// the frame after it.
template <typename S>
void buildGroupJacobian(const ModelTpl<S>& model, const ActuationTpl<S>& task,
                        const LoopGroupTpl<S>& mg, const DataTpl<S>& data, GroupDataTpl<S>& g)
{
  g.Ju.setZero();
  g.Jd.setZero();
  for (std::size_t k = 0; k < mg.idle_spins.size(); ++k) {
    const IdleSpin& spin = mg.idle_spins[k];
    Vector3Tpl<S> e, n;
    spinVectors(model, data, spin, g.spin_e[k], g.spin_n[k], e, n);
    const Vector3Tpl<S> c = e.cross(n);
    const int first = model.joints[static_cast<std::size_t>(spin.joint)].var_first;
    for (int i = 0; i < 3; ++i)
      g.Ju(mg.loopRows() + static_cast<Eigen::Index>(k), spin.column + i) =
          c.dot(data.axis[static_cast<std::size_t>(first + i)].template tail<3>());
  }
  for (std::size_t li = 0; li < mg.loops.size(); ++li) {
    const auto& loop = model.loops[static_cast<std::size_t>(mg.loops[li])];
    const TransformTpl<S> k_T_0 = data.oMi[static_cast<std::size_t>(loop.child_link)].inverse();
    const Vector3Tpl<S> p_scaled = loop.cut_point / g.scale;
    for (std::size_t vi = 0; vi < loop.variables.size(); ++vi) {
      const int var = loop.variables[vi];
      const Vector6Tpl<S> col = loopColumn(model, k_T_0, g.scale, p_scaled, var, loop.variable_signs[vi],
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

/// One-sided Jacobi (Hestenes) on W = R V for sigma_min / sigma_max of the upper trapezoid
/// `m.topRows(rows)` (zero rows below it): V (n x n, the last step's right singular vectors) is
/// re-orthonormalized, W's columns then start nearly orthogonal and a sweep or two make them
/// orthogonal to working precision; the singular values are the column norms, to about machine
/// precision relative even when small. Each rotation updates the two columns' squared norms
/// (alpha - t gamma, beta + t gamma), so that a pair costs one dot product; the norms are
/// recomputed at each sweep. Writes V back; `settled` is false if the sweeps did not settle.
/// Written over the matrix types so that fixed sizes (sigmaRatio) unroll it.
template <typename S, typename MatM, typename MatV, typename MatW>
S hestenesRatio(const MatM& m, Eigen::Index rows, MatV& v, MatW& w, bool& settled)
{
  const Eigen::Index n = v.cols();
  // V <- orthonormal columns again (modified Gram-Schmidt; V drifts by rounding over the steps).
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < j; ++i) {
      const S d = v.col(i).dot(v.col(j));
      v.col(j) -= d * v.col(i);
    }
    const S nrm = v.col(j).norm();
    if (!(nrm > S(1e-3))) {  // V lost a direction (a degenerate last step): start from I
      v.setIdentity();
      break;
    }
    v.col(j) /= nrm;
  }
  // W = R V, R the upper trapezoid of m.
  w.setZero();
  for (Eigen::Index r = 0; r < rows; ++r)
    for (Eigen::Index k = r; k < n; ++k) w.row(r) += m.coeff(r, k) * v.row(k);
  settled = false;
  if (!w.allFinite()) return std::numeric_limits<S>::quiet_NaN();
  const S eps2 = std::numeric_limits<S>::epsilon() * std::numeric_limits<S>::epsilon();
  Eigen::Matrix<S, MatV::ColsAtCompileTime, 1, 0, MatV::MaxColsAtCompileTime, 1> norm2(n);
  for (int sweep = 0; sweep < 30 && !settled; ++sweep) {
    settled = true;
    for (Eigen::Index j = 0; j < n; ++j) norm2.coeffRef(j) = w.col(j).squaredNorm();
    for (Eigen::Index p = 0; p + 1 < n; ++p)
      for (Eigen::Index q = p + 1; q < n; ++q) {
        const S alpha = norm2.coeff(p), beta = norm2.coeff(q);
        const S gamma = w.col(p).dot(w.col(q));
        if (!(gamma * gamma > eps2 * alpha * beta)) continue;  // |gamma| <= eps sqrt(alpha beta)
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
        norm2.coeffRef(p) = alpha - t * gamma;
        norm2.coeffRef(q) = beta + t * gamma;
      }
  }
  S smax = S(0), smin = std::numeric_limits<S>::infinity();
  for (Eigen::Index j = 0; j < n; ++j) {
    const S sq = w.col(j).squaredNorm();
    smax = std::max(smax, sq);
    smin = std::min(smin, sq);
  }
  return smax > S(0) ? std::sqrt(smin / smax) : S(0);
}

/// sigma_min / sigma_max of the factorized J_u, from its triangular factor R (J_u P = Q R has the
/// singular values of R), by hestenesRatio: at a fixed size (withFixedSize, through copies of V)
/// up to a spatial loop's six unknowns, in g.V and g.R beyond. A non-finite R gives NaN; the SVD
/// of R is the fallback if the sweeps do not settle.
template <typename S> S sigmaRatio(GroupDataTpl<S>& g)
{
  const Eigen::Index n = g.R.rows();
  if (n == 0) return S(1);
  const auto& m = g.qr.matrixQR();
  const Eigen::Index rows = std::min(m.rows(), n);
  bool settled = false;
  const S ratio = withFixedSize(n, [&](auto size) -> S {
    constexpr int N = decltype(size)::value;
    if constexpr (N == Eigen::Dynamic) {
      return hestenesRatio<S>(m, rows, g.V, g.R, settled);
    } else {
      Eigen::Matrix<S, N, N> v = g.V.template topLeftCorner<N, N>();
      Eigen::Matrix<S, N, N> w;
      const S r = hestenesRatio<S>(m, rows, v, w, settled);
      g.V.template topLeftCorner<N, N>() = v;
      return r;
    }
  });
  if (settled || std::isnan(ratio)) return ratio;
  g.V.setIdentity();
  return sigmaRatioSvd(g);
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

/// Places group mg at q, writes its scaled residual into g.rhs and each loop's unscaled residual
/// into data.loops; returns the norm of the scaled residual.
template <typename S, typename VecQ>
S evaluateGroup(const ModelTpl<S>& model, DataTpl<S>& data, const Eigen::MatrixBase<VecQ>& q,
                const LoopGroupTpl<S>& mg, GroupDataTpl<S>& g)
{
  placeGroup(model, data, q, mg);
  for (std::size_t li = 0; li < mg.loops.size(); ++li) {
    const int l = mg.loops[li];
    data.loops[static_cast<std::size_t>(l)].residual =
        loopResidual(model, data, model.loops[static_cast<std::size_t>(l)], g.scale, g, static_cast<int>(li));
  }
  for (std::size_t k = 0; k < mg.idle_spins.size(); ++k) {
    Vector3Tpl<S> e, n;
    spinVectors(model, data, mg.idle_spins[k], g.spin_e[k], g.spin_n[k], e, n);
    g.rhs.coeffRef(mg.loopRows() + static_cast<Eigen::Index>(k)) = e.dot(n);
  }
  return g.rhs.norm();
}

/// g.rhs -= J_d x_d, column by column: at a loop's few rows and driven joints Eigen's general
/// matrix-vector kernel spends more in dispatch than in arithmetic.
template <typename S> void subtractDrivenTerm(GroupDataTpl<S>& g)
{
  for (Eigen::Index d = 0; d < g.Jd.cols(); ++d) g.rhs -= g.xd.coeff(d) * g.Jd.col(d);
}

/// The largest change of the unknowns (scaled: radians, or loop sizes) that the predictor takes in
/// one piece; a larger one divides the step (continueGroup).
constexpr double kMaxPredictedChange = 0.1;
/// A corrector may move the unknowns from the predicted point by at most this fraction of the
/// predicted change (or kMinCorrection when that is smaller): more is a jump to another branch.
constexpr double kMaxCorrectionRatio = 0.5;
constexpr double kMinCorrection = 1e-3;
/// Halving the step ends below this change of the driven values (scaled): a limit position.
constexpr double kMinDrivenPiece = 1e-11;
/// A failed continuation whose smallest sigma_min / sigma_max on the way is below this is a
/// limit position (sigma falls as the square root of the distance to a fold); otherwise the
/// corrector failed for another reason (no convergence).
constexpr double kLimitSigma = 1e-3;
/// Line search of the corrector: the full Newton step halved at most this many times.
constexpr int kMaxStepHalvings = 16;
/// A step is followed in at most this many tries of a piece (taken or not): some 500 pieces of
/// at most kMaxPredictedChange, several turns of a crank in one step. Beyond, the driven values
/// moved too far in one step to be followed (the step fails, never a jump).
constexpr int kMaxPieceTries = 1000;

/// First-order predictor of a warm start: the unknowns start from the group's last solution,
/// moved along the solution curve by the change of the driven values, dq_u = -J_u^+ J_d dq_d, on
/// the last solution's Jacobian and factorization (the loop velocity solve with dq_d for qd_d).
/// Newton then starts from a residual of second order in the step. Writes the start into the
/// unknown entries of q: the prediction when its largest scaled change is at most
/// kMaxPredictedChange, the last solution otherwise; returns that largest change (0 when the
/// driven values did not move, infinite when it is not finite).
template <typename S, typename VecQ>
S predictUnknowns(const ModelTpl<S>& model, const LoopGroupTpl<S>& mg, GroupDataTpl<S>& g,
                  Eigen::MatrixBase<VecQ>& q)
{
  for (std::size_t ui = 0; ui < mg.unknowns.size(); ++ui)
    q[mg.unknowns[ui]] = g.last_unknown.coeff(static_cast<Eigen::Index>(ui));
  if (mg.unknowns.empty()) return S(0);
  bool moved = false;
  for (std::size_t di = 0; di < mg.driven.size(); ++di) {
    const int var = mg.driven[di];
    const S d = q[var] - g.last_driven.coeff(static_cast<Eigen::Index>(di));
    moved = moved || d != S(0);
    g.xd.coeffRef(static_cast<Eigen::Index>(di)) = toScaled(model, var, g.scale, d);
  }
  if (!moved) return S(0);
  for (int di : mg.driven_rotations)  // a spherical joint's change is a local increment
    g.xd.template segment<3>(di) = rotationDifference<S>(g.last_driven.template segment<3>(di),
                                                         rotationOf<S>(q, mg.driven[static_cast<std::size_t>(di)]));
  g.rhs.setZero();
  subtractDrivenTerm(g);
  qrSolveInPlace(g.qr, g.rhs, g.x);
  const S change = g.x.cwiseAbs().maxCoeff();
  if (!(change <= S(kMaxPredictedChange)))
    return change == change ? change : std::numeric_limits<S>::infinity();
  for (std::size_t ui = 0; ui < mg.unknowns.size(); ++ui) {
    const int var = mg.unknowns[ui];
    q[var] += fromScaled(model, var, g.scale, g.x.coeff(static_cast<Eigen::Index>(ui)));
  }
  stepRotations(mg, g, g.last_unknown, S(1), q);
  return change;
}

/// The whole turns in an angle beyond 16 pi (8 turns), angle - remainder(angle, 2 pi), exact; 0
/// within it, where the angle's own resolution (eps |angle|, below 1.2e-14) is far inside any
/// tolerance and wrapping would only cost time.
template <typename S> S wholeTurns(S angle)
{
  const S two_pi = S(6.283185307179586476925286766559005768L);
  return std::abs(angle) <= S(8) * two_pi ? S(0) : angle - std::remainder(angle, two_pi);
}

/// Revolute unknowns are iterated as angles of at most 8 turns, where their resolution does not
/// decay with the turns: takes the whole turns off the start (kept in g.turns; the start itself
/// in g.predicted).
template <typename S, typename VecQ>
void takeTurnsOff(const ModelTpl<S>& model, const LoopGroupTpl<S>& mg, GroupDataTpl<S>& g,
                  Eigen::MatrixBase<VecQ>& q)
{
  for (std::size_t ui = 0; ui < mg.unknowns.size(); ++ui) {
    const int var = mg.unknowns[ui];
    const auto u = static_cast<Eigen::Index>(ui);
    g.predicted.coeffRef(u) = q[var];
    const bool angle = model.variables[static_cast<std::size_t>(var)].kind == VariableKind::Theta;
    const S turns = angle ? wholeTurns(S(q[var])) : S(0);
    g.turns.coeffRef(u) = turns;
    if (turns != S(0)) q[var] -= turns;
  }
}

/// Puts the turns of the start back on the unknowns, so that they continue from it.
template <typename S, typename VecQ>
void putTurnsBack(const LoopGroupTpl<S>& mg, const GroupDataTpl<S>& g, Eigen::MatrixBase<VecQ>& q)
{
  for (std::size_t ui = 0; ui < mg.unknowns.size(); ++ui) {
    const S turns = g.turns.coeff(static_cast<Eigen::Index>(ui));
    if (turns != S(0)) q[mg.unknowns[ui]] += turns;
  }
}

/// Damped Newton iteration of one group from the start in q (revolute unknowns wrapped,
/// takeTurnsOff): each step is the least-squares Newton step on the rank-revealing QR of J_u,
/// halved (up to kMaxStepHalvings times) until the scaled residual norm f decreases by the
/// Armijo rule, f_new <= (1 - 1e-4 alpha) f. Returns whether it converged and leaves the
/// iteration count in `it`, the placements and g.rhs at the last point and g.qr factorized there.
/// A start that no step can improve (a local minimum of the residual: the links cannot meet, or
/// rounding above the tolerance) stops the iteration there, not converged.
template <typename S, typename VecQ>
bool newtonIterate(const ModelTpl<S>& model, const ActuationTpl<S>& task, const LoopGroupTpl<S>& mg,
                   DataTpl<S>& data, GroupDataTpl<S>& g, Eigen::MatrixBase<VecQ>& q, bool predicted,
                   const SolverSettingsTpl<S>& settings, int& it)
{
  S f = evaluateGroup(model, data, q, mg, g);
  for (it = 0;; ++it) {
    if (!(f <= std::numeric_limits<S>::max())) {  // NaN or infinite: diverged
      buildGroupJacobian(model, task, mg, data, g);
      g.qr.compute(g.Ju);
      return false;
    }
    // A predicted start is accepted as it is only far inside the tolerance: Newton's last
    // correction lands near machine precision, and so must the corrected prediction.
    const bool first_predicted = predicted && it == 0 && it < settings.max_iterations;
    const bool converged =
        f <= settings.tolerance && !(first_predicted && f > S(0.01) * settings.tolerance);
    // After the predictor the residual is of second order in the step: one correction on the
    // last factorization (J_u of the previous solution) gains as much as a Newton step.
    const bool chord = first_predicted && !converged && f <= S(1e-4);
    if (!chord) {
      buildGroupJacobian(model, task, mg, data, g);
      g.qr.compute(g.Ju);
    }
    if (converged) return true;
    if (it >= settings.max_iterations) return false;
    g.rhs = -g.rhs;
    qrSolveInPlace(g.qr, g.rhs, g.x);
    for (std::size_t ui = 0; ui < mg.unknowns.size(); ++ui)
      g.base.coeffRef(static_cast<Eigen::Index>(ui)) = q[mg.unknowns[ui]];
    S alpha = S(1);
    bool decreased = false;
    for (int halving = 0; halving <= kMaxStepHalvings && !decreased; ++halving, alpha /= S(2)) {
      for (std::size_t ui = 0; ui < mg.unknowns.size(); ++ui) {
        const int var = mg.unknowns[ui];
        q[var] = g.base.coeff(static_cast<Eigen::Index>(ui)) +
                 fromScaled(model, var, g.scale, S(alpha * g.x.coeff(static_cast<Eigen::Index>(ui))));
      }
      stepRotations(mg, g, g.base, alpha, q);
      const S trial = evaluateGroup(model, data, q, mg, g);
      decreased = trial <= (S(1) - S(1e-4) * alpha) * f || trial <= settings.tolerance;
      if (decreased) f = trial;
    }
    if (decreased) continue;
    // No step along the Newton direction lowers the residual: back to the base point, where the
    // factorization is (a failed chord step retries with a new Jacobian).
    for (std::size_t ui = 0; ui < mg.unknowns.size(); ++ui)
      q[mg.unknowns[ui]] = g.base.coeff(static_cast<Eigen::Index>(ui));
    f = evaluateGroup(model, data, q, mg, g);
    if (!chord) return false;
    predicted = false;
  }
}

/// Newton iteration of one group from the start in q (newtonIterate, with the revolute unknowns
/// wrapped while it runs); returns whether it converged and leaves the iteration count in `it`.
/// g.predicted keeps the start.
template <typename S, typename VecQ>
bool closeGroup(const ModelTpl<S>& model, const ActuationTpl<S>& task, const LoopGroupTpl<S>& mg,
                DataTpl<S>& data, GroupDataTpl<S>& g, Eigen::MatrixBase<VecQ>& q, bool predicted,
                const SolverSettingsTpl<S>& settings, int& it)
{
  takeTurnsOff(model, mg, g, q);
  const bool converged = newtonIterate(model, task, mg, data, g, q, predicted, settings, it);
  putTurnsBack(mg, g, q);
  return converged;
}

/// The largest scaled change of the unknowns from the start of the last closeGroup.
template <typename S, typename VecQ>
S correctionSize(const ModelTpl<S>& model, const LoopGroupTpl<S>& mg, const GroupDataTpl<S>& g,
                 const Eigen::MatrixBase<VecQ>& q)
{
  S c = S(0);
  for (std::size_t ui = 0; ui < mg.unknowns.size(); ++ui) {
    const int var = mg.unknowns[ui];
    // Not a rotation vector's components: at a half turn the vector flips to its opposite.
    if (model.variables[static_cast<std::size_t>(var)].kind == VariableKind::Rotation) continue;
    c = std::max(c, std::abs(toScaled(model, var, g.scale, S(q[var] - g.predicted.coeff(static_cast<Eigen::Index>(ui))))));
  }
  for (int ui : mg.unknown_rotations)  // a spherical joint's change as one rotation
    c = std::max(c, rotationDifference<S>(g.predicted.template segment<3>(ui),
                                          rotationOf<S>(q, mg.unknowns[static_cast<std::size_t>(ui)]))
                        .cwiseAbs()
                        .maxCoeff());
  return c;
}

/// J_u with each loop's rows turned from k's frame into the orientation of the loop's ancestor
/// link (in out), so that J_u at two poses can be compared; the idle spins' rows (dot products,
/// of no frame) as they are. Written out: the matrices are a few rows and columns.
template <typename S>
void orientedJacobian(const ModelTpl<S>& model, const LoopGroupTpl<S>& mg, const DataTpl<S>& data,
                      const MatrixXTpl<S>& ju, MatrixXTpl<S>& out)
{
  if (!mg.idle_spins.empty()) {
    const auto n = static_cast<Eigen::Index>(mg.idle_spins.size());
    out.bottomRows(n) = ju.bottomRows(n);
  }
  for (std::size_t li = 0; li < mg.loops.size(); ++li) {
    const auto& loop = model.loops[static_cast<std::size_t>(mg.loops[li])];
    const Eigen::Index row = 6 * static_cast<Eigen::Index>(li);
    if (loop.child_link == loop.ancestor) {  // closing into its ancestor: already in its frame
      out.middleRows(row, 6) = ju.middleRows(row, 6);
      continue;
    }
    // The closing link's orientation in the ancestor's frame: what the loop's own motion turns,
    // not the joints above it (which a group's closure may see from the last step).
    const Matrix3Tpl<S> r = data.oMi[static_cast<std::size_t>(loop.ancestor)].linear().transpose() *
                            data.oMi[static_cast<std::size_t>(loop.child_link)].linear();
    for (Eigen::Index c = 0; c < ju.cols(); ++c)
      for (Eigen::Index block = row; block < row + 6; block += 3)
        for (Eigen::Index i = 0; i < 3; ++i)
          out.coeffRef(block + i, c) = r.coeff(i, 0) * ju.coeff(block, c) + r.coeff(i, 1) * ju.coeff(block + 1, c) +
                                       r.coeff(i, 2) * ju.coeff(block + 2, c);
  }
}

/// Sign of the determinant of a square matrix by Gaussian elimination with partial pivoting
/// (overwrites it): +1, -1, or 0 when singular.
template <typename Mat> int determinantSign(Mat& m)
{
  using S = typename Mat::Scalar;
  const Eigen::Index n = m.rows();
  int sign = 1;
  for (Eigen::Index k = 0; k < n; ++k) {
    Eigen::Index p = k;
    for (Eigen::Index r = k + 1; r < n; ++r)
      if (std::abs(m.coeff(r, k)) > std::abs(m.coeff(p, k))) p = r;
    if (!(m.coeff(p, k) != S(0))) return 0;
    if (p != k) {
      for (Eigen::Index c = k; c < n; ++c) std::swap(m.coeffRef(p, c), m.coeffRef(k, c));
      sign = -sign;
    }
    if (m.coeff(k, k) < S(0)) sign = -sign;
    for (Eigen::Index r = k + 1; r < n; ++r) {
      const S f = m.coeff(r, k) / m.coeff(k, k);
      for (Eigen::Index c = k + 1; c < n; ++c) m.coeffRef(r, c) -= f * m.coeff(k, c);
    }
  }
  return sign;
}

/// Whether J_u turned through a singular matrix since the last solution: det(J_last^T J_u) < 0,
/// both in each loop's ancestor's orientation (J_last^T J_last is positive definite, and the
/// determinant of J_last^T J_u changes sign only where J_u loses rank on the way). With the
/// driven values still advancing, that is a change point crossed, not a fold. Keeps the oriented
/// J_u as the next step's J_last.
template <typename S>
bool crossedChangePoint(const ModelTpl<S>& model, const LoopGroupTpl<S>& mg, const DataTpl<S>& data,
                        GroupDataTpl<S>& g, bool have_last)
{
  if (g.Ju.cols() == 0) return false;
  orientedJacobian(model, mg, data, g.Ju, g.Ju_oriented);
  bool crossed = false;
  if (have_last) {
    // J_last^T J_u, at a fixed size up to six unknowns (withFixedSize), in g.gram beyond.
    const auto turned = [&g](auto& gram) {
      for (Eigen::Index b = 0; b < gram.cols(); ++b)
        for (Eigen::Index a = 0; a < gram.rows(); ++a)
          gram.coeffRef(a, b) = g.Ju_last.col(a).dot(g.Ju_oriented.col(b));
      return determinantSign(gram) < 0;
    };
    crossed = withFixedSize(g.Ju.cols(), [&](auto size) {
      constexpr int N = decltype(size)::value;
      if constexpr (N == Eigen::Dynamic) {
        return turned(g.gram);
      } else {
        Eigen::Matrix<S, N, N> gram;
        return turned(gram);
      }
    });
  }
  g.Ju_last.swap(g.Ju_oriented);
  return crossed;
}

/// How a group's step ended.
enum class StepEnd { Closed, LimitPosition, NoConvergence };

/// What a group's step took: Newton corrections (over every piece), substeps, whether it crossed
/// a change point, and for a step that ended at a limit the fraction of the way reached.
template <typename S> struct GroupStepTpl {
  StepEnd end = StepEnd::Closed;
  int iterations = 0;
  int substeps = 0;
  bool change_point = false;
  S fraction = S(1);
  S sigma = S(0);       ///< at the solution (or at the last closed point before a failure)
  S sigma_low = S(1);   ///< the smallest on the way
  S sigma_before = S(0);  ///< at the last solution, where a warm step starts
  bool too_far = false;   ///< ended after kMaxPieceTries tries (NoConvergence)
};

/// Keeps the closed solution in q as the group's last one (the predictor's base).
template <typename S, typename VecQ>
void keepSolution(const LoopGroupTpl<S>& mg, GroupDataTpl<S>& g, const Eigen::MatrixBase<VecQ>& q, S sigma)
{
  for (std::size_t di = 0; di < mg.driven.size(); ++di)
    g.last_driven.coeffRef(static_cast<Eigen::Index>(di)) = q[mg.driven[di]];
  for (std::size_t ui = 0; ui < mg.unknowns.size(); ++ui)
    g.last_unknown.coeffRef(static_cast<Eigen::Index>(ui)) = q[mg.unknowns[ui]];
  g.sigma = sigma;
}

/// Back to the group's last solution: q's loop entries, the placements, J_u and its
/// factorization there (which the predictor needs).
template <typename S, typename VecQ>
void restoreSolution(const ModelTpl<S>& model, const ActuationTpl<S>& task, const LoopGroupTpl<S>& mg,
                     DataTpl<S>& data, GroupDataTpl<S>& g, Eigen::MatrixBase<VecQ>& q)
{
  for (std::size_t di = 0; di < mg.driven.size(); ++di)
    q[mg.driven[di]] = g.last_driven.coeff(static_cast<Eigen::Index>(di));
  for (std::size_t ui = 0; ui < mg.unknowns.size(); ++ui)
    q[mg.unknowns[ui]] = g.last_unknown.coeff(static_cast<Eigen::Index>(ui));
  evaluateGroup(model, data, q, mg, g);
  buildGroupJacobian(model, task, mg, data, g);
  g.qr.compute(g.Ju);
}

/// The size of group mg's loops at the placed (assembled) pose: per loop, the points of the
/// joint axes nearest the centroid of the joint origins, and their largest distance from their
/// own centroid; the largest over the loops. As loopLengthScale does at q = 0, but at the pose
/// the mechanism is in and from the axes, so that where a joint's frame sits on its axis (DH or
/// URDF) does not change it. Returns `fallback` for a degenerate loop.
template <typename S>
S assembledScale(const ModelTpl<S>& model, const LoopGroupTpl<S>& mg, const DataTpl<S>& data, S fallback)
{
  S scale = S(0);
  for (int l : mg.loops) {
    const auto& loop = model.loops[static_cast<std::size_t>(l)];
    Vector3Tpl<S> centroid = Vector3Tpl<S>::Zero();
    for (int ji : loop.joints) {
      const auto& j = model.joints[static_cast<std::size_t>(ji)];
      centroid += data.oMi[static_cast<std::size_t>(j.parent)] * j.pre.translation();
    }
    centroid /= S(loop.joints.size());
    Vector3Tpl<S> mean = Vector3Tpl<S>::Zero();
    S size = S(0);
    // Two passes: the nearest points, then their spread about their own centroid.
    for (int pass = 0; pass < 2; ++pass) {
      for (int ji : loop.joints) {
        const auto& j = model.joints[static_cast<std::size_t>(ji)];
        const TransformTpl<S> frame = data.oMi[static_cast<std::size_t>(j.parent)] * j.pre;
        Vector3Tpl<S> p = frame.translation();
        if (j.type != JointType::Fixed && j.type != JointType::Spherical) {  // a point: no axis
          const Vector3Tpl<S> z = frame.linear().col(2);
          p += z * z.dot(centroid - p);
        }
        if (pass == 0)
          mean += p;
        else
          size = std::max(size, (p - mean).norm());
      }
      if (pass == 0) mean /= S(loop.joints.size());
    }
    scale = std::max(scale, size);
  }
  return scale > S(1e-9) * fallback && std::isfinite(scale) ? scale : fallback;
}

/// A cold step of one group (a new Data, after resetWarmStart or a failure): damped Newton from
/// the unknown entries of q; once closed, the rows are rescaled by the assembled loops' size
/// (assembledScale) and the iteration confirms the tolerance at that scale.
template <typename S, typename VecQ>
GroupStepTpl<S> assembleGroup(const ModelTpl<S>& model, const ActuationTpl<S>& task,
                              const LoopGroupTpl<S>& mg, DataTpl<S>& data, GroupDataTpl<S>& g,
                              Eigen::MatrixBase<VecQ>& q, const SolverSettingsTpl<S>& settings)
{
  GroupStepTpl<S> step;
  g.scale = mg.scale;
  if (!mg.idle_spins.empty()) {  // held where the step starts
    placeGroup(model, data, q, mg);
    setSpinHolds(model, mg, data, g);
  }
  bool converged = closeGroup(model, task, mg, data, g, q, false, settings, step.iterations);
  if (converged) {
    const S assembled = assembledScale(model, mg, data, mg.scale);
    if (assembled != g.scale) {
      g.scale = assembled;
      int more = 0;
      converged = closeGroup(model, task, mg, data, g, q, false, settings, more);
      step.iterations += more;
    }
  }
  step.sigma = step.sigma_low = sigmaRatio(g);
  // A rank loss is a dead point whether or not Newton reached the tolerance: at an exact fold it
  // converges only linearly.
  if (step.sigma < settings.dead_point_tolerance)
    step.end = StepEnd::LimitPosition;
  else if (!converged)
    step.end = StepEnd::NoConvergence;
  if (step.end == StepEnd::Closed) {
    keepSolution(mg, g, q, step.sigma);
    crossedChangePoint(model, mg, data, g, false);
  }
  return step;
}

/// A warm step of one group: continuation from its last solution to the driven values in q.
/// Each piece is predicted (predictUnknowns) and corrected (closeGroup); a piece is taken when
/// the corrector converges, sigma stays above the dead-point tolerance and the correction is
/// small beside the prediction (kMaxCorrectionRatio: no jump to another branch). Otherwise the
/// piece is halved and tried again from the last solution; a taken piece doubles the next. The
/// step ends closed at q's driven values, or, when the piece falls below kMinDrivenPiece, at a
/// limit position (or a failed corrector, or after kMaxPieceTries tries) between the last solution
/// and them; the Data is then at
/// the last closed point, the driven entries of q as given.
template <typename S, typename VecQ>
GroupStepTpl<S> continueGroup(const ModelTpl<S>& model, const ActuationTpl<S>& task,
                              const LoopGroupTpl<S>& mg, DataTpl<S>& data, GroupDataTpl<S>& g,
                              Eigen::MatrixBase<VecQ>& q, const SolverSettingsTpl<S>& settings)
{
  GroupStepTpl<S> step;
  step.sigma_low = step.sigma_before = g.sigma;
  S span = S(0);  // the step's largest scaled change of a driven value
  for (std::size_t di = 0; di < mg.driven.size(); ++di) {
    const auto d = static_cast<Eigen::Index>(di);
    g.from_driven.coeffRef(d) = g.last_driven.coeff(d);
    g.to_driven.coeffRef(d) = q[mg.driven[di]];
    span = std::max(span, std::abs(toScaled(model, mg.driven[di], g.scale, S(g.to_driven.coeff(d) - g.from_driven.coeff(d)))));
  }
  const S min_piece = span > S(0) ? S(kMinDrivenPiece) / span : S(1);
  S done = S(0), piece = S(1);
  for (int tries = 1;; ++tries) {
    const bool last = piece >= S(1) - done;
    const S to = last ? S(1) : done + piece;
    for (std::size_t di = 0; di < mg.driven.size(); ++di) {
      const auto d = static_cast<Eigen::Index>(di);
      q[mg.driven[di]] = last ? g.to_driven.coeff(d)
                              : g.from_driven.coeff(d) + to * (g.to_driven.coeff(d) - g.from_driven.coeff(d));
    }
    const S predicted = predictUnknowns(model, mg, g, q);
    bool taken = false, solved = false;
    if (predicted <= S(kMaxPredictedChange)) {
      int it = 0;
      const bool converged = closeGroup(model, task, mg, data, g, q, predicted > S(0), settings, it);
      step.iterations += it;
      solved = true;
      const S sigma = sigmaRatio(g);
      if (converged) step.sigma_low = std::min(step.sigma_low, sigma);
      const S allowed = std::max(S(kMaxCorrectionRatio) * predicted, S(kMinCorrection));
      taken = converged && sigma >= settings.dead_point_tolerance && correctionSize(model, mg, g, q) <= allowed;
      if (taken) {
        step.change_point = crossedChangePoint(model, mg, data, g, true) || step.change_point;
        keepSolution(mg, g, q, sigma);
        step.sigma = sigma;
      }
    }
    if (taken) {
      done = to;
      if (last) return step;
      ++step.substeps;
      piece *= S(2);
    }
    step.too_far = tries >= kMaxPieceTries;
    if (taken && !step.too_far) continue;
    if (piece <= min_piece || !(span > S(0)) || step.too_far) {
      step.end = step.sigma_low < S(kLimitSigma) && !step.too_far ? StepEnd::LimitPosition : StepEnd::NoConvergence;
      step.fraction = done;
      step.sigma = g.sigma;
      restoreSolution(model, task, mg, data, g, q);
      for (std::size_t di = 0; di < mg.driven.size(); ++di)
        q[mg.driven[di]] = g.to_driven.coeff(static_cast<Eigen::Index>(di));
      return step;
    }
    piece /= S(2);
    if (solved) restoreSolution(model, task, mg, data, g, q);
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
    g.xd.coeffRef(static_cast<Eigen::Index>(di)) = toScaled(model, var, g.scale, S(x[var]));
  }
  if (!extra) g.rhs.setZero();
  subtractDrivenTerm(g);
  qrSolveInPlace(g.qr, g.rhs, g.x);
  for (std::size_t ui = 0; ui < mg.unknowns.size(); ++ui) {
    const int var = mg.unknowns[ui];
    x[var] = fromScaled(model, var, g.scale, g.x.coeff(static_cast<Eigen::Index>(ui)));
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
/// Per group of loops:
/// - a cold Data (new, after resetWarmStart, or after a failed closure) starts from the unknown
///   entries of q as given (the estimates): damped Newton (a line search on the scaled residual),
///   then the rows are rescaled by the size of the assembled loops;
/// - a warm Data (its last closure succeeded) continues from the last solution to the new driven
///   values (detail::continueGroup): a first-order predictor along the solution curve, the damped
///   Newton corrector (its first correction on the last factorization when the predicted residual
///   is small), and the step divided into substeps where a piece would move the unknowns too far,
///   fails to converge, or converges away from its prediction (another assembly branch). The
///   unknown entries of q are not read. A limit position between the last solution and the new
///   driven values ends the step with status DeadPoint and `between_steps` set: the group's
///   last_driven then holds the driven values of the last closed point before it.
/// Revolute unknowns beyond 8 turns are iterated with their whole turns taken off and returned
/// continuous from their start.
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
  // Each joint is placed once in its final place (buildPlacementLists): first what no group
  // moves, then per group what its Newton evaluations re-place, and after it what it finished.
  for (int ji : task.place_first) detail::placeTreeJoint(model, data, q, ji);
  for (int gi = 0; gi < static_cast<int>(task.groups.size()); ++gi) {
    const LoopGroupTpl<S>& mg = task.groups[static_cast<std::size_t>(gi)];
    GroupDataTpl<S>& g = data.groups[static_cast<std::size_t>(gi)];
    for (int ji : mg.place_start) detail::placeTreeJoint(model, data, q, ji);
    const bool warm = g.warm;
    const detail::GroupStepTpl<S> step = warm ? detail::continueGroup(model, task, mg, data, g, q, settings)
                                              : detail::assembleGroup(model, task, mg, data, g, q, settings);
    for (int l : mg.loops) {
      auto& report = data.loops[static_cast<std::size_t>(l)];
      report.iterations = step.iterations;
      report.sigma_min = step.sigma;
      report.substeps = step.substeps;
      report.change_point = step.change_point;
    }
    g.warm = step.end == detail::StepEnd::Closed;
    if (result.status == SolveStatus::Ok && step.end != detail::StepEnd::Closed) {
      result.status = step.end == detail::StepEnd::LimitPosition ? SolveStatus::DeadPoint : SolveStatus::NoConvergence;
      result.group = gi;
      result.loop = mg.loops.front();
      result.iterations = step.iterations;
      result.residual = data.loops[static_cast<std::size_t>(mg.loops.front())].residual;
      for (int l : mg.loops)
        result.residual = std::max(result.residual, data.loops[static_cast<std::size_t>(l)].residual);
      result.sigma_min = step.sigma;
      result.between_steps = warm;
      result.fraction = step.fraction;
      result.sigma_before = step.sigma_before;
      result.too_far = step.too_far;
    }
    result.iterations = std::max(result.iterations, step.iterations);
    result.substeps += step.substeps;
    for (int ji : mg.place_after) {
      if (model.joints[static_cast<std::size_t>(ji)].cut)
        detail::placeJoint(model, data, q, ji);
      else
        detail::placeTreeJoint(model, data, q, ji);
    }
  }
  data.closed = result.status == SolveStatus::Ok;
  return result;
}

/// Makes the next solveLoopClosure start from the unknown entries of q (new estimates, or a jump
/// to another configuration) instead of continuing from the last solution. Nothing of the steps
/// before is kept (the dead-point measure's start vectors and the assembled length scale
/// included): the next step gives the numbers a new Data gives.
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
      for (std::size_t ji = 0; ji < loop.joints.size(); ++ji) {
        const auto& j = model.joints[static_cast<std::size_t>(loop.joints[ji])];
        if (j.var_count == 1)
          b += S(loop.signs[ji]) *
               spatial::bracket<S>(data.v[static_cast<std::size_t>(j.parent)],
                                   data.axis[static_cast<std::size_t>(j.var_first)]) *
               qd[j.var_first];
        else if (j.var_count > 1)
          b += S(loop.signs[ji]) * detail::jointVelocityProduct(j, data, data.v[static_cast<std::size_t>(j.parent)], qd);
      }
      Vector6Tpl<S> bk = spatial::adjoint<S>(k_T_0, b);
      bk.template head<3>() /= g.scale;
      detail::shiftToCutPoint(bk, Vector3Tpl<S>(loop.cut_point / g.scale));
      g.rhs.template segment<6>(6 * static_cast<Eigen::Index>(li)) = -bk;
    }
    // An idle spin's hold h = (R e) . n = w . (e x m) at the rate level, m = R^T n, w the
    // joint's relative angular velocity; its second derivative adds w . (e x (w x m)).
    for (std::size_t k = 0; k < mg.idle_spins.size(); ++k) {
      const IdleSpin& spin = mg.idle_spins[k];
      Vector3Tpl<S> e, n;
      detail::spinVectors(model, data, spin, g.spin_e[k], g.spin_n[k], e, n);
      const int first = model.joints[static_cast<std::size_t>(spin.joint)].var_first;
      Vector3Tpl<S> w = Vector3Tpl<S>::Zero();
      for (int i = 0; i < 3; ++i) w += data.axis[static_cast<std::size_t>(first + i)].template tail<3>() * qd[first + i];
      g.rhs.coeffRef(mg.loopRows() + static_cast<Eigen::Index>(k)) = w.squaredNorm() * e.dot(n) - w.dot(n) * e.dot(w);
    }
    detail::solveGroupRates(model, mg, g, qdd, true);
  }
}

}  // namespace mixedloop
