#pragma once

#include <sys/types.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace mbc::process {

/// Where one of the child's standard streams goes.
struct Redirect {
  enum class Kind {
    kInherit,  ///< the parent's stream
    kNull,     ///< /dev/null
    kFile,     ///< a file, truncated
    kAppend,   ///< a file, appended to
    kFd,       ///< a descriptor of the parent (e.g. a pipe's write end)
    kStdout,   ///< stderr only: wherever stdout goes
  };
  Kind kind = Kind::kInherit;
  std::string path;  ///< kFile, kAppend
  int fd = -1;       ///< kFd

  static Redirect Inherit() { return {}; }
  static Redirect Null() { return {Kind::kNull, "", -1}; }
  static Redirect File(const std::string& p) { return {Kind::kFile, p, -1}; }
  static Redirect Append(const std::string& p) { return {Kind::kAppend, p, -1}; }
  static Redirect Fd(int d) { return {Kind::kFd, "", d}; }
  static Redirect Stdout() { return {Kind::kStdout, "", -1}; }
};

/// How a child starts. Everything is prepared in the parent; the child only
/// executes what posix_spawnp was given (no allocation, no putenv between
/// fork and exec, so a process with threads, e.g. LCM's receive thread, may
/// spawn).
struct SpawnOptions {
  /// NAME=VALUE entries added to the parent's environment (an entry replaces
  /// the parent's variable of the same name).
  std::vector<std::string> env;
  std::string cwd;                            ///< working directory; empty: the parent's
  Redirect stdin_from = Redirect::Inherit();  ///< kInherit or kNull (or kFile, read)
  Redirect stdout_to = Redirect::Inherit();
  Redirect stderr_to = Redirect::Inherit();
  /// The child leads a process group of its own (Ctrl-C on the terminal then
  /// reaches only the parent, which stops the child itself); Child::Signal
  /// then signals the whole group.
  bool new_process_group = false;
  /// SCHED_FIFO at this priority; 0: the parent's scheduling policy.
  int rt_priority = 0;
};

/// A process could not be started; what() names the program and the reason
/// (e.g. "cannot start nosuchprogram: No such file or directory").
class SpawnError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A started child process. It is waited for by Poll/Wait/Stop; a Child that
/// is destroyed while its process runs kills it (SIGKILL, to its group when
/// it has one) and reaps it, so that no child outlives its owner unseen.
class Child {
 public:
  Child() = default;
  ~Child();
  Child(Child&& other) noexcept;
  Child& operator=(Child&& other) noexcept;
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }
  /// True once a process was started (even if it has exited since).
  bool started() const { return pid_ > 0; }
  /// True once the process has exited and was reaped (reaps it when it has).
  bool Poll();
  /// Waits for the exit; returns exit_code().
  int Wait();
  /// Waits up to timeout_s; true when the process has exited.
  bool WaitFor(double timeout_s);
  /// Sends sig to the process, or to its group when it leads one; nothing once it has exited.
  void Signal(int sig);
  /// Sends sig, waits up to timeout_s, then SIGKILL; the process is reaped on return.
  void Stop(int sig, double timeout_s);

  /// The exit status once exited normally; -1 while running or after a signal.
  int exit_code() const;
  /// The signal that ended the process; 0 while running or after a normal exit.
  int term_signal() const;
  /// True once exited normally with status 0.
  bool succeeded() const { return exit_code() == 0; }
  /// The raw wait status (sys/wait.h macros), once exited.
  int wait_status() const { return status_; }

 private:
  friend Child Spawn(const std::vector<std::string>&, const SpawnOptions&);
  pid_t pid_ = -1;
  bool group_ = false;
  bool exited_ = false;
  int status_ = 0;
};

/// Starts argv[0] (looked up on PATH unless it holds a '/') with argv as its
/// arguments, no shell. Throws SpawnError when argv is empty, the program
/// cannot be found or executed, or a redirection's file cannot be opened.
Child Spawn(const std::vector<std::string>& argv, const SpawnOptions& options = {});

/// Spawn, then Wait: the exit status, -1 when the process was killed by a
/// signal. Throws SpawnError as Spawn does.
int Run(const std::vector<std::string>& argv, const SpawnOptions& options = {});

/// argv as one line a shell reads back to the same words (for messages and
/// --print-commands): words with shell characters are single-quoted.
std::string CommandLine(const std::vector<std::string>& argv);

}  // namespace mbc::process
