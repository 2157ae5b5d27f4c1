// Spawn and Child: exit codes and signals, redirection, environment, working
// directory, a program that is not there, process groups, and the quoting of
// command lines, each against what the shell or /proc says independently.
#include "mbc/process/spawn.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>

namespace mbc::process {
namespace {

namespace fs = std::filesystem;

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class SpawnTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("mbc_spawn_test_" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  /// Runs `script` in sh with stdout and stderr to one file; returns what it wrote.
  std::string Output(const std::string& script, SpawnOptions opt = {}) {
    const fs::path out = dir_ / "out.txt";
    opt.stdout_to = Redirect::File(out.string());
    opt.stderr_to = Redirect::Stdout();
    EXPECT_EQ(process::Run({"sh", "-c", script}, opt), 0) << script;
    return ReadFile(out);
  }
  fs::path dir_;
};

/// True once pid is gone or a zombie (no longer running).
bool Ended(pid_t pid) {
  for (int i = 0; i < 1000; ++i) {
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    if (!stat) return true;
    std::string line;
    std::getline(stat, line);
    const std::size_t close = line.rfind(')');
    if (close != std::string::npos && close + 2 < line.size() && line[close + 2] == 'Z')
      return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

TEST_F(SpawnTest, ExitCodesComeBack) {
  EXPECT_EQ(process::Run({"true"}), 0);
  EXPECT_EQ(process::Run({"false"}), 1);
  EXPECT_EQ(process::Run({"sh", "-c", "exit 42"}), 42);
  Child c = Spawn({"sh", "-c", "exit 7"});
  EXPECT_EQ(c.Wait(), 7);
  EXPECT_FALSE(c.succeeded());
  EXPECT_EQ(c.term_signal(), 0);
}

TEST_F(SpawnTest, DeathBySignalIsNotAnExitCode) {
  Child c = Spawn({"sh", "-c", "kill -TERM $$"});
  EXPECT_EQ(c.Wait(), -1);
  EXPECT_EQ(c.term_signal(), SIGTERM);
}

TEST_F(SpawnTest, OutputGoesToAFileTruncatedOrAppended) {
  const fs::path f = dir_ / "log.txt";
  SpawnOptions opt;
  opt.stdout_to = Redirect::File(f.string());
  opt.stderr_to = Redirect::Stdout();
  ASSERT_EQ(process::Run({"sh", "-c", "echo out; echo err >&2"}, opt), 0);
  EXPECT_EQ(ReadFile(f), "out\nerr\n");
  ASSERT_EQ(process::Run({"sh", "-c", "echo again"}, opt), 0);
  EXPECT_EQ(ReadFile(f), "again\n");
  opt.stdout_to = Redirect::Append(f.string());
  ASSERT_EQ(process::Run({"sh", "-c", "echo more"}, opt), 0);
  EXPECT_EQ(ReadFile(f), "again\nmore\n");
}

TEST_F(SpawnTest, StreamsGoToDevNullOrAPipe) {
  // Where the child's descriptors point, as /proc says.
  const fs::path f = dir_ / "fds.txt";
  SpawnOptions opt;
  opt.stdin_from = Redirect::Null();
  opt.stdout_to = Redirect::Null();
  opt.stderr_to = Redirect::File(f.string());
  // Read in subshells, so that no redirection of the shell's own is in the way.
  ASSERT_EQ(process::Run({"sh", "-c",
                          "a=$(readlink /proc/$$/fd/0); b=$(readlink /proc/$$/fd/1); "
                          "printf '%s\\n%s\\n' \"$a\" \"$b\" >&2"},
                         opt),
            0);
  EXPECT_EQ(ReadFile(f), "/dev/null\n/dev/null\n");

  int fds[2];
  ASSERT_EQ(pipe2(fds, O_CLOEXEC), 0);
  opt = {};
  opt.stdout_to = Redirect::Fd(fds[1]);
  Child c = Spawn({"sh", "-c", "printf through"}, opt);
  close(fds[1]);
  std::string got;
  char buf[64];
  ssize_t n;
  while ((n = read(fds[0], buf, sizeof(buf))) > 0) got.append(buf, static_cast<std::size_t>(n));
  close(fds[0]);
  EXPECT_EQ(c.Wait(), 0);
  EXPECT_EQ(got, "through");
}

TEST_F(SpawnTest, EnvironmentIsAddedToAndReplaced) {
  ASSERT_EQ(setenv("MBC_SPAWN_TEST_OLD", "old", 1), 0);
  SpawnOptions opt;
  opt.env = {"MBC_SPAWN_TEST_NEW=a b=c", "MBC_SPAWN_TEST_OLD=new"};
  EXPECT_EQ(Output("printf '%s|%s|' \"$MBC_SPAWN_TEST_NEW\" \"$MBC_SPAWN_TEST_OLD\"; "
                   "env | grep -c '^MBC_SPAWN_TEST_OLD='",
                   opt),
            "a b=c|new|1\n");
  // The parent's own environment is unchanged and still handed on.
  EXPECT_STREQ(std::getenv("MBC_SPAWN_TEST_OLD"), "old");
  EXPECT_EQ(Output("printf %s \"$MBC_SPAWN_TEST_OLD\""), "old");
  unsetenv("MBC_SPAWN_TEST_OLD");
}

TEST_F(SpawnTest, WorkingDirectoryIsSetAfterTheRedirections) {
  const fs::path sub = dir_ / "sub";
  fs::create_directories(sub);
  SpawnOptions opt;
  opt.cwd = sub.string();
  EXPECT_EQ(Output("pwd -P", opt), fs::canonical(sub).string() + "\n");
}

TEST_F(SpawnTest, AMissingProgramIsAClearError) {
  try {
    Spawn({"mbc-no-such-program-here", "x"});
    FAIL() << "no exception";
  } catch (const SpawnError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot start mbc-no-such-program-here"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file"), std::string::npos) << e.what();
  }
  EXPECT_THROW(process::Run({"/nonexistent/mbc"}), SpawnError);
  EXPECT_THROW(Spawn({}), SpawnError);
  SpawnOptions opt;
  opt.stdout_to = Redirect::File((dir_ / "no" / "such" / "dir" / "log").string());
  try {
    Spawn({"true"}, opt);
    FAIL() << "no exception";
  } catch (const SpawnError& e) {
    EXPECT_NE(std::string(e.what()).find("no/such/dir/log"), std::string::npos) << e.what();
  }
}

TEST_F(SpawnTest, SignalReachesTheWholeGroup) {
  const fs::path pid_file = dir_ / "pid";
  SpawnOptions opt;
  opt.new_process_group = true;
  Child c = Spawn({"sh", "-c", "sleep 60 & echo $! > " + pid_file.string() + "; wait"}, opt);
  EXPECT_EQ(getpgid(c.pid()), c.pid());
  EXPECT_NE(getpgid(c.pid()), getpgrp());
  pid_t grandchild = 0;
  for (int i = 0; i < 500 && grandchild == 0; ++i) {
    std::ifstream(pid_file) >> grandchild;
    if (grandchild == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GT(grandchild, 0);
  EXPECT_EQ(getpgid(grandchild), c.pid());
  c.Signal(SIGTERM);
  c.Wait();
  EXPECT_EQ(c.term_signal(), SIGTERM);
  EXPECT_TRUE(Ended(grandchild));
}

TEST_F(SpawnTest, WithoutAGroupTheChildSharesTheParents) {
  Child c = Spawn({"sleep", "60"});
  EXPECT_EQ(getpgid(c.pid()), getpgrp());
  c.Signal(SIGTERM);
  EXPECT_EQ(c.Wait(), -1);
  EXPECT_EQ(c.term_signal(), SIGTERM);
}

TEST_F(SpawnTest, StopEscalatesToSigkill) {
  const fs::path ready = dir_ / "ready";
  Child c = Spawn({"sh", "-c", "trap '' TERM; : > " + ready.string() + "; exec sleep 60"});
  // Stop's first signal must meet the trap.
  for (int i = 0; i < 500 && !fs::exists(ready); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(fs::exists(ready));
  c.Stop(SIGTERM, 0.3);
  EXPECT_TRUE(c.Poll());
  EXPECT_EQ(c.term_signal(), SIGKILL);
}

TEST_F(SpawnTest, IgnoredSignalsOfTheParentAreNotHandedOn) {
  struct sigaction ignore {
  }, old{};
  ignore.sa_handler = SIG_IGN;
  ASSERT_EQ(sigaction(SIGINT, &ignore, &old), 0);
  Child c = Spawn({"sh", "-c", "kill -INT $$; exit 0"});
  c.Wait();
  sigaction(SIGINT, &old, nullptr);
  EXPECT_EQ(c.term_signal(), SIGINT);
}

TEST_F(SpawnTest, ADestroyedChildTakesItsProcessWithIt) {
  pid_t pid = 0;
  {
    Child c = Spawn({"sleep", "60"});
    pid = c.pid();
    ASSERT_FALSE(c.Poll());
  }
  EXPECT_FALSE(fs::exists("/proc/" + std::to_string(pid)));
  Child a = Spawn({"sleep", "60"});
  const pid_t moved = a.pid();
  Child b = std::move(a);
  EXPECT_EQ(b.pid(), moved);
  EXPECT_FALSE(a.started());
  b = Spawn({"true"});
  EXPECT_FALSE(fs::exists("/proc/" + std::to_string(moved)));
  EXPECT_EQ(b.Wait(), 0);
}

TEST_F(SpawnTest, CommandLineReadsBackToTheSameWords) {
  const std::vector<std::string> words = {"plain", "two words", "it's", "$HOME", "", "a\"b", "*"};
  EXPECT_EQ(CommandLine({"mbc", "run", "x.yaml"}), "mbc run x.yaml");
  EXPECT_EQ(CommandLine({"a b", "it's"}), "'a b' 'it'\\''s'");
  std::string expected;
  for (const std::string& w : words) expected += "[" + w + "]";
  EXPECT_EQ(Output("printf '[%s]' " + CommandLine(words)), expected);
}

}  // namespace
}  // namespace mbc::process
