// The mlrobot command line: help, version, usage errors (exit 2), `check` output, `run -o`
// (and reactions.csv's `indeterminate` column on the thesis robot).

#include "test_paths.hpp"
#include "catch.hpp"
#include "cli/run_command.hpp"
#include "io/csv_reader.hpp"

#include <mixedloop/version.hpp>

#include <filesystem>
#include <string>

using mixedloop_test::has;
using mixedloop_test::runCommand;
namespace fs = std::filesystem;

namespace {

const std::string kOut = std::string(MIXEDLOOP_BINARY_DIR) + "/cli_out";

mixedloop_test::CommandResult mlrobot(const std::vector<std::string>& args, const std::string& tag)
{
  return mixedloop_test::runProgramIn(kOut, MIXEDLOOP_MLROBOT, args, tag);
}


const std::string kThesis = std::string(MIXEDLOOP_SOURCE_DIR) + "/data/kulkarni1985/config.json";

}  // namespace

TEST_CASE("--help lists the commands and exits 0")
{
  const auto r = mlrobot({"--help"}, "help");
  CHECK(r.exit_code == 0);
  CHECK(has(r.out, "run"));
  CHECK(has(r.out, "check"));
  CHECK(has(r.out, "--version"));
  const auto rr = mlrobot({"run", "--help"}, "run_help");
  CHECK(rr.exit_code == 0);
  CHECK(has(rr.out, "CONFIG"));
  CHECK(has(rr.out, "-o"));
}

TEST_CASE("--version prints the library version")
{
  const auto r = mlrobot({"--version"}, "version");
  CHECK(r.exit_code == 0);
  CHECK(has(r.out, MIXEDLOOP_VERSION_STRING));
}

TEST_CASE("usage errors exit 2")
{
  for (const auto& args : std::vector<std::vector<std::string>>{
           {}, {"frobnicate"}, {"run"}, {"check"}, {"run", kThesis, "--bogus"},
           {"run", kThesis, "extra"}, {"run", kThesis, "-o"}}) {
    std::string joined;
    for (const auto& a : args) joined += a + " ";
    INFO("mlrobot " << joined);
    const auto r = mlrobot(args, "usage");
    CHECK(r.exit_code == 2);
    CHECK_FALSE(r.err.empty());
  }
}

TEST_CASE("check prints the tree, the loops, driven and unknown joints and the mobility")
{
  const auto r = mlrobot({"check", kThesis}, "check");
  INFO(r.out << r.err);
  CHECK(r.exit_code == 0);
  CHECK(r.err.empty());
  CHECK(has(r.out, "'ground' -> '1'  joint '1' (revolute, driven)"));
  CHECK(has(r.out, "'4' -> '5'  joint '5' (fixed)"));
  CHECK(has(r.out, "loops: 1"));
  CHECK(has(r.out, "loop '11': cut joint '11' ('10' -> '1'), joints '2', '3', '4', '10', '11', unknowns '3', '4', '10'"));
  CHECK(has(r.out, "driven variables: 6"));
  CHECK(has(r.out, "unknown variables: 3 ('3', '4', '10')"));
  CHECK(has(r.out, "degrees of freedom: 6"));
  CHECK(has(r.out, "mobility at step 1: ok"));
  // The planar five-bar's out-of-plane components: named, said to be a convention, and the joints
  // that share them listed.
  CHECK(has(r.out, "statics of loop '11': 3 indeterminate components of the wrench at cut joint '11' (fz, mx, my in its "
                   "joint frame): a convention, not a result: shared by the least squares of the reactions at '2', '3', "
                   "'4', '10', '11'"));
}

TEST_CASE("check reports a mobility failure and exits 3")
{
  const std::string path = std::string(MIXEDLOOP_SOURCE_DIR) + "/data/invalid/over_determined.json";
  const auto r = mlrobot({"check", path}, "check_over");
  CHECK(r.exit_code == 3);
  CHECK(has(r.out, "loop 'j4'"));  // the topology is still printed
  CHECK(has(r.out, "mobility at step 1: loop 'j4' is over-determined"));
  CHECK(r.err.rfind("mlrobot: error: " + path + ": loop 'j4' is over-determined", 0) == 0);
}

TEST_CASE("run -o writes the tables into the given directory; a missing file exits 3")
{
  const std::string dir = kOut + "/run_o";
  fs::remove_all(dir);
  const auto r = mlrobot({"run", kThesis, "-o", dir}, "run_o");
  INFO(r.err);
  CHECK(r.exit_code == 0);
  for (const char* t : {"joints.csv", "points.csv", "links.csv", "solver.csv"})
    CHECK(fs::exists(dir + "/" + t));
  // reactions.csv names the components that are a convention: the five-bar's out-of-plane ones.
  const auto reactions = mixedloop_test::readCsv(dir + "/reactions.csv");
  REQUIRE(reactions.header.back() == "indeterminate");
  REQUIRE(!reactions.rows.empty());
  for (const auto& row : reactions.rows) {
    const std::string& joint = row.at("joint");
    const bool in_loop = joint == "2" || joint == "3" || joint == "4" || joint == "10" || joint == "11";
    INFO("step " << row.at("step") << " joint " << joint);
    CHECK(row.at("indeterminate") == (in_loop ? "fz mx my" : ""));
  }
  const auto missing = mlrobot({"run", kOut + "/nothing.json"}, "missing");
  CHECK(missing.exit_code == 3);
  CHECK(missing.err == "mlrobot: error: " + kOut + "/nothing.json: cannot open the file\n");
  // An output directory that cannot be created is reported with its name.
  const std::string blocker = kOut + "/a_file";
  { std::FILE* f = std::fopen(blocker.c_str(), "w"); REQUIRE(f); std::fclose(f); }
  const auto blocked = mlrobot({"run", kThesis, "-o", blocker + "/sub"}, "blocked");
  CHECK(blocked.exit_code == 3);
  CHECK(has(blocked.err, blocker + "/sub: cannot create the output directory"));
}
