// The HTML report without a browser (tests/python/test_report.py opens it in Chromium): the
// `report` command and `run --report`, their exit codes and files, and buildReport's thinning
// rule, summary and data against runInMemory.

#include "test_paths.hpp"
#include "catch.hpp"
#include "cli/run_command.hpp"

#include <mixedloop/io.hpp>
#include <mixedloop/report.hpp>
#include <mixedloop/run_arrays.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

using mixedloop_test::runCommand;
namespace fs = std::filesystem;

namespace {

const std::string kOut = std::string(MIXEDLOOP_BINARY_DIR) + "/cli_report_out";
const std::string kThesis = std::string(MIXEDLOOP_SOURCE_DIR) + "/data/kulkarni1985/config.json";

mixedloop_test::CommandResult mlrobot(const std::vector<std::string>& args, const std::string& tag)
{
  fs::create_directories(kOut);
  std::vector<std::string> all{MIXEDLOOP_MLROBOT};
  all.insert(all.end(), args.begin(), args.end());
  return runCommand(all, kOut + "/" + tag);
}

bool has(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

std::string slurpFile(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The JSON of <script id="mlrobot-data"> in a page.
nlohmann::json pageData(const std::string& html)
{
  const std::string open = "<script type=\"application/json\" id=\"mlrobot-data\">";
  const std::size_t a = html.find(open);
  REQUIRE(a != std::string::npos);
  const std::size_t b = html.find("</script>", a);
  REQUIRE(b != std::string::npos);
  return nlohmann::json::parse(html.substr(a + open.size(), b - a - open.size()));
}

}  // namespace

TEST_CASE("report and run --report are listed and take their options")
{
  const auto help = mlrobot({"--help"}, "help");
  CHECK(help.exit_code == 0);
  CHECK(has(help.out, "report"));
  const auto run_help = mlrobot({"run", "--help"}, "run_help");
  CHECK(has(run_help.out, "--report"));
  const auto report_help = mlrobot({"report", "--help"}, "report_help");
  CHECK(report_help.exit_code == 0);
  CHECK(has(report_help.out, "CONFIG"));
  CHECK(has(report_help.out, "-o"));
  const auto missing = mlrobot({"report"}, "report_no_config");
  CHECK(missing.exit_code == 2);
}

TEST_CASE("report writes report.html only; run --report writes the tables and the report")
{
  const std::string a = kOut + "/report_only", b = kOut + "/run_report";
  fs::remove_all(a);
  fs::remove_all(b);
  const auto r = mlrobot({"report", kThesis, "-o", a}, "report");
  CHECK(r.exit_code == 0);
  // The run's summary line, as `mlrobot run` prints it, naming the report.
  CHECK(r.out.rfind("mlrobot: 5 steps in ", 0) == 0);
  CHECK(has(r.out, "; peak |effort| "));
  CHECK(has(r.out, "; report in " + a + "/report.html (5 frames)\n"));
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(a)) names.insert(e.path().filename().string());
  CHECK(names == std::set<std::string>{".mlrobot.lock", "report.html"});
  const auto rr = mlrobot({"run", kThesis, "-o", b, "--report"}, "run_report");
  CHECK(rr.exit_code == 0);
  for (const char* t : {"joints.csv", "points.csv", "links.csv", "reactions.csv", "solver.csv", "run.json", "report.html"})
    CHECK(fs::exists(b + "/" + t));
  CHECK(has(rr.out, "\nmlrobot: report of 5 steps (5 frames) written to " + b + "/report.html\n"));
  // The two pages hold the same data (the run is the same).
  CHECK(pageData(slurpFile(a + "/report.html"))["tables"] == pageData(slurpFile(b + "/report.html"))["tables"]);
}

TEST_CASE("report of a bad configuration exits 3 and writes nothing")
{
  const std::string dir = kOut + "/bad";
  fs::remove_all(dir);
  const std::string bad = std::string(MIXEDLOOP_SOURCE_DIR) + "/data/invalid/zero_axis.json";
  const auto r = mlrobot({"report", bad, "-o", dir}, "bad");
  CHECK(r.exit_code == 3);
  CHECK(has(r.err, "zero_axis.json: joints[1].axis: axis is zero"));
  CHECK(!fs::exists(dir + "/report.html"));
}

TEST_CASE("buildReport thins to every k-th step with the first, the last and the extrema")
{
  mixedloop::RunConfig config = mixedloop::loadRunConfig(kThesis);
  config.steps = 25;
  mixedloop::ReportOptions options;
  options.max_frames = 10;  // k = ceil(25 / 10) = 3: steps 1, 4, ..., 25
  const mixedloop::Report report = mixedloop::buildReport(config, options);
  REQUIRE(report.outcome.ok());
  std::set<int> expected;
  for (int s = 1; s <= 25; s += 3) expected.insert(s);
  expected.insert(25);
  for (const auto& e : report.summary.peak_effort) expected.insert(e.step);
  for (const auto* e : {&report.summary.min_sigma, &report.summary.max_residual,
                        &report.summary.max_wrench_imbalance, &report.summary.max_power_residual})
    expected.insert(e->step);
  CHECK(std::set<int>(report.frames.begin(), report.frames.end()) == expected);
  CHECK(std::is_sorted(report.frames.begin(), report.frames.end()));
  CHECK(report.frames.size() > 9);  // some extrema fall between the regular steps

  // The summary and every kept step's numbers, against runInMemory's tables.
  const mixedloop::RunArrays arrays = mixedloop::runInMemory(config, {});
  const auto& reactions = arrays.tables[static_cast<std::size_t>(mixedloop::Table::Reactions)];
  const int cols = reactions.layout.columns(), rows = reactions.layout.rows();
  const int effort = 6;
  REQUIRE(reactions.layout.number_columns[effort] == "effort");
  for (const auto& e : report.summary.peak_effort) {
    const int j = config.model.findJoint(e.name);
    double best = -1;
    int at = 0;
    for (int s = 0; s < 25; ++s) {
      const double v = std::abs(reactions.values[static_cast<std::size_t>((s * rows + j) * cols + effort)]);
      if (v > best) {
        best = v;
        at = s + 1;
      }
    }
    CHECK(e.value == best);
    CHECK(e.step == at);
  }
  // The summary equals the run's own (RunOutcome::summary, what `mlrobot run` prints).
  const mixedloop::RunSummary& run = report.outcome.summary;
  REQUIRE(report.summary.peak_effort.size() == run.peak_effort.size());
  for (std::size_t i = 0; i < run.peak_effort.size(); ++i) {
    CHECK(report.summary.peak_effort[i].value == run.peak_effort[i]);
    CHECK(report.summary.peak_effort[i].step == run.peak_effort_step[i]);
  }
  CHECK(report.summary.min_sigma.value == run.sigma_min);
  CHECK(report.summary.min_sigma.step == run.sigma_min_step);
  CHECK(report.summary.min_sigma.name == config.model.loops[static_cast<std::size_t>(run.sigma_min_loop)].name);
  CHECK(report.summary.max_residual.value == run.residual_max);
  CHECK(report.summary.max_residual.step == run.residual_max_step);
  CHECK(report.summary.max_wrench_imbalance.value == run.wrench_imbalance_max);
  CHECK(report.summary.max_power_residual.value == run.power_residual_max);

  const nlohmann::json data = pageData(report.html);
  CHECK(data["steps"].get<std::vector<int>>() == report.frames);
  const auto& joints = arrays.tables[static_cast<std::size_t>(mixedloop::Table::Joints)];
  const int n = joints.layout.size();
  for (std::size_t f = 0; f < report.frames.size(); ++f) {
    const int s = report.frames[f] - 1;
    const std::vector<double> page = data["tables"]["joints"][f].get<std::vector<double>>();
    const std::vector<double> mine(joints.values.begin() + s * n, joints.values.begin() + (s + 1) * n);
    CHECK(page == mine);
  }
  CHECK(data["meta"]["thinning"]["every"] == 3);
}

TEST_CASE("buildReport's regular frames are steps the tables hold (output.every)")
{
  mixedloop::RunConfig config = mixedloop::loadRunConfig(kThesis);
  config.steps = 40;
  config.output_every = 4;
  mixedloop::ReportOptions options;
  options.max_frames = 20;  // k = ceil(40 / 20) = 2, rounded up to 4
  const mixedloop::Report report = mixedloop::buildReport(config, options);
  REQUIRE(report.outcome.ok());
  CHECK(pageData(report.html)["meta"]["thinning"]["every"] == 4);
  for (int s = 1; s <= 40; s += 4)
    CHECK(std::find(report.frames.begin(), report.frames.end(), s) != report.frames.end());
  for (int s : report.frames) {
    if ((s - 1) % 4 == 0 || s == 40) continue;
    const auto& m = report.summary;
    bool extremum = s == m.min_sigma.step || s == m.max_residual.step || s == m.max_wrench_imbalance.step ||
                    s == m.max_power_residual.step;
    for (const auto& e : m.peak_effort) extremum = extremum || s == e.step;
    CHECK(extremum);
  }
}

TEST_CASE("buildReport refuses a negative max_frames")
{
  const mixedloop::RunConfig config = mixedloop::loadRunConfig(kThesis);
  mixedloop::ReportOptions options;
  options.max_frames = -1;
  CHECK_THROWS_AS(mixedloop::buildReport(config, options), std::invalid_argument);
}
