// One step of the thesis robot done twice on the same inputs: by mixedloop (analyzeKinematics +
// computeDynamics) and by a Pinocchio pipeline over the spanning tree, with the loop closed by
// hand the way a Pinocchio user would close it:
//
//   the cut joint is a joint of the tree with a massless child, frame A at its far end and frame B
//   the loop's child link; the loop equation is A = B. Per step: the same first-order predictor
//   of the unknowns on the last factorization; Newton on the unknowns (forwardKinematics,
//   log6(A^-1 B), the world-frame constraint Jacobian J = J_B - J_A from computeJointJacobians, a
//   ColPivHouseholderQR of its unknown columns, the first correction on the last factorization
//   when the predicted residual is small); the velocity and acceleration solves on that
//   factorization (the drift from forwardKinematics with qdd = 0); rnea with the end-effector load
//   as an external force; the cut-joint wrench as the minimum-norm solution of J_u^T f = -tau_u
//   (passive joints carry no effort), and the driven efforts tau_d + J_d^T f.
//
// That pipeline (PinStep) is the direct one. PinExpertStep does the same work as one who knows
// Pinocchio would: the Newton passes on a loop-only model (the joints off the loop's paths
// locked), one computeJointJacobians pass per iteration, only the nonzero columns of J, fixed
// sizes and nothing allocated per step, the drift from the loop-only model, and the load added to
// rnea's efforts through its Jacobian.
//
// mixedloop's step does more than that: points of interest, the reaction of every joint, the
// dead-point test (sigma_min of J_u), the wrench balance of every link and the power check.
// "mixedloop-bare" leaves out what the API lets a caller leave out: the points and the
// self-checks (checkDynamics).
//
//   pin_compare check         the three agree (unknowns, rates, accelerations, efforts)
//   pin_compare count mixedloop|mixedloop-bare|pinocchio|pinocchio-expert N    N steps, for callgrind
//   pin_compare [google benchmark flags]         median times, all in one run

#include "models.hpp"
#include "stepper.hpp"

#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody/model.hpp>
#include <pinocchio/spatial/explog.hpp>

#include <benchmark/benchmark.h>

#include <Eigen/QR>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

namespace ml = mixedloop;
namespace pin = pinocchio;

namespace {

pin::SE3 toSE3(const ml::Transform& t) { return pin::SE3(t.linear(), t.translation()); }

/// The spanning tree of a mixedloop model as a Pinocchio model (revolute and prismatic joints
/// about z; fixed joints merged into their parent body), plus the cut joint of loop 0 as a joint
/// with a massless child and the two loop frames.
struct PinRobot {
  pin::Model model;
  std::vector<int> var_index;  ///< mixedloop variable -> Pinocchio q / v index
  pin::FrameIndex frame_a = 0, frame_b = 0;
  pin::JointIndex joint_a = 0, joint_b = 0;
  std::vector<pin::JointIndex> link_joint;  ///< mixedloop link -> Pinocchio joint carrying it
  std::vector<pin::SE3> joint_T_link;
};

PinRobot buildPinocchio(const ml::Model& m)
{
  PinRobot r;
  r.var_index.assign(static_cast<std::size_t>(m.nv()), -1);
  r.link_joint.assign(m.links.size(), 0);
  r.joint_T_link.assign(m.links.size(), pin::SE3::Identity());
  r.model.gravity = pin::Motion(m.gravity, Eigen::Vector3d::Zero());
  auto addJoint = [&](const ml::JointTpl<double>& j, pin::JointIndex parent, const pin::SE3& placement) {
    pin::JointIndex id = parent;
    pin::SE3 pl = placement;
    if (j.var_theta >= 0) {
      id = r.model.addJoint(id, pin::JointModelRZ(), pl, j.name + "_theta");
      r.var_index[static_cast<std::size_t>(j.var_theta)] = r.model.joints[id].idx_v();
      pl = pin::SE3::Identity();
    }
    if (j.var_s >= 0) {
      id = r.model.addJoint(id, pin::JointModelPZ(), pl, j.name + "_s");
      r.var_index[static_cast<std::size_t>(j.var_s)] = r.model.joints[id].idx_v();
    }
    return id;
  };
  for (int ji : m.tree_order) {
    const auto& j = m.joints[static_cast<std::size_t>(ji)];
    const auto parent = r.link_joint[static_cast<std::size_t>(j.parent)];
    const pin::SE3 placement = r.joint_T_link[static_cast<std::size_t>(j.parent)] * toSE3(j.pre);
    pin::JointIndex id = parent;
    pin::SE3 j_T_l = placement * toSE3(j.post);
    if (j.type != ml::JointType::Fixed) {
      id = addJoint(j, parent, placement);
      j_T_l = toSE3(j.post);
    }
    const auto l = static_cast<std::size_t>(j.child);
    r.link_joint[l] = id;
    r.joint_T_link[l] = j_T_l;
    const auto& in = m.links[l].inertia;
    const Eigen::Matrix3d rot = j_T_l.rotation();
    r.model.appendBodyToJoint(
        id, pin::Inertia(in.mass, j_T_l.act(in.com), rot * in.inertia * rot.transpose()),
        pin::SE3::Identity());
  }
  const auto& loop = m.loops.at(0);
  const auto& cut = m.joints[static_cast<std::size_t>(loop.cut_joint)];
  const pin::SE3 placement =
      r.joint_T_link[static_cast<std::size_t>(loop.parent_link)] * toSE3(cut.pre);
  r.joint_a = addJoint(cut, r.link_joint[static_cast<std::size_t>(loop.parent_link)], placement);
  r.joint_b = r.link_joint[static_cast<std::size_t>(loop.child_link)];
  r.frame_a = r.model.addFrame(pin::Frame("loop_a", r.joint_a, toSE3(cut.post), pin::OP_FRAME));
  r.frame_b = r.model.addFrame(pin::Frame(
      "loop_b", r.joint_b, r.joint_T_link[static_cast<std::size_t>(loop.child_link)], pin::OP_FRAME));
  return r;
}

/// The driven values of a step (mixedloop's indices in mq, mqd, mqdd) into a Pinocchio
/// pipeline's q, qd, qdd.
template <typename V>
void copyDriven(const ml::bench::Case& c, const PinRobot& r, const V& mq, const V& mqd, const V& mqdd,
                Eigen::VectorXd& q, Eigen::VectorXd& qd, Eigen::VectorXd& qdd)
{
  for (const auto& d : c.motion) {
    const int i = r.var_index[static_cast<std::size_t>(d.variable)];
    q[i] = mq[d.variable];
    qd[i] = mqd[d.variable];
    qdd[i] = mqdd[d.variable];
  }
}

/// The Pinocchio pipeline's state: everything sized once.
struct PinStep {
  const ml::bench::Case& c;
  PinRobot r;
  pin::Data data;
  Eigen::VectorXd q, qd, qdd, zero;
  std::vector<int> unknown, driven;  ///< Pinocchio indices
  Eigen::MatrixXd J, Ju, Jd;
  ml::detail::PivotedQRTpl<double> qr;  // the same small-matrix QR as mixedloop's step
  Eigen::VectorXd rhs, x, xd, last_d, last_u, tau_u, f;
  pin::container::aligned_vector<pin::Force> fext;
  bool warm = false;
  double scale;

  explicit PinStep(const ml::bench::Case& cs)
      : c(cs), r(buildPinocchio(cs.model)), data(r.model)
  {
    const ml::Model& m = c.model;
    const int nv = r.model.nv;
    q = qd = qdd = zero = Eigen::VectorXd::Zero(nv);
    for (int v : c.task.groups.at(0).unknowns) unknown.push_back(r.var_index[static_cast<std::size_t>(v)]);
    for (int v : c.task.groups.at(0).driven) driven.push_back(r.var_index[static_cast<std::size_t>(v)]);
    const auto nu = static_cast<Eigen::Index>(unknown.size());
    const auto nd = static_cast<Eigen::Index>(driven.size());
    J = Eigen::MatrixXd::Zero(6, nv);
    Ju = Eigen::MatrixXd::Zero(6, nu);
    Jd = Eigen::MatrixXd::Zero(6, nd);
    qr = ml::detail::PivotedQRTpl<double>(6, nu);
    rhs = Eigen::VectorXd::Zero(6);
    x = tau_u = last_u = Eigen::VectorXd::Zero(nu);
    xd = last_d = Eigen::VectorXd::Zero(nd);
    f = Eigen::VectorXd::Zero(6);
    fext.assign(static_cast<std::size_t>(r.model.njoints), pin::Force::Zero());
    scale = m.loops[0].length_scale;
    for (int v = 0; v < m.nv(); ++v) q[r.var_index[static_cast<std::size_t>(v)]] = c.q0[v];
  }

  template <typename V> void setDriven(const V& mq, const V& mqd, const V& mqdd)
  {
    copyDriven(c, r, mq, mqd, mqdd, q, qd, qdd);
  }

  /// Residual of the loop (world frame), scaled as mixedloop scales it; returns its norm.
  double residual()
  {
    pin::forwardKinematics(r.model, data, q);
    const pin::SE3& oa = pin::updateFramePlacement(r.model, data, r.frame_a);
    const pin::SE3& ob = pin::updateFramePlacement(r.model, data, r.frame_b);
    const pin::Motion e = pin::log6(oa.actInv(ob));
    double n = std::sqrt(e.linear().squaredNorm() / (scale * scale) + e.angular().squaredNorm());
    const pin::Motion ew = oa.act(e);
    rhs.head<3>() = -ew.linear();
    rhs.tail<3>() = -ew.angular();
    return n;
  }

  void jacobian()
  {
    pin::computeJointJacobians(r.model, data);
    J.setZero();
    // World-frame (spatial) Jacobians of the two ends: a frame's is its joint's.
    pin::getJointJacobian(r.model, data, r.joint_b, pin::WORLD, J);
    Eigen::Matrix<double, 6, Eigen::Dynamic> ja = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, r.model.nv);
    pin::getJointJacobian(r.model, data, r.joint_a, pin::WORLD, ja);
    J -= ja;
    for (std::size_t i = 0; i < unknown.size(); ++i) Ju.col(static_cast<Eigen::Index>(i)) = J.col(unknown[i]);
    for (std::size_t i = 0; i < driven.size(); ++i) Jd.col(static_cast<Eigen::Index>(i)) = J.col(driven[i]);
    qr.compute(Ju);
  }

  void solveInto(Eigen::VectorXd& out)
  {
    ml::detail::qrSolveInPlace(qr, rhs, x);
    for (std::size_t i = 0; i < unknown.size(); ++i) out[unknown[i]] = x[static_cast<Eigen::Index>(i)];
  }

  /// Returns the Newton corrections.
  int step()
  {
    // Predictor (the same as mixedloop's).
    bool predicted = false;
    if (warm) {
      bool same = true;
      for (std::size_t i = 0; i < unknown.size(); ++i) same = same && q[unknown[i]] == last_u[static_cast<Eigen::Index>(i)];
      if (same) {
        for (std::size_t i = 0; i < driven.size(); ++i) xd[static_cast<Eigen::Index>(i)] = q[driven[i]] - last_d[static_cast<Eigen::Index>(i)];
        rhs.noalias() = -Jd * xd;
        ml::detail::qrSolveInPlace(qr, rhs, x);
        if (x.cwiseAbs().maxCoeff() <= 0.1) {
          for (std::size_t i = 0; i < unknown.size(); ++i) q[unknown[i]] += x[static_cast<Eigen::Index>(i)];
          predicted = true;
        }
      }
    }
    int it = 0;
    for (;; ++it) {
      const double n = residual();
      const bool converged = n <= 1e-12;
      const bool chord = predicted && it == 0 && !converged && n <= 1e-4;
      if (!chord) jacobian();
      if (converged || it >= 50) break;
      ml::detail::qrSolveInPlace(qr, rhs, x);
      for (std::size_t i = 0; i < unknown.size(); ++i) q[unknown[i]] += x[static_cast<Eigen::Index>(i)];
    }
    warm = true;
    for (std::size_t i = 0; i < unknown.size(); ++i) last_u[static_cast<Eigen::Index>(i)] = q[unknown[i]];
    for (std::size_t i = 0; i < driven.size(); ++i) last_d[static_cast<Eigen::Index>(i)] = q[driven[i]];
    // Velocity: J_u qd_u = -J_d qd_d.
    for (std::size_t i = 0; i < driven.size(); ++i) xd[static_cast<Eigen::Index>(i)] = qd[driven[i]];
    rhs.noalias() = -Jd * xd;
    solveInto(qd);
    // Acceleration: J_u qdd_u = -J_d qdd_d - drift, the drift from the tree at qdd = 0.
    pin::forwardKinematics(r.model, data, q, qd, zero);
    const pin::Motion drift = data.oMi[r.joint_b].act(data.a[r.joint_b]) - data.oMi[r.joint_a].act(data.a[r.joint_a]);
    for (std::size_t i = 0; i < driven.size(); ++i) xd[static_cast<Eigen::Index>(i)] = qdd[driven[i]];
    rhs.noalias() = -Jd * xd;
    rhs -= drift.toVector();
    solveInto(qdd);
    // Inverse dynamics of the tree with the load, then the cut-joint wrench.
    for (const auto& load : c.loads) {
      const auto jid = r.link_joint[static_cast<std::size_t>(load.link)];
      const pin::SE3 omj = data.oMi[jid];
      const Eigen::Vector3d p = omj.act(r.joint_T_link[static_cast<std::size_t>(load.link)].act(load.point));
      fext[jid] = omj.actInv(pin::Force(load.force, load.moment + p.cross(load.force)));
    }
    const Eigen::VectorXd& tau = pin::rnea(r.model, data, q, qd, qdd, fext);
    for (std::size_t i = 0; i < unknown.size(); ++i) tau_u[static_cast<Eigen::Index>(i)] = -tau[unknown[i]];
    // Minimum-norm f with J_u^T f = -tau_u, from the QR of J_u (A^T = J_u).
    ml::detail::minNormSolveInPlace(qr, tau_u, f);
    return it;
  }

  double effort(int ml_var) const
  {
    const int i = r.var_index[static_cast<std::size_t>(ml_var)];
    return data.tau[i] + J.col(i).dot(f);
  }
};

/// World-frame (spatial) twist of a joint's axis, the z axis of its frame: the joint's column of
/// a world-frame Jacobian, from its placement alone (buildPinocchio makes only RZ and PZ joints).
inline pin::Motion::Vector6 worldAxis(const pin::SE3& oMi, bool revolute)
{
  const Eigen::Vector3d z = oMi.rotation().col(2);
  pin::Motion::Vector6 col;
  if (revolute)
    col << oMi.translation().cross(z), z;
  else
    col << z, Eigen::Vector3d::Zero();
  return col;
}

/// The same work as PinStep, written as one who knows Pinocchio would write it:
///
/// - the Newton passes run on a loop-only model, the tree with the joints off the two loop ends'
///   paths locked (pin::buildReducedModel): what they carry moves neither end of the loop, so
///   their values do not matter to the placements there (the reduced model's inertias are
///   never used). On the thesis robot the open chain 6, 7, 8 goes: 6 joints instead of 9;
/// - one pass per Newton iteration: computeJointJacobians(loop, ldata, q) places the joints and
///   fills their world-frame columns in the same sweep; the frames of the two ends are read as
///   oMi[joint] * placement;
/// - only the needed columns of J = J_B - J_A: a variable on both paths (joint 1 here) or on
///   neither (6, 7, 8) has a zero column, so J_u and J_d hold the unknowns and the driven
///   variables on exactly one path, each copied with its sign, and only when the factorization
///   is renewed (not on a chord iteration);
/// - fixed sizes: J_u is 6 x NU and J_d 6 x ND at compile time, factored by Eigen's
///   ColPivHouseholderQR of that fixed size, its thin Q and R formed once per factorization so
///   that each solve is two small products and a triangular solve; nothing is allocated per
///   step;
/// - the drift from a second-order pass of the loop-only model (qdd = 0), and rnea of the whole
///   tree without external forces: the load is added after it as -J_load^T w, its world wrench
///   on the columns of its link's path (rnea leaves liMi; the path's placements follow from it).
///   That is rnea with the load as an external force, without a full kinematic pass before rnea.
template <int NU, int ND> struct PinExpertStep {
  using MatrixU = Eigen::Matrix<double, 6, NU>;
  using MatrixD = Eigen::Matrix<double, 6, ND>;
  using VectorU = Eigen::Matrix<double, NU, 1>;
  using VectorD = Eigen::Matrix<double, ND, 1>;
  using Vector6 = Eigen::Matrix<double, 6, 1>;

  const ml::bench::Case& c;
  PinRobot r;            ///< the whole tree (rnea)
  pin::Data data;
  pin::Model loop;       ///< the loop-only model (Newton, velocity, drift)
  pin::Data ldata;
  pin::JointIndex ja = 0, jb = 0;  ///< the joints of the loop frames A and B in `loop`
  pin::SE3 a_placement, b_placement;
  Eigen::VectorXd q, qd, qdd;      ///< the whole tree
  Eigen::VectorXd lq, lqd, lzero;  ///< the loop-only model
  /// Per column of J_u and J_d: the variable's index in the tree and in the loop-only model, and
  /// the sign of J_B - J_A.
  struct Column {
    int tree = 0, loop = 0;
    double sign = 0;
  };
  std::array<Column, NU> unknown;
  std::array<Column, ND> driven;  ///< the driven variables of the loop (nonzero columns)
  std::vector<int> loop_index;    ///< tree index -> loop-only model index (-1: locked)
  std::vector<int> driven_column; ///< mixedloop variable -> column of J_d (-1: zero column)
  std::vector<char> tree_revolute;  ///< per joint of the tree (the load's columns)
  MatrixU Ju = MatrixU::Zero();
  MatrixD Jd = MatrixD::Zero();
  Eigen::ColPivHouseholderQR<MatrixU> qr;
  MatrixU Q = MatrixU::Zero();  ///< J_u P = Q R: the thin Q (6 x NU) and R, formed once per factorization
  Eigen::Matrix<double, NU, NU> R = Eigen::Matrix<double, NU, NU>::Zero();
  Vector6 rhs = Vector6::Zero(), f = Vector6::Zero();
  VectorU x = VectorU::Zero(), last_u = VectorU::Zero(), tau_u = VectorU::Zero(), z = VectorU::Zero();
  VectorD xd = VectorD::Zero(), last_d = VectorD::Zero();
  bool warm = false;
  double scale;

  explicit PinExpertStep(const ml::bench::Case& cs)
      : c(cs), r(buildPinocchio(cs.model)), data(r.model), qr(6, NU)
  {
    const ml::Model& m = c.model;
    const int nv = r.model.nv;
    q = qd = qdd = Eigen::VectorXd::Zero(nv);
    for (int v = 0; v < m.nv(); ++v) q[r.var_index[static_cast<std::size_t>(v)]] = c.q0[v];
    scale = m.loops[0].length_scale;
    tree_revolute.assign(static_cast<std::size_t>(r.model.njoints), 0);
    for (pin::JointIndex j = 1; j < static_cast<pin::JointIndex>(r.model.njoints); ++j)
      tree_revolute[j] = r.model.joints[j].shortname() == "JointModelRZ";

    // The loop-only model: every joint off the paths of A and B locked. buildReducedModel reads
    // the joint frames a parsed model has and buildPinocchio adds none: a copy of the tree with
    // them (and without the loop frames, whose joints are kept) is reduced.
    const auto& sa = r.model.supports[r.joint_a];
    const auto& sb = r.model.supports[r.joint_b];
    const auto onPath = [](const pin::Model::IndexVector& s, pin::JointIndex j) {
      return std::find(s.begin(), s.end(), j) != s.end();
    };
    pin::Model tree = r.model;
    tree.frames.erase(tree.frames.begin() + 1, tree.frames.end());
    tree.nframes = 1;
    std::vector<pin::JointIndex> lock;
    for (pin::JointIndex j = 1; j < static_cast<pin::JointIndex>(tree.njoints); ++j) {
      tree.addJointFrame(j);
      if (!onPath(sa, j) && !onPath(sb, j)) lock.push_back(j);
    }
    loop = pin::buildReducedModel(tree, lock, q);
    ldata = pin::Data(loop);
    ja = loop.getJointId(r.model.names[r.joint_a]);
    jb = loop.getJointId(r.model.names[r.joint_b]);
    a_placement = r.model.frames[r.frame_a].placement;
    b_placement = r.model.frames[r.frame_b].placement;
    lq = lqd = lzero = Eigen::VectorXd::Zero(loop.nv);
    loop_index.assign(static_cast<std::size_t>(nv), -1);
    for (pin::JointIndex j = 1; j < static_cast<pin::JointIndex>(loop.njoints); ++j) {
      const pin::JointIndex t = r.model.getJointId(loop.names[j]);
      loop_index[static_cast<std::size_t>(r.model.idx_vs[t])] = loop.idx_vs[j];
    }

    // The columns: a variable on exactly one path.
    const auto column = [&](int var, Column& col) {
      col.tree = r.var_index[static_cast<std::size_t>(var)];
      col.loop = loop_index[static_cast<std::size_t>(col.tree)];
      pin::JointIndex t = 1;
      while (r.model.idx_vs[t] != col.tree) ++t;
      col.sign = double(onPath(sb, t)) - double(onPath(sa, t));
      return col.sign != 0;
    };
    const auto& group = c.task.groups.at(0);
    std::size_t nu = 0, nd = 0;
    for (int v : group.unknowns) {
      Column col;
      if (!column(v, col)) throw std::runtime_error("pinocchio-expert: an unknown has no loop column");
      if (nu < NU) unknown[nu] = col;
      ++nu;
    }
    driven_column.assign(static_cast<std::size_t>(m.nv()), -1);
    for (int v : group.driven) {
      Column col;
      if (!column(v, col)) continue;
      if (nd < ND) {
        driven[nd] = col;
        driven_column[static_cast<std::size_t>(v)] = static_cast<int>(nd);
      }
      ++nd;
    }
    if (nu != NU || nd != ND)
      throw std::runtime_error("pinocchio-expert: the loop has " + std::to_string(nu) + " unknowns and " +
                               std::to_string(nd) + " driven columns; built for " + std::to_string(NU) +
                               " and " + std::to_string(ND));
    for (int i = 0; i < nv; ++i)
      if (loop_index[static_cast<std::size_t>(i)] >= 0) lq[loop_index[static_cast<std::size_t>(i)]] = q[i];
  }

  template <typename V> void setDriven(const V& mq, const V& mqd, const V& mqdd)
  {
    copyDriven(c, r, mq, mqd, mqdd, q, qd, qdd);
    for (const auto& d : c.motion) {
      const int i = r.var_index[static_cast<std::size_t>(d.variable)];
      // Every driven variable of the loop-only model, the ones on both paths included: they
      // place the loop in the world frame, where its equations are written.
      const int l = loop_index[static_cast<std::size_t>(i)];
      if (l >= 0) {
        lq[l] = q[i];
        lqd[l] = qd[i];
      }
    }
  }

  /// Starts from the unknowns in mq (mixedloop's indices).
  template <typename V> void setUnknowns(const V& mq)
  {
    for (int v : c.task.unknown_variables) q[r.var_index[static_cast<std::size_t>(v)]] = mq[v];
    for (const auto& u : unknown) lq[u.loop] = q[u.tree];
  }

  /// Residual of the loop (world frame) from ldata's placements, scaled as mixedloop scales it;
  /// returns its norm.
  double residual()
  {
    const pin::SE3 oa = ldata.oMi[ja] * a_placement;
    const pin::SE3 ob = ldata.oMi[jb] * b_placement;
    const pin::Motion e = pin::log6(oa.actInv(ob));
    const double n = std::sqrt(e.linear().squaredNorm() / (scale * scale) + e.angular().squaredNorm());
    const pin::Motion ew = oa.act(e);
    rhs.head<3>() = -ew.linear();
    rhs.tail<3>() = -ew.angular();
    return n;
  }

  /// J_u and J_d from ldata's joint Jacobians, and the factorization of J_u.
  void jacobian()
  {
    for (std::size_t k = 0; k < NU; ++k)
      Ju.col(static_cast<Eigen::Index>(k)) = unknown[k].sign * ldata.J.col(unknown[k].loop);
    for (std::size_t k = 0; k < ND; ++k)
      Jd.col(static_cast<Eigen::Index>(k)) = driven[k].sign * ldata.J.col(driven[k].loop);
    qr.compute(Ju);
    Q.noalias() = qr.householderQ() * MatrixU::Identity();
    R = qr.matrixQR().template topLeftCorner<NU, NU>().template triangularView<Eigen::Upper>();
  }

  /// Least squares on the factorization: x = argmin |J_u x - rhs| = P R^-1 Q^T rhs.
  void solve()
  {
    z.noalias() = Q.transpose() * rhs;
    R.template triangularView<Eigen::Upper>().solveInPlace(z);
    x.noalias() = qr.colsPermutation() * z;
  }

  /// Returns the Newton corrections.
  int step()
  {
    // Predictor (the same as mixedloop's).
    bool predicted = false;
    if (warm) {
      bool same = true;
      for (std::size_t k = 0; k < NU; ++k) same = same && lq[unknown[k].loop] == last_u[static_cast<Eigen::Index>(k)];
      if (same) {
        for (std::size_t k = 0; k < ND; ++k) xd[static_cast<Eigen::Index>(k)] = lq[driven[k].loop] - last_d[static_cast<Eigen::Index>(k)];
        rhs.noalias() = -Jd * xd;
        solve();
        if (x.cwiseAbs().maxCoeff() <= 0.1) {
          for (std::size_t k = 0; k < NU; ++k) lq[unknown[k].loop] += x[static_cast<Eigen::Index>(k)];
          predicted = true;
        }
      }
    }
    int it = 0;
    for (;; ++it) {
      pin::computeJointJacobians(loop, ldata, lq);
      const double n = residual();
      const bool converged = n <= 1e-12;
      const bool chord = predicted && it == 0 && !converged && n <= 1e-4;
      if (!chord) jacobian();
      if (converged || it >= 50) break;
      solve();
      for (std::size_t k = 0; k < NU; ++k) lq[unknown[k].loop] += x[static_cast<Eigen::Index>(k)];
    }
    warm = true;
    for (std::size_t k = 0; k < NU; ++k) {
      last_u[static_cast<Eigen::Index>(k)] = lq[unknown[k].loop];
      q[unknown[k].tree] = lq[unknown[k].loop];
    }
    for (std::size_t k = 0; k < ND; ++k) last_d[static_cast<Eigen::Index>(k)] = lq[driven[k].loop];
    // Velocity: J_u qd_u = -J_d qd_d.
    for (std::size_t k = 0; k < ND; ++k) xd[static_cast<Eigen::Index>(k)] = lqd[driven[k].loop];
    rhs.noalias() = -Jd * xd;
    solve();
    for (std::size_t k = 0; k < NU; ++k) qd[unknown[k].tree] = lqd[unknown[k].loop] = x[static_cast<Eigen::Index>(k)];
    // Acceleration: J_u qdd_u = -J_d qdd_d - drift, the drift from the loop-only model at qdd = 0.
    pin::forwardKinematics(loop, ldata, lq, lqd, lzero);
    const pin::Motion drift = ldata.oMi[jb].act(ldata.a[jb]) - ldata.oMi[ja].act(ldata.a[ja]);
    for (std::size_t k = 0; k < ND; ++k) xd[static_cast<Eigen::Index>(k)] = qdd[driven[k].tree];
    rhs.noalias() = -Jd * xd;
    rhs -= drift.toVector();
    solve();
    for (std::size_t k = 0; k < NU; ++k) qdd[unknown[k].tree] = x[static_cast<Eigen::Index>(k)];
    // Inverse dynamics of the tree, then the load as -J_load^T w (w its wrench about the world
    // origin), then the cut-joint wrench.
    pin::rnea(r.model, data, q, qd, qdd);
    for (const auto& load : c.loads) {
      const auto jid = r.link_joint[static_cast<std::size_t>(load.link)];
      const auto& path = r.model.supports[jid];
      for (std::size_t s = 1; s < path.size(); ++s)
        data.oMi[path[s]] = s == 1 ? data.liMi[path[s]] : data.oMi[path[s - 1]] * data.liMi[path[s]];
      const Eigen::Vector3d p = data.oMi[jid].act(r.joint_T_link[static_cast<std::size_t>(load.link)].act(load.point));
      Vector6 w;
      w << load.force, load.moment + p.cross(load.force);
      for (std::size_t s = 1; s < path.size(); ++s)
        data.tau[r.model.idx_vs[path[s]]] -= worldAxis(data.oMi[path[s]], tree_revolute[path[s]] != 0).dot(w);
    }
    for (std::size_t k = 0; k < NU; ++k) tau_u[static_cast<Eigen::Index>(k)] = -data.tau[unknown[k].tree];
    // Minimum-norm f with J_u^T f = -tau_u from the QR of J_u: J_u P = Q R, so R^T (Q^T f) =
    // P^T (-tau_u), and f = Q R^-T P^T (-tau_u) (in the range of Q).
    z.noalias() = qr.colsPermutation().transpose() * tau_u;
    R.template triangularView<Eigen::Upper>().transpose().solveInPlace(z);
    f.noalias() = Q * z;
    return it;
  }

  double effort(int ml_var) const
  {
    const int i = r.var_index[static_cast<std::size_t>(ml_var)];
    const int k = driven_column[static_cast<std::size_t>(ml_var)];
    return data.tau[i] + (k >= 0 ? Jd.col(k).dot(f) : 0.0);
  }
};

/// The thesis robot's loop: 3 unknowns (joints 3, 4, 10) and 2 driven columns (joints 2 and the
/// cut joint 11; joint 1 is on both paths, 6, 7, 8 on neither).
using PinExpertThesis = PinExpertStep<3, 2>;

/// Starts a pipeline from the unknowns in mq (mixedloop's indices).
template <typename V> void setUnknowns(PinStep& p, const V& mq)
{
  for (int v : p.c.task.unknown_variables) p.q[p.r.var_index[static_cast<std::size_t>(v)]] = mq[v];
}
template <int NU, int ND, typename V> void setUnknowns(PinExpertStep<NU, ND>& p, const V& mq) { p.setUnknowns(mq); }

/// A Pinocchio pipeline and mixedloop on the same trajectory: mixedloop's Stepper fixes the
/// driven values.
template <typename P> struct Both {
  ml::bench::Stepper ml_side;
  P pin_side;
  Both() : ml_side(ml::bench::thesisRobot()), pin_side(ml_side.c)
  {
    pin_side.setDriven(ml_side.q, ml_side.qd, ml_side.qdd);
    setUnknowns(pin_side, ml_side.q);
    pin_side.step();
  }
};

/// 200 steps of both; prints the largest differences, returns whether they agree.
template <typename P> bool agree(const char* name)
{
  Both<P> b;
  double worst_q = 0, worst_e = 0;
  for (int k = 0; k < 200; ++k) {
    b.ml_side.step();
    b.pin_side.setDriven(b.ml_side.q, b.ml_side.qd, b.ml_side.qdd);
    b.pin_side.step();
    for (int v : b.ml_side.c.task.unknown_variables) {
      const int i = b.pin_side.r.var_index[static_cast<std::size_t>(v)];
      worst_q = std::max({worst_q, std::abs(b.pin_side.q[i] - b.ml_side.q[v]),
                          std::abs(b.pin_side.qd[i] - b.ml_side.qd[v]),
                          std::abs(b.pin_side.qdd[i] - b.ml_side.qdd[v])});
    }
    double big = 0;
    for (int v : b.ml_side.c.task.driven_variables) big = std::max(big, std::abs(b.ml_side.data.effort[v]));
    for (int v : b.ml_side.c.task.driven_variables)
      worst_e = std::max(worst_e, std::abs(b.pin_side.effort(v) - b.ml_side.data.effort[v]) / big);
  }
  std::printf("%s vs mixedloop over 200 steps: unknowns (q, qd, qdd) max diff %.3g, driven "
              "efforts max diff %.3g relative to the largest\n", name, worst_q, worst_e);
  return worst_q < 1e-8 && worst_e < 1e-8;
}

/// The two Pinocchio pipelines side by side: their cut-joint wrenches (the same minimum-norm
/// solution, in the same world frame) must agree too.
bool sameWrench()
{
  Both<PinStep> a;
  Both<PinExpertThesis> b;
  double worst = 0, big = 0;
  for (int k = 0; k < 200; ++k) {
    for (auto* s : {&a.ml_side, &b.ml_side}) s->setNext();
    a.pin_side.setDriven(a.ml_side.q, a.ml_side.qd, a.ml_side.qdd);
    b.pin_side.setDriven(b.ml_side.q, b.ml_side.qd, b.ml_side.qdd);
    a.pin_side.step();
    b.pin_side.step();
    worst = std::max(worst, (a.pin_side.f - b.pin_side.f).cwiseAbs().maxCoeff());
    big = std::max(big, a.pin_side.f.cwiseAbs().maxCoeff());
  }
  std::printf("pinocchio-expert vs pinocchio over 200 steps: cut-joint wrench max diff %.3g relative "
              "to the largest\n", worst / big);
  return worst / big < 1e-8;
}

int check()
{
  const bool naive = agree<PinStep>("pinocchio");
  const bool expert = agree<PinExpertThesis>("pinocchio-expert");
  const bool wrench = sameWrench();
  return naive && expert && wrench ? 0 : 1;
}

/// mixedloop's step without what the Pinocchio pipelines do not do and the API lets a caller
/// leave out: the points of interest and the dynamics self-checks (checkDynamics). Still in it
/// (no setting turns them off): the dead-point measure (sigma_min of J_u) and the change-point
/// test of every warm step, the reaction of every joint with the statics' least-squares rule for
/// the components a planar loop leaves undetermined, the energy rate.
double bareStep(ml::bench::Stepper& s)
{
  s.setNext();
  const auto r = ml::analyzeKinematics(s.c.model, s.c.task, s.data, s.q, s.qd, s.qdd);
  if (!r) throw std::runtime_error(s.c.name + ": a step failed: " + ml::toString(r.status));
  ml::computeDynamics(s.c.model, s.c.task, s.data, s.c.loads);
  return s.data.effort[0];
}

template <typename P> double pinSteps(long n)
{
  Both<P> b;
  double keep = 0;
  for (long i = 0; i < n; ++i) {
    b.ml_side.setNext();
    b.pin_side.setDriven(b.ml_side.q, b.ml_side.qd, b.ml_side.qdd);
    keep += b.pin_side.step() + b.pin_side.f[0];
  }
  return keep;
}

int count(const char* which, long n)
{
  double keep = 0;
  if (std::strcmp(which, "pinocchio") == 0) {
    keep = pinSteps<PinStep>(n);
  } else if (std::strcmp(which, "pinocchio-expert") == 0) {
    keep = pinSteps<PinExpertThesis>(n);
  } else if (std::strcmp(which, "mixedloop-bare") == 0) {
    Both<PinStep> b;
    for (long i = 0; i < n; ++i) keep += bareStep(b.ml_side);
  } else if (std::strcmp(which, "mixedloop") == 0) {
    Both<PinStep> b;
    for (long i = 0; i < n; ++i) keep += b.ml_side.step();
  } else {
    std::fprintf(stderr, "count: mixedloop, mixedloop-bare, pinocchio or pinocchio-expert\n");
    return 2;
  }
  std::printf("%s %ld %.17g\n", which, n, keep);
  return 0;
}

void BM_MixedloopStep(benchmark::State& state)
{
  Both<PinStep> b;
  for (auto _ : state) benchmark::DoNotOptimize(b.ml_side.step());
}

void BM_MixedloopBareStep(benchmark::State& state)
{
  Both<PinStep> b;
  for (auto _ : state) benchmark::DoNotOptimize(bareStep(b.ml_side));
}

template <typename P> void pinBenchmark(benchmark::State& state)
{
  Both<P> b;
  for (auto _ : state) {
    // The driven values of the next step (set as mixedloop's step sets them, without its cost).
    b.ml_side.setNext();
    b.pin_side.setDriven(b.ml_side.q, b.ml_side.qd, b.ml_side.qdd);
    benchmark::DoNotOptimize(b.pin_side.step());
  }
}

void BM_PinocchioStep(benchmark::State& state) { pinBenchmark<PinStep>(state); }
void BM_PinocchioExpertStep(benchmark::State& state) { pinBenchmark<PinExpertThesis>(state); }

BENCHMARK(BM_MixedloopStep);
BENCHMARK(BM_MixedloopBareStep);
BENCHMARK(BM_PinocchioStep);
BENCHMARK(BM_PinocchioExpertStep);

}  // namespace

int main(int argc, char** argv)
{
  if (argc >= 2 && std::strcmp(argv[1], "check") == 0) return check();
  if (argc >= 4 && std::strcmp(argv[1], "count") == 0) return count(argv[2], std::atol(argv[3]));
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
