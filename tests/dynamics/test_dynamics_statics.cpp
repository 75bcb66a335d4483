// The statics of the loops (computeDynamics) against the passive-joint conditions written out here
// from the kinematic state alone: for every unknown u of a loop group, xi_u . W_u = 0, linear in
// the cut-joint wrenches w (per loop: force, moment about the cut joint's origin / L, base axes),
// A w = b. The library solves it by its own QR of A^T; here A is built independently from the
// axes, the cut joints' origins and the loops' signs, and the solution must be the minimum-norm
// one: A w = b to rounding, and w orthogonal to the null space of A (from an SVD of A). Cases:
// the Watt II six-bar (two loops in one group, URDF-style frames) with masses and gravity, the
// thesis robot (DH frames, the loop closing into a moving link), the four-bar with out-of-plane
// loads (indeterminate components) and a spatial RCCC loop (determinate, cylindrical joints).

#include "catch.hpp"
#include "support/common.hpp"
#include "support/compare.hpp"
#include "support/dynamics_models.hpp"
#include "support/mechanisms.hpp"

#include <Eigen/SVD>

using namespace mixedloop;
using namespace mixedloop::test;
using MatrixX = MatrixXTpl<double>;

namespace {

struct StaticsCheck {
  double equations = 0;  ///< |A w - b| / |b|
  double null_part = 0;  ///< |N^T w| / |w|
  double passive = 0;    ///< largest |effort| of an unknown variable, relative to the largest effort
};

/// b_u = -xi_u . (tree-only wrench through u's joint): the wrench through the joint minus the
/// cut-joint wrenches that the loops send through it.
StaticsCheck checkStatics(const Model& m, const Data& data)
{
  StaticsCheck out;
  double big_effort = 0;
  for (int v = 0; v < m.nv(); ++v) big_effort = std::max(big_effort, std::abs(data.effort[v]));
  for (std::size_t gi = 0; gi < m.groups.size(); ++gi) {
    const LoopGroup& g = m.groups[gi];
    const double L = data.groups[gi].scale;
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
      for (const auto& [loop, sign] : data.joint_loops[static_cast<std::size_t>(joint)]) {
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
    if (null.cols() > 0 && w.norm() > 0)
      out.null_part = std::max(out.null_part, (null.transpose() * w).norm() / w.norm());
  }
  return out;
}

void requireStatics(const Model& m, const Data& data, const std::string& what)
{
  const StaticsCheck c = checkStatics(m, data);
  INFO(what << ": |Aw - b|/|b| " << c.equations << ", null-space part " << c.null_part
            << ", passive efforts " << c.passive);
  CHECK(c.equations < 1e-10);
  CHECK(c.null_part < 1e-10);
  CHECK(c.passive < 1e-10);
}

}  // namespace

TEST_CASE("Watt II six-bar, two loops in one group: the cut-joint wrenches are the minimum-norm solution")
{
  const WattSixBar w;
  Model m = w.model<double>();
  REQUIRE(m.groups.size() == 1);
  REQUIRE(m.groups[0].loops.size() == 2);
  for (int l = 1; l < m.nlinks(); ++l) {
    auto& in = m.links[static_cast<std::size_t>(l)].inertia;
    in.mass = 1.0 + 0.5 * l;
    in.com = Vector3(0.4 * l, 0.1 * l - 0.2, 0.05 * l);
    in.inertia = Vector3(0.2, 0.3 + 0.1 * l, 0.4 + 0.05 * l).asDiagonal();
  }
  m.gravity = Vector3(0.3, -9.81, 0.7);  // out of the plane too: indeterminate components
  Data data(m);
  VectorX q = VectorX::Zero(m.nv()), qd = q, qdd = q;
  const auto maps = w.variables();
  std::vector<Motion1> ref;
  for (int k = 0; k < 5; ++k) ref.push_back({w.t_ref[k], 0, 0});
  q = estimateFrom<double>(m, maps, ref, 0.05);
  const int o2 = var(m, "O2");
  for (int step = 0; step < 12; ++step) {
    q[o2] = w.t_ref[0] + 0.03 * step;
    qd[o2] = 1.3;
    qdd[o2] = -0.7;
    REQUIRE(analyzeKinematics(m, data, q, qd, qdd));
    const DynamicsReport rep = computeDynamics(m, data, qd);
    CHECK(rep.wrench_imbalance < 1e-12);
    CHECK(rep.power_residual < 1e-12);
    requireStatics(m, data, "six-bar step " + std::to_string(step));
  }
}

TEST_CASE("Thesis robot, four-bar with out-of-plane loads, RCCC loop: the minimum-norm statics")
{
  using namespace mixedloop::test::dyn;
  std::vector<std::pair<std::string, Robot>> robots;
  robots.emplace_back("thesis robot", dyn::thesisRobot());
  {
    const FourBar fb;
    Robot r = fourBarRobot(fb, false);
    r.builder.addLoad("coupler", Vector3(-1.0, 0.4, 0.3), Vector3(2.0, -1.0, 12.0), Vector3(3.0, -4.0, 1.0));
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
    Data data(m);
    VectorX q = run.q_start, qd = VectorX::Zero(m.nv()), qdd = qd;
    for (int step = 1; step <= run.steps; ++step) {
      REQUIRE(runKinematics(r, run, step, data, q, qd, qdd));
      computeDynamics(m, data, qd);
      requireStatics(m, data, name + " step " + std::to_string(step));
    }
  }
}
