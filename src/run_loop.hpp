#pragma once
// The step loop shared by runAnalysis (CSV tables), runInMemory (arrays) and runSweep (many
// variants on one Model): private to mixedloop::io.

#include <mixedloop/io.hpp>
#include <mixedloop/table_values.hpp>

#include <atomic>
#include <string>
#include <vector>

namespace mixedloop {
namespace detail {

/// Bounds of the solver settings of a run (README "Run configurations"): the tolerance is on the
/// scaled residual (translation / L, L the loop's length scale; rotation in radians), so 1e-3 is a
/// thousandth of the loop's size and 0.06 degrees; beyond it the "solution" is the estimates.
constexpr double kMaxSolverTolerance = 1e-3;
constexpr int kMaxSolverIterations = 1000;

/// What one run reads. A sweep variant shares `task` (and usually `model`) with the others and has
/// its own motion and loads; everything else comes from `config`.
struct RunParts {
  const RunConfig& config;
  const Model& model;
  const Actuation& task;
  const std::vector<DrivenMotion>& motion;
  /// The motion in the file's units (RunConfig::motion_in_units), for the driven angles of the
  /// joints table; empty: the table converts `motion`'s radians.
  const std::vector<DrivenMotion>& motion_in_units;
  const std::vector<Load>& loads;
  const Trajectory& trajectory;  ///< the configuration's: when active, it gives the driven state
  explicit RunParts(const RunConfig& c)
      : config(c), model(c.model), task(c.actuation), motion(c.motion), motion_in_units(c.motion_in_units),
        loads(c.loads), trajectory(c.trajectory) {}
  RunParts(const RunConfig& c, const Model& m, const std::vector<DrivenMotion>& mo,
           const std::vector<DrivenMotion>& mo_units, const std::vector<Load>& l)
      : config(c), model(m), task(c.actuation), motion(mo), motion_in_units(mo_units), loads(l),
        trajectory(c.trajectory) {}
};

/// The driven entries of q, qd, qdd on step `step`: from the trajectory when it is active,
/// otherwise position + (step - 1) increment with constant rates (setDrivenState).
void setDrivenStep(const RunParts& run, int step, VectorX& q, VectorX& qd, VectorX& qdd);

/// Where the complete steps go: the numbers of every table, filled once per step by the run loop
/// with the sink's TableValues and checked finite before the sink sees them.
class StepSink {
 public:
  virtual ~StepSink() = default;
  /// The tables the sink takes (their layouts and fill functions).
  virtual const TableValues& values() const = 0;
  /// Called once before step 1, after the mobility check passed.
  virtual void begin() {}
  /// Step `step` is complete: its state in `data` (placements, rates, reactions) and the numbers
  /// of its tables.
  virtual void write(int step, const Data& data, const StepValues& numbers) = 0;
};

/// Cheap checks of a configuration built by hand rather than by the parser (sizes, ids, names,
/// the solver settings' bounds above); throws std::invalid_argument.
void checkRunConfig(const RunConfig& config);

/// How step 1 starts (README "Assembly without estimates"): Newton from the estimates (with the
/// step-1 driven values); when they do not close, or motion.assembly asks for it, or `list` (for
/// `mlrobot check`), the assembly search (findAssemblies); the mobility check at the closed pose.
struct StartPose {
  VectorX q;                       ///< the step-1 start: the estimates, or the branch picked
  bool closed = false;             ///< a pose closed at the step-1 driven values
  bool estimates_closed = false;   ///< Newton from the estimates closed
  LoopClosureResult closure;       ///< Newton from the estimates
  bool searched = false;
  AssemblyResult search;           ///< the branches at the step-1 driven values (when searched)
  int branch = -1;                 ///< the branch step 1 starts on (0-based; -1: none)
  /// Ok unless a closed pose shows an under- or over-determined loop (at the step-1 driven values,
  /// or, when none closes there, at a pose with the loops' driven joints released: `released`).
  MobilityReport mobility;
  bool released = false;
  std::string open_text;  ///< when nothing closed: how far the loops stayed open, and why
  /// A motion.assembly branch that the search did not find (findStart with `list` does not
  /// throw, so that `mlrobot check` still lists what was found).
  std::string assembly_error;
};

/// The start of `run` on `data`; q, qd, qdd are workspaces. Throws InputError for a
/// motion.assembly branch that the search did not find (with `list`: StartPose::assembly_error).
StartPose findStart(const RunParts& run, Data& data, VectorX& q, VectorX& qd, VectorX& qdd, bool list = false);
/// "ok", what is wrong with the mobility (naming the joints that would fix it), or (not closed)
/// that the loops did not close and how far they stayed open.
std::string startText(const RunParts& run, const StartPose& start);

/// Runs every step of `run` on `data` (made for run.model and run.task, any warm start) into
/// `sink`. A mobility failure throws InputError ("FILE: loop ... is under-determined ...");
/// a numerical failure stops the loop and is reported in the outcome: a loop that does not close
/// (within the solver's iteration limit), a dead point or a limit position between two steps, or a step whose results are not all
/// finite (the inputs overflow double precision; RunOutcome::non_finite names the quantity). The
/// sink gets only the steps before it (every one: a sink that writes every output.every-th step
/// picks them, RunConfig::writesStep). `stop` (if given) is
/// read before each step: non-zero stops the loop there (outcome.stop_signal); already set before
/// the first step, the sink is not begun. `steps_done` (if given) is set to the complete steps
/// after each.
RunOutcome runSteps(const RunParts& run, Data& data, VectorX& q, VectorX& qd, VectorX& qdd,
                    StepSink& sink, const std::atomic<int>* stop = nullptr,
                    std::atomic<int>* steps_done = nullptr);

}  // namespace detail
}  // namespace mixedloop
