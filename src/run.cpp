// The step loop (`mlrobot run`) and the topology report (`mlrobot check`).

#include <mixedloop/io.hpp>
#include <mixedloop/run_arrays.hpp>
#include <mixedloop/tables.hpp>
#include <mixedloop/warnings.hpp>

#include "run_loop.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <array>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>

namespace mixedloop {
namespace {

std::string quoted(const std::string& s) { return "'" + s + "'"; }

std::string variableName(const Model& m, int v)
{
  const Variable& var = m.variables[static_cast<std::size_t>(v)];
  const auto& j = m.joints[static_cast<std::size_t>(var.joint)];
  if (j.nq() > 1) return quoted(j.name) + "." + mixedloop::variableName(j.type, var);
  return quoted(j.name);
}

std::string list(const std::vector<std::string>& items)
{
  std::string s;
  for (const auto& i : items) s += (s.empty() ? "" : ", ") + i;
  return s.empty() ? "none" : s;
}

std::string variables(const Model& m, const std::vector<int>& vars)
{
  std::vector<std::string> names;
  for (int v : vars) names.push_back(variableName(m, v));
  return list(names);
}

/// The loops of group g, by the names of their cut joints.
std::string groupLoops(const Model& m, const Actuation& a, int g)
{
  std::vector<std::string> names;
  for (int l : a.groups[static_cast<std::size_t>(g)].loops)
    names.push_back(quoted(m.loops[static_cast<std::size_t>(l)].name));
  return list(names);
}

/// "'j2' (0.71), 'j3' (0.5)": variables with their weights, in the given order.
std::string weighted(const Model& m, const std::vector<int>& vars, const std::vector<double>& w)
{
  std::ostringstream s;
  s.precision(2);
  for (std::size_t i = 0; i < vars.size(); ++i)
    s << (i ? ", " : "") << variableName(m, vars[i]) << " (" << w[i] << ")";
  return s.str();
}

/// "'j2'", "'j2' and 'j4'", "'a', 'b' and 'c'".
std::string conjunction(const Model& m, const std::vector<int>& vars)
{
  std::string s;
  for (std::size_t i = 0; i < vars.size(); ++i)
    s += (i == 0 ? "" : i + 1 == vars.size() ? " and " : ", ") + variableName(m, vars[i]);
  return s;
}

std::string mobilityText(const Model& m, const Actuation& a, const MobilityReport& r)
{
  if (r.kind == MobilityReport::Kind::Ok) return "ok";
  const auto& g = a.groups[static_cast<std::size_t>(r.group)];
  const bool under = r.under_determined || r.kind == MobilityReport::Kind::UnderDetermined;
  const bool over = r.over_determined || r.kind == MobilityReport::Kind::OverDetermined;
  std::ostringstream s;
  s << (g.loops.size() > 1 ? "loops " : "loop ") << groupLoops(m, a, r.group) << " "
    << (under && over ? "is both under-determined and over-determined"
                      : under ? "is under-determined" : "is over-determined")
    << ": " << r.unknowns << " unknowns (" << variables(m, g.unknowns) << "), rank of J_u "
    << r.rank_unknown << ", rank of [J_u J_d] " << r.rank_all << " with " << g.driven.size()
    << " driven (" << variables(m, g.driven) << ")";
  if (over) {
    s << ": the driven motion is constrained by the loop; drive " << (r.rank_all - r.rank_unknown)
      << " fewer of its joints";
    if (!r.release_set.empty())
      s << ", e.g. release " << conjunction(m, r.release_set) << " (the shares of their motion the loop constrains, largest first: "
        << weighted(m, r.would_release, r.would_release_weight) << ")";
  }
  if (under) {
    s << (over ? "; and " : ": ") << "the loop does not determine every unknown; drive "
      << (r.unknowns - r.rank_unknown) << " more of its joints";
    if (!r.drive_set.empty())
      s << ", e.g. " << conjunction(m, r.drive_set) << " (their shares of the free motion, largest first: "
        << weighted(m, r.would_drive, r.would_drive_weight) << ")";
  }
  return s.str();
}

/// Whether the task drives the joint (all its variables are driven together).
bool jointDriven(const Actuation& a, const JointTpl<double>& j)
{
  return j.nq() > 0 && a.isDriven(j.var_first);
}

std::string closureText(const Model& m, const LoopClosureResult& r)
{
  std::ostringstream s;
  s.precision(3);
  if (r) {
    s << "closed in " << r.iterations << " iterations";
  } else {
    s << "loop " << quoted(m.loops[static_cast<std::size_t>(r.loop)].name) << ": "
      << toString(r.status) << " after " << r.iterations << " iterations, residual " << r.residual
      << ", sigma_min/sigma_max " << r.sigma_min;
  }
  return s.str();
}

/// "; steps 1-4 are complete in the tables" after a failure at `step`.
std::string completeText(int step)
{
  return step > 1 ? "; steps 1-" + std::to_string(step - 1) + " are complete in the tables"
                  : std::string("; no step is complete");
}

/// The message of a numerical failure at `step` ("step 3: loop 'base' (cut joint ...): ...").
/// "'j1' = 123.4567891 deg": the driven values of group `group` at its last closed point (where a
/// warm step stopped), in the configuration's units, to 10 digits.
std::string drivenValues(const Model& model, const Actuation& task, const RunConfig& config,
                         const Data& data, int group)
{
  const auto& mg = task.groups[static_cast<std::size_t>(group)];
  const auto& g = data.groups[static_cast<std::size_t>(group)];
  std::ostringstream s;
  s.precision(10);
  for (std::size_t di = 0; di < mg.driven.size(); ++di) {
    const int var = mg.driven[di];
    const bool angle = isAngle(model.variables[static_cast<std::size_t>(var)].kind);
    const double value = g.last_driven.coeff(static_cast<Eigen::Index>(di));
    s << (di > 0 ? ", " : "") << variableName(model, var) << " = "
      << (angle ? value / config.units.toRadians() : value) << " "
      << (angle ? (config.units.angle == AngleUnit::Degree ? "deg" : "rad") : config.units.length);
  }
  return s.str();
}

std::string failureText(const Model& model, const Actuation& task, const RunConfig& config,
                        const Data& data, const LoopClosureResult& res, int step)
{
  const auto& loop = model.loops[static_cast<std::size_t>(res.loop)];
  std::ostringstream s;
  s.precision(3);
  s << "step " << step << ": loop " << quoted(loop.name) << " (cut joint "
    << quoted(model.joints[static_cast<std::size_t>(loop.cut_joint)].name);
  if (task.groups[static_cast<std::size_t>(res.group)].loops.size() > 1)
    s << ", solved with loops " << groupLoops(model, task, res.group);
  s << "): " << toString(res.status);
  if (res.between_steps) {
    // Continuation from step - 1 stopped short of this step's driven values.
    s << (res.status == SolveStatus::DeadPoint ? ": limit position between steps "
                                               : ": the loop stopped closing between steps ")
      << (step - 1) << " and " << step << ", at " << drivenValues(model, task, config, data, res.group)
      << " (sigma_min/sigma_max from " << res.sigma_before << " at step " << (step - 1) << " to "
      << res.sigma_min << "; dead-point tolerance " << config.solver.dead_point_tolerance << ")";
    if (res.status == SolveStatus::DeadPoint)
      s << ": the loop Jacobian loses rank there (a locking position); the driven motion cannot go past it";
    else if (res.too_far)
      s << ": the driven values moved too far in one step to be followed in " << detail::kMaxPieceTries
        << " tries of a substep (use smaller increments)";
    else
      s << ": the corrector did not converge beyond it, residual " << res.residual;
    s << completeText(step);
    return s.str();
  }
  s << " after " << res.iterations << " iterations, residual " << res.residual
    << ", sigma_min/sigma_max " << res.sigma_min << " (dead-point tolerance "
    << config.solver.dead_point_tolerance << ")";
  if (res.status == SolveStatus::DeadPoint)
    s << ": the loop Jacobian lost rank (a locking position)";
  else
    s << ": the loop does not close from here (the links cannot meet, or the estimates are too far)";
  s << completeText(step);
  return s.str();
}

/// "step 7: stopped by signal 15 (Terminated) before the step" for the value of a stop flag.
std::string stopText(int value, int step)
{
  std::string s = "step " + std::to_string(step) + ": stopped ";
  if (value > 0 && value < 65) {
    const char* name = ::strsignal(value);
    s += "by signal " + std::to_string(value) + (name ? std::string(" (") + name + ")" : std::string());
  } else {
    s += "on request (stop flag " + std::to_string(value) + ")";
  }
  return s + " before the step";
}

/// The self-checks of a step that solver.checks skips: NaN, empty in the CSV.
constexpr DynamicsReport kUnchecked{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};

/// joints.csv's number columns: q, qd, qdd (TableValues' joints layout, whose header the table tests check).
constexpr std::size_t kJointsColumns = 3;

/// The driven angles of the joints table from the motion as the file gives it (in units.angle,
/// `to_rad` the factor to radians), over the conversion of the radians the step used: 60 degrees
/// in is 60 out. An entry is used only while it is what `motion` was read from (position and
/// increment times to_rad are motion's, to the bit): a motion edited after reading (a sweep that
/// does not update both, a program, Python) gets the converted radians, never stale values.
void writeDrivenAnglesAsGiven(const Model& model, const std::vector<DrivenMotion>& motion,
                              const std::vector<DrivenMotion>& in_units, double to_rad, int step,
                              StepValues& numbers)
{
  if (in_units.size() != motion.size()) return;
  double* joints = numbers.numbers[static_cast<std::size_t>(Table::Joints)].data();
  for (std::size_t i = 0; i < motion.size(); ++i) {
    const DrivenMotion& m = motion[i];
    const DrivenMotion& g = in_units[i];
    if (g.variable != m.variable || !isAngle(model.variables[static_cast<std::size_t>(m.variable)].kind))
      continue;
    if (g.position * to_rad != m.position || g.increment * to_rad != m.increment) continue;
    joints[static_cast<std::size_t>(m.variable) * kJointsColumns] = g.position + double(step - 1) * g.increment;
  }
}

/// RunSummary, step by step, from the numbers of the tables (sized once: nothing is allocated
/// per step).
class SummaryAccumulator {
 public:
  SummaryAccumulator(const Model& model, const Actuation& task, const TableValues& tables, RunSummary& s)
      : s_(s), reactions_columns_(tables.layout(Table::Reactions).columns()),
        solver_rows_(tables.layout(Table::Solver).rows()), solver_columns_(tables.layout(Table::Solver).columns()),
        loops_(model.nloops())
  {
    s_ = RunSummary{};
    s_.peak_effort.assign(task.driven_variables.size(), 0.0);
    s_.peak_effort_step.assign(task.driven_variables.size(), 0);
    for (int v : task.driven_variables) cells_.push_back(effortCell(model, v));
    s_.sigma_min = loops_ > 0 ? std::numeric_limits<double>::infinity() : std::numeric_limits<double>::quiet_NaN();
  }

  void add(int step, const StepValues& numbers)
  {
    const double* r = numbers.of(Table::Reactions);
    for (std::size_t i = 0; i < cells_.size(); ++i) {
      const double e = std::abs(r[static_cast<std::size_t>(cells_[i].first * reactions_columns_ + cells_[i].second)]);
      if (e > s_.peak_effort[i] || s_.peak_effort_step[i] == 0) {
        s_.peak_effort[i] = e;
        s_.peak_effort_step[i] = step;
      }
    }
    const double* sv = numbers.of(Table::Solver);
    for (int row = 0; row < solver_rows_; ++row) {
      const double* x = sv + static_cast<std::size_t>(row * solver_columns_);
      if (loops_ > 0) {
        if (x[kSolverSigmaMin] < s_.sigma_min) {
          s_.sigma_min = x[kSolverSigmaMin];
          s_.sigma_min_step = step;
          s_.sigma_min_loop = row;
        }
        if (x[kSolverResidual] > s_.residual_max || s_.residual_max_step == 0) {
          s_.residual_max = x[kSolverResidual];
          s_.residual_max_step = step;
        }
      }
      if (!numbers.checked) continue;
      s_.wrench_imbalance_max = std::max(s_.wrench_imbalance_max, x[kSolverWrenchImbalance]);
      s_.power_residual_max = std::max(s_.power_residual_max, x[kSolverPowerResidual]);
    }
    if (numbers.checked) ++s_.steps_checked;
  }

 private:
  RunSummary& s_;
  int reactions_columns_, solver_rows_, solver_columns_, loops_;
  std::vector<std::pair<int, int>> cells_;
};

/// The driven angles of the joints table from the trajectory, in units.angle as it gives them.
void writeTrajectoryAngles(const Model& model, const Trajectory& trajectory, int step, StepValues& numbers)
{
  double* joints = numbers.numbers[static_cast<std::size_t>(Table::Joints)].data();
  const double t = trajectory.timeOf(step);
  for (const PiecewisePolynomial& p : trajectory.driven) {
    if (model.variables[static_cast<std::size_t>(p.variable)].kind != VariableKind::Theta) continue;
    double x = 0, xd = 0, xdd = 0;
    p.evaluate(t, x, xd, xdd);
    joints[static_cast<std::size_t>(p.variable) * kJointsColumns] = x;
  }
}

}  // namespace

namespace detail {

void setDrivenStep(const RunParts& run, int step, VectorX& q, VectorX& qd, VectorX& qdd)
{
  if (!run.trajectory.active()) {
    setDrivenState(run.motion, step, q, qd, qdd);
    return;
  }
  const double t = run.trajectory.timeOf(step);
  for (const PiecewisePolynomial& p : run.trajectory.driven) {
    double x = 0, xd = 0, xdd = 0;
    p.evaluate(t, x, xd, xdd);
    q[p.variable] = x * p.scale;
    qd[p.variable] = xd * p.scale;
    qdd[p.variable] = xdd * p.scale;
  }
}

}  // namespace detail

std::string summaryText(const RunConfig& config, const RunOutcome& outcome)
{
  const RunSummary& s = outcome.summary;
  std::ostringstream m;
  m.precision(4);
  m << outcome.steps_completed << (outcome.steps_completed == 1 ? " step" : " steps") << " in " << s.seconds << " s";
  if (outcome.steps_completed == 0) return m.str();
  const Model& model = config.model;
  const auto& driven = config.actuation.driven_variables;
  std::size_t peak = 0;
  for (std::size_t i = 1; i < driven.size(); ++i)
    if (s.peak_effort[i] > s.peak_effort[peak]) peak = i;
  if (!driven.empty())
    m << "; peak |effort| " << s.peak_effort[peak] << " at " << variableName(model, driven[peak]) << " (step "
      << s.peak_effort_step[peak] << ")";
  if (s.sigma_min_loop >= 0)
    m << "; smallest sigma_min " << s.sigma_min << " (loop "
      << quoted(model.loops[static_cast<std::size_t>(s.sigma_min_loop)].name) << ", step " << s.sigma_min_step
      << "); largest residual " << s.residual_max << " (step " << s.residual_max_step << ")";
  if (s.steps_checked == 0) return m.str() + "; self-checks: off (solver.checks)";
  m << "; self-checks: wrench " << s.wrench_imbalance_max << ", power " << s.power_residual_max;
  if (s.steps_checked < outcome.steps_completed)
    m << " (on " << s.steps_checked << " of the steps: solver.checks " << config.checks << ")";
  return m.str();
}

bool RunConfig::writes(Table t) const
{
  return output_tables.empty() || std::find(output_tables.begin(), output_tables.end(), t) != output_tables.end();
}

namespace detail {

void checkRunConfig(const RunConfig& config)
{
  const SolverSettings& s = config.solver;
  if (!(s.tolerance > 0 && s.tolerance <= kMaxSolverTolerance))
    throw std::invalid_argument("RunConfig::solver.tolerance: expected a number in (0, " +
                                std::to_string(kMaxSolverTolerance) + "], got " + std::to_string(s.tolerance));
  if (s.max_iterations < 1 || s.max_iterations > kMaxSolverIterations)
    throw std::invalid_argument("RunConfig::solver.max_iterations: expected 1 to " +
                                std::to_string(kMaxSolverIterations) + ", got " + std::to_string(s.max_iterations));
  if (!(s.dead_point_tolerance > 0 && s.dead_point_tolerance < 1))
    throw std::invalid_argument("RunConfig::solver.dead_point_tolerance: expected a number in (0, 1), got " +
                                std::to_string(s.dead_point_tolerance));
  const int nv = config.model.nv();
  if (config.actuation.model_id != config.model.id)
    throw std::invalid_argument("RunConfig::actuation: the task was made for another Model");
  if (config.q_start.size() != nv)
    throw std::invalid_argument("RunConfig::q_start: expected size " + std::to_string(nv) +
                                ", got " + std::to_string(config.q_start.size()));
  if (!config.estimated.empty() && config.estimated.size() != static_cast<std::size_t>(nv))
    throw std::invalid_argument("RunConfig::estimated: expected size " + std::to_string(nv) + " or 0, got " +
                                std::to_string(config.estimated.size()));
  if (config.assembly.mode == RunConfig::Assembly::Mode::Branch && config.assembly.branch < 1)
    throw std::invalid_argument("RunConfig::assembly.branch: expected a branch number from 1, got " +
                                std::to_string(config.assembly.branch));
  for (const auto& m : config.motion)
    if (m.variable < 0 || m.variable >= nv || !config.actuation.isDriven(m.variable))
      throw std::invalid_argument("RunConfig::motion: variable " + std::to_string(m.variable) +
                                  " is not a driven variable of the task");
  if (!config.motion_in_units.empty()) {
    bool same = config.motion_in_units.size() == config.motion.size();
    for (std::size_t i = 0; same && i < config.motion.size(); ++i)
      same = config.motion_in_units[i].variable == config.motion[i].variable;
    if (!same)
      throw std::invalid_argument("RunConfig::motion_in_units: expected the variables of RunConfig::motion, in its order");
  }
  if (config.trajectory.active()) {
    const Trajectory& t = config.trajectory;
    bool same = t.driven.size() == config.motion.size() && std::isfinite(t.time_step) && std::isfinite(t.start_time);
    for (std::size_t i = 0; same && i < t.driven.size(); ++i) {
      const PiecewisePolynomial& p = t.driven[i];
      same = p.variable == config.motion[i].variable && p.breaks.size() >= 2 &&
             p.coefficients.size() + 1 == p.breaks.size() &&
             t.timeOf(config.steps) <= p.end() + 1e-9 * t.time_step && p.start() <= t.start_time;
      for (const auto& c : p.coefficients) same = same && !c.empty();
    }
    if (!same)
      throw std::invalid_argument("RunConfig::trajectory: expected one polynomial per entry of RunConfig::motion, in "
                                  "its order, each covering steps 1 to RunConfig::steps");
  }
  if (config.checks < 0)
    throw std::invalid_argument("RunConfig::checks: expected 0 (no self-checks) or more, got " + std::to_string(config.checks));
  if (config.output_format != OutputFormat::Csv && config.output_format != OutputFormat::Npy)
    throw std::invalid_argument("RunConfig::output_format: not a format");
  if (config.output_every < 1)
    throw std::invalid_argument("RunConfig::output_every: expected at least 1, got " + std::to_string(config.output_every));
  for (std::size_t i = 0; i < config.output_tables.size(); ++i)
    if (static_cast<std::size_t>(config.output_tables[i]) >= kTableCount ||
        std::count(config.output_tables.begin(), config.output_tables.end(), config.output_tables[i]) != 1)
      throw std::invalid_argument("RunConfig::output_tables: entry " + std::to_string(i) +
                                  " is not a table, or a table named twice");
  checkPoints(config.model, config.points);
  checkLoads(config.model, config.loads);
}

namespace {

constexpr double kPi = 3.14159265358979323846;

/// A pose counts as closed for the mobility verdict and the assembly search when every group's
/// scaled residual is within the larger of solver.tolerance and this, whatever the closure's
/// status: an under-determined loop (sigma_min 0) or a dead point still closes, and its verdict
/// needs the pose.
constexpr double kClosedResidual = 1e-9;

bool closedByResidual(const Actuation& task, const Data& data, const VectorX& q, double bound)
{
  int loop = -1;
  double residual = 0;
  return q.allFinite() && detail::largestGroupResidual(task, data, loop, residual) <= bound;
}

AssemblyOptions assemblyOptions() 
{
  AssemblyOptions o;
  o.residual_bound = kClosedResidual;
  return o;
}

/// The branch nearest `estimates`, over the unknowns the file estimates (all, from the default
/// estimates 0, when it estimates none); ties go to the lower branch.
int nearestBranch(const RunParts& run, const AssemblyResult& search, const VectorX& estimates)
{
  std::vector<char> use = run.config.estimated;
  bool any = false;
  for (int v : run.task.unknown_variables) any = any || (!use.empty() && use[static_cast<std::size_t>(v)]);
  if (!any) use.clear();
  int best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < search.poses.size(); ++i) {
    const double d = assemblyDistance(run.model, run.task, search.poses[i].q, estimates, use);
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

/// "no assembled pose at the step-1 driven values: 65 starts ..., the closest stayed open by ...".
std::string openText(const Model& m, const AssemblyResult& a, const char* where)
{
  std::ostringstream s;
  s.precision(3);
  s << "no assembled pose " << where << ": " << a.starts << " starts (the estimates and " << (a.starts - 1)
    << " sampled), the closest stayed open by " << a.closest_residual;
  if (a.closest_loop >= 0) s << " at loop " << quoted(m.loops[static_cast<std::size_t>(a.closest_loop)].name);
  s << " (scaled residual " << a.closest_scaled << ")";
  return s.str();
}

/// "'j1' 95.2 deg, 's' 0.5 m": the values of `vars` at q in the file's units.
std::string valuesText(const RunParts& run, const VectorX& q, const std::vector<int>& vars)
{
  const Model& m = run.model;
  const double to_rad = run.config.units.toRadians();
  std::ostringstream s;
  s.precision(10);
  for (std::size_t i = 0; i < vars.size(); ++i) {
    const int v = vars[i];
    const bool angle = isAngle(m.variables[static_cast<std::size_t>(v)].kind);
    s << (i ? ", " : "") << variableName(m, v) << " " << (angle ? q[v] / to_rad : q[v]) << " "
      << (angle ? (run.config.units.angle == AngleUnit::Degree ? "deg" : "rad") : run.config.units.length);
  }
  return s.str();
}

/// Nothing closed at the step-1 driven values: the loops again with the driven joints that lie in
/// loops released. A pose found there either shows a mobility fault (a verdict at a closed pose:
/// an over-determined loop rarely closes at given driven values) or shows that the driven values
/// are out of the mechanism's range; none found: the links cannot meet.
void analyzeReleased(const RunParts& run, const VectorX& estimates, detail::StartPose& sp)
{
  const Model& m = run.model;
  std::vector<char> in_loop(static_cast<std::size_t>(m.nv()), 0);
  for (const auto& l : m.loops)
    for (int v : l.variables) in_loop[static_cast<std::size_t>(v)] = 1;
  std::vector<std::string> kept;
  std::vector<int> released;
  for (int v : run.task.driven_variables) {
    const auto& j = m.joints[static_cast<std::size_t>(m.variables[static_cast<std::size_t>(v)].joint)];
    if (in_loop[static_cast<std::size_t>(v)])
      released.push_back(v);
    else if (kept.empty() || kept.back() != j.name) {
      kept.push_back(j.name);
    }
  }
  if (released.empty()) {
    sp.open_text += ": no driven joint is in a loop, so the links cannot meet";
    return;
  }
  const Actuation free = makeActuation(m, kept);
  Data data(m, free);
  const AssemblyResult a = findAssemblies(m, free, data, estimates, run.config.solver, assemblyOptions());
  if (a.poses.empty()) {
    sp.open_text += "; " + openText(m, a, "with the driven joints of the loops released either") +
                    ": the links cannot meet";
    return;
  }
  const VectorX& pose = a.poses.front().q;
  const MobilityReport r = checkMobility(m, run.task, pose);
  if (!r) {
    sp.mobility = r;
    sp.released = true;
    return;
  }
  sp.open_text += "; with the driven joints of the loops released they close (e.g. at " +
                  valuesText(run, pose, released) + "): the step-1 driven values are outside the mechanism's range";
}

}  // namespace

StartPose findStart(const RunParts& run, Data& data, VectorX& q, VectorX& qd, VectorX& qdd, bool list)
{
  const Model& model = run.model;
  const Actuation& task = run.task;
  const RunConfig& config = run.config;
  const double bound = std::max(config.solver.tolerance, kClosedResidual);
  StartPose sp;
  q = config.q_start;
  qd.setZero();
  qdd.setZero();
  setDrivenStep(run, 1, q, qd, qdd);
  const VectorX estimates = q;
  sp.q = estimates;
  resetWarmStart(data);
  sp.closure = solveLoopClosure(model, task, data, q, config.solver);
  sp.estimates_closed = closedByResidual(task, data, q, bound);
  using Mode = RunConfig::Assembly::Mode;
  const Mode mode = config.assembly.mode;
  if (sp.estimates_closed) {
    // The ranks where the closure ended: at the estimates themselves an over-constrained loop (a
    // Bennett linkage, say) has more rank than at closure and would be misreported.
    sp.closed = true;
    sp.mobility = checkMobility(model, task, q);
    if (!sp.mobility || (mode == Mode::Default && !list) || task.nu() == 0) return sp;
  }
  sp.search = findAssemblies(model, task, data, estimates, config.solver, assemblyOptions());
  sp.searched = true;
  if (!sp.estimates_closed) {
    if (sp.search.poses.empty()) {
      sp.open_text = openText(model, sp.search, "at the step-1 driven values");
      analyzeReleased(run, estimates, sp);
      return sp;
    }
    sp.closed = true;
    sp.mobility = checkMobility(model, task, sp.search.poses.front().q);
    if (!sp.mobility) return sp;
  }
  const int found = static_cast<int>(sp.search.poses.size());
  if (mode == Mode::Branch) {
    if (config.assembly.branch > found) {
      sp.assembly_error = config.path + ": motion.assembly: branch " + std::to_string(config.assembly.branch) +
                          " asked for, but the assembly search found " + std::to_string(found) +
                          (found == 1 ? " branch" : " branches") + " at the step-1 driven values (1 to " +
                          std::to_string(found) + "; mlrobot check lists them)";
      if (!list) throw InputError(sp.assembly_error);
      return sp;
    }
    sp.branch = config.assembly.branch - 1;
  } else if (mode == Mode::Nearest || !sp.estimates_closed) {
    sp.branch = nearestBranch(run, sp.search, estimates);
  } else {
    // The estimates' own closure (the run starts from the estimates, as without a search): the
    // branch it reached, for the listing.
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < found; ++i) {
      const double d = assemblyDistance(model, task, sp.search.poses[static_cast<std::size_t>(i)].q, q);
      if (d < best) {
        best = d;
        sp.branch = i;
      }
    }
    return sp;
  }
  sp.q = sp.search.poses[static_cast<std::size_t>(sp.branch)].q;
  // An estimated angle keeps the turn of its estimate (the branch is wrapped to [-pi, pi)), so
  // that the tables are those of a run from estimates near the branch.
  for (int v : task.unknown_variables)
    if (!config.estimated.empty() && config.estimated[static_cast<std::size_t>(v)] &&
        model.variables[static_cast<std::size_t>(v)].kind == VariableKind::Theta)
      sp.q[v] += 2 * kPi * std::round((estimates[v] - sp.q[v]) / (2 * kPi));
  return sp;
}

std::string startText(const RunParts& run, const StartPose& sp)
{
  if (!sp.mobility) {
    std::string t = mobilityText(run.model, run.task, sp.mobility);
    if (sp.released) {
      std::ostringstream m;
      m.precision(3);
      m << " (found where the loops close with their driven joints released; at the step-1 driven values none of "
        << sp.search.starts << " starts closed them: the closest stayed open by " << sp.search.closest_residual;
      if (sp.search.closest_loop >= 0)
        m << " at loop " << quoted(run.model.loops[static_cast<std::size_t>(sp.search.closest_loop)].name);
      t += m.str() + ")";
    }
    return t;
  }
  if (!sp.closed) return "no verdict: the loops did not close on step 1; " + sp.open_text;
  return "ok";
}

/// Warnings for the idle spins whose part needs a moment about its line at pose q: two balls carry
/// none, so that the hold supplies it (README "Idle freedoms"): a link whose centre of mass is
/// off the line or that has a moment of inertia about it, a load with a moment about it.
void warnUnbalancedSpins(const RunConfig& config, const VectorX& q)
{
  const Model& m = config.model;
  Data d(m);
  updatePlacements(m, d, q);
  for (const auto& g : config.actuation.groups)
    for (const IdleSpin& spin : g.idle_spins) {
      const Vector3 a = d.oMj[static_cast<std::size_t>(spin.joint)].translation();
      const Vector3 b = d.oMj[static_cast<std::size_t>(spin.other_joint)].translation();
      const double len = (b - a).norm();
      if (!(len > 0)) continue;
      const Vector3 u = (b - a) / len;
      std::vector<std::string> why;
      for (int l : spin.links) {
        const auto& link = m.links[static_cast<std::size_t>(l)];
        const Inertia& in = link.inertia;
        if (!(in.mass > 0)) continue;
        const Transform& f = d.oMi[static_cast<std::size_t>(l)];
        const double off = (f * in.com - a).cross(u).norm();
        const double axial = u.dot(f.linear() * in.inertia * f.linear().transpose() * u);
        std::ostringstream s;
        if (off > 1e-9 * len) s << "the centre of mass of " << quoted(link.name) << " is " << off << " off it";
        if (axial > 1e-9 * std::max(in.inertia.trace(), in.mass * len * len))
          s << (off > 1e-9 * len ? ", and " : "") << quoted(link.name) << " has a moment of inertia " << axial
            << " about it";
        if (!s.str().empty()) why.push_back(s.str());
      }
      for (std::size_t k = 0; k < config.loads.size(); ++k) {
        const Load& load = config.loads[k];
        if (std::find(spin.links.begin(), spin.links.end(), load.link) == spin.links.end()) continue;
        const Transform& f = d.oMi[static_cast<std::size_t>(load.link)];
        const Matrix3 r = load.in_link_frame ? f.linear() : Matrix3(Matrix3::Identity());
        const double moment = u.dot((f * load.point - a).cross(r * load.force) + r * load.moment);
        const double size = (r * load.force).norm() * len + load.moment.norm();
        if (std::abs(moment) > 1e-9 * std::max(size, 1e-300))
          why.push_back("load " + std::to_string(k + 1) + " has a moment " + std::to_string(moment) + " about it");
      }
      if (why.empty()) continue;
      std::string names;
      for (int l : spin.links) names += (names.empty() ? "" : ", ") + quoted(m.links[static_cast<std::size_t>(l)].name);
      std::string reasons;
      for (const auto& w : why) reasons += (reasons.empty() ? "" : "; ") + w;
      detail::warn(config.path + ": " + names + " spins idly about the line through spherical joints " +
                   quoted(m.joints[static_cast<std::size_t>(spin.joint)].name) + " and " +
                   quoted(m.joints[static_cast<std::size_t>(spin.other_joint)].name) + ", which carry no moment about it, but " +
                   reasons + " (at step 1): the hold on the spin supplies that moment, and the reactions show it as "
                   "the effort of a passive ball (README \"Idle freedoms\")");
    }
}

RunOutcome runSteps(const RunParts& run, Data& data, VectorX& q, VectorX& qd, VectorX& qdd,
                    StepSink& sink, const std::atomic<int>* stop, std::atomic<int>* steps_done)
{
  const Model& model = run.model;
  const Actuation& task = run.task;
  const RunConfig& config = run.config;
  RunOutcome outcome;
  const StartPose first = findStart(run, data, q, qd, qdd);
  outcome.mobility = first.mobility;
  if (!outcome.mobility) throw InputError(config.path + ": " + startText(run, first));
  warnUnbalancedSpins(config, first.q);
  if (const int s = stop ? stop->load(std::memory_order_relaxed) : 0) {  // nothing begun, nothing written
    outcome.stop_signal = s;
    outcome.failed_step = 1;
    outcome.message = stopText(outcome.stop_signal, 1) + "; nothing was written";
    return outcome;
  }
  sink.begin();
  const TableValues& tables = sink.values();
  StepValues numbers = tables.makeStepValues();
  SummaryAccumulator summary(model, task, tables, outcome.summary);
  const auto start = std::chrono::steady_clock::now();
  // Step 1 from the estimates, as the start's closure did, or from the branch picked.
  resetWarmStart(data);
  q = first.q;
  for (int step = 1; step <= config.steps; ++step) {
    if (stop) {
      const int s = stop->load(std::memory_order_relaxed);
      if (s != 0) {
        outcome.stop_signal = s;
        outcome.failed_step = step;
        outcome.message = stopText(s, step) + completeText(step);
        break;
      }
    }
    setDrivenStep(run, step, q, qd, qdd);
    LoopClosureResult res = analyzeKinematics(model, task, data, q, qd, qdd, config.solver);
    if (!res) {
      outcome.failure = res;
      outcome.failed_step = step;
      outcome.message = failureText(model, task, config, data, res, step);
      if (step == 1 && !first.closed) {
        // No pose closed, by Newton from the estimates or by the search: how far the loops stayed
        // open, not why Newton from the estimates stopped (a singular zero pose is no dead point).
        const auto& loop = model.loops[static_cast<std::size_t>(res.loop)];
        std::ostringstream m;
        m.precision(3);
        m << "step 1: loop " << quoted(loop.name) << " (cut joint "
          << quoted(model.joints[static_cast<std::size_t>(loop.cut_joint)].name) << "): no convergence: "
          << first.open_text << " (Newton from the estimates: " << toString(res.status) << " after "
          << res.iterations << " iterations, residual " << res.residual << ", sigma_min/sigma_max " << res.sigma_min
          << ")" << completeText(step);
        outcome.message = m.str();
      }
      break;
    }
    computeDynamics(model, task, data, run.loads);
    if (config.writes(Table::Reactions)) computeReactionFreedoms(model, task, data);
    numbers.checked = config.checksStep(step);
    const DynamicsReport dynamics = numbers.checked ? checkDynamics(model, task, data, qd, run.loads) : kUnchecked;
    tables.fillStep(data, q, qd, qdd, dynamics, numbers);
    if (run.trajectory.active())
      writeTrajectoryAngles(model, run.trajectory, step, numbers);
    else
      writeDrivenAnglesAsGiven(model, run.motion, run.motion_in_units, config.units.toRadians(), step, numbers);
    const std::string bad = tables.firstNonFinite(numbers);
    if (!bad.empty()) {
      outcome.failed_step = step;
      outcome.non_finite = bad;
      outcome.message = "step " + std::to_string(step) + ": " + bad +
                        ": not finite (the inputs overflow double precision)" + completeText(step);
      break;
    }
    sink.write(step, data, numbers);
    summary.add(step, numbers);
    outcome.steps_completed = step;
    if (steps_done) steps_done->store(step, std::memory_order_relaxed);
  }
  outcome.summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return outcome;
}

}  // namespace detail

namespace {

/// The table files (CSV or .npy) as a sink.
class FileSink : public detail::StepSink {
 public:
  FileSink(const RunConfig& c, const std::string& dir)
      : config_(c), tables_(c.model, c.points, c.units, c.output_frame), dir_(dir)
  {
    tables_.setSource(c.path);
    tables_.select(c.output_tables, c.output_every);
    tables_.setFormat(c.output_format);
    if (c.trajectory.active()) tables_.setTime(c.trajectory.start_time, c.trajectory.time_step);
  }
  const TableValues& values() const override { return tables_.values(); }
  void begin() override { tables_.open(dir_); }
  void write(int step, const Data&, const StepValues& numbers) override
  {
    if (config_.writesStep(step)) tables_.writeStep(step, numbers);
  }
  /// Ends the transaction: complete, or stopped at the outcome's step and why.
  void end(const RunOutcome& outcome)
  {
    if (outcome.ok())
      tables_.close();
    else
      tables_.stop(outcome.failed_step, outcome.message);
  }

 private:
  const RunConfig& config_;
  StepTables tables_;
  std::string dir_;
};

/// The tables in memory as a sink.
class ArraySink : public detail::StepSink {
 public:
  ArraySink(const RunConfig& c, const std::vector<Table>& keep, RunArrays& out)
      : config_(c), values_(c.model, c.points, c.units, c.output_frame), out_(out)
  {
    for (std::size_t t = 0; t < kTableCount; ++t) {
      TableArray& a = out_.tables[t];
      a.layout = values_.layout(static_cast<Table>(t));
      a.every = c.output_every;
      a.start_time = c.trajectory.start_time;
      a.time_step = c.trajectory.time_step;
      kept_[t] = keep.empty() ? c.writes(static_cast<Table>(t))
                              : std::find(keep.begin(), keep.end(), static_cast<Table>(t)) != keep.end();
      const int written = (c.steps - 1) / c.output_every + 1;
      if (kept_[t]) a.values.reserve(static_cast<std::size_t>(a.layout.size()) * static_cast<std::size_t>(written));
    }
  }
  const TableValues& values() const override { return values_; }
  void write(int step, const Data&, const StepValues& numbers) override
  {
    if (!config_.writesStep(step)) return;
    for (std::size_t t = 0; t < kTableCount; ++t) {
      if (!kept_[t]) continue;
      TableArray& a = out_.tables[t];
      a.values.insert(a.values.end(), numbers.numbers[t].begin(), numbers.numbers[t].end());
      ++a.steps;
    }
  }

 private:
  const RunConfig& config_;
  TableValues values_;
  RunArrays& out_;
  std::array<bool, kTableCount> kept_{};
};

}  // namespace

MobilityReport checkStartMobility(const RunConfig& config, std::string* message)
{
  detail::checkRunConfig(config);
  Data data(config.model, config.actuation);
  const int nv = config.model.nv();
  VectorX q(nv), qd(nv), qdd(nv);
  const detail::RunParts run(config);
  const detail::StartPose sp = detail::findStart(run, data, q, qd, qdd);
  if (message) *message = detail::startText(run, sp);
  return sp.mobility;
}

StartCheck checkStart(const RunConfig& config)
{
  detail::checkRunConfig(config);
  Data data(config.model, config.actuation);
  const int nv = config.model.nv();
  VectorX q(nv), qd(nv), qdd(nv);
  const detail::RunParts run(config);
  const detail::StartPose sp = detail::findStart(run, data, q, qd, qdd, true);
  if (!sp.assembly_error.empty()) throw InputError(sp.assembly_error);
  return {sp.closed, sp.mobility, detail::startText(run, sp)};
}

RunOutcome runAnalysis(const RunConfig& config, const std::string& output_directory,
                       const std::atomic<int>* stop, std::atomic<int>* steps_done)
{
  detail::checkRunConfig(config);
  Data data(config.model, config.actuation);
  const int nv = config.model.nv();
  VectorX q(nv), qd(nv), qdd(nv);
  FileSink sink(config, output_directory);
  const RunOutcome outcome = detail::runSteps(detail::RunParts(config), data, q, qd, qdd, sink, stop, steps_done);
  sink.end(outcome);
  return outcome;
}

RunArrays runInMemory(const RunConfig& config, const std::vector<Table>& keep)
{
  detail::checkRunConfig(config);
  Data data(config.model, config.actuation);
  const int nv = config.model.nv();
  VectorX q(nv), qd(nv), qdd(nv);
  RunArrays out;
  ArraySink sink(config, keep, out);
  out.outcome = detail::runSteps(detail::RunParts(config), data, q, qd, qdd, sink);
  return out;
}

namespace {

/// The branches of `mlrobot check`, one a line, with the one step 1 starts on marked.
std::string assemblyText(const detail::RunParts& run, const detail::StartPose& sp)
{
  const auto& poses = sp.search.poses;
  std::ostringstream s;
  s << "assembly at step 1: " << poses.size() << (poses.size() == 1 ? " branch" : " branches") << " from "
    << sp.search.starts << " starts (the estimates and " << (sp.search.starts - 1) << " sampled)";
  if (poses.empty()) return s.str() + "\n";
  s << ", unknowns in the file's units:\n";
  using Mode = RunConfig::Assembly::Mode;
  const Mode mode = run.config.assembly.mode;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    std::ostringstream sigma;
    sigma.precision(3);
    sigma << poses[i].sigma_min;
    s << "  branch " << (i + 1) << ": " << detail::valuesText(run, poses[i].q, run.task.unknown_variables)
      << " (sigma_min/sigma_max " << sigma.str() << ")";
    if (static_cast<int>(i) == sp.branch)
      s << (mode == Mode::Branch               ? "  <- step 1 (motion.assembly)"
            : mode == Mode::Nearest            ? "  <- step 1 (motion.assembly \"nearest\": nearest the estimates)"
            : sp.estimates_closed              ? "  <- step 1 (the estimates close here)"
                                               : "  <- step 1 (nearest the estimates, which do not close)");
    s << "\n";
  }
  if (!sp.assembly_error.empty()) s << "  " << sp.assembly_error << "\n";
  return s.str();
}

/// The task's idle spins (IdleSpin), one a line after their count; nothing when there are none.
std::string idleSpinsText(const Model& m, const Actuation& a)
{
  std::vector<const IdleSpin*> spins;
  for (const auto& g : a.groups)
    for (const auto& spin : g.idle_spins) spins.push_back(&spin);
  if (spins.empty()) return "";
  std::ostringstream s;
  s << "idle spins: " << spins.size()
    << " (free spins that move nothing else; each held at its start value with zero rate)\n";
  for (const IdleSpin* spin : spins) {
    std::vector<std::string> links;
    for (int l : spin->links) links.push_back(quoted(m.links[static_cast<std::size_t>(l)].name));
    s << "  " << list(links) << " about the line through spherical joints "
      << quoted(m.joints[static_cast<std::size_t>(spin->joint)].name) << " and "
      << quoted(m.joints[static_cast<std::size_t>(spin->other_joint)].name) << " (held across "
      << quoted(m.joints[static_cast<std::size_t>(spin->joint)].name) << ")\n";
  }
  return s.str();
}

}  // namespace

std::string describeTopology(const RunConfig& config)
{
  const Model& m = config.model;
  const Actuation& a = config.actuation;
  detail::checkRunConfig(config);
  std::ostringstream s;
  s << "robot: " << (m.name.empty() ? config.path : m.name) << "\n";
  {
    std::vector<std::string> names;
    for (int l = 1; l < m.nlinks(); ++l) names.push_back(quoted(m.links[static_cast<std::size_t>(l)].name));
    s << "links: " << (m.nlinks() - 1) << " and the ground " << quoted(m.links[0].name) << " ("
      << list(names) << ")\n";
  }
  s << "tree:\n";
  for (int j : m.tree_order) {
    const auto& jt = m.joints[static_cast<std::size_t>(j)];
    s << "  " << quoted(m.links[static_cast<std::size_t>(jt.parent)].name) << " -> "
      << quoted(m.links[static_cast<std::size_t>(jt.child)].name) << "  joint " << quoted(jt.name)
      << " (" << toString(jt.type) << (jointDriven(a, jt) ? ", driven" : "") << ")\n";
  }
  s << "loops: " << m.loops.size() << "\n";
  for (std::size_t l = 0; l < m.loops.size(); ++l) {
    const auto& loop = m.loops[l];
    std::vector<std::string> joints;
    for (int j : loop.joints) joints.push_back(quoted(m.joints[static_cast<std::size_t>(j)].name));
    const auto& cut = m.joints[static_cast<std::size_t>(loop.cut_joint)];
    s << "  loop " << quoted(loop.name) << ": cut joint " << quoted(cut.name) << " ("
      << quoted(m.links[static_cast<std::size_t>(cut.parent)].name) << " -> "
      << quoted(m.links[static_cast<std::size_t>(cut.child)].name) << "), joints " << list(joints)
      << ", unknowns " << variables(m, [&] {
           std::vector<int> u;
           for (int v : loop.variables)
             if (!a.isDriven(v)) u.push_back(v);
           return u;
         }()) << "\n";
  }
  s << "driven variables: " << a.driven_variables.size() << " (" << variables(m, a.driven_variables)
    << ")\n";
  s << "unknown variables: " << a.unknown_variables.size() << " ("
    << variables(m, a.unknown_variables) << ")\n";
  s << idleSpinsText(m, a);
  // Degrees of freedom: the variables less the independent loop constraints at the start.
  Data data(m, a);
  VectorX q(m.nv()), qd(m.nv()), qdd(m.nv());
  const detail::RunParts run(config);
  const detail::StartPose sp = detail::findStart(run, data, q, qd, qdd, true);
  const MobilityReport& r = sp.mobility;
  if (r && sp.closed) detail::warnUnbalancedSpins(config, sp.q);
  if (r && sp.closed)
    s << "degrees of freedom: " << a.driven_variables.size()
      << " (the driven variables; the loops determine the " << a.unknown_variables.size()
      << " unknowns)\n";
  else
    s << "degrees of freedom: not determined (see mobility)\n";
  s << "step 1 closure: " << closureText(m, sp.closure) << " (from the estimates)\n";
  if (sp.searched && r) s << assemblyText(run, sp);
  s << "mobility at step 1: " << detail::startText(run, sp) << "\n";
  // The statics at the pose step 1 starts from.
  q = sp.q;
  resetWarmStart(data);
  const LoopClosureResult closure = sp.closed ? solveLoopClosure(m, a, data, q, config.solver) : sp.closure;
  if (r && closure) {
    // Which cut-joint wrench components the statics cannot determine (a planar loop: the force
    // along its normal and the moments about in-plane axes).
    for (const auto& ic : staticIndeterminacy(m, a, data)) {
      const auto& loop = m.loops[static_cast<std::size_t>(ic.loop)];
      s << "statics of loop " << quoted(loop.name) << ": ";
      if (ic.dimension == 0) {
        s << "determinate\n";
        continue;
      }
      std::vector<std::string> comps;
      for (const auto& c : ic.components) comps.push_back(c);
      s << ic.dimension << " indeterminate component" << (ic.dimension > 1 ? "s" : "")
        << " of the wrench at cut joint " << quoted(m.joints[static_cast<std::size_t>(loop.cut_joint)].name);
      if (!comps.empty()) s << " (" << list(comps) << " in its joint frame)";
      // Every joint of the loop shares them: the reactions' least squares (README "Out-of-plane
      // loads on a planar loop").
      std::vector<std::string> joints;
      for (int j = 0; j < m.njoints(); ++j) {
        bool in_loop = j == loop.cut_joint;
        for (const auto& entry : m.joints[static_cast<std::size_t>(j)].loops)
          if (entry.first == ic.loop) in_loop = true;
        if (in_loop) joints.push_back(quoted(m.joints[static_cast<std::size_t>(j)].name));
      }
      s << ": a convention, not a result: shared by the least squares of the reactions at "
        << list(joints) << "\n";
    }
  }
  s << "steps: " << config.steps << "\n";
  return s.str();
}

}  // namespace mixedloop
