// mbc ground-envelope end to end: one period, a coarse bracket, short runs;
// the answer is consistent with its trials, under the LIPM bound, the same
// on a rerun, and the same from two shards merged.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_command.h"

namespace {

namespace fs = std::filesystem;

nlohmann::json GroundEnvelope(const std::string& out, const std::string& more = "--periods 2") {
  fs::remove_all(out);
  const mbc::testing::CommandResult r = mbc::testing::RunMbc(
      "ground-envelope --family flat-x --max-amplitude 0.3 --tolerance 0.1 "
      "--run-periods 1 --run-extra 0.5 --jobs 1 --no-plot --quiet " +
      more + " --out " + out);
  EXPECT_EQ(r.status, 0) << r.output;
  return nlohmann::json::parse(std::ifstream(out + "/ground-envelope.json"), nullptr, false);
}

TEST(GroundEnvelopeTest, OnePeriodIsConsistentAndReproducible) {
  const std::string base = ::testing::TempDir() + "/mbc-ground-envelope";
  const nlohmann::json a = GroundEnvelope(base + "/a");
  ASSERT_FALSE(a.is_discarded());
  ASSERT_EQ(a["periods"].size(), 1u);
  const nlohmann::json& p = a["periods"][0];
  EXPECT_EQ(p["period_s"], 2.0);
  const double ridden = p["amplitude_m"], fails = p["fails_at_m"];
  EXPECT_GT(ridden, 0) << "a 2 s sway of some centimetres is ridden";
  EXPECT_LE(fails - ridden, 0.1 + 1e-12);
  EXPECT_LE(ridden, p["bound_m"].get<double>()) << "nothing rides above the LIPM bound";
  if (fails < 0.3) {
    EXPECT_TRUE(p["fails_because"] == "fell" || p["fails_because"] == "slip" ||
                p["fails_because"] == "com_error")
        << p.dump();
  }
  // d is half the sole's length; z is the standing CoM height.
  EXPECT_GT(a["edge_distance_m"].get<double>(), 0.05);
  EXPECT_LT(a["edge_distance_m"].get<double>(), 0.2);
  EXPECT_GT(a["com_height_m"].get<double>(), 0.5);
  const nlohmann::json b = GroundEnvelope(base + "/b");
  EXPECT_EQ(a["periods"], b["periods"]) << "lockstep trials are deterministic";

  // Two shards of the periods 2,2 merge into two copies of that period's answer.
  const nlohmann::json s0 = GroundEnvelope(base + "/s0", "--periods 2,2 --shard 0/2");
  const nlohmann::json s1 = GroundEnvelope(base + "/s1", "--periods 2,2 --shard 1/2");
  ASSERT_EQ(s0["periods"].size(), 1u);
  ASSERT_EQ(s1["periods"].size(), 1u);
  const mbc::testing::CommandResult m =
      mbc::testing::RunMbc("ground-envelope --merge " + base + "/s0/ground-envelope.json " + base +
                           "/s1/ground-envelope.json --no-plot --out " + base + "/m");
  ASSERT_EQ(m.status, 0) << m.output;
  const nlohmann::json merged =
      nlohmann::json::parse(std::ifstream(base + "/m/ground-envelope.json"), nullptr, false);
  ASSERT_EQ(merged["periods"].size(), 2u);
  for (int k = 0; k < 2; ++k) {
    nlohmann::json got = merged["periods"][k], want = p;
    EXPECT_EQ(got["index"], k);
    got.erase("index");
    want.erase("index");
    EXPECT_EQ(got, want) << k;
  }
  EXPECT_EQ(merged["com_height_m"], a["com_height_m"]);
}

}  // namespace
