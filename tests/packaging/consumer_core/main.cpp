// Uses the header core alone: a four-bar built in code, two tasks on one Model (driven from the
// crank, then from the rocker), one step each, and the Jacobian of every variable with respect to
// the driven one.
#include <mixedloop/mixedloop.hpp>

#include <cmath>
#include <iostream>

int main()
{
  using namespace mixedloop;
  ModelBuilder builder;
  for (const char* link : {"crank", "coupler", "rocker"}) builder.addLink(link);
  const auto addDh = [&](const char* joint, const char* parent, const char* child, double a) {
    const auto placement = dhPlacement(a, 0.0, 0.0, 0.0);
    builder.addJoint(joint, JointType::Revolute, parent, child, placement.first, placement.second);
  };
  addDh("a", "ground", "crank", 1);
  addDh("b", "crank", "coupler", 3);
  addDh("c", "coupler", "rocker", 2);
  addDh("d", "rocker", "ground", -2.5);
  const Model model = builder.build();
  const double deg = 3.14159265358979323846 / 180;
  VectorX q(4);
  q << 60 * deg, -30 * deg, 100 * deg, 150 * deg;  // the crank angle, estimates of the others
  for (const char* driven : {"a", "d"}) {  // the second task starts where the first closed
    const Actuation task = makeActuation(model, {driven});
    Data data(model, task);
    VectorX qd = VectorX::Zero(4), qdd = VectorX::Zero(4);
    qd[task.driven_variables[0]] = 1;
    const LoopClosureResult result = analyzeKinematics(model, task, data, q, qd, qdd);
    Eigen::MatrixXd S(model.nv(), task.nd());
    if (result) computeDrivenJacobian(model, task, data, S);
    if (!result || !(data.loops[0].residual < 1e-12) || !((S.col(0) - qd).norm() < 1e-12)) {
      std::cerr << "core_consumer: the four-bar driven from '" << driven << "' did not close: "
                << toString(result.status) << "\n";
      return 1;
    }
    std::cout << "core_consumer: driven from '" << driven << "', residual " << data.loops[0].residual << "\n";
  }
  return 0;
}
