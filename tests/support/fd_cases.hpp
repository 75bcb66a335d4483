#pragma once
// The mechanisms of the finite-difference checks, each in a generic state (away from dead
// points) with driven rates and accelerations of order one, so that one error model with one
// bound on the third derivative covers them all.

#include "compare.hpp"
#include "finite_difference.hpp"
#include "mechanisms.hpp"

#include <vector>

namespace mixedloop {
namespace test {

inline FdCase planarCase(const std::string& name, Mechanism<double> m, const std::vector<VariableMap>& maps,
                         const std::vector<Motion1>& coords, double qd, double qdd)
{
  FdCase c{name, std::move(m.model), std::move(m.task), std::move(m.points), {}, {}, {}};
  c.start = estimateFrom<double>(c.model, c.task, maps, coords, 0.05);
  c.qd0 = VectorX::Zero(c.model.nv());
  c.qdd0 = VectorX::Zero(c.model.nv());
  REQUIRE(c.task.driven_variables.size() == 1);
  c.qd0[c.task.driven_variables[0]] = qd;
  c.qdd0[c.task.driven_variables[0]] = qdd;
  return c;
}

inline std::vector<FdCase> fdCases()
{
  std::vector<FdCase> cases;
  {
    const FourBarDims d;
    const Motion1 in{1.2, 0, 0};
    const auto cf = fourBarClosedForm(d, in, +1);
    cases.push_back(planarCase("four-bar DH", fourBar<double>(d, Placement::Dh),
                               fourBarVariables(Placement::Dh), {in, cf.t3, cf.t4}, 0.9, -0.6));
    const Motion1 in2{3.6, 0, 0};
    const auto cf2 = fourBarClosedForm(d, in2, -1);
    cases.push_back(planarCase("four-bar origin/axis", fourBar<double>(d, Placement::OriginAxis),
                               fourBarVariables(Placement::OriginAxis), {in2, cf2.t3, cf2.t4}, 0.9, -0.6));
    // Child-side joints with moving parents: the sign of their velocity-product terms matters.
    const Motion1 in3{5.0, 0, 0};
    const auto cf3 = fourBarClosedForm(d, in3, +1);
    cases.push_back(planarCase("four-bar origin/axis, cut joint from ground",
                               fourBar<double>(d, Placement::OriginAxisFromGround),
                               fourBarVariables(Placement::OriginAxisFromGround), {in3, cf3.t3, cf3.t4},
                               0.9, -0.6));
  }
  {
    const SliderCrankDims d;
    const auto cf = sliderCrankFromCrank(d, {1.4, 0, 0});
    cases.push_back(planarCase("slider-crank DH, crank driven", sliderCrank<double>(d, Placement::Dh, "O"),
                               sliderCrankVariables(Placement::Dh), {cf.th, cf.ph, cf.x}, 0.8, 0.5));
    const auto cf2 = sliderCrankFromSlider(d, {3.0, 0, 0}, +1);
    cases.push_back(planarCase("slider-crank origin/axis, slider driven",
                               sliderCrank<double>(d, Placement::OriginAxis, "slide"),
                               sliderCrankVariables(Placement::OriginAxis), {cf2.th, cf2.ph, cf2.x}, -0.6, 0.4));
  }
  {
    const SpatialLoop spec = rcccSpec();
    Mechanism<double> m = spatialLoop<double>(spec);
    FdCase c{"RCCC", std::move(m.model), std::move(m.task), std::move(m.points), {}, {}, {}};
    c.start = spatialReference(c.model, spec);
    for (int v : c.task.unknown_variables) c.start[v] += 0.02;
    c.qd0 = VectorX::Zero(c.model.nv());
    c.qdd0 = VectorX::Zero(c.model.nv());
    c.qd0[var(c.model, "R1")] = 0.7;
    c.qdd0[var(c.model, "R1")] = -0.4;
    cases.push_back(std::move(c));
  }
  {
    const WattSixBar w;
    std::vector<Motion1> ref;
    for (int k = 0; k < 5; ++k) ref.push_back({w.t_ref[k], 0, 0});
    cases.push_back(planarCase("Watt II six-bar", w.mechanism<double>(), w.variables(), ref, 1.0, 0.5));
  }
  {
    const ThesisRobot<double> r = thesisRobot<double>(true);
    FdCase c{"thesis robot", r.model, r.task, r.points, r.q0, VectorX::Zero(r.model.nv()),
             VectorX::Zero(r.model.nv())};
    const double qd[] = {0.9, -0.7, 0.5, 0.8, -0.6, 0.9};
    const double qdd[] = {0.4, -0.5, 0.3, -0.2, 0.6, -0.3};
    for (std::size_t i = 0; i < r.motion.size(); ++i) {
      c.start[r.motion[i].variable] = r.motion[i].position;
      c.qd0[r.motion[i].variable] = qd[i];
      c.qdd0[r.motion[i].variable] = qdd[i];
    }
    cases.push_back(std::move(c));
  }
  return cases;
}

}  // namespace test
}  // namespace mixedloop
