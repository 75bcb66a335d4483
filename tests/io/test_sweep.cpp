// In-memory runs and sweeps.
//
// - runInMemory against the CSV tables of runAnalysis, number by number (consistency check: both
//   take their numbers from TableValues; this proves the arrays hold what the files hold, in the
//   same rows, with NaN exactly where a field is empty).
// - runSweep against every variant edited into the JSON configuration and run alone (validation
//   of the sweep's own path: the values it sets on the parsed configuration, with the angle
//   conversion, the load, gravity and mass fields, must give the numbers the file reader gives).
// - failing variants (bad values, a dead point) reported without stopping the others.

#include <mixedloop/run_arrays.hpp>
#include <mixedloop/sweep.hpp>

#include "test_paths.hpp"
#include "catch.hpp"
#include "io/csv_reader.hpp"
#include "support/common.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace mixedloop;
using mixedloop_test::readCsv;
using nlohmann::json;

namespace {

std::string sourcePath(const std::string& rel) { return std::string(MIXEDLOOP_SOURCE_DIR) + "/" + rel; }

std::string readText(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A four-bar with masses, gravity and a load: every kind of swept parameter has a number here.
const char* kFourBar = R"({
  "mlrobot": 1,
  "units": {"length": "m", "angle": "deg"},
  "gravity": [0, -9.81, 0],
  "links": [
    {"name": "crank", "mass": 1.0, "com": [-0.5, 0, 0], "inertia": {"izz": 0.1}},
    {"name": "coupler", "mass": 2.0, "com": [-1.5, 0, 0], "inertia": {"izz": 0.5}},
    {"name": "rocker", "mass": 1.5, "com": [-1, 0, 0], "inertia": {"izz": 0.3}}
  ],
  "joints": [
    {"name": "j1", "type": "revolute", "parent": "ground", "child": "crank", "dh": {"a": 1.0}},
    {"name": "j2", "type": "revolute", "parent": "crank", "child": "coupler", "dh": {"a": 3.0}},
    {"name": "j3", "type": "revolute", "parent": "coupler", "child": "rocker", "dh": {"a": 2.0}},
    {"name": "j4", "type": "revolute", "parent": "rocker", "child": "ground", "dh": {"a": 3.0}}
  ],
  "points": [{"name": "P", "link": "coupler", "position": [-1.5, 0.5, 0]}],
  "loads": [{"link": "rocker", "point": [-1, 0, 0], "force": [0, -5, 0], "moment": [0, 0, 1]}],
  "motion": {
    "steps": 6,
    "driven": [{"joint": "j1", "position": 60, "increment": 5, "velocity": 2, "acceleration": 0.5}],
    "estimates": {"j2": 160, "j3": -80, "j4": -130}
  }
})";

/// Every number of `a` (at the given variant / step offset) equals `b`'s, NaN where `b` has NaN.
void requireSameNumbers(const TableArray& a, std::size_t a_first_step, const TableArray& b)
{
  const auto n = static_cast<std::size_t>(a.layout.size());
  REQUIRE(b.layout.size() == a.layout.size());
  for (std::size_t i = 0; i < static_cast<std::size_t>(b.steps) * n; ++i) {
    const double x = a.values[a_first_step * n + i], y = b.values[i];
    if (std::isnan(y)) {
      REQUIRE(std::isnan(x));
    } else {
      INFO(tableName(a.layout.table) << " number " << i);
      REQUIRE(x == y);
    }
  }
}

RunArrays runEdited(const json& doc) { return runInMemory(parseRunConfig(doc.dump(), "edited.json", "")); }

}  // namespace

TEST_CASE("runInMemory holds the numbers of the CSV tables, row by row")
{
  for (const char* rel : {"data/kulkarni1985/config.json", "data/examples/four_bar.json",
                          "data/urdf/spatial_loop.json", "data/examples/slider_crank.json"}) {
    INFO(rel);
    RunConfig c = loadRunConfig(sourcePath(rel));
    c.output_frame = std::string(rel).find("four_bar") != std::string::npos ? OutputFrame::Link : OutputFrame::Base;
    const std::string dir = std::string(MIXEDLOOP_BINARY_DIR) + "/io_sweep_csv";
    std::filesystem::remove_all(dir);
    REQUIRE(runAnalysis(c, dir).ok());
    const RunArrays run = runInMemory(c);
    REQUIRE(run.outcome.ok());
    for (std::size_t t = 0; t < kTableCount; ++t) {
      const TableArray& a = run.tables[t];
      const TableLayout& l = a.layout;
      const auto csv = readCsv(dir + "/" + tableName(l.table) + ".csv");
      REQUIRE(a.steps == c.steps);
      REQUIRE(csv.rows.size() == static_cast<std::size_t>(a.steps * l.rows()));
      // The header is "step", the label columns, the number columns.
      REQUIRE(csv.header.size() == 1 + l.label_columns.size() + l.number_columns.size());
      for (std::size_t k = 0; k < csv.rows.size(); ++k) {
        const auto& row = csv.rows[k];
        const int step = static_cast<int>(k) / l.rows(), r = static_cast<int>(k) % l.rows();
        CHECK(row.at("step") == std::to_string(step + 1));
        for (std::size_t c2 = 0; c2 < l.label_columns.size(); ++c2)
          CHECK(row.at(l.label_columns[c2]) == l.labels[static_cast<std::size_t>(r) * l.label_columns.size() + c2]);
        for (int col = 0; col < l.columns(); ++col) {
          const std::string& field = row.at(l.number_columns[static_cast<std::size_t>(col)]);
          const double x = a.at(step, r, col);
          const auto& codes = l.codes[static_cast<std::size_t>(col)];
          if (!codes.empty() && !std::isnan(x)) {
            CHECK(field == codes[static_cast<std::size_t>(x)]);  // a column written as text (solver's note)
          } else if (field.empty()) {
            CHECK(std::isnan(x));
            CHECK_FALSE(l.present[static_cast<std::size_t>(r * l.columns() + col)]);
          } else {
            CHECK(std::stod(field) == x);  // shortest round-trip text: exact
          }
        }
      }
    }
  }
}

TEST_CASE("runInMemory keeps only the tables asked for, and the complete steps of a failed run")
{
  const RunConfig c = loadRunConfig(sourcePath("data/examples/four_bar.json"));
  const RunArrays run = runInMemory(c, {Table::Joints, Table::Solver});
  CHECK(run.table(Table::Joints).steps == c.steps);
  CHECK(run.table(Table::Points).steps == 0);
  CHECK(run.table(Table::Points).values.empty());
  CHECK(run.table(Table::Points).layout.rows() == 1);  // the layout is there all the same

  const RunConfig dead = loadRunConfig(sourcePath("data/invalid/dead_point_step3.json"));
  const RunArrays stopped = runInMemory(dead);
  CHECK_FALSE(stopped.outcome.ok());
  CHECK(stopped.outcome.failed_step == 3);
  CHECK(stopped.outcome.message.find("step 3:") == 0);
  CHECK(stopped.table(Table::Joints).steps == 2);
  CHECK(stopped.table(Table::Joints).values.size() == 2u * static_cast<std::size_t>(dead.model.nv()) * 3u);
}

TEST_CASE("a sweep gives, variant by variant, the numbers of the configuration edited and run alone")
{
  const json base = json::parse(kFourBar);
  SweepSpec spec;
  spec.parameters = {
      {"motion.driven[0].position", {40, 75}},         // an angle: degrees in the file
      {"motion.driven[0].velocity", {-1, 3}},          // a rate: rad/s whatever units.angle says
      {"loads[0].force[1]", {-5, 12}},
      {"gravity[1]", {-9.81, -1.62}},
      {"links[1].mass", {2.0, 3.5}},                   // the coupler
  };
  spec.threads = 2;
  const SweepResult s = runSweep(kFourBar, "four_bar_sweep.json", "", spec);
  REQUIRE(s.variants() == 32);
  REQUIRE(s.parameter_paths.size() == 5);
  REQUIRE(s.steps == 6);
  for (int v = 0; v < s.variants(); ++v) {
    INFO("variant " << v);
    json doc = base;
    const double* x = &s.parameter_values[static_cast<std::size_t>(v) * 5];
    doc["motion"]["driven"][0]["position"] = x[0];
    doc["motion"]["driven"][0]["velocity"] = x[1];
    doc["loads"][0]["force"][1] = x[2];
    doc["gravity"][1] = x[3];
    doc["links"][1]["mass"] = x[4];
    // Grid order: the last parameter varies fastest.
    CHECK(x[4] == spec.parameters[4].values[static_cast<std::size_t>(v % 2)]);
    CHECK(x[0] == spec.parameters[0].values[static_cast<std::size_t>(v / 16)]);
    const RunArrays alone = runEdited(doc);
    REQUIRE(alone.outcome.ok());
    REQUIRE(s.outcomes[static_cast<std::size_t>(v)].ok());
    for (std::size_t t = 0; t < kTableCount; ++t)
      requireSameNumbers(s.tables[t], static_cast<std::size_t>(v) * 6, alone.tables[t]);
  }
}

TEST_CASE("a sweep of the mechanism's dimensions reads each variant again; zip pairs the values")
{
  const json base = json::parse(kFourBar);
  SweepSpec spec;
  spec.parameters = {{"joints[0].dh.a", {0.9, 1.0, 1.1}}, {"links[2].com[0]", {-1.0, -0.8, -1.2}},
                     {"motion.driven[0].increment", {5, 4, 3}}};
  spec.combination = SweepCombination::Zip;
  spec.threads = 1;
  const SweepResult s = runSweep(kFourBar, "four_bar_sweep.json", "", spec);
  REQUIRE(s.variants() == 3);
  for (int v = 0; v < 3; ++v) {
    json doc = base;
    doc["joints"][0]["dh"]["a"] = spec.parameters[0].values[static_cast<std::size_t>(v)];
    doc["links"][2]["com"][0] = spec.parameters[1].values[static_cast<std::size_t>(v)];
    doc["motion"]["driven"][0]["increment"] = spec.parameters[2].values[static_cast<std::size_t>(v)];
    const RunArrays alone = runEdited(doc);
    REQUIRE(alone.outcome.ok());
    REQUIRE(s.outcomes[static_cast<std::size_t>(v)].ok());
    for (std::size_t t = 0; t < kTableCount; ++t)
      requireSameNumbers(s.tables[t], static_cast<std::size_t>(v) * 6, alone.tables[t]);
  }
}

TEST_CASE("a sweep gives the same numbers on one thread and on several")
{
  SweepSpec spec;
  std::vector<double> velocities, masses;
  for (int i = 0; i < 40; ++i) velocities.push_back(-2.0 + 0.1 * i);
  spec.parameters = {{"motion.driven[0].velocity", velocities}, {"links[0].mass", {0.5, 1.0, 2.0}}};
  spec.threads = 1;
  const SweepResult one = runSweep(kFourBar, "s.json", "", spec);
  spec.threads = 4;
  const SweepResult four = runSweep(kFourBar, "s.json", "", spec);
  REQUIRE(one.variants() == 120);
  for (std::size_t t = 0; t < kTableCount; ++t)
    CHECK(std::equal(one.tables[t].values.begin(), one.tables[t].values.end(),
                     four.tables[t].values.begin(), [](double a, double b) { return a == b || (a != a && b != b); }));
}

TEST_CASE("failing variants are reported and do not stop the others")
{
  SECTION("a dead point in one variant: the others complete, its complete steps are kept")
  {
    // The slider reaches full extension on step 3 with an increment of 0.25 (a dead point), not
    // with 0.1 or 0.2.
    const std::string path = sourcePath("data/invalid/dead_point_step3.json");
    SweepSpec spec;
    spec.parameters = {{"motion.driven[0].increment", {0.1, 0.25, 0.2}}};
    const SweepResult s = runSweep(path, spec);
    REQUIRE(s.variants() == 3);
    CHECK(s.outcomes[0].ok());
    CHECK(s.outcomes[2].ok());
    const VariantOutcome& dead = s.outcomes[1];
    CHECK(dead.kind == VariantOutcome::Kind::Numerical);
    CHECK(dead.failed_step == 3);
    CHECK(dead.steps_completed == 2);
    CHECK(dead.message.find(path + ": variant 1: step 3: loop") == 0);
    const TableArray& joints = s.table(Table::Joints);
    const int n = joints.layout.size();
    CHECK_FALSE(std::isnan(joints.values[static_cast<std::size_t>((1 * 3 + 1) * n)]));  // step 2
    CHECK(std::isnan(joints.values[static_cast<std::size_t>((1 * 3 + 2) * n)]));        // step 3
  }
  SECTION("values the file checks refuse: the variant gets the file's message")
  {
    SweepSpec spec;
    spec.parameters = {{"links[1].mass", {2.0, -1.0}}, {"links[0].inertia.izz", {0.1, -0.1}}};
    const SweepResult s = runSweep(kFourBar, "bad.json", "", spec);
    REQUIRE(s.variants() == 4);
    CHECK(s.outcomes[0].ok());
    for (int v : {1, 2, 3}) {
      INFO(v);
      CHECK(s.outcomes[static_cast<std::size_t>(v)].kind == VariantOutcome::Kind::InvalidInput);
      CHECK(s.outcomes[static_cast<std::size_t>(v)].message.find("variant " + std::to_string(v) + ": bad.json: links[") == 0);
    }
    CHECK(s.outcomes[2].message.find("links[1]") != std::string::npos);  // the negative mass
  }
  SECTION("a variant whose loop cannot be assembled")
  {
    SweepSpec spec;
    spec.parameters = {{"joints[1].dh.a", {3.0, 9.0}}};  // a coupler of 9 cannot close the loop
    const SweepResult s = runSweep(kFourBar, "far.json", "", spec);
    CHECK(s.outcomes[0].ok());
    CHECK_FALSE(s.outcomes[1].ok());
    CHECK(s.outcomes[1].message.find("variant 1:") != std::string::npos);
  }
  SECTION("a part of a larger sweep names its variants as the whole sweep does")
  {
    const std::string path = sourcePath("data/invalid/dead_point_step3.json");
    SweepSpec spec;
    spec.parameters = {{"motion.driven[0].increment", {0.1, 0.25}}};
    spec.first_variant = 1000;
    const SweepResult s = runSweep(path, spec);
    CHECK(s.outcomes[0].ok());
    CHECK(s.outcomes[1].message.find(path + ": variant 1001: step 3: loop") == 0);
    SweepSpec bad = spec;
    bad.parameters = {{"links[1].mass", {-1.0}}};
    CHECK(runSweep(kFourBar, "bad.json", "", bad).outcomes[0].message.find("variant 1000: bad.json: links[1]") == 0);
  }
}

TEST_CASE("sweep specifications that cannot run are refused with the parameter named")
{
  auto refused = [](SweepSpec spec, const std::string& what) {
    try {
      (void)runSweep(kFourBar, "spec.json", "", spec);
      FAIL("accepted");
    } catch (const InputError& e) {
      INFO(e.what());
      CHECK(std::string(e.what()).find(what) != std::string::npos);
    }
  };
  refused({}, "no parameter");
  refused({{{"loads[0].force[7]", {1.0}}}}, "'loads[0].force[7]': the configuration has no number there");
  refused({{{"joints[0].name", {1.0}}}}, "the configuration has no number there");
  refused({{{"links[0].mass", {}}}}, "'links[0].mass': no value");
  refused({{{"motion.steps", {3.0}}}}, "cannot be swept");
  refused({{{"loads[0", {1.0}}}}, "not a key path");
  SweepSpec zip{{{"links[0].mass", {1.0, 2.0}}, {"links[1].mass", {1.0}}}, SweepCombination::Zip};
  refused(zip, "zip takes the same number of each");
  SweepSpec negative{{{"links[0].mass", {1.0}}}};
  negative.first_variant = -1;
  refused(negative, "first_variant must be >= 0");
}
