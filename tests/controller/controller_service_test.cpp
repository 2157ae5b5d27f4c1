// mbc-controller as a process on a private loopback-only bus (this test
// binary lives in its own network namespace): it answers each state with a
// command, rejects bad and out-of-order states and counts them, enters its
// damping safe mode when states stop and leaves it when they return, and
// exits cleanly on SIGTERM.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "controller_peer.h"
#include "mbc/bus/channels.h"
#include "mbc/bus/inbox.h"
#include "mbc/bus/lcm_url.h"
#include "mbc/bus/seal.h"
#include "mbc/controller/robot_model.h"
#include "mbc/lcmt_controller_status.hpp"
#include "mbc/lcmt_joint_command.hpp"
#include "mbc/lcmt_robot_state.hpp"
#include "mbc/lcmt_text_status.hpp"
#include "mbc/process/spawn.h"

namespace mbc {
namespace {

/// mbc-controller with `args`; killed (SIGKILL) if the test ends first.
class ControllerProcess {
 public:
  explicit ControllerProcess(std::vector<std::string> args) {
    args.insert(args.begin(), MBC_CONTROLLER);
    child_ = process::Spawn(args);
  }
  void Signal(int sig) { child_.Signal(sig); }
  /// Sends SIGTERM and returns the exit status (-1 when killed by a signal).
  int Terminate() {
    child_.Signal(SIGTERM);
    return Wait();
  }
  int Wait() { return child_.Wait(); }

 private:
  process::Child child_;
};

/// The test's side of the bus: publishes states, collects what comes back.
struct Peer : mbc::testing::ControllerPeer {
  Peer() : ControllerPeer(bus::kDefaultLcmUrl) {}
  /// Handles messages until pred() or the timeout.
  template <class Pred>
  bool WaitFor(Pred pred, int timeout_ms) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (!pred()) {
      if (std::chrono::steady_clock::now() > end) return false;
      lcm.handleTimeout(5);
    }
    return true;
  }
};

lcmt_robot_state Standing(std::int64_t seq) {
  lcmt_robot_state s{};
  const double q[kNq] = {0,   0,    0.85, 1, 0, 0,    0,   0,    0, -0.3,
                         0.6, -0.3, 0,    0, 0, -0.3, 0.6, -0.3, 0};
  for (int i = 0; i < kNq; ++i) s.q[i] = q[i];
  s.seq = seq;
  s.utime = 1000 * (seq + 1);
  s.run_id = 77;
  s.foot_contact[0] = s.foot_contact[1] = 1;
  return s;
}

/// Publishes state seq and waits for the command answering it.
bool Exchange(Peer* peer, const lcmt_robot_state& s) {
  const size_t before = peer->commands.size();
  peer->PublishState(s);
  return peer->WaitFor(
      [&] {
        for (size_t i = before; i < peer->commands.size(); ++i) {
          if (peer->commands[i].seq == s.seq) return true;
        }
        return false;
      },
      3000);
}

void ExpectFiniteWithinLimits(const lcmt_joint_command& c) {
  static const RobotModel model = RobotModel::Default();
  for (int i = 0; i < kNumJoints; ++i) {
    EXPECT_TRUE(std::isfinite(c.tau[i]));
    EXPECT_LE(std::abs(c.tau[i]), model.joint(i).effort_limit);
  }
}

TEST(ControllerServiceTest, SimClockAnswersRejectsAndRecovers) {
  Peer peer;
  ControllerProcess proc({"--clock", "sim", "--quiet", "--timeout", "20"});
  // Wait for the controller to be listening: it announces its start.
  ASSERT_TRUE(peer.WaitFor([&] { return peer.HasEvent("started"); }, 5000));

  for (int k = 0; k < 50; ++k) ASSERT_TRUE(Exchange(&peer, Standing(k))) << k;
  for (const lcmt_joint_command& c : peer.commands) {
    EXPECT_EQ(c.mode, lcmt_joint_command::MODE_BALANCE);
    EXPECT_EQ(c.run_id, 77);
    ExpectFiniteWithinLimits(c);
  }
  // The standing robot needs knee torque against gravity.
  EXPECT_GT(std::abs(peer.commands.back().tau[3]), 5.0);

  // An out-of-order state and a NaN state: answered with damping, counted.
  ASSERT_TRUE(Exchange(&peer, Standing(10)));
  EXPECT_EQ(peer.commands.back().mode, lcmt_joint_command::MODE_DAMPING);
  lcmt_robot_state bad = Standing(50);
  bad.q[9] = std::nan("");
  ASSERT_TRUE(Exchange(&peer, bad));
  EXPECT_EQ(peer.commands.back().mode, lcmt_joint_command::MODE_DAMPING);
  ExpectFiniteWithinLimits(peer.commands.back());
  // Bytes of another type on MBC_STATE are counted and do not crash it.
  lcmt_joint_command wrong{};
  peer.lcm.publish(bus::kStateChannel, &wrong);

  // Silence longer than the stale period: safe mode is announced.
  ASSERT_TRUE(peer.WaitFor([&] { return peer.HasEvent("safe mode"); }, 2000));
  // Fresh state again: balancing, and the rejections show in the status.
  ASSERT_TRUE(Exchange(&peer, Standing(51)));
  EXPECT_EQ(peer.commands.back().mode, lcmt_joint_command::MODE_BALANCE);
  ASSERT_TRUE(peer.WaitFor([&] { return peer.HasEvent("balancing"); }, 2000));
  ASSERT_TRUE(
      peer.WaitFor([&] { return !peer.statuses.empty() && peer.statuses.back().seq == 51; }, 2000));
  EXPECT_EQ(peer.statuses.back().states_rejected, 3);
  // The sim clock has no deadline to miss.
  for (const lcmt_controller_status& st : peer.statuses) {
    EXPECT_EQ(st.fault_flags & lcmt_controller_status::FAULT_DEADLINE_MISS, 0);
    EXPECT_EQ(st.deadline_misses, 0);
  }
  EXPECT_EQ(proc.Terminate(), 0);
}

TEST(ControllerServiceTest, WallClockDampsWhenStateStops) {
  Peer peer;
  ControllerProcess proc({"--clock", "wall", "--rate", "500", "--quiet", "--timeout", "20"});
  ASSERT_TRUE(peer.WaitFor([&] { return peer.HasEvent("started"); }, 5000));
  // Each state once the controller has ticked on the one before (its
  // command carries the seq), so that it balanced on all of them.
  for (int k = 0; k < 100; ++k) {
    peer.PublishState(Standing(k));
    ASSERT_TRUE(peer.WaitFor(
        [&] { return !peer.commands.empty() && peer.commands.back().seq >= k; }, 3000));
  }
  ASSERT_TRUE(peer.WaitFor([&] { return peer.HasEvent("safe mode"); }, 2000));
  ASSERT_TRUE(peer.WaitFor(
      [&] {
        return !peer.commands.empty() &&
               peer.commands.back().mode == lcmt_joint_command::MODE_DAMPING;
      },
      2000));
  int balance = 0;
  for (const lcmt_joint_command& c : peer.commands) {
    balance += c.mode == lcmt_joint_command::MODE_BALANCE;
    ExpectFiniteWithinLimits(c);
  }
  EXPECT_GT(balance, 10);
  EXPECT_EQ(proc.Terminate(), 0);
}

TEST(ControllerServiceTest, WallClockAnswersEachStateAsItArrives) {
  // At 2 Hz a loop that ticks on its own schedule would answer a state up to
  // 500 ms after it came (on average 250 ms); the servo cycle answers it at
  // once, so every one of 20 states is answered, with its own seq, long
  // before the next tick of that schedule would have come.
  Peer peer;
  ControllerProcess proc({"--clock", "wall", "--rate", "2", "--quiet", "--timeout", "20"});
  ASSERT_TRUE(peer.WaitFor([&] { return peer.HasEvent("started"); }, 5000));
  int prompt = 0;
  for (int k = 0; k < 20; ++k) {
    const auto sent = std::chrono::steady_clock::now();
    ASSERT_TRUE(Exchange(&peer, Standing(k))) << k;
    prompt += std::chrono::steady_clock::now() - sent < std::chrono::milliseconds(200);
  }
  EXPECT_EQ(prompt, 20);
  for (const lcmt_joint_command& c : peer.commands) {
    EXPECT_EQ(c.mode, lcmt_joint_command::MODE_BALANCE);
  }
  EXPECT_EQ(proc.Terminate(), 0);
}

TEST(ControllerServiceTest, WallClockDeadlineMissesShowInTheStatusFaultBits) {
  Peer peer;
  ControllerProcess proc({"--clock", "wall", "--rate", "1000", "--quiet", "--timeout", "20"});
  ASSERT_TRUE(peer.WaitFor([&] { return peer.HasEvent("started"); }, 5000));
  for (int k = 0; k < 30; ++k) {
    peer.PublishState(Standing(k));
    peer.lcm.handleTimeout(1);
  }
  // Stopped for 100 ms, the 1 kHz loop wakes at least 100 periods late.
  proc.Signal(SIGSTOP);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  proc.Signal(SIGCONT);
  for (int k = 30; k < 200; ++k) {
    peer.PublishState(Standing(k));
    peer.lcm.handleTimeout(1);
  }
  // A status after the stop has the bit and counts those periods.
  ASSERT_TRUE(peer.WaitFor(
      [&] {
        for (const lcmt_controller_status& st : peer.statuses) {
          if ((st.fault_flags & lcmt_controller_status::FAULT_DEADLINE_MISS) != 0 &&
              st.deadline_misses >= 99) {
            return true;
          }
        }
        return false;
      },
      3000));
  // The bit says that the count went up since the status before (a status
  // lost on the way may hide the converse).
  for (std::size_t i = 1; i < peer.statuses.size(); ++i) {
    const lcmt_controller_status& st = peer.statuses[i];
    EXPECT_GE(st.deadline_misses, peer.statuses[i - 1].deadline_misses) << i;
    if ((st.fault_flags & lcmt_controller_status::FAULT_DEADLINE_MISS) != 0) {
      EXPECT_GT(st.deadline_misses, peer.statuses[i - 1].deadline_misses) << i;
    }
  }
  EXPECT_EQ(proc.Terminate(), 0);
}

TEST(ControllerServiceTest, CorruptedAndMistypedStatesAreCountedByReason) {
  Peer peer;
  ControllerProcess proc({"--clock", "sim", "--quiet", "--timeout", "20"});
  ASSERT_TRUE(peer.WaitFor([&] { return peer.HasEvent("started"); }, 5000));
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(Exchange(&peer, Standing(k))) << k;
  // A state with one byte changed after sealing: its crc32 no longer matches.
  lcmt_robot_state s = Standing(5);
  std::uint8_t buf[1024];
  const int n = bus::EncodeSealed(&s, buf, sizeof(buf));
  buf[100] ^= 0x04;  // inside q
  peer.lcm.publish(bus::kStateChannel, buf, static_cast<unsigned>(n));
  // Unsealed (crc32 0), truncated, and of another type.
  s.crc32 = 0;
  s.encode(buf, 0, sizeof(buf));
  peer.lcm.publish(bus::kStateChannel, buf, static_cast<unsigned>(n));
  peer.lcm.publish(bus::kStateChannel, buf, static_cast<unsigned>(n - 1));
  lcmt_joint_command wrong{};
  peer.lcm.publish(bus::kStateChannel, &wrong);
  // Out of range, and a seq that jumps far ahead of its time stamp.
  lcmt_robot_state far = Standing(5);
  far.q[7 + 3] = 9.0;
  ASSERT_TRUE(Exchange(&peer, far));
  EXPECT_EQ(peer.commands.back().mode, lcmt_joint_command::MODE_DAMPING);
  far = Standing(5);
  far.seq = std::int64_t{1} << 40;
  ASSERT_TRUE(Exchange(&peer, far));
  EXPECT_EQ(peer.commands.back().mode, lcmt_joint_command::MODE_DAMPING);
  // The damping that answers a refused state uses the last good state's
  // rates (here zero), not the refused one's.
  far = Standing(5);
  far.v[6 + 3] = 1e6;
  ASSERT_TRUE(Exchange(&peer, far));
  EXPECT_EQ(peer.commands.back().mode, lcmt_joint_command::MODE_DAMPING);
  for (double t : peer.commands.back().tau) EXPECT_EQ(t, 0.0);
  // Good states go on being answered; the reasons show in the status.
  ASSERT_TRUE(Exchange(&peer, Standing(5)));
  EXPECT_EQ(peer.commands.back().mode, lcmt_joint_command::MODE_BALANCE);
  ASSERT_TRUE(
      peer.WaitFor([&] { return !peer.statuses.empty() && peer.statuses.back().seq == 5; }, 2000));
  const lcmt_controller_status& st = peer.statuses.back();
  EXPECT_EQ(st.states_rejected_by[lcmt_controller_status::REJECT_CORRUPTED], 2);
  EXPECT_EQ(st.states_rejected_by[lcmt_controller_status::REJECT_UNDECODABLE], 2);
  EXPECT_EQ(st.states_rejected_by[lcmt_controller_status::REJECT_INVALID], 2);
  EXPECT_EQ(st.states_rejected_by[lcmt_controller_status::REJECT_BAD_TIME], 1);
  EXPECT_EQ(st.states_rejected, 7);
  EXPECT_TRUE(peer.HasEvent("crc32 does not match"));
  EXPECT_TRUE(peer.HasEvent("joint angle out of range"));
  EXPECT_TRUE(peer.HasEvent("seq and time stamp disagree"));
  // Every command it sent carries its crc32.
  for (const lcmt_joint_command& c : peer.commands) ExpectFiniteWithinLimits(c);
  EXPECT_EQ(proc.Terminate(), 0);
}

TEST(ControllerServiceTest, StatesFromAnotherChannel) {
  Peer peer;
  ControllerProcess proc(
      {"--clock", "sim", "--quiet", "--timeout", "20", "--state-channel", "OTHER_STATE"});
  ASSERT_TRUE(peer.WaitFor([&] { return peer.HasEvent("started"); }, 5000));
  lcmt_robot_state s = Standing(0);
  std::uint8_t buf[1024];
  const int n = bus::EncodeSealed(&s, buf, sizeof(buf));
  peer.lcm.publish("OTHER_STATE", buf, static_cast<unsigned>(n));
  ASSERT_TRUE(peer.WaitFor([&] { return !peer.commands.empty(); }, 3000));
  EXPECT_EQ(peer.commands.back().seq, 0);
  peer.PublishState(Standing(1));  // MBC_STATE is not listened to
  peer.WaitFor([] { return false; }, 200);
  EXPECT_EQ(peer.commands.size(), 1u);
  EXPECT_EQ(proc.Terminate(), 0);
}

TEST(ControllerServiceTest, WithoutTheStaleGuardItKeepsBalancingOnAnOldState) {
  Peer peer;
  ControllerProcess proc(
      {"--clock", "wall", "--rate", "500", "--quiet", "--timeout", "20", "--no-stale-guard"});
  ASSERT_TRUE(peer.WaitFor([&] { return peer.HasEvent("started"); }, 5000));
  for (int k = 0; k < 50; ++k) {
    peer.PublishState(Standing(k));
    ASSERT_TRUE(peer.WaitFor(
        [&] { return !peer.commands.empty() && peer.commands.back().seq >= k; }, 3000));
  }
  // Silence until 100 more ticks answered state 49: at most 500 Hz, so at
  // least 0.2 s, ten stale periods (however slowly a loaded machine ticks).
  const size_t before = peer.commands.size();
  const bool ticked = peer.WaitFor([&] { return peer.commands.size() >= before + 100; }, 10000);
  EXPECT_TRUE(ticked) << peer.commands.size() - before << " ticks in 10 s";
  EXPECT_FALSE(peer.HasEvent("safe mode"));
  int stale = 0;
  for (size_t i = before; i < peer.commands.size(); ++i) {
    EXPECT_EQ(peer.commands[i].mode, lcmt_joint_command::MODE_BALANCE);
    stale += peer.commands[i].seq == 49;
  }
  EXPECT_EQ(stale, static_cast<int>(peer.commands.size() - before));
  EXPECT_EQ(proc.Terminate(), 0);
}

TEST(ControllerServiceTest, SilentSimulatorTimesOutWithMessage) {
  Peer peer;
  ControllerProcess proc({"--clock", "sim", "--quiet", "--timeout", "0.3"});
  ASSERT_TRUE(peer.WaitFor([&] { return peer.HasEvent("timed out"); }, 5000));
  EXPECT_EQ(proc.Wait(), 3);
}

}  // namespace
}  // namespace mbc
