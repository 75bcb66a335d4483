#pragma once
// The thesis's comparison (`mlrobot compare`): the mixed-loop robot of a run configuration and
// its open-loop equivalent (open_loop.hpp) performing the same motion, step by step, with the
// effort of every actuator of both robots, and the peak and RMS effort of each.

#include <mixedloop/io.hpp>
#include <mixedloop/open_loop.hpp>

#include <string>
#include <vector>

namespace mixedloop {

struct CompareOptions {
  /// Loop links to keep in the open-loop equivalent although they carry nothing (names).
  std::vector<std::string> keep_links;
};

/// Peak |effort| (the first step where it is reached) and RMS over the complete steps of one
/// actuator of one robot; NaN (step 0) where it is not an actuator of that robot or no step is
/// complete.
struct EffortSummary {
  double peak = 0;
  int peak_step = 0;
  double rms = 0;
};

struct CompareResult {
  /// The mixed-loop run (as `mlrobot run` would end it). `outcome.ok()` false: a numerical failure
  /// (or a non-finite open-loop effort, named by outcome.non_finite) at outcome.failed_step, the
  /// steps before it complete.
  RunOutcome outcome;
  OpenLoopEquivalent equivalent;
  ActuatorCorrespondence actuators;
  int steps = 0;  ///< complete steps (= outcome.steps_completed)
  /// steps x actuators.variables.size(), row-major: the effort of each actuator in each robot,
  /// NaN where it is not an actuator of that robot.
  std::vector<double> effort_mixed, effort_open;
  std::vector<EffortSummary> summary_mixed, summary_open;  ///< per actuator

  double mixed(int step_index, int actuator) const
  {
    return effort_mixed[static_cast<std::size_t>(step_index) * actuators.variables.size() + static_cast<std::size_t>(actuator)];
  }
  double open(int step_index, int actuator) const
  {
    return effort_open[static_cast<std::size_t>(step_index) * actuators.variables.size() + static_cast<std::size_t>(actuator)];
  }
};

/// Runs every step of `config` (the mixed-loop analysis of `mlrobot run`) and, at each complete
/// step, the inverse dynamics of the open-loop equivalent (computeDynamics on its Model and task)
/// with the step's q, qd, qdd and the configuration's loads and gravity. A mobility failure throws
/// InputError; an unknown name in `options.keep_links` throws InputError naming the file.
CompareResult runComparison(const RunConfig& config, const CompareOptions& options = {});

/// "theta" or "s" and the joint's name, as the tables name variable v.
std::string comparedVariableName(const Model& model, int v);

/// The label of actuator i's correspondence in compare.csv: "same joint", or "loop 'C'" /
/// "loops 'C1', 'C2'" (the cut joints of its loop set).
std::string correspondenceLabel(const CompareResult& result, const Model& model, int actuator);

/// Writes compare.csv (`step,joint,var,correspondence,effort_mixed,effort_open`: one row per step
/// and actuator of either robot, an empty field where the joint is not that robot's actuator) to
/// `path`, through a temporary created beside it exclusively and never through a symlink, renamed
/// over it. Throws OutputError (InputError if its directory cannot be created).
void writeComparisonTable(const CompareResult& result, const RunConfig& config, const std::string& path);

/// The summary printed by `mlrobot compare`: the open-loop equivalent (links kept and dropped,
/// joints driven), how the actuators correspond, and per actuator the peak |effort| with its step
/// and the RMS effort of each robot.
std::string describeComparison(const CompareResult& result, const RunConfig& config);

}  // namespace mixedloop
