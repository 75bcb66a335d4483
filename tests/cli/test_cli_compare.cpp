// mlrobot compare: compare.csv and the summary, on the thesis robot and on a palletizing arm with a
// parallelogram. Validation: every open-loop effort in compare.csv against Orocos KDL's recursive
// Newton-Euler on the serial chain written out here from the configuration's own numbers
// (kdl_config_chain.hpp), at the q, qd, qdd of `mlrobot run`'s joints.csv. Consistency: every
// mixed-loop effort is `mlrobot run`'s reactions.csv effort, field for field; the printed peaks
// and RMS are those of compare.csv's columns. Then the exit codes: no loops, invalid input, a dead
// point, an unknown --keep link, usage, an output that cannot be written, a symlink at compare.csv.

#include "test_paths.hpp"
#include "catch.hpp"
#include "cli/run_command.hpp"
#include "io/csv_reader.hpp"
#include "support/kdl_config_chain.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

using mixedloop_test::readCsv;
using mixedloop_test::runCommand;
using mixedloop_test::toNumber;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const std::string kOut = std::string(MIXEDLOOP_BINARY_DIR) + "/cli_compare_out";
const std::string kThesis = std::string(MIXEDLOOP_SOURCE_DIR) + "/data/kulkarni1985/config.json";
const std::string kArm = std::string(MIXEDLOOP_SOURCE_DIR) + "/data/examples/palletizing_arm.json";

mixedloop_test::CommandResult mlrobot(const std::vector<std::string>& args, const std::string& tag)
{
  fs::create_directories(kOut);
  std::vector<std::string> all{MIXEDLOOP_MLROBOT};
  all.insert(all.end(), args.begin(), args.end());
  return runCommand(all, kOut + "/" + tag);
}

bool has(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

json readJson(const std::string& path)
{
  json j;
  std::ifstream(path) >> j;
  return j;
}

std::string sixDigits(double x)
{
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

/// What the test expects of one robot's comparison.
struct Expected {
  std::vector<std::string> rows;             // the actuators in compare.csv's order
  std::map<std::string, std::string> label;  // their correspondence
  std::vector<std::string> mixed, open;      // the actuators of each robot
  std::vector<std::string> chain;            // the open-loop robot's joints from the ground (KDL)
};

/// Runs `mlrobot run` and `mlrobot compare` on `config` and checks compare.csv; returns the worst
/// relative difference of the open-loop efforts from KDL's.
double checkComparison(const std::string& config, const Expected& x, const std::string& tag)
{
  const std::string run_dir = kOut + "/" + tag + "_run", cmp_dir = kOut + "/" + tag + "_compare";
  fs::remove_all(run_dir);
  fs::remove_all(cmp_dir);
  const auto run = mlrobot({"run", config, "-o", run_dir}, tag + "_run");
  INFO(run.err);
  REQUIRE(run.exit_code == 0);
  const auto cmp = mlrobot({"compare", config, "-o", cmp_dir}, tag + "_compare");
  INFO(cmp.err);
  REQUIRE(cmp.exit_code == 0);
  CHECK(cmp.err.empty());
  CHECK(!fs::exists(run_dir + "/compare.csv"));
  REQUIRE(fs::is_regular_file(cmp_dir + "/compare.csv"));
  CHECK(fs::directory_iterator(cmp_dir) != fs::directory_iterator());
  for (const auto& e : fs::directory_iterator(cmp_dir)) CHECK(e.path().filename() == "compare.csv");  // no temporary left

  const auto table = readCsv(cmp_dir + "/compare.csv");
  CHECK(table.header == std::vector<std::string>{"step", "joint", "var", "correspondence", "effort_mixed", "effort_open"});
  const auto joints = readCsv(run_dir + "/joints.csv");
  const auto reactions = readCsv(run_dir + "/reactions.csv");
  const json cfg = readJson(config);
  const int steps = cfg["motion"]["steps"].get<int>();
  REQUIRE(table.rows.size() == static_cast<std::size_t>(steps) * x.rows.size());
  const auto chain = mixedloop_test::kdlChainFromConfig(cfg, x.chain);

  // The run's state and efforts per step and joint.
  std::map<std::pair<int, std::string>, std::map<std::string, std::string>> state, effort;
  for (const auto& r : joints.rows) state[{std::stoi(r.at("step")), r.at("joint")}] = r;
  for (const auto& r : reactions.rows) effort[{std::stoi(r.at("step")), r.at("joint")}] = r;

  double worst = 0;
  std::size_t row = 0;
  std::map<std::string, std::vector<double>> col_mixed, col_open;
  for (int step = 1; step <= steps; ++step) {
    std::vector<double> q, qd, qdd;
    for (std::size_t i = 0; i < chain.joints.size(); ++i) {
      const auto& s = state.at({step, chain.joints[i]});
      q.push_back(toNumber(s.at("q")) * (chain.prismatic[i] ? 1.0 : chain.to_radians));
      qd.push_back(toNumber(s.at("qd")));
      qdd.push_back(toNumber(s.at("qdd")));
    }
    const std::vector<double> tau = chain.torques(q, qd, qdd);
    double big = 0;
    for (double t : tau) big = std::max(big, std::abs(t));
    for (const auto& name : x.rows) {
      const auto& r = table.rows[row++];
      INFO("step " << step << ", joint " << name);
      REQUIRE(r.at("step") == std::to_string(step));
      REQUIRE(r.at("joint") == name);
      CHECK(r.at("var") == "theta");
      CHECK(r.at("correspondence") == x.label.at(name));
      const bool is_mixed = std::find(x.mixed.begin(), x.mixed.end(), name) != x.mixed.end();
      const bool is_open = std::find(x.open.begin(), x.open.end(), name) != x.open.end();
      if (is_mixed) {
        CHECK(r.at("effort_mixed") == effort.at({step, name}).at("effort"));  // the same run's numbers
        col_mixed[name].push_back(toNumber(r.at("effort_mixed")));
      } else {
        CHECK(r.at("effort_mixed").empty());
      }
      if (is_open) {
        const auto k = static_cast<std::size_t>(std::find(chain.joints.begin(), chain.joints.end(), name) - chain.joints.begin());
        REQUIRE(k < chain.joints.size());
        const double e = toNumber(r.at("effort_open"));
        INFO("open-loop effort " << e << ", KDL " << tau[k]);
        CHECK(std::abs(e - tau[k]) <= 1e-9 * big);
        worst = std::max(worst, std::abs(e - tau[k]) / big);
        col_open[name].push_back(e);
      } else {
        CHECK(r.at("effort_open").empty());
      }
    }
  }
  // The summary: each actuator's line holds the peak |effort|, its step and the RMS of the
  // columns above, to the 6 digits printed.
  CHECK(has(cmp.out, "written to " + cmp_dir + "/compare.csv"));
  auto stats = [](const std::vector<double>& v) {
    double peak = -1, sum = 0;
    int at = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (std::abs(v[i]) > peak) {
        peak = std::abs(v[i]);
        at = static_cast<int>(i) + 1;
      }
      sum += v[i] * v[i];
    }
    return sixDigits(peak) + " " + std::to_string(at) + " " + sixDigits(std::sqrt(sum / static_cast<double>(v.size())));
  };
  std::map<std::string, std::string> lines;
  std::istringstream out(cmp.out);
  for (std::string line; std::getline(out, line);) {
    std::istringstream words(line);
    std::string first;
    words >> first;
    lines[first] = line;
  }
  for (const auto& name : x.rows) {
    INFO("summary line of " << name << ": " << lines[name]);
    REQUIRE(lines.count(name));
    // Collapse the columns into single spaces.
    std::istringstream words(lines[name]);
    std::vector<std::string> w;
    for (std::string s; words >> s;) w.push_back(s);
    std::string joined;
    for (const auto& s : w) joined += (joined.empty() ? "" : " ") + s;
    const std::string mixed = col_mixed.count(name) ? stats(col_mixed[name]) : "- - -";
    const std::string open = col_open.count(name) ? stats(col_open[name]) : "- - -";
    CHECK(has(joined, " " + mixed + " " + open));
  }
  return worst;
}

}  // namespace

TEST_CASE("compare, the thesis robot: link 10 and joint 11 go, joints 3 and 4 are driven; open-loop efforts match KDL")
{
  Expected x;
  x.rows = {"1", "2", "3", "4", "6", "7", "8", "11"};
  for (const auto& j : x.rows) x.label[j] = "same joint";
  x.label["3"] = x.label["4"] = x.label["11"] = "loop '11'";
  x.mixed = {"1", "2", "6", "7", "8", "11"};
  x.open = {"1", "2", "3", "4", "6", "7", "8"};
  x.chain = {"1", "2", "3", "4", "5", "6", "7", "8"};  // joint 5 fixed: links 4 and 5 are one body
  const double worst = checkComparison(kThesis, x, "thesis");
  WARN("thesis robot: open-loop efforts against KDL, worst relative difference " << worst << " (tolerance 1e-9)");
  const auto r = mlrobot({"compare", kThesis, "-o", kOut + "/thesis_compare"}, "thesis_again");
  CHECK(has(r.out, "open-loop equivalent: 8 of 9 links kept; dropped '10'"));
  CHECK(has(r.out, "joints removed '10', '11' (cut joint)"));
  CHECK(has(r.out, "loop '11': the mixed-loop robot's '11' against the open-loop robot's '3', '4'"));
}

TEST_CASE("compare, a palletizing arm: the parallelogram's crank and rod go, the elbow is driven; open-loop efforts match KDL")
{
  Expected x;
  x.rows = {"base", "shoulder", "elbow", "wrist", "forearm_drive"};
  for (const auto& j : x.rows) x.label[j] = "same joint";
  x.label["elbow"] = x.label["forearm_drive"] = "loop 'rod_forearm'";
  x.mixed = {"base", "shoulder", "wrist", "forearm_drive"};
  x.open = {"base", "shoulder", "elbow", "wrist"};
  x.chain = {"base", "shoulder", "elbow", "wrist"};
  const double worst = checkComparison(kArm, x, "arm");
  WARN("palletizing arm: open-loop efforts against KDL, worst relative difference " << worst << " (tolerance 1e-9)");
  const auto r = mlrobot({"compare", kArm, "-o", kOut + "/arm_compare"}, "arm_again");
  CHECK(has(r.out, "dropped 'crank', 'rod' (their mass, 7, goes with them)"));
  CHECK(has(r.out, "loop 'rod_forearm': the mixed-loop robot's 'forearm_drive' against the open-loop robot's 'elbow'"));
}

TEST_CASE("compare: a robot without loops is its own open-loop equivalent (exit 0, both columns equal)")
{
  // The palletizing arm without its parallelogram: the elbow driven instead.
  json cfg = readJson(kArm);
  json links = json::array(), joints = json::array();
  for (const auto& l : cfg["links"])
    if (l["name"] != "crank" && l["name"] != "rod") links.push_back(l);
  for (const auto& j : cfg["joints"])
    if (j["name"] != "forearm_drive" && j["name"] != "crank_rod" && j["name"] != "rod_forearm") joints.push_back(j);
  cfg["links"] = links;
  cfg["joints"] = joints;
  cfg["motion"]["driven"][2] = json{{"joint", "elbow"}, {"position", -80}, {"velocity", -0.7}, {"acceleration", 0.8}};
  cfg["motion"].erase("estimates");
  const std::string path = kOut + "/open_arm.json";
  fs::create_directories(kOut);
  std::ofstream(path) << cfg.dump(2);
  const std::string dir = kOut + "/open_arm";
  fs::remove_all(dir);
  const auto r = mlrobot({"compare", path, "-o", dir}, "open_arm");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(has(r.out, "the robot has no loops: its open-loop equivalent is the robot itself"));
  const auto t = readCsv(dir + "/compare.csv");
  REQUIRE(t.rows.size() == 20 * 4);
  for (const auto& row : t.rows) {
    CHECK(row.at("correspondence") == "same joint");
    CHECK(!row.at("effort_mixed").empty());
    CHECK(row.at("effort_mixed") == row.at("effort_open"));
  }
}

TEST_CASE("compare: --keep keeps a loop link (the four-bar's coupler as a two-joint arm); an unknown link exits 3")
{
  const std::string four_bar = std::string(MIXEDLOOP_SOURCE_DIR) + "/data/examples/four_bar.json";
  const std::string dir = kOut + "/four_bar";
  fs::remove_all(dir);
  const auto bare = mlrobot({"compare", four_bar, "-o", dir}, "four_bar");
  REQUIRE(bare.exit_code == 0);
  CHECK(has(bare.out, "the open-loop equivalent keeps no moving link"));
  CHECK(readCsv(dir + "/compare.csv").rows.size() == 10);  // j1, mixed-loop only
  const auto kept = mlrobot({"compare", four_bar, "--keep", "coupler", "-o", dir}, "four_bar_keep");
  INFO(kept.err);
  REQUIRE(kept.exit_code == 0);
  CHECK(has(kept.out, "loop 'j4': the mixed-loop robot's none (its drivers are driven in both robots) against the open-loop robot's 'j2'"));
  const auto t = readCsv(dir + "/compare.csv");
  REQUIRE(t.rows.size() == 20);
  CHECK(t.rows[0].at("joint") == "j1");
  CHECK(t.rows[0].at("correspondence") == "same joint");
  CHECK(t.rows[1].at("joint") == "j2");
  CHECK(t.rows[1].at("effort_mixed").empty());
  CHECK(!t.rows[1].at("effort_open").empty());
  // One link per --keep: the configuration may follow it.
  const auto before = mlrobot({"compare", "--keep", "coupler", four_bar, "-o", dir}, "four_bar_keep_first");
  CHECK(before.exit_code == 0);
  CHECK(readCsv(dir + "/compare.csv").rows.size() == 20);
  const auto bad = mlrobot({"compare", four_bar, "--keep", "nosuch", "-o", dir}, "four_bar_bad");
  CHECK(bad.exit_code == 3);
  CHECK(bad.err == "mlrobot: error: " + four_bar + ": no link 'nosuch' to keep in the open-loop equivalent\n");
}

TEST_CASE("compare: invalid input exits 3, a dead point 4 with the complete steps, usage 2")
{
  const std::string src = MIXEDLOOP_SOURCE_DIR;
  const std::string dir = kOut + "/errors";
  fs::remove_all(dir);
  const auto invalid = mlrobot({"compare", src + "/data/invalid/zero_axis.json", "-o", dir}, "zero_axis");
  CHECK(invalid.exit_code == 3);
  CHECK(has(invalid.err, "mlrobot: error: " + src + "/data/invalid/zero_axis.json: joints[1].axis: axis is zero"));
  CHECK(!fs::exists(dir + "/compare.csv"));
  const auto mobility = mlrobot({"compare", src + "/data/invalid/under_determined.json", "-o", dir}, "under");
  CHECK(mobility.exit_code == 3);
  CHECK(has(mobility.err, "under-determined"));
  CHECK(!fs::exists(dir + "/compare.csv"));

  const auto dead = mlrobot({"compare", src + "/data/invalid/dead_point_step3.json", "-o", dir}, "dead");
  CHECK(dead.exit_code == 4);
  CHECK(has(dead.err, "step 3: loop"));
  CHECK(has(dead.err, "dead point"));
  CHECK(has(dead.out, "2 steps written to " + dir + "/compare.csv"));
  const auto t = readCsv(dir + "/compare.csv");
  REQUIRE(!t.rows.empty());
  CHECK(t.rows.back().at("step") == "2");

  CHECK(mlrobot({"compare"}, "usage").exit_code == 2);
  CHECK(mlrobot({"compare", kThesis, "--nosuch"}, "usage2").exit_code == 2);
}

TEST_CASE("compare: compare.csv is replaced whole; a directory in its place exits 5, a symlink there is replaced")
{
  const std::string dir = kOut + "/output";
  fs::remove_all(dir);
  fs::create_directories(dir + "/compare.csv");
  const auto blocked = mlrobot({"compare", kThesis, "-o", dir}, "blocked");
  CHECK(blocked.exit_code == 5);
  CHECK(has(blocked.err, dir + "/compare.csv"));
  CHECK(fs::is_directory(dir + "/compare.csv"));
  fs::remove_all(dir + "/compare.csv");

  const std::string target = kOut + "/symlink_target.txt";
  std::ofstream(target) << "keep me\n";
  fs::create_symlink(target, dir + "/compare.csv");
  const auto r = mlrobot({"compare", kThesis, "-o", dir}, "symlink");
  CHECK(r.exit_code == 0);
  CHECK(!fs::is_symlink(dir + "/compare.csv"));
  CHECK(readCsv(dir + "/compare.csv").rows.size() == 5 * 8);
  CHECK(mixedloop_test::readFile(target) == "keep me\n");

  const auto through_file = mlrobot({"compare", kThesis, "-o", target + "/sub"}, "through_file");
  CHECK(through_file.exit_code == 3);
  CHECK(has(through_file.err, "cannot create the output directory"));
}
