#pragma once

// Child processes for the tools' tests: start with argv (no shell, through
// process::Spawn), read their stderr or stdout line by line, wait with a
// timeout, stop by PID.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "mbc/process/spawn.h"

namespace mbc::testing {

class Subprocess {
 public:
  /// Starts argv[0] with the arguments; its stdout and stderr go to one pipe.
  /// A program that cannot be started fails the test and leaves an exited child.
  explicit Subprocess(const std::vector<std::string>& argv) {
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) return;
    process::SpawnOptions o;
    o.stdout_to = process::Redirect::Fd(fds[1]);
    o.stderr_to = process::Redirect::Stdout();
    try {
      child_ = process::Spawn(argv, o);
    } catch (const process::SpawnError& e) {
      ADD_FAILURE() << e.what();
    }
    close(fds[1]);
    fd_ = fds[0];
  }
  ~Subprocess() {
    Kill();
    if (fd_ >= 0) close(fd_);
  }
  Subprocess(const Subprocess&) = delete;
  Subprocess& operator=(const Subprocess&) = delete;

  pid_t pid() const { return child_.pid(); }
  /// Everything read from the child's output so far.
  const std::string& output() const { return output_; }

  /// Reads output until it contains `text` or timeout_s passes; true if found.
  bool WaitForOutput(const std::string& text, double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (output_.find(text) == std::string::npos) {
      if (std::chrono::steady_clock::now() > end) return false;
      if (!ReadSome(50)) {
        if (Exited()) return output_.find(text) != std::string::npos;
      }
    }
    return true;
  }

  /// Waits for the exit (reading output meanwhile); returns the exit status,
  /// or -1 after timeout_s (the child is then killed) or on a signal.
  int Wait(double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (!Exited()) {
      if (std::chrono::steady_clock::now() > end) {
        Kill();
        return -1;
      }
      ReadSome(20);
    }
    while (ReadSome(0)) {
    }
    return child_.exit_code();
  }

  void Signal(int sig) { child_.Signal(sig); }
  void Kill() { child_.Stop(SIGKILL, 0); }

 private:
  bool Exited() { return !child_.started() || child_.Poll(); }
  bool ReadSome(int timeout_ms) {
    if (fd_ < 0) return false;
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, timeout_ms) <= 0) return false;
    char buf[4096];
    const ssize_t n = read(fd_, buf, sizeof(buf));
    if (n <= 0) return false;
    output_.append(buf, static_cast<std::size_t>(n));
    return true;
  }

  process::Child child_;
  int fd_ = -1;
  std::string output_;
};

}  // namespace mbc::testing
