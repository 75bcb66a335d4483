// Reactions and their sign conventions (DESIGN.md section 2): the reaction of joint j is the
// wrench its parent link exerts on its child link, moment about the origin of the joint frame
// fixed in the parent, base frame; the effort is its component along the joint axis.
//
// For an open chain the reaction at joint j must then be what accelerates everything outboard:
// the rate of change of the outboard links' momentum (m a_G, I alpha + w x I w, moments about the
// joint origin) minus their weights and the loads on them, i.e. minus the sum of D'Alembert's
// inertia wrenches and the applied wrenches. The test sums that directly over the outboard links
// (dynamics_reference.hpp) and compares, in the base frame and resolved in the child's and the
// parent's link frames.

#include "catch.hpp"
#include "support/dynamics_reference.hpp"

#include <random>

using namespace mixedloop;
using namespace mixedloop::test::dyn;

namespace {

/// Largest difference over all joints between the reaction and the outboard wrench, base frame
/// and both link frames, relative to the largest reaction; checks the efforts along the axes.
double checkOutboard(const Robot& r, const Data& data, const std::vector<int>& joints)
{
  const Model& m = r.model;
  double big = 0;
  for (int j : joints) big = std::max(big, data.reaction[static_cast<std::size_t>(j)].norm());
  double worst = 0;
  for (int j : joints) {
    const auto& jt = m.joints[static_cast<std::size_t>(j)];
    INFO("joint " << jt.name);
    const Vector3 o = jointOrigin(r, data, j);
    const Vector6 expected = outboardWrench(r, data, j, o);
    const Vector6& got = data.reaction[static_cast<std::size_t>(j)];
    INFO("reaction " << got.transpose() << "\noutboard " << expected.transpose());
    worst = std::max(worst, (got - expected).norm() / big);
    // Resolved in the child's frame and in the parent's (the thesis prints the latter).
    for (int l : {jt.child, jt.parent}) {
      const Matrix3 R = data.oMi[static_cast<std::size_t>(l)].linear();
      Vector6 got_l, exp_l;
      got_l << R.transpose() * got.head<3>(), R.transpose() * got.tail<3>();
      exp_l << R.transpose() * expected.head<3>(), R.transpose() * expected.tail<3>();
      worst = std::max(worst, (got_l - exp_l).norm() / big);
    }
    // Effort: the moment about the axis through the joint origin (revolute), the force along it
    // (prismatic).
    const Vector3 axis = jointAxis(r, data, j);
    if (jt.var_theta >= 0) CHECK(std::abs(data.effort[jt.var_theta] - expected.tail<3>().dot(axis)) < 1e-10 * big);
    if (jt.var_s >= 0) CHECK(std::abs(data.effort[jt.var_s] - expected.head<3>().dot(axis)) < 1e-10 * big);
  }
  return worst;
}

}  // namespace

TEST_CASE("Open chain: the reaction at every joint is the wrench that accelerates everything outboard, moment about the joint origin")
{
  Robot r = spatialArm();
  r.load("L6", Vector3(0.07, -0.03, 0.12), Vector3(4.0, -3.0, 7.5), Vector3(0.6, -0.4, 0.9));
  r.load("L3", Vector3(-0.02, 0.05, 0.01), Vector3(-1.5, 2.5, 0.5), Vector3(0.2, 0.3, -0.1), true);
  r.build();
  std::vector<int> all;
  for (int j = 0; j < r.model.njoints(); ++j) all.push_back(j);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0;
  for (int k = 0; k < 20; ++k) {
    VectorX q(6), qd(6), qdd(6);
    for (int i = 0; i < 6; ++i) {
      q[i] = 3.0 * u(rng);
      qd[i] = 2.5 * u(rng);
      qdd[i] = 6.0 * u(rng);
    }
    Data data(r.model, r.task);
    REQUIRE(analyzeKinematics(r.model, r.task, data, q, qd, qdd));
    computeDynamics(r.model, r.task, data, r.loads);
    INFO("state " << k);
    const double w = checkOutboard(r, data, all);
    CHECK(w < 1e-10);
    worst = std::max(worst, w);
  }
  WARN("spatial arm: worst relative difference to the outboard sums " << worst);
}

TEST_CASE("The thesis robot's open part: the reactions of joints 5 (fixed), 6, 7, 8 are the outboard wrenches")
{
  // No loop passes through joints 5 to 8: what they carry is fixed by the links beyond them.
  Robot r = thesisRobot();
  r.load("8", Vector3(0.5, 0.2, 0), Vector3(40, -25, 0), Vector3(0, 0, 30));
  r.build();
  const Run run = thesisRun(r);
  Data data(r.model, r.task);
  VectorX q = run.q_start, qd = VectorX::Zero(r.model.nv()), qdd = qd;
  const std::vector<int> joints{r.model.findJoint("5"), r.model.findJoint("6"), r.model.findJoint("7"),
                                r.model.findJoint("8")};
  for (int step = 1; step <= run.steps; ++step) {
    REQUIRE(runKinematics(r, run, step, data, q, qd, qdd));
    computeDynamics(r.model, r.task, data, r.loads);
    INFO("step " << step);
    CHECK(checkOutboard(r, data, joints) < 1e-10);
  }
}

TEST_CASE("Sign conventions on a static pendulum, by hand")
{
  // One link on a revolute joint about z at the origin, centre of mass at (L, 0, 0) of its frame,
  // at rest at q = 0 under gravity (0, -g, 0). The ground must push the link up with m g and twist
  // it counterclockwise with m g L to hold it: reaction (0, m g, 0, 0, 0, m g L), effort m g L.
  const double mass = 2.0, L = 0.75, g = 9.81;
  Robot r;
  r.link("arm", inertia(mass, Vector3(L, 0, 0), 0.01, 0.02, 0.03));
  r.originAxis("pivot", JointType::Revolute, "ground", "arm", Vector3(0, 0, 0.2), Vector3::Zero(), Vector3::UnitZ());
  r.driven = {"pivot"};
  r.builder.setGravity(Vector3(0, -g, 0));
  r.build();
  Data data(r.model, r.task);
  VectorX q = VectorX::Zero(1), qd = q, qdd = q;
  REQUIRE(analyzeKinematics(r.model, r.task, data, q, qd, qdd));
  computeDynamics(r.model, r.task, data, r.loads);
  Vector6 expected;
  expected << 0, mass * g, 0, 0, 0, mass * g * L;
  CHECK((data.reaction[0] - expected).norm() < 1e-12);
  CHECK(std::abs(data.effort[0] - mass * g * L) < 1e-12);

  // Turned by 90 degrees (the link's x along base y), with a link-frame load (0, -F, 0) at (2L, 0, 0):
  // the link's -y is base +x, so the load is the base force (F, 0, 0) at (0, 2L, 0), whose moment
  // about the pivot is (0, 2L) x (F, 0) = -2 L F; the weight now has no moment. The ground must
  // supply (-F, m g, 0) and +2 L F about z.
  const double F = 3.0;
  Robot r2;
  r2.link("arm", inertia(mass, Vector3(L, 0, 0), 0.01, 0.02, 0.03));
  r2.originAxis("pivot", JointType::Revolute, "ground", "arm", Vector3::Zero(), Vector3::Zero(), Vector3::UnitZ());
  r2.driven = {"pivot"};
  r2.builder.setGravity(Vector3(0, -g, 0));
  r2.load("arm", Vector3(2 * L, 0, 0), Vector3(0, -F, 0), Vector3::Zero(), true);
  r2.build();
  Data d2(r2.model, r2.task);
  q[0] = kPi / 2;
  REQUIRE(analyzeKinematics(r2.model, r2.task, d2, q, qd, qdd));
  computeDynamics(r2.model, r2.task, d2, r2.loads);
  expected << -F, mass * g, 0, 0, 0, 2 * L * F;
  CHECK((d2.reaction[0] - expected).norm() < 1e-12);
}
