// mbc-controller's acceptance rules for a state (StateAcceptor): every field
// of lcmt_robot_state is checked, and a bad one is refused with its reason
// without disturbing the sequence of good states.
#include "mbc/controller_service/state_check.h"

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "alloc_counter.h"

namespace mbc {
namespace {

const RobotModel& Model() {
  static const RobotModel m = RobotModel::Default();
  return m;
}

lcmt_robot_state Standing(std::int64_t seq) {
  lcmt_robot_state s{};
  const double q[kNq] = {0,   0,    0.85, 1, 0, 0,    0,   0,    0, -0.3,
                         0.6, -0.3, 0,    0, 0, -0.3, 0.6, -0.3, 0};
  for (int i = 0; i < kNq; ++i) s.q[i] = q[i];
  s.seq = seq;
  s.utime = 1000 * seq;
  s.run_id = 77;
  s.foot_contact[0] = s.foot_contact[1] = 1;
  return s;
}

struct Verdict {
  bool accepted = false;
  StateRejection why{};
  std::string reason;
};

Verdict Check(StateAcceptor* a, const lcmt_robot_state& s) {
  BalanceInput input;
  Verdict v;
  const char* reason = nullptr;
  v.accepted = a->Accept(s, &input, &v.why, &reason);
  if (reason != nullptr) v.reason = reason;
  return v;
}

/// A fresh acceptor that has taken states 0..9.
StateAcceptor Started() {
  StateAcceptor a(Model(), 0);
  for (int k = 0; k < 10; ++k) EXPECT_TRUE(Check(&a, Standing(k)).accepted) << k;
  return a;
}

void ExpectRejected(const lcmt_robot_state& s, StateRejection why, const std::string& reason) {
  StateAcceptor a = Started();
  const Verdict v = Check(&a, s);
  EXPECT_FALSE(v.accepted) << reason;
  EXPECT_EQ(v.why, why) << reason;
  EXPECT_EQ(v.reason, reason);
  // A refused state changes nothing: the next good one is taken.
  EXPECT_EQ(a.last_seq(), 9);
  EXPECT_TRUE(Check(&a, Standing(10)).accepted) << reason;
}

TEST(StateCheck, GoodStatesAreTakenAndWritten) {
  StateAcceptor a(Model(), 0);
  lcmt_robot_state s = Standing(0);
  s.v[8] = 0.25;
  s.foot_contact[1] = 0;
  BalanceInput input;
  StateRejection why{};
  const char* reason = nullptr;
  ASSERT_TRUE(a.Accept(s, &input, &why, &reason));
  EXPECT_EQ(input.q(9), -0.3);
  EXPECT_EQ(input.v(8), 0.25);
  EXPECT_TRUE(input.contact[0]);
  EXPECT_FALSE(input.contact[1]);
  EXPECT_EQ(a.run_id(), 77);  // the first run id seen
  // Gaps in seq are fine when the time stamps agree (states lost on the way).
  lcmt_robot_state later = Standing(40);
  EXPECT_TRUE(a.Accept(later, &input, &why, &reason));
}

TEST(StateCheck, RunIdSequenceAndTime) {
  lcmt_robot_state s = Standing(10);
  s.run_id = 78;
  ExpectRejected(s, StateRejection::kOtherRun, "state from another run");
  ExpectRejected(Standing(9), StateRejection::kOutOfOrder, "state out of order or repeated");
  ExpectRejected(Standing(3), StateRejection::kOutOfOrder, "state out of order or repeated");
  s = Standing(10);
  s.seq = -5;
  ExpectRejected(s, StateRejection::kOutOfOrder, "state out of order or repeated");
  s = Standing(10);
  s.utime = 9000;
  ExpectRejected(s, StateRejection::kBadTime, "state time stamp not increasing");
  s.utime = -1;
  ExpectRejected(s, StateRejection::kBadTime, "state time stamp negative");
  s = Standing(10);
  s.utime = 9000 + 61'000'000;
  ExpectRejected(s, StateRejection::kBadTime, "state time stamp jumps ahead");
  // A seq far ahead (a flipped high bit) would lock out every later state.
  s = Standing(10);
  s.seq = std::int64_t{1} << 40;
  ExpectRejected(s, StateRejection::kBadTime, "state seq and time stamp disagree");
  s.seq = std::numeric_limits<std::int64_t>::max();
  ExpectRejected(s, StateRejection::kBadTime, "state seq and time stamp disagree");
  s = Standing(10);
  s.utime = 9000 + 2'000'000;  // 2 s for one step
  ExpectRejected(s, StateRejection::kBadTime, "state seq and time stamp disagree");
  // A given run id refuses others from the start.
  StateAcceptor given(Model(), 5);
  EXPECT_EQ(Check(&given, Standing(0)).why, StateRejection::kOtherRun);
}

TEST(StateCheck, EveryValueIsChecked) {
  for (int i = 0; i < kNq; ++i) {
    lcmt_robot_state s = Standing(10);
    s.q[i] = std::nan("");
    ExpectRejected(s, StateRejection::kInvalid, "state not finite");
    s.q[i] = std::numeric_limits<double>::infinity();
    ExpectRejected(s, StateRejection::kInvalid, "state not finite");
  }
  for (int i = 0; i < kNv; ++i) {
    lcmt_robot_state s = Standing(10);
    s.v[i] = -std::numeric_limits<double>::infinity();
    ExpectRejected(s, StateRejection::kInvalid, "state not finite");
  }
  lcmt_robot_state s = Standing(10);
  s.q[0] = 1e4;
  ExpectRejected(s, StateRejection::kInvalid, "state base position out of range");
  s = Standing(10);
  s.q[3] = 0.5;
  ExpectRejected(s, StateRejection::kInvalid, "state quaternion not unit");
  s = Standing(10);
  s.v[1] = 150;
  ExpectRejected(s, StateRejection::kInvalid, "state base velocity out of range");
  s = Standing(10);
  s.v[5] = -150;
  ExpectRejected(s, StateRejection::kInvalid, "state base angular velocity out of range");
  for (int j = 0; j < kNumJoints; ++j) {
    s = Standing(10);
    s.q[7 + j] = Model().joint(j).upper + StateLimits::kJointMargin_rad + 0.01;
    ExpectRejected(s, StateRejection::kInvalid, "state joint angle out of range");
    s.q[7 + j] = Model().joint(j).lower - StateLimits::kJointMargin_rad - 0.01;
    ExpectRejected(s, StateRejection::kInvalid, "state joint angle out of range");
    s = Standing(10);
    s.v[6 + j] = 101;
    ExpectRejected(s, StateRejection::kInvalid, "state joint rate out of range");
  }
  s = Standing(10);
  s.foot_contact[1] = 3;
  ExpectRejected(s, StateRejection::kInvalid, "state contact flag neither 0 nor 1");
  // A little beyond a joint limit (the simulator does not enforce them) is a state.
  s = Standing(10);
  s.q[7 + 3] = Model().joint(3).upper + 0.5;
  StateAcceptor a = Started();
  EXPECT_TRUE(Check(&a, s).accepted);
}

TEST(StateCheck, NamesAndDescriptionsFromOneTable) {
  EXPECT_STREQ(name(StateRejection::kUndecodable), "undecodable");
  EXPECT_STREQ(name(StateRejection::kInvalid), "invalid");
  EXPECT_STREQ(describe(StateRejection::kCorrupted), "crc32 does not match (corrupted on the way)");
  EXPECT_STREQ(describe(StateRejection::kOtherRun), "from another run");
  // Every reason has its own name and its own text.
  for (int i = 0; i < kNumStateRejections; ++i) {
    const auto r = static_cast<StateRejection>(i);
    EXPECT_STRNE(name(r), "unknown") << i;
    EXPECT_STRNE(describe(r), "unknown") << i;
    for (int j = 0; j < i; ++j) {
      EXPECT_STRNE(name(r), name(static_cast<StateRejection>(j))) << i << " " << j;
      EXPECT_STRNE(describe(r), describe(static_cast<StateRejection>(j))) << i << " " << j;
    }
  }
  EXPECT_STREQ(name(static_cast<StateRejection>(kNumStateRejections)), "unknown");
  EXPECT_STREQ(describe(static_cast<StateRejection>(-1)), "unknown");
}

TEST(StateCheck, AllocatesNothing) {
  StateAcceptor a = Started();
  BalanceInput input;
  StateRejection why{};
  const char* reason = nullptr;
  lcmt_robot_state good = Standing(10), bad = Standing(11);
  bad.q[4] = std::nan("");
  testing::AllocationCounter counter;
  EXPECT_TRUE(a.Accept(good, &input, &why, &reason));
  EXPECT_FALSE(a.Accept(bad, &input, &why, &reason));
  EXPECT_EQ(counter.count(), 0);
}

}  // namespace
}  // namespace mbc
