// The thesis's Appendix B example (Kulkarni 1985), run from data/kulkarni1985/config.json through
// the library and through the CLI, compared with the printed tables in tests/data/kulkarni1985/
// (copied unchanged from the reference, note columns included). Every reference value comes from
// those files.
//
// Tolerances:
// - closed-loop joints (7 printed digits): q within 2e-3 degrees, qd and qdd within 2e-3 relative;
// - points and links (3 significant digits): half a unit of the printed third digit, plus a hair
//   of 1e-5 relative for the 1985 program's own single-precision arithmetic;
// - printed exact zeros: 1e-9 absolute (the robot is planar: our out-of-plane values are exact);
// - cells that the notes call single-precision noise ("true value 0"; the tiny ones, |printed| <
//   1e-3): 1e-4 absolute around 0;
// - rows that the notes call UNCERTAIN (a printing slip): the printed value is not trusted; our
//   value must equal the kinematically consistent one, i.e. the printed value of the parent link
//   (via its tree joint) plus that joint's rate (angular velocity) or acceleration (angular
//   acceleration) about the common z axis of this planar robot, and the printed value must in
//   fact be off.

#include "test_paths.hpp"
#include "catch.hpp"
#include "cli/run_command.hpp"
#include "io/csv_reader.hpp"

#include <mixedloop/io.hpp>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>

using namespace mixedloop;
using mixedloop_test::CsvTable;
using mixedloop_test::readCsv;
using mixedloop_test::toNumber;

namespace {

const std::string kConfig = std::string(MIXEDLOOP_SOURCE_DIR) + "/data/kulkarni1985/config.json";
const std::string kReference = std::string(MIXEDLOOP_TEST_DATA_DIR) + "/kulkarni1985";

std::string outputDir(const std::string& name)
{
  const std::string dir = std::string(MIXEDLOOP_BINARY_DIR) + "/regression_out/" + name;
  std::filesystem::remove_all(dir);
  return dir;
}

/// Half a unit of the third significant digit of a printed value, plus the single-precision hair.
double printedTolerance(double printed)
{
  const double mag = std::fabs(printed);
  const double unit = std::pow(10.0, std::floor(std::log10(mag)) - 2.0);
  return 0.5 * unit + 1e-5 * mag;
}

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

/// Rows of one of our tables, by "step/entity".
std::map<std::string, std::map<std::string, std::string>> index(const CsvTable& t,
                                                                const std::string& entity,
                                                                const std::string& var = "")
{
  std::map<std::string, std::map<std::string, std::string>> m;
  for (const auto& row : t.rows) {
    if (!var.empty() && row.at("var") != var) continue;
    m[row.at("step") + "/" + row.at(entity)] = row;
  }
  return m;
}

/// Checks one 3-significant-digit cell against its printed value, by the rules above.
void checkPrintedCell(const std::string& where, double ours, double printed, const std::string& note)
{
  INFO(where << ": ours " << ours << ", printed " << printed << (note.empty() ? "" : ", note: ") << note);
  if (printed == 0.0) {
    CHECK(std::fabs(ours) <= 1e-9);
  } else if (contains(note, "true value 0") && std::fabs(printed) < 1e-3) {
    CHECK(std::fabs(ours) <= 1e-4);
  } else {
    CHECK(std::fabs(ours - printed) <= printedTolerance(printed));
  }
}

void compareWithThesis(const RunConfig& config, const std::string& dir)
{
  const Model& m = config.model;
  const CsvTable joints = readCsv(dir + "/joints.csv");
  const CsvTable points = readCsv(dir + "/points.csv");
  const CsvTable links = readCsv(dir + "/links.csv");
  const auto our_joints = index(joints, "joint", "theta");
  const auto our_points = index(points, "point");
  const auto our_links = index(links, "link");

  // Closed-loop joints, 7 printed digits.
  const CsvTable ref_joints = readCsv(kReference + "/closed_loop_joints.csv");
  REQUIRE(ref_joints.rows.size() == 15);
  for (const auto& ref : ref_joints.rows) {
    const std::string key = ref.at("step") + "/" + ref.at("joint");
    INFO("joints.csv step/joint " << key);
    REQUIRE(our_joints.count(key) == 1);
    const auto& ours = our_joints.at(key);
    CHECK(std::fabs(toNumber(ours.at("q")) - toNumber(ref.at("q_deg"))) <= 2e-3);
    for (const char* c : {"qd", "qdd"}) {
      const double r = toNumber(ref.at(c));
      INFO(c << ": ours " << ours.at(c) << ", printed " << r);
      CHECK(std::fabs(toNumber(ours.at(c)) - r) <= 2e-3 * std::fabs(r));
    }
  }

  // Points, 3 significant digits.
  const CsvTable ref_points = readCsv(kReference + "/points.csv");
  REQUIRE(ref_points.rows.size() == 25);
  for (const auto& ref : ref_points.rows) {
    const std::string key = ref.at("step") + "/" + ref.at("point");
    REQUIRE(our_points.count(key) == 1);
    const auto& ours = our_points.at(key);
    CHECK(ours.at("link") == ref.at("link"));
    REQUIRE_FALSE(contains(ref.at("note"), "UNCERTAIN"));  // none in this table
    for (const char* c : {"x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az"})
      checkPrintedCell("points.csv " + key + " " + c, toNumber(ours.at(c)), toNumber(ref.at(c)),
                       ref.at("note"));
  }

  // Links, 3 significant digits; the reference prints links 1-7 only.
  const CsvTable ref_links = readCsv(kReference + "/links.csv");
  REQUIRE(ref_links.rows.size() == 35);
  const std::map<std::string, std::string> columns = {{"wx", "wx"},      {"wy", "wy"},
                                                      {"wz", "wz"},      {"alx", "alpha_x"},
                                                      {"aly", "alpha_y"}, {"alz", "alpha_z"}};
  std::map<std::string, std::map<std::string, std::string>> ref_by_key;
  for (const auto& ref : ref_links.rows) ref_by_key[ref.at("step") + "/" + ref.at("link")] = ref;
  int uncertain_rows = 0;
  for (const auto& ref : ref_links.rows) {
    const std::string key = ref.at("step") + "/" + ref.at("link");
    REQUIRE(our_links.count(key) == 1);
    const auto& ours = our_links.at(key);
    const std::string& note = ref.at("note");
    if (!contains(note, "UNCERTAIN")) {
      for (const auto& [rc, oc] : columns)
        checkPrintedCell("links.csv " + key + " " + rc, toNumber(ours.at(oc)), toNumber(ref.at(rc)),
                         note);
      continue;
    }
    // A printing slip: check against the kinematically consistent value instead.
    ++uncertain_rows;
    const int link = m.findLink(ref.at("link"));
    REQUIRE(link > 0);
    const auto& tree_joint = m.joints[static_cast<std::size_t>(m.links[static_cast<std::size_t>(link)].tree_joint)];
    const std::string parent_key = ref.at("step") + "/" + m.links[static_cast<std::size_t>(tree_joint.parent)].name;
    INFO("UNCERTAIN row " << key << ": checked against the parent link " << parent_key);
    REQUIRE(ref_by_key.count(parent_key) == 1);  // the parent's row is printed and trusted
    const auto& parent = ref_by_key.at(parent_key);
    REQUIRE_FALSE(contains(parent.at("note"), "UNCERTAIN"));
    double rate = 0.0, accel = 0.0;
    if (tree_joint.var_theta >= 0) {
      const auto& jrow = our_joints.at(ref.at("step") + "/" + tree_joint.name);
      rate = toNumber(jrow.at("qd"));
      accel = toNumber(jrow.at("qdd"));
    }
    bool slip_found = false;
    for (const auto& [rc, oc] : columns) {
      const double printed_parent = toNumber(parent.at(rc));
      const double expected =
          printed_parent + (rc == "wz" ? rate : 0.0) + (rc == "alz" ? accel : 0.0);
      const double ours_v = toNumber(ours.at(oc));
      const double printed = toNumber(ref.at(rc));
      INFO(rc << ": ours " << ours_v << ", consistent " << expected << ", printed " << printed);
      if (printed_parent == 0.0 && expected == 0.0)
        CHECK(std::fabs(ours_v) <= 1e-9);
      else
        CHECK(std::fabs(ours_v - expected) <= printedTolerance(printed_parent));
      if (printed != 0.0 && std::fabs(ours_v - printed) > printedTolerance(printed)) slip_found = true;
    }
    CHECK(slip_found);  // the note is right: the printed value is off
  }
  CHECK(uncertain_rows == 1);
}

}  // namespace

TEST_CASE("thesis Appendix B through the library")
{
  const RunConfig config = loadRunConfig(kConfig);
  REQUIRE(config.steps == 5);
  REQUIRE(config.model.loops.size() == 1);
  // The estimates are not the solution (the thesis asks for estimates within 15-20 degrees).
  const CsvTable ref = readCsv(kReference + "/closed_loop_joints.csv");
  for (const auto& row : ref.rows) {
    if (row.at("step") != "1") continue;
    const int v = config.model.joints[static_cast<std::size_t>(config.model.findJoint(row.at("joint")))].var_theta;
    const double estimate_deg = config.q_start[v] * 180.0 / 3.14159265358979323846;
    const double off = std::fabs(estimate_deg - toNumber(row.at("q_deg")));
    INFO("joint " << row.at("joint") << " estimate " << estimate_deg);
    CHECK(off > 1.0);
    CHECK(off <= 20.0);
  }
  const std::string dir = outputDir("kulkarni1985_lib");
  const RunOutcome outcome = runAnalysis(config, dir);
  INFO(outcome.message);
  REQUIRE(outcome.ok());
  REQUIRE(outcome.steps_completed == 5);
  compareWithThesis(config, dir);

  // Steps 2-5 take as few iterations as the thesis's (3), warm-started from the previous step,
  // though our tolerance is far tighter than its 1e-4 rad.
  const CsvTable solver = readCsv(dir + "/solver.csv");
  REQUIRE(solver.rows.size() == 5);
  for (const auto& row : solver.rows) {
    const std::string step = row.at("step");
    INFO("solver.csv step " << step);
    CHECK(row.at("loop") == "11");
    CHECK(toNumber(row.at("residual")) <= 1e-10);
    CHECK(toNumber(row.at("sigma_min")) > 1e-3);
    for (const auto& r : ref.rows)
      if (r.at("step") == step && step != "1")
        CHECK(toNumber(row.at("iterations")) <= toNumber(r.at("iterations")));
  }
}

TEST_CASE("thesis Appendix B through the CLI")
{
  const RunConfig config = loadRunConfig(kConfig);
  const std::string dir = outputDir("kulkarni1985_cli");
  const auto r = mixedloop_test::runCommand({MIXEDLOOP_MLROBOT, "run", kConfig, "-o", dir}, dir + "_cmd");
  INFO("stderr: " << r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.empty());
  compareWithThesis(config, dir);
}
