// Two processes on a private loopback-only bus (this test binary enters its
// own network namespace first): every type goes out over UDP multicast to a
// peer process and comes back unchanged; a message of the wrong type on a
// subscribed channel is counted and dropped without harm.
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "mbc/bus/inbox.h"
#include "mbc/bus/lcm_url.h"
#include "mbc/bus/netns.h"
#include "mbc/process/spawn.h"
#include "message_fill.h"

namespace mbc::testing {
namespace {

const std::string kUrl = bus::kDefaultLcmUrl;

TEST(PrivateBusTest, OnlyLoopbackIsVisible) { EXPECT_TRUE(bus::IsLoopbackOnlyNetwork()); }

/// Starts the echo peer and waits for its "ready" line.
class EchoPeer {
 public:
  EchoPeer() {
    int fds[2];
    EXPECT_EQ(pipe2(fds, O_CLOEXEC), 0);
    process::SpawnOptions o;
    o.stdout_to = process::Redirect::Fd(fds[1]);
    child_ = process::Spawn({MBC_LCM_ECHO, kUrl}, o);
    close(fds[1]);
    char buf[16] = {};
    const ssize_t n = read(fds[0], buf, sizeof(buf) - 1);
    close(fds[0]);
    ready_ = n > 0 && std::string(buf).rfind("ready", 0) == 0;
  }
  ~EchoPeer() { child_.Stop(SIGTERM, 5.0); }
  bool ready() const { return ready_; }
  /// Waits for the peer's exit status.
  int Wait() { return child_.Wait(); }

 private:
  process::Child child_;
  bool ready_ = false;
};

struct Received {
  std::vector<std::uint8_t> bytes;
  int count = 0;
  void Handle(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    const auto* p = static_cast<const std::uint8_t*>(rbuf->data);
    bytes.assign(p, p + rbuf->data_size);
    ++count;
  }
};

template <class Msg>
void ExpectEchoed(lcm::LCM* lcm, const std::string& name, std::uint32_t seed) {
  Filler filler(seed);
  Msg original{};
  filler.Fill(original);
  Received got;
  lcm::Subscription* sub = lcm->subscribe("MBC_ECHO_" + name, &Received::Handle, &got);
  const auto sent = Encode(original);
  // UDP may drop a datagram; resend a few times until the echo arrives.
  for (int attempt = 0; attempt < 20 && got.count == 0; ++attempt) {
    lcm->publish("MBC_RT_" + name, sent.data(), static_cast<unsigned>(sent.size()));
    lcm->handleTimeout(100);
  }
  lcm->unsubscribe(sub);
  ASSERT_GT(got.count, 0) << name << ": no echo";
  Msg decoded{};
  ASSERT_TRUE(bus::DecodeExact(got.bytes.data(), got.bytes.size(), &decoded)) << name;
  EXPECT_EQ(Encode(decoded), sent) << name;
}

TEST(PrivateBusTest, EveryTypeRoundTripsBetweenProcesses) {
  lcm::LCM lcm(kUrl);
  ASSERT_TRUE(lcm.good());
  EchoPeer peer;
  ASSERT_TRUE(peer.ready());
  ExpectEchoed<lcmt_robot_state>(&lcm, "STATE", 11);
  ExpectEchoed<lcmt_joint_command>(&lcm, "COMMAND", 12);
  ExpectEchoed<lcmt_push_request>(&lcm, "PUSH", 13);
  ExpectEchoed<lcmt_controller_status>(&lcm, "STATUS", 14);
  ExpectEchoed<lcmt_sim_truth>(&lcm, "TRUTH", 15);
  ExpectEchoed<lcmt_text_status>(&lcm, "TEXT", 16);
  ExpectEchoed<lcmt_sensors>(&lcm, "SENSORS", 17);
  lcm.publish("MBC_RT_QUIT", "", 0);
  EXPECT_EQ(peer.Wait(), 0);
}

TEST(PrivateBusTest, WrongTypeOnChannelIsCountedNotFatal) {
  lcm::LCM lcm(kUrl);
  ASSERT_TRUE(lcm.good());
  bus::Inbox<lcmt_robot_state> inbox(&lcm, "MBC_STATE_UNDER_TEST");
  Filler filler(5);
  lcmt_joint_command wrong{};
  filler.Fill(wrong);
  lcmt_robot_state right{};
  filler.Fill(right);
  const char garbage[] = "not an lcm message";
  lcm.publish("MBC_STATE_UNDER_TEST", &wrong);
  lcm.publish("MBC_STATE_UNDER_TEST", garbage, sizeof(garbage));
  lcm.publish("MBC_STATE_UNDER_TEST", &right);
  for (int i = 0; i < 20 && inbox.counters().received + inbox.counters().decode_errors < 3; ++i) {
    lcm.handleTimeout(100);
  }
  EXPECT_EQ(inbox.counters().decode_errors, 2);
  EXPECT_EQ(inbox.counters().received, 1);
  lcmt_robot_state taken{};
  ASSERT_TRUE(inbox.TakeLatest(&taken));
  EXPECT_EQ(Encode(taken), Encode(right));
  EXPECT_FALSE(inbox.TakeLatest(&taken)) << "no new message since";
}

}  // namespace
}  // namespace mbc::testing
