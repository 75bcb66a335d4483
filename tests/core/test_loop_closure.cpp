// Loop closure, loop velocity and loop acceleration (loop_closure.hpp) against closed forms and
// independent solutions: the planar four-bar (Freudenstein), the offset slider-crank driven from
// either side, a spatial RCCC loop, a Watt II six-bar; mobility, dead points, loops that cannot
// close, and the half-turn residual.

#include "support/common.hpp"
#include "support/compare.hpp"
#include "support/mechanisms.hpp"

using namespace mixedloop;
using namespace mixedloop::test;

namespace {

/// Runs one instant: driven (q, qd, qdd) set from the map, unknowns estimated `offset` away from
/// the closed form, then the whole kinematic analysis. Returns the worst closed-form error.
template <typename T>
double runClosedForm(const ModelTpl<T>& m, const std::vector<VariableMap>& maps,
                     const std::vector<Motion1>& coords, std::string& worst,
                     SolveStatus& status, double offset = 0.15)
{
  DataTpl<T> data(m);
  VectorXTpl<T> q = estimateFrom<T>(m, maps, coords, offset);
  VectorXTpl<T> qd = VectorXTpl<T>::Zero(m.nv()), qdd = qd;
  for (const auto& vm : maps) {
    const int i = var(m, vm.joint, vm.s);
    if (!m.variables[static_cast<std::size_t>(i)].driven) continue;
    const Motion1 e = mapped(vm, coords);
    qd[i] = T(e.qd);
    qdd[i] = T(e.qdd);
  }
  const auto res = analyzeKinematics(m, data, q, qd, qdd);
  status = res.status;
  return closedFormError(m, q, qd, qdd, maps, coords, &worst);
}

}  // namespace

TEMPLATE_TEST_CASE("four-bar: positions, velocities, accelerations match Freudenstein's closed form",
                   "[loop_closure][four-bar]", double, float)
{
  using T = TestType;
  const FourBarDims dims;  // Grashof crank-rocker: the crank turns fully
  const double tol = closedFormTolerance<T>();
  MaxError worst_all;
  for (Placement p : {Placement::Dh, Placement::OriginAxis}) {
    // Two routes to a model in T: built in T, and built in double then cast.
    const ModelTpl<T> built = fourBar<T>(dims, p);
    const ModelTpl<T> cast = fourBar<double>(dims, p).template cast<T>();
    for (const ModelTpl<T>* m : {&built, &cast})
      for (int branch : {+1, -1})
        for (double t2 : {0.3, 1.2, 2.5, 3.6, 5.0}) {
          const Motion1 crank{t2, 1.5, -2.5};
          const FourBarSolution cf = fourBarClosedForm(dims, crank, branch);
          REQUIRE(cf.assembles);
          std::string worst;
          SolveStatus st;
          const double err = runClosedForm(*m, fourBarVariables(p), {crank, cf.t3, cf.t4}, worst, st);
          INFO(scalarName<T>() << ", " << toString(p) << (m == &cast ? ", cast" : ", built")
                               << ", branch " << branch << ", crank " << t2 << ": " << worst);
          REQUIRE(st == SolveStatus::Ok);
          CHECK(err < tol);
          worst_all.add(err, worst);
        }
  }
  MIXEDLOOP_CHECK_MAX(worst_all, tol);
}

TEMPLATE_TEST_CASE("slider-crank driven by the crank matches its closed form",
                   "[loop_closure][slider-crank]", double, float)
{
  using T = TestType;
  const SliderCrankDims dims;
  const double tol = closedFormTolerance<T>();
  MaxError worst_all;
  for (Placement p : {Placement::Dh, Placement::OriginAxis}) {
    const ModelTpl<T> built = sliderCrank<T>(dims, p, "O");
    const ModelTpl<T> cast = sliderCrank<double>(dims, p, "O").template cast<T>();
    for (const ModelTpl<T>* m : {&built, &cast})
      for (double th : {0.2, 1.4, 2.9, 4.0, 5.5}) {
        const Motion1 crank{th, 2.0, 1.5};
        const SliderCrankSolution cf = sliderCrankFromCrank(dims, crank);
        REQUIRE(cf.assembles);
        std::string worst;
        SolveStatus st;
        const double err = runClosedForm(*m, sliderCrankVariables(p), {cf.th, cf.ph, cf.x}, worst, st);
        INFO(scalarName<T>() << ", " << toString(p) << (m == &cast ? ", cast" : ", built")
                             << ", crank " << th << ": " << worst);
        REQUIRE(st == SolveStatus::Ok);
        CHECK(err < tol);
        worst_all.add(err, worst);
      }
  }
  MIXEDLOOP_CHECK_MAX(worst_all, tol);
}

TEMPLATE_TEST_CASE("slider-crank driven by the slider (crank unknown) matches its closed form",
                   "[loop_closure][slider-crank]", double, float)
{
  using T = TestType;
  const SliderCrankDims dims;
  const double tol = closedFormTolerance<T>();
  MaxError worst_all;
  for (Placement p : {Placement::Dh, Placement::OriginAxis}) {
    const ModelTpl<T> built = sliderCrank<T>(dims, p, "slide");
    const ModelTpl<T> cast = sliderCrank<double>(dims, p, "slide").template cast<T>();
    for (const ModelTpl<T>* m : {&built, &cast})
      for (int branch : {+1, -1})
        // Slider positions between the dead points (the crank and rod in line at x = 1.936 and
        // x = 3.969 for r = 1, l = 3, e = 0.5), both branches of the crank.
        for (double x : {2.2, 2.6, 3.0, 3.4, 3.8}) {
          const Motion1 slider{x, -0.8, 1.2};
          const SliderCrankSolution cf = sliderCrankFromSlider(dims, slider, branch);
          REQUIRE(cf.assembles);
          std::string worst;
          SolveStatus st;
          const double err =
              runClosedForm(*m, sliderCrankVariables(p), {cf.th, cf.ph, cf.x}, worst, st, 0.1);
          INFO(scalarName<T>() << ", " << toString(p) << (m == &cast ? ", cast" : ", built")
                               << ", branch " << branch << ", slider " << x << ": " << worst);
          REQUIRE(st == SolveStatus::Ok);
          CHECK(err < tol);
          worst_all.add(err, worst);
        }
  }
  MIXEDLOOP_CHECK_MAX(worst_all, tol);
}
