// The JSON run configuration (DESIGN.md section 4): defaults, angle units, cylindrical arrays,
// placements, the link output frame, and the key path named by every error.

#include "test_paths.hpp"
#include "catch.hpp"
#include "io/csv_reader.hpp"
#include "support/thesis_robot.hpp"

#include <mixedloop/io.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <functional>
#include <set>
#include <string>

using namespace mixedloop;
using nlohmann::json;

namespace {

const double kPi = 3.14159265358979323846;

/// A valid four-bar with one open-chain link, in degrees; tests change one thing in it.
json fourBar()
{
  return json::parse(R"({
    "mlrobot": 1,
    "units": {"angle": "deg"},
    "links": [{"name": "crank"}, {"name": "coupler"}, {"name": "rocker"}, {"name": "arm"}],
    "joints": [
      {"name": "j1", "type": "revolute", "parent": "ground", "child": "crank", "dh": {"a": 1.0}},
      {"name": "j2", "type": "revolute", "parent": "crank", "child": "coupler", "dh": {"a": 3.0}},
      {"name": "j3", "type": "revolute", "parent": "coupler", "child": "rocker", "dh": {"a": 2.0}},
      {"name": "j4", "type": "revolute", "parent": "rocker", "child": "ground", "dh": {"a": 3.0}},
      {"name": "j5", "type": "revolute", "parent": "rocker", "child": "arm", "dh": {"a": 0.5}}
    ],
    "points": [{"name": "P", "link": "coupler", "position": [-1.5, 0.5, 0]}],
    "motion": {
      "steps": 3,
      "driven": [{"joint": "j1", "position": 60, "increment": 5, "velocity": 2, "acceleration": 0.5},
                 {"joint": "j5", "position": 10}],
      "estimates": {"j2": 160, "j3": -80, "j4": -130}
    }
  })");
}

RunConfig parse(const json& j) { return parseRunConfig(j.dump(), "test.json", ""); }

/// The message of the InputError that parsing `text` throws ("" if none).
std::string errorOfText(const std::string& text)
{
  try {
    parseRunConfig(text, "test.json", "");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
std::string errorOf(const json& j) { return errorOfText(j.dump()); }

int var(const Model& m, const std::string& joint, VariableKind k = VariableKind::Theta)
{
  const auto& j = m.joints[static_cast<std::size_t>(m.findJoint(joint))];
  return k == VariableKind::Theta ? j.var_theta : j.var_s;
}

const DrivenMotion& drivenOf(const RunConfig& c, int variable)
{
  for (const auto& d : c.motion)
    if (d.variable == variable) return d;
  throw std::runtime_error("not driven");
}

}  // namespace

TEST_CASE("defaults of an almost empty configuration")
{
  json j = fourBar();
  j.erase("units");
  j.erase("points");
  j["motion"].erase("estimates");
  j["motion"]["driven"][0] = json{{"joint", "j1"}, {"position", 1.0}};
  const RunConfig c = parse(j);
  CHECK(c.path == "test.json");
  CHECK(c.units.length == "m");
  CHECK(c.units.angle == AngleUnit::Radian);
  CHECK(c.output_directory == "out");
  CHECK(c.output_frame == OutputFrame::Base);
  CHECK(c.steps == 3);
  CHECK(c.model.gravity.isZero(0.0));
  CHECK(c.points.empty());
  CHECK(c.loads.empty());
  const SolverSettings dflt;
  CHECK(c.solver.tolerance == dflt.tolerance);
  CHECK(c.solver.max_iterations == dflt.max_iterations);
  CHECK(c.solver.dead_point_tolerance == dflt.dead_point_tolerance);
  REQUIRE(c.q_start.size() == c.model.nv());
  CHECK(c.q_start.isZero(0.0));
  const DrivenMotion& d = drivenOf(c, var(c.model, "j1"));
  CHECK(d.position == 1.0);  // radians by default
  CHECK(d.increment == 0.0);
  CHECK(d.velocity == 0.0);
  CHECK(d.acceleration == 0.0);
  for (const auto& l : c.model.links) {
    CHECK(l.inertia.mass == 0.0);
    CHECK(l.inertia.inertia.isZero(0.0));
  }
}

TEST_CASE("units.angle applies to positions, increments, estimates, DH angles and rpy, not to rates")
{
  json deg = fourBar();
  deg["joints"][4]["dh"] = {{"a", 0.5}, {"alpha", 30}, {"theta", 45}, {"s", 0.25}};
  deg["joints"][1] = json::parse(R"({"name": "j2", "type": "revolute", "parent": "crank",
      "child": "coupler", "origin": {"xyz": [0, 0, 0], "rpy": [10, 20, 30]}, "axis": [0, 0, 1],
      "child_origin": {"xyz": [-3, 0, 0], "rpy": [0, 0, 90]}})");
  json rad = deg;
  rad["units"]["angle"] = "rad";
  const double d = kPi / 180.0;
  rad["joints"][4]["dh"]["alpha"] = 30 * d;
  rad["joints"][4]["dh"]["theta"] = 45 * d;
  rad["joints"][1]["origin"]["rpy"] = {10 * d, 20 * d, 30 * d};
  rad["joints"][1]["child_origin"]["rpy"] = {0, 0, 90 * d};
  rad["motion"]["driven"][0]["position"] = 60 * d;
  rad["motion"]["driven"][0]["increment"] = 5 * d;
  rad["motion"]["driven"][1]["position"] = 10 * d;
  for (const char* k : {"j2", "j3", "j4"})
    rad["motion"]["estimates"][k] = rad["motion"]["estimates"][k].get<double>() * d;
  const RunConfig a = parse(deg), b = parse(rad);
  CHECK(a.units.angle == AngleUnit::Degree);
  for (int i = 0; i < a.model.njoints(); ++i) {
    INFO("joint " << a.model.joints[static_cast<std::size_t>(i)].name);
    CHECK(a.model.joints[static_cast<std::size_t>(i)].pre.isApprox(b.model.joints[static_cast<std::size_t>(i)].pre, 1e-14));
    CHECK(a.model.joints[static_cast<std::size_t>(i)].post.isApprox(b.model.joints[static_cast<std::size_t>(i)].post, 1e-14));
  }
  CHECK(a.q_start.isApprox(b.q_start, 1e-14));
  const int v1 = var(a.model, "j1");
  CHECK(drivenOf(a, v1).position == Approx(60 * d).epsilon(1e-14));
  CHECK(drivenOf(a, v1).increment == Approx(5 * d).epsilon(1e-14));
  CHECK(drivenOf(a, v1).velocity == 2.0);  // rad/s in both
  CHECK(drivenOf(a, v1).acceleration == 0.5);
  CHECK(a.q_start[var(a.model, "j3")] == Approx(-80 * d).epsilon(1e-14));
  // The DH placement of j5: Rz(theta) Tz(s) before the motion, Tx(a) Rx(alpha) after it.
  const auto& j5 = a.model.joints[4];
  CHECK(j5.pre.translation().isApprox(Vector3(0, 0, 0.25)));
  CHECK(std::atan2(j5.pre.linear()(1, 0), j5.pre.linear()(0, 0)) == Approx(45 * d));
  CHECK(j5.post.translation().isApprox(Vector3(0.5, 0, 0)));
  CHECK(std::atan2(j5.post.linear()(2, 1), j5.post.linear()(1, 1)) == Approx(30 * d));
}

TEST_CASE("cylindrical joints take [theta, s] arrays for motion and estimates")
{
  json j = fourBar();
  j["joints"][4]["type"] = "cylindrical";
  j["motion"]["driven"][1] = json::parse(
      R"({"joint": "j5", "position": [90, 0.5], "increment": [1, 0.1], "velocity": [2, 0.3], "acceleration": [4, 0.6]})");
  j["joints"][2]["type"] = "cylindrical";  // an unknown in the loop
  j["motion"]["estimates"]["j3"] = json::array({-80, 0.02});
  const RunConfig c = parse(j);
  const double d = kPi / 180.0;
  const DrivenMotion& t = drivenOf(c, var(c.model, "j5", VariableKind::Theta));
  const DrivenMotion& s = drivenOf(c, var(c.model, "j5", VariableKind::S));
  CHECK(t.position == Approx(90 * d));
  CHECK(t.increment == Approx(1 * d));
  CHECK(t.velocity == 2.0);
  CHECK(t.acceleration == 4.0);
  CHECK(s.position == 0.5);  // lengths are not converted
  CHECK(s.increment == 0.1);
  CHECK(s.velocity == 0.3);
  CHECK(s.acceleration == 0.6);
  CHECK(c.q_start[var(c.model, "j3", VariableKind::Theta)] == Approx(-80 * d));
  CHECK(c.q_start[var(c.model, "j3", VariableKind::S)] == 0.02);

  j["motion"]["driven"][1]["velocity"] = 2;
  CHECK_THAT(errorOf(j), Catch::Matchers::StartsWith("test.json: motion.driven[1].velocity: expected a 2-element array [theta, s]"));
  j["motion"]["driven"][1]["velocity"] = json::array({1, 2, 3});
  CHECK_THAT(errorOf(j), Catch::Matchers::StartsWith("test.json: motion.driven[1].velocity: expected an array of 2 numbers"));
}

TEST_CASE("links, inertia, points, loads, gravity, output and solver")
{
  json j = fourBar();
  j["links"][1] = json::parse(R"({"name": "coupler", "mass": 2.5, "com": [1.5, 0.1, 0],
      "inertia": {"ixx": 0.1, "iyy": 0.2, "izz": 0.3, "ixy": -0.01, "ixz": 0.02, "iyz": -0.03},
      "description": "a note"})");
  j["loads"] = json::parse(R"([{"link": "rocker", "point": [1, 0, 0], "force": [0, -10, 0]},
      {"link": "coupler", "force": [1, 2, 3], "moment": [4, 5, 6], "frame": "link"}])");
  j["gravity"] = {0, -9.81, 0};
  j["output"] = {{"directory", "results"}, {"frame", "link"}};
  j["solver"] = {{"tolerance", 1e-10}, {"max_iterations", 7}, {"dead_point_tolerance", 1e-5}};
  j["name"] = "demo";
  j["description"] = "top-level note";
  const RunConfig c = parse(j);
  const auto& in = c.model.links[static_cast<std::size_t>(c.model.findLink("coupler"))].inertia;
  CHECK(in.mass == 2.5);
  CHECK(in.com == Vector3(1.5, 0.1, 0));
  Matrix3 expected;
  expected << 0.1, -0.01, 0.02, -0.01, 0.2, -0.03, 0.02, -0.03, 0.3;  // ixy is the (x, y) entry
  CHECK(in.inertia == expected);
  REQUIRE(c.loads.size() == 2);
  CHECK_FALSE(c.loads[0].in_link_frame);
  CHECK(c.loads[0].point == Vector3(1, 0, 0));
  CHECK(c.loads[0].moment.isZero(0.0));
  CHECK(c.loads[1].in_link_frame);
  CHECK(c.loads[1].moment == Vector3(4, 5, 6));
  CHECK(c.model.gravity == Vector3(0, -9.81, 0));
  CHECK(c.output_directory == "results");
  CHECK(c.output_frame == OutputFrame::Link);
  CHECK(c.solver.tolerance == 1e-10);
  CHECK(c.solver.max_iterations == 7);
  CHECK(c.solver.dead_point_tolerance == 1e-5);
  CHECK(c.name == "demo");
  CHECK(c.model.name == "demo");
  REQUIRE(c.points.size() == 1);
  CHECK(c.points[0].position == Vector3(-1.5, 0.5, 0));
}

TEST_CASE("errors name the file and the key path")
{
  struct Case {
    const char* what;
    std::function<void(json&)> change;
    const char* message;  // the start of the expected message
  };
  const std::vector<Case> cases = {
      {"wrong type", [](json& j) { j["joints"][3]["dh"]["a"] = "3"; },
       "test.json: joints[3].dh.a: expected a number, got a string"},
      {"unknown key", [](json& j) { j["links"][2]["colour"] = "red"; },
       "test.json: links[2].colour: unknown key"},
      {"unknown top-level key", [](json& j) { j["motions"] = 1; }, "test.json: motions: unknown key"},
      {"missing key", [](json& j) { j["joints"][0].erase("parent"); },
       "test.json: joints[0]: missing required key 'parent'"},
      {"missing motion", [](json& j) { j.erase("motion"); }, "test.json: missing required key 'motion'"},
      {"schema version", [](json& j) { j["mlrobot"] = 2; }, "test.json: mlrobot: unsupported schema version 2"},
      {"schema version not an integer", [](json& j) { j["mlrobot"] = 1.5; },
       "test.json: mlrobot: expected an integer"},
      {"bool for a number", [](json& j) { j["links"][0]["mass"] = true; },
       "test.json: links[0].mass: expected a number, got a boolean"},
      {"vector size", [](json& j) { j["gravity"] = {0, 1}; },
       "test.json: gravity: expected an array of 3 numbers, got an array of 2"},
      {"vector element", [](json& j) { j["points"][0]["position"][2] = nullptr; },
       "test.json: points[0].position[2]: expected a number, got null"},
      {"rpy element", [](json& j) {
         j["joints"][1] = json::parse(R"({"name": "j2", "type": "revolute", "parent": "crank",
           "child": "coupler", "origin": {"rpy": [0, 0, "x"]}, "axis": [0, 0, 1]})");
       }, "test.json: joints[1].origin.rpy[2]: expected a number, got a string"},
      {"zero axis", [](json& j) {
         j["joints"][1] = json::parse(R"({"name": "j2", "type": "revolute", "parent": "crank",
           "child": "coupler", "axis": [0, 0, 0]})");
       }, "test.json: joints[1].axis: axis is zero"},
      {"no placement", [](json& j) { j["joints"][1].erase("dh"); }, "test.json: joints[1]: missing placement"},
      {"unknown joint type", [](json& j) { j["joints"][1]["type"] = "ball"; },
       "test.json: joints[1].type: unknown joint type 'ball'"},
      {"spherical joint by DH", [](json& j) { j["joints"][1]["type"] = "spherical"; },
       "test.json: joints[1].dh: a spherical joint is given by \"origin\""},
      {"universal joint without axis2", [](json& j) {
         j["joints"][1] = {{"name", "j2"}, {"type", "universal"}, {"parent", "crank"}, {"child", "coupler"},
                           {"origin", {{"xyz", {1, 0, 0}}}}, {"axis", {0, 0, 1}}};
       }, "test.json: joints[1]: a universal joint needs \"axis2\""},
      {"axis2 on a revolute joint", [](json& j) {
         j["joints"][1] = {{"name", "j2"}, {"type", "revolute"}, {"parent", "crank"}, {"child", "coupler"},
                           {"origin", {{"xyz", {1, 0, 0}}}}, {"axis", {0, 0, 1}}, {"axis2", {1, 0, 0}}};
       }, "test.json: joints[1].axis2: only a universal joint has a second axis"},
      {"unknown parent", [](json& j) { j["joints"][1]["parent"] = "crank2"; },
       "test.json: joints[1]: joint 'j2': unknown parent link 'crank2'"},
      {"duplicate joint", [](json& j) { j["joints"][4]["name"] = "j1"; },
       "test.json: joints[4]: duplicate joint name 'j1'"},
      {"ground as a link", [](json& j) { j["links"][0]["name"] = "ground"; },
       "test.json: links[0]: duplicate link name 'ground'"},
      {"negative mass", [](json& j) { j["links"][1]["mass"] = -1; }, "test.json: links[1]: link 'coupler': mass is negative"},
      {"indefinite inertia", [](json& j) { j["links"][1]["inertia"] = {{"ixx", -1}}; },
       "test.json: links[1]: link 'coupler': inertia tensor is not positive semi-definite"},
      {"point on an unknown link", [](json& j) { j["points"][0]["link"] = "nowhere"; },
       "test.json: points[0]: point 'P': unknown link 'nowhere'"},
      {"load on an unknown link", [](json& j) { j["loads"] = json::array({{{"link", "nowhere"}}}); },
       "test.json: loads[0]: unknown link 'nowhere'"},
      {"load frame", [](json& j) { j["loads"] = json::array({{{"link", "crank"}, {"frame", "world"}}}); },
       "test.json: loads[0].frame: unknown frame 'world'"},
      {"driven twice", [](json& j) { j["motion"]["driven"][1]["joint"] = "j1"; },
       "test.json: motion.driven[1]: joint 'j1' is driven twice"},
      {"driven fixed joint", [](json& j) { j["joints"][4]["type"] = "fixed"; },
       "test.json: motion.driven[1]: joint 'j5' is fixed and cannot be driven"},
      {"driven without position", [](json& j) { j["motion"]["driven"][0].erase("position"); },
       "test.json: motion.driven[0]: missing required key 'position'"},
      {"estimate of an unknown joint", [](json& j) { j["motion"]["estimates"]["j9"] = 1; },
       "test.json: motion.estimates.j9: unknown joint 'j9'"},
      {"estimate of a driven joint", [](json& j) { j["motion"]["estimates"]["j5"] = 1; },
       "test.json: motion.estimates.j5: joint 'j5' is driven"},
      {"estimate of a fixed joint", [](json& j) {
         j["links"].push_back({{"name", "tip"}});
         j["joints"].push_back({{"name", "j6"}, {"type", "fixed"}, {"parent", "arm"}, {"child", "tip"}, {"dh", {{"a", 1}}}});
         j["motion"]["estimates"]["j6"] = 1;
       }, "test.json: motion.estimates.j6: joint 'j6' is fixed"},
      {"steps", [](json& j) { j["motion"]["steps"] = 0; }, "test.json: motion.steps: expected at least 1 step, got 0"},
      {"steps out of range", [](json& j) { j["motion"]["steps"] = 18446744073709551615ULL; },
       "test.json: motion.steps: integer out of range"},
      {"steps not an integer", [](json& j) { j["motion"]["steps"] = 2.5; }, "test.json: motion.steps: expected an integer, got 2.5"},
      {"angle unit", [](json& j) { j["units"]["angle"] = "grad"; }, "test.json: units.angle: unknown angle unit 'grad'"},
      {"output frame", [](json& j) { j["output"] = {{"frame", "world"}}; }, "test.json: output.frame: unknown frame 'world'"},
      {"solver iterations", [](json& j) { j["solver"] = {{"max_iterations", 0}}; },
       "test.json: solver.max_iterations: expected an integer from 1 to 1000, got 0"},
      {"solver tolerance", [](json& j) { j["solver"] = {{"tolerance", -1}}; }, "test.json: solver.tolerance: expected a positive number"},
      {"description not a string", [](json& j) { j["joints"][0]["description"] = 3; },
       "test.json: joints[0].description: expected a string, got a number"},
      {"neither driven nor in a loop", [](json& j) { j["motion"]["driven"].erase(1); },
       "test.json: joints[4]: joint 'j5' is neither driven, fixed, nor in a loop"},
      {"not connected", [](json& j) { j["links"].push_back({{"name", "orphan"}}); },
       "test.json: links[4]: not connected to ground through the joint tree: 'orphan'"},
      {"robot and links", [](json& j) { j["robot"] = "r.urdf"; },
       "test.json: links: give the robot either as \"robot\""},
      {"URDF in inches", [](json& j) {
         j.erase("links");
         j.erase("joints");
         j["robot"] = "r.urdf";
         j["units"]["length"] = "in";
       }, "test.json: units.length: a URDF robot is in meters"},
  };
  for (const auto& c : cases) {
    json j = fourBar();
    c.change(j);
    INFO(c.what);
    CHECK_THAT(errorOf(j), Catch::Matchers::StartsWith(c.message));
  }
  // The unchanged configuration is valid.
  CHECK(errorOf(fourBar()).empty());
}

TEST_CASE("errors in the JSON text itself")
{
  const std::string good = fourBar().dump(2);
  // 1e999 overflows a double: nlohmann refuses it while lexing, we name its key path.
  std::string t = good;
  t.replace(t.find("3.0"), 3, "1e999");
  CHECK_THAT(errorOfText(t), Catch::Matchers::StartsWith("test.json: joints[1].dh.a: number is not finite"));
  t = good;
  t.replace(t.find("-130"), 4, "-1e400");
  CHECK_THAT(errorOfText(t), Catch::Matchers::StartsWith("test.json: motion.estimates.j4: number is not finite"));
  t = good;
  t.replace(t.find("-1.5"), 4, "1e999");
  CHECK_THAT(errorOfText(t), Catch::Matchers::StartsWith("test.json: points[0].position[0]: number is not finite"));
  // A tiny number underflows to 0: that is a finite value.
  t = good;
  t.replace(t.find("-1.5"), 4, "1e-999");
  CHECK(errorOfText(t).empty());
  // Duplicate keys would silently keep the last value.
  t = good;
  t.replace(t.find("\"steps\": 3"), 10, "\"steps\": 3, \"steps\": 4");
  CHECK(errorOfText(t) == "test.json: motion.steps: duplicate key");
  // Malformed JSON: position in the text.
  CHECK_THAT(errorOfText("{\n  \"mlrobot\": 1,\n  \"links\": [,]\n}"),
             Catch::Matchers::StartsWith("test.json: malformed JSON: line 3, column"));
  CHECK_THAT(errorOfText(""), Catch::Matchers::StartsWith("test.json: malformed JSON"));
  CHECK(errorOfText("[1, 2]") == "test.json: expected an object, got an array");
}

TEST_CASE("robot: a URDF path relative to the configuration's directory")
{
  json j = fourBar();
  j.erase("links");
  j.erase("joints");
  j["robot"] = "robots/arm.urdf";
  // Whatever the URDF loader says about the file, it is asked for the resolved path.
  std::string msg;
  try {
    parseRunConfig(j.dump(), "cfg/test.json", "cfg");
  } catch (const InputError& e) {
    msg = e.what();
  }
  CHECK(msg.find("cfg/robots/arm.urdf") != std::string::npos);
  j["robot"] = "";
  CHECK(errorOf(j) == "test.json: robot: path is empty");
  j["robot"] = 3;
  CHECK(errorOf(j) == "test.json: robot: expected a string, got a number");
}

TEST_CASE("robot: with a URDF, \"ground\" also names its root link")
{
  const json j = json::parse(R"({
    "mlrobot": 1,
    "robot": "pendulum.urdf",
    "units": {"angle": "deg"},
    "points": [{"name": "pivot", "link": "ground", "position": [0, 0, 1]},
               {"name": "tip", "link": "arm", "position": [1, 0, 0]}],
    "loads": [{"link": "arm", "point": [1, 0, 0], "force": [0, -1, 0]}],
    "motion": {"steps": 2, "driven": [{"joint": "swing", "position": 90, "velocity": 1}]}
  })");
  const std::string dir = std::string(MIXEDLOOP_TEST_DATA_DIR) + "/io";
  const RunConfig c = parseRunConfig(j.dump(), dir + "/pendulum.json", dir);
  REQUIRE(c.model.links.front().name == "base");
  REQUIRE(c.points.size() == 2);
  CHECK(c.points[0].link == 0);
  CHECK(c.model.links[static_cast<std::size_t>(c.points[1].link)].name == "arm");
  CHECK(c.model.links[static_cast<std::size_t>(c.model.findLink("arm"))].inertia.mass == 1.0);
  // units.angle applies to the run file's numbers; the URDF itself is in radians.
  CHECK(drivenOf(c, var(c.model, "swing")).position == Approx(kPi / 2));
  // A load on the ground (by either name) is refused.
  json bad = j;
  bad["loads"][0]["link"] = "ground";
  try {
    parseRunConfig(bad.dump(), "p.json", dir);
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK_THAT(std::string(e.what()), Catch::Matchers::StartsWith("p.json: loads[0]: a load on the ground link has no effect"));
  }
}

TEST_CASE("loadRunConfig reads a file and names it")
{
  const std::string path = std::string(MIXEDLOOP_SOURCE_DIR) + "/data/examples/four_bar.json";
  const RunConfig c = loadRunConfig(path);
  CHECK(c.path == path);
  CHECK(c.model.loops.size() == 1);
  try {
    loadRunConfig(path + ".missing");
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()) == path + ".missing: cannot open the file");
  }
}

TEST_CASE("output frame link: point vectors and link rates resolved in the link frame")
{
  namespace fs = std::filesystem;
  RunConfig c = loadRunConfig(std::string(MIXEDLOOP_SOURCE_DIR) + "/data/examples/slider_crank.json");
  const std::string root = std::string(MIXEDLOOP_BINARY_DIR) + "/io_frames";
  fs::remove_all(root);
  c.output_frame = OutputFrame::Base;
  REQUIRE(runAnalysis(c, root + "/base").ok());
  c.output_frame = OutputFrame::Link;
  REQUIRE(runAnalysis(c, root + "/link").ok());
  using mixedloop_test::readCsv;
  using mixedloop_test::toNumber;
  const auto pb = readCsv(root + "/base/points.csv"), pl = readCsv(root + "/link/points.csv");
  REQUIRE(pb.rows.size() == pl.rows.size());
  REQUIRE(pb.rows.size() == 3);
  const Vector3 local = c.points[0].position;
  auto vec = [](const std::map<std::string, std::string>& r, const char* a, const char* b, const char* cc) {
    return Vector3(toNumber(r.at(a)), toNumber(r.at(b)), toNumber(r.at(cc)));
  };
  bool rotated = false;
  for (std::size_t i = 0; i < pb.rows.size(); ++i) {
    // Position: the point's coordinates in its link's frame, i.e. its given local position.
    CHECK((vec(pl.rows[i], "x", "y", "z") - local).norm() <= 1e-12);
    // Velocity and acceleration: the same vectors, resolved along other axes.
    const Vector3 vb = vec(pb.rows[i], "vx", "vy", "vz"), vl = vec(pl.rows[i], "vx", "vy", "vz");
    const Vector3 ab = vec(pb.rows[i], "ax", "ay", "az"), al = vec(pl.rows[i], "ax", "ay", "az");
    CHECK(vb.norm() == Approx(vl.norm()).epsilon(1e-12));
    CHECK(ab.norm() == Approx(al.norm()).epsilon(1e-12));
    // The rod turns about z: the rotation from base to link is the same for v and a.
    const double angle_v = std::atan2(vb.y(), vb.x()) - std::atan2(vl.y(), vl.x());
    const double angle_a = std::atan2(ab.y(), ab.x()) - std::atan2(al.y(), al.x());
    CHECK(std::remainder(angle_v - angle_a, 2 * kPi) == Approx(0).margin(1e-9));
    rotated = rotated || (vb - vl).norm() > 1e-3;
  }
  CHECK(rotated);  // the two frames do differ
  const auto lb = readCsv(root + "/base/links.csv"), ll = readCsv(root + "/link/links.csv");
  REQUIRE(lb.rows.size() == ll.rows.size());
  for (std::size_t i = 0; i < lb.rows.size(); ++i) {
    // Planar about z: every link's z axis is the base z axis, so w and alpha are unchanged.
    CHECK((vec(lb.rows[i], "wx", "wy", "wz") - vec(ll.rows[i], "wx", "wy", "wz")).norm() <= 1e-12);
    CHECK((vec(lb.rows[i], "alpha_x", "alpha_y", "alpha_z") - vec(ll.rows[i], "alpha_x", "alpha_y", "alpha_z")).norm() <= 1e-12);
  }
}

TEST_CASE("data/kulkarni1985/config.json and the tests' thesis robot (thesis_robot.hpp) are the same mechanism")
{
  // tests/support/thesis_robot.hpp defines the thesis robot in code for the tests and benchmarks;
  // its data must be those of the project's configuration. Matched by name: the two list their
  // links and joints in different orders.
  const RunConfig c = loadRunConfig(std::string(MIXEDLOOP_SOURCE_DIR) + "/data/kulkarni1985/config.json");
  const Model& a = c.model;
  const Model b = test::thesisMechanism<double>();
  REQUIRE(a.nlinks() == b.nlinks());
  REQUIRE(a.njoints() == b.njoints());
  for (const auto& lb : b.links) {
    INFO("link " << lb.name);
    const int la = a.findLink(lb.name);
    REQUIRE(la >= 0);
    const Inertia& ia = a.links[static_cast<std::size_t>(la)].inertia;
    CHECK(ia.mass == lb.inertia.mass);
    CHECK(ia.com == lb.inertia.com);
    CHECK(ia.inertia == lb.inertia.inertia);
  }
  const auto linkName = [](const Model& m, int l) { return m.links[static_cast<std::size_t>(l)].name; };
  for (const auto& jb : b.joints) {
    INFO("joint " << jb.name);
    const int ja_index = a.findJoint(jb.name);
    REQUIRE(ja_index >= 0);
    const auto& ja = a.joints[static_cast<std::size_t>(ja_index)];
    CHECK(ja.type == jb.type);
    CHECK(linkName(a, ja.parent) == linkName(b, jb.parent));
    CHECK(linkName(a, ja.child) == linkName(b, jb.child));
    CHECK((ja.pre.matrix() - jb.pre.matrix()).cwiseAbs().maxCoeff() <= 1e-12);
    CHECK((ja.post.matrix() - jb.post.matrix()).cwiseAbs().maxCoeff() <= 1e-12);
  }
  CHECK(a.gravity == b.gravity);
  std::set<std::string> driven;
  for (int v : c.actuation.driven_variables)
    driven.insert(a.joints[static_cast<std::size_t>(a.variables[static_cast<std::size_t>(v)].joint)].name);
  const auto& expected = test::thesisDrivenJoints();
  CHECK(driven == std::set<std::string>(expected.begin(), expected.end()));
}
