#pragma once
// A case set up for repeated steps: its Data and state, and a driven trajectory that goes back and
// forth over `span` steps, so that any number of benchmark iterations stays on the same stretch of
// the path (consecutive steps are always neighbours; no jump back to step 1).

#include "models.hpp"

namespace mixedloop {
namespace bench {

struct Stepper {
  Case c;
  Data data;
  VectorX q, qd, qdd;
  int k = 0;
  int span;

  explicit Stepper(Case cs, int span_steps = 10000)
      : c(std::move(cs)), data(c.model, c.task), q(c.q0), qd(VectorX::Zero(c.model.nv())),
        qdd(VectorX::Zero(c.model.nv())), span(span_steps)
  {
    // Step 1 from the estimates, so that every later step is warm-started.
    setDrivenState(c.motion, 1, q, qd, qdd);
    if (!analyzeKinematics(c.model, c.task, data, q, qd, qdd))
      throw std::runtime_error(c.name + ": step 1 does not close");
    computeDynamics(c.model, c.task, data, c.loads);
  }

  /// The kinematics of every point of interest; returns something to keep.
  double points() const
  {
    double keep = 0;
    for (const auto& p : c.points) keep += pointState(c.model, data, p).acceleration[0];
    return keep;
  }

  /// The inverse dynamics and its self-checks; returns something to keep.
  double dynamics()
  {
    computeDynamics(c.model, c.task, data, c.loads);
    return checkDynamics(c.model, c.task, data, qd, c.loads).power_residual;
  }

  /// The next step of the back-and-forth trajectory (1, 2, ..., span, span - 1, ..., 1, 2, ...).
  int nextStep()
  {
    ++k;
    const int period = 2 * (span - 1);
    const int r = k % period;
    return 1 + (r <= span - 1 ? r : period - r);
  }

  void setNext() { setDrivenState(c.motion, nextStep(), q, qd, qdd); }

  /// One whole step: driven state, kinematics (points included), dynamics with its self-checks.
  /// Returns something to keep.
  double step()
  {
    setNext();
    const auto r = analyzeKinematics(c.model, c.task, data, q, qd, qdd);
    if (!r) throw std::runtime_error(c.name + ": a step failed: " + toString(r.status));
    const double keep = points();
    return dynamics() + keep + data.effort[0];
  }
};

}  // namespace bench
}  // namespace mixedloop
