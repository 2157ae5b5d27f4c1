// RemoveStaleBuses: a named bus that no process is in is removed; one that a
// process is in stays. Root only (named network namespaces); each test uses
// its own name prefix, so the buses of runs beside it are never candidates.
#include "mbc/run/private_bus.h"

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mbc/process/spawn.h"

namespace mbc::run {
namespace {

bool Exists(const std::string& name) {
  struct stat st {};
  return stat(("/run/netns/" + name).c_str(), &st) == 0;
}

bool SameNamespace(pid_t pid, const std::string& name) {
  struct stat a {
  }, b{};
  return stat(("/proc/" + std::to_string(pid) + "/ns/net").c_str(), &a) == 0 &&
         stat(("/run/netns/" + name).c_str(), &b) == 0 && a.st_dev == b.st_dev &&
         a.st_ino == b.st_ino;
}

class StaleBusTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (geteuid() != 0) GTEST_SKIP() << "named network namespaces need root";
    prefix_ = "mbc-staletest-" + std::to_string(getpid()) + "-";
  }
  void TearDown() override {
    for (const std::string& n : made_) {
      if (Exists(n)) process::Run({"ip", "netns", "delete", n});
    }
  }
  std::string Make(const std::string& suffix) {
    const std::string name = prefix_ + suffix;
    EXPECT_EQ(process::Run({"ip", "netns", "add", name}), 0);
    made_.push_back(name);
    return name;
  }
  std::string prefix_;
  std::vector<std::string> made_;
};

TEST_F(StaleBusTest, ABusNoProcessIsInIsRemoved) {
  const std::string stale = Make("a");
  ASSERT_TRUE(Exists(stale));
  EXPECT_THAT(RemoveStaleBuses(prefix_), ::testing::ElementsAre(stale));
  EXPECT_FALSE(Exists(stale));
  EXPECT_TRUE(RemoveStaleBuses(prefix_).empty());
}

TEST_F(StaleBusTest, ABusAProcessIsInStays) {
  const std::string live = Make("b");
  process::Child sleeper = process::Spawn({"ip", "netns", "exec", live, "sleep", "30"});
  const pid_t pid = sleeper.pid();
  // `ip netns exec` enters the namespace, then execs sleep in the same process.
  for (int i = 0; i < 500 && !SameNamespace(pid, live); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(SameNamespace(pid, live));
  const std::string stale = Make("c");
  EXPECT_THAT(RemoveStaleBuses(prefix_), ::testing::ElementsAre(stale));
  EXPECT_TRUE(Exists(live));
  sleeper.Signal(SIGTERM);
  sleeper.Wait();
  EXPECT_THAT(RemoveStaleBuses(prefix_), ::testing::ElementsAre(live));
  EXPECT_FALSE(Exists(live));
}

}  // namespace
}  // namespace mbc::run
