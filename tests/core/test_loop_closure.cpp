// Loop closure, loop velocity and loop acceleration (loop_closure.hpp) against closed forms and
// independent solutions: the planar four-bar (Freudenstein), the offset slider-crank driven from
// either side, a spatial RCCC loop, a Watt II six-bar; mobility, dead points, loops that cannot
// close, and the half-turn residual.

#include "test_paths.hpp"
#include "support/common.hpp"
#include "support/compare.hpp"
#include "support/fd_cases.hpp"
#include "support/finite_difference.hpp"
#include "support/mechanisms.hpp"

#include <mixedloop/io.hpp>

#include <functional>

using namespace mixedloop;
using namespace mixedloop::test;

namespace {

/// One instant against the closed form: the largest error and the tolerance that applies there.
struct ClosedFormRun {
  SolveStatus status = SolveStatus::Ok;
  double error = 0, tolerance = 0;
  std::string worst;
  /// err / tol, with a description, for MaxError.
  std::string describe() const { return worst + " (error " + sci(error) + ", tolerance " + sci(tolerance) + ")"; }
};

/// Runs one instant: driven (q, qd, qdd) set from the map, unknowns estimated `offset` away from
/// the closed form, then the whole kinematic analysis.
template <typename T>
ClosedFormRun runClosedForm(const ModelTpl<T>& m, const ActuationTpl<T>& task,
                            const std::vector<VariableMap>& maps, const std::vector<Motion1>& coords,
                            double offset = 0.15)
{
  DataTpl<T> data(m, task);
  VectorXTpl<T> q = estimateFrom<T>(m, task, maps, coords, offset);
  VectorXTpl<T> qd = VectorXTpl<T>::Zero(m.nv()), qdd = qd;
  for (const auto& vm : maps) {
    const int i = var(m, vm.joint, vm.s);
    if (!task.isDriven(i)) continue;
    const Motion1 e = mapped(vm, coords);
    qd[i] = T(e.qd);
    qdd[i] = T(e.qdd);
  }
  ClosedFormRun r;
  r.status = analyzeKinematics(m, task, data, q, qd, qdd).status;
  r.error = closedFormError(m, q, qd, qdd, maps, coords, &r.worst);
  r.tolerance = closedFormTolerance<T>(smallestSingularValue(data));
  return r;
}

/// A mechanism built in double, cast to T (model, task and points).
template <typename T> Mechanism<T> castMechanism(const Mechanism<double>& m)
{
  Mechanism<T> out{m.model.template cast<T>(), m.task.template cast<T>(), {}};
  for (const auto& p : m.points) out.points.push_back(p.template cast<T>());
  return out;
}

}  // namespace

TEMPLATE_TEST_CASE("four-bar: positions, velocities, accelerations match Freudenstein's closed form",
                   "[loop_closure][four-bar]", double, float)
{
  using T = TestType;
  const FourBarDims dims;  // Grashof crank-rocker: the crank turns fully
  MaxError worst_all;  // of error / tolerance
  for (Placement p : {Placement::Dh, Placement::OriginAxis, Placement::OriginAxisFromGround}) {
    // Two routes to a model in T: built in T, and built in double then cast.
    const Mechanism<T> built = fourBar<T>(dims, p);
    const Mechanism<T> cast = castMechanism<T>(fourBar<double>(dims, p));
    for (const Mechanism<T>* m : {&built, &cast})
      for (int branch : {+1, -1})
        for (double t2 : {0.3, 1.2, 2.5, 3.6, 5.0}) {
          const Motion1 crank{t2, 1.5, -2.5};
          const FourBarSolution cf = fourBarClosedForm(dims, crank, branch);
          REQUIRE(cf.assembles);
          const ClosedFormRun r = runClosedForm(m->model, m->task, fourBarVariables(p), {crank, cf.t3, cf.t4});
          INFO(scalarName<T>() << ", " << toString(p) << (m == &cast ? ", cast" : ", built")
                               << ", branch " << branch << ", crank " << t2 << ": " << r.describe());
          REQUIRE(r.status == SolveStatus::Ok);
          CHECK(r.error < r.tolerance);
          worst_all.add(r.error / r.tolerance, r.describe());
        }
  }
  MIXEDLOOP_CHECK_MAX_RATIO(worst_all);
}

TEMPLATE_TEST_CASE("slider-crank driven by the crank matches its closed form",
                   "[loop_closure][slider-crank]", double, float)
{
  using T = TestType;
  const SliderCrankDims dims;
  MaxError worst_all;  // of error / tolerance
  for (Placement p : {Placement::Dh, Placement::OriginAxis}) {
    const Mechanism<T> built = sliderCrank<T>(dims, p, "O");
    const Mechanism<T> cast = castMechanism<T>(sliderCrank<double>(dims, p, "O"));
    for (const Mechanism<T>* m : {&built, &cast})
      for (double th : {0.2, 1.4, 2.9, 4.0, 5.5}) {
        const Motion1 crank{th, 2.0, 1.5};
        const SliderCrankSolution cf = sliderCrankFromCrank(dims, crank);
        REQUIRE(cf.assembles);
        const ClosedFormRun r = runClosedForm(m->model, m->task, sliderCrankVariables(p), {cf.th, cf.ph, cf.x});
        INFO(scalarName<T>() << ", " << toString(p) << (m == &cast ? ", cast" : ", built")
                             << ", crank " << th << ": " << r.describe());
        REQUIRE(r.status == SolveStatus::Ok);
        CHECK(r.error < r.tolerance);
        worst_all.add(r.error / r.tolerance, r.describe());
      }
  }
  MIXEDLOOP_CHECK_MAX_RATIO(worst_all);
}

TEMPLATE_TEST_CASE("slider-crank driven by the slider (crank unknown) matches its closed form",
                   "[loop_closure][slider-crank]", double, float)
{
  using T = TestType;
  const SliderCrankDims dims;
  MaxError worst_all;  // of error / tolerance
  for (Placement p : {Placement::Dh, Placement::OriginAxis}) {
    const Mechanism<T> built = sliderCrank<T>(dims, p, "slide");
    const Mechanism<T> cast = castMechanism<T>(sliderCrank<double>(dims, p, "slide"));
    for (const Mechanism<T>* m : {&built, &cast})
      for (int branch : {+1, -1})
        // Slider positions between the dead points (the crank and rod in line at x = 1.936 and
        // x = 3.969 for r = 1, l = 3, e = 0.5), both branches of the crank.
        for (double x : {2.2, 2.6, 3.0, 3.4, 3.8}) {
          const Motion1 slider{x, -0.8, 1.2};
          const SliderCrankSolution cf = sliderCrankFromSlider(dims, slider, branch);
          REQUIRE(cf.assembles);
          const ClosedFormRun r = runClosedForm(m->model, m->task, sliderCrankVariables(p), {cf.th, cf.ph, cf.x}, 0.1);
          INFO(scalarName<T>() << ", " << toString(p) << (m == &cast ? ", cast" : ", built")
                               << ", branch " << branch << ", slider " << x << ": " << r.describe());
          REQUIRE(r.status == SolveStatus::Ok);
          CHECK(r.error < r.tolerance);
          worst_all.add(r.error / r.tolerance, r.describe());
        }
  }
  MIXEDLOOP_CHECK_MAX_RATIO(worst_all);
}

TEST_CASE("the closed forms' rates and accelerations are the derivatives of their positions",
          "[loop_closure][closed-form]")
{
  // A check of the test's own derivation, independent of the library: differentiate the
  // closed-form positions (and rates) along t -> q + qd t + qdd t^2 / 2 of the input by central
  // differences. Error model (support/finite_difference.hpp): M3 h^2 / 6 + delta / h, delta ~
  // 1e-15 (closed forms are evaluated to rounding). The largest third derivative here is about
  // 430 (the slider-driven crank at x = 3.8, near its dead point at 3.969), so M3 = 1000. And
  // where the difference is well above roundoff it must shrink as h^2 (ratio 4 when h halves):
  // a wrong derivative would leave a constant error instead.
  const double h = 1e-4, tol = centralDifferenceBound(h, 1000, 1e-15);
  MaxError worst;
  int ratios = 0;
  // d(h) is the central-difference error at step h of one quantity.
  const auto check = [&](const std::function<double(double)>& d, const std::string& what) {
    const double e1 = d(h), e2 = d(h / 2);
    worst.add(std::abs(e1), what);
    if (std::abs(e1) > 1e-9) {
      ++ratios;
      INFO(what << ": error " << sci(e1) << " at h, " << sci(e2) << " at h / 2");
      CHECK(e1 / e2 == Approx(4).epsilon(0.1));
    }
  };
  const FourBarDims fb;
  for (int branch : {+1, -1})
    for (double t2 : {0.3, 1.2, 2.5, 3.6, 5.0}) {
      const Motion1 in{t2, 1.5, -2.5};
      const auto at = [&](double t) {
        return fourBarClosedForm(fb, {t2 + in.qd * t + in.qdd * t * t / 2, in.qd + in.qdd * t, in.qdd},
                                 branch);
      };
      const auto s0 = at(0);
      const std::string w = " (four-bar, branch " + std::to_string(branch) + ", crank " + std::to_string(t2) + ")";
      check([&](double k) { return angleDiff(at(k).t3.q, at(-k).t3.q) / (2 * k) - s0.t3.qd; }, "w3" + w);
      check([&](double k) { return angleDiff(at(k).t4.q, at(-k).t4.q) / (2 * k) - s0.t4.qd; }, "w4" + w);
      check([&](double k) { return (at(k).t3.qd - at(-k).t3.qd) / (2 * k) - s0.t3.qdd; }, "al3" + w);
      check([&](double k) { return (at(k).t4.qd - at(-k).t4.qd) / (2 * k) - s0.t4.qdd; }, "al4" + w);
    }
  const SliderCrankDims sc;
  for (double th : {0.2, 1.4, 2.9, 4.0, 5.5}) {
    const Motion1 in{th, 2.0, 1.5};
    const auto at = [&](double t) {
      return sliderCrankFromCrank(sc, {th + in.qd * t + in.qdd * t * t / 2, in.qd + in.qdd * t, in.qdd});
    };
    const auto s0 = at(0);
    const std::string w = " (slider-crank, crank " + std::to_string(th) + ")";
    check([&](double k) { return (at(k).ph.q - at(-k).ph.q) / (2 * k) - s0.ph.qd; }, "ph'" + w);
    check([&](double k) { return (at(k).x.q - at(-k).x.q) / (2 * k) - s0.x.qd; }, "x'" + w);
    check([&](double k) { return (at(k).ph.qd - at(-k).ph.qd) / (2 * k) - s0.ph.qdd; }, "ph''" + w);
    check([&](double k) { return (at(k).x.qd - at(-k).x.qd) / (2 * k) - s0.x.qdd; }, "x''" + w);
  }
  for (int branch : {+1, -1})
    for (double x : {2.2, 2.6, 3.0, 3.4, 3.8}) {
      const Motion1 in{x, -0.8, 1.2};
      const auto at = [&](double t) {
        return sliderCrankFromSlider(sc, {x + in.qd * t + in.qdd * t * t / 2, in.qd + in.qdd * t, in.qdd},
                                     branch);
      };
      const auto s0 = at(0);
      const std::string w = " (slider-driven, branch " + std::to_string(branch) + ", x " + std::to_string(x) + ")";
      check([&](double k) { return angleDiff(at(k).th.q, at(-k).th.q) / (2 * k) - s0.th.qd; }, "th'" + w);
      check([&](double k) { return angleDiff(at(k).ph.q, at(-k).ph.q) / (2 * k) - s0.ph.qd; }, "ph'" + w);
      check([&](double k) { return (at(k).th.qd - at(-k).th.qd) / (2 * k) - s0.th.qdd; }, "th''" + w);
      check([&](double k) { return (at(k).ph.qd - at(-k).ph.qd) / (2 * k) - s0.ph.qdd; }, "ph''" + w);
    }
  CHECK(ratios > 20);  // the h^2 law was actually seen
  MIXEDLOOP_CHECK_MAX(worst, tol);
}

TEST_CASE("spatial RCCC loop closes; the loop product recomputed from the placements is the identity",
          "[loop_closure][spatial]")
{
  const SpatialLoop spec = rcccSpec();
  const Mechanism<double> mech = spatialLoop<double>(spec);
  const Model& m = mech.model;
  const Actuation& task = mech.task;
  REQUIRE(m.loops.size() == 1);
  REQUIRE(task.unknown_variables.size() == 6);  // theta and s of C2, C3, C4
  Data data(m, task);
  VectorX q = spatialReference(m, spec);

  // Mobility 6 * 3 - 5 - 3 * 4 = 1. Independently of the library: the 6 x 7 Jacobian of the loop
  // product written from the specification, by central differences, has rank 6 (one degree of
  // freedom), and so have its six columns of the unknowns (R1 can drive it).
  {
    const auto product = [&](const std::vector<double>& x) {
      return spec.loopProduct({x[0], x[1], x[3], x[5]}, {0.0, x[2], x[4], x[6]});
    };
    const std::vector<double> x0{spec.joints[0].theta0, spec.joints[1].theta0, spec.joints[1].s0,
                                 spec.joints[2].theta0, spec.joints[2].s0,     spec.joints[3].theta0,
                                 spec.joints[3].s0};
    REQUIRE(product(x0).isApprox(Transform::Identity(), 1e-12));
    Eigen::Matrix<double, 6, 7> jac;
    const double h = 1e-6;
    for (int k = 0; k < 7; ++k) {
      std::vector<double> xp = x0, xm = x0;
      xp[k] += h;
      xm[k] -= h;
      const Transform tp = product(xp), tm = product(xm);
      const Eigen::AngleAxisd d(tp.linear() * tm.linear().transpose());
      jac.col(k) << (tp.translation() - tm.translation()) / (2 * h), d.angle() * d.axis() / (2 * h);
    }
    const Eigen::JacobiSVD<Eigen::Matrix<double, 6, 7>> all(jac);
    const Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>> unknowns(jac.rightCols<6>());
    INFO("singular values " << all.singularValues().transpose());
    CHECK(all.singularValues()[5] > 1e-2 * all.singularValues()[0]);
    CHECK(unknowns.singularValues()[5] > 1e-2 * unknowns.singularValues()[0]);
  }
  // The library agrees: J_u full rank, the driven column adds none.
  const MobilityReport mob = checkMobility(m, task, q);
  CHECK(mob.kind == MobilityReport::Kind::Ok);

  // Start every unknown away from the reference, then follow the driven angle both ways.
  for (int v : task.unknown_variables) q[v] += 0.05;
  MaxError worst;
  for (double d : {0.0, 0.04, 0.08, 0.12, 0.0, -0.04, -0.08, -0.12}) {
    q[var(m, "R1")] = spec.joints[0].theta0 + d;
    const LoopClosureResult res = solveLoopClosure(m, task, data, q);
    INFO("R1 offset " << d);
    REQUIRE(res.status == SolveStatus::Ok);
    CHECK(data.loops[0].residual < 1e-12);
    // Independently: the product of the joint transforms written from the specification.
    std::vector<double> theta, s;
    for (const auto& j : spec.joints) {
      const int jt = m.findJoint(j.name);
      const auto& jm = m.joints[static_cast<std::size_t>(jt)];
      theta.push_back(jm.var_theta >= 0 ? q[jm.var_theta] : 0.0);
      s.push_back(jm.var_s >= 0 ? q[jm.var_s] : 0.0);
    }
    const Transform e = spec.loopProduct(theta, s);
    const double angle = Eigen::AngleAxisd(e.linear()).angle();
    worst.add(e.translation().norm(), "translation, R1 offset " + std::to_string(d));
    worst.add(std::abs(angle), "rotation, R1 offset " + std::to_string(d));
    // The sliding variables really move: the loop is spatial, not a planar one in disguise.
    if (d == 0.12) CHECK(std::abs(q[var(m, "C3", true)] - spec.joints[2].s0) > 1e-3);
  }
  MIXEDLOOP_CHECK_MAX(worst, 1e-12);
}

TEST_CASE("mobility: under- and over-determined loops are reported", "[loop_closure][mobility]")
{
  const FourBarDims dims;
  const Motion1 crank{1.0, 0, 0};
  const FourBarSolution cf = fourBarClosedForm(dims, crank, +1);
  for (Placement p : {Placement::Dh, Placement::OriginAxis}) {
    INFO(toString(p));
    const auto maps = fourBarVariables(p);
    {
      const Mechanism<double> m = fourBar<double>(dims, p, {"O2"});
      const MobilityReport r =
          checkMobility(m.model, m.task, estimateFrom<double>(m.model, m.task, maps, {crank, cf.t3, cf.t4}, 0));
      CHECK(r.kind == MobilityReport::Kind::Ok);
    }
    {
      // Nothing driven: four unknowns, a planar loop gives rank 3.
      const Mechanism<double> m = fourBar<double>(dims, p, {});
      const MobilityReport r =
          checkMobility(m.model, m.task, estimateFrom<double>(m.model, m.task, maps, {crank, cf.t3, cf.t4}, 0));
      CHECK(r.kind == MobilityReport::Kind::UnderDetermined);
      CHECK(r.group == 0);
      CHECK(r.unknowns == 4);
      CHECK(r.rank_unknown == 3);
    }
    {
      // Crank and rocker both driven: the driven motion must violate the loop.
      const Mechanism<double> m = fourBar<double>(dims, p, {"O2", "O4"});
      const MobilityReport r =
          checkMobility(m.model, m.task, estimateFrom<double>(m.model, m.task, maps, {crank, cf.t3, cf.t4}, 0));
      CHECK(r.kind == MobilityReport::Kind::OverDetermined);
      CHECK(r.unknowns == 2);
      CHECK(r.rank_unknown == 2);
      CHECK(r.rank_all == 3);
    }
  }
  const SpatialLoop spec = rcccSpec();
  {
    const Mechanism<double> m = spatialLoop<double>(spec, {});
    const MobilityReport r = checkMobility(m.model, m.task, spatialReference(m.model, spec));
    CHECK(r.kind == MobilityReport::Kind::UnderDetermined);
    CHECK(r.unknowns == 7);
    CHECK(r.rank_unknown == 6);
  }
  {
    const Mechanism<double> m = spatialLoop<double>(spec, {"R1", "C2"});
    const MobilityReport r = checkMobility(m.model, m.task, spatialReference(m.model, spec));
    CHECK(r.kind == MobilityReport::Kind::OverDetermined);
    CHECK(r.unknowns == 4);
    CHECK(r.rank_unknown == 4);
    CHECK(r.rank_all == 6);
  }
}

TEST_CASE("Watt II six-bar (two loops, one group) matches an independent Newton on its vector loops",
          "[loop_closure][six-bar]")
{
  const WattSixBar w;
  const Mechanism<double> mech = w.mechanism<double>();
  const Model& m = mech.model;
  const Actuation& task = mech.task;
  REQUIRE(m.loops.size() == 2);
  REQUIRE(task.groups.size() == 1);  // loop O6 runs through the unknown joints A and B of loop O4
  REQUIRE(task.groups[0].unknowns.size() == 6);
  const PlanarVectorLoops loops = w.loops();
  REQUIRE(loops.residual(w.t_ref).norm() < 1e-14);  // the reference pose closes

  Data data(m, task);
  const auto maps = w.variables();
  std::vector<Motion1> ref;
  for (int k = 0; k < 5; ++k) ref.push_back({w.t_ref[k], 0, 0});
  VectorX q = estimateFrom<double>(m, task, maps, ref, 0.05), qd = VectorX::Zero(m.nv()), qdd = qd;
  REQUIRE(checkMobility(m, task, q));
  Eigen::VectorXd t = w.t_ref;
  MaxError worst;
  // Continuation in both directions from the reference, as the steps of a run.
  for (int dir : {+1, -1}) {
    Eigen::VectorXd tk = t;
    VectorX qk = q;
    resetWarmStart(data);  // each direction starts from the estimates
    for (int k = 0; k <= 6; ++k) {
      tk[0] = w.t2_ref + dir * 0.1 * k;
      REQUIRE(loops.solvePosition(tk));
      Eigen::VectorXd wk = Eigen::VectorXd::Zero(5), ak = Eigen::VectorXd::Zero(5);
      wk[0] = 1.3;
      ak[0] = 0.7;
      loops.solveVelocity(tk, wk);
      loops.solveAcceleration(tk, wk, ak);
      std::vector<Motion1> coords;
      for (int i = 0; i < 5; ++i) coords.push_back({tk[i], wk[i], ak[i]});
      qk[var(m, "O2")] = tk[0];
      qd[var(m, "O2")] = wk[0];
      qdd[var(m, "O2")] = ak[0];
      const auto res = analyzeKinematics(m, task, data, qk, qd, qdd);
      INFO("crank " << tk[0]);
      REQUIRE(res.status == SolveStatus::Ok);
      std::string where;
      const double err = closedFormError(m, qk, qd, qdd, maps, coords, &where);
      CHECK(err < 1e-10);
      worst.add(err, where + ", crank " + std::to_string(tk[0]));
    }
  }
  MIXEDLOOP_CHECK_MAX(worst, 1e-10);
}

TEST_CASE("a dead point is reported as DeadPoint with a tiny sigma_min", "[loop_closure][dead-point]")
{
  // Four-bar driven from the rocker: the crank and coupler fall in line (extended, |O2 B| = a + b)
  // at cos t4 = ((a + b)^2 - c^2 - d^2) / (2 c d). There J_u loses rank.
  const FourBarDims dims;
  const Mechanism<double> mech = fourBar<double>(dims, Placement::Dh, {"O4"});
  const Model& m = mech.model;
  const double t4_dead =
      std::acos(((dims.a + dims.b) * (dims.a + dims.b) - dims.c * dims.c - dims.d * dims.d) /
                (2 * dims.c * dims.d));
  const auto run = [&](double t4, double& sigma, SolveStatus& st) {
    const Eigen::Vector2d B(dims.d + dims.c * std::cos(t4), dims.c * std::sin(t4));
    const double t2 = std::atan2(B.y(), B.x()) + 0.05, t3 = t2 - 0.1;  // near the folded pose
    const std::vector<Motion1> coords{{t2, 0, 0}, {t3, 0, 0}, {t4, 0, 0}};
    Data data(m, mech.task);
    VectorX q = estimateFrom<double>(m, mech.task, fourBarVariables(Placement::Dh), coords, 0);
    const LoopClosureResult res = solveLoopClosure(m, mech.task, data, q);
    st = res.status;
    sigma = data.loops[0].sigma_min;  // the result carries it only on failure
    if (!res) CHECK(res.sigma_min == sigma);
    return res;
  };
  double sigma = 0;
  SolveStatus st;
  const LoopClosureResult res = run(t4_dead, sigma, st);
  INFO("sigma_min " << sci(sigma));
  CHECK(st == SolveStatus::DeadPoint);
  CHECK(res.loop == 0);
  CHECK(res.group == 0);
  CHECK(sigma < 1e-6);  // the default dead-point tolerance; at the exact fold about sqrt(eps)
  // Well away from the fold the same mechanism closes with a healthy sigma_min.
  run(t4_dead + 0.4, sigma, st);
  CHECK(st == SolveStatus::Ok);
  CHECK(sigma > 1e-2);
}

TEST_CASE("a loop that cannot close is reported as NoConvergence", "[loop_closure][no-convergence]")
{
  // The cut joint's placement is tilted about x by 0.1 rad: revolute joints about parallel z
  // axes can never undo that, while J_u keeps full column rank.
  const FourBarDims dims;
  ModelBuilder b;
  for (const char* l : {"crank", "coupler", "rocker"}) b.addLink(l);
  addDh(b, "O2", JointType::Revolute, "ground", "crank", dims.a);
  addDh(b, "A", JointType::Revolute, "crank", "coupler", dims.b);
  addDh(b, "B", JointType::Revolute, "coupler", "rocker", dims.c);
  addDh(b, "O4", JointType::Revolute, "rocker", "ground", -dims.d, 0.1);
  const Model m = b.build();
  const Actuation task = makeActuation(m, {"O2"});
  Data data(m, task);
  const Motion1 crank{1.0, 0, 0};
  const FourBarSolution cf = fourBarClosedForm(dims, crank, +1);
  VectorX q = estimateFrom<double>(m, task, fourBarVariables(Placement::Dh), {crank, cf.t3, cf.t4}, 0.05);
  const LoopClosureResult res = solveLoopClosure(m, task, data, q);
  CHECK(res.status == SolveStatus::NoConvergence);
  CHECK(res.loop == 0);
  // Damped Newton stops where no step along its direction lowers the residual (the tilt left),
  // before the iteration limit.
  CHECK(res.iterations <= SolverSettings{}.max_iterations);
  CHECK(res.residual > 0.05 * m.loops[0].length_scale);  // at least the part of the tilt left
  CHECK(res.sigma_min > 1e-3);
}

TEST_CASE("an estimate a half turn off is not reported closed", "[loop_closure][half-turn]")
{
  // A four-bar whose cut joint sits at the origin of its child (ground): with every other joint
  // right, a cut-joint estimate off by pi leaves E = Rz(pi) exactly, whose translation is zero
  // and whose skew part vee((R - R^T) / 2) vanishes too. Only the rotation's log sees it.
  const FourBarDims dims;
  ModelBuilder b;
  for (const char* l : {"rocker", "coupler", "crank"}) b.addLink(l);
  const Vector3 z = Vector3::UnitZ();
  addOriginAxis(b, "O4", JointType::Revolute, "ground", "rocker", translationXyz(dims.d, 0, 0), z);
  addOriginAxis(b, "B", JointType::Revolute, "rocker", "coupler", translationXyz(dims.c, 0, 0), z);
  addOriginAxis(b, "A", JointType::Revolute, "coupler", "crank", translationXyz(dims.b, 0, 0), z);
  addOriginAxis(b, "O2", JointType::Revolute, "crank", "ground", translationXyz(dims.a, 0, 0), z);
  const Model m = b.build();
  const Actuation task = makeActuation(m, {"O4"});
  // Link frames at the proximal joints: rocker at O4 (angle t4), coupler at B (t3 + pi), crank
  // at A (t2 + pi).
  const std::vector<VariableMap> maps{{"O4", false, {0, 0, 1}, 0},
                                      {"B", false, {0, 1, -1}, kPi},
                                      {"A", false, {1, -1, 0}, 0},
                                      {"O2", false, {-1, 0, 0}, -kPi}};
  const Motion1 crank{1.0, 0, 0};
  const FourBarSolution cf = fourBarClosedForm(dims, crank, +1);
  const std::vector<Motion1> coords{crank, cf.t3, cf.t4};
  const int cut = var(m, "O2");

  // The loop product from the placements, written here: 0_T_crank * pre * Rz(q) * post.
  const auto loopProduct = [&](const VectorX& q) {
    Transform t = Transform::Identity();
    for (const char* j : {"O4", "B", "A", "O2"}) {
      const auto& jt = m.joints[static_cast<std::size_t>(m.findJoint(j))];
      t = t * jt.pre * Eigen::AngleAxisd(q[jt.var_theta], z) * jt.post;
    }
    return t;
  };
  VectorX q = estimateFrom<double>(m, task, maps, coords, 0);
  REQUIRE(loopProduct(q).isApprox(Transform::Identity(), 1e-12));
  q[cut] += kPi;
  const Transform e = loopProduct(q);
  REQUIRE(e.translation().norm() < 1e-12);
  REQUIRE((e.linear() - e.linear().transpose()).norm() < 1e-12);
  REQUIRE(Eigen::AngleAxisd(e.linear()).angle() == Approx(kPi));

  Data data(m, task);
  {
    VectorX q0 = q;
    SolverSettings no_iterations;
    no_iterations.max_iterations = 0;
    const LoopClosureResult res = solveLoopClosure(m, task, data, q0, no_iterations);
    CHECK(res.status == SolveStatus::NoConvergence);
    CHECK(res.residual == Approx(kPi * m.loops[0].length_scale).epsilon(1e-9));
  }
  // Allowed to iterate, Newton turns the cut joint back by pi and really closes the loop.
  const LoopClosureResult res = solveLoopClosure(m, task, data, q);
  REQUIRE(res.status == SolveStatus::Ok);
  CHECK(res.iterations >= 1);
  const Transform closed = loopProduct(q);
  CHECK(closed.translation().norm() < 1e-12);
  CHECK(Eigen::AngleAxisd(closed.linear()).angle() < 1e-12);
  CHECK(std::abs(angleDiff(q[cut], mapped(maps[3], coords).q)) < 1e-10);
}

TEST_CASE("loop velocities and accelerations agree with central differences of the position solution",
          "[loop_closure][finite-differences]")
{
  // Velocity: unknown positions at driven values q_d +- h qd_d, differenced. Acceleration: drive
  // q_d(t) = q_d + qd_d t + qdd_d t^2 / 2, solve positions and velocities at t = +-h, difference
  // the velocities. Error model (support/finite_difference.hpp):
  //   |D(h) - f'| <= M3 h^2 / 6 + delta / h,
  // with M3 = 100 bounding the third time derivative at these rates of order one (measured:
  // about 5 for the loop variables), delta = 1e-13 the accuracy of each position solution (closed to 1e-14 on the
  // scaled residual, over sigma_min >= 0.1), h = 1e-4: 1.7e-7 + 1e-9.
  // And with a step large enough for truncation to dominate roundoff (H = 1e-2: M3 H^2 / 6 of
  // order 1e-5 against delta / H = 1e-11), the difference must fall by 4 when H is halved: an
  // error of the method would leave a constant offset instead.
  const double h = 1e-4, delta = 1e-13, big = 1e-2;
  const double tol = centralDifferenceBound(h, 100, delta);
  MaxError worst;
  int ratios = 0;
  for (const FdCase& c : fdCases()) {
    for (const FdSample& s : loopDifferences(c, h)) {
      INFO(s.what << ": error " << sci(s.at_h) << " at h, " << sci(s.at_half) << " at h / 2");
      CHECK(std::abs(s.at_h) < tol);
      worst.add(std::abs(s.at_h), s.what);
    }
    for (const FdSample& s : loopDifferences(c, big)) {
      if (std::abs(s.at_h) < 1e3 * delta / big) continue;  // an exactly quadratic coordinate
      ++ratios;
      INFO(s.what << ": error " << sci(s.at_h) << " at H, " << sci(s.at_half) << " at H / 2");
      CHECK(s.at_h / s.at_half == Approx(4).epsilon(0.02));
    }
  }
  CHECK(ratios > 20);
  MIXEDLOOP_CHECK_MAX(worst, tol);
}
