// Uses the header-only core and the compiled I/O: a four-bar from a JSON text, one step.
#include <mixedloop/io.hpp>
#include <mixedloop/mixedloop.hpp>

#include <cmath>
#include <iostream>

int main()
{
  const char* json = R"({
    "mlrobot": 1,
    "units": {"length": "m", "angle": "deg"},
    "links": [{"name": "crank"}, {"name": "coupler"}, {"name": "rocker"}],
    "joints": [
      {"name": "a", "type": "revolute", "parent": "ground", "child": "crank", "dh": {"a": 1}},
      {"name": "b", "type": "revolute", "parent": "crank", "child": "coupler", "dh": {"a": 3}},
      {"name": "c", "type": "revolute", "parent": "coupler", "child": "rocker", "dh": {"a": 2}},
      {"name": "d", "type": "revolute", "parent": "rocker", "child": "ground", "dh": {"a": 2.5}}
    ],
    "motion": {"steps": 1, "driven": [{"joint": "a", "position": 60, "velocity": 1}],
               "estimates": {"b": -30, "c": 100, "d": 150}}
  })";
  const mixedloop::RunConfig config = mixedloop::parseRunConfig(json, "consumer.json", ".");
  mixedloop::Data data(config.model, config.actuation);
  mixedloop::VectorX q = config.q_start, qd = mixedloop::VectorX::Zero(config.model.nv()), qdd = qd;
  mixedloop::setDrivenState(config.motion, 1, q, qd, qdd);
  const auto result = mixedloop::analyzeKinematics(config.model, config.actuation, data, q, qd, qdd);
  if (!result || !(data.loops[0].residual < 1e-12)) {
    std::cerr << "consumer: the four-bar did not close\n";
    return 1;
  }
  std::cout << "consumer: four-bar closed, residual " << data.loops[0].residual << "\n";
  return 0;
}
