#include "mbc/estimator/estimator_params.h"

#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mbc/controller/robot_model.h"
#include "mbc/estimator/estimator.h"

namespace mbc {
namespace {

using ::testing::StartsWith;

std::string Error(const std::string& text) {
  try {
    ParseEstimatorParams(text, "est.yaml");
  } catch (const EstimatorParamsError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(EstimatorParamsTest, ShippedFileStatesTheBuiltInDefaults) {
  // config/estimator.yaml says its values are the defaults; every key of it
  // is compared with a default-constructed EstimatorParams.
  const EstimatorParams p = LoadEstimatorParams(DefaultEstimatorParamsPath());
  const EstimatorParams d;
  EXPECT_EQ(p.imu_link, d.imu_link);
  EXPECT_EQ(p.imu_xyz_m, d.imu_xyz_m);
  EXPECT_EQ(p.imu_rpy_rad, d.imu_rpy_rad);
  EXPECT_EQ(p.gyro_noise_density, d.gyro_noise_density);
  EXPECT_EQ(p.accelerometer_noise_density, d.accelerometer_noise_density);
  EXPECT_EQ(p.gyro_bias_random_walk, d.gyro_bias_random_walk);
  EXPECT_EQ(p.accelerometer_bias_random_walk, d.accelerometer_bias_random_walk);
  EXPECT_EQ(p.foot_velocity_noise_density, d.foot_velocity_noise_density);
  EXPECT_EQ(p.encoder_noise_rad, d.encoder_noise_rad);
  EXPECT_EQ(p.kinematics_noise_m, d.kinematics_noise_m);
  EXPECT_EQ(p.initial_roll_pitch_std_rad, d.initial_roll_pitch_std_rad);
  EXPECT_EQ(p.initial_yaw_std_rad, d.initial_yaw_std_rad);
  EXPECT_EQ(p.initial_velocity_std_m_s, d.initial_velocity_std_m_s);
  EXPECT_EQ(p.initial_position_std_m, d.initial_position_std_m);
  EXPECT_EQ(p.initial_gyro_bias_std_rad_s, d.initial_gyro_bias_std_rad_s);
  EXPECT_EQ(p.initial_accelerometer_bias_std_m_s2, d.initial_accelerometer_bias_std_m_s2);
  EXPECT_EQ(p.initial_yaw_rad, d.initial_yaw_rad);
  EXPECT_EQ(p.start_quiet_s, d.start_quiet_s);
  EXPECT_EQ(p.start_max_specific_force_error_m_s2, d.start_max_specific_force_error_m_s2);
  EXPECT_EQ(p.start_max_gyro_rad_s, d.start_max_gyro_rad_s);
  EXPECT_EQ(p.start_roll_pitch_std_rad, d.start_roll_pitch_std_rad);
  EXPECT_EQ(p.start_support_roll_pitch_std_rad, d.start_support_roll_pitch_std_rad);
  EXPECT_EQ(p.start_settled_roll_pitch_std_rad, d.start_settled_roll_pitch_std_rad);
  EXPECT_EQ(p.contact_on_n, d.contact_on_n);
  EXPECT_EQ(p.contact_off_n, d.contact_off_n);
  EXPECT_EQ(p.contact_dwell_s, d.contact_dwell_s);
  EXPECT_EQ(p.max_dt_s, d.max_dt_s);
  EXPECT_EQ(p.max_gyro_rad_s, d.max_gyro_rad_s);
  EXPECT_EQ(p.max_specific_force_m_s2, d.max_specific_force_m_s2);
  EXPECT_EQ(p.nis_gate, d.nis_gate);
  EXPECT_EQ(p.max_no_contact_s, d.max_no_contact_s);
  EXPECT_EQ(p.frozen_samples, d.frozen_samples);
  EXPECT_EQ(p.gyro_full_scale_rad_s, d.gyro_full_scale_rad_s);
  EXPECT_EQ(p.accelerometer_full_scale_m_s2, d.accelerometer_full_scale_m_s2);
  EXPECT_EQ(p.force_full_scale_n, d.force_full_scale_n);
  EXPECT_EQ(p.torque_full_scale_nm, d.torque_full_scale_nm);
  EXPECT_EQ(p.encoder_full_scale_rad, d.encoder_full_scale_rad);
  EXPECT_EQ(p.joint_rate_full_scale_rad_s, d.joint_rate_full_scale_rad_s);
  EXPECT_EQ(p.max_rejected_s, d.max_rejected_s);
  EXPECT_EQ(p.max_roll_pitch_std_rad, d.max_roll_pitch_std_rad);
  EXPECT_EQ(p.max_velocity_std_m_s, d.max_velocity_std_m_s);
  EXPECT_EQ(p.max_consecutive_gated, d.max_consecutive_gated);
}

TEST(EstimatorParamsTest, SensorChecksAreReadAndCheckedWithTheirUnits) {
  const EstimatorParams p = ParseEstimatorParams(
      "checks: {frozen_samples: 0, gyro_full_scale_rad_s: 8.7, max_rejected_s: 0.005,\n"
      "         max_consecutive_gated: 3}\n",
      "est.yaml");
  EXPECT_EQ(p.frozen_samples, 0);
  EXPECT_EQ(p.gyro_full_scale_rad_s, 8.7);
  EXPECT_EQ(p.max_rejected_s, 0.005);
  EXPECT_EQ(p.max_consecutive_gated, 3);
  EXPECT_EQ(p.force_full_scale_n, EstimatorParams().force_full_scale_n);
  EXPECT_THAT(Error("checks: {frozen_samples: 2.5}\n"),
              StartsWith("est.yaml:1: checks.frozen_samples: 2.5: "));
  EXPECT_THAT(Error("checks: {frozen_samples: -1}\n"),
              StartsWith("est.yaml:1: checks.frozen_samples: -1: "));
  EXPECT_THAT(Error("checks: {max_consecutive_gated: 0}\n"),
              StartsWith("est.yaml:1: checks.max_consecutive_gated: 0: "));
  EXPECT_THAT(Error("checks: {force_full_scale_n: 0}\n"),
              StartsWith("est.yaml:1: checks.force_full_scale_n: 0: "));
  EXPECT_THAT(Error("checks:\n  max_velocity_std_m_s: .nan\n"),
              StartsWith("est.yaml:2: checks.max_velocity_std_m_s: .nan: "));
  EXPECT_THAT(Error("checks: {frozen_sample: 3}\n"),
              StartsWith("est.yaml:1: checks.frozen_sample: 3: unknown key"));
}

TEST(EstimatorParamsTest, GivenKeysReplaceTheDefaultsAndOthersStay) {
  const EstimatorParams p = ParseEstimatorParams(
      "imu: {link: torso, xyz_m: [0.1, 0, 0.3]}\n"
      "contact: {on_threshold_n: 80, off_threshold_n: 20, min_dwell_s: 0.004}\n",
      "est.yaml");
  EXPECT_EQ(p.imu_xyz_m, Eigen::Vector3d(0.1, 0, 0.3));
  EXPECT_EQ(p.contact_on_n, 80);
  EXPECT_EQ(p.contact_off_n, 20);
  EXPECT_EQ(p.contact_dwell_s, 0.004);
  EXPECT_EQ(p.gyro_noise_density, EstimatorParams().gyro_noise_density);
  EXPECT_EQ(ParseEstimatorParams("", "empty.yaml").nis_gate, EstimatorParams().nis_gate);
}

TEST(EstimatorParamsTest, ErrorsNameTheFileLineKeyAndValue) {
  EXPECT_THAT(Error("noise:\n  gyro_noise_density: 1e-4\n  gyro_density: 2\n"),
              StartsWith("est.yaml:3: noise.gyro_density: 2: unknown key"));
  EXPECT_THAT(Error("filter: {}\n"), StartsWith("est.yaml:1: filter: {}: unknown key"));
  EXPECT_EQ(Error("noise:\n  encoder_noise_rad: -1e-5\n"),
            "est.yaml:2: noise.encoder_noise_rad: -1e-5: must be in [0, 1]");
  EXPECT_EQ(Error("noise: {gyro_noise_density: 0}\n"),
            "est.yaml:1: noise.gyro_noise_density: 0: must be in (0, 1000]");
  EXPECT_THAT(Error("imu: {xyz_m: [0, 0]}\n"), StartsWith("est.yaml:1: imu.xyz_m: [0, 0]: "));
  EXPECT_THAT(Error("limits: {max_dt_s: .nan}\n"),
              StartsWith("est.yaml:1: limits.max_dt_s: .nan: "));
}

TEST(EstimatorParamsTest, ContactHysteresisMustBeOpen) {
  EXPECT_EQ(Error("contact:\n  on_threshold_n: 40\n  off_threshold_n: 40\n"),
            "est.yaml:3: contact.off_threshold_n: 40: off_threshold_n must be below "
            "on_threshold_n (the hysteresis)");
  // Only the on threshold given, below the default off threshold (10 N).
  EXPECT_THAT(Error("contact:\n  on_threshold_n: 8\n"),
              StartsWith("est.yaml:2: contact.on_threshold_n: 8: off_threshold_n must be below"));
}

TEST(EstimatorParamsTest, UnreadableFileIsAnError) {
  try {
    LoadEstimatorParams("/nonexistent/estimator.yaml");
    FAIL() << "no error";
  } catch (const EstimatorParamsError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/estimator.yaml: cannot open parameter file");
  }
}

TEST(EstimatorParamsTest, ImuLinkMustExistAndBeWeldedToTheBase) {
  const RobotModel model = RobotModel::Default();
  EstimatorParams p;
  p.imu_link = "head";  // welded to the torso by a fixed joint
  EXPECT_NO_THROW(StateEstimator(model, p));
  p.imu_link = "l_thigh";
  EXPECT_THROW(StateEstimator(model, p), EstimatorParamsError);
  p.imu_link = "no_such_link";
  EXPECT_THROW(StateEstimator(model, p), EstimatorParamsError);
}

}  // namespace
}  // namespace mbc
