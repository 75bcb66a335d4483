// Runs shaped as users run them (README "Run configurations", "The command line"):
// - output.tables writes only the tables named (and removes an earlier run's others), run.json
//   listing them; output.every writes steps 1, 1 + n, ...; both keep the numbers of a full run
//   (the rows written are those of the full run, bit for bit: a consistency check against the
//   run without them) and the complete-steps guarantee when a run stops;
// - a driven angle is written as the file gives it (60 degrees in, 60 out; the radians converted
//   back give 59.99999999999999): checked against the decimal values of position + (k-1) *
//   increment, and in a sweep variant that changes the driven position;
// - the summary line of every run: its peak effort, smallest sigma_min and largest residual
//   against the extremes read from the CSV tables (a consistency check), and printed for a run
//   that stops, too;
// - bad output.tables / output.every: exit 3 naming the key.

#include "test_paths.hpp"
#include "catch.hpp"
#include "cli/run_command.hpp"
#include "io/csv_reader.hpp"

#include <mixedloop/io.hpp>
#include <mixedloop/run_arrays.hpp>
#include <mixedloop/sweep.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using mixedloop_test::readCsv;
using mixedloop_test::has;
using mixedloop_test::runCommand;
using mixedloop_test::slurp;
using mixedloop_test::toNumber;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const std::string kRoot = std::string(MIXEDLOOP_BINARY_DIR) + "/output_options";
const std::string kSource = MIXEDLOOP_SOURCE_DIR;
const std::vector<std::string> kTables{"joints", "points", "links", "reactions", "solver"};

json readJson(const std::string& path)
{
  std::ifstream in(path);
  return json::parse(in);
}

/// Writes `c` as NAME.json (robot paths made absolute) and returns its path.
std::string writeConfig(const std::string& name, json c, const std::string& from_dir)
{
  fs::create_directories(kRoot);
  if (c.contains("robot")) c["robot"] = (fs::path(from_dir) / c["robot"].get<std::string>()).string();
  const std::string path = kRoot + "/" + name + ".json";
  std::ofstream(path) << c.dump(2);
  return path;
}

mixedloop_test::CommandResult mlrobot(const std::vector<std::string>& args, const std::string& capture)
{
  return mixedloop_test::runProgramIn(kRoot, MIXEDLOOP_MLROBOT, args, capture);
}


/// The raw lines of a CSV file after its header, grouped by the step in their first field.
std::map<int, std::vector<std::string>> rowsByStep(const std::string& path)
{
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::map<int, std::vector<std::string>> rows;
  while (std::getline(in, line)) rows[std::stoi(line.substr(0, line.find(',')))].push_back(line);
  return rows;
}

json thesis() { return readJson(kSource + "/data/kulkarni1985/config.json"); }
const std::string kThesisDir = kSource + "/data/kulkarni1985";

}  // namespace

TEST_CASE("output.tables and output.every write the rows of the full run that they select")
{
  json full = thesis();
  full["motion"]["steps"] = 23;
  const std::string full_out = kRoot + "/full.out";
  fs::remove_all(full_out);
  REQUIRE(mlrobot({"run", writeConfig("full", full, kThesisDir), "-o", full_out}, "full").exit_code == 0);

  json some = full;
  some["output"]["tables"] = {"solver", "joints"};
  some["output"]["every"] = 5;
  const std::string out = kRoot + "/some.out";
  fs::remove_all(out);
  fs::create_directories(out);
  std::ofstream(out + "/points.csv") << "an earlier run's table\n";  // removed: not this run's
  const auto r = mlrobot({"run", writeConfig("some", some, kThesisDir), "-o", out}, "some");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(has(r.out, "; tables in " + out + " (every 5 steps)"));
  for (const std::string t : kTables) {
    INFO(t);
    const bool written = t == "solver" || t == "joints";
    CHECK(fs::exists(out + "/" + t + ".csv") == written);
    if (!written) continue;
    const auto all = rowsByStep(full_out + "/" + t + ".csv");
    const auto kept = rowsByStep(out + "/" + t + ".csv");
    std::vector<int> steps;
    for (const auto& [step, lines] : kept) {
      steps.push_back(step);
      CHECK(lines == all.at(step));  // the same bytes as the full run's rows of that step
    }
    CHECK(steps == std::vector<int>{1, 6, 11, 16, 21});
    CHECK(slurp(out + "/" + t + ".csv").substr(0, 10) == slurp(full_out + "/" + t + ".csv").substr(0, 10));
  }
  const json manifest = readJson(out + "/run.json");
  CHECK(manifest.at("status") == "complete");
  CHECK(manifest.at("every") == 5);
  CHECK(manifest.at("steps_complete") == 5);
  CHECK(manifest.at("last_step") == 21);
  REQUIRE(manifest.at("tables").size() == 2);
  CHECK(manifest.at("tables")[0].at("file") == "joints.csv");  // in table order
  CHECK(manifest.at("tables")[1].at("file") == "solver.csv");

  // The library's run in memory keeps the same steps, and says which they are.
  const mixedloop::RunConfig c = mixedloop::loadRunConfig(kRoot + "/some.json");
  const mixedloop::RunArrays a = mixedloop::runInMemory(c);
  CHECK(a.table(mixedloop::Table::Joints).steps == 5);
  CHECK(a.table(mixedloop::Table::Joints).every == 5);
  CHECK(a.table(mixedloop::Table::Points).steps == 0);  // not in output.tables
  const auto csv = readCsv(out + "/joints.csv");
  const auto& j = a.table(mixedloop::Table::Joints);
  for (int s = 0; s < j.steps; ++s)
    for (int row = 0; row < j.layout.rows(); ++row)
      CHECK(j.at(s, row, 0) == toNumber(csv.rows[static_cast<std::size_t>(s * j.layout.rows() + row)].at("q")));
}

TEST_CASE("output.every: a run that stops keeps the selected steps before it")
{
  json c = readJson(kSource + "/data/invalid/dead_point_step3.json");
  c["output"]["every"] = 2;
  const std::string out = kRoot + "/dead.out";
  fs::remove_all(out);
  const auto r = mlrobot({"run", writeConfig("dead", c, kSource + "/data/invalid"), "-o", out}, "dead");
  INFO(r.err);
  REQUIRE(r.exit_code == 4);
  CHECK(has(r.out, "2 steps in "));          // the summary line of the complete steps
  CHECK(has(r.out, " (every 2 steps) (stopped)"));
  const json m = readJson(out + "/run.json");
  CHECK(m.at("status") == "stopped");
  CHECK(m.at("stopped_at_step") == 3);
  CHECK(m.at("steps_complete") == 1);  // step 1 (step 2 is not a multiple)
  CHECK(m.at("last_step") == 1);
  for (const std::string t : kTables) {
    const auto rows = rowsByStep(out + "/" + t + ".csv");
    REQUIRE(rows.size() == 1);
    CHECK(rows.begin()->first == 1);
  }
}

TEST_CASE("a driven angle is written as the file gives it")
{
  // The four-bar example drives j1 from 60 degrees by 5 a step; 0.1 degrees makes the sums
  // inexact in binary too, and they must still be the decimal sums of the file's numbers.
  for (const double increment : {5.0, 0.1}) {
    json c = readJson(kSource + "/data/examples/four_bar.json");
    c["motion"]["driven"][0]["increment"] = increment;
    const std::string name = "as_given_" + std::to_string(static_cast<int>(increment * 10));
    const std::string out = kRoot + "/" + name + ".out";
    fs::remove_all(out);
    REQUIRE(mlrobot({"run", writeConfig(name, c, ""), "-o", out}, name).exit_code == 0);
    const auto t = readCsv(out + "/joints.csv");
    int checked = 0;
    for (const auto& row : t.rows) {
      if (row.at("joint") != "j1") continue;
      const int step = static_cast<int>(toNumber(row.at("step")));
      INFO("step " << step << ": " << row.at("q"));
      CHECK(toNumber(row.at("q")) == 60.0 + double(step - 1) * increment);
      ++checked;
    }
    CHECK(checked == 10);
    if (increment == 5.0) CHECK(t.rows[0].at("q") == "60");
  }
  // The radians converted back are not 60: what the table would say without the motion as given.
  CHECK(60.0 * (3.14159265358979323846 / 180.0) * (180.0 / 3.14159265358979323846) != 60.0);

  // A sweep of the driven position: each variant's joints table says the value swept.
  mixedloop::SweepSpec spec;
  spec.parameters = {{"motion.driven[0].position", {30.0, 45.0}}};
  spec.keep = {mixedloop::Table::Joints};
  const mixedloop::SweepResult s = mixedloop::runSweep(kSource + "/data/examples/four_bar.json", spec);
  const auto& j = s.table(mixedloop::Table::Joints);
  for (int v = 0; v < 2; ++v) {
    REQUIRE(s.outcomes[static_cast<std::size_t>(v)].ok());
    for (int k = 0; k < s.steps; ++k)
      CHECK(j.at(v * s.steps + k, 0, 0) == (v == 0 ? 30.0 : 45.0) + 5.0 * k);
  }

  // A motion edited after reading is not written from the stale values as given.
  mixedloop::RunConfig edited = mixedloop::loadRunConfig(kSource + "/data/examples/four_bar.json");
  edited.motion[0].position = 0.5;  // radians
  const mixedloop::RunArrays a = mixedloop::runInMemory(edited, {mixedloop::Table::Joints});
  REQUIRE(a.outcome.ok());
  CHECK(std::abs(a.table(mixedloop::Table::Joints).at(0, 0, 0) - 0.5 * 180.0 / 3.14159265358979323846) < 1e-12);
}

TEST_CASE("the summary line gives the extremes of the tables")
{
  const std::string out = kRoot + "/summary.out";
  fs::remove_all(out);
  const auto r = mlrobot({"run", kSource + "/data/kulkarni1985/config.json", "-o", out}, "summary");
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  const auto lines = std::count(r.out.begin(), r.out.end(), '\n');
  CHECK(lines == 1);
  CHECK(r.out.rfind("mlrobot: 5 steps in ", 0) == 0);

  // The extremes, from the CSV files.
  const mixedloop::RunConfig c = mixedloop::loadRunConfig(kSource + "/data/kulkarni1985/config.json");
  const auto reactions = readCsv(out + "/reactions.csv");
  double peak = -1;
  std::string peak_joint;
  int peak_step = 0;
  for (int v : c.actuation.driven_variables) {
    const std::string joint = c.model.joints[static_cast<std::size_t>(c.model.variables[static_cast<std::size_t>(v)].joint)].name;
    for (const auto& row : reactions.rows)
      if (row.at("joint") == joint && std::abs(toNumber(row.at("effort"))) > peak) {
        peak = std::abs(toNumber(row.at("effort")));
        peak_joint = joint;
        peak_step = static_cast<int>(toNumber(row.at("step")));
      }
  }
  const auto solver = readCsv(out + "/solver.csv");
  double sigma = 1e300, residual = -1;
  int sigma_step = 0;
  for (const auto& row : solver.rows) {
    if (toNumber(row.at("sigma_min")) < sigma) {
      sigma = toNumber(row.at("sigma_min"));
      sigma_step = static_cast<int>(toNumber(row.at("step")));
    }
    residual = std::max(residual, toNumber(row.at("residual")));
  }
  const auto shown = [](double x) {
    std::ostringstream s;
    s.precision(4);
    s << x;
    return s.str();
  };
  CHECK(has(r.out, "peak |effort| " + shown(peak) + " at '" + peak_joint + "' (step " + std::to_string(peak_step) + ")"));
  CHECK(has(r.out, "smallest sigma_min " + shown(sigma) + " (loop "));
  CHECK(has(r.out, ", step " + std::to_string(sigma_step) + "); largest residual " + shown(residual)));
  CHECK(has(r.out, "; self-checks: wrench "));
}

TEST_CASE("bad output.tables, output.every and output.format are refused naming the key")
{
  const std::vector<std::pair<json, std::string>> cases = {
      {{{"tables", {"joints", "torques"}}}, "output.tables[1]: unknown table 'torques'"},
      {{{"tables", {"joints", "joints"}}}, "output.tables[1]: table 'joints' is named twice"},
      {{{"tables", json::array()}}, "output.tables: no table named"},
      {{{"tables", {3}}}, "output.tables[0]: expected a table name, got a number"},
      {{{"every", 0}}, "output.every: expected an integer from 1 to 100000000, got 0"},
      {{{"every", 2.5}}, "output.every"},
      {{{"format", "xml"}}, "output.format: unknown format 'xml' (expected \"csv\" or \"npy\")"},
      {{{"format", 1}}, "output.format: expected a string"},
  };
  int i = 0;
  for (const auto& [output, message] : cases) {
    json c = readJson(kSource + "/data/examples/four_bar.json");
    c["output"] = output;
    const std::string name = "bad_output_" + std::to_string(i++);
    const std::string path = writeConfig(name, c, "");
    const auto r = mlrobot({"check", path}, name);
    INFO(r.err);
    CHECK(r.exit_code == 3);
    CHECK(has(r.err, path + ": " + message));
  }
}
