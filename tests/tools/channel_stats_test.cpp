// Channel statistics on synthetic arrival times, against hand values.
#include "mbc/monitor/channel_stats.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "mbc/lcmt_joint_command.hpp"
#include "mbc/lcmt_robot_state.hpp"

namespace mbc::monitor {
namespace {

TEST(ChannelStats, SteadyKilohertz) {
  ChannelStats s(1.0);
  for (int k = 0; k < 5000; ++k) s.Add(1'000'000 + 1000 * k, 300);
  ChannelSnapshot snap;
  const std::int64_t now = 1'000'000 + 1000 * 4999 + 200;
  s.Fill(now, &snap);
  EXPECT_EQ(snap.count, 5000);
  EXPECT_NEAR(snap.rate_hz, 1000.0, 1.0);  // n / W, +-1 message in the window
  EXPECT_NEAR(snap.jitter_ms, 0.0, 1e-9);
  EXPECT_NEAR(snap.bandwidth_Bps, 300e3, 300.0);
  EXPECT_DOUBLE_EQ(snap.mean_size_bytes, 300.0);
  EXPECT_NEAR(snap.age_s, 200e-6, 1e-12);
}

TEST(ChannelStats, AlternatingIntervalsGiveTheirStandardDeviation) {
  // Intervals 0.5 ms and 1.5 ms alternating: mean 1 ms, standard deviation 0.5 ms.
  ChannelStats s(1.0);
  std::int64_t t = 0;
  for (int k = 0; k < 4000; ++k) {
    s.Add(t, 100);
    t += k % 2 == 0 ? 500 : 1500;
  }
  ChannelSnapshot snap;
  s.Fill(t - 1, &snap);
  EXPECT_NEAR(snap.rate_hz, 1000.0, 2.0);
  EXPECT_NEAR(snap.jitter_ms, 0.5, 1e-3);
}

TEST(ChannelStats, YoungChannelUsesItsIntervals) {
  ChannelStats s(1.0);
  for (int k = 0; k < 11; ++k) s.Add(5'000'000 + 20'000 * k, 50);  // 50 Hz for 0.2 s
  ChannelSnapshot snap;
  s.Fill(5'000'000 + 200'000, &snap);
  EXPECT_NEAR(snap.rate_hz, 50.0, 1e-9);
  EXPECT_NEAR(snap.bandwidth_Bps, 2500.0, 1e-6);
  ChannelSnapshot one;
  ChannelStats single(1.0);
  single.Add(10, 8);
  single.Fill(20, &one);
  EXPECT_EQ(one.rate_hz, 0.0);
  EXPECT_EQ(one.count, 1);
}

TEST(ChannelStats, SilenceDecaysToZero) {
  ChannelStats s(1.0);
  for (int k = 0; k < 3000; ++k) s.Add(1000 * k, 10);
  ChannelSnapshot snap;
  s.Fill(2'999'000 + 500'000, &snap);  // half the window silent
  EXPECT_NEAR(snap.rate_hz, 500.0, 1.0);
  s.Fill(2'999'000 + 2'000'000, &snap);
  EXPECT_EQ(snap.rate_hz, 0.0);
  EXPECT_EQ(snap.bandwidth_Bps, 0.0);
  EXPECT_NEAR(snap.age_s, 2.0, 1e-12);
  EXPECT_EQ(snap.count, 3000);
  ChannelStats none(1.0);
  none.Fill(123, &snap);
  EXPECT_EQ(snap.age_s, -1.0);
  EXPECT_EQ(snap.count, 0);
}

TEST(ChannelStats, MoreArrivalsThanTheRingHolds) {
  // 20 kHz into a ring of 1000: the rate comes from the samples held.
  ChannelStats s(1.0, 1000);
  for (int k = 0; k < 40000; ++k) s.Add(50 * k, 10);
  ChannelSnapshot snap;
  s.Fill(50 * 39999, &snap);
  EXPECT_NEAR(snap.rate_hz, 20000.0, 1e-6);
}

TEST(ChannelStats, RandomIntervalsMatchADirectComputation) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> gap(100, 3000);
  ChannelStats s(1.0);
  std::vector<std::int64_t> t;
  std::int64_t now = 2'000'000;
  for (int k = 0; k < 3000; ++k) {
    now += gap(rng);
    t.push_back(now);
    s.Add(now, 64);
  }
  ChannelSnapshot snap;
  s.Fill(now, &snap);
  std::vector<double> in;
  for (std::int64_t x : t) {
    if (x > now - 1'000'000) in.push_back(static_cast<double>(x));
  }
  double mean = 0;
  for (std::size_t i = 1; i < in.size(); ++i) mean += in[i] - in[i - 1];
  mean /= static_cast<double>(in.size() - 1);
  double var = 0;
  for (std::size_t i = 1; i < in.size(); ++i) var += std::pow(in[i] - in[i - 1] - mean, 2);
  var /= static_cast<double>(in.size() - 1);
  EXPECT_NEAR(snap.rate_hz, static_cast<double>(in.size()), 1e-9);
  EXPECT_NEAR(snap.jitter_ms, std::sqrt(var) * 1e-3, 1e-9);
}

template <class Msg>
std::vector<std::uint8_t> Encode(const Msg& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

TEST(ChannelTable, TypesByFingerprintAndDecodeErrors) {
  ChannelTable table(1.0);
  lcmt_robot_state s{};
  s.seq = 42;
  s.q[3] = 1;
  const std::vector<std::uint8_t> good = Encode(s);
  for (int k = 0; k < 100; ++k) table.OnMessage("MBC_STATE", 1000 * k, good.data(), good.size());
  const std::uint8_t garbage[20] = {1,  2,  3,  4,  5,  6,  7,  8,  9,  10,
                                    11, 12, 13, 14, 15, 16, 17, 18, 19, 20};
  table.OnMessage("MBC_STATE", 100'000, garbage, sizeof(garbage));
  table.OnMessage("MBC_STATE", 100'500, good.data(), 10);  // right fingerprint, truncated
  table.OnMessage("FOREIGN", 100'000, garbage, 3);         // shorter than a fingerprint
  lcmt_joint_command c{};
  const std::vector<std::uint8_t> cmd = Encode(c);
  table.OnMessage("MBC_COMMAND", 50'000, cmd.data(), cmd.size());

  const std::vector<ChannelSnapshot> snap = table.Snapshot(101'000);
  ASSERT_EQ(snap.size(), 3u);
  EXPECT_EQ(snap[0].channel, "FOREIGN");
  EXPECT_EQ(snap[0].type, "?");
  EXPECT_EQ(snap[0].decode_errors, 1);
  EXPECT_EQ(snap[1].channel, "MBC_COMMAND");
  EXPECT_EQ(snap[1].type, "mbc.lcmt_joint_command");
  EXPECT_EQ(snap[2].type, "mbc.lcmt_robot_state");
  EXPECT_EQ(snap[2].count, 102);
  EXPECT_EQ(snap[2].decode_errors, 2);

  std::vector<msgs::Field> fields;
  ASSERT_TRUE(table.LatestFields("MBC_STATE", &fields));
  EXPECT_EQ(fields[2].name, "seq");
  EXPECT_EQ(fields[2].integer, 42);
  EXPECT_FALSE(table.LatestFields("FOREIGN", &fields));
  EXPECT_FALSE(table.LatestFields("NONE", &fields));

  const nlohmann::json j = SnapshotJson(snap);
  EXPECT_EQ(j["channels"].size(), 3u);
  EXPECT_EQ(j["channels"][2]["decode_errors"], 2);
  EXPECT_EQ(j["channels"][2]["channel"], "MBC_STATE");
  table.ResetCounters();
  EXPECT_EQ(table.Snapshot(101'000)[2].count, 0);
}

TEST(ChannelTable, LcmsSelfTestIsNeitherAChannelNorAnError) {
  ChannelTable table(1.0);
  const char text[] = "lcm self test";
  table.OnMessage("LCM_SELF_TEST", 0, text, sizeof(text) - 1);
  EXPECT_TRUE(table.Snapshot(1000).empty());
  // A channel of that name with a prefix or suffix is someone's channel.
  table.OnMessage("LCM_SELF_TEST_2", 0, text, sizeof(text) - 1);
  const std::vector<ChannelSnapshot> snap = table.Snapshot(1000);
  ASSERT_EQ(snap.size(), 1u);
  EXPECT_EQ(snap[0].decode_errors, 1);
}

}  // namespace
}  // namespace mbc::monitor
