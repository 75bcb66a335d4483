// The CLI end to end: `mlrobot run` on 1e5 steps of the thesis robot (data/kulkarni1985, with
// mass properties and gravity added so that the dynamics tables are filled too, and increments
// 1e-4 of the thesis's, so that 1e5 steps stay on the same branch), every table written; and, in
// the same run, the floor it is held to: formatting the very numbers of those tables (read back
// from the CSV files) with std::to_chars into a buffer, nothing else.
//
//   build/bench/mixedloop_bench_cli
//
// Both are run several times in the one process (the CLI 5 times, the formatting 9 times) and the
// medians are compared, so that one slow run of either on a noisy machine does not decide the
// ratio; the steps/s counter is the CLI's rate over its runs.

#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;

namespace {

constexpr int kSteps = 100000;

const fs::path& workDir()
{
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("mixedloop_bench_cli_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

/// The thesis configuration with 1e5 fine steps and the inertial data of the benchmarks.
fs::path writeConfig()
{
  std::ifstream in(fs::path(MIXEDLOOP_SOURCE_DIR) / "data" / "kulkarni1985" / "config.json");
  if (!in) throw std::runtime_error("cannot read data/kulkarni1985/config.json");
  nlohmann::json c = nlohmann::json::parse(in);
  c["motion"]["steps"] = kSteps;
  for (auto& d : c["motion"]["driven"]) d["increment"] = d["increment"].get<double>() * 1e-4;
  for (auto& l : c["links"]) {
    l["mass"] = 10.0;
    l["com"] = {-2.0, 0.0, 0.0};
    l["inertia"] = {{"ixx", 0.0}, {"iyy", 0.0}, {"izz", 1.0}, {"ixy", 0.0}, {"ixz", 0.0}, {"iyz", 0.0}};
  }
  c["gravity"] = {0.0, 32.2, 0.0};
  c["output"]["directory"] = (workDir() / "out").string();
  const fs::path p = workDir() / "config.json";
  std::ofstream(p) << c.dump(2);
  return p;
}

/// Every numeric cell of every CSV table the run wrote.
std::vector<double> readNumbers(std::size_t& cells)
{
  std::vector<double> out;
  cells = 0;
  for (const auto& e : fs::directory_iterator(workDir() / "out")) {
    if (e.path().extension() != ".csv") continue;
    std::ifstream in(e.path());
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      std::size_t start = 0;
      while (start <= line.size()) {
        std::size_t end = line.find(',', start);
        if (end == std::string::npos) end = line.size();
        ++cells;
        double x = 0;
        const auto r = std::from_chars(line.data() + start, line.data() + end, x);
        if (r.ec == std::errc() && r.ptr == line.data() + end) out.push_back(x);
        start = end + 1;
      }
    }
  }
  return out;
}

double g_cli_seconds = 0, g_format_seconds = 0;  // medians

double median(std::vector<double> v)
{
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

void BM_CliRun(benchmark::State& state)
{
  const fs::path config = writeConfig();
  const std::string cmd = std::string("\"") + MIXEDLOOP_MLROBOT + "\" run \"" + config.string() + "\" > \"" +
                          (workDir() / "log.txt").string() + "\" 2>&1";
  std::vector<double> runs;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    if (std::system(cmd.c_str()) != 0) {
      state.SkipWithError("mlrobot run failed (see the log in the benchmark's temporary directory)");
      break;
    }
    runs.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  g_cli_seconds = median(runs);
  state.counters["steps/s"] =
      benchmark::Counter(static_cast<double>(kSteps) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}

void BM_ToCharsOnly(benchmark::State& state)
{
  std::size_t cells = 0;
  const std::vector<double> numbers = readNumbers(cells);
  if (numbers.empty()) {
    state.SkipWithError("no tables: run BM_CliRun first");
    return;
  }
  std::vector<char> buf(1 << 16);
  std::size_t bytes = 0;
  std::vector<double> runs;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    char* p = buf.data();
    char* const end = buf.data() + buf.size();
    for (double x : numbers) {
      if (end - p < 32) {
        bytes += static_cast<std::size_t>(p - buf.data());
        p = buf.data();
      }
      p = std::to_chars(p, end, x).ptr;
      *p++ = ',';
    }
    bytes += static_cast<std::size_t>(p - buf.data());
    benchmark::DoNotOptimize(buf.data());
    benchmark::ClobberMemory();
    runs.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  g_format_seconds = median(runs);
  state.counters["numbers"] = static_cast<double>(numbers.size());
  state.counters["cells"] = static_cast<double>(cells);
}

BENCHMARK(BM_CliRun)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();
BENCHMARK(BM_ToCharsOnly)->Unit(benchmark::kMillisecond)->Iterations(9)->UseRealTime();

}  // namespace

int main(int argc, char** argv)
{
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (g_cli_seconds > 0 && g_format_seconds > 0)
    std::printf("CLI %.3f s (median) for %d steps (%.0f steps/s); std::to_chars alone %.3f s (median); "
                "CLI / to_chars = %.2f (limit 2)\n",
                g_cli_seconds, kSteps, kSteps / g_cli_seconds, g_format_seconds,
                g_cli_seconds / g_format_seconds);
  std::error_code ec;
  fs::remove_all(workDir(), ec);
  return 0;
}
