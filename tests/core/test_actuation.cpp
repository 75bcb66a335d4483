// The task (actuation.hpp) apart from the mechanism: one Model analysed with two sets of driven
// joints, each against an independent solution (validation); an open tree with free joints as a
// Model; what makeActuation refuses; and the solver state a Data carries (warm start, closure),
// which queries leave alone.
//
// The independent solution is a planar loop in relative joint angles written here from its
// equations, not from the library: the DH loop A_1 ... A_N = I with A_k = Rz(t_k) Tx(L_k) is
//   sum_k L_k e^{i phi_k} = 0,  phi_N = 0 (mod 2 pi),  phi_k = t_1 + ... + t_k,
// solved by Newton on the unknown t_k; once differentiated, J t' = 0 with
//   d Re / d t_j = -sum_{k >= j} L_k sin phi_k,  d Im / d t_j = sum_{k >= j} L_k cos phi_k,
//   d phi_N / d t_j = 1;
// twice, J t'' = -(sum_k -L_k phi_k'^2 cos phi_k, sum_k -L_k phi_k'^2 sin phi_k, 0).

#include "catch.hpp"
#include "support/compare.hpp"
#include "support/mechanisms.hpp"

#include <cmath>
#include <string>
#include <vector>

using namespace mixedloop;
using namespace mixedloop::test;

namespace {

struct PlanarRelativeLoop {
  std::vector<double> length;

  int n() const { return static_cast<int>(length.size()); }
  std::vector<double> phi(const Eigen::VectorXd& t) const
  {
    std::vector<double> p(length.size());
    double acc = 0;
    for (int k = 0; k < n(); ++k) p[static_cast<std::size_t>(k)] = acc += t[k];
    return p;
  }
  Eigen::Vector3d residual(const Eigen::VectorXd& t) const
  {
    const auto p = phi(t);
    Eigen::Vector3d r = Eigen::Vector3d::Zero();
    for (int k = 0; k < n(); ++k) {
      r[0] += length[static_cast<std::size_t>(k)] * std::cos(p[static_cast<std::size_t>(k)]);
      r[1] += length[static_cast<std::size_t>(k)] * std::sin(p[static_cast<std::size_t>(k)]);
    }
    r[2] = std::remainder(p.back(), 2 * kPi);
    return r;
  }
  Eigen::MatrixXd jacobian(const Eigen::VectorXd& t) const
  {
    const auto p = phi(t);
    Eigen::MatrixXd j = Eigen::MatrixXd::Zero(3, n());
    for (int c = 0; c < n(); ++c) {
      for (int k = c; k < n(); ++k) {
        j(0, c) -= length[static_cast<std::size_t>(k)] * std::sin(p[static_cast<std::size_t>(k)]);
        j(1, c) += length[static_cast<std::size_t>(k)] * std::cos(p[static_cast<std::size_t>(k)]);
      }
      j(2, c) = 1;
    }
    return j;
  }
  static Eigen::MatrixXd columns(const Eigen::MatrixXd& j, const std::vector<int>& cols)
  {
    Eigen::MatrixXd out(j.rows(), static_cast<Eigen::Index>(cols.size()));
    for (std::size_t i = 0; i < cols.size(); ++i) out.col(static_cast<Eigen::Index>(i)) = j.col(cols[i]);
    return out;
  }
  /// Newton on the entries `unknown` of t (3 of them); false if it does not close to 1e-14.
  bool solve(Eigen::VectorXd& t, const std::vector<int>& unknown) const
  {
    for (int it = 0; it < 50; ++it) {
      const Eigen::Vector3d r = residual(t);
      if (r.norm() < 1e-14) return true;
      const Eigen::Vector3d dx = columns(jacobian(t), unknown).fullPivLu().solve(-r);
      for (std::size_t i = 0; i < unknown.size(); ++i) t[unknown[i]] += dx[static_cast<Eigen::Index>(i)];
    }
    return residual(t).norm() < 1e-13;
  }
  /// The unknown entries of td from the others: J_u td_u = -J_d td_d.
  void rates(const Eigen::VectorXd& t, Eigen::VectorXd& td, const std::vector<int>& unknown) const
  {
    Eigen::VectorXd known = td;
    for (int u : unknown) known[u] = 0;
    const Eigen::MatrixXd j = jacobian(t);
    const Eigen::Vector3d x = columns(j, unknown).fullPivLu().solve(-j * known);
    for (std::size_t i = 0; i < unknown.size(); ++i) td[unknown[i]] = x[static_cast<Eigen::Index>(i)];
  }
  /// The unknown entries of tdd: J_u tdd_u = -J_d tdd_d - b(t, td).
  void accelerations(const Eigen::VectorXd& t, const Eigen::VectorXd& td, Eigen::VectorXd& tdd,
                     const std::vector<int>& unknown) const
  {
    const auto p = phi(t);
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    double w = 0;
    for (int k = 0; k < n(); ++k) {
      w += td[k];
      b[0] -= length[static_cast<std::size_t>(k)] * w * w * std::cos(p[static_cast<std::size_t>(k)]);
      b[1] -= length[static_cast<std::size_t>(k)] * w * w * std::sin(p[static_cast<std::size_t>(k)]);
    }
    Eigen::VectorXd known = tdd;
    for (int u : unknown) known[u] = 0;
    const Eigen::MatrixXd j = jacobian(t);
    const Eigen::Vector3d x = columns(j, unknown).fullPivLu().solve(-j * known - b);
    for (std::size_t i = 0; i < unknown.size(); ++i) tdd[unknown[i]] = x[static_cast<Eigen::Index>(i)];
  }
};

/// One task of a planar loop: the loop's joints (in loop order, as names), which of them the task
/// drives, and its motion.
struct PlanarTask {
  std::string name;
  std::vector<std::string> driven;  ///< joints of the whole robot driven by the task
  std::vector<int> loop_unknowns;   ///< positions in the loop of its unknown joints
  double increment = 0.01;          ///< of the first driven variable per step (rad)
};

/// Runs `steps` steps of `task` on `m` from the closed configuration q_start, the driven variables
/// moving by `increment` per step with rate `rate` and acceleration `accel`, and compares the loop
/// joints with the independent solution at every step. Returns the largest error.
double compareTask(const Model& m, const PlanarRelativeLoop& loop, const std::vector<std::string>& loop_joints,
                   const PlanarTask& pt, const VectorX& q_start, int steps)
{
  const Actuation task = makeActuation(m, pt.driven);
  REQUIRE(checkMobility(m, task, q_start));
  Data data(m, task);
  std::vector<DrivenMotion> motion;
  int k = 0;
  for (int v : task.driven_variables) {
    motion.push_back({v, q_start[v], pt.increment * (1 + k % 3), 0.7 - 0.3 * k, 0.4 + 0.2 * k});
    ++k;
  }
  std::vector<int> loop_vars;
  for (const auto& j : loop_joints) loop_vars.push_back(var(m, j));
  VectorX q = q_start, qd = VectorX::Zero(m.nv()), qdd = VectorX::Zero(m.nv());
  Eigen::VectorXd t(loop.n());
  for (int i = 0; i < loop.n(); ++i) t[i] = q_start[loop_vars[static_cast<std::size_t>(i)]];
  double worst = 0;
  for (int step = 1; step <= steps; ++step) {
    setDrivenState(motion, step, q, qd, qdd);
    const auto res = analyzeKinematics(m, task, data, q, qd, qdd);
    REQUIRE(res);
    Eigen::VectorXd td(loop.n()), tdd(loop.n());
    for (int i = 0; i < loop.n(); ++i) {
      const int v = loop_vars[static_cast<std::size_t>(i)];
      if (task.isDriven(v)) t[i] = q[v];
      td[i] = task.isDriven(v) ? qd[v] : 0;
      tdd[i] = task.isDriven(v) ? qdd[v] : 0;
    }
    REQUIRE(loop.solve(t, pt.loop_unknowns));
    loop.rates(t, td, pt.loop_unknowns);
    loop.accelerations(t, td, tdd, pt.loop_unknowns);
    for (int u : pt.loop_unknowns) {
      const int v = loop_vars[static_cast<std::size_t>(u)];
      INFO(pt.name << ", step " << step << ", joint " << loop_joints[static_cast<std::size_t>(u)]);
      const double e = std::max({std::abs(std::remainder(q[v] - t[u], 2 * kPi)), std::abs(qd[v] - td[u]),
                                 std::abs(qdd[v] - tdd[u])});
      CHECK(e < 1e-10);
      worst = std::max(worst, e);
    }
  }
  return worst;
}

}  // namespace

TEST_CASE("one Model, two tasks: a four-bar driven from its crank, then from its rocker", "[actuation]")
{
  const FourBarDims d;
  const Mechanism<double> fb = fourBar<double>(d, Placement::Dh);
  const Model& m = fb.model;
  // A closed configuration from Freudenstein's closed form, crank at 2.2 rad: the rocker is then
  // near the middle of its range (about 1.77 to 2.47 rad from the ground line), away from the
  // limit positions where driving it would stop.
  const Motion1 crank{2.2, 0, 0};
  const FourBarSolution cf = fourBarClosedForm(d, crank, +1);
  REQUIRE(cf.assembles);
  VectorX q0 = VectorX::Zero(m.nv());
  for (const auto& vm : fourBarVariables(Placement::Dh)) q0[var(m, vm.joint)] = mapped(vm, {crank, cf.t3, cf.t4}).q;
  // The DH four-bar is the planar loop O2 A B O4 with lengths a, b, c, -d.
  const PlanarRelativeLoop loop{{d.a, d.b, d.c, -d.d}};
  const std::vector<std::string> joints = {"O2", "A", "B", "O4"};
  const double from_crank = compareTask(m, loop, joints, {"driven from the crank", {"O2"}, {1, 2, 3}}, q0, 30);
  const double from_rocker = compareTask(m, loop, joints, {"driven from the rocker", {"O4"}, {0, 1, 2}, 0.005}, q0, 30);
  WARN("four-bar, one Model: largest error against the independent loop solution " << sci(from_crank)
       << " driven from the crank, " << sci(from_rocker) << " from the rocker (tolerance 1e-10)");
  // The crank-driven task against Freudenstein's closed form too.
  const Actuation task = makeActuation(m, {"O2"});
  Data data(m, task);
  VectorX q = q0, qd = VectorX::Zero(m.nv()), qdd = VectorX::Zero(m.nv());
  qd[var(m, "O2")] = 0.8;
  qdd[var(m, "O2")] = -0.3;
  REQUIRE(analyzeKinematics(m, task, data, q, qd, qdd));
  const Motion1 moving{crank.q, 0.8, -0.3};
  const FourBarSolution cf2 = fourBarClosedForm(d, moving, +1);
  for (const auto& vm : fourBarVariables(Placement::Dh)) {
    const Motion1 expect = mapped(vm, {moving, cf2.t3, cf2.t4});
    const int v = var(m, vm.joint);
    CHECK(std::abs(std::remainder(q[v] - expect.q, 2 * kPi)) < 1e-10);
    CHECK(std::abs(qd[v] - expect.qd) < 1e-10);
    CHECK(std::abs(qdd[v] - expect.qdd) < 1e-10);
  }
}

TEST_CASE("one Model, two tasks: the thesis robot with two actuator sets", "[actuation]")
{
  const ThesisRobot<double> r = thesisRobot<double>();
  const Model& m = r.model;
  // Closed configuration of step 1 of the thesis's own task.
  Data data(m, r.task);
  VectorX q = r.q0, qd = VectorX::Zero(m.nv()), qdd = VectorX::Zero(m.nv());
  setDrivenState(r.motion, 1, q, qd, qdd);
  REQUIRE(solveLoopClosure(m, r.task, data, q));
  // The five-bar A2 A3 A4 A10 A11 = I (DH, a = 2, 4, 4, 4, 2) closes into link 1.
  const PlanarRelativeLoop loop{{2, 4, 4, 4, 2}};
  const std::vector<std::string> joints = {"2", "3", "4", "10", "11"};
  const double thesis = compareTask(m, loop, joints, {"the thesis's inputs 2 and 11", thesisDrivenJoints(), {1, 2, 3}}, q, 10);
  const double other = compareTask(m, loop, joints, {"joints 3 and 10 driven", {"1", "3", "10", "6", "7", "8"}, {0, 2, 4}}, q, 10);
  WARN("thesis robot, one Model: largest error against the independent five-bar solution " << sci(thesis)
       << " with the thesis's inputs, " << sci(other) << " with joints 3 and 10 driven (tolerance 1e-10)");
}

TEST_CASE("an open tree with free joints is a Model; a task over it names what nothing determines", "[actuation]")
{
  ModelBuilder b;
  for (const char* l : {"l1", "l2", "l3"}) b.addLink(l);
  for (const auto& j : {std::make_pair("j1", std::make_pair("ground", "l1")), std::make_pair("j2", std::make_pair("l1", "l2")),
                        std::make_pair("j3", std::make_pair("l2", "l3"))}) {
    const auto pl = dhPlacement(1.0, 0.3, 0.0, 0.0);
    b.addJoint(j.first, JointType::Revolute, j.second.first, j.second.second, pl.first, pl.second);
  }
  Model m;
  REQUIRE_NOTHROW(m = b.build());
  CHECK(m.nloops() == 0);
  CHECK(m.nv() == 3);
  try {
    (void)makeActuation(m, {"j1"});
    FAIL("makeActuation accepted free joints");
  } catch (const ModelError& e) {
    const std::string what = e.what();
    INFO(what);
    CHECK(e.entity() == Entity::Joint);
    CHECK(e.index() == 1);
    CHECK(what.find("'j2', 'j3'") != std::string::npos);
    CHECK(what.find("neither driven") != std::string::npos);
  }
  // Driving every joint, the tree is analysed without loops; the tree kinematics needs no task.
  const Actuation all = makeActuation(m, {"j1", "j2", "j3"});
  Data data(m, all);
  VectorX q = VectorX::Constant(3, 0.4), qd = VectorX::Constant(3, 0.5), qdd = VectorX::Zero(3);
  CHECK(analyzeKinematics(m, all, data, q, qd, qdd));
  CHECK(data.closed);
  Data tree(m);
  updatePlacements(m, tree, q);
  CHECK(tree.oMi[3].isApprox(data.oMi[3], 1e-15));
}

TEST_CASE("makeActuation refuses unknown, fixed and twice-driven joints with the entry's index", "[actuation]")
{
  const ThesisRobot<double> r = thesisRobot<double>();
  const auto refuses = [&](const std::vector<std::string>& driven, int index, const std::string& fragment) {
    try {
      (void)makeActuation(r.model, driven);
      FAIL("accepted");
    } catch (const ModelError& e) {
      INFO(e.what());
      CHECK(e.entity() == Entity::Driven);
      CHECK(e.index() == index);
      CHECK(std::string(e.what()).find(fragment) != std::string::npos);
    }
  };
  refuses({"1", "2", "99"}, 2, "unknown joint '99'");
  refuses({"1", "5"}, 1, "joint '5' is fixed and cannot be driven");
  refuses({"1", "2", "1"}, 2, "joint '1' is driven twice");
  // Driving nothing in the loop is a task (under-determined, as the mobility check says).
  const Actuation few = makeActuation(r.model, {"1", "6", "7", "8"});
  CHECK(few.nu() == 5);
  VectorX q = r.q0;
  const MobilityReport mob = checkMobility(r.model, few, q);
  CHECK(mob.kind == MobilityReport::Kind::UnderDetermined);
}

TEST_CASE("the warm start is explicit: resetWarmStart makes the estimates in q count", "[actuation][warm-start]")
{
  const FourBarDims d;
  const Mechanism<double> fb = fourBar<double>(d, Placement::Dh);
  const Model& m = fb.model;
  Data data(m, fb.task);
  const Motion1 crank{1.2, 0, 0};
  const auto branch = [&](int b) {
    const FourBarSolution cf = fourBarClosedForm(d, crank, b);
    VectorX q = VectorX::Zero(m.nv());
    for (const auto& vm : fourBarVariables(Placement::Dh)) q[var(m, vm.joint)] = mapped(vm, {crank, cf.t3, cf.t4}).q;
    return q;
  };
  const VectorX up = branch(+1), down = branch(-1);
  const int b = var(m, "B");
  VectorX q = up;
  q[b] += 0.05;  // an estimate near the first assembly
  REQUIRE(solveLoopClosure(m, fb.task, data, q));
  CHECK(std::abs(std::remainder(q[b] - up[b], 2 * kPi)) < 1e-10);
  // Warm: estimates of the other assembly in q are not read; the solution continues.
  VectorX q2 = down;
  REQUIRE(solveLoopClosure(m, fb.task, data, q2));
  CHECK(std::abs(std::remainder(q2[b] - up[b], 2 * kPi)) < 1e-10);
  // After the reset they are the start, and the other assembly is found.
  resetWarmStart(data);
  VectorX q3 = down;
  q3[b] += 0.05;
  REQUIRE(solveLoopClosure(m, fb.task, data, q3));
  CHECK(std::abs(std::remainder(q3[b] - down[b], 2 * kPi)) < 1e-10);
}

TEST_CASE("queries leave the solver state alone; the dynamics refuses a failed closure", "[actuation]")
{
  const ThesisRobot<double> r = thesisRobot<double>();
  const Model& m = r.model;
  Data data(m, r.task);
  VectorX q = r.q0, qd = VectorX::Zero(m.nv()), qdd = VectorX::Zero(m.nv());
  setDrivenState(r.motion, 1, q, qd, qdd);
  REQUIRE(analyzeKinematics(m, r.task, data, q, qd, qdd));
  const Data before = data;
  // checkMobility at another configuration and staticIndeterminacy work on their own.
  VectorX elsewhere = q;
  elsewhere[var(m, "3")] += 0.3;
  CHECK(checkMobility(m, r.task, elsewhere));
  (void)staticIndeterminacy(m, r.task, data);
  CHECK(data.groups[0].Ju == before.groups[0].Ju);
  CHECK(data.groups[0].warm == before.groups[0].warm);
  CHECK(data.groups[0].last_unknown == before.groups[0].last_unknown);
  for (std::size_t l = 0; l < data.oMi.size(); ++l) CHECK(data.oMi[l].matrix() == before.oMi[l].matrix());
  // The next step is the same as with no query in between.
  Data twin = before;
  VectorX qa = q, qda = qd, qdda = qdd, qb = q, qdb = qd, qddb = qdd;
  setDrivenState(r.motion, 2, qa, qda, qdda);
  setDrivenState(r.motion, 2, qb, qdb, qddb);
  const auto ra = analyzeKinematics(m, r.task, data, qa, qda, qdda);
  const auto rb = analyzeKinematics(m, r.task, twin, qb, qdb, qddb);
  CHECK(ra.iterations == rb.iterations);
  CHECK(qa == qb);
  // A closure that fails leaves data.closed false, and the dynamics refuses it.
  VectorX far = qa;
  far[var(m, "2")] += 3.0;  // the five-bar cannot reach
  SolverSettings s;
  s.max_iterations = 1;
  resetWarmStart(data);
  const auto bad = solveLoopClosure(m, r.task, data, far, s);
  REQUIRE(!bad);
  CHECK(!data.closed);
  CHECK_THROWS_AS(computeDynamics(m, r.task, data), std::invalid_argument);
  CHECK_THROWS_AS(solveLoopVelocity(m, r.task, data, qd), std::invalid_argument);
}
