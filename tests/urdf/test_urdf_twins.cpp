// The same mechanism written as a URDF (data/urdf/NAME.urdf, run by NAME.json) and as a JSON
// robot in Denavit-Hartenberg form (NAME_twin.json; origin / axis form for the RRRRS loop, whose
// spherical joint has no DH form) gives the same step tables: runAnalysis writes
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

#include "test_paths.hpp"
#include "catch.hpp"
#include "io/csv_reader.hpp"

#include <mixedloop/io.hpp>
#include <mixedloop/mixedloop.hpp>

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

bool isNumber(const std::string& s)
{
  if (s.empty()) return false;
  try {
    (void)toNumber(s);
    return true;
  } catch (const std::exception&) {
    return false;
  }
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
        if (!kKeyColumns.count(c) && isNumber(r.at(c)))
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
      if (!isNumber(ra.at(c)) || !isNumber(rb.at(c))) {  // empty (a fixed joint's effort), text
        CHECK(ra.at(c) == rb.at(c));
        continue;
      }
      const double x = toNumber(ra.at(c)), y = toNumber(rb.at(c));
      if (solver && c == "iterations") {
        CHECK(x == y);
      } else if (solver && c == "residual") {
        CHECK(x <= a.config.solver.tolerance);
        CHECK(y <= b.config.solver.tolerance);
      } else if (solver && (c == "wrench_imbalance" || c == "power_residual")) {
        // The dynamics self-checks are rounding noise in both runs: small, not equal.
        CHECK(x <= 1e-9);
        CHECK(y <= 1e-9);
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

void compareRuns(const Outcome& a, const Outcome& b, const std::set<std::string>& tables,
                 bool compare_sigma)
{
  for (const auto& t : tables) compareTable(t, a, b, compare_sigma);
}

/// `same_loop_frames`: the link that closes each loop has its frame at the same place in both files.
/// sigma_min is then comparable too: the loop Jacobian's translation rows are velocities of that
/// frame's origin.
void checkTwins(const std::string& name, bool expect_same_scales, bool same_loop_frames)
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
  CHECK(readCsv(u.dir + "/points.csv").rows.size() == u.config.steps * u.config.points.size());
  CHECK(readCsv(u.dir + "/links.csv").rows.size() ==
        static_cast<std::size_t>(u.config.steps * (m.nlinks() - 1)));
  compareRuns(u, j, files, same_loop_frames && sameLengthScales(u.config.model, j.config.model));
}

}  // namespace

TEST_CASE("four-bar: URDF and JSON twin give the same step tables")
{
  checkTwins("fourbar", true, true);
}

TEST_CASE("RRRRS loop closed by a spherical <loop_joint>: URDF and JSON twin give the same step tables")
{
  checkTwins("rrrrs_loop", true, true);
}

TEST_CASE("thesis robot: URDF and JSON twin give the same step tables")
{
  // The loop size does not depend on where the link frames sit; link 1's frame does (DH: at
  // joint 2, URDF: at joint 1).
  checkTwins("kulkarni1985", true, false);
}

TEST_CASE("spatial seven-joint loop: URDF and JSON twin give the same step tables")
{
  checkTwins("spatial_loop", true, true);
}

namespace {

/// Inverse dynamics, step by step through the library (until the step tables carry the
/// reactions): the reaction wrench of every joint (base frame, moment about the joint origin, a
/// point that both descriptions place alike) and the effort of every variable agree, which
/// checks the URDF inertials (centres of mass in the other link frame, rotated inertial
/// origins) against the twin's. Tolerance as for the tables, relative to the largest force,
/// moment and effort of the run.
void checkTwinDynamics(const std::string& name)
{
  const RunConfig a = loadRunConfig(kData + "/urdf/" + name + ".json");
  const RunConfig b = loadRunConfig(kData + "/urdf/" + name + "_twin.json");
  const Model& ma = a.model;
  const Model& mb = b.model;
  REQUIRE(ma.njoints() == mb.njoints());
  REQUIRE(ma.nv() == mb.nv());
  Data da(ma, a.actuation), db(mb, b.actuation);
  VectorX qa = a.q_start, qda = VectorX::Zero(ma.nv()), qdda = qda;
  VectorX qb = b.q_start, qdb = VectorX::Zero(mb.nv()), qddb = qdb;
  struct Sample {
    std::vector<Vector6> ra, rb;
    VectorX ea, eb;
  };
  std::vector<Sample> samples;
  double sf = 0, sm = 0, se = 0;
  for (int step = 1; step <= a.steps; ++step) {
    INFO("step " << step);
    setDrivenState(a.motion, step, qa, qda, qdda);
    setDrivenState(b.motion, step, qb, qdb, qddb);
    REQUIRE(analyzeKinematics(ma, a.actuation, da, qa, qda, qdda, a.solver));
    REQUIRE(analyzeKinematics(mb, b.actuation, db, qb, qdb, qddb, b.solver));
    computeDynamics(ma, a.actuation, da, a.loads);
    computeDynamics(mb, b.actuation, db, b.loads);
    const DynamicsReport repa = checkDynamics(ma, a.actuation, da, qda, a.loads);
    const DynamicsReport repb = checkDynamics(mb, b.actuation, db, qdb, b.loads);
    // The library's own balance checks hold for both descriptions.
    CHECK(repa.wrench_imbalance < 1e-9);
    CHECK(repb.wrench_imbalance < 1e-9);
    CHECK(repa.power_residual < 1e-9);
    CHECK(repb.power_residual < 1e-9);
    Sample s;
    s.ea = da.effort;
    s.eb = VectorX::Zero(ma.nv());
    for (int j = 0; j < ma.njoints(); ++j) {
      const auto& ja = ma.joints[static_cast<std::size_t>(j)];
      const int jb = mb.findJoint(ja.name);
      REQUIRE(jb >= 0);
      const auto& jtb = mb.joints[static_cast<std::size_t>(jb)];
      s.ra.push_back(da.reaction[static_cast<std::size_t>(j)]);
      s.rb.push_back(db.reaction[static_cast<std::size_t>(jb)]);
      if (ja.var_theta >= 0) s.eb[ja.var_theta] = db.effort[jtb.var_theta];
      if (ja.var_s >= 0) s.eb[ja.var_s] = db.effort[jtb.var_s];
      sf = std::max(sf, s.ra.back().head<3>().cwiseAbs().maxCoeff());
      sm = std::max(sm, s.ra.back().tail<3>().cwiseAbs().maxCoeff());
    }
    se = std::max(se, s.ea.cwiseAbs().maxCoeff());
    samples.push_back(s);
  }
  REQUIRE(sf > 0);  // not vacuous: there are loads
  REQUIRE(sm > 0);
  REQUIRE(se > 0);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    INFO("step " << k + 1);
    const Sample& s = samples[k];
    for (std::size_t j = 0; j < s.ra.size(); ++j) {
      INFO("joint " << ma.joints[j].name << ": " << s.ra[j].transpose() << " vs " << s.rb[j].transpose());
      CHECK((s.ra[j].head<3>() - s.rb[j].head<3>()).cwiseAbs().maxCoeff() <= 1e-9 * sf);
      CHECK((s.ra[j].tail<3>() - s.rb[j].tail<3>()).cwiseAbs().maxCoeff() <= 1e-9 * sm);
    }
    INFO("efforts " << s.ea.transpose() << " vs " << s.eb.transpose());
    CHECK((s.ea - s.eb).cwiseAbs().maxCoeff() <= 1e-9 * se);
  }
}

}  // namespace

TEST_CASE("URDF and JSON twin: the same reactions and efforts (four-bar, thesis robot, spatial loop)")
{
  for (const char* name : {"fourbar", "kulkarni1985", "spatial_loop"}) {
    INFO(name);
    checkTwinDynamics(name);
  }
}

TEST_CASE("thesis robot: the URDF gives the kinematics of data/kulkarni1985/config.json")
{
  // The project's own configuration of the thesis robot (DH; its inertial data are its own, so
  // only the kinematic tables are compared, and sigma_min not: link 1's frame differs).
  const std::string out = std::string(MIXEDLOOP_BINARY_DIR) + "/urdf_twins/kulkarni1985_project";
  const Outcome u = run(kData + "/urdf/kulkarni1985.json", out + "/urdf");
  const Outcome c = run(kData + "/kulkarni1985/config.json", out + "/config");
  compareRuns(u, c, {"joints.csv", "points.csv", "links.csv", "solver.csv"}, false);
}
