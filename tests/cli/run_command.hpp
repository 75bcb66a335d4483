#pragma once
// Runs a command through the shell and captures its exit code, stdout and stderr (for the CLI
// tests). Arguments are quoted for a POSIX shell.

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>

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

}  // namespace mixedloop_test
