// mlrobot sweep: the summary table against the tables `mlrobot run` writes for the same variant
// edited into a configuration file (validation of the summary's peaks, minima and maxima, computed
// here from the CSV tables), failures, and bad options.

#include "test_paths.hpp"
#include "catch.hpp"
#include "cli/run_command.hpp"
#include "io/csv_reader.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

using mixedloop_test::readCsv;
using mixedloop_test::has;
using mixedloop_test::runCommand;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const std::string kOut = std::string(MIXEDLOOP_BINARY_DIR) + "/cli_sweep_out";
const std::string kThesis = std::string(MIXEDLOOP_SOURCE_DIR) + "/data/kulkarni1985/config.json";

mixedloop_test::CommandResult mlrobot(const std::vector<std::string>& args, const std::string& tag)
{
  return mixedloop_test::runProgramIn(kOut, MIXEDLOOP_MLROBOT, args, tag);
}


}  // namespace

TEST_CASE("sweep: one row per variant, each as `mlrobot run` of the variant's own file")
{
  const std::string dir = kOut + "/thesis";
  fs::remove_all(dir);
  const auto r = mlrobot({"sweep", kThesis, "--set", "motion.driven[0].velocity=0:20:3", "--set",
                          "links[5].mass=5,10", "-j", "2", "-o", dir},
                         "thesis");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out == "mlrobot: 6 variants (6 complete, 0 failed) written to " + dir + "/sweep.csv\n");
  const auto sweep = readCsv(dir + "/sweep.csv");
  REQUIRE(sweep.rows.size() == 6);
  const std::vector<std::string> driven{"1", "2", "11", "6", "7", "8"};
  for (const auto& j : driven) REQUIRE(sweep.hasColumn("peak_effort:" + j));

  json base;
  std::ifstream(kThesis) >> base;
  const double velocities[] = {0, 10, 20}, masses[] = {5, 10};
  for (int v = 0; v < 6; ++v) {
    INFO("variant " << v);
    const auto& row = sweep.rows[static_cast<std::size_t>(v)];
    const double velocity = velocities[v / 2], mass = masses[v % 2];  // the last --set varies fastest
    CHECK(std::stod(row.at("motion.driven[0].velocity")) == velocity);
    CHECK(std::stod(row.at("links[5].mass")) == mass);
    CHECK(row.at("status") == "ok");
    CHECK(row.at("steps") == "5");
    CHECK(row.at("failed_step").empty());

    json doc = base;
    doc["motion"]["driven"][0]["velocity"] = velocity;
    doc["links"][5]["mass"] = mass;
    const std::string file = dir + "/variant" + std::to_string(v) + ".json";  // an inline robot: no relative paths
    std::ofstream(file) << doc.dump(1);
    const std::string run_dir = dir + "/variant" + std::to_string(v);
    const auto run = mlrobot({"run", file, "-o", run_dir}, "variant" + std::to_string(v));
    REQUIRE(run.exit_code == 0);
    const auto reactions = readCsv(run_dir + "/reactions.csv");
    for (const auto& j : driven) {
      double peak = 0;
      for (const auto& rr : reactions.rows)
        if (rr.at("joint") == j) peak = std::max(peak, std::abs(std::stod(rr.at("effort"))));
      CHECK(std::stod(row.at("peak_effort:" + j)) == peak);
    }
    double sigma = 1e300, residual = 0;
    for (const auto& sr : readCsv(run_dir + "/solver.csv").rows) {
      sigma = std::min(sigma, std::stod(sr.at("sigma_min")));
      residual = std::max(residual, std::stod(sr.at("residual")));
    }
    CHECK(std::stod(row.at("sigma_min")) == sigma);
    CHECK(std::stod(row.at("residual_max")) == residual);
  }
}

TEST_CASE("sweep: a variant at a dead point is a row with its message, and the exit code is 4")
{
  const std::string dir = kOut + "/dead";
  const std::string config = std::string(MIXEDLOOP_SOURCE_DIR) + "/data/invalid/dead_point_step3.json";
  const auto r = mlrobot({"sweep", config, "--set", "motion.driven[0].increment=0.1,0.25,0.2", "-o", dir}, "dead");
  CHECK(r.exit_code == 4);
  CHECK(has(r.out, "3 variants (2 complete, 1 failed)"));
  CHECK(has(r.err, "mlrobot: error: " + config + ": variant 1: step 3: loop 'base'"));
  const auto sweep = readCsv(dir + "/sweep.csv");
  REQUIRE(sweep.rows.size() == 3);
  CHECK(sweep.rows[0].at("status") == "ok");
  CHECK(sweep.rows[1].at("status") == "numerical");
  CHECK(sweep.rows[1].at("steps") == "2");
  CHECK(sweep.rows[1].at("failed_step") == "3");
  CHECK(has(sweep.rows[1].at("message"), "dead point"));
  CHECK(sweep.rows[2].at("status") == "ok");
}

TEST_CASE("sweep: bad options exit 2, a path with no number in the configuration exits 3")
{
  for (const std::string& set : {"motion.driven[0].velocity", "=1,2", "loads[0].force[1]=1,x",
                                 "links[0].mass=0:1", "links[0].mass=0:1:0.5"}) {
    INFO(set);
    const auto r = mlrobot({"sweep", kThesis, "--set", set, "-o", kOut + "/bad"}, "bad_set");
    CHECK(r.exit_code == 2);
    CHECK(has(r.err, "--set"));
  }
  const auto none = mlrobot({"sweep", kThesis, "-o", kOut + "/bad"}, "no_set");
  CHECK(none.exit_code == 2);
  const auto path = mlrobot({"sweep", kThesis, "--set", "links[42].mass=1,2", "-o", kOut + "/bad"}, "bad_path");
  CHECK(path.exit_code == 3);
  CHECK(path.err == "mlrobot: error: " + kThesis +
                        ": sweep parameter 'links[42].mass': the configuration has no number there\n");
}
