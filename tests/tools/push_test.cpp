// mbc push against a live `mbc run` (joined through the bus name it prints),
// and push scripts with errors that name the line.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "run_command.h"

#include "mbc/push/push_script.h"

namespace {

std::string RunCli(const std::string& args, int* status) {
  const mbc::testing::CommandResult r = mbc::testing::RunMbc(args);
  *status = r.status;
  return r.output;
}

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(PushScriptTest, ParsesScenarioStyleEntries) {
  const std::string path =
      Write("pushes.yaml",
            "pushes:\n"
            "  - {start_s: 2.0, duration_s: 0.1, force_n: [100, 0, 0], body: torso}\n"
            "  - {force_n: [0, -50, 0], point_m: [0, 0, 0.3]}\n");
  const auto pushes = mbc::push::LoadPushScript(path);
  ASSERT_EQ(pushes.size(), 2u);
  EXPECT_EQ(pushes[0].start_s, 2.0);
  EXPECT_EQ(pushes[0].force_n[0], 100.0);
  EXPECT_EQ(pushes[1].start_s, -1.0) << "no start: on receipt";
  EXPECT_EQ(pushes[1].point_m[2], 0.3);
  EXPECT_EQ(pushes[1].body, "") << "no body: the robot file's push_body";
}

TEST(PushScriptTest, ErrorsNameLineKeyAndValue) {
  const std::string bad_key = Write("bad_key.yaml",
                                    "pushes:\n"
                                    "  - {start_s: 1.0, force_n: [1, 0, 0]}\n"
                                    "  - {forse_n: [1, 0, 0]}\n");
  int status = -1;
  std::string out = RunCli("push --bus host --script " + bad_key, &status);
  EXPECT_EQ(status, 2);
  EXPECT_NE(out.find(bad_key + ":3: pushes[1].forse_n: [1, 0, 0]: unknown key (expected one of: "),
            std::string::npos)
      << out;

  const std::string bad_value =
      Write("bad_value.yaml", "pushes:\n  - {force_n: [1, 0, 0], duration_s: -0.1}\n");
  out = RunCli("push --bus host --script " + bad_value, &status);
  EXPECT_EQ(status, 2);
  EXPECT_NE(out.find(bad_value + ":2: pushes[0].duration_s: -0.1: must be > 0"), std::string::npos)
      << out;

  const std::string not_number = Write("not_number.yaml", "pushes:\n  - {force_n: [1, x, 0]}\n");
  out = RunCli("push --bus host --script " + not_number, &status);
  EXPECT_EQ(status, 2);
  EXPECT_NE(out.find(not_number + ":2: pushes[0].force_n[1]: x: must be a number"),
            std::string::npos)
      << out;
}

TEST(PushLiveTest, SimulatorAcceptsKnownBodyAndRejectsUnknown) {
  // A long lockstep forward push, run in the background.
  const std::string scenario = ::testing::TempDir() + "push_live.yaml";
  {
    std::ifstream in(std::string(MBC_CONFIG_DIR) + "/scenarios/forward-push.yaml");
    std::string text((std::istreambuf_iterator<char>(in)), {});
    text = std::regex_replace(text, std::regex("duration_s: 6.0"), "duration_s: 300.0");
    std::ofstream(scenario) << text;
  }
  const std::string out_dir = ::testing::TempDir() + "push_live_run";
  const std::string log = out_dir + ".out";
  std::filesystem::remove_all(out_dir);
  mbc::process::SpawnOptions o;
  o.stdout_to = mbc::process::Redirect::File(log);
  o.stderr_to = mbc::process::Redirect::Stdout();
  mbc::process::Child run =
      mbc::process::Spawn({MBC_CLI, "run", scenario, "--out", out_dir, "--quiet"}, o);
  // The launcher prints the bus to join.
  std::string bus;
  for (int i = 0; i < 200 && bus.empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::ifstream in(log);
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    std::smatch m;
    if (std::regex_search(text, m, std::regex("private bus (\\S+);"))) bus = m[1];
  }
  ASSERT_FALSE(bus.empty());
  // The simulator is stepping once the run's log holds its states and the
  // answers (64 kB: a hundred or so steps), however long the start took.
  const std::string run_log = out_dir + "/log.lcm";
  std::error_code ec;
  for (int i = 0; i < 1200 && !(std::filesystem::file_size(run_log, ec) > 65536 && !ec); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_GT(std::filesystem::file_size(run_log, ec), 65536u) << "the run did not start stepping";
  int status = -1;
  std::string out = RunCli("push --bus " + bus + " --force 30,0,0 --duration 0.05", &status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_NE(out.find("accepted"), std::string::npos) << out;
  out = RunCli("push --bus " + bus + " --body no_such_link --force 30,0,0", &status);
  EXPECT_EQ(status, 1) << out;
  EXPECT_NE(out.find("rejected"), std::string::npos) << out;
  run.Signal(SIGINT);
  EXPECT_GE(run.Wait(), 0) << "the launcher stops on Ctrl-C";
}

}  // namespace
