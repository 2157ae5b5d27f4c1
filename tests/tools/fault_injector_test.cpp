// `mbc faults` as a process on this test's private loopback-only bus: it
// relays both links, applies the spec, and reports what it did.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include "mbc/bus/channels.h"
#include "mbc/bus/inbox.h"
#include "mbc/bus/lcm_url.h"
#include "mbc/bus/seal.h"
#include "mbc/faults/fault_injector.h"
#include "mbc/lcmt_joint_command.hpp"
#include "mbc/lcmt_robot_state.hpp"
#include "mbc/lcmt_text_status.hpp"
#include "subprocess.h"

namespace mbc {
namespace {

struct Peer {
  lcm::LCM lcm{bus::kDefaultLcmUrl};
  std::vector<std::int64_t> states, commands;
  int intact = 0;
  bool started = false;
  Peer() {
    lcm.subscribe(bus::kFaultedStateChannel, &Peer::OnState, this)->setQueueCapacity(0);
    lcm.subscribe(bus::kFaultedCommandChannel, &Peer::OnCommand, this)->setQueueCapacity(0);
    lcm.subscribe(bus::kFaultsEventsChannel, &Peer::OnEvent, this);
  }
  void OnState(const lcm::ReceiveBuffer* r, const std::string&) {
    lcmt_robot_state s;
    if (bus::DecodeExact(r->data, r->data_size, &s)) states.push_back(s.seq);
    intact += bus::SealIntact(r->data, r->data_size);
  }
  void OnCommand(const lcm::ReceiveBuffer* r, const std::string&) {
    lcmt_joint_command c;
    if (bus::DecodeExact(r->data, r->data_size, &c)) commands.push_back(c.seq);
    intact += bus::SealIntact(r->data, r->data_size);
  }
  void OnEvent(const lcm::ReceiveBuffer* r, const std::string&) {
    lcmt_text_status e;
    if (bus::DecodeExact(r->data, r->data_size, &e) && e.code == faults::kFaultsEventStarted) {
      started = true;
    }
  }
  void Pump(int ms) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
    while (std::chrono::steady_clock::now() < end) lcm.handleTimeout(5);
  }
};

TEST(FaultInjector, RelaysBothLinksAsTheSpecSays) {
  const std::string summary = ::testing::TempDir() + "fault_injector_summary.json";
  std::filesystem::remove(summary);
  Peer peer;
  testing::Subprocess injector(
      {MBC_CLI, "faults", "state.drop=0.5,command.duplicate=1,seed=4", "--summary", summary});
  for (int i = 0; i < 500 && !peer.started; ++i) peer.Pump(10);
  ASSERT_TRUE(peer.started) << injector.output();
  std::uint8_t buf[1024];
  for (int k = 0; k < 400; ++k) {
    lcmt_robot_state s{};
    s.seq = k;
    s.utime = 1000 * k;
    s.q[3] = 1;
    int n = bus::EncodeSealed(&s, buf, sizeof(buf));
    peer.lcm.publish(bus::kStateChannel, buf, static_cast<unsigned>(n));
    lcmt_joint_command c{};
    c.seq = k;
    c.utime = s.utime;
    n = bus::EncodeSealed(&c, buf, sizeof(buf));
    peer.lcm.publish(bus::kCommandChannel, buf, static_cast<unsigned>(n));
    peer.Pump(1);
  }
  // Every command comes back twice, the last one relayed after the last
  // state (one thread, in arrival order): once all 800 are here, so is every
  // state it delivered, however long a loaded machine made that take.
  for (int i = 0; i < 3000 && peer.commands.size() < 800u; ++i) peer.Pump(10);
  injector.Signal(SIGTERM);
  ASSERT_EQ(injector.Wait(10), 0) << injector.output();
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(summary), nullptr, false);
  ASSERT_TRUE(j.is_object()) << injector.output();
  EXPECT_EQ(j["spec"], "seed=4,state.drop=0.5,command.duplicate=1");
  EXPECT_EQ(j["state"]["received"], 400);
  EXPECT_EQ(j["state"]["dropped"].get<int>() + j["state"]["delivered"].get<int>(), 400);
  EXPECT_GT(j["state"]["dropped"].get<int>(), 150);
  EXPECT_LT(j["state"]["dropped"].get<int>(), 250);
  EXPECT_EQ(j["command"]["duplicated"], 400);
  // What it said it delivered arrived, in order, byte for byte.
  EXPECT_EQ(static_cast<int>(peer.states.size()), j["state"]["delivered"].get<int>());
  EXPECT_EQ(peer.commands.size(), 800u);
  for (std::size_t i = 1; i < peer.states.size(); ++i) {
    EXPECT_LT(peer.states[i - 1], peer.states[i]);
  }
  for (std::size_t i = 0; i < peer.commands.size(); ++i) {
    EXPECT_EQ(peer.commands[i], static_cast<int>(i / 2));
  }
  EXPECT_EQ(peer.intact, static_cast<int>(peer.states.size() + peer.commands.size()));
  // It says what it did.
  EXPECT_NE(injector.output().find("state: 400 in"), std::string::npos) << injector.output();
}

TEST(FaultInjector, BadSpecsAndLoopsAreUsageErrors) {
  testing::Subprocess bad({MBC_CLI, "faults", "state.drop=0.5,command.jiter=1ms"});
  EXPECT_EQ(bad.Wait(10), 2);
  EXPECT_EQ(bad.output(),
            "mbc faults: command.jiter: unknown fault 'jiter' (one of drop, duplicate, reorder, "
            "corrupt, delay, jitter, blackout)\n");
  testing::Subprocess loop({MBC_CLI, "faults", "seed=1", "--state-out", "MBC_COMMAND"});
  EXPECT_EQ(loop.Wait(10), 2);
  EXPECT_NE(loop.output().find("is both read and written"), std::string::npos) << loop.output();
}

}  // namespace
}  // namespace mbc
