// The HTML report of a run (report.hpp): a step sink that keeps the geometry and the numbers of
// the kept steps and the summary over every step, and the page built from the embedded files of
// report/ with the data as JSON.

#include <mixedloop/compare.hpp>
#include <mixedloop/report.hpp>
#include <mixedloop/table_values.hpp>
#include <mixedloop/version.hpp>

#include "output_files.hpp"
#include "report_assets.hpp"
#include "run_loop.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

namespace mixedloop {
namespace {

using json = nlohmann::json;

/// Index of the number column `name` of a layout, or -1.
int columnOf(const TableLayout& l, const char* name)
{
  const auto it = std::find(l.number_columns.begin(), l.number_columns.end(), name);
  return it == l.number_columns.end() ? -1 : static_cast<int>(it - l.number_columns.begin());
}

/// Appends x in shortest round-trip form (as the CSV tables), "null" for NaN.
void putShortest(std::string& out, double x)
{
  if (!std::isfinite(x)) {
    out += "null";
    return;
  }
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, r.ptr);
}

/// Appends x to 7 significant digits (geometry for drawing: a tenth of a micron on a metre).
void putDrawing(std::string& out, double x)
{
  if (!std::isfinite(x)) {
    out += "null";
    return;
  }
  if (x == 0) x = 0;  // no "-0"
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, 7);
  out.append(buf, r.ptr);
}

template <typename Put> void putArray(std::string& out, const std::vector<double>& v, Put put)
{
  out += '[';
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) out += ',';
    put(out, v[i]);
  }
  out += ']';
}

/// One kept step: its geometry (base frame) and the numbers of every table.
struct Frame {
  int step = 0;
  std::vector<double> geometry;
  StepValues numbers;
};

/// The extrema of the summary, tracked over every step; each slot remembers the frame of the step
/// where it was reached, so that a thinned report still shows that step.
class Summary {
 public:
  Summary(const RunConfig& config, const TableValues& values) : config_(config)
  {
    const Model& m = config.model;
    const TableLayout& reactions = values.layout(Table::Reactions);
    for (int v : config.actuation.driven_variables) {
      const Variable& var = m.variables[static_cast<std::size_t>(v)];
      const auto& joint = m.joints[static_cast<std::size_t>(var.joint)];
      const int column = effortCell(m, v).second;
      if (column >= reactions.columns()) continue;
      Slot s;
      s.extremum.name = joint.nq() > 1 ? joint.name + "." + variableName(joint.type, var) : joint.name;
      s.table = Table::Reactions;
      s.index = var.joint * reactions.columns() + column;
      s.stride = 0;
      s.largest_abs = true;
      efforts_.push_back(slots_.size());
      slots_.push_back(s);
    }
    const TableLayout& solver = values.layout(Table::Solver);
    auto add = [&](const char* column, bool smallest, bool abs) {
      Slot s;
      s.table = Table::Solver;
      s.index = columnOf(solver, column);
      s.stride = solver.columns();
      s.rows = solver.rows();
      s.largest_abs = abs;
      s.smallest = smallest;
      s.by_loop = !m.loops.empty();
      slots_.push_back(s);
      return slots_.size() - 1;
    };
    sigma_ = add("sigma_min", true, false);
    residual_ = add("residual", false, false);
    wrench_ = add("wrench_imbalance", false, true);
    power_ = add("power_residual", false, true);
    for (std::size_t i : {wrench_, power_}) slots_[i].by_loop = false;
    slots_[wrench_].extremum.name = "wrench_imbalance";
    slots_[power_].extremum.name = "power_residual";
  }

  /// Takes step `step`'s numbers; returns the slots whose extremum it set.
  const std::vector<std::size_t>& update(int step, const StepValues& numbers)
  {
    changed_.clear();
    for (std::size_t i = 0; i < slots_.size(); ++i) {
      Slot& s = slots_[i];
      if (s.index < 0) continue;
      const double* x = numbers.of(s.table);
      const int rows = s.stride == 0 ? 1 : s.rows;
      for (int r = 0; r < rows; ++r) {
        double v = x[s.index + r * s.stride];
        if (std::isnan(v)) continue;
        if (s.largest_abs) v = std::abs(v);
        const bool better = s.extremum.step == 0 || (s.smallest ? v < s.extremum.value : v > s.extremum.value);
        if (!better) continue;
        s.extremum.value = v;
        s.extremum.step = step;
        if (s.by_loop) s.extremum.name = config_.model.loops[static_cast<std::size_t>(r)].name;
        if (changed_.empty() || changed_.back() != i) changed_.push_back(i);
      }
    }
    return changed_;
  }

  std::size_t slots() const { return slots_.size(); }
  int stepOf(std::size_t slot) const { return slots_[slot].extremum.step; }

  ReportSummary result() const
  {
    ReportSummary r;
    for (std::size_t i : efforts_) r.peak_effort.push_back(slots_[i].extremum);
    r.min_sigma = slots_[sigma_].extremum;
    r.max_residual = slots_[residual_].extremum;
    r.max_wrench_imbalance = slots_[wrench_].extremum;
    r.max_power_residual = slots_[power_].extremum;
    return r;
  }

 private:
  struct Slot {
    ReportExtremum extremum;
    Table table = Table::Solver;
    int index = -1;   ///< of the value in the first row (-1: no such column)
    int stride = 0;   ///< between rows (0: a single value)
    int rows = 1;
    bool largest_abs = false;
    bool smallest = false;
    bool by_loop = false;  ///< the extremum's name is the loop of its row
  };
  const RunConfig& config_;
  std::vector<Slot> slots_;
  std::vector<std::size_t> efforts_;
  std::size_t sigma_ = 0, residual_ = 0, wrench_ = 0, power_ = 0;
  std::vector<std::size_t> changed_;
};

/// The report as a sink: every step updates the summary; the kept steps (every k-th, the first)
/// are stored, and the last step and the steps of the extrema are held aside until the end.
class ReportSink : public detail::StepSink {
 public:
  ReportSink(const RunConfig& config, const ReportOptions& options)
      : config_(config),
        values_(config.model, config.points, config.units, config.output_frame),
        summary_(config, values_),
        slot_frames_(summary_.slots())
  {
    if (options.max_frames < 0) throw std::invalid_argument("ReportOptions::max_frames: expected 0 or more");
    every_ = options.max_frames == 0 ? 1 : std::max(1, (config.steps + options.max_frames - 1) / options.max_frames);
    // With output.every n, the regular frames are steps the tables hold too: k a multiple of n.
    const int n = std::max(1, config.output_every);
    every_ = (every_ + n - 1) / n * n;
  }

  const TableValues& values() const override { return values_; }

  void write(int step, const Data& data, const StepValues& numbers) override
  {
    current_.step = step;
    current_.numbers = numbers;
    geometry(data, current_.geometry);
    if ((step - 1) % every_ == 0) frames_.push_back(current_);
    for (std::size_t slot : summary_.update(step, numbers)) slot_frames_[slot] = current_;
    have_last_ = true;
  }

  int every() const { return every_; }
  const Summary& summary() const { return summary_; }

  /// The kept frames in step order: the regular ones, the last step and the extrema's steps.
  std::vector<Frame> frames()
  {
    std::map<int, Frame> extra;
    const int last_regular = frames_.empty() ? 0 : frames_.back().step;
    if (have_last_ && current_.step != last_regular) extra[current_.step] = current_;
    for (std::size_t s = 0; s < slot_frames_.size(); ++s) {
      const int step = summary_.stepOf(s);
      if (step == 0 || (step - 1) % every_ == 0 || extra.count(step)) continue;
      if (slot_frames_[s].step == step) extra[step] = slot_frames_[s];
    }
    std::vector<Frame> all = std::move(frames_);
    for (auto& e : extra) all.push_back(std::move(e.second));
    std::sort(all.begin(), all.end(), [](const Frame& a, const Frame& b) { return a.step < b.step; });
    return all;
  }

 private:
  /// Per joint: the origin of its frame fixed in the parent (0_T_p pre), the origin of its moving
  /// frame (oMj, on the child side), its axis (z); per link: its frame's origin; per point: its
  /// position; per joint: the reaction force (base frame, parent on child). All in the base frame.
  void geometry(const Data& data, std::vector<double>& g) const
  {
    const Model& m = config_.model;
    g.clear();
    auto put = [&](const Vector3& x) { g.insert(g.end(), {x[0], x[1], x[2]}); };
    for (const auto& j : m.joints) put(data.oMi[static_cast<std::size_t>(j.parent)] * j.pre.translation());
    for (std::size_t j = 0; j < m.joints.size(); ++j) put(data.oMj[j].translation());
    for (std::size_t j = 0; j < m.joints.size(); ++j) put(data.oMj[j].linear().col(2));
    for (std::size_t l = 0; l < m.links.size(); ++l) put(data.oMi[l].translation());
    for (const auto& p : config_.points) put(data.oMi[static_cast<std::size_t>(p.link)] * p.position);
    for (std::size_t j = 0; j < m.joints.size(); ++j) put(data.reaction[j].head<3>());
  }

  const RunConfig& config_;
  TableValues values_;
  Summary summary_;
  int every_ = 1;
  std::vector<Frame> frames_;
  std::vector<Frame> slot_frames_;
  Frame current_;
  bool have_last_ = false;
};

/// The segments that draw the links: per link, from its tree joint's (moving) origin to the origin
/// of each joint it is the parent of and of each cut joint that closes into it (the ground: from
/// its first joint to the others; a link with no other joint: to its frame's origin), and, for
/// each loop, between its two joints on every link of the loop, so that each loop's polygon is
/// closed. Vertices index the geometry: joint j's fixed origin j, its moving origin nj + j, link
/// l's origin 2 nj + l. A segment is [a, b, link, loop] (loop -1 if not in a loop). A prismatic or
/// cylindrical joint adds its travel, from its origin on the parent to its moving origin (link -1).
json segments(const Model& m)
{
  const int nj = m.njoints();
  struct End {
    int joint;
    int vertex;
  };
  std::vector<std::vector<End>> ends(m.links.size());
  for (std::size_t l = 0; l < m.links.size(); ++l) {
    const auto& link = m.links[l];
    if (link.tree_joint >= 0) ends[l].push_back({link.tree_joint, nj + link.tree_joint});
    for (int j : link.parent_joints) ends[l].push_back({j, j});
    for (int j : link.child_joints)
      if (j != link.tree_joint) ends[l].push_back({j, nj + j});
  }
  std::vector<std::set<int>> loop_joints(m.loops.size());
  for (std::size_t c = 0; c < m.loops.size(); ++c)
    loop_joints[c] = std::set<int>(m.loops[c].joints.begin(), m.loops[c].joints.end());
  auto loopOf = [&](int a, int b) {
    for (std::size_t c = 0; c < m.loops.size(); ++c)
      if (loop_joints[c].count(a) && loop_joints[c].count(b)) return static_cast<int>(c);
    return -1;
  };
  json out = json::array();
  std::set<std::pair<int, int>> drawn;
  for (std::size_t l = 0; l < m.links.size(); ++l) {
    const auto& e = ends[l];
    const int link = static_cast<int>(l);
    if (e.size() == 1 && l > 0) {
      out.push_back({e[0].vertex, 2 * nj + link, link, -1});
      continue;
    }
    for (std::size_t i = 1; i < e.size(); ++i) {
      out.push_back({e[0].vertex, e[i].vertex, link, loopOf(e[0].joint, e[i].joint)});
      drawn.insert({std::min(e[0].joint, e[i].joint), std::max(e[0].joint, e[i].joint)});
    }
    for (std::size_t c = 0; c < m.loops.size(); ++c) {
      std::vector<End> in;
      for (const auto& x : e)
        if (loop_joints[c].count(x.joint)) in.push_back(x);
      if (in.size() != 2) continue;
      const std::pair<int, int> key{std::min(in[0].joint, in[1].joint), std::max(in[0].joint, in[1].joint)};
      if (drawn.count(key)) continue;
      drawn.insert(key);
      out.push_back({in[0].vertex, in[1].vertex, link, static_cast<int>(c)});
    }
  }
  // A sliding joint's travel, from its origin on the parent to its moving origin on the child.
  for (int j = 0; j < nj; ++j)
    if (m.joints[static_cast<std::size_t>(j)].var_s >= 0) out.push_back({j, nj + j, -1, loopOf(j, j)});
  return out;
}

json summaryJson(const ReportSummary& s)
{
  auto one = [](const ReportExtremum& e) {
    json j = {{"name", e.name}, {"step", e.step}};
    j["value"] = e.step > 0 ? json(e.value) : json(nullptr);
    return j;
  };
  json efforts = json::array();
  for (const auto& e : s.peak_effort) efforts.push_back(one(e));
  return {{"peak_effort", efforts},
          {"min_sigma", one(s.min_sigma)},
          {"max_residual", one(s.max_residual)},
          {"max_wrench_imbalance", one(s.max_wrench_imbalance)},
          {"max_power_residual", one(s.max_power_residual)}};
}

/// The page's data (report.hpp): the metadata through nlohmann-json, the arrays of numbers written
/// here (shortest round trip for the tables, 7 digits for the geometry).
/// The comparison with the open-loop equivalent (compare.hpp) for the page: per actuator of either
/// robot its name, correspondence, and peak and RMS effort in each robot (over every complete step,
/// as `mlrobot compare` prints them); the efforts of the kept frames are written by dataJson.
json compareJson(const CompareResult& c, const RunConfig& config)
{
  const Model& m = config.model;
  json actuators = json::array();
  auto summary = [](const EffortSummary& s, bool present) {
    if (!present || s.peak_step == 0) return json(nullptr);
    return json{{"peak", s.peak}, {"peak_step", s.peak_step}, {"rms", s.rms}};
  };
  for (std::size_t i = 0; i < c.actuators.variables.size(); ++i) {
    const int v = c.actuators.variables[i];
    actuators.push_back({{"name", comparedVariableName(m, v)},
                         {"correspondence", correspondenceLabel(c, m, static_cast<int>(i))},
                         {"mixed", bool(c.actuators.mixed[i])},
                         {"open", bool(c.actuators.open[i])},
                         {"summary_mixed", summary(c.summary_mixed[i], c.actuators.mixed[i])},
                         {"summary_open", summary(c.summary_open[i], c.actuators.open[i])}});
  }
  json dropped = json::array();
  for (int l : c.equivalent.dropped_links) dropped.push_back(m.links[static_cast<std::size_t>(l)].name);
  return {{"actuators", actuators}, {"dropped_links", dropped}, {"dropped_mass", c.equivalent.dropped_mass},
          {"steps", c.steps}, {"description", describeComparison(c, config)}};
}

std::string dataJson(const RunConfig& config, const TableValues& values, const RunOutcome& outcome,
                     const ReportSummary& summary, const std::vector<Frame>& frames, int every,
                     const ReportOptions& options, const CompareResult* compare)
{
  const Model& m = config.model;
  json meta;
  meta["mlrobot_version"] = MIXEDLOOP_VERSION_STRING;
  meta["config"] = config.path;
  meta["name"] = config.name.empty() ? (m.name.empty() ? config.path : m.name) : config.name;
  meta["units"] = {{"length", config.units.length},
                   {"angle", config.units.angle == AngleUnit::Degree ? "deg" : "rad"}};
  meta["frame"] = config.output_frame == OutputFrame::Link ? "link" : "base";
  meta["dead_point_tolerance"] = config.solver.dead_point_tolerance;
  meta["status"] = {{"complete", outcome.ok()},
                    {"steps", config.steps},
                    {"steps_complete", outcome.steps_completed},
                    {"stopped_at_step", outcome.ok() ? json(nullptr) : json(outcome.failed_step)},
                    {"why", outcome.message}};
  meta["thinning"] = {{"max_frames", options.max_frames},
                      {"every", every},
                      {"frames", frames.size()},
                      {"rule", "every k-th step, k = ceil(steps / max_frames), with the first and the last "
                               "complete step and the steps of the summary's extrema"}};
  json links = json::array();
  for (const auto& l : m.links) links.push_back({{"name", l.name}, {"tree_joint", l.tree_joint}});
  json joints = json::array();
  for (const auto& j : m.joints) {
    const int v = j.var_first;
    joints.push_back({{"name", j.name},
                      {"type", toString(j.type)},
                      {"parent", j.parent},
                      {"child", j.child},
                      {"cut", j.cut},
                      {"loop", j.loop},
                      {"driven", v >= 0 && config.actuation.isDriven(v)}});
  }
  json loops = json::array();
  for (const auto& l : m.loops) loops.push_back({{"name", l.name}, {"cut_joint", l.cut_joint}, {"joints", l.joints}});
  json points = json::array();
  for (const auto& p : config.points) points.push_back({{"name", p.name}, {"link", p.link}});
  meta["model"] = {{"links", links}, {"joints", joints}, {"loops", loops}, {"points", points},
                   {"segments", segments(m)}};
  meta["geometry_layout"] = {{"joint_origin", 0},
                             {"joint_moving_origin", 3 * m.njoints()},
                             {"joint_axis", 6 * m.njoints()},
                             {"link_origin", 9 * m.njoints()},
                             {"point", 9 * m.njoints() + 3 * m.nlinks()},
                             {"joint_force", 9 * m.njoints() + 3 * m.nlinks() + 3 * static_cast<int>(config.points.size())}};
  json tables = json::object();
  for (std::size_t t = 0; t < kTableCount; ++t) {
    const TableLayout& l = values.layout(static_cast<Table>(t));
    json labels = json::array();
    for (int r = 0; r < l.rows(); ++r) {
      json row = json::array();
      for (std::size_t c = 0; c < l.label_columns.size(); ++c)
        row.push_back(l.labels[static_cast<std::size_t>(r) * l.label_columns.size() + c]);
      labels.push_back(row);
    }
    json codes = json::object();  // columns written as text (the solver's note): not plotted
    for (int c = 0; c < l.columns(); ++c)
      if (!l.codes[static_cast<std::size_t>(c)].empty())
        codes[l.number_columns[static_cast<std::size_t>(c)]] = l.codes[static_cast<std::size_t>(c)];
    tables[tableName(static_cast<Table>(t))] = {{"label_columns", l.label_columns},
                                                {"number_columns", l.number_columns},
                                                {"labels", labels},
                                                {"codes", codes}};
  }
  meta["tables"] = tables;
  meta["summary"] = summaryJson(summary);
  if (compare) meta["compare"] = compareJson(*compare, config);

  std::string out = "{\"meta\":" + meta.dump();
  out += ",\"steps\":[";
  for (std::size_t f = 0; f < frames.size(); ++f) out += (f ? "," : "") + std::to_string(frames[f].step);
  out += "],\"geometry\":[";
  for (std::size_t f = 0; f < frames.size(); ++f) {
    if (f) out += ',';
    putArray(out, frames[f].geometry, putDrawing);
  }
  out += "],\"tables\":{";
  for (std::size_t t = 0; t < kTableCount; ++t) {
    out += std::string(t ? "," : "") + "\"" + tableName(static_cast<Table>(t)) + "\":[";
    for (std::size_t f = 0; f < frames.size(); ++f) {
      if (f) out += ',';
      putArray(out, frames[f].numbers.numbers[t], putShortest);
    }
    out += ']';
  }
  out += '}';
  if (compare) {
    // Per kept frame, per actuator: the effort in each robot (null where it is not that robot's
    // actuator, or past the comparison's complete steps), as compare.csv writes it.
    const std::size_t na = compare->actuators.variables.size();
    for (const bool mixed : {true, false}) {
      out += mixed ? ",\"compare_mixed\":[" : ",\"compare_open\":[";
      for (std::size_t f = 0; f < frames.size(); ++f) {
        if (f) out += ',';
        std::vector<double> row(na, std::numeric_limits<double>::quiet_NaN());
        const int k = frames[f].step - 1;
        if (k < compare->steps)
          for (std::size_t a = 0; a < na; ++a)
            row[a] = mixed ? compare->mixed(k, static_cast<int>(a)) : compare->open(k, static_cast<int>(a));
        putArray(out, row, putShortest);
      }
      out += ']';
    }
  }
  out += '}';
  // Inside <script>, "</script" or "<!--" would end or change the element: '<' only occurs in the
  // JSON's strings, where \u003c is the same character.
  std::string safe;
  safe.reserve(out.size());
  for (char c : out) {
    if (c == '<')
      safe += "\\u003c";
    else
      safe += c;
  }
  return safe;
}

std::string htmlEscape(const std::string& s)
{
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string page(const std::string& title, const std::string& data)
{
  using detail::reportAsset;
  std::string html = reportAsset("report.html");
  // Markers are replaced in the order they appear, each searched after the text put before it, so
  // that a marker's text inside an inserted file cannot be mistaken for a later marker.
  const std::pair<std::string, std::string> parts[] = {
      {"@TITLE@", htmlEscape(title)},
      {"@UPLOT_CSS@", reportAsset("vendor/uplot/uPlot.min.css")},
      {"@REPORT_CSS@", reportAsset("report.css")},
      {"@THREE_LICENSE@", htmlEscape(reportAsset("vendor/three/LICENSE"))},
      {"@UPLOT_LICENSE@", htmlEscape(reportAsset("vendor/uplot/LICENSE"))},
      {"@DATA@", data},
      {"@UPLOT_JS@", reportAsset("vendor/uplot/uPlot.iife.min.js")},
      {"@THREE_CORE@", reportAsset("vendor/three/three.core.min.js")},
      {"@THREE_MODULE@", reportAsset("vendor/three/three.module.min.js")},
      {"@ORBIT_CONTROLS@", reportAsset("vendor/three/OrbitControls.js")},
      {"@REPORT_JS@", reportAsset("report.js")},
  };
  std::size_t from = 0;
  for (const auto& p : parts) {
    const std::size_t at = html.find(p.first, from);
    if (at == std::string::npos) throw std::logic_error("report.html: no marker " + p.first);
    html.replace(at, p.first.size(), p.second);
    from = at + p.second.size();
  }
  return html;
}

}  // namespace

Report buildReport(const RunConfig& config, const ReportOptions& options, const std::atomic<int>* stop)
{
  detail::checkRunConfig(config);
  Data data(config.model, config.actuation);
  const int nv = config.model.nv();
  VectorX q(nv), qd(nv), qdd(nv);
  ReportSink sink(config, options);
  Report report;
  report.outcome = detail::runSteps(detail::RunParts(config), data, q, qd, qdd, sink, stop);
  report.summary = sink.summary().result();
  const std::vector<Frame> frames = sink.frames();
  for (const auto& f : frames) report.frames.push_back(f.step);
  const std::string name = config.name.empty() ? config.path : config.name;
  // The thesis's comparison with the open-loop robot, for a robot with loops (a third pass: the
  // mixed-loop run again and the open-loop robot's inverse dynamics at each step).
  std::unique_ptr<CompareResult> compare;
  if (options.compare && config.model.nloops() > 0 && report.outcome.stop_signal == 0)
    compare = std::make_unique<CompareResult>(runComparison(config));
  report.html = page("mlrobot report: " + name, dataJson(config, sink.values(), report.outcome, report.summary, frames,
                                                         sink.every(), options, compare.get()));
  return report;
}

Report writeReport(const RunConfig& config, const std::string& output_directory,
                   const ReportOptions& options, const std::atomic<int>* stop)
{
  detail::checkRunConfig(config);
  const std::string name = reportFileName();
  detail::OutputDirectory dir(output_directory);
  dir.lock();
  dir.removeTemporaries({name}, true);
  dir.checkReplaceable(name);
  Report report = buildReport(config, options, stop);
  if (report.outcome.stop_signal != 0) return report;
  std::string temporary;
  const int fd = dir.createTemporary(name, temporary);
  int error = detail::writeAll(fd, report.html.data(), report.html.size());
  if (::close(fd) != 0 && error == 0) error = errno;
  if (error == 0) error = dir.renameInto(temporary, name);
  if (error != 0) {
    dir.remove(temporary);
    detail::throwOutputError(dir.pathOf(name), "cannot write", error);
  }
  return report;
}

}  // namespace mixedloop
