#pragma once

// Child processes for the tools' tests: start with argv (no shell), read
// their stderr or stdout line by line, wait with a timeout, stop by PID.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

namespace mbc::testing {

class Subprocess {
 public:
  /// Starts argv[0] with the arguments; its stdout and stderr go to one pipe.
  explicit Subprocess(const std::vector<std::string>& argv) {
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      dup2(fds[1], STDOUT_FILENO);
      dup2(fds[1], STDERR_FILENO);
      std::vector<char*> args;
      for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      execvp(args[0], args.data());
      _exit(127);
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

  pid_t pid() const { return pid_; }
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
    return WIFEXITED(status_) ? WEXITSTATUS(status_) : -1;
  }

  void Signal(int sig) {
    if (pid_ > 0 && !exited_) kill(pid_, sig);
  }
  void Kill() {
    if (pid_ > 0 && !Exited()) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &status_, 0);
      exited_ = true;
    }
  }

 private:
  bool Exited() {
    if (exited_ || pid_ <= 0) return true;
    if (waitpid(pid_, &status_, WNOHANG) == pid_) exited_ = true;
    return exited_;
  }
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

  pid_t pid_ = -1;
  int fd_ = -1;
  int status_ = 0;
  bool exited_ = false;
  std::string output_;
};

}  // namespace mbc::testing
