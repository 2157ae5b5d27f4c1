#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace mbc::testing {

/// Output and exit status of a shell command.
struct CommandResult {
  int status = -1;     ///< exit status; -1 when it did not exit normally
  std::string output;  ///< what it printed (stderr too unless redirected)
};

/// Runs `command` through the shell, stderr merged into the output unless
/// the command redirects it itself.
inline CommandResult RunCommand(const std::string& command, bool merge_stderr = true) {
  CommandResult r;
  FILE* p = popen((command + (merge_stderr ? " 2>&1" : " 2>/dev/null")).c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) r.output.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

/// `mbc ARGS`, the front end built with the tests.
inline CommandResult RunMbc(const std::string& args) {
  return RunCommand(std::string(MBC_CLI) + " " + args);
}

}  // namespace mbc::testing
