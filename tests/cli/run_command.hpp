#pragma once
// Runs a command through the shell and captures its exit code, stdout and stderr (for the CLI
// tests). Arguments are quoted for a POSIX shell. runMeasured runs one without a shell and also
// gives its wall time and peak resident memory.

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace mixedloop_test {

inline std::string shellQuote(const std::string& s)
{
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string slurp(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs `args` (the program first); `capture_prefix` names the files that receive the output.
inline CommandResult runCommand(const std::vector<std::string>& args,
                                const std::string& capture_prefix)
{
  std::string cmd;
  for (const auto& a : args) cmd += (cmd.empty() ? "" : " ") + shellQuote(a);
  const std::string out = capture_prefix + ".stdout", err = capture_prefix + ".stderr";
  cmd += " >" + shellQuote(out) + " 2>" + shellQuote(err);
  const int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = (status != -1 && WIFEXITED(status)) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  std::remove(out.c_str());
  std::remove(err.c_str());
  return r;
}

/// `program ARGS...` with its output captured under DIR/TAG (DIR created): the CLI tests'
/// `mlrobot(args, tag)`.
inline CommandResult runProgramIn(const std::string& dir, const std::string& program,
                                  const std::vector<std::string>& args, const std::string& tag)
{
  std::string mk = "mkdir -p " + shellQuote(dir);
  if (std::system(mk.c_str()) != 0) return {};
  std::vector<std::string> all{program};
  all.insert(all.end(), args.begin(), args.end());
  return runCommand(all, dir + "/" + tag);
}

/// Whether `s` contains `part` (the messages the CLI tests look for).
inline bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

struct MeasuredResult : CommandResult {
  double seconds = 0;       ///< wall time from fork to exit
  long peak_rss_kb = 0;     ///< the child's peak resident set (wait4's ru_maxrss)
};

/// Runs `args` (the program first, found on PATH) as a child of this process, stdout and stderr
/// into `capture_prefix`.stdout / .stderr, and measures that child alone (wait4).
inline MeasuredResult runMeasured(const std::vector<std::string>& args, const std::string& capture_prefix)
{
  const std::string out = capture_prefix + ".stdout", err = capture_prefix + ".stderr";
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  MeasuredResult r;
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (o < 0 || e < 0 || ::dup2(o, 1) < 0 || ::dup2(e, 2) < 0) ::_exit(126);
    ::execvp(argv[0], argv.data());
    ::_exit(127);
  }
  if (pid < 0) return r;
  int status = 0;
  struct rusage usage {};
  if (::wait4(pid, &status, 0, &usage) != pid) return r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.peak_rss_kb = usage.ru_maxrss;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  std::remove(out.c_str());
  std::remove(err.c_str());
  return r;
}

}  // namespace mixedloop_test
