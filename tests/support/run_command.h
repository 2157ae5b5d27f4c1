#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <string>

#include "mbc/process/spawn.h"

namespace mbc::testing {

/// Output and exit status of a shell command.
struct CommandResult {
  int status = -1;     ///< exit status; -1 when it did not exit normally or could not start
  std::string output;  ///< what it printed (stderr too unless redirected)
};

/// Runs `command` through the shell (process::Spawn of sh -c), stderr
/// merged into the output unless the command redirects it itself (or, with
/// merge_stderr false, to /dev/null).
inline CommandResult RunCommand(const std::string& command, bool merge_stderr = true) {
  CommandResult r;
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) return r;
  process::SpawnOptions o;
  o.stdout_to = process::Redirect::Fd(fds[1]);
  o.stderr_to = merge_stderr ? process::Redirect::Stdout() : process::Redirect::Null();
  process::Child child;
  try {
    child = process::Spawn({"/bin/sh", "-c", command}, o);
  } catch (const process::SpawnError& e) {
    close(fds[0]);
    close(fds[1]);
    r.output = e.what();
    return r;
  }
  close(fds[1]);
  char buf[4096];
  ssize_t n;
  while ((n = read(fds[0], buf, sizeof(buf))) != 0) {
    if (n > 0)
      r.output.append(buf, static_cast<std::size_t>(n));
    else if (errno != EINTR)
      break;
  }
  close(fds[0]);
  r.status = child.Wait();
  return r;
}

/// `mbc ARGS`, the front end built with the tests.
inline CommandResult RunMbc(const std::string& args) {
  return RunCommand(std::string(MBC_CLI) + " " + args);
}

}  // namespace mbc::testing
