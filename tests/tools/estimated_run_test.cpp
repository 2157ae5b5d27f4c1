// `mbc run --in-process --state estimated` of forward-push with the ideal
// sensors: the controller balances on the estimator's base state and
// contacts (MBC_SENSORS only), the robot survives, every command answers its
// sample's seq, and summary.json grades the published estimate against the
// simulator's state. The bounds are the measured numbers (docs/estimation.md,
// "On the controller") with a margin; the largest errors are those of the
// landing at the start.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_command.h"

namespace {

namespace fs = std::filesystem;

TEST(EstimatedRun, ForwardPushWithIdealSensorsSurvivesOnTheEstimate) {
  const std::string out = (fs::temp_directory_path() / "mbc_estimated_run").string();
  fs::remove_all(out);
  const mbc::testing::CommandResult r = mbc::testing::RunCommand(
      std::string(MBC_CLI) + " run " + MBC_SOURCE_DIR +
      "/config/scenarios/forward-push.yaml --in-process --quiet --state estimated "
      "--sim-arg=--sensor-preset=ideal --out " +
      out);
  EXPECT_EQ(r.status, 0) << r.output;
  std::ifstream in(out + "/summary.json");
  ASSERT_TRUE(in.good());
  const nlohmann::json s = nlohmann::json::parse(in);
  EXPECT_TRUE(s["survived"].get<bool>()) << s.dump(2);
  // One command per state, none rejected by the simulator (seq and run id
  // are the sample's, the same as its state's).
  EXPECT_EQ(s["commands_rejected"].get<int>(), 0);
  EXPECT_EQ(s["log"]["commands"].get<int>(), s["log"]["states"].get<int>());
  ASSERT_TRUE(s.contains("estimation")) << s.dump(2);
  const nlohmann::json& e = s["estimation"];
  EXPECT_EQ(s["log"]["messages"]["MBC_ESTIMATE"].get<int>(), s["log"]["states"].get<int>());
  // Not usable only before the standing start (measured: 7 samples).
  EXPECT_LE(e["estimate_unusable"].get<int>(), 20);
  EXPECT_GE(e["samples"].get<int>(), 5900);
  // Measured 0.019 m/s RMS, 0.165 m/s at most (the landing).
  EXPECT_LT(e["base_velocity_rmse_m_s"].get<double>(), 0.04);
  EXPECT_LT(e["base_velocity_max_error_m_s"].get<double>(), 0.3);
  // Measured 2.2 deg RMS, 19.2 deg at most (the landing), yaw 0.004 deg.
  EXPECT_LT(e["roll_pitch_error_rms_deg"].get<double>(), 4.0);
  EXPECT_LT(e["roll_pitch_error_max_deg"].get<double>(), 30.0);
  EXPECT_LT(e["yaw_error_max_deg"].get<double>(), 0.1);
  // Both feet land once: found 6 ms after the truth, no false contact.
  EXPECT_EQ(e["contact_onsets_detected"].get<int>(), e["contact_onsets"].get<int>());
  EXPECT_LE(e["contact_delay_max_ms"].get<double>(), 10.0);
  EXPECT_EQ(e["false_contacts"].get<int>(), 0);
  fs::remove_all(out);
}

}  // namespace
