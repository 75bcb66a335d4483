// Parallel robots and a rod-driven leg that close their loops through spherical joints, with
// the idle spins of their S-S rods (tests/support/parallel_models.hpp).
//
// Validation:
// - 6-UPS and 6-SPS Gough-Stewart platforms driven by the leg lengths of a prescribed platform
//   motion (the closed-form inverse kinematics, with its analytic rates): the platform's pose,
//   twist and acceleration come back to 1e-10; the SPS legs' six spins are idle freedoms;
// - a delta robot driven by its motors against an independent forward kinematics written here
//   (Newton on the three sphere conditions |p + R_p r_i - E_i| = L2, rates by implicit
//   differentiation), and its rates against central differences of those positions;
// - a leg whose knee is driven through an S-S rod gives the same tables with its balls
//   `spherical` (the rod's spin held) as with each ball built from three revolute joints and
//   massless links (the spin driven at 0), to 1e-10.

#include "catch.hpp"
#include "support/parallel_models.hpp"

#include <mixedloop/mixedloop.hpp>

#include <cmath>

using namespace mixedloop;
using namespace mixedloop::test::dyn;

TEST_CASE("6-UPS and 6-SPS Gough-Stewart platforms follow a platform motion driven by its closed-form leg lengths",
          "[joints][parallel][idle]")
{
  const StewartGeometry g;
  for (bool sps : {false, true}) {
    INFO((sps ? "6-SPS" : "6-UPS"));
    Robot r = stewartRobot(sps);
    r.build();
    const Model& m = r.model;
    REQUIRE(r.task.groups.size() == 1);
    const auto& spins = r.task.groups[0].idle_spins;
    // A UPS leg's universal joint stops its spin; an SPS leg spins about the line through its
    // balls, cylinder and piston together.
    REQUIRE(spins.size() == (sps ? 6u : 0u));
    for (std::size_t i = 0; i < spins.size(); ++i) {
      const std::string n = std::to_string(i + 1);
      CHECK(spins[i].links == std::vector<int>{m.findLink("cylinder" + n), m.findLink("piston" + n)});
      CHECK(spins[i].joint == m.findJoint("base" + n));
      CHECK(spins[i].other_joint == m.findJoint("top" + n));
    }
    CHECK(checkMobility(m, r.task, VectorX(VectorX::Zero(m.nv()))).kind == MobilityReport::Kind::Ok);
    Data data(m, r.task);
    VectorX q = VectorX::Zero(m.nv()), qd = q, qdd = q;
    const int platform = m.findLink("platform");
    double worst_q = 0, worst_v = 0, worst_a = 0;
    for (int step = 0; step <= 30; ++step) {
      INFO("step " << step);
      const double t = 0.2 * step;
      const PlatformMotion pm = platformMotion(g, t);
      const LegState legs = legLengths(g, pm);
      for (int i = 0; i < 6; ++i) {
        const int v = r.var("leg" + std::to_string(i + 1), true);
        q[v] = legs.l[static_cast<std::size_t>(i)] - g.homeLength(i);
        qd[v] = legs.ld[static_cast<std::size_t>(i)];
        qdd[v] = legs.ldd[static_cast<std::size_t>(i)];
      }
      REQUIRE(analyzeKinematics(m, r.task, data, q, qd, qdd));
      CHECK(!data.loops[0].change_point);
      const PointState c = pointState(m, data, platform, Vector3::Zero());
      const Matrix3 rot = data.oMi[static_cast<std::size_t>(platform)].linear();
      const double eq = std::max((c.position - pm.c).norm(), (rot - pm.rot).norm());
      const double ev = std::max((c.velocity - pm.cd).norm(), (angularVelocity(data, platform) - pm.w).norm());
      const double ea =
          std::max((c.acceleration - pm.cdd).norm(), (angularAcceleration(data, platform) - pm.wd).norm());
      CHECK(eq < 1e-10);
      CHECK(ev < 1e-10);
      CHECK(ea < 1e-10);
      // Each cylinder points along its leg.
      for (int i = 0; i < 6; ++i) {
        const int cyl = m.findLink("cylinder" + std::to_string(i + 1));
        const Vector3 d = pm.c + pm.rot * g.platformPoint(i) - g.base(i);
        CHECK((data.oMi[static_cast<std::size_t>(cyl)].linear() * g.legVector(i).normalized() - d.normalized()).norm() <
              1e-10);
      }
      worst_q = std::max(worst_q, eq);
      worst_v = std::max(worst_v, ev);
      worst_a = std::max(worst_a, ea);
    }
    WARN((sps ? "6-SPS" : "6-UPS") << " platform against the closed form: position " << worst_q << ", velocity "
                                   << worst_v << ", acceleration " << worst_a);
  }
}

namespace {

/// The delta's motor angles and rates at time t (a motion of the test's choosing).
struct MotorState {
  Vector3 theta, thetad, thetadd;
};

MotorState motors(const DeltaGeometry& g, double t)
{
  MotorState s;
  const Vector3 w(0.9, 1.3, 0.7), phase(0.0, 1.0, 2.0), amp(0.35, 0.3, 0.25);
  for (int i = 0; i < 3; ++i) {
    s.theta[i] = g.theta0 + amp[i] * std::sin(w[i] * t + phase[i]) - amp[i] * std::sin(phase[i]);
    s.thetad[i] = amp[i] * w[i] * std::cos(w[i] * t + phase[i]);
    s.thetadd[i] = -amp[i] * w[i] * w[i] * std::sin(w[i] * t + phase[i]);
  }
  return s;
}

/// The independent forward kinematics of the delta: the platform centre p with
/// |p + R_p r_i - E_i(theta_i)| = L2 (Newton from `p`), then p' and p'' from the derivatives of
/// those conditions: d_i . (p' - E_i') = 0 and d_i . (p'' - E_i'') + |p' - E_i'|^2 = 0.
struct PlatformState {
  Vector3 p, pd, pdd;
};

PlatformState deltaForward(const DeltaGeometry& g, const MotorState& s, Vector3 p)
{
  Matrix3 J;
  for (int it = 0; it < 50; ++it) {
    Vector3 f;
    for (int i = 0; i < 3; ++i) {
      const Vector3 d = p + g.platform_radius * DeltaGeometry::radial(i) - g.elbow(i, s.theta[i]);
      f[i] = d.squaredNorm() - g.rod * g.rod;
      J.row(i) = 2 * d.transpose();
    }
    const Vector3 dp = J.partialPivLu().solve(f);
    p -= dp;
    if (dp.norm() < 1e-15) break;
  }
  PlatformState out;
  out.p = p;
  Matrix3 D;
  Vector3 rv, ev[3], ed[3];
  for (int i = 0; i < 3; ++i) {
    const Vector3 du = -std::sin(s.theta[i]) * DeltaGeometry::radial(i) - std::cos(s.theta[i]) * Vector3::UnitZ();
    ev[i] = g.arm * du * s.thetad[i];
    ed[i] = g.arm * (du * s.thetadd[i] - g.armDirection(i, s.theta[i]) * s.thetad[i] * s.thetad[i]);
    const Vector3 d = p + g.platform_radius * DeltaGeometry::radial(i) - g.elbow(i, s.theta[i]);
    D.row(i) = d.transpose();
    rv[i] = d.dot(ev[i]);
  }
  const auto lu = D.partialPivLu();
  out.pd = lu.solve(rv);
  Vector3 ra;
  for (int i = 0; i < 3; ++i) ra[i] = D.row(i).dot(ed[i]) - (out.pd - ev[i]).squaredNorm();
  out.pdd = lu.solve(ra);
  return out;
}

}  // namespace

TEST_CASE("a delta robot driven by its motors against an independent forward kinematics and central differences",
          "[joints][parallel][idle]")
{
  const DeltaGeometry g;
  Robot r = deltaRobot();
  r.build();
  const Model& m = r.model;
  REQUIRE(r.task.groups.size() == 1);
  const auto& spins = r.task.groups[0].idle_spins;
  REQUIRE(spins.size() == 6);  // every rod of the three parallelograms
  for (const auto& spin : spins) {
    REQUIRE(spin.links.size() == 1);
    CHECK(m.links[static_cast<std::size_t>(spin.links[0])].name.rfind("rod", 0) == 0);
  }
  Data data(m, r.task);
  VectorX q = VectorX::Zero(m.nv()), qd = q, qdd = q;
  const int platform = m.findLink("platform");
  Vector3 guess = g.home();
  double worst_q = 0, worst_v = 0, worst_a = 0, worst_fd = 0;
  for (int step = 0; step <= 30; ++step) {
    INFO("step " << step);
    const double t = 0.25 * step;
    const MotorState s = motors(g, t);
    for (int i = 0; i < 3; ++i) {
      const int v = r.var("motor" + std::to_string(i + 1));
      q[v] = s.theta[i] - g.theta0;
      qd[v] = s.thetad[i];
      qdd[v] = s.thetadd[i];
    }
    REQUIRE(analyzeKinematics(m, r.task, data, q, qd, qdd));
    CHECK(!data.loops[0].change_point);
    const PlatformState ref = deltaForward(g, s, guess);
    guess = ref.p;
    const PointState c = pointState(m, data, platform, Vector3::Zero());
    // The parallelograms keep the platform from turning.
    CHECK((data.oMi[static_cast<std::size_t>(platform)].linear() - Matrix3::Identity()).norm() < 1e-10);
    CHECK(angularVelocity(data, platform).norm() < 1e-10);
    CHECK(angularAcceleration(data, platform).norm() < 1e-10);
    CHECK((c.position - ref.p).norm() < 1e-10);
    CHECK((c.velocity - ref.pd).norm() < 1e-10);
    CHECK((c.acceleration - ref.pdd).norm() < 1e-10);
    // Central differences of the independent positions along the motion.
    const double h = 1e-3;
    const Vector3 pm = deltaForward(g, motors(g, t - h), ref.p).p, pp = deltaForward(g, motors(g, t + h), ref.p).p;
    const Vector3 v_fd = (pp - pm) / (2 * h), a_fd = (pp - 2 * ref.p + pm) / (h * h);
    CHECK((c.velocity - v_fd).norm() < 1e-6);
    CHECK((c.acceleration - a_fd).norm() < 1e-5);
    worst_q = std::max(worst_q, (c.position - ref.p).norm());
    worst_v = std::max(worst_v, (c.velocity - ref.pd).norm());
    worst_a = std::max(worst_a, (c.acceleration - ref.pdd).norm());
    worst_fd = std::max({worst_fd, (c.velocity - v_fd).norm(), (c.acceleration - a_fd).norm()});
  }
  WARN("delta against the independent solver: position " << worst_q << ", velocity " << worst_v << ", acceleration "
                                                          << worst_a << "; against central differences " << worst_fd);
}

TEST_CASE("a leg with an S-S rod: the same tables with spherical joints as with three revolute joints each",
          "[joints][idle]")
{
  Robot s = ssLegRobot(false), t = ssLegRobot(true);
  s.build();
  t.build();
  const Model &ms = s.model, &mt = t.model;
  REQUIRE(s.task.groups.size() == 1);
  REQUIRE(s.task.groups[0].idle_spins.size() == 1);
  CHECK(s.task.groups[0].idle_spins[0].joint == ms.findJoint("ball_a"));
  CHECK(t.task.groups[0].idle_spins.empty());
  const Run rs = ssLegRun(s), rt = ssLegRun(t);
  Data ds(ms, s.task), dt(mt, t.task);
  VectorX qs = rs.q_start, qds = VectorX::Zero(ms.nv()), qdds = qds;
  VectorX qt = rt.q_start, qdt = VectorX::Zero(mt.nv()), qddt = qdt;
  double worst = 0, worst_spin = 0;
  const auto compare = [&](double a, double b, double scale) {
    const double e = std::abs(a - b) / std::max(1.0, scale);
    worst = std::max(worst, e);
    return e;
  };
  for (int step = 1; step <= rs.steps; ++step) {
    INFO("step " << step);
    REQUIRE(runKinematics(s, rs, step, ds, qs, qds, qdds));
    REQUIRE(runKinematics(t, rt, step, dt, qt, qdt, qddt));
    CHECK(!ds.loops[0].change_point);
    CHECK(!dt.loops[0].change_point);
    computeDynamics(ms, s.task, ds, s.loads);
    computeDynamics(mt, t.task, dt, t.loads);
    for (const char* joint : {"hip", "knee", "motor"}) {
      INFO(joint);
      const int vs = s.var(joint), vt = t.var(joint);
      CHECK(compare(qs[vs], qt[vt], 1) < 1e-10);
      CHECK(compare(qds[vs], qdt[vt], 1) < 1e-10);
      CHECK(compare(qdds[vs], qddt[vt], std::abs(qddt[vt])) < 1e-10);
      CHECK(compare(ds.effort[vs], dt.effort[vt], std::abs(dt.effort[vt])) < 1e-10);
    }
    for (const char* link : {"thigh", "shin", "crank", "rod"}) {
      INFO(link);
      const auto ls = static_cast<std::size_t>(ms.findLink(link)), lt = static_cast<std::size_t>(mt.findLink(link));
      CHECK(compare((ds.oMi[ls].matrix() - dt.oMi[lt].matrix()).norm(), 0, 1) < 1e-10);
      CHECK(compare((ds.v[ls] - dt.v[lt]).norm(), 0, dt.v[lt].norm()) < 1e-10);
      CHECK(compare((ds.a[ls] - dt.a[lt]).norm(), 0, dt.a[lt].norm()) < 1e-10);
    }
    // Reactions (moments about each joint's origin): at the shared joints, and each ball against
    // its three revolute joints' (the massless links pass the wrench on).
    const std::vector<std::pair<std::string, std::string>> same = {
        {"hip", "hip"}, {"knee", "knee"}, {"motor", "motor"}, {"ball_a", "ball_a_z"}, {"ball_b", "ball_b_x"}};
    for (const auto& [js, jt] : same) {
      INFO(js << " against " << jt);
      const Vector6& ws = ds.reaction[static_cast<std::size_t>(ms.findJoint(js))];
      const Vector6& wt = dt.reaction[static_cast<std::size_t>(mt.findJoint(jt))];
      CHECK(compare((ws - wt).norm(), 0, wt.norm()) < 1e-10);
    }
    // The held spin needs no torque: the three-revolute leg's driven spin carries none.
    const double spin = std::abs(dt.effort[t.var("ball_a_x")]);
    CHECK(spin < 1e-10);
    worst_spin = std::max(worst_spin, spin);
  }
  WARN("S-S leg, spherical against three revolute joints: largest difference " << worst
                                                                                << "; effort of the driven spin "
                                                                                << worst_spin);
}
