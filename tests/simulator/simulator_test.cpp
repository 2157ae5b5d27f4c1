// The biped system: conservation laws, push impulses, falling, determinism,
// initial posture, input checks.
#include "mbc/simulator/simulator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

namespace mbc {
namespace sim {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

double Norm3(const double* v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

// Joint PD holding `q_ref` (the responder used in benchmarks and the LCM test).
void HoldPosture(const RobotState& ref, const RobotState& s, double tau[kNumJoints]) {
  for (int i = 0; i < kNumJoints; ++i) {
    tau[i] = 500.0 * (ref.q[7 + i] - s.q[7 + i]) - 5.0 * s.v[6 + i];
  }
}

TEST(Simulator, ModelFromUrdf) {
  Simulator sim(SimConfig{});
  ASSERT_EQ(sim.joint_names().size(), 12u);
  EXPECT_EQ(sim.joint_names()[0], "l_hip_yaw");
  EXPECT_EQ(sim.joint_names()[3], "l_knee");
  EXPECT_EQ(sim.joint_names()[6], "r_hip_yaw");
  EXPECT_EQ(sim.joint_names()[11], "r_ankle_roll");
  EXPECT_EQ(sim.body_names()[0], "torso");
  EXPECT_EQ(sim.FindBody("head"), 0);
  EXPECT_EQ(sim.FindBody("l_sole"), sim.FindBody("l_foot"));
  EXPECT_EQ(sim.FindBody("nothing"), -1);
  // Torso, head and arms lumped: (24 * 0.2 + 4 * 0.57 + 2 * 3 * 0.15) / 34.
  EXPECT_NEAR(sim.BodyCom(0)[2], 7.98 / 34.0, 1e-12);
  EXPECT_DOUBLE_EQ(sim.effort_limits()[3], 200.0);
  // Total mass from the momentum of a uniform translation.
  RobotState s;
  sim.GetRobotState(&s);
  std::array<double, kNv> v{};
  v[0] = 1.0;
  sim.SetRobotState(s.q, v);
  SimTruth t;
  sim.GetTruth(&t);
  EXPECT_NEAR(t.momentum[3], 52.0, 1e-9);
}

TEST(Simulator, FreeFlightConservesEnergyAndMomentum) {
  SimConfig c;
  c.gravity = false;
  c.contact = false;
  c.joint_damping = false;
  c.joint_stops = false;  // a stop dissipates when struck (its Hunt-Crossley term)
  c.integrator = IntegratorKind::kRungeKuttaMerson;
  c.accuracy = 1e-9;
  Simulator sim(c);
  RobotState s;
  sim.GetRobotState(&s);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::array<double, kNv> v{};
  for (int i = 0; i < kNv; ++i) v[i] = (i < 6 ? 0.5 : 2.0) * u(rng);
  sim.SetRobotState(s.q, v);
  SimTruth t0, t1;
  sim.GetTruth(&t0);
  const double zero[kNumJoints] = {};
  ASSERT_TRUE(sim.SetJointTorques(zero, kNumJoints));
  while (sim.time() < 1.0 - 1e-9) ASSERT_TRUE(sim.Step());
  sim.GetTruth(&t1);
  EXPECT_NEAR(t1.energy, t0.energy, 1e-6 * std::abs(t0.energy));
  const double h0 = std::sqrt(Norm3(t0.momentum) * Norm3(t0.momentum) +
                              Norm3(t0.momentum + 3) * Norm3(t0.momentum + 3));
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(t1.momentum[i], t0.momentum[i], 1e-6 * h0) << i;
  // The joints moved: this was not a trivial rigid motion.
  RobotState s1;
  sim.GetRobotState(&s1);
  EXPECT_GT(std::abs(s1.q[10] - s.q[10]), 0.1);
}

// The URDF's position limits are stops: a knee pressed against its lower
// limit (0) by half its effort limit (200 N m) comes to rest where the stop's
// stiffness, the effort limit over 0.05 rad, balances it, 0.025 rad past the
// limit; without the stops it swings on far past. In free flight, at rest:
// the robot's momentum stays zero, so at relative rest it is at rest.
TEST(Simulator, AJointStopsAtItsLimitWhereTheStopBalancesItsTorque) {
  for (bool stops : {true, false}) {
    SCOPED_TRACE(stops ? "stops" : "no stops");
    SimConfig c;
    c.gravity = false;
    c.contact = false;
    c.joint_stops = stops;
    Simulator sim(c);
    double tau[kNumJoints] = {};
    tau[3] = -100.0;  // l_knee, towards its lower limit
    ASSERT_TRUE(sim.SetJointTorques(tau, kNumJoints));
    double q_min = 1e9;
    while (sim.time() < 3.0 - 1e-9) {
      ASSERT_TRUE(sim.Step());
      RobotState s;
      sim.GetRobotState(&s);
      q_min = std::min(q_min, s.q[7 + 3]);
    }
    RobotState s;
    sim.GetRobotState(&s);
    if (stops) {
      EXPECT_NEAR(s.q[7 + 3], -100.0 / (200.0 / 0.05), 1e-4);
      EXPECT_NEAR(s.v[6 + 3], 0.0, 1e-3);
      EXPECT_GT(q_min, -0.1);  // the stop's overshoot while it brakes the knee
    } else {
      EXPECT_LT(q_min, -0.5);
    }
  }
}

// A push on the floating robot changes its linear momentum by F dt, and its
// angular momentum about the CoM by the integral of (p - com) x F.
void CheckPushImpulse(double period) {
  SimConfig c;
  c.gravity = false;
  c.contact = false;
  c.control_period_s = period;
  Simulator sim(c);
  LinkPush push;
  push.link = "torso";
  push.at_com = true;
  push.force_W = {120.0, -30.0, 45.0};
  push.start_s = 0.0105;
  push.duration_s = 0.0503;
  std::string why;
  ASSERT_TRUE(sim.SchedulePushOnLink(push, &why)) << why;
  const double zero[kNumJoints] = {};
  sim.SetJointTorques(zero, kNumJoints);
  bool seen = false;
  while (sim.time() < 0.1) {
    sim.Step();
    SimTruth t;
    sim.GetTruth(&t);
    if (t.push_force[0] != 0.0) {
      seen = true;
      EXPECT_DOUBLE_EQ(t.push_force[0], 120.0);
    }
  }
  ASSERT_TRUE(seen);
  SimTruth t;
  sim.GetTruth(&t);
  for (int i = 0; i < 3; ++i) {
    const double expected = push.force_W[i] * push.duration_s;
    EXPECT_NEAR(t.momentum[3 + i], expected, 0.01 * std::abs(expected)) << "axis " << i;
  }
  // Pushed at the CoM of the trunk (not of the robot): some angular momentum.
  EXPECT_GT(Norm3(t.momentum), 1e-3);
}

TEST(Simulator, PushImpulseIndependentOfControlPeriod1ms) { CheckPushImpulse(0.001); }
TEST(Simulator, PushImpulseIndependentOfControlPeriod3ms) { CheckPushImpulse(0.003); }

// p_W = R(q) p_B + o for the base pose in q (w x y z quaternion).
std::array<double, 3> BaseToWorld(const RobotState& s, const std::array<double, 3>& p_B) {
  const double w = s.q[3], x = s.q[4], y = s.q[5], z = s.q[6];
  const double R[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                          {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                          {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
  std::array<double, 3> p_W{};
  for (int i = 0; i < 3; ++i) {
    p_W[i] = s.q[i];
    for (int j = 0; j < 3; ++j) p_W[i] += R[i][j] * p_B[j];
  }
  return p_W;
}

// The inverse of BaseToWorld: p_B = R^T (p_W - o).
std::array<double, 3> WorldToBase(const RobotState& s, const std::array<double, 3>& p_W) {
  std::array<double, 3> p_B{};
  for (int j = 0; j < 3; ++j) {
    std::array<double, 3> e{};
    e[j] = 1.0;
    const std::array<double, 3> col = BaseToWorld(s, e);  // o + R e_j
    for (int i = 0; i < 3; ++i) p_B[j] += (col[i] - s.q[i]) * (p_W[i] - s.q[i]);
  }
  return p_B;
}

// A push on the floating robot, at rest and without gravity, changes its
// angular momentum about the CoM at the rate (p - c) x F (Euler's second law
// about the CoM). `com` is the robot's CoM: no moment, k stays zero to first
// order. `torso` (the trunk's lumped CoM) is r = p - c above it: k = r x F dt
// over a short push dt.
TEST(Simulator, PushAtTheRobotsComHasNoMomentAboutItTheTorsosHasRCrossF) {
  const double dt = 0.001;
  const std::array<double, 3> force = {120.0, -30.0, 45.0};
  auto pushed = [&](const std::string& link, SimTruth* before, SimTruth* after) {
    SimConfig c;
    c.gravity = false;
    c.contact = false;
    c.control_period_s = dt;
    Simulator sim(c);
    LinkPush push;
    push.link = link;
    push.at_com = true;
    push.force_W = force;
    push.start_s = 0.0;
    push.duration_s = dt;
    std::string why;
    EXPECT_TRUE(sim.SchedulePushOnLink(push, &why)) << why;
    const double zero[kNumJoints] = {};
    sim.SetJointTorques(zero, kNumJoints);
    sim.GetTruth(before);
    EXPECT_TRUE(sim.Step());
    sim.GetTruth(after);
  };
  SimTruth com0, com1, torso0, torso1;
  pushed("com", &com0, &com1);
  pushed("torso", &torso0, &torso1);
  // Both act from the start with the whole force; `com` at the robot's CoM.
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(com0.push_force[i], force[i]);
    EXPECT_EQ(torso0.push_force[i], force[i]);
    EXPECT_NEAR(com0.push_point[i], com0.com[i], 1e-12) << i;
  }
  // The trunk's CoM, where `torso` pushes, is about 0.24 m above the robot's.
  double r[3];
  for (int i = 0; i < 3; ++i) r[i] = torso0.push_point[i] - torso0.com[i];
  EXPECT_NEAR(r[1], 0.0, 1e-9);  // the robot is symmetric about its x-z plane
  EXPECT_GT(r[2], 0.2);
  EXPECT_LT(r[2], 0.25);
  const double k_expected[3] = {(r[1] * force[2] - r[2] * force[1]) * dt,
                                (r[2] * force[0] - r[0] * force[2]) * dt,
                                (r[0] * force[1] - r[1] * force[0]) * dt};
  const double k_scale = Norm3(k_expected);
  EXPECT_GT(k_scale, 0.02);  // 0.24 m x 125 N x 1 ms
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(torso1.momentum[i], k_expected[i], 1e-3 * k_scale) << "axis " << i;
    // At the robot's CoM: nothing but the second-order drift of the point.
    EXPECT_NEAR(com1.momentum[i], 0.0, 1e-4 * k_scale) << "axis " << i;
  }
  // The linear impulse is the same F dt for both.
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(com1.momentum[3 + i], force[i] * dt, 1e-9 * Norm3(force.data()));
    EXPECT_NEAR(torso1.momentum[3 + i], force[i] * dt, 1e-9 * Norm3(force.data()));
  }
}

// `com` is the CoM at the push's start as a material point: while the push
// lasts it moves with the trunk (the body that holds it), not with the CoM.
TEST(Simulator, PushAtComIsTheStartsComCarriedByTheTrunk) {
  SimConfig c;
  c.gravity = false;
  c.contact = false;
  Simulator sim(c);
  RobotState s0;
  sim.GetRobotState(&s0);
  std::array<double, kNv> v{};
  v[3] = 2.0;  // spinning about x: the trunk turns, the CoM does not follow a trunk point
  v[8] = 5.0;  // and a hip swings its leg: the CoM moves against the trunk
  sim.SetRobotState(s0.q, v);
  const double zero[kNumJoints] = {};
  sim.SetJointTorques(zero, kNumJoints);
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(sim.Step());
  LinkPush push;
  push.link = "com";
  push.force_W = {0.0, 40.0, 0.0};
  push.start_s = 0.0203;  // between two control periods
  push.duration_s = 0.1;
  std::string why;
  ASSERT_TRUE(sim.SchedulePushOnLink(push, &why)) << why;
  for (int k = 0; k < 20; ++k) ASSERT_TRUE(sim.Step());
  // At 0.0203 s the CoM was where the push point is; recover that point from
  // the truth of the first period the push acts in.
  SimTruth t;
  RobotState s;
  sim.GetTruth(&t);
  sim.GetRobotState(&s);
  ASSERT_EQ(t.push_force[1], 40.0);
  const std::array<double, 3> p_T =
      WorldToBase(s, {t.push_point[0], t.push_point[1], t.push_point[2]});
  for (int k = 0; k < 50; ++k) {
    ASSERT_TRUE(sim.Step());
    sim.GetTruth(&t);
    sim.GetRobotState(&s);
    const std::array<double, 3> p_W = BaseToWorld(s, p_T);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(t.push_point[i], p_W[i], 1e-9) << k << " " << i;
  }
  // The CoM itself has moved away from that trunk point.
  double d[3];
  for (int i = 0; i < 3; ++i) d[i] = t.push_point[i] - t.com[i];
  EXPECT_GT(Norm3(d), 0.003);
}

// The push point of `com`, replayed: the CoM of the state at the push's
// start, whatever period that start falls in.
TEST(Simulator, PushAtComStartsAtTheCoMOfThatInstant) {
  SimConfig c;
  c.gravity = false;
  c.contact = false;
  Simulator a(c), b(c);
  RobotState s0;
  a.GetRobotState(&s0);
  std::array<double, kNv> v{};
  v[0] = 0.5;
  v[4] = 1.0;
  a.SetRobotState(s0.q, v);
  b.SetRobotState(s0.q, v);
  const double zero[kNumJoints] = {};
  a.SetJointTorques(zero, kNumJoints);
  b.SetJointTorques(zero, kNumJoints);
  LinkPush push;
  push.link = "com";
  push.force_W = {10.0, 0.0, 0.0};
  push.start_s = 0.005;
  push.duration_s = 0.05;
  ASSERT_TRUE(a.SchedulePushOnLink(push, nullptr));
  // b: the same motion, pushed from t = 0.005 s on, scheduled then.
  for (int k = 0; k < 5; ++k) {
    ASSERT_TRUE(a.Step());
    ASSERT_TRUE(b.Step());
  }
  SimTruth ta, tb;
  a.GetTruth(&ta);
  b.GetTruth(&tb);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(ta.push_point[i], tb.com[i], 1e-12) << i;
  push.start_s = -1.0;  // now
  ASSERT_TRUE(b.SchedulePushOnLink(push, nullptr));
  b.GetTruth(&tb);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(ta.push_point[i], tb.push_point[i]) << i;
}

TEST(Simulator, ZeroTorqueFallsAndReportsNonSoleContact) {
  Simulator sim(SimConfig{});
  const double zero[kNumJoints] = {};
  sim.SetJointTorques(zero, kNumJoints);
  bool other = false;
  std::string link;
  double min_height = 1e9;
  for (int k = 0; k < 3000 && !other; ++k) {
    ASSERT_TRUE(sim.Step());
    SimTruth t;
    sim.GetTruth(&t);
    if (k == 20) {
      RobotState s;
      sim.GetRobotState(&s);
      EXPECT_TRUE(s.foot_contact[0] && s.foot_contact[1]);
      EXPECT_TRUE(t.foot_loaded[0] && t.foot_loaded[1]);
    }
    min_height = std::min(min_height, t.trunk_height);
    if (t.other_contact) {
      other = true;
      ASSERT_GE(t.other_contact_link, 0);
      link = sim.link_names().at(t.other_contact_link);
    }
  }
  EXPECT_TRUE(other);
  EXPECT_NE(link, "l_sole");
  EXPECT_NE(link, "r_sole");
  EXPECT_LT(min_height, 0.7 * sim.initial_trunk_height());
}

TEST(Simulator, LockstepRunsAreBitIdentical) {
  SimConfig c;
  c.plates[0].pitch_deg = 10.0;
  c.plates[1].motion.resize(1);
  c.plates[1].motion[0].translates = true;
  c.plates[1].motion[0].amplitude_m = 0.05;
  c.plates[1].motion[0].period_s = 1.0;
  auto run = [&](std::vector<double>* stream) {
    Simulator sim(c);
    LinkPush push;
    push.link = "torso";
    push.at_com = true;
    push.force_W = {60.0, 20.0, 0.0};
    push.start_s = 0.1003;
    push.duration_s = 0.05;
    sim.SchedulePushOnLink(push, nullptr);
    RobotState ref, s;
    sim.GetRobotState(&ref);
    for (int k = 0; k < 300; ++k) {
      sim.GetRobotState(&s);
      double tau[kNumJoints];
      HoldPosture(ref, s, tau);
      sim.SetJointTorques(tau, kNumJoints);
      sim.Step();
      stream->insert(stream->end(), s.q.begin(), s.q.end());
      stream->insert(stream->end(), s.v.begin(), s.v.end());
    }
  };
  std::vector<double> a, b;
  run(&a);
  run(&b);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
}

struct PostureCase {
  const char* name;
  Stance stance;
  double roll[2];
  double pitch[2];
};

class InitialPosture : public ::testing::TestWithParam<PostureCase> {};

TEST_P(InitialPosture, SolesFlatOnPlatesAndComOverSupport) {
  const PostureCase& pc = GetParam();
  SimConfig c;
  c.stance = pc.stance;
  for (int f = 0; f < 2; ++f) {
    c.plates[f].roll_deg = pc.roll[f];
    c.plates[f].pitch_deg = pc.pitch[f];
  }
  Simulator sim(c);
  RobotState s;
  sim.GetRobotState(&s);
  for (int i = 0; i < kNv; ++i) EXPECT_EQ(s.v[i], 0.0);  // at rest
  const bool loaded[2] = {pc.stance != Stance::kRight, pc.stance != Stance::kLeft};
  double support[2] = {0, 0};
  int n = 0;
  for (int f = 0; f < 2; ++f) {
    double p_S[3], R_S[9], p_P[3], R_P[9];
    sim.SolePose(f, p_S, R_S);
    sim.PlatePose(f, p_P, R_P);
    // Sole normal (z column) against plate normal.
    const double dot = R_S[2] * R_P[2] + R_S[5] * R_P[5] + R_S[8] * R_P[8];
    EXPECT_GT(dot, std::cos(1e-6)) << "foot " << f;
    // Height of the sole origin above the plate plane.
    const double h =
        (p_S[0] - p_P[0]) * R_P[2] + (p_S[1] - p_P[1]) * R_P[5] + (p_S[2] - p_P[2]) * R_P[8];
    if (loaded[f]) {
      EXPECT_NEAR(h, 0.0, 1e-9) << "foot " << f;
      EXPECT_LT(std::abs(sim.SolePenetration(f)), 1e-9);
      support[0] += p_S[0];
      support[1] += p_S[1];
      ++n;
    } else {
      EXPECT_NEAR(h, 0.04, 1e-9) << "lifted foot " << f;
    }
  }
  SimTruth t;
  sim.GetTruth(&t);
  EXPECT_NEAR(t.com[0], support[0] / n, 1e-9);
  EXPECT_NEAR(t.com[1], support[1] / n, 1e-9);
  // Legs bent, trunk upright.
  EXPECT_GT(s.q[7 + 3], 0.2);
  EXPECT_GT(s.q[7 + 9], 0.2);
  EXPECT_NEAR(std::abs(s.q[3]), 1.0, 1e-9);
  // Held by joint PD, the robot stands: the soles sink < 2 mm, no other contact.
  RobotState ref = s;
  for (int k = 0; k < 500; ++k) {
    sim.GetRobotState(&s);
    double tau[kNumJoints];
    HoldPosture(ref, s, tau);
    sim.SetJointTorques(tau, kNumJoints);
    ASSERT_TRUE(sim.Step());
    if (k == 50) {
      // Settled into the contact; the lifted foot is still in the air.
      sim.GetTruth(&t);
      for (int f = 0; f < 2; ++f) EXPECT_EQ(t.foot_loaded[f], loaded[f]) << "foot " << f;
    }
  }
  sim.GetTruth(&t);
  EXPECT_FALSE(t.other_contact);
  for (int f = 0; f < 2; ++f) {
    if (loaded[f]) {
      EXPECT_LT(sim.SolePenetration(f), 2e-3) << "foot " << f;
      EXPECT_GT(sim.SolePenetration(f), 0.0) << "foot " << f;
      EXPECT_TRUE(t.foot_loaded[f]);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Plates, InitialPosture,
    ::testing::Values(PostureCase{"flat", Stance::kDouble, {0, 0}, {0, 0}},
                      PostureCase{"pitched", Stance::kDouble, {0, 0}, {10, -10}},
                      PostureCase{"rolled", Stance::kDouble, {10, -10}, {0, 0}},
                      PostureCase{"mixed", Stance::kDouble, {-10, 5}, {10, -5}},
                      PostureCase{"left", Stance::kLeft, {0, 0}, {0, 0}},
                      PostureCase{"right_pitched", Stance::kRight, {0, 0}, {-10, 10}}),
    [](const ::testing::TestParamInfo<PostureCase>& p) { return p.param.name; });

TEST(Simulator, MovingPlatesScenarioStartsAtRestOnPlateCentres) {
  const Scenario sc = LoadScenario(std::string(MBC_CONFIG_DIR) + "/scenarios/moving-plates.yaml");
  Simulator sim(ConfigFromScenario(sc));
  SimTruth t;
  sim.GetTruth(&t);
  for (int f = 0; f < 2; ++f) {
    double p_S[3], R_S[9], p_P[3], R_P[9];
    sim.SolePose(f, p_S, R_S);
    sim.PlatePose(f, p_P, R_P);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(p_S[i], p_P[i], 1e-9) << "foot " << f;
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(R_S[i], R_P[i], 1e-9) << "foot " << f;
    // Phase 90 deg: the plate starts at rest.
    EXPECT_LT(Norm3(t.plate_velocity[f]), 1e-12);
  }
  // The motion is centred on the nominal stance: at rest the plates start
  // A = 0.5 m forward along their own x axes, the left (pitched +10 deg) one
  // A sin(10 deg) below the ground, the right one as much above.
  const double s10 = std::sin(10.0 * kPi / 180.0);
  EXPECT_NEAR(t.plate_position[0][2], -0.5 * s10, 1e-9);
  EXPECT_NEAR(t.plate_position[1][2], 0.5 * s10, 1e-9);
  EXPECT_NEAR(t.plate_position[0][0], t.plate_position[1][0], 1e-9);
  // The lower (left) leg bends its knee by the initial knee angle, the higher
  // one more; neither bends backwards.
  {
    RobotState s0;
    sim.GetRobotState(&s0);
    const double knee_left = s0.q[7 + 3], knee_right = s0.q[7 + 6 + 3];
    EXPECT_NEAR(knee_left, ConfigFromScenario(sc).initial_knee_rad, 1e-6);
    EXPECT_GT(knee_right, knee_left + 0.3);
  }
  // Pitched +10 and -10 deg about y.
  EXPECT_NEAR(t.plate_quaternion[0][2], std::sin(0.5 * 10.0 * kPi / 180.0), 1e-12);
  EXPECT_NEAR(t.plate_quaternion[1][2], -std::sin(0.5 * 10.0 * kPi / 180.0), 1e-12);
  // After 0.5 s each plate has moved A (cos(w t) - 1) along its own x axis.
  RobotState ref, s;
  sim.GetRobotState(&ref);
  for (int k = 0; k < 500; ++k) {
    sim.GetRobotState(&s);
    double tau[kNumJoints];
    HoldPosture(ref, s, tau);
    sim.SetJointTorques(tau, kNumJoints);
    ASSERT_TRUE(sim.Step());
  }
  SimTruth t1;
  sim.GetTruth(&t1);
  const double moved = 0.5 * (std::cos(2 * kPi * 0.5 / 5.0) - 1.0);
  const double c10 = std::cos(10.0 * kPi / 180.0);
  EXPECT_NEAR(t1.plate_position[0][0] - t.plate_position[0][0], moved * c10, 1e-9);
  EXPECT_NEAR(t1.plate_position[1][0] - t.plate_position[1][0], moved * c10, 1e-9);
  EXPECT_FALSE(t1.other_contact);
}

// A plate's spatial velocity at t by the formula of docs/scenarios.md
// (R_WP = R_WP0 Ry(pitch(t)) Rx(roll(t)), p_WP = p_W0 + R_WP0 d_P(t)):
// angular velocity w_W, and the velocity v_W of the plate's origin.
void PlateVelocityFormula(const PlateSpec& plate, double t, double w_W[3], double v_W[3]) {
  double pitch = 0.0, pitch_rate = 0.0, roll_rate = 0.0;
  double d_rate[3] = {0.0, 0.0, 0.0};
  for (const PlateMotion& m : plate.motion) {
    const double w = 2 * kPi / m.period_s, x = w * t + m.phase_deg * kPi / 180;
    pitch += m.pitch_amplitude_deg * kPi / 180 * std::sin(x);
    pitch_rate += m.pitch_amplitude_deg * kPi / 180 * w * std::cos(x);
    roll_rate += m.roll_amplitude_deg * kPi / 180 * w * std::cos(x);
    for (int i = 0; i < 3; ++i) {
      if (m.translates) d_rate[i] += m.amplitude_m * w * std::cos(x) * m.axis[i];
    }
  }
  // In the mean frame: pitch_rate about y, plus roll_rate about Ry(pitch) x.
  const double w_P[3] = {roll_rate * std::cos(pitch), pitch_rate, -roll_rate * std::sin(pitch)};
  // R_WP0 = Ry(b) Rx(a).
  const double a = plate.roll_deg * kPi / 180, b = plate.pitch_deg * kPi / 180;
  auto to_world = [&](const double u[3], double out[3]) {
    const double r[3] = {u[0], std::cos(a) * u[1] - std::sin(a) * u[2],
                         std::sin(a) * u[1] + std::cos(a) * u[2]};
    out[0] = std::cos(b) * r[0] + std::sin(b) * r[2];
    out[1] = r[1];
    out[2] = -std::sin(b) * r[0] + std::cos(b) * r[2];
  };
  to_world(w_P, w_W);
  to_world(d_rate, v_W);
}

SimConfig RockingPlatesConfig(Stance stance) {
  SimConfig c;
  c.stance = stance;
  c.initial = InitialState::kWithSupports;
  PlateSpec& left = c.plates[0];
  left.roll_deg = 4.0;
  left.pitch_deg = 8.0;
  left.motion.resize(2);
  left.motion[0].translates = true;
  left.motion[0].axis = {1.0, 0.0, 0.0};
  left.motion[0].amplitude_m = 0.1;
  left.motion[0].pitch_amplitude_deg = 5.0;
  left.motion[0].period_s = 2.0;
  left.motion[1].roll_amplitude_deg = 3.0;
  left.motion[1].period_s = 1.5;
  left.motion[1].phase_deg = 20.0;
  PlateSpec& right = c.plates[1];  // one translation: the Slider
  right.pitch_deg = -6.0;
  right.motion.resize(1);
  right.motion[0].translates = true;
  right.motion[0].axis = {0.0, 0.0, 1.0};
  right.motion[0].amplitude_m = 0.05;
  right.motion[0].period_s = 1.0;
  return c;
}

TEST(Simulator, WithSupportsTheSolesStartMovingWithTheirPlates) {
  for (Stance stance : {Stance::kDouble, Stance::kLeft}) {
    const SimConfig c = RockingPlatesConfig(stance);
    Simulator sim(c);
    SimTruth truth;
    sim.GetTruth(&truth);
    for (int f = 0; f < 2; ++f) {
      double w_P[3], v_P[3];
      PlateVelocityFormula(c.plates[f], 0.0, w_P, v_P);
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(truth.plate_velocity[f][i], v_P[i], 1e-9);
      double p_S[3], R_S[9], p_P[3], R_P[9], w_S[3], v_S[3];
      sim.SolePose(f, p_S, R_S);
      sim.PlatePose(f, p_P, R_P);
      sim.SoleVelocity(f, w_S, v_S);
      // The plate's velocity at the sole origin: v_P + w_P x (p_S - p_P).
      const double r[3] = {p_S[0] - p_P[0], p_S[1] - p_P[1], p_S[2] - p_P[2]};
      const double v_at_sole[3] = {v_P[0] + w_P[1] * r[2] - w_P[2] * r[1],
                                   v_P[1] + w_P[2] * r[0] - w_P[0] * r[2],
                                   v_P[2] + w_P[0] * r[1] - w_P[1] * r[0]};
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(w_S[i], w_P[i], 1e-9) << ToString(stance) << " foot " << f;
        EXPECT_NEAR(v_S[i], v_at_sole[i], 1e-9) << ToString(stance) << " foot " << f;
      }
      EXPECT_GT(Norm3(w_P) + Norm3(v_P), 0.05) << "the plates must be moving at t = 0";
    }
    // The momentum the controller asks for: k = 0, the CoM moving with the
    // mean velocity of the loaded soles.
    double v_support[3] = {0, 0, 0};
    const int loaded = stance == Stance::kDouble ? 2 : 1;
    for (int f = 0; f < loaded; ++f) {
      double w_S[3], v_S[3];
      sim.SoleVelocity(f, w_S, v_S);
      for (int i = 0; i < 3; ++i) v_support[i] += v_S[i] / loaded;
    }
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(truth.momentum[i], 0.0, 1e-9) << ToString(stance);
      EXPECT_NEAR(truth.com_velocity[i], v_support[i], 1e-9) << ToString(stance);
    }
    EXPECT_GT(Norm3(v_support), 0.01);
  }
}

TEST(Simulator, WithSupportsOnPlatesMovingAsOneTheRobotMovesRigidly) {
  SimConfig c;
  c.initial = InitialState::kWithSupports;
  for (PlateSpec& p : c.plates) {
    p.motion.resize(1);
    p.motion[0].translates = true;
    p.motion[0].axis = {0.6, 0.0, 0.8};
    p.motion[0].amplitude_m = 0.1;
    p.motion[0].period_s = 2.0;
  }
  Simulator sim(c);
  RobotState s;
  sim.GetRobotState(&s);
  const double v = 0.1 * 2 * kPi / 2.0;
  EXPECT_NEAR(s.v[0], 0.6 * v, 1e-12);
  EXPECT_NEAR(s.v[1], 0.0, 1e-12);
  EXPECT_NEAR(s.v[2], 0.8 * v, 1e-12);
  for (int i = 3; i < kNv; ++i) EXPECT_NEAR(s.v[i], 0.0, 1e-12) << i;
  // The default starts at rest whatever the plates do.
  c.initial = InitialState::kAtRest;
  Simulator rest(c);
  rest.GetRobotState(&s);
  for (int i = 0; i < kNv; ++i) EXPECT_EQ(s.v[i], 0.0) << i;
}

TEST(Simulator, BadInputIsRejected) {
  Simulator sim(SimConfig{});
  std::string why;
  LinkPush push;
  push.link = "tail";
  push.force_W = {1, 0, 0};
  push.duration_s = 0.1;
  EXPECT_FALSE(sim.SchedulePushOnLink(push, &why));
  EXPECT_THAT(why, HasSubstr("unknown body 'tail'"));
  push.link = "torso";
  push.force_W = {std::nan(""), 0, 0};
  EXPECT_FALSE(sim.SchedulePushOnLink(push, &why));
  EXPECT_THAT(why, HasSubstr("not finite"));
  push.force_W = {1, 0, 0};
  push.duration_s = 0.0;
  EXPECT_FALSE(sim.SchedulePushOnLink(push, &why));
  EXPECT_THAT(why, HasSubstr("duration"));
  push.duration_s = 0.1;
  push.start_s = std::nan("");
  EXPECT_FALSE(sim.SchedulePushOnLink(push, &why));
  EXPECT_THAT(why, HasSubstr("start time is not finite"));
  push.start_s = 0;
  push.force_W = {0, 2e4, 0};
  EXPECT_FALSE(sim.SchedulePushOnLink(push, &why));
  EXPECT_THAT(why, HasSubstr("force beyond 10 kN"));
  push.force_W = {1, 0, 0};
  push.point_L = {0, 0, 50};
  EXPECT_FALSE(sim.SchedulePushOnLink(push, &why));
  EXPECT_THAT(why, HasSubstr("point more than 2 m"));
  push.point_L = {0, 0, 0};
  push.duration_s = 100;
  EXPECT_FALSE(sim.SchedulePushOnLink(push, &why));
  EXPECT_THAT(why, HasSubstr("longer than 60 s"));
  push.duration_s = 0.1;
  EXPECT_TRUE(sim.SchedulePushOnLink(push, &why)) << why;
  // At the robot's CoM there is no other point to give.
  push.link = "com";
  push.point_L = {0, 0, 0.1};
  EXPECT_FALSE(sim.SchedulePushOnLink(push, &why));
  EXPECT_THAT(why, HasSubstr("a point with body com"));
  push.point_L = {0, 0, 0};
  EXPECT_TRUE(sim.SchedulePushOnLink(push, &why)) << why;

  // A NaN command is refused and the previous torques stay: the run equals
  // one that never saw it.
  Simulator a(SimConfig{}), b(SimConfig{});
  double tau[kNumJoints] = {};
  tau[3] = 5.0;
  ASSERT_TRUE(a.SetJointTorques(tau, kNumJoints));
  ASSERT_TRUE(b.SetJointTorques(tau, kNumJoints));
  double bad[kNumJoints] = {};
  bad[2] = std::nan("");
  EXPECT_FALSE(a.SetJointTorques(bad, kNumJoints));
  bad[2] = INFINITY;
  EXPECT_FALSE(a.SetJointTorques(bad, kNumJoints));
  EXPECT_FALSE(a.SetJointTorques(tau, 11));
  EXPECT_FALSE(a.SetJointTorques(nullptr, kNumJoints));
  for (int k = 0; k < 20; ++k) {
    a.Step();
    b.Step();
  }
  RobotState sa, sb;
  a.GetRobotState(&sa);
  b.GetRobotState(&sb);
  EXPECT_EQ(std::memcmp(sa.q.data(), sb.q.data(), sizeof(double) * kNq), 0);
}

TEST(Simulator, AMissingRobotFileFailsAtStartUp) {
  SimConfig c;
  c.robot_file = "/nonexistent/robot.yaml";
  try {
    Simulator{c};
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/robot.yaml: cannot open robot file"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace sim
}  // namespace mbc
