// mlrobot with URDF robots:
// - every bad URDF in data/invalid/ (one defect per file), run through the small configuration
//   beside this test that points at it (tests/urdf/invalid/NAME.json): exit 3, one diagnostic
//   line "mlrobot: error: FILE: what" naming the URDF file and the element, nothing written, and
//   nothing of urdfdom's own console output on the terminal;
// - the URDF configurations of data/urdf/ run and check successfully, as the README shows;
// - a URDF that urdfdom alone refuses for what the analysis does not use (an unnamed <material>,
//   <limit>s without velocity and effort) runs, with one warning per defect, and gives the tables
//   of the same file written completely.

#include "test_paths.hpp"
#include "catch.hpp"
#include "cli/run_command.hpp"

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

using mixedloop_test::runCommand;
namespace fs = std::filesystem;

namespace {

const std::string kSource = MIXEDLOOP_SOURCE_DIR;
const std::string kConfigs = kSource + "/tests/urdf/invalid";

/// What the diagnostic of each bad URDF must say, after "FILE: ".
const std::map<std::string, std::vector<std::string>> kExpected = {
    {"urdf_not_well_formed", {"not well-formed XML (line 13): mismatched element"}},
    {"urdf_missing_link", {"rejected by urdfdom: ", "child link [rocker] of joint [j3] not found"}},
    {"urdf_no_links", {"rejected by urdfdom: No link elements found"}},
    {"urdf_two_parents",
     {"link 'rocker' is the child of joints 'j3' and 'j4': declare the loop-closing one as <loop>"}},
    {"urdf_loop_unknown_link", {"loop 'j4': unknown successor link 'ground'"}},
    {"urdf_loop_joint_unknown_link", {"loop_joint 'j4': unknown link1 link 'rocket'"}},
    {"urdf_floating_joint", {"joint 'j3': unsupported type 'floating'"}},
    {"urdf_loop_missing_type", {"loop 'j4': missing attribute 'type'"}},
    {"urdf_mass_without_value",
     {"rejected by urdfdom: ", "mass element must have value attribute", "Link [crank]"}},
    {"urdf_negative_mass", {"link 'coupler': mass is negative"}},
    {"urdf_zero_axis", {"loop 'j4': axis must be a non-zero finite vector"}},
    {"urdf_non_finite", {"loop 'j4': successor origin: xyz '-2 1e999 0': numbers must be finite"}},
    {"urdf_not_connected",
     {"not connected to the root link 'base' through <joint>s: 'coupler', 'rocker'"}},
    // Refused by the project's own XML pass before urdfdom sees them (README "Bounded inputs").
    {"urdf_joint_cycle",
     {"not connected to the root link 'base' through <joint>s: 'coupler', 'rocker', 'slider'",
      "joints 'j6', 'j5', 'j3' form a cycle of parent links ('coupler' -> 'slider' -> 'rocker' -> 'coupler')"}},
    {"urdf_self_parent",
     {"not connected to the root link 'base' through <joint>s: 'coupler', 'rocker'",
      "joint 'j2' forms a cycle of parent links ('coupler' -> 'coupler')"}},
    {"urdf_mass_not_number", {"link 'coupler': <inertial>: <mass> value '1.5kg': expected a finite number"}},
    {"urdf_inertia_not_number", {"link 'coupler': <inertial>: <inertia> ixx '0,01': expected a finite number"}},
    {"urdf_name_newline",
     {"link (line 6): name: name 'cou\\x0apler' contains a control character (0x0a at byte 3)"}},
    {"urdf_nesting_too_deep", {"XML elements nested deeper than 64 levels (the nesting-depth limit)"}},
    // Loop closures and couplings in forms that are not read (README "What the URDF reader reads,
    // skips and refuses"): each file drives every <joint>, so that read as a tree it would run.
    {"urdf_constraint_position",
     {"line 25: <constraint> 'j4': loop closures in this form are not read yet (the older URDF+ form"}},
    {"urdf_drake_ball_constraint",
     {"line 25: <drake:ball_constraint> 'j4': loop closures in this form are not read yet (a point constraint"}},
    {"urdf_drake_weld_constraint",
     {"line 25: <drake:weld_constraint> 'weld': loop closures in this form are not read yet (a weld",
      "<loop_joint type=\"fixed\">"}},
    {"urdf_coupling", {"line 25: <coupling> 'c1': couplings (a linear relation between joint variables) are not read yet"}},
    {"urdf_loop_constraint",
     {"line 25: <loop_constraint> 'j4': looks like a loop closure or a coupling (its name contains 'constraint')"}},
    {"urdf_loop_joint_planar",
     {"line 25: loop_joint 'j4': unsupported type 'planar'", "loop closures of this type are not read yet"}},
    {"urdf_gazebo_joint",
     {"line 26: <joint> 'j4' inside <gazebo>: loop closures in this form are not read yet (an SDFormat joint"}},
    {"urdf_closure_nested",
     {"line 26: <kinematic_closure> 'j4': looks like a loop closure or a coupling (its name contains 'closure')"}},
    {"urdf_mimic",
     {"line 24: joint 'j3': <mimic> is not supported: a coupling (joint 'j3' follows joint 'j2')", "couplings are not read yet"}},
};

std::string outRoot()
{
  const std::string d = std::string(MIXEDLOOP_BINARY_DIR) + "/urdf_cli";
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST_CASE("every bad URDF in data/invalid has a configuration here and an expectation")
{
  std::set<std::string> urdfs, configs, expected;
  for (const auto& e : fs::directory_iterator(kSource + "/data/invalid"))
    if (e.path().extension() == ".urdf") urdfs.insert(e.path().stem().string());
  for (const auto& e : fs::directory_iterator(kConfigs))
    if (e.path().extension() == ".json") configs.insert(e.path().stem().string());
  for (const auto& [name, f] : kExpected) expected.insert(name);
  CHECK(urdfs.size() >= 10);
  CHECK(urdfs == configs);
  CHECK(urdfs == expected);
}

TEST_CASE("mlrobot run on each bad URDF: exit 3, the file and the element named")
{
  const std::string root = outRoot();
  for (const auto& [name, fragments] : kExpected) {
    const std::string config = kConfigs + "/" + name + ".json";
    const std::string out = root + "/" + name + ".d";
    fs::remove_all(out);
    const auto r = runCommand({MIXEDLOOP_MLROBOT, "run", config, "-o", out}, root + "/" + name);
    INFO(name << ": exit " << r.exit_code << ", stderr: " << r.err);
    CHECK(r.exit_code == 3);
    // One line (urdfdom's console_bridge output captured, not printed), naming the URDF.
    CHECK(r.err.rfind("mlrobot: error: ", 0) == 0);
    CHECK(r.err.find('\n') == r.err.size() - 1);
    const std::string file_part = "data/invalid/" + name + ".urdf: ";
    const auto at = r.err.find(file_part);
    REQUIRE(at != std::string::npos);
    const std::string what = r.err.substr(at + file_part.size());
    for (const auto& f : fragments) {
      INFO("fragment: " << f);
      CHECK(what.find(f) != std::string::npos);
    }
    CHECK(r.out.empty());
    CHECK_FALSE(fs::exists(out));
  }
}

TEST_CASE("mlrobot check on a bad URDF: exit 3")
{
  const auto r = runCommand({MIXEDLOOP_MLROBOT, "check", kConfigs + "/urdf_two_parents.json"},
                            outRoot() + "/check_two_parents");
  INFO(r.err);
  CHECK(r.exit_code == 3);
  CHECK(r.err.find("urdf_two_parents.urdf: link 'rocker' is the child of joints") != std::string::npos);
}

TEST_CASE("mlrobot run and check on the URDF robots of data/urdf")
{
  const std::string root = outRoot();
  for (const char* name : {"fourbar", "kulkarni1985", "spatial_loop"}) {
    const std::string config = kSource + "/data/urdf/" + name + ".json";
    const std::string out = root + "/" + name + ".out";
    fs::remove_all(out);
    const auto r = runCommand({MIXEDLOOP_MLROBOT, "run", config, "-o", out}, root + "/" + name);
    INFO(name << ": " << r.err);
    CHECK(r.exit_code == 0);
    CHECK(r.err.empty());
    for (const char* t : {"joints.csv", "points.csv", "links.csv", "solver.csv"}) {
      INFO(t);
      CHECK(fs::exists(out + "/" + t));
    }
    const auto c = runCommand({MIXEDLOOP_MLROBOT, "check", config}, root + "/" + name + ".check");
    CHECK(c.exit_code == 0);
    CHECK(c.out.find("mobility at step 1: ok") != std::string::npos);
    CHECK(c.out.find("loops: 1") != std::string::npos);
  }
}

namespace {
std::string slurpFile(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}
}  // namespace

TEST_CASE("mlrobot run on a URDF with an unnamed material and limits without velocity: warnings, the same tables")
{
  const std::string root = outRoot();
  const std::string dir = kSource + "/tests/data/urdf_lenient";
  const std::string out_lenient = root + "/lenient.out", out_strict = root + "/strict.out";
  fs::remove_all(out_lenient);
  fs::remove_all(out_strict);
  const auto lenient = runCommand({MIXEDLOOP_MLROBOT, "run", dir + "/fourbar_lenient.json", "-o", out_lenient},
                                  root + "/lenient");
  INFO("stderr: " << lenient.err);
  REQUIRE(lenient.exit_code == 0);
  const std::string urdf = dir + "/fourbar_lenient.urdf";
  const std::vector<std::string> expected = {
      "mlrobot: warning: " + urdf + ": line 20: <material> without a name, in a <visual> of link 'coupler': "
          "skipped; materials are not used by the analysis",
      "mlrobot: warning: " + urdf + ": line 51: <limit> of joint 'j2' has no velocity; not used by the analysis",
      "mlrobot: warning: " + urdf + ": line 58: <limit> of joint 'j3' has no effort; not used by the analysis",
      "mlrobot: warning: " + urdf + ": line 58: <limit> of joint 'j3' has no velocity; not used by the analysis",
  };
  std::string want;
  for (const auto& line : expected) want += line + "\n";
  CHECK(lenient.err == want);  // one line per defect, nothing else (urdfdom's own output captured)

  const auto strict = runCommand({MIXEDLOOP_MLROBOT, "run", dir + "/fourbar_strict.json", "-o", out_strict},
                                 root + "/strict");
  INFO("strict stderr: " << strict.err);
  REQUIRE(strict.exit_code == 0);
  CHECK(strict.err.empty());
  for (const char* t : {"joints.csv", "points.csv", "links.csv", "reactions.csv", "solver.csv"}) {
    INFO(t);
    const std::string a = slurpFile(out_lenient + "/" + t), b = slurpFile(out_strict + "/" + t);
    CHECK(!a.empty());
    CHECK(a == b);
  }

  // `check` reads the same way: the warnings on stderr, the verdict on stdout.
  const auto c = runCommand({MIXEDLOOP_MLROBOT, "check", dir + "/fourbar_lenient.json"}, root + "/lenient.check");
  CHECK(c.exit_code == 0);
  CHECK(c.err == want);
  CHECK(c.out.find("mobility at step 1: ok") != std::string::npos);
}
