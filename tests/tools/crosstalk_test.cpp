// Two runs on one bus (both `--bus host` inside this test's own private
// network namespace, so they share its multicast): each acts only on its own
// run id's messages, so both give the command stream a run alone gives.
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_command.h"

namespace {

namespace fs = std::filesystem;

nlohmann::json Summary(const std::string& out) {
  return nlohmann::json::parse(std::ifstream(out + "/summary.json"), nullptr, false);
}

std::string Out(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "crosstalk_" + name;
  fs::remove_all(dir);
  return dir;
}

TEST(CrossTalkTest, TwoRunsOnOneBusDoNotActOnEachOther) {
  const std::string scenario = std::string(MBC_CONFIG_DIR) + "/scenarios/forward-push.yaml";
  const std::string solo = Out("solo");
  const mbc::testing::CommandResult r =
      mbc::testing::RunMbc("run " + scenario + " --bus host --quiet --out " + solo);
  ASSERT_EQ(r.status, 0) << r.output;

  const std::string a = Out("a"), b = Out("b");
  mbc::process::Child pa =
      mbc::process::Spawn({MBC_CLI, "run", scenario, "--bus", "host", "--quiet", "--out", a});
  const mbc::testing::CommandResult rb =
      mbc::testing::RunMbc("run " + scenario + " --bus host --quiet --out " + b);
  EXPECT_EQ(pa.Wait(), 0);
  EXPECT_EQ(rb.status, 0) << rb.output;

  const nlohmann::json s0 = Summary(solo), sa = Summary(a), sb = Summary(b);
  // They did share the bus: each log holds the other run's messages too.
  EXPECT_GT(sa["log"]["other_runs"].get<int>(), 0);
  EXPECT_GT(sb["log"]["other_runs"].get<int>(), 0);
  EXPECT_EQ(s0["log"]["other_runs"].get<int>(), 0);
  // And neither acted on them.
  EXPECT_EQ(sa["command_stream_hash"], s0["command_stream_hash"]);
  EXPECT_EQ(sb["command_stream_hash"], s0["command_stream_hash"]);
  for (const char* key : {"max_com_error_m", "final_com_error_m", "ticks"}) {
    EXPECT_EQ(sa[key], s0[key]) << key;
    EXPECT_EQ(sb[key], s0[key]) << key;
  }
  EXPECT_EQ(sa["commands_rejected"].get<int>() + sb["commands_rejected"].get<int>(), 0);
}

}  // namespace
