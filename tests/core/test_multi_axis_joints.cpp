// Universal and spherical joints, as tree joints and as cut joints.
//
// Validation:
// - placements against the products of rotations written here with Eigen's AngleAxis from the
//   axes as the user gives them (not the library's pre / post);
// - link and point velocities and accelerations of an open chain with a universal and a
//   spherical joint against central differences along a motion on the rotation group;
// - an RSUR spatial four-bar (cut at its revolute joint, and at its universal joint) against
//   the closed form of its input-output equation |B - A| = b and its analytic derivatives;
// - the RSSR (a ball at B), whose coupler's spin is an idle freedom: found from the topology,
//   held, and the rocker against the same closed form;
// - a spherical joint through a full turn about a tilted axis (as a cut joint, and as a tree
//   joint with the revolute cut joint driven) against the closed form r = -theta n.

#include "catch.hpp"
#include "support/dynamics_models.hpp"

#include <mixedloop/mixedloop.hpp>

#include <cmath>

using namespace mixedloop;
using namespace mixedloop::test::dyn;

namespace {

Matrix3 angleAxis(double angle, const Vector3& axis) { return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix(); }

Matrix3 rotationOfVector(const Vector3& r)
{
  const double t = r.norm();
  return t == 0 ? Matrix3(Matrix3::Identity()) : angleAxis(t, r / t);
}

/// The RSUR's rocker angle from its pin B: B = B0 + c (0, cos phi, sin phi).
double rockerAngle(const RsurGeometry& g, const Vector3& pin) { return std::atan2(pin.z() - g.b0.z(), pin.y() - g.b0.y()); }

/// The closed form of the RSUR: P cos(phi) + Q sin(phi) = R from |B - A|^2 = b^2, and phi' =
/// dphi/dtheta, phi'' by implicit differentiation of F(theta, phi) = P cos(phi) + Q sin(phi) - R.
struct RsurClosedForm {
  double phi, d1, d2;
};

RsurClosedForm rsurClosedForm(const RsurGeometry& g, double theta, int branch)
{
  const double a = g.a, c = g.c, b = g.coupler();
  const double d = g.b0.x(), e = g.b0.y(), f = g.b0.z();
  const double ct = std::cos(theta), st = std::sin(theta);
  const double P = 2 * c * (e - a * st), Q = 2 * c * f;
  const double R = b * b - (d * d + e * e + f * f + a * a + c * c) + 2 * a * d * ct + 2 * a * e * st;
  RsurClosedForm out;
  out.phi = std::atan2(Q, P) + branch * std::acos(R / std::hypot(P, Q));
  const double cp = std::cos(out.phi), sp = std::sin(out.phi);
  const double Pt = -2 * c * a * ct, Rt = -2 * a * d * st + 2 * a * e * ct;
  const double Ft = Pt * cp - Rt;
  const double Fp = -P * sp + Q * cp;
  const double Ftt = 2 * c * a * st * cp + 2 * a * d * ct + 2 * a * e * st;
  const double Ftp = -Pt * sp;
  const double Fpp = -P * cp - Q * sp;
  out.d1 = -Ft / Fp;
  out.d2 = -(Ftt + 2 * Ftp * out.d1 + Fpp * out.d1 * out.d1) / Fp;
  return out;
}

double wrapAngle(double x) { return std::remainder(x, 2 * kPi); }

}  // namespace

TEST_CASE("universal and spherical joints are placed as the products of their rotations", "[joints]")
{
  ModelBuilder b;
  b.addLink("l1", inertia(1, Vector3::Zero(), 1, 1, 1));
  b.addLink("l2", inertia(1, Vector3::Zero(), 1, 1, 1));
  const Vector3 xyz(0.3, -0.2, 0.5), rpy(0.2, -0.4, 0.7), a1(0.3, 1.0, -0.2), a2(1.0, 0.1, 0.4);
  const Transform origin = xyzRpy(xyz, rpy);
  const auto pl = originAxisPlacement(origin, a1);
  b.addJoint("u", JointType::Universal, "ground", "l1", pl.first, pl.second, secondAxisInJointFrame(a1, a2));
  const Transform s_origin = xyzRpy(Vector3(0.1, 0.7, -0.3), Vector3(-0.5, 0.3, 0.1));
  const auto ps = originAxisPlacement(s_origin, Vector3(0, 0, 1));
  b.addJoint("s", JointType::Spherical, "l1", "l2", ps.first, ps.second);
  const Model m = b.build();
  REQUIRE(m.nv() == 5);
  const auto& u = m.joints[0];
  const auto& s = m.joints[1];
  CHECK(u.var_first == 0);
  CHECK(u.nq() == 2);
  CHECK(s.var_first == 2);
  CHECK(s.nq() == 3);
  CHECK(std::string(variableName(u.type, m.variables[1])) == "theta2");
  CHECK(std::string(variableName(s.type, m.variables[4])) == "rz");
  Data data(m);
  for (const Vector3& r : {Vector3(0.4, -1.1, 0.6), Vector3(0, 0, 0), Vector3(3.0, 0.5, -0.9), Vector3(1e-9, 0, 2e-9)}) {
    VectorX q(5);
    q << 0.7, -1.3, r.x(), r.y(), r.z();
    updatePlacements(m, data, q);
    Transform l1 = Transform::Identity();
    l1.linear() = origin.linear() * angleAxis(q[0], a1) * angleAxis(q[1], a2);
    l1.translation() = xyz;
    Transform l2 = l1 * s_origin;
    l2.linear() = l2.linear() * rotationOfVector(r);
    CHECK((data.oMi[1].matrix() - l1.matrix()).cwiseAbs().maxCoeff() < 1e-14);
    CHECK((data.oMi[2].matrix() - l2.matrix()).cwiseAbs().maxCoeff() < 1e-14);
  }
}

TEST_CASE("a universal joint with parallel axes is refused", "[joints]")
{
  ModelBuilder b;
  b.addLink("l1");
  const auto pl = originAxisPlacement(Transform(Transform::Identity()), Vector3(0, 0, 1));
  CHECK_THROWS_AS(b.addJoint("u", JointType::Universal, "ground", "l1", pl.first, pl.second, Vector3(0, 0, 2)),
                  ModelError);
  CHECK_THROWS_AS(b.addJoint("u", JointType::Universal, "ground", "l1", pl.first, pl.second, Vector3(0, 0, 0)),
                  ModelError);
}

TEST_CASE("velocities and accelerations of a chain of universal and spherical joints agree with central "
          "differences on the rotation group",
          "[joints][finite-differences]")
{
  Robot r;
  r.link("l1", inertia(1, Vector3::Zero(), 1, 1, 1));
  r.link("l2", inertia(1, Vector3::Zero(), 1, 1, 1));
  r.link("l3", inertia(1, Vector3::Zero(), 1, 1, 1));
  r.originAxis("u", JointType::Universal, "ground", "l1", Vector3(0.1, 0.2, 0.3), Vector3(0.3, -0.2, 0.1),
               Vector3(0.2, 0.3, 1.0), Vector3::Zero(), Vector3::Zero(), Vector3(1.0, -0.2, 0.1));
  r.originAxis("s", JointType::Spherical, "l1", "l2", Vector3(0.5, -0.1, 0.4), Vector3(0.4, 0.1, -0.3),
               Vector3::UnitZ(), Vector3(0.1, 0, 0.05), Vector3(0.2, 0, 0));
  r.originAxis("j", JointType::Revolute, "l2", "l3", Vector3(0.3, 0.6, -0.2), Vector3(0, 0.5, 0), Vector3(1, 1, 0));
  r.driven = {"u", "s", "j"};
  r.build();
  const Model& m = r.model;
  REQUIRE(m.nv() == 6);
  // q(t): the angles quadratic in t; the spherical joint exp(r0) exp(t w + t^2 alpha / 2), whose
  // angular velocity in the frame after the rotation is w at t = 0 and its derivative alpha.
  VectorX q0(6), qd(6), qdd(6);
  q0 << 0.4, -0.7, 0, 0, 0, 1.1;
  qd << 1.2, -0.8, 0.9, -1.4, 0.6, 0.5;
  qdd << -0.6, 1.1, 0.7, 0.3, -1.2, 0.9;
  const Vector3 p(0.2, -0.3, 0.4);  // a point on l3
  // A small rotation, and one of 3.1 rad (near a half turn, where the rotation vector flips).
  for (const Vector3& r0 : {Vector3(0.3, -0.5, 0.2), Vector3(Vector3(1.8, 2.2, -1.3).normalized() * 3.1)}) {
    INFO("r0 = " << r0.transpose());
    const auto qAt = [&](double t) {
      VectorX q = q0;
      for (int v : {0, 1, 5}) q[v] = q0[v] + t * qd[v] + 0.5 * t * t * qdd[v];
      const Vector3 u = t * qd.segment<3>(2) + 0.5 * t * t * qdd.segment<3>(2);
      q.segment<3>(2) = spatial::logSO3<double>(rotationOfVector(r0) * rotationOfVector(u));
      return q;
    };
    Data data(m);
    const auto place = [&](double t) {
      updatePlacements(m, data, qAt(t));
      return std::make_pair(data.oMi, Vector3(data.oMi[3] * p));
    };
    // Error model: first differences M3 h^2 / 6 + eps / h; second M4 h^2 / 12 + 4 eps / h^2, rates
    // and their derivatives of order one here.
    const double h = 1e-4, h2 = 1e-3;
    const auto [f1, x1] = place(h);
    const auto [fm1, xm1] = place(-h);
    const auto [f2, x2] = place(h2);
    const auto [fm2, xm2] = place(-h2);
    const auto [f0, x0] = place(0);
    updateVelocities(m, data, qd);
    updateAccelerations(m, data, qd, qdd);
    const PointState ps = pointState(m, data, 3, p);
    CHECK((ps.velocity - (x1 - xm1) / (2 * h)).norm() < 1e-6);
    CHECK((ps.acceleration - (x2 - 2 * x0 + xm2) / (h2 * h2)).norm() < 2e-5);
    for (int l = 1; l <= 3; ++l) {
      INFO("link " << l);
      const Matrix3 w_hat = (f1[l].linear() - fm1[l].linear()) / (2 * h) * f0[l].linear().transpose();
      const Vector3 w(w_hat(2, 1), w_hat(0, 2), w_hat(1, 0));
      CHECK((angularVelocity(data, l) - w).norm() < 1e-6);
      // The link's angular acceleration: the second difference of R gives alpha^ + w^ w^ (R(0)^T
      // after it); the skew part is alpha^.
      const Matrix3 dd = (f2[l].linear() - 2 * f0[l].linear() + fm2[l].linear()) / (h2 * h2) * f0[l].linear().transpose();
      const Matrix3 skew = (dd - dd.transpose()) / 2;
      CHECK((angularAcceleration(data, l) - Vector3(skew(2, 1), skew(0, 2), skew(1, 0))).norm() < 2e-5);
    }
  }
}

namespace {

/// Follows the RSUR (or, `spherical_at_b`, the RSSR) through a full crank turn against the closed
/// form of its input-output equation; returns the largest errors of the rocker pin.
Vector3 followFourBar(bool cut_at_b, bool spherical_at_b)
{
  const RsurGeometry g;
  Robot r = rsurRobot(cut_at_b, spherical_at_b);
  r.build();
  const Model& m = r.model;
  CHECK(m.joints[static_cast<std::size_t>(m.findJoint(cut_at_b ? "j3" : "j4"))].cut);
  const Run run = rsurRun(r);
  Data data(m, r.task);
  VectorX q = run.q_start, qd = VectorX::Zero(m.nv()), qdd = qd;
  const int rocker = m.findLink("rocker");
  int branch = 0;
  Vector3 worst = Vector3::Zero();
  for (int step = 1; step <= run.steps; ++step) {
    INFO("step " << step);
    REQUIRE(runKinematics(r, run, step, data, q, qd, qdd));
    CHECK(!data.loops[0].change_point);  // the crank turns on one assembly branch
    const double theta = q[r.var("j1")], td = qd[r.var("j1")], tdd = qdd[r.var("j1")];
    const PointState pin = pointState(m, data, rocker, Vector3::Zero());  // the rocker's frame is at B
    const double phi = rockerAngle(g, pin.position);
    if (step == 1) {  // the branch of the design pose
      branch = std::abs(wrapAngle(rsurClosedForm(g, theta, 1).phi - phi)) <
                       std::abs(wrapAngle(rsurClosedForm(g, theta, -1).phi - phi))
                   ? 1
                   : -1;
      CHECK(std::abs(wrapAngle(phi - g.phi0)) < 1e-12);
    }
    const RsurClosedForm cf = rsurClosedForm(g, theta, branch);
    const double phid = cf.d1 * td, phidd = cf.d2 * td * td + cf.d1 * tdd;
    const Vector3 radial(0, std::cos(cf.phi), std::sin(cf.phi)), tangent(0, -std::sin(cf.phi), std::cos(cf.phi));
    const Vector3 pos = g.rockerPin(cf.phi);
    const Vector3 vel = g.c * tangent * phid;
    const Vector3 acc = g.c * (tangent * phidd - radial * phid * phid);
    CHECK((pin.position - pos).norm() < 1e-10);
    CHECK((pin.velocity - vel).norm() < 1e-10);
    CHECK((pin.acceleration - acc).norm() < 1e-10);
    CHECK(std::abs((pin.position - g.crankPin(theta)).norm() - g.coupler()) < 1e-12);
    // The rocker turns about ground x.
    CHECK((angularVelocity(data, rocker) - Vector3(phid, 0, 0)).norm() < 1e-10);
    CHECK((angularAcceleration(data, rocker) - Vector3(phidd, 0, 0)).norm() < 1e-10);
    worst = worst.cwiseMax(Vector3((pin.position - pos).norm(), (pin.velocity - vel).norm(),
                                   (pin.acceleration - acc).norm()));
  }
  return worst;
}

}  // namespace

TEST_CASE("an RSUR spatial four-bar follows the closed form of its input-output equation", "[joints][closed-form]")
{
  for (bool cut_at_universal : {false, true}) {
    INFO((cut_at_universal ? "cut at the universal joint" : "cut at the rocker's revolute joint"));
    const Vector3 worst = followFourBar(cut_at_universal, false);
    WARN("RSUR " << (cut_at_universal ? "cut at U" : "cut at R") << ": largest error of the rocker pin: position "
                 << worst[0] << ", velocity " << worst[1] << ", acceleration " << worst[2]);
  }
}

TEST_CASE("an RSSR spatial four-bar: the coupler's spin is an idle freedom, held, and the rest follows the "
          "closed form of its input-output equation",
          "[joints][closed-form][idle]")
{
  for (bool cut_at_spherical : {false, true}) {
    INFO((cut_at_spherical ? "cut at the spherical joint B" : "cut at the rocker's revolute joint"));
    Robot r = rsurRobot(cut_at_spherical, true);
    r.build();
    const Model& m = r.model;
    REQUIRE(r.task.groups.size() == 1);
    const auto& spins = r.task.groups[0].idle_spins;
    REQUIRE(spins.size() == 1);
    CHECK(spins[0].links == std::vector<int>{m.findLink("coupler")});
    CHECK(((spins[0].joint == m.findJoint("j2") && spins[0].other_joint == m.findJoint("j3")) ||
           (spins[0].joint == m.findJoint("j3") && spins[0].other_joint == m.findJoint("j2"))));
    // The idle spin is not an under-determined loop: J_u with the hold's row has full rank.
    const MobilityReport mobility = checkMobility(m, r.task, VectorX(VectorX::Zero(m.nv())));
    CHECK(mobility.kind == MobilityReport::Kind::Ok);
    const Vector3 worst = followFourBar(cut_at_spherical, true);
    WARN("RSSR " << (cut_at_spherical ? "cut at S" : "cut at R") << ": largest error of the rocker pin: position "
                 << worst[0] << ", velocity " << worst[1] << ", acceleration " << worst[2]);
  }
}

TEST_CASE("an idle spin is the part bounded by two passive balls, whatever it carries; a universal joint "
          "or a driven ball leaves none",
          "[joints][idle]")
{
  Robot rsur = rsurRobot(false, false);
  rsur.build();
  CHECK(rsur.task.groups[0].idle_spins.empty());
  // A link hung from the RSSR's coupler by a driven revolute joint spins with it: one idle spin
  // of two links.
  Robot hung = rsurRobot(false, true);
  hung.link("hung", inertia(0.2, Vector3(0.1, 0, 0), 0, 0.001, 0.001));
  hung.originAxis("jh", JointType::Revolute, "coupler", "hung", Vector3(0.2, 0, 0), Vector3::Zero(), Vector3::UnitX());
  hung.driven.push_back("jh");
  hung.build();
  const Model& m = hung.model;
  REQUIRE(hung.task.groups[0].idle_spins.size() == 1);
  CHECK(hung.task.groups[0].idle_spins[0].links == std::vector<int>{m.findLink("coupler"), m.findLink("hung")});
  // Driving the ball at A fixes the coupler's rotation: nothing is idle.
  Robot driven = rsurRobot(false, true);
  driven.driven.push_back("j2");
  driven.build();
  CHECK(driven.task.groups[0].idle_spins.empty());
}

TEST_CASE("a spherical joint turns a full turn about a tilted axis without loss of accuracy", "[joints][closed-form]")
{
  // A link on a driven revolute joint about n through the origin, closed to the ground by a
  // spherical joint at 0.5 n (cut joint); or hung from the ground by a spherical joint at the
  // origin, closed by the driven revolute cut joint about n. Either way the spherical joint turns
  // by theta about n: r = -theta n (wrapped to an angle of at most pi), qd = -theta' n, qdd =
  // -theta'' n in the frame after its rotation (n is on the axis, so the same there).
  // Steps of 5 degrees land on the half turn; steps of 5.5 degrees cross it between two steps,
  // where the rotation vector flips to its antipode (the correction is measured on the rotation
  // group, so that the flip is no jump: no substeps either way).
  const Vector3 n = Vector3(1, 2, 2) / 3;
  for (double increment : {5.0, 5.5})
  for (bool spherical_cut : {true, false}) {
    INFO((spherical_cut ? "spherical cut joint" : "spherical tree joint") << ", steps of " << increment << " degrees");
    Robot r;
    r.link("L", inertia(2.0, Vector3(0.3, -0.1, 0.2), 0.05, 0.04, 0.06, 0.004, -0.002, 0.003));
    const Vector3 zero = Vector3::Zero();
    if (spherical_cut) {
      r.originAxis("R", JointType::Revolute, "ground", "L", zero, zero, n);
      r.originAxis("S", JointType::Spherical, "L", "ground", 0.5 * n, zero, Vector3::UnitZ(), 0.5 * n, zero);
    } else {
      r.originAxis("S", JointType::Spherical, "ground", "L", zero, zero, Vector3::UnitZ());
      r.originAxis("R", JointType::Revolute, "L", "ground", zero, zero, n);
    }
    r.driven = {"R"};
    r.builder.setGravity(Vector3(0, 0, -9.81));
    r.build();
    const Model& m = r.model;
    Run run;
    run.steps = static_cast<int>(std::ceil(360 / increment)) + 1;
    run.driven.push_back({r.var("R"), 0.0, increment * kDeg, 0.9, -0.4});
    run.q_start = VectorX::Zero(m.nv());
    Data data(m, r.task);
    VectorX q = run.q_start, qd = VectorX::Zero(m.nv()), qdd = qd;
    const int s = m.joints[static_cast<std::size_t>(m.findJoint("S"))].var_first;
    double worst = 0;
    for (int step = 1; step <= run.steps; ++step) {
      INFO("step " << step);
      REQUIRE(runKinematics(r, run, step, data, q, qd, qdd));
      CHECK(data.loops[0].substeps == 0);
      CHECK(data.loops[0].sigma_min > 0.5);
      const double theta = q[r.var("R")];
      const Vector3 rs = q.segment<3>(s);
      // The rotation, and the vector itself: -theta n with the angle wrapped to [-pi, pi].
      CHECK((rotationOfVector(rs) - angleAxis(-theta, n)).cwiseAbs().maxCoeff() < 1e-13);
      CHECK(rs.norm() <= kPi + 1e-12);
      const double wrapped = wrapAngle(-theta);
      if (std::abs(std::abs(wrapped) - kPi) > 1e-6) CHECK((rs - wrapped * n).norm() < 1e-12);
      CHECK((qd.segment<3>(s) + qd[r.var("R")] * n).norm() < 1e-12);
      CHECK((qdd.segment<3>(s) + qdd[r.var("R")] * n).norm() < 1e-12);
      worst = std::max(worst, (rotationOfVector(rs) - angleAxis(-theta, n)).cwiseAbs().maxCoeff());
    }
    WARN((spherical_cut ? "spherical cut joint" : "spherical tree joint") << " through a full turn: largest rotation error "
                                                                        << worst);
  }
}

TEST_CASE("a driven spherical joint in a loop is followed on the rotation group through a full turn",
          "[joints][closed-form]")
{
  // The link hangs from the ground by a driven spherical joint at the origin, r = -t n on step k
  // (t = (k - 1) 5 degrees, past the half turn where the rotation vector flips), and closes to the
  // ground by a revolute cut joint about n: the revolute joint is at theta = t, with rates
  // theta' = -n . qd_s, theta'' = -n . qdd_s. The loop is consistent (the spherical joint's other
  // two axes do not open it), so Newton's least-squares steps close it exactly. The predictor's
  // driven change is then the local increment, the same at every step, across the flip.
  const Vector3 n = Vector3(1, 2, 2) / 3;
  Robot r;
  r.link("L", inertia(2.0, Vector3(0.3, -0.1, 0.2), 0.05, 0.04, 0.06, 0.004, -0.002, 0.003));
  const Vector3 zero = Vector3::Zero();
  r.originAxis("S", JointType::Spherical, "ground", "L", zero, zero, Vector3::UnitZ());
  r.originAxis("R", JointType::Revolute, "L", "ground", zero, zero, n);
  r.driven = {"S"};
  r.build();
  const Model& m = r.model;
  const int s = m.joints[static_cast<std::size_t>(m.findJoint("S"))].var_first;
  Run run;
  run.steps = 73;
  const double inc = 5 * kDeg, rate = 0.9, acc = -0.4;
  for (int k = 0; k < 3; ++k) run.driven.push_back({s + k, 0.0, -inc * n[k], -rate * n[k], -acc * n[k]});
  run.q_start = VectorX::Zero(m.nv());
  Data data(m, r.task);
  VectorX q = run.q_start, qd = VectorX::Zero(m.nv()), qdd = qd;
  for (int step = 1; step <= run.steps; ++step) {
    INFO("step " << step);
    REQUIRE(runKinematics(r, run, step, data, q, qd, qdd));
    CHECK(std::abs(q[r.var("R")] - (step - 1) * inc) < 1e-11);
    CHECK(std::abs(qd[r.var("R")] - rate) < 1e-12);
    CHECK(std::abs(qdd[r.var("R")] - acc) < 1e-12);
  }
}

TEST_CASE("a driven spherical joint on a path that turns its axis: the loop's spherical unknown "
          "follows it on the rotation group",
          "[joints][closed-form]")
{
  // A link hung from the ground by a driven spherical joint S1 at the origin and closed to the
  // ground by a spherical cut joint S2 at the same point: exp(r1) exp(r2) = I, so r2 is the
  // rotation vector of exp(-r1), and the rates are qd2 = -exp(r1) qd1, qdd2 = -exp(r1) qdd1 (S2's
  // frame after its rotation is the ground's; S1's is the link's). The driven rotation vector
  // r1 = r0 + (k - 1) increment with r0 not along the increment turns its axis from step to step
  // and passes the half turn; the predictor's driven change is the local increment
  // log(exp(r_last)^T exp(r)), not the difference of the vectors (which only costs iterations
  // when it is wrong: the closure is exact either way).
  Robot r;
  r.link("L", inertia(2.0, Vector3(0.3, -0.1, 0.2), 0.05, 0.04, 0.06, 0.004, -0.002, 0.003));
  const Vector3 zero = Vector3::Zero();
  r.originAxis("S1", JointType::Spherical, "ground", "L", zero, zero, Vector3::UnitZ());
  r.originAxis("S2", JointType::Spherical, "L", "ground", zero, zero, Vector3::UnitZ());
  r.driven = {"S1"};
  r.build();
  const Model& m = r.model;
  const int s1 = m.joints[static_cast<std::size_t>(m.findJoint("S1"))].var_first;
  const int s2 = m.joints[static_cast<std::size_t>(m.findJoint("S2"))].var_first;
  const Vector3 r0(0.3, -0.2, 0.1), inc(0.05, 0.11, -0.08), w(0.7, -0.4, 1.1), dw(-0.3, 0.8, 0.2);
  Run run;
  run.steps = 40;  // |r1| from 0.37 to 5.6 rad
  for (int k = 0; k < 3; ++k) run.driven.push_back({s1 + k, r0[k], inc[k], w[k], dw[k]});
  run.q_start = VectorX::Zero(m.nv());
  Data data(m, r.task);
  VectorX q = run.q_start, qd = VectorX::Zero(m.nv()), qdd = qd;
  int iterations = 0;
  for (int step = 1; step <= run.steps; ++step) {
    INFO("step " << step);
    REQUIRE(runKinematics(r, run, step, data, q, qd, qdd));
    iterations += data.loops[0].iterations;
    const Vector3 r1 = q.segment<3>(s1);
    const Matrix3 rot1 = rotationOfVector(r1);
    CHECK((rotationOfVector(q.segment<3>(s2)) - rot1.transpose()).cwiseAbs().maxCoeff() < 1e-13);
    CHECK(q.segment<3>(s2).norm() <= kPi + 1e-12);
    CHECK((qd.segment<3>(s2) + rot1 * w).norm() < 1e-12);
    CHECK((qdd.segment<3>(s2) + rot1 * dw).norm() < 1e-12);
  }
  // The loop is solved by the predictor itself when the driven change is the local increment
  // (measured: 1 iteration over the 40 steps; 64 with the difference of the vectors instead).
  CHECK(iterations < run.steps);
  WARN("driven spherical joint on a turning axis: " << iterations << " Newton iterations over " << run.steps << " steps");
}
