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
// mixedloop's step does more than that: points of interest, the reaction of every joint, the
// dead-point test (sigma_min of J_u), the wrench balance of every link and the power check.
//
//   pin_compare check                 the two agree (unknowns, rates, accelerations, efforts)
//   pin_compare count mixedloop|pinocchio N     N steps, for callgrind
//   pin_compare [google benchmark flags]         median times, both in one run

#include "models.hpp"
#include "stepper.hpp"

#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody/model.hpp>
#include <pinocchio/spatial/explog.hpp>

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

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
    for (const auto& d : c.motion) {
      const int i = r.var_index[static_cast<std::size_t>(d.variable)];
      q[i] = mq[d.variable];
      qd[i] = mqd[d.variable];
      qdd[i] = mqdd[d.variable];
    }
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

/// Both pipelines on the same trajectory: mixedloop's Stepper fixes the driven values.
struct Both {
  ml::bench::Stepper ml_side;
  PinStep pin_side;
  Both() : ml_side(ml::bench::thesisRobot()), pin_side(ml_side.c)
  {
    pin_side.setDriven(ml_side.q, ml_side.qd, ml_side.qdd);
    for (int v : ml_side.c.task.unknown_variables)
      pin_side.q[pin_side.r.var_index[static_cast<std::size_t>(v)]] = ml_side.q[v];
    pin_side.step();
  }
};

int check()
{
  Both b;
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
  std::printf("pinocchio vs mixedloop over 200 steps: unknowns (q, qd, qdd) max diff %.3g, driven "
              "efforts max diff %.3g relative to the largest\n", worst_q, worst_e);
  return worst_q < 1e-8 && worst_e < 1e-8 ? 0 : 1;
}

int count(const char* which, long n)
{
  Both b;
  double keep = 0;
  const bool pin_side = std::strcmp(which, "pinocchio") == 0;
  for (long i = 0; i < n; ++i) {
    if (pin_side) {
      b.ml_side.setNext();
      b.pin_side.setDriven(b.ml_side.q, b.ml_side.qd, b.ml_side.qdd);
      keep += b.pin_side.step() + b.pin_side.f[0];
    } else {
      keep += b.ml_side.step();
    }
  }
  std::printf("%s %ld %.17g\n", which, n, keep);
  return 0;
}

void BM_MixedloopStep(benchmark::State& state)
{
  Both b;
  for (auto _ : state) benchmark::DoNotOptimize(b.ml_side.step());
}

void BM_PinocchioStep(benchmark::State& state)
{
  Both b;
  for (auto _ : state) {
    // The driven values of the next step (set as mixedloop's step sets them, without its cost).
    b.ml_side.setNext();
    b.pin_side.setDriven(b.ml_side.q, b.ml_side.qd, b.ml_side.qdd);
    benchmark::DoNotOptimize(b.pin_side.step());
  }
}

BENCHMARK(BM_MixedloopStep);
BENCHMARK(BM_PinocchioStep);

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
