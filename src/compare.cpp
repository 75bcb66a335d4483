// The thesis's comparison with the open-loop robot (compare.hpp, `mlrobot compare`): the run loop
// of `mlrobot run` with a sink that, at every complete step, runs the open-loop equivalent's
// inverse dynamics at the step's q, qd, qdd; compare.csv; the summary.

#include <mixedloop/compare.hpp>
#include <mixedloop/tables.hpp>

#include "output_files.hpp"
#include "run_loop.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

namespace mixedloop {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string quoted(const std::string& s) { return "'" + s + "'"; }

std::string list(const std::vector<std::string>& items)
{
  std::string s;
  for (const auto& i : items) s += (s.empty() ? "" : ", ") + i;
  return s.empty() ? "none" : s;
}

/// A non-finite open-loop effort at a step: ends the run there (caught by runComparison).
struct OpenLoopNotFinite {
  int step;
  std::string what;
};

/// The mixed-loop run's steps, and at each the open-loop equivalent's dynamics. q, qd, qdd are the
/// vectors the run loop fills (references to the caller's, which runSteps writes in place before
/// it calls write()).
class CompareSink : public detail::StepSink {
 public:
  CompareSink(const RunConfig& c, CompareResult& r, const VectorX& q, const VectorX& qd, const VectorX& qdd)
      : values_(c.model, c.points, c.units, c.output_frame),
        r_(r),
        q_(q),
        qd_(qd),
        qdd_(qdd),
        data_(r.equivalent.model, r.equivalent.task),
        qo_(VectorX::Zero(r.equivalent.model.nv())),
        qdo_(VectorX::Zero(r.equivalent.model.nv())),
        qddo_(VectorX::Zero(r.equivalent.model.nv()))
  {
    // Grown as the steps come beyond a first million numbers (a run may stop early).
    const std::size_t n = std::min<std::size_t>(r.actuators.variables.size() * static_cast<std::size_t>(c.steps), 1u << 20);
    r_.effort_mixed.reserve(n);
    r_.effort_open.reserve(n);
  }
  const TableValues& values() const override { return values_; }
  void write(int step, const Data& data, const StepValues&) override
  {
    const OpenLoopEquivalent& eq = r_.equivalent;
    openLoopState(eq, q_, qo_);
    openLoopState(eq, qd_, qdo_);
    openLoopState(eq, qdd_, qddo_);
    // No loops: this places the tree and computes its rates; it cannot fail.
    if (!analyzeKinematics(eq.model, eq.task, data_, qo_, qdo_, qddo_))
      throw std::logic_error("compare: the open-loop equivalent did not place");
    computeDynamics(eq.model, eq.task, data_, eq.loads);
    const auto& a = r_.actuators;
    for (std::size_t i = 0; i < a.variables.size(); ++i) {
      const int v = a.variables[i];
      const double open = a.open[i] ? data_.effort[eq.variable_in[static_cast<std::size_t>(v)]] : kNaN;
      if (a.open[i] && !std::isfinite(open))
        throw OpenLoopNotFinite{step, "open-loop effort of joint " + quoted(comparedVariableName(r_.equivalent.model, eq.variable_in[static_cast<std::size_t>(v)]))};
    }
    for (std::size_t i = 0; i < a.variables.size(); ++i) {
      const int v = a.variables[i];
      r_.effort_mixed.push_back(a.mixed[i] ? data.effort[v] : kNaN);
      r_.effort_open.push_back(a.open[i] ? data_.effort[eq.variable_in[static_cast<std::size_t>(v)]] : kNaN);
    }
  }

 private:
  TableValues values_;
  CompareResult& r_;
  const VectorX& q_;
  const VectorX& qd_;
  const VectorX& qdd_;
  Data data_;
  VectorX qo_, qdo_, qddo_;
};

/// Peak |e| (first step reaching it) and RMS over column `i` of `e` (steps x n); the RMS scaled by
/// the peak, so that efforts near the largest double do not overflow their squares.
EffortSummary summarize(const std::vector<double>& e, std::size_t n, std::size_t i, int steps)
{
  EffortSummary s;
  if (steps == 0 || std::isnan(e[i])) return {kNaN, 0, kNaN};
  for (int k = 0; k < steps; ++k) {
    const double x = std::abs(e[static_cast<std::size_t>(k) * n + i]);
    if (x > s.peak || s.peak_step == 0) {
      s.peak = x;
      s.peak_step = k + 1;
    }
  }
  double sum = 0;
  if (s.peak > 0)
    for (int k = 0; k < steps; ++k) {
      const double x = e[static_cast<std::size_t>(k) * n + i] / s.peak;
      sum += x * x;
    }
  s.rms = s.peak > 0 ? s.peak * std::sqrt(sum / steps) : 0.0;
  return s;
}

std::string number(double x) { return std::isnan(x) ? std::string() : formatNumber(x); }

/// 6 significant digits, or "-" for NaN (the summary on stdout).
std::string shortNumber(double x)
{
  if (std::isnan(x)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

std::string pad(const std::string& s, std::size_t width)
{
  return s.size() >= width ? s + " " : s + std::string(width - s.size(), ' ');
}

std::vector<std::string> names(const Model& m, const std::vector<int>& vars)
{
  std::vector<std::string> out;
  for (int v : vars) out.push_back(quoted(comparedVariableName(m, v)));
  return out;
}

}  // namespace

std::string comparedVariableName(const Model& model, int v)
{
  const Variable& var = model.variables[static_cast<std::size_t>(v)];
  const auto& j = model.joints[static_cast<std::size_t>(var.joint)];
  if (j.nq() > 1) return j.name + "." + variableName(j.type, var);
  return j.name;
}

std::string correspondenceLabel(const CompareResult& result, const Model& model, int actuator)
{
  const int set = result.actuators.loop_set[static_cast<std::size_t>(actuator)];
  if (set < 0) return "same joint";
  const auto& loops = result.actuators.loop_sets[static_cast<std::size_t>(set)].loops;
  std::vector<std::string> n;
  for (int l : loops) n.push_back(quoted(model.loops[static_cast<std::size_t>(l)].name));
  return (loops.size() > 1 ? "loops " : "loop ") + list(n);
}

CompareResult runComparison(const RunConfig& config, const CompareOptions& options)
{
  detail::checkRunConfig(config);
  CompareResult r;
  try {
    r.equivalent = makeOpenLoopEquivalent(config.model, config.loads, options.keep_links);
  } catch (const ModelError& e) {
    throw InputError(config.path + ": " + e.what());
  }
  r.actuators = actuatorCorrespondence(config.model, config.actuation, r.equivalent);
  const int nv = config.model.nv();
  Data data(config.model, config.actuation);
  VectorX q(nv), qd(nv), qdd(nv);
  CompareSink sink(config, r, q, qd, qdd);
  try {
    r.outcome = detail::runSteps(detail::RunParts(config), data, q, qd, qdd, sink);
  } catch (const OpenLoopNotFinite& e) {
    r.outcome = RunOutcome{};
    r.outcome.steps_completed = e.step - 1;
    r.outcome.failed_step = e.step;
    r.outcome.non_finite = e.what;
    r.outcome.message = "step " + std::to_string(e.step) + ": " + e.what +
                        ": not finite (the inputs overflow double precision)" +
                        (e.step > 1 ? "; steps 1-" + std::to_string(e.step - 1) + " are complete in compare.csv"
                                    : std::string("; no step is complete"));
  }
  r.steps = r.outcome.steps_completed;
  const std::size_t n = r.actuators.variables.size();
  r.effort_mixed.resize(static_cast<std::size_t>(r.steps) * n);  // a throw from the sink may leave a partial step
  r.effort_open.resize(static_cast<std::size_t>(r.steps) * n);
  for (std::size_t i = 0; i < n; ++i) {
    r.summary_mixed.push_back(summarize(r.effort_mixed, n, i, r.steps));
    r.summary_open.push_back(summarize(r.effort_open, n, i, r.steps));
  }
  return r;
}

void writeComparisonTable(const CompareResult& result, const RunConfig& config, const std::string& path)
{
  namespace fs = std::filesystem;
  const Model& m = config.model;
  const auto& a = result.actuators;
  const std::size_t n = a.variables.size();
  std::vector<std::string> labels;  // "joint,var,correspondence," per actuator
  for (std::size_t i = 0; i < n; ++i) {
    const Variable& var = m.variables[static_cast<std::size_t>(a.variables[i])];
    labels.push_back(csvField(m.joints[static_cast<std::size_t>(var.joint)].name) + "," + toString(var.kind) + "," +
                     csvField(correspondenceLabel(result, m, static_cast<int>(i))) + ",");
  }
  // Through a temporary created exclusively beside it (never through a symlink) and renamed over
  // it: a failed write leaves the previous compare.csv, never half of one.
  const fs::path target(path);
  const std::string name = target.filename().string();
  detail::OutputDirectory dir(target.has_parent_path() ? target.parent_path().string() : std::string("."));
  dir.removeTemporaries({name}, false);  // those of killed runs
  dir.checkReplaceable(name);
  std::string temporary;
  const int fd = dir.createTemporary(name, temporary);
  std::string text = "step,joint,var,correspondence,effort_mixed,effort_open\n";
  constexpr std::size_t kBlock = 128 * 1024;
  text.reserve(kBlock + 4096);
  int e = 0;
  for (int k = 0; k < result.steps && e == 0; ++k) {
    const std::string step = std::to_string(k + 1) + ",";
    for (std::size_t i = 0; i < n; ++i)
      text += step + labels[i] + number(result.mixed(k, static_cast<int>(i))) + "," +
              number(result.open(k, static_cast<int>(i))) + "\n";
    if (text.size() >= kBlock) {
      e = detail::writeAll(fd, text.data(), text.size());
      text.clear();
    }
  }
  if (e == 0) e = detail::writeAll(fd, text.data(), text.size());
  if (::close(fd) != 0 && e == 0) e = errno;
  if (e == 0) e = dir.renameInto(temporary, name);
  if (e != 0) {
    dir.remove(temporary);
    detail::throwOutputError(path, "cannot write", e);
  }
}

std::string describeComparison(const CompareResult& result, const RunConfig& config)
{
  const Model& m = config.model;
  const OpenLoopEquivalent& eq = result.equivalent;
  const auto& a = result.actuators;
  std::ostringstream s;
  if (m.loops.empty()) {
    s << "the robot has no loops: its open-loop equivalent is the robot itself, and both columns are equal\n";
  } else {
    std::vector<std::string> dropped, removed;
    for (int l : eq.dropped_links) dropped.push_back(quoted(m.links[static_cast<std::size_t>(l)].name));
    for (int j : eq.dropped_joints)
      removed.push_back(quoted(m.joints[static_cast<std::size_t>(j)].name) +
                        (m.joints[static_cast<std::size_t>(j)].cut ? " (cut joint)" : ""));
    s << "open-loop equivalent: " << (eq.model.nlinks() - 1) << " of " << (m.nlinks() - 1)
      << " links kept; dropped " << list(dropped) << " (their mass, " << shortNumber(eq.dropped_mass)
      << ", goes with them); joints removed " << list(removed) << "; driven: every joint of the kept links ("
      << list(names(eq.model, eq.task.driven_variables)) << ")\n";
    if (eq.model.nlinks() == 1)
      s << "the open-loop equivalent keeps no moving link: every link only closes a loop and carries no load "
           "(keep one with --keep LINK)\n";
    std::vector<int> same;
    for (std::size_t i = 0; i < a.variables.size(); ++i)
      if (a.loop_set[i] < 0) same.push_back(a.variables[i]);
    s << "actuators driven in both robots: " << list(names(m, same)) << "\n";
    for (std::size_t ls = 0; ls < a.loop_sets.size(); ++ls) {
      const auto& set = a.loop_sets[ls];
      std::vector<std::string> loops;
      for (int l : set.loops) loops.push_back(quoted(m.loops[static_cast<std::size_t>(l)].name));
      s << (set.loops.size() > 1 ? "loops " : "loop ") << list(loops) << ": the mixed-loop robot's "
        << (set.mixed.empty() ? std::string("none (its drivers are driven in both robots)") : list(names(m, set.mixed)))
        << " against the open-loop robot's "
        << (set.open.empty() ? std::string("none (its unknowns were dropped)") : list(names(m, set.open))) << "\n";
    }
  }
  s << "efforts over " << result.steps << " step" << (result.steps == 1 ? "" : "s")
    << " (peak |effort|, its step, RMS; '-' where the joint is not that robot's actuator):\n";
  std::size_t wj = 8, wc = 16;
  for (std::size_t i = 0; i < a.variables.size(); ++i) {
    wj = std::max(wj, comparedVariableName(m, a.variables[i]).size() + 2);
    wc = std::max(wc, correspondenceLabel(result, m, static_cast<int>(i)).size() + 2);
  }
  s << pad("joint", wj) << pad("correspondence", wc) << pad("mixed peak", 13) << pad("step", 6)
    << pad("mixed RMS", 13) << pad("open peak", 13) << pad("step", 6) << "open RMS\n";
  for (std::size_t i = 0; i < a.variables.size(); ++i) {
    const EffortSummary& mx = result.summary_mixed[i];
    const EffortSummary& op = result.summary_open[i];
    s << pad(comparedVariableName(m, a.variables[i]), wj)
      << pad(correspondenceLabel(result, m, static_cast<int>(i)), wc) << pad(shortNumber(mx.peak), 13)
      << pad(mx.peak_step > 0 ? std::to_string(mx.peak_step) : "-", 6) << pad(shortNumber(mx.rms), 13)
      << pad(shortNumber(op.peak), 13) << pad(op.peak_step > 0 ? std::to_string(op.peak_step) : "-", 6)
      << shortNumber(op.rms) << "\n";
  }
  return s.str();
}

}  // namespace mixedloop
