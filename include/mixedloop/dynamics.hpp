#pragma once
// Inverse dynamics of a mixed-loop robot: the effort of every driven joint and the reaction wrench
// of every joint, loops included (thesis chapter III, generalized).
//
// The thesis runs Newton-Euler from the end effector to the loop (eq. 42-66), then the five-bar by
// D'Alembert statics as one 15 x 15 system (eq. 67-69). The general form that contains both: the
// wrench w_c of every cut joint is an unknown; the Newton-Euler backward pass over the spanning
// tree makes every tree-joint wrench affine in them, W_j = W0_j + sum(+-w_c) over the loops through
// joint j (with the loop's signs); passive joints carry no effort along their axes, which is a
// small linear system A w = b per loop group, one row per passive variable. A planar loop leaves
// the out-of-plane components of w (force along the normal, moments about in-plane axes) statically
// indeterminate: w = w_p + N z over the null space N of A. The rule that picks z does not depend
// on which joint is the cut: z minimizes the sum, over every joint of the group's loops (tree and
// cut joints), of |f_j|^2 + |m_j / L|^2, with m_j the reaction's moment about the joint's origin
// and L the size of the assembled loops, so the loads the loop cannot decide are shared among its
// joints by least squares (the thesis sends them to the base joint; both agree when they are zero).
//
// Wrenches inside are (force, moment about the base origin), paired with the base-frame twists of
// kinematics.hpp: the power of wrench W on twist V is W . V.

#include <mixedloop/analysis.hpp>

#include <Eigen/SVD>

#include <string>
#include <vector>

namespace mixedloop {

/// A constant external load on a link: force and moment (about `point`), in the base frame, or in
/// the link's frame when `in_link_frame`; `point` is in the link's frame (the run configuration's
/// `loads`).
template <typename S> struct LoadTpl {
  int link = 0;
  Vector3Tpl<S> point = Vector3Tpl<S>::Zero();
  Vector3Tpl<S> force = Vector3Tpl<S>::Zero();
  Vector3Tpl<S> moment = Vector3Tpl<S>::Zero();
  bool in_link_frame = false;

  template <typename T> LoadTpl<T> cast() const
  {
    return {link, point.template cast<T>(), force.template cast<T>(), moment.template cast<T>(),
            in_link_frame};
  }
};

using Load = LoadTpl<double>;

/// Checks loads against a model: an existing link other than the ground, finite values. Throws
/// ModelError(Entity::Load, i) naming load i.
template <typename S> void checkLoads(const ModelTpl<S>& model, const std::vector<LoadTpl<S>>& loads)
{
  for (std::size_t i = 0; i < loads.size(); ++i) {
    const auto& l = loads[i];
    const int index = static_cast<int>(i);
    if (l.link < 0 || l.link >= model.nlinks())
      detail::throwModelError(Entity::Load, index, "no link " + std::to_string(l.link));
    if (l.link == 0) detail::throwModelError(Entity::Load, index, "a load on the ground link has no effect");
    if (!l.point.allFinite() || !l.force.allFinite() || !l.moment.allFinite())
      detail::throwModelError(Entity::Load, index, "load values are not finite");
  }
}

/// Self-checks of one dynamics step, both relative. They are consistency checks of the solve
/// (the same equations evaluated another way), not validations against an independent result.
template <typename S> struct DynamicsReportTpl {
  /// Largest force / moment imbalance over the links (joint wrenches + gravity + loads against the
  /// rate of change of momentum), relative to the largest wrench involved.
  S wrench_imbalance = S(0);
  /// sum(effort * qd) + power of loads - d/dt(kinetic + potential energy), relative to the sum of
  /// the magnitudes of those terms.
  S power_residual = S(0);
};

using DynamicsReport = DynamicsReportTpl<double>;

namespace detail {

/// Rate of change of a link's kinetic and potential energy, term by term (for the power check).
template <typename S> struct EnergyRateTpl {
  S kin_lin = S(0);  ///< m vc . ac
  S kin_rot = S(0);  ///< w . (I_w alpha)
  S pot = S(0);      ///< -m g . vc
};

/// Inertial minus applied wrench of one link (what its joints must supply), moment about the base
/// origin, and the rates of its energies. Reads data.oMi, data.v, data.a. The inertia acts in the
/// link frame (R I R^T x = R (I (R^T x))), which spares the two 3 x 3 products of I_w.
template <typename S>
Vector6Tpl<S> linkNetWrench(const ModelTpl<S>& model, const DataTpl<S>& data, int link,
                            EnergyRateTpl<S>* rate = nullptr)
{
  const auto l = static_cast<std::size_t>(link);
  const InertiaTpl<S>& in = model.links[l].inertia;
  const TransformTpl<S>& oMi = data.oMi[l];
  const Matrix3Tpl<S> r = oMi.linear();
  const Vector3Tpl<S> w = data.v[l].template tail<3>();
  const Vector3Tpl<S> alpha = data.a[l].template tail<3>();
  const Vector3Tpl<S> c = oMi * in.com;
  const Vector3Tpl<S> vc = pointVelocity<S>(data.v[l], c);
  const Vector3Tpl<S> ac = pointAcceleration<S>(data.v[l], data.a[l], c, vc);
  const Vector3Tpl<S> w_l = r.transpose() * w;
  const Vector3Tpl<S> i_alpha_l = in.inertia * (r.transpose() * alpha);
  const Vector3Tpl<S> i_w_l = in.inertia * w_l;
  Vector6Tpl<S> net;
  // Rate of change of linear momentum, and of angular momentum about the base origin.
  const Vector3Tpl<S> f = in.mass * (ac - model.gravity);
  net.template head<3>() = f;
  net.template tail<3>() = r * (i_alpha_l + w_l.cross(i_w_l)) + c.cross(f);
  if (rate) {
    rate->kin_lin = in.mass * vc.dot(ac);
    rate->kin_rot = w_l.dot(i_alpha_l);
    rate->pot = -in.mass * model.gravity.dot(vc);
  }
  return net;
}

template <typename S>
Vector6Tpl<S> loadWrench(const LoadTpl<S>& load, const TransformTpl<S>& oMi)
{
  const Vector3Tpl<S> f = load.in_link_frame ? Vector3Tpl<S>(oMi.linear() * load.force) : load.force;
  const Vector3Tpl<S> m = load.in_link_frame ? Vector3Tpl<S>(oMi.linear() * load.moment) : load.moment;
  Vector6Tpl<S> out;
  out.template head<3>() = f;
  out.template tail<3>() = m + (oMi * load.point).cross(f);
  return out;
}

/// Origin of the joint frame fixed in the parent (0_T_parent * pre), where reactions take moments.
template <typename S>
Vector3Tpl<S> jointOrigin(const ModelTpl<S>& model, const DataTpl<S>& data, int joint)
{
  const auto& j = model.joints[static_cast<std::size_t>(joint)];
  return data.oMi[static_cast<std::size_t>(j.parent)] * j.pre.translation();
}

/// Moment of a (force, moment about the base origin) wrench shifted to point p.
template <typename S> Vector6Tpl<S> shiftMoment(const Vector6Tpl<S>& w0, const Vector3Tpl<S>& p)
{
  Vector6Tpl<S> out = w0;
  out.template tail<3>() -= p.cross(w0.template head<3>());
  return out;
}

}  // namespace detail

namespace detail {

/// Per link, net0 = inertial wrench - gravity - loads; the energy rates into data.
template <typename S>
void linkNetWrenches(const ModelTpl<S>& model, DataTpl<S>& data, const std::vector<LoadTpl<S>>& loads)
{
  S de = S(0), de_scale = S(0);  // d/dt (kinetic + potential energy), and its scale
  for (int l = 1; l < model.nlinks(); ++l) {
    EnergyRateTpl<S> rate;
    data.net0[static_cast<std::size_t>(l)] = linkNetWrench(model, data, l, &rate);
    de += rate.kin_lin + rate.kin_rot + rate.pot;
    de_scale += std::abs(rate.kin_lin) + std::abs(rate.kin_rot) + std::abs(rate.pot);
  }
  data.energy_rate = de;
  data.energy_rate_scale = de_scale;
  for (const auto& load : loads)
    data.net0[static_cast<std::size_t>(load.link)] -= loadWrench(load, data.oMi[static_cast<std::size_t>(load.link)]);
}

/// Newton-Euler backward pass over the tree, without the cut-joint wrenches: W0_j is what tree
/// joint j must transmit to move everything beyond it.
template <typename S> void treeBackwardPass(const ModelTpl<S>& model, DataTpl<S>& data)
{
  for (int l = 1; l < model.nlinks(); ++l) {
    const int tj = model.links[static_cast<std::size_t>(l)].tree_joint;
    data.joint0[static_cast<std::size_t>(tj)] = data.net0[static_cast<std::size_t>(l)];
  }
  for (auto it = model.tree_order.rbegin(); it != model.tree_order.rend(); ++it) {
    const auto& j = model.joints[static_cast<std::size_t>(*it)];
    if (j.parent != 0) {
      const int ptj = model.links[static_cast<std::size_t>(j.parent)].tree_joint;
      data.joint0[static_cast<std::size_t>(ptj)] += data.joint0[static_cast<std::size_t>(*it)];
    }
  }
}

/// H block (a, b) += s K_a^T K_b for two different loops a, b through one joint (addLoopJoint).
template <typename S>
void addHessianBlock(GroupStaticsTpl<S>& st, int a, int b, const Vector3Tpl<S>& da, const Vector3Tpl<S>& db, S s, S c)
{
  auto h = st.hessian.template block<6, 6>(6 * a, 6 * b);
  h.template topLeftCorner<3, 3>() += s * ((S(1) + da.dot(db)) * Matrix3Tpl<S>::Identity() - db * da.transpose());
  h.template topRightCorner<3, 3>() -= (s * c) * spatial::skew(da);
  h.template bottomLeftCorner<3, 3>() += (s * c) * spatial::skew(db);
  h.template bottomRightCorner<3, 3>().diagonal().array() += s * c * c;
}

/// The sums a loop's diagonal block of H is made of (K^T K depends on d only through d and d d^T):
/// the number of joints, sum d, and sum d d^T (xx, yy, zz, xy, xz, yz), in st.loop_sums.
template <typename S> void addToLoopSums(GroupStaticsTpl<S>& st, int loop, const Vector3Tpl<S>& d)
{
  S* m = st.loop_sums.data() + 10 * loop;
  m[0] += S(1);
  m[1] += d.x();
  m[2] += d.y();
  m[3] += d.z();
  m[4] += d.x() * d.x();
  m[5] += d.y() * d.y();
  m[6] += d.z() * d.z();
  m[7] += d.x() * d.y();
  m[8] += d.x() * d.z();
  m[9] += d.y() * d.z();
}

/// H's diagonal block of a loop from its sums: sum K^T K = [n I + sum(|d|^2 I - d d^T), -c [sum d]x;
/// c [sum d]x, n c^2 I].
template <typename S> void addLoopBlock(GroupStaticsTpl<S>& st, int loop, S c)
{
  const S* m = st.loop_sums.data() + 10 * loop;
  const S n = m[0], trace = m[4] + m[5] + m[6];
  Matrix3Tpl<S> top;
  top << n + trace - m[4], -m[7], -m[8], -m[7], n + trace - m[5], -m[9], -m[8], -m[9], n + trace - m[6];
  const Matrix3Tpl<S> cross = c * spatial::skew(Vector3Tpl<S>(m[1], m[2], m[3]));
  auto h = st.hessian.template block<6, 6>(6 * loop, 6 * loop);
  h.template topLeftCorner<3, 3>() += top;
  h.template topRightCorner<3, 3>() -= cross;
  h.template bottomLeftCorner<3, 3>() += cross;
  h.template bottomRightCorner<3, 3>().diagonal().array() += n * c * c;
}

/// Adds one tree joint of a loop group to the quadratic form of the reactions' squared sum in the
/// scaled cut-joint wrenches x (reactionQuadraticForm): the joint's reaction, in (force, moment
/// about its origin p / L), is Y = y0 + sum_l s_l K_l x_l with K_l = [I 0; [d_l]x c I],
/// d_l = (o_l - p) / L, c = (the task's scale) / L; H += sum s_a s_b K_a^T K_b, g += sum s_a K_a^T y0.
template <typename S>
void addLoopJoint(const DataTpl<S>& data, const LoopGroupTpl<S>& mg, const int* signs,
                  const Vector3Tpl<S>& p, const Vector6Tpl<S>& y0, S inv_l, S c, GroupStaticsTpl<S>& st)
{
  const int nl = static_cast<int>(mg.loops.size());
  const auto offset = [&](int li) -> Vector3Tpl<S> {
    return (data.oMj[static_cast<std::size_t>(mg.place_cut[static_cast<std::size_t>(li)])].translation() - p) * inv_l;
  };
  for (int a = 0; a < nl; ++a) {
    const int sa = signs[a];
    if (sa == 0) continue;
    const Vector3Tpl<S> da = offset(a);
    st.gradient.template segment<3>(6 * a) += S(sa) * (y0.template head<3>() - da.cross(y0.template tail<3>()));
    st.gradient.template segment<3>(6 * a + 3) += S(sa) * c * y0.template tail<3>();
    addToLoopSums(st, a, da);
    for (int b = 0; b < nl; ++b)
      if (b != a && signs[b] != 0) addHessianBlock(st, a, b, da, offset(b), S(sa * signs[b]), c);
  }
}

/// a <- its Cholesky factor L (a = L L^T) in its lower triangle, for a symmetric positive
/// definite a; N, when given, is its size (a single loop's 6, so that the loops unroll).
template <int N, typename S> void choleskyInPlace(MatrixXTpl<S>& a)
{
  const Eigen::Index n = N == Eigen::Dynamic ? a.rows() : N;
  for (Eigen::Index j = 0; j < n; ++j) {
    S d = a.coeff(j, j);
    for (Eigen::Index k = 0; k < j; ++k) d -= a.coeff(j, k) * a.coeff(j, k);
    d = std::sqrt(d);
    a.coeffRef(j, j) = d;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      S v = a.coeff(i, j);
      for (Eigen::Index k = 0; k < j; ++k) v -= a.coeff(i, k) * a.coeff(j, k);
      a.coeffRef(i, j) = v / d;
    }
  }
}

/// x <- L^-1 x, column by column, for the lower-triangular factor of choleskyInPlace.
template <int N, typename S, typename X> void forwardSubstitute(const MatrixXTpl<S>& l, X& x)
{
  const Eigen::Index n = N == Eigen::Dynamic ? l.rows() : N;
  for (Eigen::Index c = 0; c < x.cols(); ++c)
    for (Eigen::Index i = 0; i < n; ++i) {
      S v = x.coeff(i, c);
      for (Eigen::Index k = 0; k < i; ++k) v -= l.coeff(i, k) * x.coeff(k, c);
      x.coeffRef(i, c) = v / l.coeff(i, i);
    }
}

/// x <- L^-T x for the lower-triangular factor of choleskyInPlace.
template <int N, typename S> void backSubstituteTransposed(const MatrixXTpl<S>& l, VectorXTpl<S>& x)
{
  const Eigen::Index n = N == Eigen::Dynamic ? l.rows() : N;
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    S v = x.coeff(i);
    for (Eigen::Index k = i + 1; k < n; ++k) v -= l.coeff(k, i) * x.coeff(k);
    x.coeffRef(i) = v / l.coeff(i, i);
  }
}

/// The quadratic form of the reactions' squared sum over the joints of the group's loops (tree
/// and cut joints), in the scaled cut-joint wrenches x: sum_j |Y_j|^2 = x^T H x + 2 g^T x + const
/// (addLoopJoint), into st.hessian and st.gradient. H is positive definite: each loop's cut joint
/// alone contributes K^T K, K invertible. Reads data.joint_origin and data.joint0 (tree only).
template <typename S>
void reactionQuadraticForm(const LoopGroupTpl<S>& mg, const DataTpl<S>& data, GroupStaticsTpl<S>& st, S loop_size)
{
  const int nl = static_cast<int>(mg.loops.size());
  const S inv_l = S(1) / loop_size, c = mg.scale * inv_l;
  st.hessian.setZero();
  st.gradient.setZero();
  st.loop_sums.setZero();
  for (std::size_t k = 0; k < mg.loop_tree_joints.size(); ++k) {
    const int j = mg.loop_tree_joints[k];
    const Vector3Tpl<S>& p = data.joint_origin[static_cast<std::size_t>(j)];
    const Vector6Tpl<S>& w0 = data.joint0[static_cast<std::size_t>(j)];
    Vector6Tpl<S> y0;
    y0.template head<3>() = w0.template head<3>();
    y0.template tail<3>() = (w0.template tail<3>() - p.cross(w0.template head<3>())) * inv_l;
    addLoopJoint(data, mg, mg.loop_tree_sign.data() + k * static_cast<std::size_t>(nl), p, y0, inv_l, c, st);
  }
  // A cut joint is in its own loop only, with sign +1, and transmits nothing but its wrench.
  for (int li = 0; li < nl; ++li) {
    const int cut = mg.place_cut[static_cast<std::size_t>(li)];
    const Vector3Tpl<S> d_cut =
        (data.oMj[static_cast<std::size_t>(cut)].translation() - data.joint_origin[static_cast<std::size_t>(cut)]) * inv_l;
    addToLoopSums(st, li, d_cut);
    addLoopBlock(st, li, c);
  }
}

/// Statics of one loop group: the cut-joint wrenches for which its passive variables carry no
/// effort, A w = b; where that leaves components undetermined, the solution that minimizes the
/// reactions' squared sum over the loops' joints (reactionQuadraticForm). Written into
/// data.joint0 of the cut joints.
template <typename S>
void solveGroupStatics(const ModelTpl<S>& model, const LoopGroupTpl<S>& mg, DataTpl<S>& data,
                       GroupStaticsTpl<S>& st, S loop_size)
{
  const S scale = mg.scale;
  const int nl = static_cast<int>(mg.loops.size());
  for (std::size_t u = 0; u < mg.unknowns.size(); ++u) {
    const int var = mg.unknowns[u];
    const int joint = model.variables[static_cast<std::size_t>(var)].joint;
    const Vector6Tpl<S>& xi = data.axis[static_cast<std::size_t>(var)];
    const auto& jt = model.joints[static_cast<std::size_t>(joint)];
    st.b.coeffRef(static_cast<Eigen::Index>(u)) =
        jt.cut ? S(0) : -xi.dot(data.joint0[static_cast<std::size_t>(joint)]);
    for (int li = 0; li < nl; ++li) {
      const int sign = mg.statics_sign[u * static_cast<std::size_t>(nl) + static_cast<std::size_t>(li)];
      auto col = st.At.col(static_cast<Eigen::Index>(u)).template segment<6>(6 * li);
      if (sign == 0) {
        col.setZero();
        continue;
      }
      const int cut = model.loops[static_cast<std::size_t>(mg.loops[static_cast<std::size_t>(li)])].cut_joint;
      const Vector3Tpl<S> o = data.oMj[static_cast<std::size_t>(cut)].translation();
      // xi . (f, L m + o x f) = (v + w x o) . f + L w . m
      col.template head<3>() = S(sign) * (xi.template head<3>() + xi.template tail<3>().cross(o));
      col.template tail<3>() = S(sign) * scale * xi.template tail<3>();
    }
  }
  // Indeterminate where the group has fewer unknowns than rows (A has a null space of dimension
  // rows - nu wherever J_u has full column rank): the solution of A w = b that minimizes the
  // reactions' squared sum w^T H w + 2 g^T w. With H = L L^T, u = L^T w + L^-1 g and
  // Y = L^-1 A^T, that is the minimum-norm u of Y^T u = b + Y^T L^-1 g, then w = L^-T (u - L^-1 g).
  const bool indeterminate = mg.staticsFreedoms() > 0;
  if (indeterminate) {
    reactionQuadraticForm(mg, data, st, loop_size);
    if (nl == 1) {
      choleskyInPlace<6>(st.hessian);
      forwardSubstitute<6>(st.hessian, st.At);
      forwardSubstitute<6>(st.hessian, st.gradient);
    } else {
      choleskyInPlace<Eigen::Dynamic>(st.hessian);
      forwardSubstitute<Eigen::Dynamic>(st.hessian, st.At);
      forwardSubstitute<Eigen::Dynamic>(st.hessian, st.gradient);
    }
    for (Eigen::Index u = 0; u < st.b.size(); ++u) st.b.coeffRef(u) += st.At.col(u).dot(st.gradient);
  }
  if (st.At.cols() > 0) {
    st.qr.compute(st.At);
    minNormSolveInPlace(st.qr, st.b, st.w);
  } else {
    st.w.setZero();
  }
  if (indeterminate) {
    st.w -= st.gradient;
    if (nl == 1)
      backSubstituteTransposed<6>(st.hessian, st.w);
    else
      backSubstituteTransposed<Eigen::Dynamic>(st.hessian, st.w);
  }
  for (int li = 0; li < nl; ++li) {
    const int cut = model.loops[static_cast<std::size_t>(mg.loops[static_cast<std::size_t>(li)])].cut_joint;
    const Vector3Tpl<S> o = data.oMj[static_cast<std::size_t>(cut)].translation();
    Vector6Tpl<S>& w0 = data.joint0[static_cast<std::size_t>(cut)];
    w0.template head<3>() = st.w.template segment<3>(6 * li);
    w0.template tail<3>() = scale * st.w.template segment<3>(6 * li + 3) + o.cross(w0.template head<3>());
  }
}

}  // namespace detail

/// Inverse dynamics of one step. Needs analyzeKinematics of the same step (placements, twists,
/// link velocities and accelerations) to have closed the loops: a Data whose loops are not closed
/// is refused with std::invalid_argument. Fills data.joint_origin, data.net0, data.joint0, data.reaction (moment
/// about each joint's origin, base frame), data.effort (per variable; zero for the unknowns) and
/// data.energy_rate.
template <typename S>
void computeDynamics(const ModelTpl<S>& model, const ActuationTpl<S>& task, DataTpl<S>& data,
                     const std::vector<LoadTpl<S>>& loads = {})
{
  detail::checkTask("computeDynamics", model, task, data);
  if (!data.closed)
    detail::throwInvalidArgument("computeDynamics", "the loops of this Data are not closed (the last "
                                                    "solveLoopClosure failed, or was not called)");
  for (const auto& load : loads) detail::checkIndex("computeDynamics", "load link", load.link, model.nlinks());
  data.reaction_freedom_current = false;
  for (int j = 0; j < model.njoints(); ++j)
    data.joint_origin[static_cast<std::size_t>(j)] = detail::jointOrigin(model, data, j);
  detail::linkNetWrenches(model, data, loads);
  detail::treeBackwardPass(model, data);
  for (std::size_t gi = 0; gi < task.groups.size(); ++gi)
    detail::solveGroupStatics(model, task.groups[gi], data, data.statics[gi], data.groups[gi].scale);
  // Add the cut-joint wrenches along the tree paths of their loops.
  for (int ji : model.tree_order)
    for (const auto& [loop, sign] : model.joints[static_cast<std::size_t>(ji)].loops)
      data.joint0[static_cast<std::size_t>(ji)] +=
          S(sign) * data.joint0[static_cast<std::size_t>(model.loops[static_cast<std::size_t>(loop)].cut_joint)];

  // Efforts and the reported reactions.
  for (int v = 0; v < model.nv(); ++v) {
    const int joint = model.variables[static_cast<std::size_t>(v)].joint;
    data.effort.coeffRef(v) = data.axis[static_cast<std::size_t>(v)].dot(data.joint0[static_cast<std::size_t>(joint)]);
  }
  for (int j = 0; j < model.njoints(); ++j)
    data.reaction[static_cast<std::size_t>(j)] =
        detail::shiftMoment<S>(data.joint0[static_cast<std::size_t>(j)], data.joint_origin[static_cast<std::size_t>(j)]);
}

namespace detail {

/// Writes the change of every reaction of group mg's loops along the self-stress st.self_stress
/// (scaled cut-joint wrenches; turned in place into wrenches about the base origin) as column
/// `column` of their data.reaction_freedom.
template <typename S>
void addReactionFreedom(const ModelTpl<S>& model, const LoopGroupTpl<S>& mg, DataTpl<S>& data,
                        GroupStaticsTpl<S>& st, S loop_size, Eigen::Index column)
{
  const int nl = static_cast<int>(mg.loops.size());
  // Each loop's share as a wrench about the base origin, as solveGroupStatics writes w.
  for (int li = 0; li < nl; ++li) {
    const int cut = model.loops[static_cast<std::size_t>(mg.loops[static_cast<std::size_t>(li)])].cut_joint;
    const Vector3Tpl<S> o = data.oMj[static_cast<std::size_t>(cut)].translation();
    auto w = st.self_stress.template segment<6>(6 * li);
    w.template tail<3>() = mg.scale * w.template tail<3>() + o.cross(Vector3Tpl<S>(w.template head<3>()));
  }
  const auto put = [&](int joint, const Vector6Tpl<S>& w0) {
    const Vector3Tpl<S>& p = data.joint_origin[static_cast<std::size_t>(joint)];
    auto col = data.reaction_freedom[static_cast<std::size_t>(joint)].col(column);
    col.template head<3>() = w0.template head<3>();
    col.template tail<3>() = (w0.template tail<3>() - p.cross(w0.template head<3>())) / loop_size;
  };
  for (std::size_t k = 0; k < mg.loop_tree_joints.size(); ++k) {
    Vector6Tpl<S> w0 = Vector6Tpl<S>::Zero();
    for (int li = 0; li < nl; ++li) {
      const int sign = mg.loop_tree_sign[k * static_cast<std::size_t>(nl) + static_cast<std::size_t>(li)];
      if (sign != 0) w0 += S(sign) * st.self_stress.template segment<6>(6 * li);
    }
    put(mg.loop_tree_joints[k], w0);
  }
  for (int li = 0; li < nl; ++li)
    put(mg.place_cut[static_cast<std::size_t>(li)], st.self_stress.template segment<6>(6 * li));
}

}  // namespace detail

/// The reactions' freedoms at the last computeDynamics: for every loop group whose statics is
/// indeterminate (fewer passive variables than rows: a planar loop), a basis of the null space of
/// A, the self-stresses that keep every link in balance and every passive joint free, and how each
/// changes the reactions of the group's joints, into data.reaction_freedom (see there). A
/// reaction component that no self-stress changes is a result of the mechanics; one that some
/// self-stress changes is set by the statics' rule (least squares over the loop's joints), a
/// convention. Reads the factorization computeDynamics left (st.qr of Y = L^-1 A^T and L): the
/// null space of A is L^-T times the last columns of Y's Q. Allocates nothing; costs nothing for
/// a determinate group. For the tables' `indeterminate` column.
template <typename S>
void computeReactionFreedoms(const ModelTpl<S>& model, const ActuationTpl<S>& task, DataTpl<S>& data)
{
  detail::checkTask("computeReactionFreedoms", model, task, data);
  for (std::size_t gi = 0; gi < task.groups.size(); ++gi) {
    const LoopGroupTpl<S>& mg = task.groups[gi];
    if (mg.staticsFreedoms() == 0) continue;
    GroupStaticsTpl<S>& st = data.statics[gi];
    const int nl = static_cast<int>(mg.loops.size());
    const Eigen::Index rank = st.qr.rank(), reflectors = st.qr.hCoeffs().size();
    // staticsFreedoms() columns (the Data's reaction_freedom): rank + k < the loop rows.
    for (Eigen::Index k = 0; k < mg.staticsFreedoms(); ++k) {
      // Column rank + k of Q: a direction of Y's null space.
      st.self_stress.setZero();
      st.self_stress.coeffRef(rank + k) = S(1);
      for (Eigen::Index i = reflectors - 1; i >= 0; --i)
        detail::applyReflector(st.qr.matrixQR(), i, st.qr.hCoeffs().coeff(i), st.self_stress);
      if (nl == 1)
        detail::backSubstituteTransposed<6>(st.hessian, st.self_stress);
      else
        detail::backSubstituteTransposed<Eigen::Dynamic>(st.hessian, st.self_stress);
      detail::addReactionFreedom(model, mg, data, st, data.groups[gi].scale, k);
    }
  }
  data.reaction_freedom_current = true;
}

/// The self-checks of the last computeDynamics (consistency checks, DynamicsReportTpl): the
/// wrench balance of every link, and the power balance with the joint rates qd and the same loads.
template <typename S, typename VecQd>
DynamicsReportTpl<S> checkDynamics(const ModelTpl<S>& model, const ActuationTpl<S>& task,
                                   const DataTpl<S>& data, const Eigen::MatrixBase<VecQd>& qd,
                                   const std::vector<LoadTpl<S>>& loads = {})
{
  detail::checkTask("checkDynamics", model, task, data);
  detail::checkVariables("checkDynamics", "qd", model, qd);
  // Link balance, moments about each link's origin: the wrench of every joint on the link (+ as
  // child, - as parent) must equal net0 (inertial minus gravity and loads).
  DynamicsReportTpl<S> report;
  S worst = S(0), biggest = S(0);
  for (int l = 1; l < model.nlinks(); ++l) {
    const auto& link = model.links[static_cast<std::size_t>(l)];
    Vector6Tpl<S> r = -data.net0[static_cast<std::size_t>(l)];
    biggest = std::max(biggest, data.net0[static_cast<std::size_t>(l)].norm());
    for (int j : link.child_joints) r += data.joint0[static_cast<std::size_t>(j)];
    for (int j : link.parent_joints) r -= data.joint0[static_cast<std::size_t>(j)];
    const Vector3Tpl<S> o = data.oMi[static_cast<std::size_t>(l)].translation();
    worst = std::max(worst, detail::shiftMoment<S>(r, o).norm());
  }
  for (int j = 0; j < model.njoints(); ++j) biggest = std::max(biggest, data.reaction[static_cast<std::size_t>(j)].norm());
  report.wrench_imbalance = biggest > S(0) ? worst / biggest : worst;

  // Power: sum(effort qd) + loads = d/dt (kinetic + potential).
  S p_in = S(0), p_scale = S(0);
  for (int v = 0; v < model.nv(); ++v) {
    const S p = data.effort.coeff(v) * qd[v];
    p_in += p;
    p_scale += std::abs(p);
  }
  for (const auto& load : loads) {
    const auto l = static_cast<std::size_t>(load.link);
    const S p = detail::loadWrench(load, data.oMi[l]).dot(data.v[l]);
    p_in += p;
    p_scale += std::abs(p);
  }
  p_scale += data.energy_rate_scale;
  const S residual = std::abs(p_in - data.energy_rate);
  report.power_residual = p_scale > S(0) ? residual / p_scale : residual;
  return report;
}

/// Components of a cut-joint wrench that the statics leaves undetermined.
struct IndeterminateComponents {
  int loop = -1;
  std::vector<std::string> components;  ///< "fx", ..., "mz", in the cut joint's frame
  int dimension = 0;                    ///< dimension of the undetermined subspace of the loop
};

/// The statically indeterminate components of every loop's cut-joint wrench at the current
/// configuration (needs the placements, e.g. a solveLoopClosure; not on the hot path).
template <typename S>
std::vector<IndeterminateComponents> staticIndeterminacy(const ModelTpl<S>& model,
                                                         const ActuationTpl<S>& task,
                                                         const DataTpl<S>& data, S tolerance = S(1e-9))
{
  detail::checkTask("staticIndeterminacy", model, task, data);
  std::vector<IndeterminateComponents> out;
  static const char* names[6] = {"fx", "fy", "fz", "mx", "my", "mz"};
  for (std::size_t gi = 0; gi < task.groups.size(); ++gi) {
    const LoopGroupTpl<S>& mg = task.groups[gi];
    const S scale = mg.scale;
    const int nl = static_cast<int>(mg.loops.size());
    const int nu = static_cast<int>(mg.unknowns.size());
    // A in the cut joints' own frames: rows = passive variables, columns = (f, m / L) per loop.
    MatrixXTpl<S> a = MatrixXTpl<S>::Zero(std::max(nu, 1), 6 * nl);
    for (int u = 0; u < nu; ++u) {
      const int var = mg.unknowns[static_cast<std::size_t>(u)];
      const int joint = model.variables[static_cast<std::size_t>(var)].joint;
      const Vector6Tpl<S>& xi = data.axis[static_cast<std::size_t>(var)];
      for (const auto& [loop, sign] : model.joints[static_cast<std::size_t>(joint)].loops) {
        int li = 0;
        while (li < nl && mg.loops[static_cast<std::size_t>(li)] != loop) ++li;
        if (li == nl) continue;
        const auto& f = data.oMj[static_cast<std::size_t>(model.loops[static_cast<std::size_t>(loop)].cut_joint)];
        const Vector3Tpl<S> o = f.translation();
        const Matrix3Tpl<S> r = f.linear();
        a.row(u).template segment<3>(6 * li) = S(sign) * (r.transpose() * (xi.template head<3>() + xi.template tail<3>().cross(o))).transpose();
        a.row(u).template segment<3>(6 * li + 3) = S(sign) * scale * (r.transpose() * xi.template tail<3>()).transpose();
      }
    }
    Eigen::JacobiSVD<MatrixXTpl<S>> svd(a, Eigen::ComputeFullV);
    const auto& sv = svd.singularValues();
    const S smax = sv.size() > 0 ? sv(0) : S(0);
    Eigen::Index rank = 0;
    for (Eigen::Index i = 0; i < sv.size(); ++i)
      if (sv(i) > tolerance * std::max(smax, S(1))) ++rank;
    const MatrixXTpl<S> null = svd.matrixV().rightCols(6 * nl - rank);
    for (int li = 0; li < nl; ++li) {
      IndeterminateComponents ic;
      ic.loop = mg.loops[static_cast<std::size_t>(li)];
      const MatrixXTpl<S> block = null.middleRows(6 * li, 6);
      // Rank of this loop's share of the null space.
      if (block.size() > 0) {
        Eigen::JacobiSVD<MatrixXTpl<S>> bs(block);
        for (Eigen::Index i = 0; i < bs.singularValues().size(); ++i)
          if (bs.singularValues()(i) > S(1e-6)) ++ic.dimension;
      }
      for (int k = 0; k < 6; ++k)
        if (block.size() > 0 && block.row(k).norm() > S(1) - S(1e-6)) ic.components.push_back(names[k]);
      out.push_back(ic);
    }
  }
  return out;
}

}  // namespace mixedloop
