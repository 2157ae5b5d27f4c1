// mbc monitor --once --json in a private namespace: a silent bus gives an
// empty table; a known type, an unknown channel and garbage bytes give
// their counts, types and decode errors. The messages are published once the
// monitor says it listens, so every count is exact whatever the load.
#include <nlohmann/json.hpp>

#include <map>
#include <string>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "mbc/bus/lcm_url.h"
#include "mbc/lcmt_robot_state.hpp"
#include "subprocess.h"

namespace {

nlohmann::json Snapshot(mbc::testing::Subprocess* p) {
  EXPECT_EQ(p->Wait(30), 0) << p->output();
  const std::string& out = p->output();
  const std::size_t brace = out.find('{');
  if (brace == std::string::npos) return {};
  return nlohmann::json::parse(out.substr(brace), nullptr, false);
}

TEST(MonitorOnce, SilentBusGivesAnEmptyTable) {
  mbc::testing::Subprocess mon({MBC_CLI, "monitor", "--once", "--json", "--duration", "0.5"});
  const nlohmann::json j = Snapshot(&mon);
  ASSERT_TRUE(j.contains("channels")) << mon.output();
  EXPECT_TRUE(j["channels"].empty());
}

TEST(MonitorOnce, CountsTypesAndDecodeErrors) {
  // 110 datagrams take milliseconds to publish; the duration only has to
  // outlast a test process descheduled by a loaded machine.
  mbc::testing::Subprocess mon({MBC_CLI, "monitor", "--once", "--json", "--duration", "5"});
  ASSERT_TRUE(mon.WaitForOutput("mbc monitor: listening on", 60)) << mon.output();
  lcm::LCM lcm(mbc::bus::kDefaultLcmUrl);
  ASSERT_TRUE(lcm.good());
  mbc::lcmt_robot_state s{};
  s.q[3] = 1;
  const unsigned char garbage[12] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  for (int k = 0; k < 100; ++k) {
    s.seq = k;
    lcm.publish("MBC_STATE", &s);
    if (k % 10 == 0) lcm.publish("MBC_STATE", garbage, sizeof(garbage));
    if (k % 20 == 0) lcm.publish("SOMEONE_ELSE", garbage, 3);
  }
  const nlohmann::json j = Snapshot(&mon);
  ASSERT_TRUE(j.contains("channels")) << mon.output();
  std::map<std::string, nlohmann::json> by_name;
  for (const auto& c : j["channels"]) by_name[c["channel"]] = c;
  ASSERT_EQ(by_name.count("MBC_STATE"), 1u) << j.dump(2);
  const nlohmann::json& st = by_name["MBC_STATE"];
  EXPECT_EQ(st["type"], "mbc.lcmt_robot_state");
  EXPECT_EQ(st["count"], 110);
  EXPECT_EQ(st["decode_errors"], 10);
  ASSERT_EQ(by_name.count("SOMEONE_ELSE"), 1u);
  EXPECT_EQ(by_name["SOMEONE_ELSE"]["type"], "?");
  EXPECT_EQ(by_name["SOMEONE_ELSE"]["count"], 5);
  EXPECT_EQ(by_name["SOMEONE_ELSE"]["decode_errors"], 5);
  EXPECT_GE(st["age_s"].get<double>(), 0.0);
}

TEST(MonitorOnce, LcmsSelfTestIsNotCounted) {
  mbc::testing::Subprocess mon({MBC_CLI, "monitor", "--once", "--json", "--duration", "2.0"});
  std::this_thread::sleep_for(std::chrono::milliseconds(700));  // it subscribes at start
  // A process that starts receiving sends LCM's self-test message
  // (LCM_SELF_TEST, not an LCM type) to the group: the monitor hears it.
  lcm::LCM lcm(mbc::bus::kDefaultLcmUrl);
  ASSERT_TRUE(lcm.good());
  struct Sink {
    void On(const lcm::ReceiveBuffer*, const std::string&) {}
  } sink;
  lcm.subscribe("MBC_STATE", &Sink::On, &sink);
  lcm.handleTimeout(50);
  mbc::lcmt_robot_state s{};
  s.q[3] = 1;
  for (int k = 0; k < 20; ++k) {
    s.seq = k;
    lcm.publish("MBC_STATE", &s);
    lcm.handleTimeout(5);
  }
  const nlohmann::json j = Snapshot(&mon);
  ASSERT_TRUE(j.contains("channels")) << mon.output();
  for (const auto& c : j["channels"]) {
    EXPECT_NE(c["channel"], "LCM_SELF_TEST") << j.dump(2);
    EXPECT_EQ(c["decode_errors"], 0) << j.dump(2);
  }
  ASSERT_EQ(j["channels"].size(), 1u) << j.dump(2);
  EXPECT_EQ(j["channels"][0]["channel"], "MBC_STATE");
  EXPECT_GT(j["channels"][0]["count"].get<int>(), 0);
}

TEST(MonitorOnce, UnknownBusIsAUsageError) {
  mbc::testing::Subprocess mon({MBC_CLI, "monitor", "--once", "--bus", "mbc-no-such-bus"});
  EXPECT_EQ(mon.Wait(30), 2) << mon.output();
  EXPECT_NE(mon.output().find("--bus mbc-no-such-bus"), std::string::npos) << mon.output();
}

TEST(MonitorOnce, JsonNeedsOnce) {
  mbc::testing::Subprocess mon({MBC_CLI, "monitor", "--json"});
  EXPECT_EQ(mon.Wait(30), 2) << mon.output();
}

}  // namespace
