// `mlrobot run`'s tables as a transaction: a full disk and a file-size limit (exit 5 with the
// system's reason), SIGTERM / SIGINT (exit 143 / 130, run.json "stopped"), SIGKILL (the previous
// tables stay under the final names), two runs into one directory (the second refused by the
// lock), symlinks in the output directory (never followed), a table name taken by a directory.
// In every case the final names hold whole tables that all end on the same step, or the previous
// results, or nothing.

#include "test_paths.hpp"
#include "catch.hpp"
#include "cli/run_command.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

using mixedloop_test::has;
using mixedloop_test::runCommand;
using mixedloop_test::slurp;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const std::string kOut = std::string(MIXEDLOOP_BINARY_DIR) + "/cli_output";
const std::string kThesis = std::string(MIXEDLOOP_SOURCE_DIR) + "/data/kulkarni1985/config.json";
const std::vector<std::string> kTables{"joints.csv", "points.csv", "links.csv", "reactions.csv", "solver.csv"};


/// The thesis robot with a million fine steps (increments 1e-5 of the thesis's: the same branch),
/// about ten seconds of writing: long enough to be stopped or killed in the middle.
std::string longConfig()
{
  const std::string path = kOut + "/long.json";
  if (fs::exists(path)) return path;
  fs::create_directories(kOut);
  std::ifstream in(kThesis);
  json c = json::parse(in);
  c["motion"]["steps"] = 1000000;
  for (auto& d : c["motion"]["driven"]) d["increment"] = d["increment"].get<double>() * 1e-5;
  std::ofstream(path) << c.dump(2);
  return path;
}

struct Spawn {
  long fsize_limit = -1;       ///< RLIMIT_FSIZE of the child (bytes), if >= 0
  bool ignore_sigxfsz = false;  ///< SIGXFSZ ignored in the child before exec
};

/// Starts `mlrobot args...` with stdout and stderr into capture + ".stdout" / ".stderr".
pid_t spawnMlrobot(const std::vector<std::string>& args, const std::string& capture, Spawn how = {})
{
  std::vector<std::string> all{MIXEDLOOP_MLROBOT};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string out = capture + ".stdout", err = capture + ".stderr";
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (o < 0 || e < 0) ::_exit(126);
    ::dup2(o, 1);
    ::dup2(e, 2);
    if (how.ignore_sigxfsz) std::signal(SIGXFSZ, SIG_IGN);
    if (how.fsize_limit >= 0) {
      const rlimit r{static_cast<rlim_t>(how.fsize_limit), static_cast<rlim_t>(how.fsize_limit)};
      if (::setrlimit(RLIMIT_FSIZE, &r) != 0) ::_exit(126);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

/// The exit code of `pid`, or 1000 + the signal that ended it.
int waitFor(pid_t pid)
{
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return -1;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 1000 + WTERMSIG(status);
  return -1;
}

long long fileSize(const std::string& path)
{
  struct stat st;
  return ::lstat(path.c_str(), &st) == 0 ? static_cast<long long>(st.st_size) : -1;
}

/// Waits (up to 60 s) until the run `pid` has written `bytes` of its points.csv temporary.
bool waitForProgress(const std::string& dir, pid_t pid, long long bytes)
{
  const std::string tmp = dir + "/.points.csv.tmp-" + std::to_string(pid);
  for (int i = 0; i < 6000; ++i) {
    if (fileSize(tmp) >= bytes) return true;
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return false;  // ended already
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

/// What a table file holds: whether it is whole (a header, every line complete, the same number
/// of fields on every line, steps 1..n with the same number of rows each) and its steps.
struct TableCheck {
  bool whole = false;
  long steps = 0;
  std::string problem;
};

TableCheck checkTable(const std::string& path)
{
  TableCheck r;
  const std::string text = slurp(path);
  if (text.empty() || text.back() != '\n') {
    r.problem = "does not end with a complete line";
    return r;
  }
  std::size_t pos = text.find('\n');
  const std::string header = text.substr(0, pos);
  const auto fields = [](const std::string& line) { return std::count(line.begin(), line.end(), ',') + 1; };
  const long columns = static_cast<long>(fields(header));
  if (header.rfind("step,", 0) != 0) {
    r.problem = "no header";
    return r;
  }
  long step = 0, rows = 0, rows_per_step = -1;
  for (++pos; pos < text.size();) {
    const std::size_t end = text.find('\n', pos);
    const std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    if (static_cast<long>(fields(line)) != columns) {
      r.problem = "a line with " + std::to_string(fields(line)) + " fields: " + line;
      return r;
    }
    const long s = std::stol(line.substr(0, line.find(',')));
    if (s == step) {
      ++rows;
      continue;
    }
    if (s != step + 1 || (step > 0 && rows_per_step >= 0 && rows != rows_per_step)) {
      r.problem = "step " + std::to_string(s) + " after step " + std::to_string(step);
      return r;
    }
    if (step > 0) rows_per_step = rows;
    step = s;
    rows = 1;
  }
  if (step > 0 && rows_per_step >= 0 && rows != rows_per_step) {
    r.problem = "the last step has " + std::to_string(rows) + " rows, the others " + std::to_string(rows_per_step);
    return r;
  }
  r.whole = true;
  r.steps = step;
  return r;
}

/// Every table in `dir` whole and on the same step; returns that step count.
long checkTables(const std::string& dir)
{
  long steps = -1;
  for (const auto& t : kTables) {
    INFO(dir << "/" << t);
    REQUIRE(fs::is_regular_file(fs::symlink_status(dir + "/" + t)));
    const TableCheck c = checkTable(dir + "/" + t);
    INFO(c.problem);
    CHECK(c.whole);
    if (steps < 0) steps = c.steps;
    CHECK(c.steps == steps);
  }
  return steps;
}

json manifest(const std::string& dir)
{
  std::ifstream in(dir + "/run.json");
  return json::parse(in);
}

/// The temporaries in `dir` (".NAME.tmp-PID").
std::vector<std::string> temporaries(const std::string& dir)
{
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n[0] == '.' && has(n, ".tmp-")) out.push_back(n);
  }
  return out;
}

/// The contents of the tables and the manifest in `dir` (empty for a missing file).
std::map<std::string, std::string> snapshot(const std::string& dir)
{
  std::map<std::string, std::string> s;
  for (const auto& t : kTables) s[t] = fs::exists(dir + "/" + t) ? slurp(dir + "/" + t) : std::string("<missing>");
  s["run.json"] = fs::exists(dir + "/run.json") ? slurp(dir + "/run.json") : std::string("<missing>");
  return s;
}

/// A stopped run's tables and manifest agree: every table on step k, run.json "stopped" at k.
long checkStopped(const std::string& dir, const std::string& why)
{
  const long steps = checkTables(dir);
  const json m = manifest(dir);
  CHECK(m.at("status") == "stopped");
  CHECK(m.at("steps_complete") == steps);
  CHECK(m.at("stopped_at_step").get<long>() > steps);
  CHECK(has(m.at("why").get<std::string>(), why));
  CHECK(m.at("mlrobot_version").is_string());
  REQUIRE(m.at("tables").size() == kTables.size());
  for (std::size_t t = 0; t < kTables.size(); ++t) {
    CHECK(m["tables"][t]["file"] == kTables[t]);
    CHECK(m["tables"][t]["bytes"] == fileSize(dir + "/" + kTables[t]));
  }
  CHECK(temporaries(dir).empty());
  return steps;
}

}  // namespace

TEST_CASE("a full disk: exit 5 with the reason; every table ends on the same whole step")
{
  const std::string mnt = kOut + "/tmpfs";
  fs::create_directories(mnt);
  for (const char* size : {"size=256k", "size=1m"}) {
    INFO(size);
    if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, size) != 0) {
      WARN("cannot mount a tmpfs here (" << std::strerror(errno) << "): the file-size limit test stands in");
      return;
    }
    struct Unmount {
      std::string dir;
      ~Unmount() { ::umount2(dir.c_str(), MNT_DETACH); }
    } unmount{mnt};
    const std::string dir = mnt + "/out";
    // Previous results first, then a run that fills the disk.
    REQUIRE(runCommand({MIXEDLOOP_MLROBOT, "run", kThesis, "-o", dir}, kOut + "/disk_full_prev").exit_code == 0);
    const auto r = runCommand({MIXEDLOOP_MLROBOT, "run", longConfig(), "-o", dir}, kOut + "/disk_full");
    INFO(r.err);
    CHECK(r.exit_code == 5);
    CHECK(r.err.rfind("mlrobot: error: " + dir + "/", 0) == 0);
    CHECK(has(r.err, ".csv: cannot write: No space left on device"));
    CHECK(has(r.err, "cut back to the last step they all hold"));
    const long steps = checkStopped(dir, "No space left on device");
    if (std::string(size) == "size=1m") CHECK(steps > 0);  // blocks were written before it filled
  }
}

TEST_CASE("a file-size limit: exit 5 with the reason; every table ends on the same whole step")
{
  // With SIGXFSZ ignored by the caller, and left at its default (mlrobot ignores it itself).
  for (const bool ignored : {true, false}) {
    INFO("SIGXFSZ ignored by the caller: " << ignored);
    const std::string dir = kOut + "/fsize";
    fs::remove_all(dir);
    Spawn how;
    how.fsize_limit = 1 << 20;
    how.ignore_sigxfsz = ignored;
    const pid_t pid = spawnMlrobot({"run", longConfig(), "-o", dir}, kOut + "/fsize", how);
    const int code = waitFor(pid);
    const std::string err = slurp(kOut + "/fsize.stderr");
    INFO(err);
    CHECK(code == 5);
    CHECK(has(err, ".csv: cannot write: File too large"));
    const long steps = checkStopped(dir, "File too large");
    CHECK(steps > 0);
  }
}

TEST_CASE("SIGTERM and SIGINT stop a run between steps: equal tables, run.json stopped at step k")
{
  for (const int sig : {SIGTERM, SIGINT}) {
    INFO("signal " << sig);
    const std::string dir = kOut + "/sigterm";
    fs::remove_all(dir);
    const pid_t pid = spawnMlrobot({"run", longConfig(), "-o", dir}, kOut + "/sigterm");
    REQUIRE(waitForProgress(dir, pid, 1 << 20));
    ::kill(pid, sig);
    const int code = waitFor(pid);
    const std::string err = slurp(kOut + "/sigterm.stderr");
    INFO(err);
    CHECK(code == 128 + sig);
    CHECK(has(err, "stopped by signal " + std::to_string(sig)));
    const long steps = checkStopped(dir, "stopped by signal " + std::to_string(sig));
    CHECK(steps > 0);
    CHECK(manifest(dir).at("stopped_at_step") == steps + 1);
    CHECK(has(err, "steps 1-" + std::to_string(steps) + " are complete in the tables"));
  }
}

TEST_CASE("SIGKILL leaves the previous results under the final names, or none; the next run cleans up")
{
  const std::string dir = kOut + "/sigkill";
  for (const bool previous : {true, false}) {
    INFO("previous results: " << previous);
    fs::remove_all(dir);
    if (previous) REQUIRE(runCommand({MIXEDLOOP_MLROBOT, "run", kThesis, "-o", dir}, kOut + "/sigkill_prev").exit_code == 0);
    const auto before = snapshot(dir.c_str());
    const pid_t pid = spawnMlrobot({"run", longConfig(), "-o", dir}, kOut + "/sigkill");
    REQUIRE(waitForProgress(dir, pid, 1 << 20));
    ::kill(pid, SIGKILL);
    CHECK(waitFor(pid) == 1000 + SIGKILL);
    CHECK(snapshot(dir) == before);  // byte for byte, or still missing
    if (previous) {
      CHECK(checkTables(dir) == 5);
      CHECK(manifest(dir).at("status") == "complete");
    }
    // The killed run's temporaries remain, recognizable by name, and the next run removes them.
    const auto left = temporaries(dir);
    CHECK(std::find(left.begin(), left.end(), ".joints.csv.tmp-" + std::to_string(pid)) != left.end());
    const auto next = runCommand({MIXEDLOOP_MLROBOT, "run", kThesis, "-o", dir}, kOut + "/sigkill_next");
    CHECK(next.exit_code == 0);
    CHECK(temporaries(dir).empty());
    CHECK(checkTables(dir) == 5);
  }
}

TEST_CASE("a second run into a directory in use is refused by the lock")
{
  const std::string dir = kOut + "/locked";
  fs::remove_all(dir);
  const pid_t pid = spawnMlrobot({"run", longConfig(), "-o", dir}, kOut + "/locked_first");
  REQUIRE(waitForProgress(dir, pid, 1 << 16));
  const auto second = runCommand({MIXEDLOOP_MLROBOT, "run", kThesis, "-o", dir}, kOut + "/locked_second");
  INFO(second.err);
  CHECK(second.exit_code == 5);
  CHECK(second.err == "mlrobot: error: " + dir + ": the output directory is in use by another mlrobot run (process " +
                          std::to_string(pid) + "), which holds " + dir +
                          "/.mlrobot.lock: wait for it to end or choose another output directory\n");
  // The second run touched nothing: the first one's temporaries are there, no final name yet.
  CHECK(fs::exists(dir + "/.joints.csv.tmp-" + std::to_string(pid)));
  for (const auto& t : kTables) CHECK_FALSE(fs::exists(dir + "/" + t));
  ::kill(pid, SIGTERM);
  CHECK(waitFor(pid) == 128 + SIGTERM);
  CHECK(checkStopped(dir, "signal 15") > 0);
  // The lock is released with the run.
  CHECK(runCommand({MIXEDLOOP_MLROBOT, "run", kThesis, "-o", dir}, kOut + "/locked_third").exit_code == 0);
  CHECK(manifest(dir).at("status") == "complete");
}

TEST_CASE("symlinks in the output directory are replaced, never followed")
{
  const std::string dir = kOut + "/symlinks";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string victim = kOut + "/symlink_victim.txt", victim2 = kOut + "/symlink_victim2.txt";
  std::ofstream(victim) << "precious\n";
  std::ofstream(victim2) << "also precious\n";
  fs::create_symlink(victim, dir + "/joints.csv");
  fs::create_symlink(victim2, dir + "/.points.csv.tmp-4000000");  // a planted temporary
  const auto r = runCommand({MIXEDLOOP_MLROBOT, "run", kThesis, "-o", dir}, kOut + "/symlinks");
  INFO(r.err);
  CHECK(r.exit_code == 0);
  CHECK(slurp(victim) == "precious\n");
  CHECK(slurp(victim2) == "also precious\n");
  CHECK(fs::is_regular_file(fs::symlink_status(dir + "/joints.csv")));  // the link itself replaced
  CHECK(checkTables(dir) == 5);
  CHECK(temporaries(dir).empty());
  // A symlinked lock file is refused, its target untouched.
  const std::string dir2 = kOut + "/symlinked_lock";
  fs::remove_all(dir2);
  fs::create_directories(dir2);
  fs::create_symlink(victim, dir2 + "/.mlrobot.lock");
  const auto l = runCommand({MIXEDLOOP_MLROBOT, "run", kThesis, "-o", dir2}, kOut + "/symlinked_lock");
  INFO(l.err);
  CHECK(l.exit_code == 5);
  CHECK(l.err == "mlrobot: error: " + dir2 + "/.mlrobot.lock: cannot open the lock file: Too many levels of symbolic links\n");
  CHECK(slurp(victim) == "precious\n");
  // sweep.csv as well.
  const std::string dir3 = kOut + "/symlinked_sweep";
  fs::remove_all(dir3);
  fs::create_directories(dir3);
  fs::create_symlink(victim, dir3 + "/sweep.csv");
  const auto s = runCommand({MIXEDLOOP_MLROBOT, "sweep", kThesis, "--set", "links[5].mass=5,10", "-o", dir3},
                            kOut + "/symlinked_sweep");
  INFO(s.err);
  CHECK(s.exit_code == 0);
  CHECK(slurp(victim) == "precious\n");
  CHECK(fs::is_regular_file(fs::symlink_status(dir3 + "/sweep.csv")));
  CHECK(has(slurp(dir3 + "/sweep.csv"), "status"));
}

TEST_CASE("a table name taken by a directory: a clear error, nothing truncated")
{
  const std::string dir = kOut + "/taken";
  fs::remove_all(dir);
  REQUIRE(runCommand({MIXEDLOOP_MLROBOT, "run", kThesis, "-o", dir}, kOut + "/taken_prev").exit_code == 0);
  fs::remove(dir + "/points.csv");
  fs::create_directory(dir + "/points.csv");
  const auto before = snapshot(dir);
  const auto r = runCommand({MIXEDLOOP_MLROBOT, "run", kThesis, "-o", dir}, kOut + "/taken");
  INFO(r.err);
  CHECK(r.exit_code == 5);
  CHECK(r.err == "mlrobot: error: " + dir + "/points.csv: cannot write: Is a directory: the name of a table is taken; nothing was written\n");
  CHECK(snapshot(dir) == before);  // joints.csv and the others as they were
  CHECK(temporaries(dir).empty());
  CHECK(fs::is_directory(dir + "/points.csv"));
}

TEST_CASE("a dead point (exit 4) puts the complete steps in place with run.json stopped at the failed step")
{
  const std::string dir = kOut + "/dead_point";
  fs::remove_all(dir);
  const std::string config = std::string(MIXEDLOOP_SOURCE_DIR) + "/data/invalid/dead_point_step3.json";
  const auto r = runCommand({MIXEDLOOP_MLROBOT, "run", config, "-o", dir}, kOut + "/dead_point");
  INFO(r.err);
  CHECK(r.exit_code == 4);
  CHECK(checkStopped(dir, "dead point") == 2);
  CHECK(manifest(dir).at("stopped_at_step") == 3);
  CHECK(manifest(dir).at("config") == config);
}
