// The ideal sensors of the Simbody world (Simulator::GetIdealSensors)
// against independent answers: free fall (no specific force, no ankle load),
// the gyro as the base rate in the IMU's own axes, the accelerometer as the
// finite differences of the IMU origin's velocity less gravity, and standing
// (the ankles carry the weight of everything above the feet, from the URDF's
// masses, and its momentum rate, from the truth's CoM velocity). Reading the
// sensors leaves the simulation bit for bit as it was.
#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <vector>

#include "mbc/simulator/simulator.h"

namespace mbc {
namespace sim {
namespace {

constexpr double kG = 9.81;

// Joint PD holding `q_ref` (as simulator_test's). The robot stands on it,
// swaying by about 0.1 m/s^2 (more damping, with the torque held over each
// 1 ms period, makes the light ankle and hip links unstable).
void HoldPosture(const RobotState& ref, const RobotState& s, double tau[kNumJoints]) {
  for (int i = 0; i < kNumJoints; ++i) {
    tau[i] = 500.0 * (ref.q[7 + i] - s.q[7 + i]) - 5.0 * s.v[6 + i];
  }
}

Eigen::Matrix3d BaseRotation(const RobotState& s) {
  return Eigen::Quaterniond(s.q[3], s.q[4], s.q[5], s.q[6]).normalized().toRotationMatrix();
}

/// URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d Rpy(const std::array<double, 3>& rpy) {
  return (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d V3(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

/// The IMU of `c` on the torso (the base body, whose frame is the torso link's).
struct Imu {
  Eigen::Matrix3d R_BI;
  Eigen::Vector3d p_BI;
  explicit Imu(const SensorConfig& c) : R_BI(Rpy(c.imu_rpy)), p_BI(V3(c.imu_xyz)) {}
  Eigen::Matrix3d R_WI(const RobotState& s) const { return BaseRotation(s) * R_BI; }
  /// Velocity of the IMU origin, world.
  Eigen::Vector3d v_WI(const RobotState& s) const {
    const Eigen::Vector3d v(s.v[0], s.v[1], s.v[2]), w(s.v[3], s.v[4], s.v[5]);
    return v + w.cross(BaseRotation(s) * p_BI);
  }
};

SimConfig MountedImu() {
  SimConfig c;
  c.sensors.imu_link = "torso";
  c.sensors.imu_xyz = {0.05, -0.03, 0.2};
  c.sensors.imu_rpy = {0.3, -0.2, 0.5};
  return c;
}

/// A state of the initial posture with the base turned and spinning and the joints moving.
void Spin(Simulator* sim) {
  RobotState s;
  sim->GetRobotState(&s);
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  s.q[3] = turn.w();
  s.q[4] = turn.x();
  s.q[5] = turn.y();
  s.q[6] = turn.z();
  std::array<double, kNv> v{};
  const double v_base[6] = {0.2, -0.1, 0.5, 0.4, -0.7, 1.1};
  for (int i = 0; i < 6; ++i) v[static_cast<std::size_t>(i)] = v_base[i];
  for (int j = 0; j < kNumJoints; ++j) v[static_cast<std::size_t>(6 + j)] = 0.3 - 0.05 * j;
  sim->SetRobotState(s.q, v);
}

TEST(SimulatorSensors, FreeFallAtRestReadsNoSpecificForceAndNoAnkleLoad) {
  SimConfig c = MountedImu();
  c.contact = false;
  Simulator sim(c);
  SensorReadings r;
  sim.GetIdealSensors(&r);
  // Every body falls at g with no joint torque and no velocity: nothing
  // pushes on anything.
  for (double x : r.accelerometer) EXPECT_NEAR(x, 0.0, 1e-9);
  for (double x : r.gyro) EXPECT_EQ(x, 0.0);
  for (const auto& w : r.ankle_wrench) {
    for (double x : w) EXPECT_NEAR(x, 0.0, 1e-9);
  }
}

TEST(SimulatorSensors, GyroAndEncodersReadTheStateInTheirOwnFrames) {
  SimConfig c = MountedImu();
  c.contact = false;
  c.gravity = false;
  Simulator sim(c);
  Spin(&sim);
  for (int k = 0; k < 20; ++k) {
    ASSERT_TRUE(sim.Step());
    RobotState s;
    sim.GetRobotState(&s);
    SensorReadings r;
    sim.GetIdealSensors(&r);
    EXPECT_EQ(r.time_s, s.time_s);
    const Eigen::Vector3d w_I =
        Imu(c.sensors).R_WI(s).transpose() * Eigen::Vector3d(s.v[3], s.v[4], s.v[5]);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.gyro[static_cast<std::size_t>(i)], w_I[i], 1e-12);
    for (int j = 0; j < kNumJoints; ++j) {
      EXPECT_EQ(r.joint_position[static_cast<std::size_t>(j)],
                s.q[static_cast<std::size_t>(7 + j)]);
      EXPECT_EQ(r.joint_velocity[static_cast<std::size_t>(j)],
                s.v[static_cast<std::size_t>(6 + j)]);
    }
  }
}

TEST(SimulatorSensors, AccelerometerIsTheImuAccelerationLessGravityInImuAxes) {
  SimConfig c = MountedImu();
  c.contact = false;
  c.integrator = IntegratorKind::kRungeKuttaMerson;
  c.accuracy = 1e-10;
  Simulator sim(c);
  Spin(&sim);
  const Imu imu(c.sensors);
  const double T = sim.control_period();
  std::vector<RobotState> states;
  std::vector<SensorReadings> readings;
  for (int k = 0; k < 40; ++k) {
    RobotState s;
    sim.GetRobotState(&s);
    SensorReadings r;
    sim.GetIdealSensors(&r);
    states.push_back(s);
    readings.push_back(r);
    ASSERT_TRUE(sim.Step());
  }
  double worst = 0.0, largest = 0.0;
  for (std::size_t k = 1; k + 1 < states.size(); ++k) {
    // Central differences: error T^2/6 times the jerk.
    const Eigen::Vector3d a_W = (imu.v_WI(states[k + 1]) - imu.v_WI(states[k - 1])) / (2 * T);
    const Eigen::Vector3d f_I =
        imu.R_WI(states[k]).transpose() * (a_W - Eigen::Vector3d(0, 0, -kG));
    const Eigen::Vector3d got = V3(readings[k].accelerometer);
    worst = std::max(worst, (got - f_I).norm());
    largest = std::max(largest,
                       (f_I - imu.R_WI(states[k]).transpose() * Eigen::Vector3d(0, 0, kG)).norm());
  }
  // The spinning robot's IMU accelerates by about |w|^2 r: not the free-fall zero.
  EXPECT_GT(largest, 0.1);
  EXPECT_LT(worst, 1e-4) << "largest IMU acceleration " << largest;
}

/// Mass of the URDF's links, and of the two feet (the links below the ankle
/// roll joints: l_foot, r_foot and their fixed soles), read with urdfdom.
void UrdfMasses(double* total, double* feet) {
  const urdf::ModelInterfaceSharedPtr model =
      urdf::parseURDFFile(std::string(MBC_MODELS_DIR) + "/biped.urdf");
  ASSERT_TRUE(model);
  *total = *feet = 0.0;
  for (const auto& [name, link] : model->links_) {
    if (!link->inertial) continue;
    *total += link->inertial->mass;
    const std::string parent = link->getParent() ? link->getParent()->name : "";
    if (name == "l_foot" || name == "r_foot" || parent == "l_foot" || parent == "r_foot") {
      *feet += link->inertial->mass;
    }
  }
}

TEST(SimulatorSensors, StandingTheAnklesCarryWhatIsAboveThemAndItsMomentumRate) {
  double total_mass = 0.0, feet_mass = 0.0;
  UrdfMasses(&total_mass, &feet_mass);
  ASSERT_NEAR(total_mass, 52.0, 1e-9);
  ASSERT_GT(feet_mass, 0.0);
  SimConfig c = MountedImu();
  Simulator sim(c);
  const Imu imu(c.sensors);
  RobotState ref, s;
  sim.GetRobotState(&ref);
  double tau[kNumJoints];
  // Settle on the joint PD for 2 s, then look at 0.3 s.
  const int settle = 2000, look = 300;
  std::vector<RobotState> states;
  std::vector<SensorReadings> readings;
  std::vector<SimTruth> truths;
  std::vector<std::array<double, 9>> R_WS[2];
  for (int k = 0; k < settle + look; ++k) {
    sim.GetRobotState(&s);
    if (k >= settle) {
      SensorReadings r;
      sim.GetIdealSensors(&r);
      SimTruth t;
      sim.GetTruth(&t);
      states.push_back(s);
      readings.push_back(r);
      truths.push_back(t);
      for (int f = 0; f < 2; ++f) {
        double p[3];
        std::array<double, 9> R;
        sim.SolePose(f, p, R.data());
        R_WS[f].push_back(R);
      }
    }
    HoldPosture(ref, s, tau);
    ASSERT_TRUE(sim.SetJointTorques(tau, kNumJoints));
    ASSERT_TRUE(sim.Step());
  }
  const double T = sim.control_period();
  const Eigen::Vector3d g_W(0, 0, -kG);
  double worst_accel = 0.0, worst_force = 0.0, largest_force_change = 0.0;
  for (std::size_t k = 1; k + 1 < states.size(); ++k) {
    // The accelerometer against central differences of the IMU velocity.
    const Eigen::Vector3d a_W = (imu.v_WI(states[k + 1]) - imu.v_WI(states[k - 1])) / (2 * T);
    const Eigen::Vector3d f_I = imu.R_WI(states[k]).transpose() * (a_W - g_W);
    worst_accel = std::max(worst_accel, (V3(readings[k].accelerometer) - f_I).norm());
    // The feet's forces on the legs in world axes (the foot frame has the
    // sole frame's orientation: the URDF's sole joints do not turn) carry
    // the bodies above the ankles: their weight and their momentum rate,
    // M a_com with the feet still on their plates.
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int f = 0; f < 2; ++f) {
      const Eigen::Matrix3d R =
          Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(R_WS[f][k].data());
      const auto& w = readings[k].ankle_wrench[static_cast<std::size_t>(f)];
      sum += R * Eigen::Vector3d(w[3], w[4], w[5]);
    }
    const Eigen::Vector3d a_com = (V3({truths[k + 1].com_velocity[0], truths[k + 1].com_velocity[1],
                                       truths[k + 1].com_velocity[2]}) -
                                   V3({truths[k - 1].com_velocity[0], truths[k - 1].com_velocity[1],
                                       truths[k - 1].com_velocity[2]})) /
                                  (2 * T);
    const Eigen::Vector3d expected = -(total_mass - feet_mass) * g_W + total_mass * a_com;
    worst_force = std::max(worst_force, (sum - expected).norm());
    largest_force_change =
        std::max(largest_force_change, (sum + (total_mass - feet_mass) * g_W).norm());
  }
  // The robot sways on the PD: what the ankles carry changes by about 2 N.
  EXPECT_GT(largest_force_change, 1.0);
  // The joint torques are held over each period and change at t_k, so the
  // acceleration jumps there and the central difference, which straddles the
  // jump, is off by about half of it: seen 1.4e-3 m/s^2 and 0.08 N (with the
  // integrator's accuracy at 1e-6 too: not integration error). Bounds
  // 3e-3 m/s^2 and 0.2 N, 4e-4 of the 490 N carried.
  EXPECT_LT(worst_accel, 3e-3);
  EXPECT_LT(worst_force, 0.2) << "weight above the ankles " << (total_mass - feet_mass) * kG;
}

TEST(SimulatorSensors, ReadingTheSensorsLeavesTheSimulationAsItWas) {
  SimConfig c;
  Simulator read(c), plain(c);
  RobotState ref, a, b;
  read.GetRobotState(&ref);
  double tau[kNumJoints];
  SensorReadings r;
  for (int k = 0; k < 300; ++k) {
    read.GetRobotState(&a);
    read.GetIdealSensors(&r);
    HoldPosture(ref, a, tau);
    ASSERT_TRUE(read.SetJointTorques(tau, kNumJoints));
    ASSERT_TRUE(read.Step());
    plain.GetRobotState(&b);
    HoldPosture(ref, b, tau);
    ASSERT_TRUE(plain.SetJointTorques(tau, kNumJoints));
    ASSERT_TRUE(plain.Step());
  }
  read.GetRobotState(&a);
  plain.GetRobotState(&b);
  EXPECT_EQ(std::memcmp(a.q.data(), b.q.data(), sizeof(double) * kNq), 0);
  EXPECT_EQ(std::memcmp(a.v.data(), b.v.data(), sizeof(double) * kNv), 0);
}

}  // namespace
}  // namespace sim
}  // namespace mbc
