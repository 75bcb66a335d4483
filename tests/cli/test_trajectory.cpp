// Motion from a trajectory (README "Run configurations", motion.time_step and motion.trajectory):
// - validation: a quintic rest-to-rest move of every driven joint of the thesis robot, given as
//   polynomial segments, against the same motion sampled by hand (the quintic's closed form for
//   position, rate and acceleration at each instant) in constant-rate configurations of one step
//   each, every number of every table to 1e-12;
// - validation: the natural cubic spline of a CSV file against a spline solved by hand (three
//   samples), and a CSV of samples on a straight line against the constant-rate run it is;
// - the time column after `step` in every table, and the errors of the new keys.

#include "test_paths.hpp"
#include "catch.hpp"
#include "cli/run_command.hpp"
#include "io/csv_reader.hpp"

#include <mixedloop/io.hpp>
#include <mixedloop/run_arrays.hpp>
#include <mixedloop/trajectory.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using mixedloop_test::readCsv;
using mixedloop_test::has;
using mixedloop_test::runCommand;
using mixedloop_test::toNumber;
using nlohmann::json;
using namespace mixedloop;
namespace fs = std::filesystem;

namespace {

const std::string kRoot = std::string(MIXEDLOOP_BINARY_DIR) + "/trajectory";
const std::string kSource = MIXEDLOOP_SOURCE_DIR;
constexpr double kPi = 3.14159265358979323846;

json readJson(const std::string& path)
{
  std::ifstream in(path);
  return json::parse(in);
}

std::string write(const std::string& name, const std::string& text)
{
  fs::create_directories(kRoot);
  const std::string path = kRoot + "/" + name;
  std::ofstream(path) << text;
  return path;
}

RunConfig parse(const json& c, const std::string& name) { return parseRunConfig(c.dump(), name, kRoot); }


/// The quintic rest-to-rest move from a to b in T seconds: x, dx/dt, d2x/dt2 at t (closed form).
struct Quintic {
  double a, b, T;
  double x(double t) const { const double s = t / T; return a + (b - a) * s * s * s * (10 - 15 * s + 6 * s * s); }
  double xd(double t) const { const double s = t / T; return (b - a) * 30 * s * s * (1 - 2 * s + s * s) / T; }
  double xdd(double t) const { const double s = t / T; return (b - a) * 60 * s * (1 - 3 * s + 2 * s * s) / (T * T); }
  std::vector<double> coefficients() const
  {
    const double d = b - a;
    return {a, 0, 0, 10 * d / (T * T * T), -15 * d / (T * T * T * T), 6 * d / (T * T * T * T * T)};
  }
};

/// Every number of every table of step `step` (0-based) of `a` and step 0 of `b` agree to `tol`
/// relative to the table's largest magnitude in that step (at least 1): norm-wise, since a
/// component that cancels to 1e-12 of its table's forces is rounding, not a result.
void checkSameStep(const RunArrays& a, int step, const RunArrays& b, double tol)
{
  for (std::size_t t = 0; t < kTableCount; ++t) {
    const TableArray& x = a.tables[t];
    const TableArray& y = b.tables[t];
    REQUIRE(x.layout.size() == y.layout.size());
    double largest = 1.0;
    for (int r = 0; r < x.layout.rows(); ++r)
      for (int c = 0; c < x.layout.columns(); ++c)
        if (x.layout.present[static_cast<std::size_t>(r * x.layout.columns() + c)])
          largest = std::max(largest, std::abs(y.at(0, r, c)));
    for (int r = 0; r < x.layout.rows(); ++r)
      for (int c = 0; c < x.layout.columns(); ++c) {
        if (!x.layout.present[static_cast<std::size_t>(r * x.layout.columns() + c)]) continue;
        const double u = x.at(step, r, c), v = y.at(0, r, c);
        const std::string& name = x.layout.number_columns[static_cast<std::size_t>(c)];
        if (name == "iterations" || name == "substeps") continue;  // warm starts differ
        // sigma_min / sigma_max scales translation by the loops' size as each run assembled them on
        // its own step 1 (README "The loop solver"): a run of one step at this instant has its own.
        if (name == "sigma_min") continue;
        INFO(tableName(static_cast<Table>(t)) << " row " << r << " column " << x.layout.number_columns[static_cast<std::size_t>(c)]
                                              << ": " << u << " against " << v);
        // The residual is a closure's own rounding: compared to the solver tolerance's size.
        const std::string& col = x.layout.number_columns[static_cast<std::size_t>(c)];
        if (col == "residual")
          CHECK(std::abs(u - v) < 1e-9);
        else
          CHECK(std::abs(u - v) <= tol * largest);
      }
  }
}

}  // namespace

TEST_CASE("a quintic trajectory of the thesis robot equals the same motion sampled by hand")
{
  const json thesis = readJson(kSource + "/data/kulkarni1985/config.json");
  const double T = 2.0, dt = 0.1;
  json traj = json::object();
  std::vector<Quintic> moves;
  json driven = json::array();
  for (const auto& d : thesis["motion"]["driven"]) {
    const Quintic q{d["position"].get<double>(), d["position"].get<double>() + 4 * d["increment"].get<double>(), T};
    moves.push_back(q);
    traj[d["joint"].get<std::string>()] = json::array({{{"duration", T}, {"polynomial", q.coefficients()}}});
    driven.push_back({{"joint", d["joint"]}});
  }
  json c = thesis;
  c["motion"] = {{"time_step", dt}, {"driven", driven}, {"trajectory", traj}, {"estimates", thesis["motion"]["estimates"]}};
  const RunConfig timed = parse(c, "quintic.json");
  CHECK(timed.steps == 21);  // 0 to 2 s by 0.1 s: motion.steps left out
  const RunArrays run = runInMemory(timed);
  REQUIRE(run.outcome.ok());
  const TableArray& joints = run.table(Table::Joints);
  REQUIRE(joints.steps == 21);
  CHECK(joints.time_step == dt);

  const double to_rad = kPi / 180.0;
  for (int k = 0; k < timed.steps; ++k) {
    const double t = k * dt;
    INFO("step " << k + 1 << ", t = " << t);
    json hand = thesis;
    hand["motion"]["steps"] = 1;
    for (std::size_t i = 0; i < moves.size(); ++i) {
      json& d = hand["motion"]["driven"][i];
      d["position"] = moves[i].x(t);                 // degrees
      d["increment"] = 0;
      d["velocity"] = moves[i].xd(t) * to_rad;       // rad/s, as the schema has rates
      d["acceleration"] = moves[i].xdd(t) * to_rad;
    }
    // Estimates at the trajectory's solution: the same branch, whatever the warm start.
    json estimates = json::object();
    for (int r = 0; r < joints.layout.rows(); ++r) {
      const std::string name = joints.layout.labels[static_cast<std::size_t>(r) * 2];
      if (thesis["motion"]["estimates"].contains(name)) estimates[name] = joints.at(k, r, 0);
    }
    hand["motion"]["estimates"] = estimates;
    const RunArrays one = runInMemory(parse(hand, "hand.json"));
    REQUIRE(one.outcome.ok());
    checkSameStep(run, k, one, 1e-12);
  }
}

TEST_CASE("motion.trajectory from a CSV file: the natural cubic spline, and the time column")
{
  // By hand: samples (0, 0), (1, 1), (2, 0); C2 continuity with zero end curvatures gives
  // m1 (2/3) = -2, m1 = -3, and on [0, 1] S = 1.5 t - 0.5 t^3: S(0.5) = 0.6875, S'(0.5) = 1.125,
  // S''(0.5) = -1.5.
  const PiecewisePolynomial s = naturalCubicSpline({0, 1, 2}, {0, 1, 0});
  double x = 0, xd = 0, xdd = 0;
  s.evaluate(0.5, x, xd, xdd);
  CHECK(x == Approx(0.6875).epsilon(1e-15));
  CHECK(xd == Approx(1.125).epsilon(1e-15));
  CHECK(xdd == Approx(-1.5).epsilon(1e-15));
  s.evaluate(1.5, x, xd, xdd);  // the mirror image
  CHECK(x == Approx(0.6875).epsilon(1e-15));
  CHECK(xd == Approx(-1.125).epsilon(1e-15));

  // Samples on a straight line: the spline is the line, and the run is the constant-rate run.
  const json four_bar = readJson(kSource + "/data/examples/four_bar.json");
  std::string csv = "time,j1\n";
  for (int i = 0; i <= 4; ++i) csv += std::to_string(0.5 * i) + "," + std::to_string(60.0 + 4.0 * (0.5 * i)) + "\n";
  write("line.csv", csv);
  json c = four_bar;
  c["motion"] = {{"time_step", 0.25}, {"driven", json::array({{{"joint", "j1"}}})}, {"trajectory", "line.csv"},
                 {"estimates", four_bar["motion"]["estimates"]}};
  c["output"]["directory"] = kRoot + "/line.out";
  const std::string config = write("line.json", c.dump(2));
  const RunConfig timed = loadRunConfig(config);
  CHECK(timed.steps == 9);
  json rates = four_bar;
  rates["motion"]["steps"] = 9;
  rates["motion"]["driven"][0] = {{"joint", "j1"}, {"position", 60}, {"increment", 1.0},
                                  {"velocity", 4.0 * kPi / 180.0}, {"acceleration", 0}};
  const RunArrays a = runInMemory(timed), b = runInMemory(parse(rates, "rates.json"));
  REQUIRE(a.outcome.ok());
  REQUIRE(b.outcome.ok());
  for (std::size_t t = 0; t < kTableCount; ++t)
    for (std::size_t i = 0; i < a.tables[t].values.size(); ++i) {
      const double u = a.tables[t].values[i], v = b.tables[t].values[i];
      if (std::isnan(u) && std::isnan(v)) continue;
      INFO(tableName(static_cast<Table>(t)) << " [" << i << "]: " << u << " against " << v);
      if (a.tables[t].layout.number_columns[i % static_cast<std::size_t>(a.tables[t].layout.columns())] == "iterations") continue;
      CHECK(std::abs(u - v) <= 1e-12 * std::max(1.0, std::abs(v)));
    }

  // The CLI's tables: a time column after step, in every table.
  const auto r = runCommand({MIXEDLOOP_MLROBOT, "run", config}, kRoot + "/line");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  for (const char* t : {"joints", "points", "links", "reactions", "solver"}) {
    const auto table = readCsv(kRoot + "/line.out/" + t + ".csv");
    REQUIRE(!table.rows.empty());
    CHECK(table.header.at(0) == "step");
    CHECK(table.header.at(1) == "time");
    for (const auto& row : table.rows) CHECK(toNumber(row.at("time")) == 0.25 * (toNumber(row.at("step")) - 1));
  }
}

TEST_CASE("motion.time_step and motion.trajectory: bad values are refused naming the key")
{
  const json four_bar = readJson(kSource + "/data/examples/four_bar.json");
  const json segment = json::array({{{"duration", 1.0}, {"polynomial", {60, 10}}}});
  auto timed = [&](const json& traj) {
    json c = four_bar;
    c["motion"] = {{"time_step", 0.1}, {"driven", json::array({{{"joint", "j1"}}})}, {"trajectory", traj},
                   {"estimates", four_bar["motion"]["estimates"]}};
    return c;
  };
  write("bad_time.csv", "time,j1\n0,60\n0,61\n");
  write("bad_number.csv", "time,j1\n0,60\n1,sixty\n");
  write("bad_column.csv", "time,j2\n0,60\n1,61\n");
  struct Case {
    json config;
    std::string message;
  };
  std::vector<Case> cases;
  {
    json c = timed({{"j1", segment}});
    c["motion"].erase("trajectory");
    cases.push_back({c, "motion: motion.time_step needs motion.trajectory"});
  }
  {
    json c = timed({{"j1", segment}});
    c["motion"]["driven"][0]["position"] = 60;
    cases.push_back({c, "motion.driven[0].position: motion.trajectory gives the driven motion"});
  }
  {
    json c = timed({{"j1", segment}});
    c["motion"]["time_step"] = 0;
    cases.push_back({c, "motion.time_step: expected a positive number of seconds"});
  }
  {
    json c = timed({{"j1", segment}});
    c["motion"]["steps"] = 12;
    cases.push_back({c, "motion.steps: 12 steps of 0.1 s go past the end of the trajectory at 1 s (11 steps fit)"});
  }
  cases.push_back({timed({{"j1", segment}, {"j2", segment}}), "motion.trajectory.j2: 'j2' is not a driven joint"});
  cases.push_back({timed(json::object()), "motion.trajectory: no trajectory for the driven joint 'j1'"});
  cases.push_back({timed({{"j1", json::array({{{"duration", 1.0}, {"polynomial", {60, 10}}},
                                               {{"duration", 1.0}, {"polynomial", {75}}}})}}),
                   "motion.trajectory.j1[1].polynomial: starts at 75 where the previous segment ends at 70"});
  cases.push_back({timed({{"j1", json::array({{{"duration", -1.0}, {"polynomial", {60}}}})}}),
                   "motion.trajectory.j1[0].duration: expected a positive duration"});
  cases.push_back({timed("bad_time.csv"), "bad_time.csv: line 3: times must increase"});
  cases.push_back({timed("bad_number.csv"), "bad_number.csv: line 3, column 'j1': 'sixty' is not a finite number"});
  cases.push_back({timed("bad_column.csv"), "bad_column.csv: line 1: column 'j2' is not a driven joint"});
  cases.push_back({timed("missing.csv"), "missing.csv"});
  for (std::size_t i = 0; i < cases.size(); ++i) {
    INFO(cases[i].message);
    try {
      (void)parse(cases[i].config, "t.json");
      FAIL("accepted");
    } catch (const InputError& e) {
      INFO(e.what());
      CHECK(has(e.what(), "t.json: "));
      CHECK(has(e.what(), cases[i].message));
    }
  }
}
