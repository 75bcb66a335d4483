#pragma once
// Sweeps: one run configuration, many variants of it (parameter values set at key paths of the
// configuration), run on a pool of threads, every variant's tables stacked.
//
// A parameter is named by the key path of a number in the configuration, as the error messages
// name it: "motion.driven[0].velocity", "loads[1].force[2]", "links[3].mass", "gravity[1]",
// "joints[2].dh.a", "joints[4].origin.xyz[0]". Values are in the configuration's units.
// Parameters of the motion (driven position, increment, velocity, acceleration), of the loads
// (force, moment, point), of gravity and of link masses are set on the parsed configuration: the
// variants share the Model (gravity and masses: a copy per thread). Any other parameter (a
// length, an angle, a centre of mass) changes the mechanism: such a variant is read again from
// the edited configuration, with the same checks as a file.

#include <mixedloop/run_arrays.hpp>

#include <string>
#include <vector>

namespace mixedloop {

/// One swept number: its key path in the configuration and its values.
struct SweepParameter {
  std::string path;
  std::vector<double> values;
};

/// How the parameters' values make variants.
enum class SweepCombination {
  Grid,  ///< every combination (the product of the value counts); the last parameter varies fastest
  Zip    ///< variant i takes value i of every parameter (all parameters have as many values)
};

struct SweepSpec {
  std::vector<SweepParameter> parameters;
  SweepCombination combination = SweepCombination::Grid;
  int threads = 0;           ///< 0: every core (std::thread::hardware_concurrency)
  std::vector<Table> keep;   ///< the tables kept (all when empty)
  /// The number of the first variant in the outcomes' messages: a part of a larger sweep run
  /// elsewhere (a Dask task) names its variants as the whole sweep does. Must be >= 0.
  long long first_variant = 0;
};

/// How one variant ended.
struct VariantOutcome {
  enum class Kind { Ok, Numerical, InvalidInput, Internal };
  Kind kind = Kind::Ok;
  int steps_completed = 0;
  int failed_step = 0;  ///< the step of a numerical failure (0 if none)
  /// What mlrobot would print after "mlrobot: error: ", with the variant: "FILE: variant 12: step
  /// 3: loop ..." (numerical), "variant 12: FILE: links[2].mass: ..." (invalid input).
  std::string message;
  bool ok() const { return kind == Kind::Ok; }
};

/// Every variant's tables, stacked: tables[t].values[(variant * steps + step) * rows * columns + ...]
/// over `steps` steps per variant (the configuration's motion.steps); the steps a variant did not
/// complete are NaN.
struct SweepResult {
  std::vector<std::string> parameter_paths;
  std::vector<double> parameter_values;  ///< variants x parameters, row-major
  std::vector<VariantOutcome> outcomes;  ///< per variant
  int steps = 0;
  std::array<TableArray, kTableCount> tables;  ///< TableArray::steps is variants * steps
  int variants() const { return static_cast<int>(outcomes.size()); }
  const TableArray& table(Table t) const { return tables[static_cast<std::size_t>(t)]; }
};

/// The number of variants `spec` makes. Throws InputError if it has no parameter, a parameter
/// with no value, or (Zip) parameters with different value counts.
std::size_t sweepVariantCount(const SweepSpec& spec);

/// Runs every variant of the configuration at `config_path` (read once). A variant that fails
/// (bad values, a dead point) is reported in its outcome and does not stop the others. Throws
/// InputError for a bad configuration or a path that does not name a number in it.
SweepResult runSweep(const std::string& config_path, const SweepSpec& spec);

/// The same from the configuration's text (`path` names it in messages, `base_dir` resolves
/// `robot`).
SweepResult runSweep(const std::string& json_text, const std::string& path,
                     const std::string& base_dir, const SweepSpec& spec);

/// The summary of a sweep, one row per variant (`mlrobot sweep`'s sweep.csv):
/// `variant`, one column per parameter (its key path), `status` (ok, numerical, invalid input,
/// internal), `steps` (complete), `failed_step` (empty if none), `peak_effort:J` for each driven
/// variable (the largest |effort| over the complete steps; `J.s` for the s of a cylindrical joint),
/// `sigma_min` (the smallest over the loops and steps) and `residual_max`, and `message`. `base`
/// is the configuration swept (it names the driven variables). The reactions and solver tables
/// must have been kept. Written into a temporary `.NAME.tmp-PID` beside `path`, created
/// exclusively and never through a symlink, and renamed into place (a symlink at `path` is
/// replaced, not followed); the temporaries of killed sweeps are removed. Throws OutputError naming
/// the file, with the system's reason, if it cannot be written.
void writeSweepSummary(const SweepResult& result, const RunConfig& base, const std::string& path);

}  // namespace mixedloop
