// mbc envelope: the capture bound by hand, scenario generation checked by
// parsing it back, and a coarse envelope that is reproducible and beats the
// paper's forward push (and the uncontrolled robot).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mbc/envelope/envelope.h"
#include "run_command.h"

namespace {

namespace fs = std::filesystem;

TEST(EnvelopeTest, CaptureBoundByHand) {
  // dv = d sqrt(g / z): 0.11 m to the front edge, z = 0.9 m, 52 kg.
  EXPECT_NEAR(mbc::envelope::CaptureBoundNs(52, 0.9, 0.0, 0.11, 0.15), 52 * 0.11 * std::sqrt(9.81 / 0.9), 1e-9);
  EXPECT_NEAR(mbc::envelope::CaptureBoundNs(52, 0.9, M_PI / 2, 0.11, 0.15), 52 * 0.15 * std::sqrt(9.81 / 0.9), 1e-9);
  // Diagonally the nearer edge limits: min(0.11 / cos, 0.15 / sin) at 45 degrees.
  EXPECT_NEAR(mbc::envelope::CaptureBoundNs(52, 0.9, M_PI / 4, 0.11, 0.15),
              52 * (0.11 / std::cos(M_PI / 4)) * std::sqrt(9.81 / 0.9), 1e-9);
}

TEST(EnvelopeTest, GeneratedScenarioParsesBack) {
  const mbc::Scenario base = mbc::LoadScenario(std::string(MBC_CONFIG_DIR) + "/scenarios/moving-plates.yaml");
  const std::string text = mbc::envelope::ScenarioWithPush(base, {30, -40, 0}, "torso", 1.5, 0.2);
  const mbc::Scenario s = mbc::ParseScenario(text, "generated");
  EXPECT_EQ(s.stance, base.stance);
  EXPECT_EQ(s.plates[0].pitch_deg, base.plates[0].pitch_deg);
  EXPECT_EQ(s.plates[1].friction, base.plates[1].friction);
  EXPECT_TRUE(s.plates[0].moving);
  EXPECT_EQ(s.plates[0].motion.amplitude_m, base.plates[0].motion.amplitude_m);
  ASSERT_EQ(s.pushes.size(), 1u);
  EXPECT_EQ(s.pushes[0].force_n[0], 30);
  EXPECT_EQ(s.pushes[0].force_n[1], -40);
  EXPECT_EQ(s.pushes[0].start_s, 1.5);
  EXPECT_EQ(s.pushes[0].duration_s, 0.2);
  EXPECT_EQ(s.duration_s, 4.5) << "the push start plus 3 s";
  EXPECT_EQ(s.controller.params, base.controller.params);
}

nlohmann::json Envelope(const std::string& scenario, const std::string& out, int directions) {
  fs::remove_all(out);
  const mbc::testing::CommandResult r = mbc::testing::RunMbc(
      "envelope " + scenario + " --directions " + std::to_string(directions) +
      " --tolerance 4 --max-impulse 40 --quiet --out " + out);
  EXPECT_EQ(r.status, 0) << r.output;
  return nlohmann::json::parse(std::ifstream(out + "/envelope.json"), nullptr, false);
}

TEST(EnvelopeTest, CoarseEnvelopeIsReproducibleAndBeatsThePaperForward) {
  const std::string forward = std::string(MBC_CONFIG_DIR) + "/scenarios/forward-push.yaml";
  const nlohmann::json a = Envelope(forward, ::testing::TempDir() + "envelope_a", 4);
  const nlohmann::json b = Envelope(forward, ::testing::TempDir() + "envelope_b", 4);
  ASSERT_EQ(a["directions"].size(), 4u);
  // The paper's forward push, 120 N for 100 ms = 12 N s, survives with room.
  EXPECT_GT(a["directions"][0]["impulse_ns"].get<double>(), 12.0);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(a["directions"][k]["impulse_ns"], b["directions"][k]["impulse_ns"]) << k;
    EXPECT_LT(a["directions"][k]["impulse_ns"].get<double>(), a["directions"][k]["falls_at_ns"].get<double>());
  }
  // The polar plot is drawn next to the table.
  {
    std::ifstream png(::testing::TempDir() + "envelope_a/envelope.png", std::ios::binary);
    char magic[8] = {};
    png.read(magic, 8);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  }
  // Without control there is no envelope at all.
  const nlohmann::json none =
      Envelope(std::string(MBC_CONFIG_DIR) + "/scenarios/no-control-falls.yaml", ::testing::TempDir() + "envelope_none", 1);
  EXPECT_LT(none["directions"][0]["impulse_ns"].get<double>(), a["directions"][0]["impulse_ns"].get<double>());
}

}  // namespace
