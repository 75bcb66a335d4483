// The fuzz targets' checks (fuzz/harness.hpp) in an ordinary build, without libFuzzer:
// - every input of fuzz/regressions/ (what a fuzzer once found) passes its target's check;
// - so does every seed scripts/fuzz.sh gives the fuzzers (the JSON and URDF files under data/ and
//   tests/), so a seed that fails is seen by `ctest` before a fuzzing run;
// - the numeric target runs its configuration unchanged (an empty input), and a few fixed inputs;
// - parseUrdfModel (URDF text) gives what loadUrdfModel (the file) gives, errors included.

#include "test_paths.hpp"
#include "catch.hpp"

#include "harness.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace mixedloop;
namespace fs = std::filesystem;

namespace {

const std::string kSource = MIXEDLOOP_SOURCE_DIR;

std::string readText(const fs::path& p)
{
  std::ifstream f(p, std::ios::binary);
  REQUIRE(f);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

/// The regular files under `dir` (recursively), whose name ends in `extension` ("" for every
/// file but README.md), sorted.
std::vector<fs::path> filesUnder(const fs::path& dir, const std::string& extension)
{
  std::vector<fs::path> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string name = e.path().filename().string();
    if (extension.empty() ? name == "README.md" : e.path().extension() != extension) continue;
    out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<fs::path> seeds(const std::string& extension)
{
  std::vector<fs::path> out = filesUnder(kSource + "/data", extension);
  const std::vector<fs::path> more = filesUnder(kSource + "/tests", extension);
  out.insert(out.end(), more.begin(), more.end());
  return out;
}

const std::uint8_t* bytes(const std::string& s) { return reinterpret_cast<const std::uint8_t*>(s.data()); }

}  // namespace

TEST_CASE("fuzz_config_json: the regressions and the seeds are expected outcomes")
{
  std::vector<fs::path> inputs = seeds(".json");
  CHECK(inputs.size() > 30);
  const std::vector<fs::path> regressions = filesUnder(kSource + "/fuzz/regressions/config_json", "");
  inputs.insert(inputs.end(), regressions.begin(), regressions.end());
  for (const auto& p : inputs) {
    const std::string text = readText(p);
    INFO(p.string());
    CHECK(fuzz::checkConfigJson(bytes(text), text.size(), kSource + "/data/urdf") == "");
  }
}

TEST_CASE("fuzz_urdf: the regressions and the seeds are expected outcomes")
{
  std::vector<fs::path> inputs = seeds(".urdf");
  CHECK(inputs.size() > 15);
  const std::vector<fs::path> regressions = filesUnder(kSource + "/fuzz/regressions/urdf", "");
  inputs.insert(inputs.end(), regressions.begin(), regressions.end());
  for (const auto& p : inputs) {
    const std::string text = readText(p);
    INFO(p.string());
    CHECK(fuzz::checkUrdf(bytes(text), text.size()) == "");
  }
}

TEST_CASE("fuzz_run: the unchanged configuration, fixed inputs and the regressions")
{
  const fuzz::RunHarness harness(kSource + "/data/examples/four_bar.json");
  // The configuration the target edits parses and runs as it is.
  {
    RunConfig config = parseRunConfig(harness.base().dump(), "base.json", "");
    const RunArrays run = runInMemory(config);
    CHECK(run.outcome.ok());
    CHECK(run.outcome.steps_completed == config.steps);
  }
  // An empty input: 1 step (steps = 1 + 0), every number kept (selector 0), finite tables.
  CHECK(harness.check(nullptr, 0) == "");
  // Fixed byte patterns: all selectors 1, 2, 3 (perturbed, in [-1e3, 1e3], any double).
  for (std::uint8_t selector : {1, 2, 3}) {
    std::vector<std::uint8_t> in(1024);
    for (std::size_t i = 0; i < in.size(); ++i)
      in[i] = (i % 9 == 0) ? selector : static_cast<std::uint8_t>(37 * i + 11);
    INFO("selector " << int(selector));
    CHECK(harness.check(in.data(), in.size()) == "");
  }
  for (const auto& p : filesUnder(kSource + "/fuzz/regressions/run", "")) {
    const std::string text = readText(p);
    INFO(p.string());
    CHECK(harness.check(bytes(text), text.size()) == "");
  }
}

TEST_CASE("parseUrdfModel: the same model and the same errors as loadUrdfModel")
{
  for (const auto& p : filesUnder(kSource + "/data/urdf", ".urdf")) {
    INFO(p.string());
    const Model from_file = loadUrdfModel(p.string());
    const Model from_text = parseUrdfModel(readText(p), p.string());
    CHECK(from_text.nlinks() == from_file.nlinks());
    CHECK(from_text.njoints() == from_file.njoints());
    CHECK(from_text.nv() == from_file.nv());
    CHECK(from_text.loops.size() == from_file.loops.size());
    for (int j = 0; j < from_file.njoints(); ++j)
      CHECK(from_text.joints[static_cast<std::size_t>(j)].name ==
            from_file.joints[static_cast<std::size_t>(j)].name);
  }
  for (const auto& p : filesUnder(kSource + "/data/invalid", ".urdf")) {
    INFO(p.string());
    std::string from_file, from_text;
    try {
      (void)loadUrdfModel(p.string());
    } catch (const InputError& e) {
      from_file = e.what();
    }
    try {
      (void)parseUrdfModel(readText(p), p.string());
    } catch (const InputError& e) {
      from_text = e.what();
    }
    CHECK_FALSE(from_file.empty());
    CHECK(from_text == from_file);
  }
}
