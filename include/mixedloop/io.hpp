#pragma once
// mixedloop::io, the compiled part of the library: run configurations (JSON schema "mlrobot": 1,
// robots inline or from URDF), the step tables (CSV, tables.hpp), and the step loop that joins
// them. Everything here works in double. Errors in files throw InputError whose message is
// "FILE: element: what".

#include <mixedloop/mixedloop.hpp>
#include <mixedloop/trajectory.hpp>

#include <atomic>
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <vector>

namespace mixedloop {

/// Output that could not be written: a full disk, a file-size limit, a permission, a table name
/// taken by a directory, an output directory in use by another run. The message names the file
/// and gives the system's reason ("out/points.csv: cannot write: No space left on device ...");
/// `error()` is the errno (0 where there is none). `mlrobot` exits 5.
class OutputError : public std::runtime_error {
 public:
  explicit OutputError(const std::string& what, int error = 0) : std::runtime_error(what), error_(error) {}
  int error() const noexcept { return error_; }

 private:
  int error_;
};

/// The step tables. To add one, add its id before Count and a fill function in table_values.cpp.
enum class Table { Joints, Points, Links, Reactions, Solver, Count };
constexpr std::size_t kTableCount = static_cast<std::size_t>(Table::Count);

/// "joints", "points", "links", "reactions", "solver" (the CSV file names without ".csv").
const char* tableName(Table t);
/// The table of that name; throws InputError for another name.
Table tableFromName(const std::string& name);

enum class AngleUnit { Radian, Degree };
enum class OutputFrame { Base, Link };
/// How the step tables are written (output.format): CSV text, or NumPy .npy arrays with their
/// column names, row keys and units in run.json (README "Step tables").
enum class OutputFormat { Csv, Npy };

struct Units {
  std::string length = "m";
  AngleUnit angle = AngleUnit::Radian;
  /// Factor from the file's angle unit to radians.
  double toRadians() const { return angle == AngleUnit::Degree ? 3.14159265358979323846 / 180.0 : 1.0; }
};

/// Everything `mlrobot run` needs, validated: the mechanism, the task (which joints
/// `motion.driven` drives), and what belongs to the run rather than to the mechanism (points of
/// interest, loads, the motion, estimates, output and solver settings).
struct RunConfig {
  std::string path;  ///< the configuration file, as given
  std::string name;
  Units units;
  Model model;
  Actuation actuation;               ///< made for `model` from motion.driven
  std::vector<Point> points;         ///< points of interest (links of `model`)
  std::vector<Load> loads;           ///< constant loads (links of `model`)
  std::vector<DrivenMotion> motion;  ///< radians / lengths, one entry per driven variable
  /// The same as the file gives it: positions and increments of angles in `units.angle` (rates
  /// are rad/s in both). The joints table writes a driven angle from these, so that 60 degrees in
  /// is 60 out (not 59.99999999999999 from the radians). Empty, or an entry that is no longer what
  /// `motion` was read from (edited since): the table converts `motion`'s radians.
  std::vector<DrivenMotion> motion_in_units;
  int steps = 1;
  /// motion.time_step and motion.trajectory; when active, it gives the driven position, rate and
  /// acceleration of every step (`motion` then holds the driven variables with zero values), and
  /// every table has a time column after `step`.
  Trajectory trajectory;
  VectorX q_start;  ///< size nv: step-1 estimates of the unknowns (zero by default)
  /// Per variable: whether motion.estimates gives it (empty: none given). "nearest" measures the
  /// distance over these unknowns only.
  std::vector<char> estimated;
  /// motion.assembly: which closed pose step 1 starts from (README "Assembly without estimates").
  struct Assembly {
    enum class Mode {
      Default,  ///< Newton from the estimates; if they do not close, the branch nearest them
      Nearest,  ///< the branch nearest the estimates, found by the search
      Branch    ///< branch `branch` (1-based) of the search's order
    };
    Mode mode = Mode::Default;
    int branch = 0;
  } assembly;
  SolverSettings solver;
  std::string output_directory = "out";  ///< as given: relative to the current directory
  OutputFrame output_frame = OutputFrame::Base;
  std::vector<Table> output_tables;  ///< the tables written (output.tables), in order; empty: all
  int output_every = 1;              ///< steps 1, 1 + n, 1 + 2n, ... are written (output.every)
  OutputFormat output_format = OutputFormat::Csv;  ///< output.format
  /// The dynamics self-checks (checkDynamics) run on steps 1, 1 + n, 1 + 2n, ... (solver.checks;
  /// 1: every step, 0: none). Unchecked steps have NaN in the solver table's self-check columns
  /// (empty in the CSV).
  int checks = 1;

  /// Whether table t is written (output_tables empty, or naming it).
  bool writes(Table t) const;
  /// Whether step `step` (1-based) is written: (step - 1) is a multiple of output_every.
  bool writesStep(int step) const { return (step - 1) % output_every == 0; }
  /// Whether step `step` (1-based) runs the dynamics self-checks (solver.checks).
  bool checksStep(int step) const { return checks > 0 && (step - 1) % checks == 0; }
};

/// Reads and validates a run configuration. Throws InputError ("FILE: joints[3].dh.a: ...").
RunConfig loadRunConfig(const std::string& path);

/// The same from JSON text; `path` names the file in messages and `base_dir` resolves `robot`.
RunConfig parseRunConfig(const std::string& json_text, const std::string& path,
                         const std::string& base_dir);

/// Reads a URDF robot (links, inertials, joints, URDF+ <loop> and <loop_joint> elements) into a
/// builder whose ground is the URDF's root link. Throws InputError naming the file and element.
ModelBuilder loadUrdfBuilder(const std::string& urdf_path);

/// Reads a URDF robot into a Model. Throws InputError naming the file and element.
Model loadUrdfModel(const std::string& urdf_path);

/// The same two from URDF text; `urdf_path` names the file in messages (nothing is read).
ModelBuilder parseUrdfBuilder(const std::string& urdf_text, const std::string& urdf_path);
Model parseUrdfModel(const std::string& urdf_text, const std::string& urdf_path);

/// The mobility check of DESIGN.md section 2 at the start of the run, at a closed pose: the loops
/// are first closed from the estimates with the step-1 driven values, else by the assembly search
/// (checkStart); the ranks are taken at the pose found. `message` (if given) receives "ok", what
/// is wrong (naming the loops, the numbers of unknowns, the ranks and the joints to drive or
/// release), or, when nothing closed (the report is then Ok: no verdict), how far the loops
/// stayed open. Throws InputError for a motion.assembly branch that the search does not find.
MobilityReport checkStartMobility(const RunConfig& config, std::string* message = nullptr);

/// How step 1 starts (README "Assembly without estimates"): whether a closed pose was found
/// (from the estimates, or by the assembly search), the mobility verdict there (only when
/// closed), and the message: "ok", what is wrong with the mobility, or, when nothing closed, how
/// far the loops stayed open. Throws InputError for a motion.assembly branch that was not found.
struct StartCheck {
  bool closed = false;
  MobilityReport mobility;
  std::string message;
};
StartCheck checkStart(const RunConfig& config);

/// Human-readable topology: tree, loops, driven and unknown variables, mobility (`mlrobot check`).
std::string describeTopology(const RunConfig& config);

/// The extremes of a run's complete steps (every step, whatever output.every writes), from the
/// numbers of its tables: what `mlrobot run` prints at the end.
struct RunSummary {
  /// Per driven variable (Actuation::driven_variables order): the largest |effort| and its step
  /// (0 before any step).
  std::vector<double> peak_effort;
  std::vector<int> peak_effort_step;
  double sigma_min = 0;  ///< the smallest sigma_min / sigma_max over loops and steps (NaN: no loop)
  int sigma_min_step = 0;
  int sigma_min_loop = -1;
  double residual_max = 0;  ///< the largest loop residual (as solver.csv) and its step
  int residual_max_step = 0;
  double wrench_imbalance_max = 0;  ///< the dynamics self-checks' largest values (checked steps only)
  double power_residual_max = 0;
  int steps_checked = 0;  ///< the steps whose self-checks ran (solver.checks)
  double seconds = 0;  ///< wall time of the step loop
};

/// What a run did.
struct RunOutcome {
  int steps_completed = 0;        ///< complete steps written
  LoopClosureResult failure;      ///< status Ok when every step completed
  int failed_step = 0;            ///< the step that failed (0 if none)
  MobilityReport mobility;        ///< the check on step 1 (Ok too when no pose closed: no verdict)
  std::string message;            ///< what went wrong, naming the step and the loop
  /// Non-zero if the run was stopped between two steps by the stop flag (its value: the CLI's
  /// SIGINT / SIGTERM handlers store the signal number); failed_step is then the step not run.
  int stop_signal = 0;
  /// The first result of the failed step that is not finite ("reactions of joint 'j2'"), when the
  /// inputs overflow double precision; empty otherwise (`failure` is then Ok).
  std::string non_finite;
  RunSummary summary;  ///< over the complete steps
  bool ok() const
  {
    return failure.status == SolveStatus::Ok && non_finite.empty() &&
           mobility.kind == MobilityReport::Kind::Ok && stop_signal == 0;
  }
};

/// Runs every step and writes the step tables into `output_directory` (created if missing) as a
/// transaction (StepTables, tables.hpp): the tables are written to temporaries, every table holds
/// the same steps, and they replace the files of the final names at the end, beside `run.json`
/// (status "complete" or "stopped", the steps, why, the version); a second run into the same
/// directory is refused while this one holds its lock.
/// Throws std::invalid_argument for a configuration whose parts do not fit together (a hand-made
/// RunConfig: sizes, a task of another model, names out of range).
/// A mobility failure throws InputError (invalid input) before anything is written; a numerical
/// failure (no closure, a dead point, a result that is not finite) stops the run, keeps the
/// complete steps before it and is reported in the outcome.
/// `stop`, if given, is read between steps (a relaxed load, async-signal-safe to set): non-zero
/// stops the run before the next step as a numerical failure does, with `stop_signal` set to its
/// value; set before the tables are opened, nothing is written. An output that cannot be written
/// throws OutputError once the tables have been cut back to the last step they all hold and put
/// in place as "stopped".
/// `steps_done`, if given, is set (relaxed) to the number of complete steps after each step, for a
/// progress display in another thread.
RunOutcome runAnalysis(const RunConfig& config, const std::string& output_directory,
                       const std::atomic<int>* stop = nullptr, std::atomic<int>* steps_done = nullptr);

/// One line on a run's complete steps (RunOutcome::summary): "10 steps in 0.002 s; peak |effort|
/// 12.5 at 'j1' (step 7); smallest sigma_min 0.142 (loop 'j4', step 3); largest residual 3e-15
/// (step 9); self-checks: wrench 1e-15, power 2e-14". `mlrobot run` prints it at the end.
std::string summaryText(const RunConfig& config, const RunOutcome& outcome);

}  // namespace mixedloop
