// The thesis example's reactions.csv, as `mlrobot run` writes it: every row is the library's
// reaction and effort of that joint and step (shortest round-trip numbers parse back exactly),
// the passive joints carry no effort, and the per-step self-checks in solver.csv are at rounding
// level. The conversion of these reactions into the 1985 program's conventions and the match with
// its printed forces and torques of joints 6, 7, 8 is tests/dynamics/test_dynamics_thesis.cpp.

#include "test_paths.hpp"
#include "catch.hpp"
#include "io/csv_reader.hpp"

#include <mixedloop/io.hpp>
#include <mixedloop/mixedloop.hpp>

#include <filesystem>
#include <string>

using namespace mixedloop;
using mixedloop_test::readCsv;

TEST_CASE("thesis example: reactions.csv holds the library's reactions, efforts and self-checks")
{
  const std::string config_path = std::string(MIXEDLOOP_SOURCE_DIR) + "/data/kulkarni1985/config.json";
  const RunConfig config = loadRunConfig(config_path);
  const std::string out = std::string(MIXEDLOOP_BINARY_DIR) + "/kulkarni1985_reactions";
  std::filesystem::remove_all(out);
  const RunOutcome outcome = runAnalysis(config, out);
  REQUIRE(outcome.ok());
  REQUIRE(outcome.steps_completed == config.steps);

  const auto reactions = readCsv(out + "/reactions.csv");
  const auto solver = readCsv(out + "/solver.csv");
  REQUIRE(reactions.header == std::vector<std::string>{"step", "joint", "fx", "fy", "fz", "mx", "my", "mz", "effort", "indeterminate"});
  const Model& m = config.model;
  REQUIRE(reactions.rows.size() == static_cast<std::size_t>(config.steps * m.njoints()));

  const Actuation& task = config.actuation;
  Data data(m, task);
  VectorX q = config.q_start, qd = VectorX::Zero(m.nv()), qdd = VectorX::Zero(m.nv());
  std::size_t row = 0;
  for (int step = 1; step <= config.steps; ++step) {
    setDrivenState(config.motion, step, q, qd, qdd);
    REQUIRE(analyzeKinematics(m, task, data, q, qd, qdd, config.solver));
    computeDynamics(m, task, data, config.loads);
    const DynamicsReport report = checkDynamics(m, task, data, qd, config.loads);
    for (int j = 0; j < m.njoints(); ++j, ++row) {
      const auto& r = reactions.rows[row];
      const auto& joint = m.joints[static_cast<std::size_t>(j)];
      INFO("step " << step << " joint " << joint.name);
      REQUIRE(std::stoi(r.at("step")) == step);
      REQUIRE(r.at("joint") == joint.name);
      const char* cols[6] = {"fx", "fy", "fz", "mx", "my", "mz"};
      for (int k = 0; k < 6; ++k)
        CHECK(std::stod(r.at(cols[k])) == data.reaction[static_cast<std::size_t>(j)][k]);
      if (joint.type == JointType::Fixed) {
        CHECK(r.at("effort").empty());
        continue;
      }
      const double effort = std::stod(r.at("effort"));
      CHECK(effort == data.effort[joint.var_theta]);
      // The effort is the moment about the joint axis (base z for this planar robot).
      CHECK(effort == Approx(data.reaction[static_cast<std::size_t>(j)][5]).margin(1e-9 * std::abs(effort) + 1e-9));
      if (!task.isDriven(joint.var_theta)) CHECK(std::abs(effort) < 1e-10 * data.reaction[static_cast<std::size_t>(j)].norm());
    }
    const auto& s = solver.rows[static_cast<std::size_t>(step - 1)];
    CHECK(std::stod(s.at("wrench_imbalance")) == report.wrench_imbalance);
    CHECK(std::stod(s.at("power_residual")) == report.power_residual);
    CHECK(report.wrench_imbalance < 1e-12);
    CHECK(report.power_residual < 1e-12);
  }
}
