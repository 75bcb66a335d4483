// The same mechanism written as a URDF (data/urdf/NAME.urdf, run by NAME.json) and as a JSON
// robot in Denavit-Hartenberg form (NAME_twin.json) gives the same step tables: runAnalysis writes
// both into the build tree and every CSV is compared number by number, rows matched by step and
// entity. URDF link frames sit at the joint, DH frames at the distal end: the point and centre of
// mass coordinates differ between the files, their base-frame results must not.
//
// Tolerance: 1e-9 relative to the largest magnitude of the same quantity (a column, or a vector's
// three columns together) in the table. The two runs differ only by the order of the frame
// products and by where Newton stops (tolerance 1e-12 on the scaled loop residual, which moves q
// by about 1e-12 / sigma_min); what we measure is about 1e-13 relative.
//
// solver.csv: iterations must agree exactly and both residuals be below the solver tolerance. The
// residual value and sigma_min are computed on the loop Jacobian scaled by the loop's
// characteristic length, which is derived from the joint placements and so depends on where the
// link frames sit: sigma_min is compared only where the two models have the same length scale
// (the four-bar and the spatial loop; not the thesis robot, whose loop closes on a moving link).

#include "catch.hpp"
#include "io/csv_reader.hpp"

#include <mixedloop/io.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

using namespace mixedloop;
using mixedloop_test::CsvTable;
using mixedloop_test::readCsv;
using mixedloop_test::toNumber;
namespace fs = std::filesystem;

namespace {

const std::string kData = std::string(MIXEDLOOP_SOURCE_DIR) + "/data";

const std::set<std::string> kKeyColumns = {"step", "joint", "var", "point", "link", "loop"};

/// Columns of one vector quantity share a scale: x, y, z; vx, vy, vz; alpha_x, ...
std::string stem(const std::string& column)
{
  if (column.size() >= 2 && (column.back() == 'x' || column.back() == 'y' || column.back() == 'z')) {
    std::string s = column.substr(0, column.size() - 1);
    if (!s.empty() && s.back() == '_') s.pop_back();
    return s;
  }
  return column;
}

std::string rowKey(const CsvTable& t, const std::map<std::string, std::string>& row)
{
  std::string k;
  for (const auto& c : t.header)
    if (kKeyColumns.count(c)) k += c + "=" + row.at(c) + " ";
  return k;
}

struct Outcome {
  RunConfig config;
  RunOutcome outcome;
  std::string dir;
};

Outcome run(const std::string& config_path, const std::string& out)
{
  Outcome o{loadRunConfig(config_path), {}, out};
  fs::remove_all(out);
  o.outcome = runAnalysis(o.config, out);
  INFO(config_path << ": " << o.outcome.message);
  REQUIRE(o.outcome.ok());
  REQUIRE(o.outcome.steps_completed == o.config.steps);
  return o;
}

std::set<std::string> csvFiles(const std::string& dir)
{
  std::set<std::string> s;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".csv") s.insert(e.path().filename().string());
  return s;
}

/// Compares one table of two runs; `compare_sigma` says whether sigma_min and the residual value
/// are frame-independent for this pair (solver.csv only).
void compareTable(const std::string& file, const Outcome& a, const Outcome& b, bool compare_sigma)
{
  INFO("table " << file);
  const CsvTable ta = readCsv(a.dir + "/" + file);
  const CsvTable tb = readCsv(b.dir + "/" + file);
  REQUIRE(ta.header == tb.header);
  REQUIRE(ta.rows.size() == tb.rows.size());
  REQUIRE(!ta.rows.empty());
  std::map<std::string, const std::map<std::string, std::string>*> rows_b;
  for (const auto& r : tb.rows) rows_b[rowKey(tb, r)] = &r;
  REQUIRE(rows_b.size() == tb.rows.size());  // keys are unique

  // Scale of each quantity over both tables.
  std::map<std::string, double> scale;
  for (const CsvTable* t : {&ta, &tb})
    for (const auto& r : t->rows)
      for (const auto& c : t->header)
        if (!kKeyColumns.count(c) && !r.at(c).empty())
          scale[stem(c)] = std::max(scale[stem(c)], std::abs(toNumber(r.at(c))));

  const bool solver = file == "solver.csv";
  for (const auto& ra : ta.rows) {
    const std::string key = rowKey(ta, ra);
    INFO("row " << key);
    REQUIRE(rows_b.count(key) == 1);
    const auto& rb = *rows_b.at(key);
    for (const auto& c : ta.header) {
      if (kKeyColumns.count(c)) continue;
      INFO("column " << c << ": " << ra.at(c) << " vs " << rb.at(c));
      REQUIRE(ra.at(c).empty() == rb.at(c).empty());
      if (ra.at(c).empty()) continue;
      const double x = toNumber(ra.at(c)), y = toNumber(rb.at(c));
      if (solver && c == "iterations") {
        CHECK(x == y);
      } else if (solver && c == "residual") {
        CHECK(x <= a.config.solver.tolerance);
        CHECK(y <= b.config.solver.tolerance);
      } else if (solver && c == "sigma_min" && !compare_sigma) {
        CHECK(x > 0);
        CHECK(y > 0);
      } else {
        CHECK(std::abs(x - y) <= 1e-9 * scale.at(stem(c)));
      }
    }
  }
}

/// Do the two models scale their loops alike (same characteristic lengths)?
bool sameLengthScales(const Model& a, const Model& b)
{
  if (a.loops.size() != b.loops.size()) return false;
  for (std::size_t l = 0; l < a.loops.size(); ++l)
    if (std::abs(a.loops[l].length_scale - b.loops[l].length_scale) >
        1e-12 * a.loops[l].length_scale)
      return false;
  return true;
}

void compareRuns(const Outcome& a, const Outcome& b, const std::set<std::string>& tables)
{
  const bool sigma = sameLengthScales(a.config.model, b.config.model);
  for (const auto& t : tables) compareTable(t, a, b, sigma);
}

void checkTwins(const std::string& name, bool expect_same_scales)
{
  const std::string out = std::string(MIXEDLOOP_BINARY_DIR) + "/urdf_twins/" + name;
  const Outcome u = run(kData + "/urdf/" + name + ".json", out + "/urdf");
  const Outcome j = run(kData + "/urdf/" + name + "_twin.json", out + "/json");
  CHECK(u.config.model.loops.size() == j.config.model.loops.size());
  CHECK(sameLengthScales(u.config.model, j.config.model) == expect_same_scales);
  const std::set<std::string> files = csvFiles(u.dir);
  CHECK(files == csvFiles(j.dir));
  for (const char* t : {"joints.csv", "points.csv", "links.csv", "solver.csv"}) {
    INFO(t);
    CHECK(files.count(t) == 1);
  }
  // Every step holds every variable, point and moving link.
  const Model& m = u.config.model;
  CHECK(readCsv(u.dir + "/joints.csv").rows.size() == static_cast<std::size_t>(u.config.steps * m.nv()));
  CHECK(readCsv(u.dir + "/points.csv").rows.size() == u.config.steps * m.points.size());
  CHECK(readCsv(u.dir + "/links.csv").rows.size() ==
        static_cast<std::size_t>(u.config.steps * (m.nlinks() - 1)));
  compareRuns(u, j, files);
}

}  // namespace

TEST_CASE("four-bar: URDF and JSON twin give the same step tables")
{
  checkTwins("fourbar", true);
}

TEST_CASE("thesis robot: URDF and JSON twin give the same step tables")
{
  checkTwins("kulkarni1985", false);
}

TEST_CASE("spatial seven-joint loop: URDF and JSON twin give the same step tables")
{
  checkTwins("spatial_loop", true);
}

TEST_CASE("thesis robot: the URDF gives the kinematics of data/kulkarni1985/config.json")
{
  // The project's own configuration of the thesis robot (DH, kinematics only: no masses, so
  // the dynamics tables are not compared).
  const std::string out = std::string(MIXEDLOOP_BINARY_DIR) + "/urdf_twins/kulkarni1985_project";
  const Outcome u = run(kData + "/urdf/kulkarni1985.json", out + "/urdf");
  const Outcome c = run(kData + "/kulkarni1985/config.json", out + "/config");
  compareRuns(u, c, {"joints.csv", "points.csv", "links.csv", "solver.csv"});
}
