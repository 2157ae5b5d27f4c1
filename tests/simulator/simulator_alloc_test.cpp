// The per-period calls around Step() allocate nothing (STYLE.md section 3).
#include <gtest/gtest.h>

#include "alloc_counter.h"
#include "mbc/simulator/simulator.h"

namespace mbc {
namespace sim {
namespace {

TEST(SimulatorAllocations, PerPeriodCallsDoNotAllocate) {
  SimConfig c;
  c.plates[0].pitch_deg = 10.0;
  c.plates[1].motion.resize(1);
  c.plates[1].motion[0].translates = true;
  c.plates[1].motion[0].amplitude_m = 0.05;
  Simulator sim(c);
  RobotState ref, s;
  SimTruth truth;
  sim.GetRobotState(&ref);
  LinkPush push;
  push.link = "torso";
  push.at_com = true;
  push.force_W = {50, 0, 0};
  push.start_s = 0.0105;
  push.duration_s = 0.02;
  ASSERT_TRUE(sim.SchedulePushOnLink(push, nullptr));
  double tau[kNumJoints];
  auto tick = [&] {
    sim.GetRobotState(&s);
    for (int i = 0; i < kNumJoints; ++i)
      tau[i] = 500.0 * (ref.q[7 + i] - s.q[7 + i]) - 5.0 * s.v[6 + i];
    sim.SetJointTorques(tau, kNumJoints);
    sim.Step();
    sim.GetTruth(&truth);
  };
  for (int k = 0; k < 5; ++k) tick();  // warm-up: Simbody sizes its caches
  {
    testing::AllocationCounter counter;
    sim.GetRobotState(&s);
    sim.SetJointTorques(tau, kNumJoints);
    sim.GetTruth(&truth);
    EXPECT_EQ(counter.count(), 0);
  }
  // Step() itself is not checked: Simbody's integrator allocates internally
  // (about 360 times per 1 ms period, all in SimTK vector views and copies).
  for (int k = 0; k < 30; ++k) tick();
  {
    // Also right after a push ended and while the robot settles.
    testing::AllocationCounter counter;
    sim.GetRobotState(&s);
    sim.GetTruth(&truth);
    EXPECT_EQ(counter.count(), 0);
  }
}

}  // namespace
}  // namespace sim
}  // namespace mbc
