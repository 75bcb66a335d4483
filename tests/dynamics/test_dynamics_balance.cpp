// Self-consistency of the inverse dynamics on every step of every example (four-bar cut two ways,
// and with out-of-plane loads, slider-crank, the thesis robot with inertial data on all links, a
// spatial 7R loop with axes in general directions, a spatial RCCC loop with cylindrical joints):
// power balance and the wrench balance of every link hold to 1e-9 relative, both as the library
// reports them and recomputed here independently:
// - wrench balance: for every link, Newton-Euler about its centre of mass with the reported
//   reactions (moved from the joint origins), weight and loads (dynamics_reference.hpp);
// - power: sum(effort * qd) + the power of the loads against the rate of change of kinetic plus
//   potential energy, taken by a five-point central difference of the energy along the motion
//   (the loops closed again at t +- h, t +- 2h).
// The RSUR four-bar (spherical and universal joints, cut two ways), the RSSR (two balls on a thin
// coupler rod, an idle spin), 6-UPS and 6-SPS Gough-Stewart platforms, a delta robot and a leg
// driven through an S-S rod (balls, or three revolute joints each) are among them.
// Passive joints' efforts are zero to rounding (a passive spherical joint's whole moment about its
// origin); staticIndeterminacy names fz, mx, my for planar
// loops in z = const and nothing for the statically determinate spatial loop.

#include "catch.hpp"
#include "support/dynamics_reference.hpp"
#include "support/parallel_models.hpp"

#include <algorithm>
#include <set>

using namespace mixedloop;
using namespace mixedloop::test::dyn;

namespace {

struct Example {
  std::string name;
  Robot robot;
  Run run;
  bool determinate = false;  // a spatial loop whose passive joints fix the whole cut wrench
};

std::vector<Example> examples()
{
  std::vector<Example> out;
  const FourBar fb;
  for (bool cut_at_ground : {true, false}) {
    Example e{cut_at_ground ? "four-bar cut at D" : "four-bar cut at C", fourBarRobot(fb, cut_at_ground), {}};
    e.robot.build();
    e.run = fourBarRun(e.robot, fb, cut_at_ground, 18);
    out.push_back(std::move(e));
  }
  {
    // Out-of-plane loads on a planar loop: statically indeterminate components (DESIGN.md 3).
    Example e{"four-bar with out-of-plane loads", fourBarRobot(fb, false), {}};
    e.robot.load("coupler", Vector3(-1.0, 0.4, 0.3), Vector3(2.0, -1.0, 12.0), Vector3(3.0, -4.0, 1.0));
    e.robot.load("rocker", Vector3(-0.5, 0.1, -0.2), Vector3(0.0, 0.0, -7.0), Vector3(-1.5, 0.5, 0.0), true);
    e.robot.build();
    e.run = fourBarRun(e.robot, fb, false, 18);
    out.push_back(std::move(e));
  }
  {
    const SliderCrank sc;
    Example e{"slider-crank", sliderCrankRobot(sc), {}};
    e.robot.build();
    e.run = sliderCrankRun(e.robot, sc, 15);
    out.push_back(std::move(e));
  }
  {
    Example e{"thesis robot", thesisRobot(), {}};
    e.robot.build();
    e.run = thesisRun(e.robot);
    out.push_back(std::move(e));
  }
  {
    Example e{"thesis robot with a load and joint accelerations", thesisRobot(), {}};
    e.robot.load("8", Vector3(0, 0, 0), Vector3(40, -25, 0), Vector3(0, 0, 30));
    e.robot.build();
    e.run = thesisRun(e.robot);
    for (auto& d : e.run.driven) d.acceleration = 2.5;
    out.push_back(std::move(e));
  }
  {
    Example e{"spatial 7R loop", spatial7R(), {}};
    e.robot.build();
    e.run = spatial7RRun(e.robot);
    e.determinate = true;
    out.push_back(std::move(e));
  }
  {
    Example e{"spatial RCCC loop (cylindrical joints)", spatialRccc(), {}};
    e.robot.build();
    e.run = spatialRcccRun(e.robot);
    e.determinate = true;
    out.push_back(std::move(e));
  }
  for (bool cut_at_universal : {false, true}) {
    Example e{cut_at_universal ? "RSUR four-bar cut at its universal joint" : "RSUR four-bar (spherical, universal joints)",
              rsurRobot(cut_at_universal), {}};
    e.robot.build();
    e.run = rsurRun(e.robot);
    e.determinate = true;
    out.push_back(std::move(e));
  }
  for (bool cut_at_spherical : {false, true}) {
    // The coupler between two balls spins idly (held by the solver): a thin rod, so that no joint
    // need carry a moment about its axis.
    Example e{cut_at_spherical ? "RSSR four-bar cut at a spherical joint" : "RSSR four-bar (an idle spin)",
              rsurRobot(cut_at_spherical, true), {}};
    e.robot.build();
    e.run = rsurRun(e.robot);
    e.determinate = true;
    out.push_back(std::move(e));
  }
  for (bool sps : {false, true}) {
    Example e{sps ? "6-SPS Gough-Stewart platform (six idle spins)" : "6-UPS Gough-Stewart platform",
              stewartRobot(sps), {}};
    e.robot.build();
    e.run = stewartRun(e.robot);
    e.determinate = true;
    out.push_back(std::move(e));
  }
  {
    Example e{"delta robot (six idle rod spins)", deltaRobot(), {}};
    e.robot.build();
    e.run = deltaRun(e.robot);
    e.determinate = true;
    out.push_back(std::move(e));
  }
  for (bool three_revolute : {false, true}) {
    Example e{three_revolute ? "leg with an S-S rod of revolute joints" : "leg with an S-S rod (an idle spin)",
              ssLegRobot(three_revolute), {}};
    e.robot.build();
    e.run = ssLegRun(e.robot);
    e.determinate = true;
    out.push_back(std::move(e));
  }
  return out;
}

/// Energy at time t0 + tau along the motion of the step: the driven variables move with their
/// (constant) acceleration, the loops are closed again from the step's solution.
Energy energyAt(const Example& ex, const VectorX& q0, const VectorX& qd0, const VectorX& qdd0, double tau)
{
  const Model& m = ex.robot.model;
  const Actuation& task = ex.robot.task;
  Data data(m, task);
  VectorX q = q0, qd = qd0, qdd = qdd0;
  for (int v : task.driven_variables) {
    q[v] = q0[v] + qd0[v] * tau + 0.5 * qdd0[v] * tau * tau;
    qd[v] = qd0[v] + qdd0[v] * tau;
  }
  REQUIRE(analyzeKinematics(m, task, data, q, qd, qdd));
  return energy(ex.robot, data);
}

}  // namespace

TEST_CASE("Power balance and per-link wrench balance on every step of every example")
{
  for (const Example& ex : examples()) {
    const Model& m = ex.robot.model;
    const Actuation& task = ex.robot.task;
    Data data(m, task);
    VectorX q = ex.run.q_start, qd = VectorX::Zero(m.nv()), qdd = qd;
    double worst_report = 0, worst_links = 0, worst_power = 0, worst_passive = 0;
    for (int step = 1; step <= ex.run.steps; ++step) {
      INFO(ex.name << ", step " << step);
      REQUIRE(runKinematics(ex.robot, ex.run, step, data, q, qd, qdd));
      computeDynamics(m, task, data, ex.robot.loads);
      const DynamicsReport rep = checkDynamics(m, task, data, qd, ex.robot.loads);
      // The library's own report.
      CHECK(rep.wrench_imbalance < 1e-9);
      CHECK(rep.power_residual < 1e-9);
      worst_report = std::max({worst_report, rep.wrench_imbalance, rep.power_residual});

      // Wrench balance of every link, about its centre of mass.
      double scale = 0, worst = 0;
      std::vector<Vector6> residuals;
      for (int l = 1; l < m.nlinks(); ++l) {
        double s = 0;
        residuals.push_back(linkResidual(ex.robot, data, l, &s));
        scale = std::max(scale, s);
      }
      for (const Vector6& r : residuals) worst = std::max(worst, r.norm());
      CHECK(worst / scale < 1e-9);
      worst_links = std::max(worst_links, worst / scale);

      // Passive joints carry no effort along their axes; a passive spherical joint no moment
      // about its origin at all.
      double big = 0;
      for (const Vector6& w : data.reaction) big = std::max(big, w.norm());
      for (int v : task.unknown_variables) {
        CHECK(std::abs(data.effort[v]) < 1e-12 * big);
        worst_passive = std::max(worst_passive, std::abs(data.effort[v]) / big);
      }
      for (int j = 0; j < m.njoints(); ++j)
        if (m.joints[static_cast<std::size_t>(j)].type == JointType::Spherical) {
          const Vector3 moment = data.reaction[static_cast<std::size_t>(j)].tail<3>();
          CHECK(moment.norm() < 1e-12 * big);
          worst_passive = std::max(worst_passive, moment.norm() / big);
        }

      // Power against a five-point central difference of the energy along the motion.
      double p_in = 0, p_scale = 0;
      for (int v = 0; v < m.nv(); ++v) {
        p_in += data.effort[v] * qd[v];
        p_scale += std::abs(data.effort[v] * qd[v]);
      }
      const double p_loads = loadPower(ex.robot.loads, data);
      p_in += p_loads;
      p_scale += std::abs(p_loads);
      const double rate = std::max(1.0, qd.cwiseAbs().maxCoeff());
      // Truncation error of the five-point difference ~ (rate h)^4 / 30, rounding ~ eps / (rate h):
      // both near 1e-12 here (measured: h = 1e-3 / rate leaves 4e-10 on the 7R loop, 3e-4 / rate 1e-11).
      const double h = 3e-4 / rate;
      const Energy e_m2 = energyAt(ex, q, qd, qdd, -2 * h), e_m1 = energyAt(ex, q, qd, qdd, -h);
      const Energy e_p1 = energyAt(ex, q, qd, qdd, h), e_p2 = energyAt(ex, q, qd, qdd, 2 * h);
      auto d5 = [&](double a2, double a1, double b1, double b2) { return (a2 - 8 * a1 + 8 * b1 - b2) / (12 * h); };
      const double dk = d5(e_m2.kinetic, e_m1.kinetic, e_p1.kinetic, e_p2.kinetic);
      const double dp = d5(e_m2.potential, e_m1.potential, e_p1.potential, e_p2.potential);
      p_scale += std::abs(dk) + std::abs(dp);
      const double power = std::abs(p_in - (dk + dp)) / p_scale;
      INFO("sum(effort qd) + loads " << p_in << ", dE/dt " << dk + dp);
      CHECK(power < 1e-9);
      worst_power = std::max(worst_power, power);
    }
    WARN(ex.name << ": report " << worst_report << ", independent link balance " << worst_links
                 << ", finite-difference power " << worst_power << ", passive efforts " << worst_passive);
  }
}

TEST_CASE("staticIndeterminacy: fz, mx, my for planar loops in z = const, nothing for a determinate spatial loop")
{
  for (Example& ex : examples()) {
    const Model& m = ex.robot.model;
    Data data(m, ex.robot.task);
    VectorX q = ex.run.q_start, qd = VectorX::Zero(m.nv()), qdd = qd;
    REQUIRE(runKinematics(ex.robot, ex.run, 1, data, q, qd, qdd));
    const auto ind = staticIndeterminacy(m, ex.robot.task, data);
    INFO(ex.name);
    REQUIRE(ind.size() == m.loops.size());
    for (const auto& ic : ind) {
      const std::set<std::string> got(ic.components.begin(), ic.components.end());
      if (ex.determinate) {
        CHECK(got.empty());
        CHECK(ic.dimension == 0);
      } else {
        CHECK(got == std::set<std::string>{"fz", "mx", "my"});
        CHECK(ic.dimension == 3);
      }
    }
  }
}

// How the indeterminate components are shared among the loop's joints (whichever is the cut):
// test_dynamics_indeterminate.
