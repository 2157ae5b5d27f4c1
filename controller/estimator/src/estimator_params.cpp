#include "mbc/estimator/estimator_params.h"

#include <array>

#include "mbc/yaml/reader.h"

namespace mbc {
namespace {

using yaml::Range;

Eigen::Vector3d Vector3(const yaml::Value& v, const Range& range) {
  const std::array<double, 3> a = v.Vector<3>(range);
  return Eigen::Vector3d(a[0], a[1], a[2]);
}

/// Sets *out from `key` of `m` when given.
void Number(const yaml::Map& m, const char* key, const Range& range, double* out) {
  if (m.Has(key)) *out = m.Required(key).Number(range);
}

void ReadImu(const yaml::Map& m, EstimatorParams* p) {
  if (m.Has("link")) p->imu_link = m.Required("link").String();
  if (m.Has("xyz_m")) p->imu_xyz_m = Vector3(m.Required("xyz_m"), Range::Closed(-2, 2));
  if (m.Has("rpy_rad")) p->imu_rpy_rad = Vector3(m.Required("rpy_rad"), Range::Closed(-7, 7));
}

void ReadNoise(const yaml::Map& m, EstimatorParams* p) {
  const Range positive = Range::AboveUpTo(0, 1e3);
  Number(m, "gyro_noise_density", positive, &p->gyro_noise_density);
  Number(m, "accelerometer_noise_density", positive, &p->accelerometer_noise_density);
  Number(m, "gyro_bias_random_walk", Range::Closed(0, 1e3), &p->gyro_bias_random_walk);
  Number(m, "accelerometer_bias_random_walk", Range::Closed(0, 1e3),
         &p->accelerometer_bias_random_walk);
  Number(m, "foot_velocity_noise_density", positive, &p->foot_velocity_noise_density);
  Number(m, "encoder_noise_rad", Range::Closed(0, 1), &p->encoder_noise_rad);
  Number(m, "kinematics_noise_m", Range::AboveUpTo(0, 1), &p->kinematics_noise_m);
  Number(m, "sole_tilt_noise_rad", Range::Closed(0, 1), &p->sole_tilt_noise_rad);
}

void ReadInitial(const yaml::Map& m, EstimatorParams* p) {
  const Range positive = Range::AboveUpTo(0, 1e3);
  Number(m, "roll_pitch_std_rad", Range::AboveUpTo(0, 3.2), &p->initial_roll_pitch_std_rad);
  Number(m, "yaw_std_rad", Range::AboveUpTo(0, 3.2), &p->initial_yaw_std_rad);
  Number(m, "velocity_std_m_s", positive, &p->initial_velocity_std_m_s);
  Number(m, "position_std_m", positive, &p->initial_position_std_m);
  Number(m, "gyro_bias_std_rad_s", positive, &p->initial_gyro_bias_std_rad_s);
  Number(m, "accelerometer_bias_std_m_s2", positive, &p->initial_accelerometer_bias_std_m_s2);
  Number(m, "yaw_rad", Range::Closed(-3.2, 3.2), &p->initial_yaw_rad);
  Number(m, "quiet_s", Range::Closed(0, 1), &p->start_quiet_s);
  Number(m, "max_specific_force_error_m_s2", positive, &p->start_max_specific_force_error_m_s2);
  Number(m, "max_gyro_rad_s", positive, &p->start_max_gyro_rad_s);
  Number(m, "quiet_roll_pitch_std_rad", Range::AboveUpTo(0, 3.2), &p->start_roll_pitch_std_rad);
  Number(m, "support_roll_pitch_std_rad", Range::AboveUpTo(0, 3.2),
         &p->start_support_roll_pitch_std_rad);
  Number(m, "settled_roll_pitch_std_rad", Range::Closed(0, 3.2),
         &p->start_settled_roll_pitch_std_rad);
}

void ReadContact(const yaml::Map& m, EstimatorParams* p) {
  Number(m, "on_threshold_n", Range::Closed(0, 1e5), &p->contact_on_n);
  Number(m, "off_threshold_n", Range::Closed(-1e5, 1e5), &p->contact_off_n);
  Number(m, "min_dwell_s", Range::Closed(0, 1), &p->contact_dwell_s);
  if (!(p->contact_off_n < p->contact_on_n)) {
    const yaml::Value v =
        m.Has("off_threshold_n") ? m.Required("off_threshold_n") : m.Required("on_threshold_n");
    v.Fail("off_threshold_n must be below on_threshold_n (the hysteresis)");
  }
}

void ReadLimits(const yaml::Map& m, EstimatorParams* p) {
  Number(m, "max_dt_s", Range::AboveUpTo(0, 1), &p->max_dt_s);
  Number(m, "max_gyro_rad_s", Range::Above(0), &p->max_gyro_rad_s);
  Number(m, "max_specific_force_m_s2", Range::Above(0), &p->max_specific_force_m_s2);
  Number(m, "nis_gate", Range::Above(0), &p->nis_gate);
  Number(m, "sole_tilt_gate", Range::Above(0), &p->sole_tilt_gate);
  Number(m, "max_no_contact_s", Range::Closed(0, 1e3), &p->max_no_contact_s);
}

void ReadChecks(const yaml::Map& m, EstimatorParams* p) {
  const Range positive = Range::Above(0);
  if (m.Has("frozen_samples")) {
    p->frozen_samples =
        static_cast<int>(m.Required("frozen_samples").Integer(Range::Closed(0, 1e6)));
  }
  Number(m, "gyro_full_scale_rad_s", positive, &p->gyro_full_scale_rad_s);
  Number(m, "accelerometer_full_scale_m_s2", positive, &p->accelerometer_full_scale_m_s2);
  Number(m, "force_full_scale_n", positive, &p->force_full_scale_n);
  Number(m, "torque_full_scale_nm", positive, &p->torque_full_scale_nm);
  Number(m, "encoder_full_scale_rad", positive, &p->encoder_full_scale_rad);
  Number(m, "joint_rate_full_scale_rad_s", positive, &p->joint_rate_full_scale_rad_s);
  Number(m, "max_rejected_s", Range::Closed(0, 1e3), &p->max_rejected_s);
  Number(m, "max_roll_pitch_std_rad", positive, &p->max_roll_pitch_std_rad);
  Number(m, "max_velocity_std_m_s", positive, &p->max_velocity_std_m_s);
  if (m.Has("max_consecutive_gated")) {
    p->max_consecutive_gated =
        static_cast<int>(m.Required("max_consecutive_gated").Integer(Range::Closed(1, 1e6)));
  }
}

EstimatorParams Read(const yaml::Value& root) {
  EstimatorParams p;
  if (root.null()) return p;
  const yaml::Map top = root.Mapping({"imu", "noise", "initial", "contact", "limits", "checks"});
  if (const yaml::Value v = top.Optional("imu"); v.present()) {
    ReadImu(v.Mapping({"link", "xyz_m", "rpy_rad"}), &p);
  }
  if (const yaml::Value v = top.Optional("noise"); v.present()) {
    ReadNoise(
        v.Mapping({"gyro_noise_density", "accelerometer_noise_density", "gyro_bias_random_walk",
                   "accelerometer_bias_random_walk", "foot_velocity_noise_density",
                   "encoder_noise_rad", "kinematics_noise_m", "sole_tilt_noise_rad"}),
        &p);
  }
  if (const yaml::Value v = top.Optional("initial"); v.present()) {
    ReadInitial(
        v.Mapping({"roll_pitch_std_rad", "yaw_std_rad", "velocity_std_m_s", "position_std_m",
                   "gyro_bias_std_rad_s", "accelerometer_bias_std_m_s2", "yaw_rad", "quiet_s",
                   "max_specific_force_error_m_s2", "max_gyro_rad_s", "quiet_roll_pitch_std_rad",
                   "support_roll_pitch_std_rad", "settled_roll_pitch_std_rad"}),
        &p);
  }
  if (const yaml::Value v = top.Optional("contact"); v.present()) {
    ReadContact(v.Mapping({"on_threshold_n", "off_threshold_n", "min_dwell_s"}), &p);
  }
  if (const yaml::Value v = top.Optional("limits"); v.present()) {
    ReadLimits(v.Mapping({"max_dt_s", "max_gyro_rad_s", "max_specific_force_m_s2", "nis_gate",
                          "sole_tilt_gate", "max_no_contact_s"}),
               &p);
  }
  if (const yaml::Value v = top.Optional("checks"); v.present()) {
    ReadChecks(
        v.Mapping({"frozen_samples", "gyro_full_scale_rad_s", "accelerometer_full_scale_m_s2",
                   "force_full_scale_n", "torque_full_scale_nm", "encoder_full_scale_rad",
                   "joint_rate_full_scale_rad_s", "max_rejected_s", "max_roll_pitch_std_rad",
                   "max_velocity_std_m_s", "max_consecutive_gated"}),
        &p);
  }
  return p;
}

}  // namespace

std::string DefaultEstimatorParamsPath() { return std::string(MBC_CONFIG_DIR) + "/estimator.yaml"; }

EstimatorParams LoadEstimatorParams(const std::string& path) {
  try {
    return yaml::Guard(path,
                       [&] { return Read(yaml::Document::Load(path, "parameter file").root()); });
  } catch (const yaml::Error& e) {
    throw EstimatorParamsError(e.what());
  }
}

EstimatorParams ParseEstimatorParams(const std::string& yaml_text, const std::string& file_label) {
  try {
    return yaml::Guard(file_label,
                       [&] { return Read(yaml::Document::Parse(yaml_text, file_label).root()); });
  } catch (const yaml::Error& e) {
    throw EstimatorParamsError(e.what());
  }
}

}  // namespace mbc
