// One defect per file in data/invalid/: `mlrobot run` on each must exit with the expected code and
// say on stderr, as "mlrobot: error: FILE: ...", what and where. The expectations (exit code,
// complete steps left in the tables, message fragments) are in tests/data/invalid_expectations.csv.

#include "test_paths.hpp"
#include "catch.hpp"
#include "cli/run_command.hpp"
#include "io/csv_reader.hpp"

#include <filesystem>
#include <map>
#include <set>
#include <string>

using mixedloop_test::readCsv;
using mixedloop_test::runCommand;
using mixedloop_test::toNumber;
namespace fs = std::filesystem;

namespace {

const std::string kInvalidDir = std::string(MIXEDLOOP_SOURCE_DIR) + "/data/invalid";

std::vector<std::string> split(const std::string& s, char sep)
{
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

/// The steps present in a table, with the number of rows of each.
std::map<int, int> rowsPerStep(const std::string& path)
{
  std::map<int, int> n;
  for (const auto& row : readCsv(path).rows) ++n[static_cast<int>(toNumber(row.at("step")))];
  return n;
}

}  // namespace

TEST_CASE("every file in data/invalid has an expectation, and every expectation a file")
{
  const auto table = readCsv(std::string(MIXEDLOOP_TEST_DATA_DIR) + "/invalid_expectations.csv");
  std::set<std::string> expected, present;
  for (const auto& row : table.rows) expected.insert(row.at("file"));
  for (const auto& e : fs::directory_iterator(kInvalidDir))
    if (e.path().extension() == ".json") present.insert(e.path().filename().string());
  CHECK(expected == present);
  CHECK(expected.size() == table.rows.size());  // no file listed twice
}

TEST_CASE("mlrobot run on each invalid input")
{
  const auto table = readCsv(std::string(MIXEDLOOP_TEST_DATA_DIR) + "/invalid_expectations.csv");
  REQUIRE(table.rows.size() >= 17);
  const std::string out_root = std::string(MIXEDLOOP_BINARY_DIR) + "/invalid_out";
  fs::remove_all(out_root);
  fs::create_directories(out_root);
  for (const auto& row : table.rows) {
    const std::string file = row.at("file");
    const std::string path = kInvalidDir + "/" + file;
    const std::string out = out_root + "/" + file + ".d";
    const int code = static_cast<int>(toNumber(row.at("exit_code")));
    const auto r = runCommand({MIXEDLOOP_MLROBOT, "run", path, "-o", out}, out_root + "/" + file);
    INFO(file << ": exit " << r.exit_code << ", stderr: " << r.err);
    CHECK(r.exit_code == code);
    // One diagnostic line, naming the file as given.
    CHECK(r.err.rfind("mlrobot: error: " + path + ": ", 0) == 0);
    CHECK(r.err.find('\n') == r.err.size() - 1);
    for (const auto& fragment : split(row.at("message_fragments"), '|')) {
      INFO("fragment: " << fragment);
      CHECK(r.err.find(fragment) != std::string::npos);
    }
    if (code == 3) {
      CHECK_FALSE(fs::exists(out));  // invalid input: nothing is written
      continue;
    }
    // A numerical failure keeps the complete steps before it, and nothing of the failed step.
    const int complete = static_cast<int>(toNumber(row.at("complete_steps")));
    for (const char* t : {"joints.csv", "points.csv", "links.csv", "solver.csv"}) {
      INFO("table " << t);
      const std::string tpath = out + "/" + t;
      REQUIRE(fs::exists(tpath));
      const auto steps = rowsPerStep(tpath);
      CHECK(static_cast<int>(steps.size()) == complete);
      int s = 0;
      for (const auto& [step, rows] : steps) {
        CHECK(step == ++s);
        CHECK(rows == steps.begin()->second);  // every step has every entity
        CHECK(rows > 0);
      }
    }
  }
}
