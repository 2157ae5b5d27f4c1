// mbc run --snapshots: frames through Simbody's visualizer under Xvfb.
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mbc/run/snapshots.h"
#include "run_command.h"

namespace {

namespace fs = std::filesystem;

TEST(SnapshotTimesTest, AroundTheFirstPushOrOverTheRun) {
  const std::vector<double> t = mbc::run::SnapshotTimes(6.0, {1.0, 3.0}, 5);
  ASSERT_EQ(t.size(), 5u);
  EXPECT_DOUBLE_EQ(t.front(), 0.8);
  EXPECT_DOUBLE_EQ(t.back(), 2.4);
  EXPECT_DOUBLE_EQ(t[2], 1.6);
  const std::vector<double> u = mbc::run::SnapshotTimes(4.0, {}, 3);
  EXPECT_EQ(u, (std::vector<double>{0.0, 2.0, 4.0}));
  EXPECT_TRUE(mbc::run::SnapshotTimes(4.0, {}, 0).empty());
}

TEST(SnapshotsTest, RunWritesAStripOfFrames) {
  const std::string scenario = ::testing::TempDir() + "snap_scenario.yaml";
  {
    std::ifstream in(std::string(MBC_CONFIG_DIR) + "/scenarios/forward-push.yaml");
    std::string text((std::istreambuf_iterator<char>(in)), {});
    text = std::regex_replace(text, std::regex("duration_s: 6.0"), "duration_s: 3.0");
    std::ofstream(scenario) << text;
  }
  const std::string out = ::testing::TempDir() + "snap_run";
  fs::remove_all(out);
  const mbc::testing::CommandResult r =
      mbc::testing::RunMbc("run " + scenario + " --out " + out + " --quiet --snapshots 4");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("snapshots: " + out + "/snapshots.png"), std::string::npos) << r.output;
  ASSERT_TRUE(fs::exists(out + "/snapshots.png"));
  // Four frames of a 3-D scene: each PNG carries real image content.
  for (int k = 0; k < 4; ++k) {
    const std::string frame = out + "/snapshot_" + std::to_string(k) + ".png";
    ASSERT_TRUE(fs::exists(frame)) << frame;
    EXPECT_GT(fs::file_size(frame), 20000u) << frame;
  }
  EXPECT_GT(fs::file_size(out + "/snapshots.png"), fs::file_size(out + "/snapshot_0.png"));
  const nlohmann::json times = nlohmann::json::parse(std::ifstream(out + "/snapshots.json"));
  ASSERT_EQ(times["times_s"].size(), 4u);
  for (int k = 1; k < 4; ++k)
    EXPECT_GT(times["times_s"][k].get<double>(), times["times_s"][k - 1].get<double>());
}

}  // namespace
