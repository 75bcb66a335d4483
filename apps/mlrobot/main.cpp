// mlrobot: a thin command line over the mixedloop library.
//
//   mlrobot run CONFIG [-o DIR]   run every step and write the step tables
//   mlrobot run CONFIG --report   the same, then DIR/report.html
//   mlrobot report CONFIG [-o DIR] run every step in memory and write DIR/report.html
//   mlrobot check CONFIG          validate, print the topology and the mobility
//   mlrobot sweep CONFIG --set PATH=VALUES... [--zip] [-j N] [-o DIR]
//                                 run variants on every core, write DIR/sweep.csv
//   mlrobot compare CONFIG [-o DIR] [--keep LINK...]
//                                 the open-loop equivalent's efforts beside the mixed-loop
//                                 robot's: DIR/compare.csv and a summary on stdout
//
// Exit codes: 0 success; 2 usage; 3 invalid input (file, schema, topology, mobility);
// 4 numerical failure (dead point, no convergence); 5 output could not be written (the system's
// reason, the file); 128 + N stopped by signal N (SIGINT 130, SIGTERM 143; `run` only, the tables
// then hold the complete steps and run.json says "stopped"); 1 internal error.
// Diagnostics on stderr as "mlrobot: error: FILE: what"; warnings (what a reader skipped or
// defaulted, the run going on) as "mlrobot: warning: FILE: what".

#include <mixedloop/compare.hpp>
#include <mixedloop/io.hpp>
#include <mixedloop/mixedloop.hpp>
#include <mixedloop/report.hpp>
#include <mixedloop/sweep.hpp>
#include <mixedloop/warnings.hpp>


#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

namespace {
enum ExitCode { Success = 0, Internal = 1, Usage = 2, InvalidInput = 3, Numerical = 4, OutputFailed = 5 };

/// loadRunConfig, then what the readers skipped or defaulted on stderr, one line each:
/// "mlrobot: warning: FILE: line N: what" (none when the configuration is refused: the error
/// line alone says why).
void printWarnings(const mixedloop::WarningCollector& warnings)
{
  for (const auto& w : warnings.warnings()) std::cerr << "mlrobot: warning: " << w << "\n";
}

mixedloop::RunConfig loadConfig(const std::string& path)
{
  mixedloop::WarningCollector warnings;
  mixedloop::RunConfig config = mixedloop::loadRunConfig(path);
  printWarnings(warnings);
  return config;
}

/// Set by SIGINT / SIGTERM to the signal's number, read by the run between steps.
std::atomic<int> g_stop{0};
static_assert(std::atomic<int>::is_always_lock_free, "the stop flag is set in a signal handler");

extern "C" void onStopSignal(int signal) { g_stop.store(signal, std::memory_order_relaxed); }

/// SIGINT and SIGTERM stop the run between two steps (a second one, the handler being reset,
/// ends the process at once: the final names then keep the previous tables). SIGXFSZ is ignored,
/// so that a file-size limit fails the write (EFBIG) instead of killing the process.
void installSignalHandlers()
{
  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART | SA_RESETHAND;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::signal(SIGXFSZ, SIG_IGN);
}

/// Progress of a run on stderr, when stderr is a terminal and the run has taken more than a
/// second: "mlrobot: step 41234 / 100000 (41%), 18750 steps/s, 3 s left", redrawn twice a second
/// on one line and cleared at the end. Nothing at all when stderr is not a terminal.
class Progress {
 public:
  Progress(int steps, const std::atomic<int>& done) : steps_(steps), done_(done)
  {
    if (::isatty(STDERR_FILENO)) thread_ = std::thread([this] { show(); });
  }
  ~Progress() { finish(); }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Stops the display and clears its line (before the run's own messages).
  void finish()
  {
    if (!thread_.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      finished_ = true;
    }
    wake_.notify_one();
    thread_.join();
  }

 private:
  void show()
  {
    using clock = std::chrono::steady_clock;
    const auto start = clock::now();
    bool drawn = false;
    std::unique_lock<std::mutex> lock(mutex_);
    while (!wake_.wait_for(lock, std::chrono::milliseconds(500), [this] { return finished_; })) {
      const double seconds = std::chrono::duration<double>(clock::now() - start).count();
      if (seconds < 1.0) continue;
      const int done = done_.load(std::memory_order_relaxed);
      const double rate = done / seconds;
      char line[160];
      std::snprintf(line, sizeof line, "\rmlrobot: step %d / %d (%.0f%%), %.0f steps/s, %.0f s left\033[K", done,
                    steps_, 100.0 * done / steps_, rate, rate > 0 ? (steps_ - done) / rate : 0.0);
      std::fputs(line, stderr);
      std::fflush(stderr);
      drawn = true;
    }
    if (drawn) {
      std::fputs("\r\033[K", stderr);
      std::fflush(stderr);
    }
  }

  int steps_;
  const std::atomic<int>& done_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool finished_ = false;
  std::thread thread_;
};

/// "PATH=v1,v2,..." or "PATH=first:last:count" (count values evenly spaced, both ends included).
mixedloop::SweepParameter parseSetOption(const std::string& text)
{
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw CLI::ValidationError("--set", "'" + text + "': expected PATH=v1,v2,... or PATH=first:last:count");
  mixedloop::SweepParameter p;
  p.path = text.substr(0, eq);
  const std::string values = text.substr(eq + 1);
  auto number = [&](const std::string& s) {
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != s.size() || !std::isfinite(x))
      throw CLI::ValidationError("--set", "'" + text + "': '" + s + "' is not a finite number");
    return x;
  };
  if (values.find(':') != std::string::npos) {
    const std::size_t a = values.find(':'), b = values.find(':', a + 1);
    if (b == std::string::npos || values.find(':', b + 1) != std::string::npos)
      throw CLI::ValidationError("--set", "'" + text + "': a range is first:last:count");
    const double first = number(values.substr(0, a)), last = number(values.substr(a + 1, b - a - 1));
    const double count = number(values.substr(b + 1));
    if (!(count >= 1 && count <= 1e8 && count == std::floor(count)))
      throw CLI::ValidationError("--set", "'" + text + "': the count must be a whole number from 1 to 1e8");
    const auto n = static_cast<std::size_t>(count);
    for (std::size_t i = 0; i < n; ++i)
      p.values.push_back(n == 1 ? first : first + (last - first) * static_cast<double>(i) / static_cast<double>(n - 1));
    return p;
  }
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = values.find(',', start);
    p.values.push_back(number(values.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return p;
}
}  // namespace

int main(int argc, char** argv)
{
  CLI::App app{"mlrobot: kinematic analysis of serial robots with closed loops (mixed-loop robots)",
               "mlrobot"};
  app.set_version_flag("--version", std::string("mlrobot ") + MIXEDLOOP_VERSION_STRING);
  app.require_subcommand(1);

  std::string config_path;
  std::string output_dir;
  CLI::App* run = app.add_subcommand("run", "Run every step and write the step tables (CSV, or NumPy .npy with output.format \"npy\")");
  run->add_option("CONFIG", config_path, "Run configuration (JSON, \"mlrobot\": 1)")->required();
  run->add_option("-o,--output", output_dir,
                  "Output directory (default: output.directory of the configuration)");
  bool with_report = false;
  run->add_flag("--report", with_report,
                "Also write report.html into the output directory (the HTML report, as 'mlrobot report' writes it)");
  CLI::App* report = app.add_subcommand(
      "report", "Run every step in memory and write one self-contained HTML report (report.html): "
                "the mechanism in 3D, animated, plots of every table, a summary");
  report->add_option("CONFIG", config_path, "Run configuration (JSON, \"mlrobot\": 1)")->required();
  report->add_option("-o,--output", output_dir,
                     "Output directory for report.html (default: output.directory of the configuration)");
  CLI::App* check = app.add_subcommand("check", "Validate a configuration and print its topology");
  check->add_option("CONFIG", config_path, "Run configuration (JSON, \"mlrobot\": 1)")->required();

  std::vector<std::string> sets;
  bool zip = false;
  int threads = 0;
  CLI::App* sweep = app.add_subcommand(
      "sweep", "Run variants of a configuration on every core and write a summary table (sweep.csv)");
  sweep->add_option("CONFIG", config_path, "Run configuration (JSON, \"mlrobot\": 1)")->required();
  sweep->add_option("--set", sets,
                    "A swept number: PATH=v1,v2,... or PATH=first:last:count, PATH the key path of a "
                    "number in the configuration (e.g. 'loads[0].force[1]=-10:10:21')")
      ->required();
  sweep->add_flag("--zip", zip, "Variant i takes value i of every --set (default: every combination)");
  sweep->add_option("-j,--threads", threads, "Threads (default: every core)")->check(CLI::NonNegativeNumber);
  sweep->add_option("-o,--output", output_dir,
                    "Output directory for sweep.csv (default: output.directory of the configuration)");

  std::vector<std::string> keep_links;
  CLI::App* compare = app.add_subcommand(
      "compare", "Run the robot and its open-loop equivalent through the same motion and compare their "
                 "efforts (compare.csv, and peak and RMS per actuator on stdout)");
  compare->add_option("CONFIG", config_path, "Run configuration (JSON, \"mlrobot\": 1)")->required();
  compare->add_option("-o,--output", output_dir,
                      "Output directory for compare.csv (default: output.directory of the configuration)");
  compare->add_option("--keep", keep_links,
                      "A loop link to keep in the open-loop equivalent although it carries no load (and the "
                      "tree path to it); one link per --keep, which may be repeated")
      ->allow_extra_args(false);

  try {
    app.parse(argc, argv);
    if (compare->parsed()) {
      std::signal(SIGXFSZ, SIG_IGN);
      const mixedloop::RunConfig config = loadConfig(config_path);
      mixedloop::CompareOptions options;
      options.keep_links = keep_links;
      const mixedloop::CompareResult result = mixedloop::runComparison(config, options);
      const std::string dir = output_dir.empty() ? config.output_directory : output_dir;
      const std::string table = (std::filesystem::path(dir) / "compare.csv").string();
      mixedloop::writeComparisonTable(result, config, table);
      std::cout << "mlrobot: compare " << config.path << ": the robot against its open-loop equivalent, "
                << result.steps << " step" << (result.steps == 1 ? "" : "s") << " written to " << table << "\n"
                << mixedloop::describeComparison(result, config);
      if (!result.outcome.ok()) {
        std::cerr << "mlrobot: error: " << config.path << ": " << result.outcome.message << "\n";
        return Numerical;
      }
      return Success;
    }
    if (sweep->parsed()) {
      std::signal(SIGXFSZ, SIG_IGN);
      mixedloop::SweepSpec spec;
      for (const auto& s : sets) spec.parameters.push_back(parseSetOption(s));
      spec.combination = zip ? mixedloop::SweepCombination::Zip : mixedloop::SweepCombination::Grid;
      spec.threads = threads;
      spec.keep = {mixedloop::Table::Reactions, mixedloop::Table::Solver};
      const mixedloop::RunConfig config = loadConfig(config_path);
      const mixedloop::SweepResult result = mixedloop::runSweep(config_path, spec);
      const std::string dir = output_dir.empty() ? config.output_directory : output_dir;
      std::error_code ec;
      std::filesystem::create_directories(dir, ec);
      if (ec || !std::filesystem::is_directory(dir))
        throw mixedloop::InputError(dir + ": cannot create the output directory" + (ec ? ": " + ec.message() : std::string()));
      const std::string table = (std::filesystem::path(dir) / "sweep.csv").string();
      mixedloop::writeSweepSummary(result, config, table);
      int failed = 0;
      for (const auto& o : result.outcomes) {
        if (o.ok()) continue;
        if (++failed <= 3) std::cerr << "mlrobot: error: " << o.message << "\n";
      }
      if (failed > 3) std::cerr << "mlrobot: error: ... and " << (failed - 3) << " more (see " << table << ")\n";
      std::cout << "mlrobot: " << result.variants() << " variants (" << (result.variants() - failed)
                << " complete, " << failed << " failed) written to " << table << "\n";
      return failed == 0 ? Success : Numerical;
    }
    if (run->parsed() || report->parsed()) installSignalHandlers();
    const mixedloop::RunConfig config = loadConfig(config_path);
    if (check->parsed()) {
      {
        mixedloop::WarningCollector warnings;  // what the analysis of the start found (idle rods)
        const std::string topology = mixedloop::describeTopology(config);
        printWarnings(warnings);
        std::cout << topology;
      }
      const mixedloop::StartCheck start = mixedloop::checkStart(config);
      if (!start.mobility) throw mixedloop::InputError(config.path + ": " + start.message);
      if (!start.closed) {  // no verdict without a closed pose: a numerical failure, as `run` would give
        std::cerr << "mlrobot: error: " << config.path << ": step 1: " << start.message << "\n";
        return Numerical;
      }
      return Success;
    }
    const std::string dir = output_dir.empty() ? config.output_directory : output_dir;
    // The HTML report from a run of its own in memory (the same numbers as the tables'): written
    // for a complete run and for one that stopped on a numerical failure (the page says where and
    // why); not after a signal. Returns the exit code. `after_run`: the run's own message of a
    // numerical failure is already on stderr.
    const auto writeReport = [&](bool after_run) {
      mixedloop::WarningCollector warnings;
      const mixedloop::Report r = mixedloop::writeReport(config, dir, {}, &g_stop);
      if (!after_run) printWarnings(warnings);  // after `run`, printed with its summary already
      const std::string file = (std::filesystem::path(dir) / mixedloop::reportFileName()).string();
      if (r.outcome.stop_signal != 0) {
        std::cerr << "mlrobot: error: " << config.path << ": " << r.outcome.message << "; " << file
                  << " was not written\n";
        return 128 + r.outcome.stop_signal;
      }
      // After `run`, whose summary line is out already, one line on the report; alone, the run's
      // summary line as `run` prints it, naming the report.
      const std::string frames = " (" + std::to_string(r.frames.size()) + " frames)";
      if (after_run)
        std::cout << "mlrobot: report of " << (r.outcome.ok() ? "" : "the ") << r.outcome.steps_completed
                  << (r.outcome.ok() ? " steps" : " complete steps") << frames << " written to " << file << "\n";
      else
        std::cout << "mlrobot: " << mixedloop::summaryText(config, r.outcome) << "; report in " << file << frames
                  << (r.outcome.ok() ? "" : " (stopped)") << "\n";
      if (!r.outcome.ok()) {
        if (!after_run)
          std::cerr << "mlrobot: error: " << config.path << ": " << r.outcome.message << "\n";
        return static_cast<int>(Numerical);
      }
      return static_cast<int>(Success);
    };
    if (report->parsed()) return writeReport(false);
    std::atomic<int> steps_done{0};
    mixedloop::RunOutcome outcome;
    {
      mixedloop::WarningCollector warnings;
      Progress progress(config.steps, steps_done);
      outcome = mixedloop::runAnalysis(config, dir, &g_stop, &steps_done);
      progress.finish();
      printWarnings(warnings);
    }
    // The summary line, on every run that began: what the complete steps reached.
    const std::string every =
        config.output_every > 1 ? " (every " + std::to_string(config.output_every) + " steps)" : std::string();
    std::cout << "mlrobot: " << mixedloop::summaryText(config, outcome) << "; tables in " << dir << every
              << (outcome.ok() ? "" : " (stopped)") << "\n";
    if (outcome.stop_signal != 0) {
      std::cerr << "mlrobot: error: " << config.path << ": " << outcome.message << "\n";
      return 128 + outcome.stop_signal;
    }
    if (!outcome.ok()) {
      std::cerr << "mlrobot: error: " << config.path << ": " << outcome.message << "\n";
      if (with_report) {
        const int code = writeReport(true);
        if (code != Numerical) return code;  // a signal during the report's pass
      }
      return Numerical;
    }
    if (with_report) return writeReport(true);
    return Success;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "mlrobot: error: " << e.what() << "\nRun 'mlrobot --help' for usage.\n";
    return Usage;
  } catch (const mixedloop::OutputError& e) {
    std::cerr << "mlrobot: error: " << e.what() << "\n";
    return OutputFailed;
  } catch (const mixedloop::InputError& e) {
    std::cerr << "mlrobot: error: " << e.what() << "\n";
    return InvalidInput;
  } catch (const std::bad_alloc&) {
    std::cerr << "mlrobot: error: out of memory\n";
    return Internal;
  } catch (const std::exception& e) {
    std::cerr << "mlrobot: error: internal error: " << e.what() << "\n";
    return Internal;
  }
}
