// mbc envelope: the capture bound by hand, scenario generation checked by
// parsing it back, a coarse envelope that is reproducible and beats the
// paper's forward push (and the uncontrolled robot), and shards that merge
// into the single run's result.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mbc/envelope/envelope.h"
#include "run_command.h"

namespace {

namespace fs = std::filesystem;

TEST(EnvelopeTest, CaptureBoundByHand) {
  // dv = d sqrt(g / z): 0.11 m to the front edge, z = 0.9 m, 52 kg.
  EXPECT_NEAR(mbc::envelope::CaptureBoundNs(52, 0.9, 0.0, 0.11, 0.15),
              52 * 0.11 * std::sqrt(9.81 / 0.9), 1e-9);
  EXPECT_NEAR(mbc::envelope::CaptureBoundNs(52, 0.9, M_PI / 2, 0.11, 0.15),
              52 * 0.15 * std::sqrt(9.81 / 0.9), 1e-9);
  // Diagonally the nearer edge limits: min(0.11 / cos, 0.15 / sin) at 45 degrees.
  EXPECT_NEAR(mbc::envelope::CaptureBoundNs(52, 0.9, M_PI / 4, 0.11, 0.15),
              52 * (0.11 / std::cos(M_PI / 4)) * std::sqrt(9.81 / 0.9), 1e-9);
}

TEST(EnvelopeTest, GeneratedScenarioParsesBack) {
  const mbc::Scenario base =
      mbc::LoadScenario(std::string(MBC_CONFIG_DIR) + "/scenarios/moving-plates.yaml");
  const std::string text = mbc::envelope::ScenarioWithPush(base, {30, -40, 0}, "torso", 1.5, 0.2);
  const mbc::Scenario s = mbc::ParseScenario(text, "generated");
  EXPECT_EQ(s.stance, base.stance);
  EXPECT_EQ(s.plates[0].pitch_deg, base.plates[0].pitch_deg);
  EXPECT_EQ(s.plates[1].friction, base.plates[1].friction);
  ASSERT_TRUE(s.plates[0].moving());
  EXPECT_EQ(s.plates[0].motion[0].amplitude_m, base.plates[0].motion[0].amplitude_m);
  ASSERT_EQ(s.pushes.size(), 1u);
  EXPECT_EQ(s.pushes[0].force_n[0], 30);
  EXPECT_EQ(s.pushes[0].force_n[1], -40);
  EXPECT_EQ(s.pushes[0].start_s, 1.5);
  EXPECT_EQ(s.pushes[0].duration_s, 0.2);
  EXPECT_EQ(s.duration_s, 4.5) << "the push start plus 3 s";
  EXPECT_EQ(s.controller.params, base.controller.params);
}

nlohmann::json Envelope(const std::string& scenario, const std::string& out, int directions,
                        const std::string& options = "--tolerance 4 --max-impulse 40") {
  fs::remove_all(out);
  const mbc::testing::CommandResult r =
      mbc::testing::RunMbc("envelope " + scenario + " --directions " + std::to_string(directions) +
                           " " + options + " --quiet --out " + out);
  EXPECT_EQ(r.status, 0) << r.output;
  return nlohmann::json::parse(std::ifstream(out + "/envelope.json"), nullptr, false);
}

/// The shipped forward push's scenario cut to 3.5 s (the push at 1 s; a
/// robot that falls from it is down within a second): the trials of these
/// tests take half the time of the 6 s scenario's.
std::string ShortForwardPush(const std::string& name) {
  std::ifstream in(std::string(MBC_CONFIG_DIR) + "/scenarios/forward-push.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string key = "duration_s: 6.0";
  const std::size_t at = text.find(key);
  if (at == std::string::npos) throw std::runtime_error("forward-push.yaml: no " + key);
  text.replace(at, key.size(), "duration_s: 3.5");
  const std::string path = ::testing::TempDir() + name + ".yaml";
  std::ofstream(path) << text;
  return path;
}

TEST(EnvelopeTest, CoarseEnvelopeIsReproducibleAndBeatsThePaperForward) {
  const std::string forward = ShortForwardPush("forward-push-coarse");
  // Forward and backward.
  const nlohmann::json a = Envelope(forward, ::testing::TempDir() + "envelope_a", 2);
  ASSERT_EQ(a["directions"].size(), 2u);
  // The paper's forward push, 120 N for 100 ms = 12 N s, survives with room.
  EXPECT_GT(a["directions"][0]["impulse_ns"].get<double>(), 12.0);
  for (int k = 0; k < 2; ++k) {
    EXPECT_LT(a["directions"][k]["impulse_ns"].get<double>(),
              a["directions"][k]["falls_at_ns"].get<double>());
  }
  // The default trials run in-process; --lcm runs them as processes on a
  // private bus: the same command streams, so the same result (direction 0,
  // forward, alone: shard 0 of 2).
  const nlohmann::json b = Envelope(forward, ::testing::TempDir() + "envelope_b", 2,
                                    "--tolerance 4 --max-impulse 40 --lcm --shard 0/2");
  ASSERT_EQ(b["directions"].size(), 1u);
  EXPECT_EQ(b["directions"][0]["impulse_ns"], a["directions"][0]["impulse_ns"]);
  EXPECT_EQ(b["directions"][0]["falls_at_ns"], a["directions"][0]["falls_at_ns"]);
  // The polar plot is drawn next to the table.
  {
    std::ifstream png(::testing::TempDir() + "envelope_a/envelope.png", std::ios::binary);
    char magic[8] = {};
    png.read(magic, 8);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  }
  // Without control there is no envelope at all.
  const nlohmann::json none =
      Envelope(std::string(MBC_CONFIG_DIR) + "/scenarios/no-control-falls.yaml",
               ::testing::TempDir() + "envelope_none", 1);
  EXPECT_LT(none["directions"][0]["impulse_ns"].get<double>(),
            a["directions"][0]["impulse_ns"].get<double>());
}

nlohmann::json Shard(int k, int n, const std::vector<int>& indices) {
  nlohmann::json dirs = nlohmann::json::array();
  for (int i : indices) dirs.push_back({{"index", i}, {"impulse_ns", 10.0 + i}});
  nlohmann::json j = {
      {"scenario", "s.yaml"}, {"tolerance_ns", 1.0}, {"directions_total", 4}, {"directions", dirs}};
  if (n > 1) j["shard"] = std::to_string(k) + "/" + std::to_string(n);
  return j;
}

TEST(EnvelopeTest, MergeJoinsShardsInIndexOrderAndRejectsBadSets) {
  const nlohmann::json merged =
      mbc::envelope::MergeReports({Shard(1, 2, {1, 3}), Shard(0, 2, {0, 2})}, {"b", "a"});
  EXPECT_EQ(merged, Shard(0, 1, {0, 1, 2, 3}));
  EXPECT_THROW(mbc::envelope::MergeReports({Shard(0, 2, {0, 2})}, {"a"}), std::runtime_error)
      << "1 and 3 missing";
  EXPECT_THROW(
      mbc::envelope::MergeReports({Shard(0, 2, {0, 2}), Shard(1, 2, {1, 2, 3})}, {"a", "b"}),
      std::runtime_error)
      << "2 twice";
  nlohmann::json other = Shard(1, 2, {1, 3});
  other["tolerance_ns"] = 2.0;
  try {
    mbc::envelope::MergeReports({Shard(0, 2, {0, 2}), other}, {"a", "b"});
    FAIL() << "shards of different envelopes merged";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("b: tolerance_ns"), std::string::npos) << e.what();
  }
  mbc::envelope::EnvelopeOptions o;
  EXPECT_TRUE(mbc::envelope::ParseShard("2/3", &o));
  EXPECT_EQ(o.shard_index, 2);
  EXPECT_EQ(o.shard_count, 3);
  for (const char* bad : {"3/3", "1", "/2", "1/", "-1/2", "a/2", "1/0"}) {
    EXPECT_FALSE(mbc::envelope::ParseShard(bad, &o)) << bad;
  }
}

TEST(EnvelopeTest, ShardsMergeToTheSingleRun) {
  // 4 directions, one trial each (the bisection is the other test's: 40 N s,
  // which every direction falls from, closes the bracket at once): one run,
  // and two shards (directions 0, 2 and 1, 3) joined.
  const std::string forward = ShortForwardPush("forward-push-shards");
  const std::string coarse = "--tolerance 40 --max-impulse 80 --jobs 2";
  const std::string dir = ::testing::TempDir() + "envelope_shards";
  const nlohmann::json single = Envelope(forward, dir + "/single", 4, coarse);
  const nlohmann::json s0 = Envelope(forward, dir + "/shard-0", 4, coarse + " --shard 0/2");
  const nlohmann::json s1 = Envelope(forward, dir + "/shard-1", 4, coarse + " --shard 1/2");
  ASSERT_EQ(s0["directions"].size(), 2u);
  EXPECT_EQ(s1["shard"], "1/2");
  for (const nlohmann::json& d : single["directions"]) EXPECT_EQ(d["trials"], 1) << d.dump();
  fs::remove_all(dir + "/merged");
  const mbc::testing::CommandResult r =
      mbc::testing::RunMbc("envelope --merge " + dir + "/shard-1/envelope.json " + dir +
                           "/shard-0/envelope.json --out " + dir + "/merged");
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json merged =
      nlohmann::json::parse(std::ifstream(dir + "/merged/envelope.json"), nullptr, false);
  EXPECT_EQ(merged, single) << merged.dump(1) << "\n" << single.dump(1);
}

}  // namespace
