// Bounded inputs and finite results (README "Bounded inputs", issue 15), through the CLI and the
// library:
// - a step whose results are not finite (a driven rate of 1e200, a mass or gravity of 1e308, a
//   load moment of 1e300, a position that overflows on step 4) stops the run with exit 4, naming
//   the step and the quantity, with the complete steps before it in the tables and no inf or NaN;
// - the solver settings' bounds, for a file and for a RunConfig built by hand, and the bound on
//   the residual a closure may be accepted at;
// - a 1e5-deep nesting of JSON arrays or objects, or of XML elements, fails at once (exit 3) in
//   bounded memory (the CLI runs under a 512 MiB address-space limit);
// - /dev/zero, a FIFO and a directory as CONFIG and as `robot` fail at once (exit 3, under a
//   timeout so that a blocking open fails the test instead of hanging it); the size limit and its
//   environment variable;
// - NUL, newline and other control characters in names (JSON and URDF) are refused with the key
//   path or the element, on one diagnostic line with the character escaped;
// - URDF cycles of parent links and inertials whose numbers are not numbers are refused by the
//   project's own XML pass, naming the file and the element;
// - reading and building a model is linear in its size: chains of 5e3 to 2e4 links (JSON and
//   URDF) and 5e4 to 1e5 points; the peak memory of `mlrobot check` grows linearly (asserted as a
//   ratio: a per-link list of supports made it quadratic, 11x for 4x the links), the times are
//   reported (no timing assertion).

#include "test_paths.hpp"
#include "catch.hpp"
#include "cli/run_command.hpp"
#include "io/csv_reader.hpp"

#include <mixedloop/io.hpp>
#include <mixedloop/run_arrays.hpp>
#include <mixedloop/sweep.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <sys/stat.h>

using mixedloop_test::has;
using mixedloop_test::readCsv;
using mixedloop_test::runMeasured;
using mixedloop_test::runCommand;
using mixedloop_test::toNumber;
using nlohmann::json;
namespace fs = std::filesystem;
using namespace mixedloop;

namespace {

const std::string kSource = MIXEDLOOP_SOURCE_DIR;
const char* const kTables[] = {"joints.csv", "points.csv", "links.csv", "reactions.csv", "solver.csv"};

std::string root()
{
  const std::string d = std::string(MIXEDLOOP_BINARY_DIR) + "/bounded_inputs";
  fs::create_directories(d);
  return d;
}

json readJson(const std::string& path)
{
  std::ifstream in(path);
  return json::parse(in);
}

std::string writeText(const std::string& name, const std::string& text)
{
  const std::string p = root() + "/" + name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

std::string writeJson(const std::string& name, const json& j) { return writeText(name, j.dump(2)); }

json fourBar() { return readJson(kSource + "/data/examples/four_bar.json"); }
json sliderCrank() { return readJson(kSource + "/data/examples/slider_crank.json"); }

/// `mlrobot ARGS...` under a timeout: a run that blocks exits 124 and fails the test.
mixedloop_test::CommandResult mlrobot(const std::vector<std::string>& args, const std::string& capture)
{
  std::vector<std::string> cmd{"timeout", "20", MIXEDLOOP_MLROBOT};
  cmd.insert(cmd.end(), args.begin(), args.end());
  return runCommand(cmd, root() + "/" + capture);
}


/// One diagnostic line, "mlrobot: error: " first, no control character but its newline.
void checkOneLine(const std::string& err)
{
  INFO(err);
  CHECK(err.rfind("mlrobot: error: ", 0) == 0);
  REQUIRE(!err.empty());
  CHECK(err.find('\n') == err.size() - 1);
  for (std::size_t i = 0; i + 1 < err.size(); ++i) {
    const auto c = static_cast<unsigned char>(err[i]);
    CHECK((c >= 0x20 && c != 0x7f));
  }
}

/// The steps in a table, in order, checking that every number of it is finite.
std::vector<int> stepsOf(const std::string& path)
{
  const auto t = readCsv(path);
  std::vector<int> steps;
  for (const auto& row : t.rows) {
    const int s = static_cast<int>(toNumber(row.at("step")));
    if (steps.empty() || steps.back() != s) steps.push_back(s);
    for (const auto& [column, field] : row) {
      if (field.empty()) continue;
      INFO(path << " " << column << " = " << field);
      for (const char* bad : {"inf", "-inf", "nan", "-nan", "+inf"}) CHECK(field != bad);
      const char c = field[0];
      if (!(c == '-' || c == '.' || (c >= '0' && c <= '9'))) continue;  // a label
      INFO(path << " " << column << " = " << field);
      CHECK(std::isfinite(toNumber(field)));
    }
  }
  return steps;
}

}  // namespace

TEST_CASE("a step whose results overflow double precision stops the run with exit 4, naming the step and the quantity")
{
  struct Case {
    const char* name;
    std::function<json()> config;
    const char* quantity;
  };
  const std::vector<Case> cases = {
      {"velocity_1e200", [] {
         json j = fourBar();
         j["motion"]["driven"][0]["velocity"] = 1e200;  // qd^2 in the accelerations overflows
         return j;
       }, "acceleration of joint 'j2'"},
      {"mass_1e308", [] {
         json j = fourBar();
         j["links"][1]["mass"] = 1e308;
         j["links"][1]["com"] = {1, 0, 0};
         return j;
       }, "reactions of joint 'j1'"},  // reactions.csv: fx of j1 comes before its effort
      {"gravity_1e308", [] {
         json j = fourBar();
         j["links"][1]["mass"] = 1;
         j["gravity"] = {0, -1e308, 0};
         return j;
       }, "reactions of joint 'j1'"},
      {"load_moment_1e300", [] {
         json j = sliderCrank();
         j["loads"] = json::array({{{"link", "rod"}, {"point", {1, 0, 0}}, {"moment", {0, 0, 1e300}}}});
         return j;
       }, "wrench_imbalance (the dynamics self-check)"},
  };
  for (const auto& c : cases) {
    INFO(c.name);
    const std::string config = writeJson(std::string(c.name) + ".json", c.config());
    const std::string out = root() + "/" + c.name + ".out";
    fs::remove_all(out);
    const auto r = mlrobot({"run", config, "-o", out}, c.name);
    INFO(r.err);
    CHECK(r.exit_code == 4);
    checkOneLine(r.err);
    CHECK(has(r.err, config + ": step 1: " + c.quantity +
                              ": not finite (the inputs overflow double precision); no step is complete"));
    // The tables are there, with no step: nothing of the failed step.
    for (const char* t : kTables) {
      INFO(t);
      REQUIRE(fs::exists(out + "/" + t));
      CHECK(stepsOf(out + "/" + t).empty());
    }
  }
}

TEST_CASE("an overflow on step 4 keeps steps 1-3 complete and finite in every table")
{
  // An open prismatic joint whose position, (k - 1) * 6e307, overflows on step 4.
  const json j = json::parse(R"({"mlrobot": 1, "name": "slide",
    "links": [{"name": "carriage", "mass": 1}],
    "joints": [{"name": "slide", "type": "prismatic", "parent": "ground", "child": "carriage", "dh": {"a": 0}}],
    "points": [{"name": "P", "link": "carriage", "position": [0, 0, 0]}],
    "motion": {"steps": 6, "driven": [{"joint": "slide", "position": 0, "increment": 6e307}]}})");
  const std::string config = writeJson("slide_overflow.json", j);
  const std::string out = root() + "/slide_overflow.out";
  fs::remove_all(out);
  const auto r = mlrobot({"run", config, "-o", out}, "slide_overflow");
  INFO(r.err);
  CHECK(r.exit_code == 4);
  checkOneLine(r.err);
  CHECK(has(r.err, ": step 4: position of joint 'slide': not finite (the inputs overflow double "
                        "precision); steps 1-3 are complete in the tables"));
  for (const char* t : kTables) {
    INFO(t);
    CHECK(stepsOf(out + "/" + t) == std::vector<int>{1, 2, 3});
  }
  // The library reports it in the outcome, and the tables in memory stop at the same step.
  const RunConfig c = loadRunConfig(config);
  const RunArrays a = runInMemory(c);
  CHECK_FALSE(a.outcome.ok());
  CHECK(a.outcome.failure.status == SolveStatus::Ok);  // the loops are not what failed
  CHECK(a.outcome.non_finite == "position of joint 'slide'");
  CHECK(a.outcome.failed_step == 4);
  CHECK(a.outcome.steps_completed == 3);
  for (const auto& t : a.tables) {
    CHECK(t.steps == 3);
    for (std::size_t i = 0; i < t.values.size(); ++i)
      if (t.layout.present[i % static_cast<std::size_t>(t.layout.size())]) CHECK(std::isfinite(t.values[i]));
  }
}

TEST_CASE("solver settings have bounds, in a file and in a RunConfig built by hand")
{
  auto error = [](const json& solver) {
    json j = fourBar();
    j["solver"] = solver;
    try {
      (void)parseRunConfig(j.dump(), "test.json", kSource + "/data/examples");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK(error({{"tolerance", 1e-3}}).empty());
  CHECK(error({{"tolerance", 1e300}}) ==
        "test.json: solver.tolerance: expected a positive number at most 0.001 (relative to the loop size), got 1e+300");
  CHECK(has(error({{"tolerance", 1.0001e-3}}), "solver.tolerance: expected a positive number at most 0.001"));
  CHECK(has(error({{"tolerance", 0}}), "solver.tolerance: expected a positive number"));
  CHECK(error({{"max_iterations", 1000}}).empty());
  CHECK(error({{"max_iterations", 1}}).empty());
  CHECK(error({{"max_iterations", 1001}}) == "test.json: solver.max_iterations: expected an integer from 1 to 1000, got 1001");
  CHECK(error({{"dead_point_tolerance", 0.5}}).empty());
  CHECK(error({{"dead_point_tolerance", 0}}) == "test.json: solver.dead_point_tolerance: expected a number in (0, 1), got 0");
  CHECK(has(error({{"dead_point_tolerance", 1}}), "expected a number in (0, 1), got 1"));

  // A RunConfig built by hand gets the same bounds as std::invalid_argument.
  RunConfig c = loadRunConfig(kSource + "/data/examples/four_bar.json");
  const std::string out = root() + "/hand_made";
  c.solver.tolerance = 1e300;
  CHECK_THROWS_AS(runAnalysis(c, out), std::invalid_argument);
  CHECK_THROWS_AS(runInMemory(c), std::invalid_argument);
  c.solver.tolerance = 1e-12;
  c.solver.max_iterations = 100000;
  CHECK_THROWS_AS(runInMemory(c), std::invalid_argument);
  c.solver.max_iterations = 50;
  c.solver.dead_point_tolerance = 0;
  CHECK_THROWS_AS(runInMemory(c), std::invalid_argument);
  c.solver.dead_point_tolerance = 1e-6;
  CHECK(runInMemory(c).outcome.ok());
}

TEST_CASE("a huge angle estimate closes: revolute unknowns are iterated wrapped")
{
  // 1e12 degrees: its spacing in double is 1.2e-4 degrees, so Newton on the angle itself could not
  // close below 1e-9 (the closure once stagnated at 8e-7, and the run refused it). The closure
  // takes the whole turns off, iterates, and puts them back: every step closes (below
  // 1e-9 of the loop's size here; to the tolerance in test_continuation's million steps), and the
  // joints table continues from the estimate's turns.
  json j = fourBar();
  j["motion"]["estimates"]["j2"] = 1e12;
  const RunConfig c = parseRunConfig(j.dump(), "huge.json", kSource + "/data/examples");
  const RunArrays a = runInMemory(c);
  REQUIRE(a.outcome.ok());
  const TableArray& solver = a.table(Table::Solver);
  for (int step = 0; step < solver.steps; ++step)
    CHECK(solver.at(step, 0, kSolverResidual) / c.model.loops[0].length_scale <= 1e-9);
  const TableArray& joints = a.table(Table::Joints);
  int j2 = -1;
  for (int r = 0; r < joints.layout.rows(); ++r)
    if (joints.layout.labels[static_cast<std::size_t>(r) * joints.layout.label_columns.size()] == "j2") j2 = r;
  REQUIRE(j2 >= 0);
  // From the estimate's turn by Newton's correction (the wrapped start to the solution): less than
  // two turns.
  CHECK(std::abs(joints.at(0, j2, 0) - 1e12) < 720);
}

TEST_CASE("a 1e5-deep nesting fails at once, in bounded memory")
{
  const int n = 100000;
  const std::string arrays = writeText("deep_arrays.json", std::string(n, '[') + std::string(n, ']'));
  std::string objects;
  for (int i = 0; i < n; ++i) objects += "{\"a\":";
  objects += "1" + std::string(n, '}');
  const std::string objs = writeText("deep_objects.json", objects);
  std::string xml = "<robot name=\"r\"><link name=\"a\">";
  for (int i = 0; i < n; ++i) xml += "<x>";
  for (int i = 0; i < n; ++i) xml += "</x>";
  xml += "</link></robot>";
  const std::string urdf = writeText("deep.urdf", xml);
  const std::string urdf_config =
      writeJson("deep_urdf.json", {{"mlrobot", 1}, {"robot", "deep.urdf"},
                                   {"motion", {{"steps", 1}, {"driven", json::array({{{"joint", "j"}, {"position", 0}}})}}}});
  const std::vector<std::pair<std::string, std::string>> cases = {
      {arrays, "arrays and objects nested deeper than 64 levels (the nesting-depth limit)"},
      {objs, "arrays and objects nested deeper than 64 levels (the nesting-depth limit)"},
      {urdf_config, "deep.urdf: XML elements nested deeper than 100 levels"},
  };
  for (const auto& [file, message] : cases) {
    INFO(file);
    // Under a 512 MiB address-space limit (the quadratic key-path tracker took 3.3 GB for 200 KB).
    const auto start = std::chrono::steady_clock::now();
    const auto r = runCommand({"sh", "-c", "ulimit -v 524288 && exec timeout 20 \"$0\" \"$@\"", MIXEDLOOP_MLROBOT,
                               "check", file},
                              root() + "/deep");
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    INFO(r.err);
    CHECK(r.exit_code == 3);
    checkOneLine(r.err);
    CHECK(has(r.err, message));
    WARN("1e5-deep " << fs::path(file).filename().string() << ": exit " << r.exit_code << " in " << seconds << " s");
  }
  // In the library, the key path is built only for the message, of the 64 levels it names.
  try {
    (void)parseRunConfig(std::string(n, '[') + std::string(n, ']'), "deep.json", "");
    FAIL("no error");
  } catch (const InputError& e) {
    std::string expected = "deep.json: ";
    for (int i = 0; i < 64; ++i) expected += "[0]";
    CHECK(std::string(e.what()) == expected + ": arrays and objects nested deeper than 64 levels (the nesting-depth limit)");
  }
  // 64 levels are accepted (here: a description that is not a string, refused as such).
  json j = fourBar();
  json deep = "x";
  for (int i = 0; i < 62; ++i) deep = json::array({deep});
  j["motion"]["description"] = deep;  // the document, motion and 62 arrays: 64 levels
  try {
    (void)parseRunConfig(j.dump(), "d.json", kSource + "/data/examples");
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()) == "d.json: motion.description: expected a string, got an array");
  }
}

TEST_CASE("/dev/zero, a FIFO and a directory as CONFIG and as robot: exit 3 at once")
{
  const std::string fifo = root() + "/input.fifo";
  fs::remove(fifo);
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  const std::string dir = root() + "/a_directory.json";
  fs::create_directories(dir);
  const std::vector<std::pair<std::string, std::string>> inputs = {
      {"/dev/zero", "not a regular file (a character device)"},
      {fifo, "not a regular file (a FIFO)"},
      {dir, "not a regular file (a directory)"},
  };
  for (const auto& [path, what] : inputs) {
    INFO(path);
    for (const char* command : {"run", "check"}) {
      std::vector<std::string> args{command, path};
      if (std::string(command) == "run") args.insert(args.end(), {"-o", root() + "/special.out"});
      const auto r = mlrobot(args, "special");
      INFO(r.err);
      CHECK(r.exit_code == 3);  // 124 if it blocked
      CHECK(r.err == "mlrobot: error: " + path + ": " + what + "\n");
    }
    json j = fourBar();
    j.erase("links");
    j.erase("joints");
    j["robot"] = path;
    const std::string config = writeJson("special_robot.json", j);
    const auto r = mlrobot({"run", config, "-o", root() + "/special.out"}, "special_robot");
    INFO(r.err);
    CHECK(r.exit_code == 3);
    CHECK(r.err == "mlrobot: error: " + path + ": " + what + "\n");
  }
  CHECK_FALSE(fs::exists(root() + "/special.out"));
  // The library refuses them the same way (the FIFO without blocking: no writer ever opens it).
  CHECK_THROWS_WITH(loadRunConfig(fifo), fifo + ": not a regular file (a FIFO)");
  CHECK_THROWS_WITH(loadUrdfBuilder("/dev/zero"), "/dev/zero: not a regular file (a character device)");
  SweepSpec spec;
  spec.parameters.push_back(SweepParameter{"motion.driven[0].velocity", {1.0, 2.0}});
  CHECK_THROWS_WITH(runSweep(fifo, spec), fifo + ": not a regular file (a FIFO)");
}

TEST_CASE("the input size limit: 64 MiB by default, MIXEDLOOP_MAX_INPUT_SIZE to change it")
{
  const std::string config = kSource + "/data/examples/four_bar.json";
  const auto size = fs::file_size(config);
  auto r = runCommand({"env", "MIXEDLOOP_MAX_INPUT_SIZE=500", MIXEDLOOP_MLROBOT, "check", config}, root() + "/size");
  CHECK(r.exit_code == 3);
  CHECK(r.err == "mlrobot: error: " + config + ": the file is " + std::to_string(size) +
                     " bytes, more than the input size limit of 500 bytes (set MIXEDLOOP_MAX_INPUT_SIZE to change it)\n");
  r = runCommand({"env", "MIXEDLOOP_MAX_INPUT_SIZE=" + std::to_string(size), MIXEDLOOP_MLROBOT, "check", config},
                 root() + "/size");
  CHECK(r.exit_code == 0);
  r = runCommand({"env", "MIXEDLOOP_MAX_INPUT_SIZE=64k", MIXEDLOOP_MLROBOT, "check", config}, root() + "/size");
  CHECK(r.exit_code == 3);
  CHECK(r.err == "mlrobot: error: MIXEDLOOP_MAX_INPUT_SIZE: expected a positive number of bytes, got '64k'\n");
  // A URDF robot too.
  const std::string urdf_config = kSource + "/data/urdf/fourbar.json";
  r = runCommand({"env", "MIXEDLOOP_MAX_INPUT_SIZE=1000", MIXEDLOOP_MLROBOT, "check", urdf_config}, root() + "/size");
  CHECK(r.exit_code == 3);
  CHECK(has(r.err, "fourbar.urdf: the file is "));
  CHECK(has(r.err, "more than the input size limit of 1000 bytes"));
  // The default: a sparse file of 64 MiB and one byte is refused by its size, before any read.
  const std::string big = root() + "/big.json";
  {
    std::ofstream(big) << "{";
  }
  fs::resize_file(big, (64u << 20) + 1);
  const auto start = std::chrono::steady_clock::now();
  r = mlrobot({"check", big}, "big");
  CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(10));
  CHECK(r.exit_code == 3);
  CHECK(r.err == "mlrobot: error: " + big + ": the file is 67108865 bytes, more than the input size limit of "
                                            "67108864 bytes (set MIXEDLOOP_MAX_INPUT_SIZE to change it)\n");
  fs::remove(big);
}

TEST_CASE("names with NUL, newline or another control character are refused with the key path")
{
  struct Case {
    const char* what;
    std::function<void(json&)> change;
    const char* path;
  };
  const std::string nul("P\0x", 3);
  const std::vector<Case> cases = {
      {"robot name newline", [](json& j) { j["name"] = "four\nbar"; }, "name"},
      {"link name newline", [](json& j) {
         j["links"][1]["name"] = "cou\npler";
         j["joints"][1]["child"] = "cou\npler";
         j["joints"][2]["parent"] = "cou\npler";
         j["points"][0]["link"] = "cou\npler";
       }, "links[1].name"},
      {"joint name NUL", [&](json& j) { j["joints"][0]["name"] = std::string("j\0" "1", 3); }, "joints[0].name"},
      {"loop (cut joint) name newline", [](json& j) {
         j["joints"][3]["name"] = "j4\nmlrobot: forged";
         j["motion"]["estimates"].erase("j4");
       }, "joints[3].name"},
      {"point name NUL", [&](json& j) { j["points"][0]["name"] = nul; }, "points[0].name"},
      {"reference with a tab", [](json& j) { j["joints"][1]["parent"] = "crank\t"; }, "joints[1].parent"},
      {"load link newline", [](json& j) { j["loads"] = json::array({{{"link", "crank\n"}}}); }, "loads[0].link"},
      {"driven joint DEL", [](json& j) { j["motion"]["driven"][0]["joint"] = "j1\x7f"; }, "motion.driven[0].joint"},
      {"output directory NUL", [](json& j) { j["output"]["directory"] = std::string("out\0/etc", 8); }, "output.directory"},
      {"length unit newline", [](json& j) { j["units"]["length"] = "m\n"; }, "units.length"},
  };
  for (const auto& c : cases) {
    INFO(c.what);
    json j = fourBar();
    c.change(j);
    const std::string config = writeJson("name.json", j);  // JSON escapes: \u0000, \n
    const std::string out = root() + "/name.out";
    fs::remove_all(out);
    const auto r = mlrobot({"run", config, "-o", out}, "name");
    INFO(r.err);
    CHECK(r.exit_code == 3);
    checkOneLine(r.err);
    CHECK(has(r.err, config + ": " + c.path + ": "));
    CHECK(has(r.err, "must be printable"));
    CHECK((has(r.err, "contains NUL") || has(r.err, "contains a control character")));
    CHECK_FALSE(has(r.err, "\nmlrobot: forged"));
    CHECK_FALSE(fs::exists(out));
  }
  // A key is not a name, but it is quoted in messages: escaped, one line.
  json j = fourBar();
  j["links"][0]["colour\nmlrobot: error: forged"] = 1;
  const auto r = mlrobot({"run", writeJson("key.json", j)}, "key");
  CHECK(r.exit_code == 3);
  checkOneLine(r.err);
  CHECK(has(r.err, "links[0].colour\\x0amlrobot: error: forged: unknown key"));
  // UTF-8 names pass.
  json u = fourBar();
  u["points"][0]["name"] = "Punkt \xc3\xa4";
  CHECK(mlrobot({"check", writeJson("utf8.json", u)}, "utf8").exit_code == 0);
}

TEST_CASE("URDF names with a newline (&#10;) are refused naming the element")
{
  const std::string urdf_base = [] {
    std::ifstream in(kSource + "/data/urdf/fourbar.urdf");
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }();
  REQUIRE(has(urdf_base, "name=\"coupler\""));
  REQUIRE(has(urdf_base, "<loop name=\"j4\""));
  struct Case {
    const char* what;
    std::string from, to, element;
  };
  const std::vector<Case> cases = {
      {"link", "\"coupler\"", "\"cou&#10;pler\"", "link (line "},
      {"joint", "joint name=\"j2\"", "joint name=\"j&#10;2\"", "joint (line "},
      {"loop", "<loop name=\"j4\"", "<loop name=\"j4&#10;mlrobot: forged\"", "loop (line "},
      {"robot", "<robot name=\"", "<robot name=\"&#13;", "robot: name: name '\\x0d"},
      {"child link reference", "<child link=\"crank\"/>", "<child link=\"cr&#9;ank\"/>", ": <child>: link: name 'cr\\x09ank'"},
  };
  for (const auto& c : cases) {
    INFO(c.what);
    std::string text = urdf_base;
    for (std::size_t at = text.find(c.from); at != std::string::npos; at = text.find(c.from, at + c.to.size()))
      text.replace(at, c.from.size(), c.to);
    const std::string urdf = writeText("name.urdf", text);
    try {
      (void)loadUrdfBuilder(urdf);
      FAIL("no error");
    } catch (const InputError& e) {
      const std::string what = e.what();
      INFO(what);
      CHECK(what.rfind(urdf + ": ", 0) == 0);
      CHECK(has(what, c.element));
      CHECK(has(what, "names must be printable"));
      CHECK(what.find('\n') == std::string::npos);
    }
  }
}

TEST_CASE("URDF cycles of parent links and bad inertial numbers are refused before urdfdom")
{
  auto error = [](const std::string& name, const std::string& text) {
    const std::string p = writeText(name + ".urdf", text);
    try {
      (void)loadUrdfBuilder(p);
    } catch (const InputError& e) {
      return std::string(e.what()).substr(p.size() + 2);
    }
    return std::string();
  };
  const std::string links = "<link name=\"a\"/><link name=\"b\"/><link name=\"c\"/><link name=\"d\"/>";
  auto joint = [](const char* name, const char* parent, const char* child) {
    return std::string("<joint name=\"") + name + "\" type=\"fixed\"><parent link=\"" + parent +
           "\"/><child link=\"" + child + "\"/></joint>";
  };
  // b -> c -> d -> b (as parents), off the root a: urdfdom would build the cycle and leak it.
  CHECK(error("cycle3", "<robot name=\"r\">" + links + joint("j1", "b", "c") + joint("j2", "c", "d") +
                            joint("j3", "d", "b") + "</robot>") ==
        "not connected to the root link 'a' through <joint>s: 'b', 'c', 'd' (joints 'j3', 'j2', 'j1' form a "
        "cycle of parent links ('b' -> 'd' -> 'c' -> 'b')): the <joint>s of a URDF must form a tree; declare a "
        "loop-closing joint as <loop>");
  // A link that is its own parent, with a child hanging off it.
  CHECK(error("self", "<robot name=\"r\">" + links + joint("j1", "a", "b") + joint("j2", "c", "c") +
                          joint("j3", "c", "d") + "</robot>") ==
        "not connected to the root link 'a' through <joint>s: 'c', 'd' (joint 'j2' forms a cycle of parent links "
        "('c' -> 'c')): the <joint>s of a URDF must form a tree; declare a loop-closing joint as <loop>");
  // A cycle and two roots: the cycle is named without a root.
  CHECK(has(error("two_roots_cycle", "<robot name=\"r\">" + links + joint("j1", "c", "d") +
                                              joint("j2", "d", "c") + "</robot>"),
                 "joints 'j2', 'j1' form a cycle of parent links ('c' -> 'd' -> 'c')"));
  // A tree is fine.
  CHECK(error("tree", "<robot name=\"r\">" + links + joint("j1", "a", "b") + joint("j2", "b", "c") +
                          joint("j3", "a", "d") + "</robot>").empty());

  auto inertial = [&](const std::string& name, const std::string& body) {
    return error(name, "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"><inertial>" + body +
                           "</inertial></link>" + joint("j1", "a", "b") + "</robot>");
  };
  const std::string inertia = "<inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/>";
  CHECK(inertial("good", "<mass value=\"2\"/>" + inertia).empty());
  CHECK(inertial("mass_text", "<mass value=\"two\"/>" + inertia) ==
        "link 'b': <inertial>: <mass> value 'two': expected a finite number");
  CHECK(inertial("mass_inf", "<mass value=\"1e999\"/>" + inertia) ==
        "link 'b': <inertial>: <mass> value '1e999': expected a finite number");
  CHECK(inertial("mass_nan", "<mass value=\"nan\"/>" + inertia) ==
        "link 'b': <inertial>: <mass> value 'nan': expected a finite number");
  CHECK(inertial("mass_trailing", "<mass value=\"2 kg\"/>" + inertia) ==
        "link 'b': <inertial>: <mass> value '2 kg': expected a finite number");
  CHECK(inertial("inertia_text", "<mass value=\"2\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"x\" iyz=\"0\" izz=\"1\"/>") ==
        "link 'b': <inertial>: <inertia> iyy 'x': expected a finite number");
  CHECK(inertial("origin_text", "<origin xyz=\"0 0 a\"/><mass value=\"2\"/>" + inertia) ==
        "link 'b': <inertial>: <origin>: xyz '0 0 a': expected 3 numbers");
  CHECK(has(error("two_inertials", "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"><inertial><mass value=\"1\"/>" +
                                            inertia + "</inertial><inertial><mass value=\"1\"/>" + inertia +
                                            "</inertial></link>" + joint("j1", "a", "b") + "</robot>"),
                 "link 'b': <inertial>: more than one <inertial>"));
  // A <mass> without value is left to urdfdom, which refuses it cleanly (no leak) and says so.
  CHECK(has(inertial("mass_no_value", "<mass/>" + inertia), "rejected by urdfdom: Inertial: mass element must have value attribute"));
}

namespace {

/// A chain of n revolute links, every joint driven, one step: as JSON, or as a URDF and the
/// configuration that names it.
std::string chainJson(int n)
{
  json links = json::array(), joints = json::array(), driven = json::array();
  for (int i = 1; i <= n; ++i) {
    const std::string l = "l" + std::to_string(i), j = "j" + std::to_string(i);
    links.push_back({{"name", l}, {"mass", 1.0}});
    joints.push_back({{"name", j}, {"type", "revolute"}, {"parent", i == 1 ? "ground" : "l" + std::to_string(i - 1)},
                      {"child", l}, {"dh", {{"a", 0.1}, {"alpha", 30}}}});
    driven.push_back({{"joint", j}, {"position", 1.0}});
  }
  return writeText("chain" + std::to_string(n) + ".json",
                   json{{"mlrobot", 1}, {"links", links}, {"joints", joints},
                        {"motion", {{"steps", 1}, {"driven", driven}}}}.dump());
}

std::string chainUrdf(int n)
{
  std::string x = "<robot name=\"chain\"><link name=\"base\"/>\n";
  json driven = json::array();
  for (int i = 1; i <= n; ++i) {
    const std::string l = "l" + std::to_string(i), j = "j" + std::to_string(i);
    x += "<link name=\"" + l + "\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\" "
         "ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n<joint name=\"" + j + "\" type=\"revolute\"><parent link=\"" +
         (i == 1 ? std::string("base") : "l" + std::to_string(i - 1)) + "\"/><child link=\"" + l +
         "\"/><origin xyz=\"0.1 0 0\" rpy=\"0.5 0 0\"/><axis xyz=\"0 0 1\"/><limit effort=\"1\" velocity=\"1\" lower=\"-3\" upper=\"3\"/></joint>\n";
    driven.push_back({{"joint", j}, {"position", 1.0}});
  }
  const std::string name = "chain" + std::to_string(n);
  writeText(name + ".urdf", x + "</robot>\n");
  return writeText(name + "_urdf.json",
                   json{{"mlrobot", 1}, {"robot", name + ".urdf"}, {"motion", {{"steps", 1}, {"driven", driven}}}}.dump());
}

std::string manyPoints(int n)
{
  json j = fourBar();
  j["points"] = json::array();
  for (int i = 0; i < n; ++i)
    j["points"].push_back({{"name", "P" + std::to_string(i)}, {"link", "coupler"}, {"position", {0.001 * i, 0.5, 0}}});
  return writeText("points" + std::to_string(n) + ".json", j.dump());
}

/// `mlrobot check FILE`, which must succeed; its time and peak memory.
mixedloop_test::MeasuredResult check(const std::string& file)
{
  const auto r = runMeasured({MIXEDLOOP_MLROBOT, "check", file}, root() + "/measured");
  INFO(file << "\n" << r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(has(r.out, "steps: 1"));
  return r;
}

}  // namespace

TEST_CASE("reading and building a model is linear in its size: long chains and many points")
{
  const std::vector<int> sizes = {5000, 10000, 20000};
  for (const auto& [form, make] : std::vector<std::pair<std::string, std::function<std::string(int)>>>{
           {"JSON", chainJson}, {"URDF", chainUrdf}}) {
    std::vector<mixedloop_test::MeasuredResult> r;
    for (int n : sizes) r.push_back(check(make(n)));
    for (std::size_t i = 0; i < sizes.size(); ++i)
      WARN(form << " chain of " << sizes[i] << " links: mlrobot check in " << r[i].seconds << " s, peak RSS "
                << r[i].peak_rss_kb << " KB");
    // 4x the links: linear memory gives at most 4x (less with the process's fixed part), a list
    // per link of the joints above it about 16x.
    const double ratio = double(r.back().peak_rss_kb) / double(r.front().peak_rss_kb);
    INFO(form << " peak memory ratio, " << sizes.back() << " to " << sizes.front() << " links: " << ratio);
    CHECK(ratio < 6);
    WARN(form << " chain: time ratio " << r.back().seconds / r.front().seconds << " for 4x the links");
  }
  const auto half = check(manyPoints(50000));
  const auto full = check(manyPoints(100000));
  WARN("1e5 points: mlrobot check in " << full.seconds << " s (5e4: " << half.seconds << " s, ratio "
                                        << full.seconds / half.seconds << "), peak RSS " << full.peak_rss_kb << " KB");
  CHECK(double(full.peak_rss_kb) / double(half.peak_rss_kb) < 3);
}
