// The statics of the loops (computeDynamics), two ways.
//
// 1. Consistency with the library's own formulation (the first two TEST_CASEs): the passive-joint
// conditions written out again from the kinematic state: for every unknown u of a loop group,
// xi_u . W_u = 0, linear in the cut-joint wrenches w (per loop: force, moment about the cut
// joint's origin / L, base axes), A w = b. The library solves it by its own QR; here A is rebuilt
// with the same formula, from the same axes, cut-joint origins and the task's sign tables
// (JointTpl::loops), and the solution must be the one its rule for the indeterminate components
// picks: A w = b to rounding, and, along every direction n of the null space of A (from an SVD
// of A), the reactions' squared sum over the loops' joints stationary, sum_j Y_j . dY_j(n) = 0
// (Y: force, moment about the joint origin / L). This shows that the solve does what its
// formulation says, not that the formulation (or a sign table) is right
// (test_dynamics_indeterminate validates the rule).
//
// (The order independence and the optimality of the rule against hand-written self-stresses are
// in test_dynamics_indeterminate.)
//
// 2. An independent check by virtual work (the last TEST_CASE): the efforts must be the spanning
// tree's Newton-Euler torques (the tests' reference mechanics) plus G^T lambda, with G the loop
// constraint Jacobian by finite differences of the loop residuals, and the driven efforts must be
// S^T tau_tree with S the null-space basis of G in minimal coordinates; no library Jacobian or
// sign table is used (see that TEST_CASE).
//
// Cases: the Watt II six-bar (two loops in one group, URDF-style frames) with masses and gravity,
// the thesis robot (DH frames, the loop closing into a moving link), the four-bar with
// out-of-plane loads (indeterminate components) and a spatial RCCC loop (determinate,
// cylindrical joints).

#include "catch.hpp"
#include "support/common.hpp"
#include "support/compare.hpp"
#include "support/dynamics_reference.hpp"
#include "support/mechanisms.hpp"

#include <Eigen/SVD>

#include <algorithm>
#include <limits>

using namespace mixedloop;
using namespace mixedloop::test;
using MatrixX = MatrixXTpl<double>;

namespace {

struct StaticsCheck {
  double equations = 0;  ///< |A w - b| / |b|
  double stationarity = 0;  ///< |sum_j Y_j . dY_j(n)| / sum_j |Y_j| |dY_j(n)|, worst over n
  double passive = 0;    ///< largest |effort| of an unknown variable, relative to the largest effort
};

/// b_u = -xi_u . (tree-only wrench through u's joint): the wrench through the joint minus the
/// cut-joint wrenches that the loops send through it.
StaticsCheck checkStatics(const Model& m, const Actuation& task, const Data& data)
{
  StaticsCheck out;
  double big_effort = 0;
  for (int v = 0; v < m.nv(); ++v) big_effort = std::max(big_effort, std::abs(data.effort[v]));
  for (std::size_t gi = 0; gi < task.groups.size(); ++gi) {
    const LoopGroup& g = task.groups[gi];
    const double L = g.scale;
    const int nl = static_cast<int>(g.loops.size()), nu = static_cast<int>(g.unknowns.size());
    MatrixX a = MatrixX::Zero(nu, 6 * nl);
    VectorX b = VectorX::Zero(nu), w(6 * nl);
    for (int li = 0; li < nl; ++li) {
      const int cut = m.loops[static_cast<std::size_t>(g.loops[static_cast<std::size_t>(li)])].cut_joint;
      const Vector3 o = data.oMj[static_cast<std::size_t>(cut)].translation();
      const Vector6& wc = data.joint0[static_cast<std::size_t>(cut)];  // moment about the base origin
      w.segment<3>(6 * li) = wc.head<3>();
      w.segment<3>(6 * li + 3) = (wc.tail<3>() - o.cross(Vector3(wc.head<3>()))) / L;
    }
    for (int u = 0; u < nu; ++u) {
      const int var = g.unknowns[static_cast<std::size_t>(u)];
      const int joint = m.variables[static_cast<std::size_t>(var)].joint;
      const Vector6& xi = data.axis[static_cast<std::size_t>(var)];
      Vector6 tree_only = data.joint0[static_cast<std::size_t>(joint)];
      for (const auto& [loop, sign] : m.joints[static_cast<std::size_t>(joint)].loops) {
        const int cut = m.loops[static_cast<std::size_t>(loop)].cut_joint;
        tree_only -= sign * data.joint0[static_cast<std::size_t>(cut)];
        int li = 0;
        while (li < nl && g.loops[static_cast<std::size_t>(li)] != loop) ++li;
        REQUIRE(li < nl);
        const Vector3 o = data.oMj[static_cast<std::size_t>(cut)].translation();
        // xi . (f, L m + o x f) = (v + w x o) . f + L w . m
        a.block<1, 3>(u, 6 * li) = sign * (xi.head<3>() + xi.tail<3>().cross(o)).transpose();
        a.block<1, 3>(u, 6 * li + 3) = sign * L * xi.tail<3>().transpose();
      }
      b[u] = m.joints[static_cast<std::size_t>(joint)].cut ? 0.0 : -xi.dot(tree_only);
      out.passive = std::max(out.passive, std::abs(data.effort[var]) / std::max(big_effort, 1e-300));
    }
    out.equations = std::max(out.equations, (a * w - b).norm() / std::max(b.norm(), 1e-300));
    Eigen::JacobiSVD<MatrixX> svd(a, Eigen::ComputeFullV);
    const auto& sv = svd.singularValues();
    Eigen::Index rank = 0;
    for (Eigen::Index i = 0; i < sv.size(); ++i)
      if (sv[i] > 1e-9 * sv[0]) ++rank;
    const MatrixX null = svd.matrixV().rightCols(6 * nl - rank);
    // The reactions' change along each null direction: the cut joint's own wrench, and the tree
    // joints' through the sign tables; moments about each joint's origin / L.
    const double size = data.groups[gi].scale;
    for (Eigen::Index k = 0; k < null.cols(); ++k) {
      double dot = 0, scale = 0;
      for (int j = 0; j < m.njoints(); ++j) {
        const auto& jt = m.joints[static_cast<std::size_t>(j)];
        Vector6 dw = Vector6::Zero();  // (force, moment about the base origin)
        bool in_group = false;
        for (int li = 0; li < nl; ++li) {
          const int loop = g.loops[static_cast<std::size_t>(li)];
          const int cut = m.loops[static_cast<std::size_t>(loop)].cut_joint;
          int sign = cut == j ? 1 : 0;
          for (const auto& [l, sg] : jt.loops)
            if (l == loop) sign = sg;
          if (sign == 0) continue;
          in_group = true;
          const Vector3 o = data.oMj[static_cast<std::size_t>(cut)].translation();
          const Vector3 f = null.col(k).segment<3>(6 * li);
          dw.head<3>() += sign * f;
          dw.tail<3>() += sign * (L * Vector3(null.col(k).segment<3>(6 * li + 3)) + o.cross(f));
        }
        if (!in_group) continue;
        const Vector3 p = data.oMi[static_cast<std::size_t>(jt.parent)] * jt.pre.translation();
        Vector6 dy, y = data.reaction[static_cast<std::size_t>(j)];
        dy << dw.head<3>(), (dw.tail<3>() - p.cross(Vector3(dw.head<3>()))) / size;
        y.tail<3>() /= size;
        dot += y.dot(dy);
        scale += y.norm() * dy.norm();
      }
      if (scale > 0) out.stationarity = std::max(out.stationarity, std::abs(dot) / scale);
    }
  }
  return out;
}

void requireStatics(const Model& m, const Actuation& task, const Data& data, const std::string& what)
{
  const StaticsCheck c = checkStatics(m, task, data);
  INFO(what << ": |Aw - b|/|b| " << c.equations << ", stationarity " << c.stationarity
            << ", passive efforts " << c.passive);
  CHECK(c.equations < 1e-10);
  CHECK(c.stationarity < 1e-13);  // measured at most 3.9e-16
  CHECK(c.passive < 1e-10);
}


// ---------------------------------------------------------------------------------------------
// The independent check (last TEST_CASE): virtual work with a finite-difference loop Jacobian.

/// The Watt II six-bar of the first TEST_CASE as a dyn::Robot, so that the reference mechanics
/// of dynamics_reference.hpp can read its raw description: the joints of WattSixBar::mechanism,
/// and the inertias and gravity that the first TEST_CASE gives its links.
dyn::Robot wattSixBarRobot(const WattSixBar& w)
{
  dyn::Robot r;
  const char* links[5] = {"crank", "coupler1", "ternary", "coupler2", "rocker2"};
  for (int l = 1; l <= 5; ++l) {
    Inertia in;
    in.mass = 1.0 + 0.5 * l;
    in.com = Vector3(0.4 * l, 0.1 * l - 0.2, 0.05 * l);
    in.inertia = Vector3(0.2, 0.3 + 0.1 * l, 0.4 + 0.05 * l).asDiagonal();
    r.link(links[l - 1], in);
  }
  const Vector3 z = Vector3::UnitZ(), zero = Vector3::Zero();
  const JointType rev = JointType::Revolute;
  r.originAxis("O2", rev, "ground", "crank", Vector3(w.O2.x(), w.O2.y(), 0), zero, z);
  r.originAxis("A", rev, "crank", "coupler1", Vector3(w.a, 0, 0), zero, z);
  r.originAxis("B", rev, "coupler1", "ternary", Vector3(w.b, 0, 0), zero, z);
  r.originAxis("O4", rev, "ternary", "ground", Vector3(w.c, 0, 0), zero, z, Vector3(w.O4.x(), w.O4.y(), 0));
  r.originAxis("C", rev, "ternary", "coupler2", Vector3(w.c_local.x(), w.c_local.y(), 0), zero, z);
  r.originAxis("D", rev, "coupler2", "rocker2", Vector3(w.f, 0, 0), zero, z);
  r.originAxis("O6", rev, "rocker2", "ground", Vector3(w.g, 0, 0), zero, z, Vector3(w.O6.x(), w.O6.y(), 0));
  r.driven = {"O2"};
  r.builder.setGravity(Vector3(0.3, -9.81, 0.7));
  return r;
}

/// The residuals of every loop at q, from the tree's placements alone: for the loop closed by cut
/// joint c from link p to link k, (translation, rotation vector) of
/// E = 0_T_k^-1 * 0_T_p * pre_c * Motion_c(q_c) * post_c, with Motion = Rz(theta) Tz(s) written
/// out here. `tree` is a Data of the tree only (no task).
VectorX loopResiduals(const Model& m, Data& tree, const VectorX& q)
{
  updatePlacements(m, tree, q);
  VectorX r(6 * m.nloops());
  for (int l = 0; l < m.nloops(); ++l) {
    const auto& c = m.joints[static_cast<std::size_t>(m.loops[static_cast<std::size_t>(l)].cut_joint)];
    Transform motion = Transform::Identity();
    if (c.var_theta >= 0) motion.linear() = Eigen::AngleAxisd(q[c.var_theta], Vector3::UnitZ()).toRotationMatrix();
    if (c.var_s >= 0) motion.translation() = q[c.var_s] * Vector3::UnitZ();
    const Transform e = tree.oMi[static_cast<std::size_t>(c.child)].inverse() *
                        tree.oMi[static_cast<std::size_t>(c.parent)] * c.pre * motion * c.post;
    r.segment<3>(6 * l) = e.translation();
    r.segment<3>(6 * l + 3) = spatial::logSO3<double>(e.linear());
  }
  return r;
}

/// G = d r / d q (6 loops x nv) by central differences with step h.
MatrixX finiteDifferenceLoopJacobian(const Model& m, const VectorX& q, double h)
{
  Data tree(m);
  MatrixX g(6 * m.nloops(), m.nv());
  for (int j = 0; j < m.nv(); ++j) {
    VectorX qp = q, qm = q;
    qp[j] += h;
    qm[j] -= h;
    g.col(j) = (loopResiduals(m, tree, qp) - loopResiduals(m, tree, qm)) / (2 * h);
  }
  return g;
}

/// The generalized forces of the spanning tree alone (no cut-joint wrench) at the Data's state,
/// from dynamics_reference.hpp: for every tree joint, the wrench that moves everything outboard
/// of it in the tree (rates of change of momentum minus weights and loads, summed link by link
/// from the robot's own description), projected on the joint's axis: the moment about the axis
/// for an angle, the force along it for a distance. A cut joint moves no link of the tree: zero.
VectorX treeEfforts(const dyn::Robot& r, const Data& data)
{
  VectorX tau = VectorX::Zero(r.model.nv());
  for (int j = 0; j < r.model.njoints(); ++j) {
    const auto& jt = r.model.joints[static_cast<std::size_t>(j)];
    if (jt.cut) continue;
    const Vector3 o = dyn::jointOrigin(r, data, j);
    const Vector3 axis = dyn::jointAxis(r, data, j);
    const Vector6 w = dyn::outboardWrench(r, data, j, o);
    if (jt.var_theta >= 0) tau[jt.var_theta] = axis.dot(w.tail<3>());
    if (jt.var_s >= 0) tau[jt.var_s] = axis.dot(w.head<3>());
  }
  return tau;
}

/// Singular values below this fraction of the largest are the finite differences' noise (about
/// 1e-9 of it, see the TEST_CASE), not a direction of G.
constexpr double kRankThreshold = 1e-6;

struct VirtualWork {
  double row_space = 0;  ///< |N^T (tau - tau_tree)| / max(|tau|, |tau_tree|), N a basis of null(G)
  double driven = 0;     ///< |S^T tau_tree - tau_d| / the largest of |tau_d| and the two parts of S^T tau_tree
  double velocity = 0;   ///< |G qd| / (|G| |qd|): qd is a motion the loops allow
  double passive = 0;    ///< |tau_u| / |tau|
  int rank = 0;          ///< of G
  double kappa_g = 0;    ///< sigma_max / sigma_rank of G
  double dropped = 0;    ///< the largest singular value of G taken as noise, relative
  double kappa_gu = 0;   ///< condition number of G_u
};

VirtualWork virtualWork(const dyn::Robot& r, const Data& data, const VectorX& q, const VectorX& qd, double h)
{
  const Model& m = r.model;
  const Actuation& task = r.task;
  VirtualWork out;
  const MatrixX g = finiteDifferenceLoopJacobian(m, q, h);
  const VectorX tau = data.effort;
  const VectorX tau_tree = treeEfforts(r, data);

  // (c) tau - tau_tree = G^T lambda: orthogonal to the null space of G.
  const Eigen::JacobiSVD<MatrixX> svd(g, Eigen::ComputeFullV);
  const VectorX& sv = svd.singularValues();
  while (out.rank < sv.size() && sv[out.rank] > kRankThreshold * sv[0]) ++out.rank;
  out.kappa_g = sv[0] / sv[out.rank - 1];
  out.dropped = out.rank < sv.size() ? sv[out.rank] / sv[0] : 0.0;
  const MatrixX null = svd.matrixV().rightCols(m.nv() - out.rank);
  out.row_space = (null.transpose() * (tau - tau_tree)).norm() / std::max(tau.norm(), tau_tree.norm());
  out.velocity = (g * qd).norm() / (g.norm() * qd.norm());

  // Minimal coordinates: qd = S qd_d with S = [I; -G_u^+ G_d] (driven / unknown order), so that
  // G S = 0 and, by virtual work, tau_d = S^T tau = S^T tau_tree.
  const int nd = task.nd(), nu = task.nu();
  MatrixX gd(g.rows(), nd), gu(g.rows(), nu);
  VectorX tree_d(nd), tree_u(nu), tau_d(nd), tau_u(nu);
  for (int i = 0; i < nd; ++i) {
    const int v = task.driven_variables[static_cast<std::size_t>(i)];
    gd.col(i) = g.col(v);
    tree_d[i] = tau_tree[v];
    tau_d[i] = tau[v];
  }
  for (int i = 0; i < nu; ++i) {
    const int v = task.unknown_variables[static_cast<std::size_t>(i)];
    gu.col(i) = g.col(v);
    tree_u[i] = tau_tree[v];
    tau_u[i] = tau[v];
  }
  Eigen::JacobiSVD<MatrixX> svd_u(gu, Eigen::ComputeThinU | Eigen::ComputeThinV);
  svd_u.setThreshold(kRankThreshold);
  REQUIRE(svd_u.rank() == nu);
  const VectorX& su = svd_u.singularValues();
  out.kappa_gu = su[0] / su[nu - 1];
  const MatrixX s_u = -svd_u.solve(gd);  // nu x nd
  const VectorX from_u = s_u.transpose() * tree_u;
  out.driven = (tree_d + from_u - tau_d).norm() / std::max({tau_d.norm(), tree_d.norm(), from_u.norm()});
  out.passive = tau_u.norm() / tau.norm();
  return out;
}

}  // namespace

TEST_CASE("Consistency with the library's formulation: Watt II six-bar, two loops in one group, the cut-joint wrenches are the solution its rule picks")
{
  const WattSixBar w;
  const Mechanism<double> mech = w.mechanism<double>();
  Model m = mech.model;  // a copy keeps the Model's identity: the task serves it
  const Actuation& task = mech.task;
  REQUIRE(task.groups.size() == 1);
  REQUIRE(task.groups[0].loops.size() == 2);
  for (int l = 1; l < m.nlinks(); ++l) {
    auto& in = m.links[static_cast<std::size_t>(l)].inertia;
    in.mass = 1.0 + 0.5 * l;
    in.com = Vector3(0.4 * l, 0.1 * l - 0.2, 0.05 * l);
    in.inertia = Vector3(0.2, 0.3 + 0.1 * l, 0.4 + 0.05 * l).asDiagonal();
  }
  m.gravity = Vector3(0.3, -9.81, 0.7);  // out of the plane too: indeterminate components
  Data data(m, task);
  VectorX q = VectorX::Zero(m.nv()), qd = q, qdd = q;
  const auto maps = w.variables();
  std::vector<Motion1> ref;
  for (int k = 0; k < 5; ++k) ref.push_back({w.t_ref[k], 0, 0});
  q = estimateFrom<double>(m, task, maps, ref, 0.05);
  const int o2 = var(m, "O2");
  for (int step = 0; step < 12; ++step) {
    q[o2] = w.t_ref[0] + 0.03 * step;
    qd[o2] = 1.3;
    qdd[o2] = -0.7;
    REQUIRE(analyzeKinematics(m, task, data, q, qd, qdd));
    computeDynamics(m, task, data);
    const DynamicsReport rep = checkDynamics(m, task, data, qd);
    CHECK(rep.wrench_imbalance < 1e-12);
    CHECK(rep.power_residual < 1e-12);
    requireStatics(m, task, data, "six-bar step " + std::to_string(step));
  }
}

TEST_CASE("Consistency with the library's formulation: thesis robot, four-bar with out-of-plane loads, RCCC loop, the statics' rule")
{
  using namespace mixedloop::test::dyn;
  std::vector<std::pair<std::string, Robot>> robots;
  robots.emplace_back("thesis robot", dyn::thesisRobot());
  {
    const FourBar fb;
    Robot r = fourBarRobot(fb, false);
    r.load("coupler", Vector3(-1.0, 0.4, 0.3), Vector3(2.0, -1.0, 12.0), Vector3(3.0, -4.0, 1.0));
    robots.emplace_back("four-bar with out-of-plane loads", std::move(r));
  }
  robots.emplace_back("RCCC", spatialRccc());
  for (auto& [name, r] : robots) {
    r.build();
    Run run;
    if (name == "thesis robot") run = thesisRun(r);
    else if (name == "RCCC") run = spatialRcccRun(r);
    else run = fourBarRun(r, FourBar{}, false, 10);
    const Model& m = r.model;
    Data data(m, r.task);
    VectorX q = run.q_start, qd = VectorX::Zero(m.nv()), qdd = qd;
    for (int step = 1; step <= run.steps; ++step) {
      REQUIRE(runKinematics(r, run, step, data, q, qd, qdd));
      computeDynamics(m, r.task, data, r.loads);
      requireStatics(m, r.task, data, name + " step " + std::to_string(step));
    }
  }
}

TEST_CASE("Independent check by virtual work: the efforts are the tree's Newton-Euler torques plus G^T lambda, G the finite-difference loop Jacobian; the driven efforts are S^T tau_tree")
{
  // The checks above rebuild the library's statics with its own formula and sign tables, so they
  // only show that the solve is consistent with them. This one is independent of both. At a
  // closed configuration q (the library's analyzeKinematics) with its qd, qdd, the library's
  // efforts tau (computeDynamics; zero on the passive variables) must satisfy the virtual-work
  // statement of the loop-constrained system,
  //   tau = tau_tree + G^T lambda   for some lambda,
  // where
  // (a) G = d r / d q is the loop constraint Jacobian by central differences of the loop
  //     residuals r_l(q) = (translation, rotation vector) of E_l = 0_T_k^-1 0_T_p pre_c
  //     Motion_c(q_c) post_c (loopResiduals): it reads only the tree's placements (data.oMi after
  //     updatePlacements at q +- h e_j) and the Model's pre / post; none of the library's
  //     Jacobians, joint twists or sign tables;
  // (b) tau_tree is the Newton-Euler generalized force of the spanning tree alone (no cut-joint
  //     wrench) at q, qd, qdd with gravity and loads, computed by the tests' reference mechanics
  //     (dynamics_reference.hpp: momentum rates, weights and loads of the outboard links from the
  //     robot's own description, projected on the joint axes), not by the library's recursion.
  // What the two share with the library is the kinematic state only: the closed q, the loops'
  // qd and qdd and the link placements, velocities and accelerations (data.oMi, data.v, data.a).
  // (|G qd| = 0 checks that qd is a motion the loops allow.)
  // Checks: (c) tau - tau_tree lies in the row space of G (its component along a basis N of the
  // null space of G, from an SVD, vanishes); (d) with S = [I; -G_u^+ G_d] (driven / unknown
  // order) the null-space basis of G parameterized by the driven rates, G S = 0, so
  // S^T tau = tau_d (tau_u = 0) must equal S^T tau_tree: the driven efforts from the minimal
  // coordinates' virtual work.
  //
  // Tolerances, from the accuracy of the central differences: truncation h^2 / 6 |r'''| and
  // rounding eps / h times the rounding of r (each residual comes out of some ten 4 x 4 products,
  // with translations up to a few link lengths), so G has relative error
  //   delta = 10 eps / h + h^2 = 2.2e-9 + 1e-12 (h = 1e-6)
  // (truncation is negligible at this h; rounding dominates). The row-space residual moves by
  // at most about kappa(G) delta (the null space of G tilts by |dG| / sigma_rank), and
  // S_u = -G_u^+ G_d, with it S^T tau_tree, by about kappa(G_u) delta; each tolerance is 10 times
  // that bound, with the condition numbers measured at each configuration (printed; kappa of
  // 4 to 70 here, so tolerances of 1e-7 to 1.5e-6). Measured: below 6e-10 (the bound delta is
  // pessimistic). A wrong sign or a missing term in the library's statics or dynamics moves
  // these measures by far more (order 1e-2 and up). The passive efforts, which S^T tau = tau_d
  // takes as zero, are checked to rounding as in checkStatics above.
  constexpr double h = 1e-6;
  const double eps = std::numeric_limits<double>::epsilon();
  const double delta = 10 * eps / h + h * h;

  struct Case {
    std::string name;
    dyn::Robot robot;
    dyn::Run run;
    int rank = 0;  ///< of G: 3 per planar loop (in-plane translation, rotation about the normal), 6 spatial
  };
  std::vector<Case> cases;
  {
    const WattSixBar w;
    Case c{"Watt II six-bar", wattSixBarRobot(w), {}, 6};
    c.robot.build();
    std::vector<Motion1> ref;
    for (int k = 0; k < 5; ++k) ref.push_back({w.t_ref[k], 0, 0});
    c.run.q_start = estimateFrom<double>(c.robot.model, c.robot.task, w.variables(), ref, 0.05);
    c.run.driven.push_back({c.robot.var("O2"), w.t_ref[0], 0.03, 1.3, -0.7});
    c.run.steps = 12;
    cases.push_back(std::move(c));
  }
  {
    Case c{"thesis robot", dyn::thesisRobot(), {}, 3};
    c.robot.build();
    c.run = dyn::thesisRun(c.robot);
    cases.push_back(std::move(c));
  }
  {
    const dyn::FourBar fb;
    Case c{"four-bar with out-of-plane loads", dyn::fourBarRobot(fb, false), {}, 3};
    c.robot.load("coupler", Vector3(-1.0, 0.4, 0.3), Vector3(2.0, -1.0, 12.0), Vector3(3.0, -4.0, 1.0));
    c.robot.build();
    c.run = dyn::fourBarRun(c.robot, fb, false, 10);
    cases.push_back(std::move(c));
  }
  {
    Case c{"RCCC", dyn::spatialRccc(), {}, 6};
    c.robot.build();
    c.run = dyn::spatialRcccRun(c.robot);
    cases.push_back(std::move(c));
  }

  for (const Case& c : cases) {
    const dyn::Robot& r = c.robot;
    Data data(r.model, r.task);
    VectorX q = c.run.q_start, qd = VectorX::Zero(r.model.nv()), qdd = qd;
    double worst_row = 0, worst_driven = 0, worst_velocity = 0, worst_passive = 0, worst_kg = 0, worst_kgu = 0,
           worst_dropped = 0, smallest_kept = 1, worst_ratio = 0;
    for (int step = 1; step <= c.run.steps; ++step) {
      REQUIRE(dyn::runKinematics(r, c.run, step, data, q, qd, qdd));
      computeDynamics(r.model, r.task, data, r.loads);
      const VirtualWork vw = virtualWork(r, data, q, qd, h);
      const double tol_row = 10 * vw.kappa_g * delta, tol_driven = 10 * vw.kappa_gu * delta;
      INFO(c.name << " step " << step << ": rank(G) " << vw.rank << ", kappa(G) " << vw.kappa_g << ", kappa(G_u) "
                  << vw.kappa_gu << ", largest dropped singular value " << vw.dropped << "; row-space residual "
                  << vw.row_space << " (tolerance " << tol_row << "), driven efforts " << vw.driven << " (tolerance "
                  << tol_driven << "), |G qd| " << vw.velocity);
      CHECK(vw.rank == c.rank);
      CHECK(vw.row_space < tol_row);
      CHECK(vw.driven < tol_driven);
      CHECK(vw.velocity < tol_row);
      CHECK(vw.passive < 1e-10);
      worst_row = std::max(worst_row, vw.row_space);
      worst_driven = std::max(worst_driven, vw.driven);
      worst_velocity = std::max(worst_velocity, vw.velocity);
      worst_passive = std::max(worst_passive, vw.passive);
      worst_kg = std::max(worst_kg, vw.kappa_g);
      worst_kgu = std::max(worst_kgu, vw.kappa_gu);
      worst_dropped = std::max(worst_dropped, vw.dropped);
      worst_ratio = std::max({worst_ratio, vw.row_space / tol_row, vw.driven / tol_driven});
      smallest_kept = std::min(smallest_kept, 1 / vw.kappa_g);
    }
    WARN(c.name << " (virtual work, finite-difference G, h = " << h << ", delta = " << delta
                << "): row-space residual " << worst_row << ", driven efforts " << worst_driven << ", |G qd| "
                << worst_velocity << ", passive efforts " << worst_passive << "; kappa(G) up to " << worst_kg
                << ", kappa(G_u) up to " << worst_kgu << "; singular values of G kept down to " << smallest_kept
                << ", dropped up to " << worst_dropped << " (relative); largest error / tolerance " << worst_ratio);
  }
}
