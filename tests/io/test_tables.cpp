// The step tables: shortest round-trip numbers, CSV quoting, headers and rows, and a step loop
// (setDrivenState, analyzeKinematics, writeStep) that allocates nothing once warmed up.

#include "test_paths.hpp"
#include "support/alloc_counter.hpp"  // the counting operator new of this executable

#include "catch.hpp"
#include "io/csv_reader.hpp"

#include <mixedloop/analysis.hpp>
#include <mixedloop/io.hpp>
#include <mixedloop/tables.hpp>
#include <mixedloop/version.hpp>

#include <algorithm>
#include <atomic>
#include <clocale>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>

using namespace mixedloop;
using mixedloop_test::readCsv;
using mixedloop_test::toNumber;
namespace alloc = mixedloop::test::alloc;

namespace {

std::uint64_t bits(double x)
{
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

/// Significant digits of a decimal string (mantissa digits, leading zeros dropped).
int significantDigits(const std::string& s)
{
  std::string m = s.substr(0, s.find_first_of("eE"));
  std::string d;
  for (char c : m)
    if (c >= '0' && c <= '9') d += c;
  const auto first = d.find_first_not_of('0');
  if (first == std::string::npos) return 1;
  d = d.substr(first);
  const auto last = d.find_last_not_of('0');
  return static_cast<int>(last + 1);
}

}  // namespace

TEST_CASE("numbers are written in the shortest form that reads back bit-exactly")
{
  CHECK(formatNumber(0.1) == "0.1");
  CHECK(formatNumber(100.0) == "100");
  CHECK(formatNumber(-2.5) == "-2.5");
  CHECK(formatNumber(0.0) == "0");
  CHECK(formatNumber(1e-5) == "1e-05");
  CHECK(formatNumber(1.0 / 3.0) == "0.3333333333333333");

  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> uni(-1000.0, 1000.0);
  int checked = 0;
  for (int i = 0; i < 20000; ++i) {
    double x;
    if (i % 2 == 0) {
      const std::uint64_t b = rng();
      std::memcpy(&x, &b, sizeof x);  // any bit pattern: every exponent
      if (!std::isfinite(x)) continue;
    } else {
      x = uni(rng);
    }
    const std::string s = formatNumber(x);
    INFO(s);
    REQUIRE(s.size() <= 32);
    CHECK(s.find(',') == std::string::npos);
    // Reads back to the very same bits.
    const double y = std::strtod(s.c_str(), nullptr);
    CHECK(bits(y) == bits(x));
    // Shortest: no longer than the shortest printf %.Ng form that reads back (std::to_chars
    // picks fixed or scientific notation, whichever is shorter).
    for (int n = 1; n <= 17; ++n) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.*g", n, x);
      if (std::strtod(buf, nullptr) != x) continue;
      INFO("printf: " << buf);
      CHECK(s.size() <= std::strlen(buf));
      CHECK(significantDigits(s) >= n);  // and not fewer digits than the value needs
      break;
    }
    ++checked;
  }
  CHECK(checked > 15000);
  // Extremes.
  for (double x : {std::numeric_limits<double>::max(), std::numeric_limits<double>::lowest(),
                   std::numeric_limits<double>::min(), std::numeric_limits<double>::denorm_min(),
                   -0.0}) {
    const std::string s = formatNumber(x);
    CHECK(bits(std::strtod(s.c_str(), nullptr)) == bits(x));
  }
}

TEST_CASE("numbers do not depend on the locale")
{
  const char* old = std::setlocale(LC_ALL, nullptr);
  const std::string saved = old ? old : "C";
  bool switched = false;
  for (const char* loc : {"de_DE.UTF-8", "de_DE.utf8", "fr_FR.UTF-8", "fr_FR.utf8"})
    if (std::setlocale(LC_ALL, loc)) {
      switched = true;
      break;
    }
  CHECK(formatNumber(1.5) == "1.5");
  CHECK(formatNumber(-1234.25) == "-1234.25");
  std::setlocale(LC_ALL, saved.c_str());
  if (!switched) WARN("no comma-decimal locale installed: checked in the C locale only");
}

TEST_CASE("CSV fields are quoted only when needed")
{
  CHECK(csvField("j1") == "j1");
  CHECK(csvField("a,b") == "\"a,b\"");
  CHECK(csvField("say \"hi\"") == "\"say \"\"hi\"\"\"");
  CHECK(csvField("two\nlines") == "\"two\nlines\"");
  const auto rec = mixedloop_test::parseCsv(csvField("a,b") + "," + csvField("say \"hi\"") + "\n");
  REQUIRE(rec.size() == 1);
  CHECK(rec[0] == std::vector<std::string>{"a,b", "say \"hi\""});
}

TEST_CASE("tables: headers, one row per step and entity, angles in units.angle")
{
  namespace fs = std::filesystem;
  RunConfig c = loadRunConfig(std::string(MIXEDLOOP_SOURCE_DIR) + "/data/examples/four_bar.json");
  const std::string dir = std::string(MIXEDLOOP_BINARY_DIR) + "/io_tables";
  fs::remove_all(dir);
  const RunOutcome out = runAnalysis(c, dir);
  REQUIRE(out.ok());
  REQUIRE(out.steps_completed == c.steps);
  for (int t = 0; t < static_cast<int>(StepTables::Table::Count); ++t) {
    const auto table = static_cast<StepTables::Table>(t);
    const std::string path = dir + "/" + StepTables::fileName(table);
    const std::string text = mixedloop_test::readFile(path);
    CHECK(text.rfind(StepTables::header(table), 0) == 0);
  }
  const auto joints = readCsv(dir + "/joints.csv");
  CHECK(joints.header == std::vector<std::string>{"step", "joint", "var", "q", "qd", "qdd"});
  REQUIRE(joints.rows.size() == static_cast<std::size_t>(c.steps * c.model.nv()));
  // Driven j1: 60 + 5 (k - 1) degrees, rate 2 rad/s, acceleration 0.5 rad/s^2, as given.
  for (const auto& row : joints.rows) {
    CHECK(row.at("var") == "theta");
    if (row.at("joint") != "j1") continue;
    const double k = toNumber(row.at("step"));
    CHECK(toNumber(row.at("q")) == Approx(60 + 5 * (k - 1)).epsilon(1e-14));
    CHECK(toNumber(row.at("qd")) == 2.0);
    CHECK(toNumber(row.at("qdd")) == 0.5);
  }
  const auto points = readCsv(dir + "/points.csv");
  CHECK(points.header.size() == 12);
  CHECK(points.rows.size() == static_cast<std::size_t>(c.steps) * c.points.size());
  const auto links = readCsv(dir + "/links.csv");
  CHECK(links.header == std::vector<std::string>{"step", "link", "wx", "wy", "wz", "alpha_x", "alpha_y", "alpha_z"});
  CHECK(links.rows.size() == static_cast<std::size_t>(c.steps * (c.model.nlinks() - 1)));  // not ground
  for (const auto& row : links.rows) CHECK(row.at("link") != "ground");
  const auto solver = readCsv(dir + "/solver.csv");
  CHECK(solver.header == std::vector<std::string>{"step", "loop", "iterations", "residual", "sigma_min", "wrench_imbalance", "power_residual", "substeps", "note"});
  REQUIRE(solver.rows.size() == static_cast<std::size_t>(c.steps));
  for (const auto& row : solver.rows) {
    CHECK(row.at("loop") == "j4");
    CHECK(toNumber(row.at("residual")) <= c.solver.tolerance * 10);
  }
  // Prismatic positions are lengths: the slider of the slider-crank.
  RunConfig sc = loadRunConfig(std::string(MIXEDLOOP_SOURCE_DIR) + "/data/examples/slider_crank.json");
  fs::remove_all(dir + "_sc");
  REQUIRE(runAnalysis(sc, dir + "_sc").ok());
  for (const auto& row : readCsv(dir + "_sc/joints.csv").rows)
    if (row.at("joint") == "slide") {
      CHECK(row.at("var") == "s");
      CHECK(toNumber(row.at("q")) == 2.0 + 0.25 * (toNumber(row.at("step")) - 1));
    }
}

TEST_CASE("runAnalysis checks the sizes of a hand-built configuration")
{
  RunConfig c = loadRunConfig(std::string(MIXEDLOOP_SOURCE_DIR) + "/data/examples/four_bar.json");
  RunConfig wrong = c;
  wrong.q_start = VectorX::Zero(c.model.nv() + 1);
  CHECK_THROWS_AS(runAnalysis(wrong, std::string(MIXEDLOOP_BINARY_DIR) + "/io_sizes"), std::invalid_argument);
  wrong = c;
  wrong.motion[0].variable = c.model.nv();
  CHECK_THROWS_AS(runAnalysis(wrong, std::string(MIXEDLOOP_BINARY_DIR) + "/io_sizes"), std::invalid_argument);
}

TEST_CASE("the step loop allocates nothing per step")
{
  namespace fs = std::filesystem;
  const RunConfig c = loadRunConfig(std::string(MIXEDLOOP_SOURCE_DIR) + "/data/kulkarni1985/config.json");
  for (const OutputFormat format : {OutputFormat::Csv, OutputFormat::Npy}) {
    const bool npy = format == OutputFormat::Npy;
    INFO((npy ? "npy" : "csv"));
    const std::string dir = std::string(MIXEDLOOP_BINARY_DIR) + "/io_noalloc";
    fs::remove_all(dir);
    const Model& m = c.model;
    Data data(m, c.actuation);
    VectorX q = c.q_start, qd = VectorX::Zero(m.nv()), qdd = VectorX::Zero(m.nv());
    StepTables tables(m, c.points, c.units, c.output_frame);
    tables.setFormat(format);
    tables.open(dir);
    const std::size_t capacity = tables.capacity();
    // The same loop as runAnalysis, over many steps.
    const int steps = 40;
    long during = 0;
    alloc::counting = true;
    for (int step = 1; step <= steps; ++step) {
      const long before = alloc::count.load();
      setDrivenState(c.motion, step, q, qd, qdd);
      const LoopClosureResult r = analyzeKinematics(m, c.actuation, data, q, qd, qdd, c.solver);
      REQUIRE(r);
      tables.writeStep(step, data, q, qd, qdd);
      during += alloc::count.load() - before;
    }
    alloc::counting = false;
    tables.close();
    CHECK(during == 0);
    {  // the counter does count
      const long before = alloc::count.load();
      alloc::counting = true;
      std::vector<double> v(100);
      alloc::counting = false;
      CHECK(alloc::count.load() > before);
    }
    CHECK(tables.capacity() == capacity);  // sized up front: no growth either
    if (npy)  // the 128-byte header, then step, q, qd, qdd of every variable of every step
      CHECK(fs::file_size(dir + "/joints.npy") == 128u + 8u * 4u * static_cast<std::uintmax_t>(steps * m.nv()));
    else
      CHECK(readCsv(dir + "/joints.csv").rows.size() == static_cast<std::size_t>(steps * m.nv()));
  }
}

TEST_CASE("a model without loops gets one solver row per step with the loop fields empty")
{
  namespace fs = std::filesystem;
  ModelBuilder b;
  b.addLink("arm");
  const auto dh = dhPlacement<double>(2.0, 0.0, 0.0, 0.0);
  b.addJoint("shoulder", JointType::Revolute, "ground", "arm", dh.first, dh.second);
  const Model m = b.build();
  const Actuation task = makeActuation(m, {"shoulder"});
  const std::vector<Point> points;  // none
  Data data(m, task);
  VectorX q = VectorX::Constant(m.nv(), 0.3), qd = VectorX::Constant(m.nv(), 1.5), qdd = qd;
  const std::string dir = std::string(MIXEDLOOP_BINARY_DIR) + "/io_no_loops";
  fs::remove_all(dir);
  {
    StepTables tables(m, points, Units{}, OutputFrame::Base);
    tables.open(dir);
    for (int step = 1; step <= 3; ++step) {
      REQUIRE(analyzeKinematics(m, task, data, q, qd, qdd));
      DynamicsReport rep;
      rep.wrench_imbalance = 0.25 * step;
      rep.power_residual = 0.5;
      tables.writeStep(step, data, q, qd, qdd, rep);
    }
    tables.close();
  }
  const auto solver = readCsv(dir + "/solver.csv");
  REQUIRE(solver.rows.size() == 3);
  for (std::size_t k = 0; k < 3; ++k) {
    const auto& row = solver.rows[k];
    CHECK(row.at("step") == std::to_string(k + 1));
    for (const char* c : {"loop", "iterations", "residual", "sigma_min"}) CHECK(row.at(c).empty());
    CHECK(toNumber(row.at("wrench_imbalance")) == 0.25 * static_cast<double>(k + 1));
    CHECK(toNumber(row.at("power_residual")) == 0.5);
  }
  const auto joints = readCsv(dir + "/joints.csv");
  REQUIRE(joints.rows.size() == 3);
  CHECK(joints.rows[2].at("step") == "3");
  CHECK(joints.rows[2].at("joint") == "shoulder");
}

namespace {

std::string slurpFile(const std::string& path) { return mixedloop_test::readFile(path); }

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

}  // namespace

TEST_CASE("runAnalysis commits the tables with run.json; a stop flag set before the run writes nothing")
{
  namespace fs = std::filesystem;
  const RunConfig c = loadRunConfig(std::string(MIXEDLOOP_SOURCE_DIR) + "/data/examples/four_bar.json");
  const std::string dir = std::string(MIXEDLOOP_BINARY_DIR) + "/io_transaction";
  fs::remove_all(dir);
  std::atomic<int> stop{15};
  const RunOutcome stopped = runAnalysis(c, dir, &stop);
  CHECK_FALSE(stopped.ok());
  CHECK(stopped.stop_signal == 15);
  CHECK(stopped.steps_completed == 0);
  CHECK(stopped.failed_step == 1);
  CHECK(contains(stopped.message, "step 1: stopped by signal 15"));
  CHECK_FALSE(fs::exists(dir));  // the tables were never opened
  stop = 0;
  const RunOutcome done = runAnalysis(c, dir, &stop);
  REQUIRE(done.ok());
  const std::string m = slurpFile(dir + "/run.json");
  CHECK(contains(m, "\"status\": \"complete\""));
  CHECK(contains(m, "\"steps_complete\": " + std::to_string(c.steps) + ","));
  CHECK(contains(m, "\"stopped_at_step\": null"));
  CHECK(contains(m, std::string("\"mlrobot_version\": \"") + MIXEDLOOP_VERSION_STRING + "\""));
  for (int t = 0; t < static_cast<int>(StepTables::Table::Count); ++t) {
    const std::string name = StepTables::fileName(static_cast<StepTables::Table>(t));
    CHECK(contains(m, "{\"file\": \"" + name + "\", \"bytes\": " +
                          std::to_string(fs::file_size(dir + "/" + name)) + "}"));
  }
  // Only the tables, the manifest and the lock file: no temporary is left.
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++entries;
    CHECK_FALSE(contains(e.path().filename().string(), ".tmp-"));
  }
  CHECK(entries == static_cast<int>(StepTables::Table::Count) + 2);
}

TEST_CASE("StepTables: stop() and a destructor without close() put the written steps in place as stopped")
{
  namespace fs = std::filesystem;
  const RunConfig c = loadRunConfig(std::string(MIXEDLOOP_SOURCE_DIR) + "/data/kulkarni1985/config.json");
  const Model& m = c.model;
  const std::string dir = std::string(MIXEDLOOP_BINARY_DIR) + "/io_stopped";
  for (const bool explicit_stop : {true, false}) {
    INFO("stop(): " << explicit_stop);
    fs::remove_all(dir);
    Data data(m, c.actuation);
    VectorX q = c.q_start, qd = VectorX::Zero(m.nv()), qdd = VectorX::Zero(m.nv());
    {
      StepTables tables(m, c.points, c.units, c.output_frame);
      tables.open(dir);
      CHECK(tables.isOpen());
      CHECK_FALSE(fs::exists(dir + "/joints.csv"));  // the final names come at the end
      for (int step = 1; step <= 3; ++step) {
        setDrivenState(c.motion, step, q, qd, qdd);
        REQUIRE(analyzeKinematics(m, c.actuation, data, q, qd, qdd, c.solver));
        tables.writeStep(step, data, q, qd, qdd);
      }
      CHECK(tables.stepsWritten() == 3);
      if (explicit_stop) tables.stop(4, "step 4: \"quoted\" reason\n");
    }
    const std::string man = slurpFile(dir + "/run.json");
    CHECK(contains(man, "\"status\": \"stopped\""));
    CHECK(contains(man, "\"steps_complete\": 3,"));
    CHECK(contains(man, "\"stopped_at_step\": 4,"));
    if (explicit_stop)
      CHECK(contains(man, "\"why\": \"step 4: \\\"quoted\\\" reason\\u000a\""));
    else
      CHECK(contains(man, "without closing its tables"));
    CHECK(readCsv(dir + "/joints.csv").rows.size() == static_cast<std::size_t>(3 * m.nv()));
    CHECK(readCsv(dir + "/solver.csv").rows.size() == 3 * m.loops.size());
  }
}

TEST_CASE("TableValues::firstNonFinite names the first bad number of a step as the tables order it")
{
  const RunConfig c = loadRunConfig(std::string(MIXEDLOOP_SOURCE_DIR) + "/data/examples/four_bar.json");
  const TableValues tv(c.model, c.points, c.units, c.output_frame);
  StepValues v = tv.makeStepValues();
  for (auto& n : v.numbers) std::fill(n.begin(), n.end(), 1.0);
  CHECK(tv.firstNonFinite(v).empty());
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  const auto set = [&](Table t, int row, const std::string& column, double x) {
    const TableLayout& l = tv.layout(t);
    const auto col = std::find(l.number_columns.begin(), l.number_columns.end(), column) - l.number_columns.begin();
    REQUIRE(col < l.columns());
    v.numbers[static_cast<std::size_t>(t)][static_cast<std::size_t>(row * l.columns() + col)] = x;
  };
  // Later tables first: the earlier table's value is the one named.
  set(Table::Solver, 0, "power_residual", nan);
  CHECK(tv.firstNonFinite(v) == "power_residual (the dynamics self-check)");
  set(Table::Solver, 0, "residual", inf);
  CHECK(tv.firstNonFinite(v) == "residual of loop 'j4'");
  set(Table::Reactions, 3, "effort", -inf);
  CHECK(tv.firstNonFinite(v) == "effort of joint 'j4'");
  set(Table::Reactions, 3, "mz", inf);
  CHECK(tv.firstNonFinite(v) == "reactions of joint 'j4'");
  set(Table::Links, 1, "alpha_z", inf);
  CHECK(tv.firstNonFinite(v) == "angular acceleration of link 'coupler'");
  set(Table::Links, 1, "wx", nan);
  CHECK(tv.firstNonFinite(v) == "angular velocity of link 'coupler'");
  set(Table::Points, 0, "ay", inf);
  CHECK(tv.firstNonFinite(v) == "acceleration of point 'P'");
  set(Table::Points, 0, "vz", inf);
  CHECK(tv.firstNonFinite(v) == "velocity of point 'P'");
  set(Table::Points, 0, "x", inf);
  CHECK(tv.firstNonFinite(v) == "position of point 'P'");
  set(Table::Joints, 1, "qdd", inf);
  CHECK(tv.firstNonFinite(v) == "acceleration of joint 'j2'");
  set(Table::Joints, 1, "qd", inf);
  CHECK(tv.firstNonFinite(v) == "velocity of joint 'j2'");
  set(Table::Joints, 0, "q", -inf);
  CHECK(tv.firstNonFinite(v) == "position of joint 'j1'");
}

TEST_CASE("TableValues::firstNonFinite: a cylindrical joint's variables, a fixed joint's empty effort, no loops")
{
  ModelBuilder b;
  b.addLink("slider", Inertia{1.0, Vector3::Zero(), Matrix3::Identity()});
  b.addLink("tool", Inertia{1.0, Vector3::Zero(), Matrix3::Identity()});
  b.addJoint("c", JointType::Cylindrical, "ground", "slider", Transform::Identity(), Transform::Identity());
  b.addJoint("weld", JointType::Fixed, "slider", "tool", Transform::Identity(), Transform::Identity());
  const Model m = b.build();
  const TableValues tv(m, {}, Units{}, OutputFrame::Base);
  StepValues v = tv.makeStepValues();
  for (auto& n : v.numbers) std::fill(n.begin(), n.end(), 0.0);
  // The layout's absent fields (NaN as filled) are not results: the fixed joint's effort, the
  // loop fields of a model without loops.
  const TableLayout& r = tv.layout(Table::Reactions);
  for (std::size_t i = 0; i < r.present.size(); ++i)
    if (!r.present[i]) v.numbers[static_cast<std::size_t>(Table::Reactions)][i] = std::nan("");
  const TableLayout& s = tv.layout(Table::Solver);
  for (std::size_t i = 0; i < s.present.size(); ++i)
    if (!s.present[i]) v.numbers[static_cast<std::size_t>(Table::Solver)][i] = std::nan("");
  CHECK(tv.firstNonFinite(v).empty());
  v.numbers[static_cast<std::size_t>(Table::Reactions)][7] = std::nan("");  // c's effort_s (8 columns)
  CHECK(tv.firstNonFinite(v) == "effort of joint 'c'.s");
  v.numbers[static_cast<std::size_t>(Table::Joints)][1 * 3 + 2] = std::nan("");  // c.s, qdd
  CHECK(tv.firstNonFinite(v) == "acceleration of joint 'c'.s");
}
