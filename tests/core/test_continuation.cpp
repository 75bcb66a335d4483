// Continuation of the loop closure from step to step (loop_closure.hpp, detail::continueGroup),
// validated against closed forms: four-bars driven toward their limit positions stop there
// (status DeadPoint between two steps) at the closed form's limit; a Grashof crank-rocker turned
// at large increments and a parallelogram driven through its change points stay on their
// analytic branch at every step; the dead-point measure does not depend on where the closing
// link's frame is drawn, nor on DH or URDF placement (data/ twins); a four-bar turned 1e6 steps
// closes every step to the tolerance (revolute unknowns are iterated wrapped).

#include "test_paths.hpp"
#include "support/common.hpp"
#include "support/compare.hpp"
#include "support/mechanisms.hpp"

#include <mixedloop/io.hpp>
#include <mixedloop/run_arrays.hpp>

#include <cmath>

using namespace mixedloop;
using namespace mixedloop::test;

namespace {

constexpr double kDeg = kPi / 180;

/// The four-bar's absolute angles (t2, t3, t4) with B = O4 + c e^{i t4} given: A is where the
/// circles (O2, a) and (B, b) meet, on side `branch` of the line O2 B.
std::vector<Motion1> fromRocker(const FourBarDims& m, double t4, int branch)
{
  const double bx = m.d + m.c * std::cos(t4), by = m.c * std::sin(t4);
  const double dist = std::hypot(bx, by);
  const double along = (m.a * m.a - m.b * m.b + dist * dist) / (2 * dist);
  const double h = std::sqrt(std::max(0.0, m.a * m.a - along * along));
  const double ux = bx / dist, uy = by / dist;
  const double ax = along * ux - branch * h * uy, ay = along * uy + branch * h * ux;
  return {{std::atan2(ay, ax), 0, 0}, {std::atan2(by - ay, bx - ax), 0, 0}, {t4, 0, 0}};
}

/// Largest error of the joint positions against the closed form's coordinates (angles modulo
/// 2 pi).
double positionError(const Model& m, const VectorX& q, const std::vector<VariableMap>& maps,
                     const std::vector<Motion1>& coords)
{
  double err = 0;
  for (const auto& vm : maps) err = std::max(err, std::abs(angleDiff(q[var(m, vm.joint)], mapped(vm, coords).q)));
  return err;
}

/// A four-bar driven at one joint from `start`, `increment` a step, until its closure fails.
struct LimitRun {
  int completed = 0;  ///< steps closed before the failure
  LoopClosureResult failure;
  double limit = 0;         ///< the driven value of the last closed point before the limit
  double worst_branch = 0;  ///< largest position error of the completed steps on their branch
};

/// `coords(driven value)`: the closed form on the starting branch.
template <typename Coords>
LimitRun driveToLimit(const Mechanism<double>& mech, const std::vector<VariableMap>& maps,
                      const std::string& joint, double start, double increment, Coords coords)
{
  const Model& m = mech.model;
  Data data(m, mech.task);
  const int dv = var(m, joint);
  VectorX q = estimateFrom<double>(m, mech.task, maps, coords(start), 0.05);
  VectorX qd = VectorX::Zero(m.nv()), qdd = qd;
  LimitRun run;
  for (int step = 1; step <= 400; ++step) {
    q[dv] = start + (step - 1) * increment;
    const LoopClosureResult r = analyzeKinematics(m, mech.task, data, q, qd, qdd);
    if (!r) {
      run.failure = r;
      run.limit = data.groups[static_cast<std::size_t>(r.group)].last_driven[0];
      return run;
    }
    run.completed = step;
    run.worst_branch = std::max(run.worst_branch, positionError(m, q, maps, coords(q[dv])));
  }
  return run;
}

/// Steps whose driven value lies strictly before the limit, from `start` by `increment`.
int stepsBefore(double start, double increment, double limit)
{
  int n = 0;
  while ((limit - (start + n * increment)) * (increment > 0 ? 1 : -1) > 0) ++n;
  return n;
}

}  // namespace

TEST_CASE("four-bars driven toward a limit position stop between the steps at the closed form's limit",
          "[continuation][limit]")
{
  // Crank-rocker (a = 1, b = 3.5, c = 3, d = 4) driven from its rocker O4 (variable -t4): the rocker
  // swings between |O2 B| = a + b and b - a, cos t4 = ((b +- a)^2 - c^2 - d^2) / (2 c d).
  const FourBarDims cr;
  const Mechanism<double> rocker_driven = fourBar<double>(cr, Placement::OriginAxis, {"O4"});
  const auto rocker_limit = [&](double l) { return std::acos((l * l - cr.c * cr.c - cr.d * cr.d) / (2 * cr.c * cr.d)); };
  const double t4_far = rocker_limit(cr.a + cr.b), t4_near = rocker_limit(cr.b - cr.a);  // 101.4, 141.4 deg
  // Double-rocker (a = 3, b = 1, c = 3.5, d = 4: the coupler is the shortest link) driven from its
  // input O2: it swings between |A O4| = b + c and c - b, cos t2 = (a^2 + d^2 - l^2) / (2 a d).
  const FourBarDims dr{3.0, 1.0, 3.5, 4.0};
  const Mechanism<double> input_driven = fourBar<double>(dr, Placement::Dh, {"O2"});
  const auto input_limit = [&](double l) { return std::acos((dr.a * dr.a + dr.d * dr.d - l * l) / (2 * dr.a * dr.d)); };
  const double t2_low = input_limit(dr.c - dr.b), t2_high = input_limit(dr.b + dr.c);  // 38.6, 78.6 deg

  for (double step_deg : {1.0, 2.0, 5.0})
    for (int direction : {+1, -1}) {
      const double inc = direction * step_deg * kDeg;
      {
        // O4's variable is -t4: start at t4 = 120 deg, upper branch of A.
        const double t4_limit = direction > 0 ? t4_far : t4_near;  // O4 up is t4 down
        const auto coords = [&](double o4) { return fromRocker(cr, -o4, +1); };
        const LimitRun r = driveToLimit(rocker_driven, fourBarVariables(Placement::OriginAxis), "O4",
                                        -120 * kDeg, inc, coords);
        INFO("crank-rocker from its rocker, " << step_deg * direction << " deg a step: "
             << r.completed << " steps, limit " << r.limit / kDeg << " deg, closed form " << -t4_limit / kDeg);
        CHECK(r.failure.status == SolveStatus::DeadPoint);
        CHECK(r.failure.between_steps);
        CHECK(r.completed == stepsBefore(-120 * kDeg, inc, -t4_limit));
        CHECK(std::abs(r.limit - -t4_limit) < 1e-6);
        CHECK(r.failure.fraction > 0);
        CHECK(r.failure.fraction < 1);
        CHECK(r.failure.sigma_min < 1e-3);
        CHECK(r.worst_branch < 1e-9);
      }
      {
        const double t2_limit = direction > 0 ? t2_high : t2_low;
        const auto coords = [&](double t2) {
          const FourBarSolution s = fourBarClosedForm(dr, {t2, 0, 0}, +1);
          return std::vector<Motion1>{{t2, 0, 0}, s.t3, s.t4};
        };
        const LimitRun r = driveToLimit(input_driven, fourBarVariables(Placement::Dh), "O2", 60 * kDeg, inc, coords);
        INFO("double-rocker from its input, " << step_deg * direction << " deg a step: " << r.completed
             << " steps, limit " << r.limit / kDeg << " deg, closed form " << t2_limit / kDeg);
        CHECK(r.failure.status == SolveStatus::DeadPoint);
        CHECK(r.failure.between_steps);
        CHECK(r.completed == stepsBefore(60 * kDeg, inc, t2_limit));
        CHECK(std::abs(r.limit - t2_limit) < 1e-6);
        CHECK(r.worst_branch < 1e-9);
      }
    }
}

TEST_CASE("a Grashof crank-rocker turned ten revolutions stays on its branch at every increment",
          "[continuation][branch]")
{
  // 7 degrees a step, and 110, 135 and 170 (where one Newton solve from the last pose lands on
  // either branch): every step against Freudenstein's closed form on the starting branch, positions,
  // rates and accelerations.
  const FourBarDims dims;
  const Mechanism<double> mech = fourBar<double>(dims, Placement::Dh);
  const Model& m = mech.model;
  const auto maps = fourBarVariables(Placement::Dh);
  for (int branch : {+1, -1})
    for (double step_deg : {7.0, 110.0, 135.0, 170.0}) {
      Data data(m, mech.task);
      const Motion1 crank0{0.3, 1.5, -2.5};
      const FourBarSolution cf0 = fourBarClosedForm(dims, crank0, branch);
      VectorX q = estimateFrom<double>(m, mech.task, maps, {crank0, cf0.t3, cf0.t4}, 0.05);
      VectorX qd = VectorX::Zero(m.nv()), qdd = qd;
      const int o2 = var(m, "O2");
      const int steps = static_cast<int>(std::ceil(3600.0 / step_deg)) + 1;
      double worst = 0;
      int failed = 0, substeps = 0;
      for (int step = 1; step <= steps; ++step) {
        const Motion1 crank{crank0.q + (step - 1) * step_deg * kDeg, crank0.qd, crank0.qdd};
        q[o2] = crank.q;
        qd[o2] = crank.qd;
        qdd[o2] = crank.qdd;
        const LoopClosureResult r = analyzeKinematics(m, mech.task, data, q, qd, qdd);
        if (!r) {
          failed = step;
          break;
        }
        substeps += r.substeps;
        const FourBarSolution cf = fourBarClosedForm(dims, crank, branch);
        worst = std::max(worst, closedFormError(m, q, qd, qdd, maps, {crank, cf.t3, cf.t4}));
      }
      INFO("branch " << branch << ", " << step_deg << " deg a step: largest error " << sci(worst) << ", "
                     << substeps << " substeps");
      CHECK(failed == 0);
      CHECK(worst < 1e-10);
      if (step_deg > 100) CHECK(substeps > 0);
    }
}

TEST_CASE("a parallelogram driven through its change point twenty times stays a parallelogram",
          "[continuation][change-point]")
{
  // a = c, b = d: folded flat at t2 = 0 and pi, where the parallelogram (t4 = t2, t3 = 0) meets the
  // antiparallelogram. Crank from 92.5 degrees (far from the antiparallelogram, which step 1's
  // estimates could reach near a flat pose), 7 a step: no step lands on the flat pose (where J_u
  // loses rank, and the step would stop as a dead point).
  const FourBarDims dims{1.0, 3.0, 1.0, 3.0};
  const Mechanism<double> mech = fourBar<double>(dims, Placement::Dh);
  const Model& m = mech.model;
  const auto maps = fourBarVariables(Placement::Dh);
  Data data(m, mech.task);
  const int o2 = var(m, "O2");
  const double w = 1.2, al = 0.4;
  VectorX q = estimateFrom<double>(m, mech.task, maps, {{92.5 * kDeg, w, al}, {0, 0, 0}, {92.5 * kDeg, w, al}}, 0.05);
  VectorX qd = VectorX::Zero(m.nv()), qdd = qd;
  double worst = 0;
  int crossings = 0, flagged = 0, misflagged = 0, failed = 0;
  std::string worst_at;
  const int steps = 1 + static_cast<int>(std::ceil((20 * 180.0 - 92.5) / 7.0));
  for (int step = 1; step <= steps; ++step) {
    const double t2 = (92.5 + 7.0 * (step - 1)) * kDeg;
    q[o2] = t2;
    qd[o2] = w;
    qdd[o2] = al;
    const LoopClosureResult r = analyzeKinematics(m, mech.task, data, q, qd, qdd);
    if (!r) {
      failed = step;
      break;
    }
    // The parallelogram: the coupler keeps its angle (t3 = 0), the rocker turns with the crank.
    // 1e-10 (as every closed-form check) where sigma_min / sigma_max >= 0.1; near the flat pose the
    // solves lose accuracy as 1 / sigma (the closure's residual, 1e-12, maps to the unknowns
    // through J_u^+), and the bound with them.
    std::string what;
    const double sigma = data.loops[0].sigma_min;
    const double err = closedFormError(m, q, qd, qdd, maps, {{t2, w, al}, {0, 0, 0}, {t2, w, al}}, &what) /
                       (1e-10 * std::max(1.0, 0.1 / sigma));
    if (err > worst) {
      worst = err;
      worst_at = "step " + std::to_string(step) + " (crank " + std::to_string(t2 / kDeg) + " deg, sigma " +
                 sci(sigma) + "): " + what;
    }
    const bool crossed = step > 1 && std::floor(t2 / kPi) != std::floor((t2 - 7 * kDeg) / kPi);
    crossings += crossed;
    flagged += data.loops[0].change_point;
    misflagged += data.loops[0].change_point != crossed;
  }
  INFO("largest error / bound " << worst << " at " << worst_at << "; " << crossings << " crossings, " << flagged
                         << " flagged");
  CHECK(failed == 0);
  CHECK(crossings == 20);
  CHECK(worst < 1);
  CHECK(flagged == 20);
  CHECK(misflagged == 0);
}

TEST_CASE("sigma_min / sigma_max does not depend on where the closing link's frame is drawn",
          "[continuation][intrinsic]")
{
  // The origin/axis four-bar closes at B into the rocker; the same mechanism with the rocker's
  // frame moved 100 loop sizes away and turned (every placement into the rocker changed to match)
  // has the same sigma at every pose, to 1e-9 relative.
  const FourBarDims dims;
  const Mechanism<double> base = fourBar<double>(dims, Placement::OriginAxis);
  ModelBuilder b;
  for (const char* l : {"crank", "coupler", "rocker"}) b.addLink(l);
  Transform moved = translationXyz(100 * dims.d, -70 * dims.d, 30 * dims.d);
  moved.linear() = spatial::rpy(0.3, -1.1, 2.0);
  const Vector3 about(0, -1, 0);
  addOriginAxis(b, "O2", JointType::Revolute, "ground", "crank", Transform::Identity(), about);
  addOriginAxis(b, "A", JointType::Revolute, "crank", "coupler", translationXyz(dims.a, 0, 0), about);
  // child_origin is the joint frame in the child's frame: in the moved frame, moved^-1 * it.
  addOriginAxis(b, "O4", JointType::Revolute, "ground", "rocker", translationXyz(dims.d, 0, 0), -about,
                moved.inverse());
  addOriginAxis(b, "B", JointType::Revolute, "coupler", "rocker", translationXyz(dims.b, 0, 0), about,
                moved.inverse() * translationXyz(dims.c, 0, 0));
  const Model far = b.build();
  const Actuation far_task = makeActuation(far, {"O2"});
  const auto maps = fourBarVariables(Placement::OriginAxis);
  double worst = 0;
  for (int branch : {+1, -1})
    for (double t2 : {0.3, 1.2, 2.5, 3.6, 5.0}) {
      const Motion1 crank{t2, 0, 0};
      const FourBarSolution cf = fourBarClosedForm(dims, crank, branch);
      double sigma[2] = {0, 0};
      int k = 0;
      for (const auto* mt : {&base.model, &far}) {
        const Actuation& task = mt == &far ? far_task : base.task;
        Data data(*mt, task);
        VectorX q = estimateFrom<double>(*mt, task, maps, {crank, cf.t3, cf.t4}, 0.05);
        REQUIRE(solveLoopClosure(*mt, task, data, q));
        sigma[k++] = data.loops[0].sigma_min;
      }
      INFO("branch " << branch << ", crank " << t2 << ": sigma " << sigma[0] << " and " << sigma[1]);
      worst = std::max(worst, std::abs(sigma[1] - sigma[0]) / sigma[0]);
      CHECK(std::abs(sigma[1] - sigma[0]) <= 1e-9 * sigma[0]);
    }
  INFO("largest relative difference " << sci(worst));
  CHECK(worst <= 1e-9);
}

TEST_CASE("the DH and URDF twins in data/ have the same sigma_min / sigma_max at every step",
          "[continuation][intrinsic]")
{
  const std::vector<std::pair<std::string, std::string>> twins = {
      {"data/kulkarni1985/config.json", "data/urdf/kulkarni1985.json"},
      {"data/urdf/kulkarni1985.json", "data/urdf/kulkarni1985_twin.json"},
      {"data/urdf/fourbar.json", "data/urdf/fourbar_twin.json"},
      {"data/urdf/spatial_loop.json", "data/urdf/spatial_loop_twin.json"}};
  for (const auto& t : twins) {
    const RunArrays a = runInMemory(loadRunConfig(std::string(MIXEDLOOP_SOURCE_DIR) + "/" + t.first), {Table::Solver});
    const RunArrays b = runInMemory(loadRunConfig(std::string(MIXEDLOOP_SOURCE_DIR) + "/" + t.second), {Table::Solver});
    REQUIRE(a.outcome.ok());
    REQUIRE(b.outcome.ok());
    const TableArray& sa = a.tables[static_cast<std::size_t>(Table::Solver)];
    const TableArray& sb = b.tables[static_cast<std::size_t>(Table::Solver)];
    REQUIRE(sa.values.size() == sb.values.size());
    const int cols = sa.layout.size();
    for (std::size_t i = kSolverSigmaMin; i < sa.values.size(); i += static_cast<std::size_t>(cols)) {
      INFO(t.first << " and " << t.second << ", entry " << i << ": " << sa.values[i] << " and " << sb.values[i]);
      CHECK(std::abs(sa.values[i] - sb.values[i]) <= 1e-9 * sa.values[i]);
    }
  }
}

TEST_CASE("a four-bar turned for a million steps closes every step to the tolerance", "[continuation][angles]")
{
  // data/examples/four_bar.json turns its crank 5 degrees a step: after 1e6 steps the angles are
  // near 8.7e4 rad, where eps |q| is 2e-11, above the tolerance. The unknowns are iterated as
  // angles with their whole turns taken off (and put back after), so every step closes to the tolerance.
  RunConfig c = loadRunConfig(std::string(MIXEDLOOP_SOURCE_DIR) + "/data/examples/four_bar.json");
  const Model& m = c.model;
  Data data(m, c.actuation);
  VectorX q = c.q_start, qd = VectorX::Zero(m.nv()), qdd = qd;
  const int steps = 1000000;
  int failed = 0;
  double worst = 0;
  for (int step = 1; step <= steps; ++step) {
    setDrivenState(c.motion, step, q, qd, qdd);
    const LoopClosureResult r = analyzeKinematics(m, c.actuation, data, q, qd, qdd, c.solver);
    if (!r) {
      failed = step;
      break;
    }
    worst = std::max(worst, data.loops[0].residual / data.groups[0].scale);
  }
  INFO("failed at step " << failed << "; largest residual / L " << sci(worst) << ", crank at "
                         << q[c.actuation.driven_variables[0]] << " rad");
  CHECK(failed == 0);
  CHECK(worst <= c.solver.tolerance);
}

TEST_CASE("a step too large to follow fails after the tries of a substep, never jumping", "[continuation][too-far]")
{
  // 1e5 rad of crank in one step would take some 1e6 pieces: the step stops after
  // detail::kMaxPieceTries tries, as a failure between the steps, with the Data at the last closed
  // point (a second step back near it closes again, warm from there).
  const FourBarDims dims;
  const Mechanism<double> mech = fourBar<double>(dims, Placement::Dh);
  const Model& m = mech.model;
  const auto maps = fourBarVariables(Placement::Dh);
  Data data(m, mech.task);
  const int o2 = var(m, "O2");
  const Motion1 crank{0.3, 0, 0};
  const FourBarSolution cf = fourBarClosedForm(dims, crank, +1);
  VectorX q = estimateFrom<double>(m, mech.task, maps, {crank, cf.t3, cf.t4}, 0.05);
  VectorX qd = VectorX::Zero(m.nv()), qdd = qd;
  REQUIRE(analyzeKinematics(m, mech.task, data, q, qd, qdd));
  q[o2] = 0.3 + 1e5;
  const LoopClosureResult r = analyzeKinematics(m, mech.task, data, q, qd, qdd);
  CHECK(r.status == SolveStatus::NoConvergence);
  CHECK(r.between_steps);
  CHECK(r.too_far);
  CHECK(r.fraction < 1e-3);
  CHECK(q[o2] == 0.3 + 1e5);  // the driven entries as given
  // The Data was left cold: new estimates (the closed form) close again.
  q = estimateFrom<double>(m, mech.task, maps, {crank, cf.t3, cf.t4}, 0.05);
  REQUIRE(analyzeKinematics(m, mech.task, data, q, qd, qdd));
  CHECK(positionError(m, q, maps, {crank, cf.t3, cf.t4}) < 1e-9);
}
