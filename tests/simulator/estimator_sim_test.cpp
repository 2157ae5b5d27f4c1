// The state estimator (controller/estimator) on the Simbody simulator's
// sensors: a robot standing on a joint PD sways by itself, mbc-sim's sensor
// readings (Simulator::GetIdealSensors, then the noise of a preset of
// config/sensors.yaml) go in, and the estimate is graded against the
// simulator's own state. This checks the two sides' conventions (IMU frame,
// specific force, the ankle wrench's frame and sign, joint order) against
// each other, and the filter on contacts that are not the ideal fixed points
// of the estimator's own tests.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>

#include "mbc/controller/se3.h"
#include "mbc/estimator/estimator.h"
#include "mbc/simulator/sensors.h"
#include "mbc/simulator/simulator.h"

namespace mbc {
namespace {

struct Errors {
  double rotation = 0, tilt = 0, position = 0, velocity = 0;
  double tilt_sigmas = 0, velocity_sigmas = 0;  ///< the largest error over its reported std
  double landing_velocity = 0;                  ///< the largest velocity error before `settle`
  bool always_in_contact = true;
  bool always_healthy = true;
};

/// Stands for `seconds` on a joint PD with the IMU mounted off the trunk's
/// origin and turned; `preset` "" = exact sensors.
Errors StandAndEstimate(const std::string& preset, double seconds) {
  sim::SimConfig c;
  c.sensors.imu_link = "torso";
  c.sensors.imu_xyz = {0.05, -0.03, 0.2};
  c.sensors.imu_rpy = {0.3, -0.2, 0.5};
  sim::Simulator simulator(c);
  sim::SensorNoise noise;  // none
  if (!preset.empty()) noise = sim::LoadSensorConfig(sim::DefaultSensorConfigPath(), preset).noise;
  sim::SensorModel sensors(noise, 11, simulator.control_period());

  const RobotModel model = RobotModel::Default();
  EstimatorParams p = LoadEstimatorParams(DefaultEstimatorParamsPath());
  p.imu_xyz_m = Eigen::Vector3d(0.05, -0.03, 0.2);
  p.imu_rpy_rad = Eigen::Vector3d(0.3, -0.2, 0.5);
  StateEstimator est(model, p);

  sim::RobotState ref, s;
  simulator.GetRobotState(&ref);
  s = ref;
  est.Reset(Eigen::Vector3d(s.q[0], s.q[1], s.q[2]),
            Eigen::Quaterniond(s.q[3], s.q[4], s.q[5], s.q[6]),
            Eigen::Vector3d(s.v[0], s.v[1], s.v[2]), Eigen::Vector3d(s.v[3], s.v[4], s.v[5]));
  Errors e;
  const int n = static_cast<int>(seconds / simulator.control_period());
  const int settle = static_cast<int>(0.2 / simulator.control_period());
  for (int k = 0; k < n; ++k) {
    simulator.GetRobotState(&s);
    sim::SensorReadings ideal, measured;
    simulator.GetIdealSensors(&ideal);
    sensors.Measure(ideal, &measured);
    EstimatorInput in;
    in.dt_s = simulator.control_period();
    in.gyro_I = Eigen::Vector3d(measured.gyro.data());
    in.accel_I = Eigen::Vector3d(measured.accelerometer.data());
    for (int j = 0; j < kNumJoints; ++j) in.joint_position(j) = measured.joint_position[j];
    for (int f = 0; f < kNumFeet; ++f) {
      for (int i = 0; i < 6; ++i) in.ankle_wrench[f](i) = measured.ankle_wrench[f][i];
    }
    const EstimatorOutput& out = est.Tick(in);
    e.always_healthy = e.always_healthy && out.healthy;
    const Eigen::Matrix3d R_true =
        Eigen::Quaterniond(s.q[3], s.q[4], s.q[5], s.q[6]).normalized().toRotationMatrix();
    const Eigen::Matrix3d R_est =
        Eigen::Quaterniond(out.base_q(3), out.base_q(4), out.base_q(5), out.base_q(6))
            .toRotationMatrix();
    const Eigen::Vector3d dtheta = LogSO3(R_true * R_est.transpose());  // world axes
    const Eigen::Vector3d dv = Eigen::Vector3d(s.v[0], s.v[1], s.v[2]) - out.base_v.head<3>();
    // The robot starts a few millimetres up and lands in the first 10 ms;
    // the feet are still sinking into the compliant contact when their load
    // passes the on threshold, which the kinematics read as the base
    // moving. Graded after that.
    if (k < settle) {
      e.landing_velocity = std::max(e.landing_velocity, dv.norm());
    } else {
      e.always_in_contact = e.always_in_contact && out.contact[0] && out.contact[1];
      e.rotation = std::max(e.rotation, dtheta.norm());
      e.tilt = std::max(e.tilt, dtheta.head<2>().norm());
      e.position = std::max(
          e.position, (Eigen::Vector3d(s.q[0], s.q[1], s.q[2]) - out.base_q.head<3>()).norm());
      e.velocity = std::max(e.velocity, dv.norm());
      for (int i = 0; i < 2; ++i) {
        e.tilt_sigmas =
            std::max(e.tilt_sigmas, std::abs(dtheta(i)) / std::sqrt(out.covariance_diagonal(i)));
      }
      for (int i = 0; i < 3; ++i) {
        e.velocity_sigmas = std::max(e.velocity_sigmas,
                                     std::abs(dv(i)) / std::sqrt(out.covariance_diagonal(3 + i)));
      }
    }
    double tau[kNumJoints];
    for (int i = 0; i < kNumJoints; ++i) {
      tau[i] = 500.0 * (ref.q[7 + i] - s.q[7 + i]) - 5.0 * s.v[6 + i];
    }
    EXPECT_TRUE(simulator.SetJointTorques(tau, kNumJoints));
    EXPECT_TRUE(simulator.Step());
  }
  std::printf(
      "%s: max errors rotation %.3g rad (tilt %.3g), position %.3g m, velocity %.3g m/s; "
      "largest tilt error %.2f sigma, velocity %.2f sigma (after 0.2 s); landing velocity error "
      "%.3g m/s\n",
      preset.empty() ? "exact" : preset.c_str(), e.rotation, e.tilt, e.position, e.velocity,
      e.tilt_sigmas, e.velocity_sigmas, e.landing_velocity);
  return e;
}

TEST(EstimatorOnSimulator, ExactSensorsGiveTheSimulatorsBaseState) {
  const Errors e = StandAndEstimate("", 3.0);
  EXPECT_TRUE(e.always_in_contact);
  EXPECT_TRUE(e.always_healthy);
  // What is left standing is the tilt the filter trades for an
  // accelerometer bias (1 mrad against a prior of 0.05 m/s^2, 5 mrad), within
  // its reported covariance.
  EXPECT_LT(e.rotation, 3e-3);
  EXPECT_LT(e.position, 3e-3);
  EXPECT_LT(e.velocity, 3e-3);
  EXPECT_LT(e.tilt_sigmas, 3.0);
  EXPECT_LT(e.velocity_sigmas, 4.0);
  EXPECT_LT(e.landing_velocity, 0.1);
}

TEST(EstimatorOnSimulator, RealisticSensorsStayWithinTheReportedCovariance) {
  const Errors e = StandAndEstimate("realistic", 3.0);
  EXPECT_TRUE(e.always_in_contact);
  EXPECT_TRUE(e.always_healthy);
  EXPECT_LT(e.rotation, 0.02);
  EXPECT_LT(e.velocity, 0.01);
  EXPECT_LT(e.tilt_sigmas, 4.0);
  EXPECT_LT(e.velocity_sigmas, 4.0);
}

}  // namespace
}  // namespace mbc
