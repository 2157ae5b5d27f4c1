#include "mbc/process/spawn.h"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

extern char** environ;

namespace mbc::process {
namespace {

/// The parent's environment with `extra` added (an entry replaces one of the same name).
std::vector<std::string> MergedEnvironment(const std::vector<std::string>& extra) {
  std::vector<std::string> out;
  auto name_of = [](const std::string& kv) { return kv.substr(0, kv.find('=')); };
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
    const std::string kv(*e);
    bool replaced = false;
    for (const std::string& x : extra) replaced = replaced || name_of(x) == name_of(kv);
    if (!replaced) out.push_back(kv);
  }
  out.insert(out.end(), extra.begin(), extra.end());
  return out;
}

/// posix_spawn's file actions and attributes, released on every path.
struct SpawnSetup {
  posix_spawn_file_actions_t actions;
  posix_spawnattr_t attr;
  SpawnSetup() {
    posix_spawn_file_actions_init(&actions);
    posix_spawnattr_init(&attr);
  }
  ~SpawnSetup() {
    posix_spawn_file_actions_destroy(&actions);
    posix_spawnattr_destroy(&attr);
  }
  SpawnSetup(const SpawnSetup&) = delete;
  SpawnSetup& operator=(const SpawnSetup&) = delete;
};

/// Adds the file action that points descriptor `target` where `r` says.
int AddRedirect(posix_spawn_file_actions_t* fa, int target, const Redirect& r) {
  switch (r.kind) {
    case Redirect::Kind::kInherit:
      return 0;
    case Redirect::Kind::kNull:
      return posix_spawn_file_actions_addopen(fa, target, "/dev/null",
                                              target == STDIN_FILENO ? O_RDONLY : O_WRONLY, 0);
    case Redirect::Kind::kFile:
      if (target == STDIN_FILENO)
        return posix_spawn_file_actions_addopen(fa, target, r.path.c_str(), O_RDONLY, 0);
      return posix_spawn_file_actions_addopen(fa, target, r.path.c_str(),
                                              O_WRONLY | O_CREAT | O_TRUNC, 0644);
    case Redirect::Kind::kAppend:
      return posix_spawn_file_actions_addopen(fa, target, r.path.c_str(),
                                              O_WRONLY | O_CREAT | O_APPEND, 0644);
    case Redirect::Kind::kFd:
      return posix_spawn_file_actions_adddup2(fa, r.fd, target);
    case Redirect::Kind::kStdout:
      return posix_spawn_file_actions_adddup2(fa, STDOUT_FILENO, target);
  }
  return EINVAL;
}

/// The files a failed spawn may also have failed on, for its message.
std::string Where(const Redirect& r) {
  return r.path.empty() ? std::string() : ", or cannot open " + r.path;
}

}  // namespace

Child::~Child() {
  if (pid_ > 0 && !Poll()) {
    kill(group_ ? -pid_ : pid_, SIGKILL);
    while (waitpid(pid_, &status_, 0) < 0 && errno == EINTR) {
    }
  }
}

Child::Child(Child&& other) noexcept
    : pid_(other.pid_), group_(other.group_), exited_(other.exited_), status_(other.status_) {
  other.pid_ = -1;
}

Child& Child::operator=(Child&& other) noexcept {
  if (this != &other) {
    Child old(std::move(*this));  // ends the process this one owned
    pid_ = other.pid_;
    group_ = other.group_;
    exited_ = other.exited_;
    status_ = other.status_;
    other.pid_ = -1;
  }
  return *this;
}

bool Child::Poll() {
  if (pid_ <= 0 || exited_) return exited_;
  int st = 0;
  pid_t r;
  while ((r = waitpid(pid_, &st, WNOHANG)) < 0 && errno == EINTR) {
  }
  if (r == pid_) {
    status_ = st;
    exited_ = true;
  } else if (r < 0) {
    exited_ = true;  // not our child any more (reaped elsewhere): nothing left to wait for
  }
  return exited_;
}

int Child::Wait() {
  if (pid_ > 0 && !exited_) {
    int st = 0;
    pid_t r;
    while ((r = waitpid(pid_, &st, 0)) < 0 && errno == EINTR) {
    }
    if (r == pid_) status_ = st;
    exited_ = true;
  }
  return exit_code();
}

bool Child::WaitFor(double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!Poll()) {
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

void Child::Signal(int sig) {
  if (pid_ > 0 && !Poll()) kill(group_ ? -pid_ : pid_, sig);
}

void Child::Stop(int sig, double timeout_s) {
  if (pid_ <= 0 || Poll()) return;
  Signal(sig);
  if (WaitFor(timeout_s)) return;
  Signal(SIGKILL);
  Wait();
}

int Child::exit_code() const {
  return pid_ > 0 && exited_ && WIFEXITED(status_) ? WEXITSTATUS(status_) : -1;
}

int Child::term_signal() const {
  return pid_ > 0 && exited_ && WIFSIGNALED(status_) ? WTERMSIG(status_) : 0;
}

Child Spawn(const std::vector<std::string>& argv, const SpawnOptions& options) {
  if (argv.empty() || argv[0].empty()) throw SpawnError("cannot start a process: no program given");
  if (options.stdout_to.kind == Redirect::Kind::kStdout) {
    throw SpawnError("cannot start " + argv[0] + ": stdout cannot be redirected to itself");
  }
  // Everything the child needs is built here, in the parent.
  std::vector<char*> args;
  args.reserve(argv.size() + 1);
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const std::vector<std::string> env_strings = MergedEnvironment(options.env);
  std::vector<char*> envp;
  envp.reserve(env_strings.size() + 1);
  for (const std::string& kv : env_strings) envp.push_back(const_cast<char*>(kv.c_str()));
  envp.push_back(nullptr);

  SpawnSetup s;
  int rc = AddRedirect(&s.actions, STDIN_FILENO, options.stdin_from);
  if (rc == 0) rc = AddRedirect(&s.actions, STDOUT_FILENO, options.stdout_to);
  if (rc == 0) rc = AddRedirect(&s.actions, STDERR_FILENO, options.stderr_to);
  // After the opens, so that relative paths of redirections are the parent's.
  if (rc == 0 && !options.cwd.empty()) {
    rc = posix_spawn_file_actions_addchdir_np(&s.actions, options.cwd.c_str());
  }
  short flags = POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF;
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  // A parent that ignores these (or blocks them) must not hand that on.
  for (int sig : {SIGINT, SIGTERM, SIGPIPE, SIGHUP, SIGQUIT, SIGCHLD}) sigaddset(&defaults, sig);
  if (rc == 0) rc = posix_spawnattr_setsigmask(&s.attr, &none);
  if (rc == 0) rc = posix_spawnattr_setsigdefault(&s.attr, &defaults);
  if (options.new_process_group) {
    flags |= POSIX_SPAWN_SETPGROUP;
    if (rc == 0) rc = posix_spawnattr_setpgroup(&s.attr, 0);
  }
  if (options.rt_priority > 0) {
    flags |= POSIX_SPAWN_SETSCHEDULER;
    sched_param sp{};
    sp.sched_priority = options.rt_priority;
    if (rc == 0) rc = posix_spawnattr_setschedpolicy(&s.attr, SCHED_FIFO);
    if (rc == 0) rc = posix_spawnattr_setschedparam(&s.attr, &sp);
  }
  if (rc == 0) rc = posix_spawnattr_setflags(&s.attr, flags);
  if (rc != 0) throw SpawnError("cannot start " + argv[0] + ": " + std::strerror(rc));

  pid_t pid = -1;
  rc = posix_spawnp(&pid, args[0], &s.actions, &s.attr, args.data(), envp.data());
  if (rc != 0) {
    std::string where;
    for (const Redirect* r : {&options.stdin_from, &options.stdout_to, &options.stderr_to}) {
      where += Where(*r);
    }
    if (!options.cwd.empty()) where += ", or cannot enter " + options.cwd;
    throw SpawnError("cannot start " + argv[0] + ": " + std::strerror(rc) + where);
  }
  Child child;
  child.pid_ = pid;
  child.group_ = options.new_process_group;
  return child;
}

int Run(const std::vector<std::string>& argv, const SpawnOptions& options) {
  Child child = Spawn(argv, options);
  return child.Wait();
}

std::string CommandLine(const std::vector<std::string>& argv) {
  std::string out;
  for (const std::string& a : argv) {
    if (!out.empty()) out += ' ';
    if (!a.empty() && a.find_first_of(" \t\n'\"\\$&;|<>*?()[]{}~`#!") == std::string::npos) {
      out += a;
      continue;
    }
    out += '\'';
    for (char c : a) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    out += '\'';
  }
  return out;
}

}  // namespace mbc::process
