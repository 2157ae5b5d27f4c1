#pragma once

#include <stdexcept>
#include <string>

#include <Eigen/Core>

namespace mbc {

/// A bad estimator parameter file or value; what() reads
/// "FILE:LINE: KEY: VALUE: reason" (mbc/yaml/reader.h).
class EstimatorParamsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Estimator parameters (config/estimator.yaml documents each with its
/// unit). Parsed once at start-up, then constant. Noise figures are
/// continuous-time densities, as a datasheet gives them.
struct EstimatorParams {
  // Where the IMU is: a URDF link welded to the floating base, and the IMU
  // frame in that link's frame (URDF xyz and roll-pitch-yaw).
  std::string imu_link = "torso";
  Eigen::Vector3d imu_xyz_m{0, 0, 0.20};
  Eigen::Vector3d imu_rpy_rad = Eigen::Vector3d::Zero();

  // Process noise.
  double gyro_noise_density = 1.4e-4;              ///< [rad/s/sqrt(Hz)]
  double accelerometer_noise_density = 6.2e-4;     ///< [m/s^2/sqrt(Hz)]
  double gyro_bias_random_walk = 4.0e-6;           ///< [rad/s^2/sqrt(Hz)]
  double accelerometer_bias_random_walk = 1.3e-5;  ///< [m/s^3/sqrt(Hz)]
  double foot_velocity_noise_density = 2.0e-3;     ///< contact point slip [m/s/sqrt(Hz)]
  // Measurement noise of the leg kinematics.
  double encoder_noise_rad = 3.0e-5;   ///< joint angle, std [rad]
  double kinematics_noise_m = 1.0e-4;  ///< model error of the foot position, std per axis [m]
  /// A loaded sole's tilt on its described support, std; 0: the sole's
  /// tilt is not measured [rad].
  double sole_tilt_noise_rad = 1.0e-2;

  // Initial standard deviations.
  double initial_roll_pitch_std_rad = 0.02;
  double initial_yaw_std_rad = 1e-3;
  double initial_velocity_std_m_s = 0.05;
  double initial_position_std_m = 1e-3;
  double initial_gyro_bias_std_rad_s = 2e-3;
  double initial_accelerometer_bias_std_m_s2 = 0.05;
  double initial_yaw_rad = 0.0;  ///< yaw of the IMU frame at the start [rad]
  // The start without a Reset: a foot in contact and the IMU quiet (the
  // specific force's norm within start_max_specific_force_error of g, the
  // rate below start_max_gyro) for start_quiet_s.
  double start_quiet_s = 0.03;                       ///< [s]
  double start_max_specific_force_error_m_s2 = 0.5;  ///< [m/s^2]
  double start_max_gyro_rad_s = 0.2;                 ///< [rad/s]
  /// The quiet start's roll and pitch standard deviation: the mean specific
  /// force of a robot that still sways a little is not quite gravity's.
  double start_roll_pitch_std_rad = 0.05;  ///< [rad]
  /// The start on a moving support, from a sole flat on it: how well its
  /// roll and pitch are then known [rad].
  double start_support_roll_pitch_std_rad = 0.005;
  /// The estimate is usable (kEstimatorSettling cleared) once the roll and
  /// pitch standard deviations are both below this; 0: at once.
  double start_settled_roll_pitch_std_rad = 0.0087;  ///< [rad]

  // Contact from the ankle force's normal component (Schmitt trigger).
  double contact_on_n = 20.0;    ///< contact starts at a normal force of at least this [N]
  double contact_off_n = 10.0;   ///< and ends at or below this [N]
  double contact_dwell_s = 0.0;  ///< a change needs its condition held this long [s]

  // Input checks and health.
  double max_dt_s = 0.02;                  ///< longest accepted sample interval [s]
  double max_gyro_rad_s = 35.0;            ///< larger readings are rejected [rad/s]
  double max_specific_force_m_s2 = 160.0;  ///< larger readings are rejected [m/s^2]
  double nis_gate = 30.66;                 ///< chi-square(3) at 1 - 1e-6: larger is not applied [-]
  double sole_tilt_gate =
      27.63;  ///< chi-square(2) at 1 - 1e-6: a larger sole tilt is not applied [-]
  double max_no_contact_s = 0.5;  ///< unhealthy after this long without contact [s]

  // Sensor checks (docs/estimation.md, Failure modes). A reading at or over
  // its full scale on any axis is saturated; a gyro, accelerometer or
  // force/torque reading bit-identical to the one before for frozen_samples
  // samples in a row is frozen (a reading of all zeros excepted: an ideal
  // unloaded force/torque sensor reads exactly that). Quantised encoders
  // repeat legitimately and get no frozen check.
  int frozen_samples = 10;                       ///< 0: no frozen check [-]
  double gyro_full_scale_rad_s = 34.9;           ///< per axis (2000 deg/s) [rad/s]
  double accelerometer_full_scale_m_s2 = 156.9;  ///< per axis (16 g) [m/s^2]
  double force_full_scale_n = 2800.0;            ///< per axis [N]
  double torque_full_scale_nm = 120.0;           ///< per axis [N m]
  double encoder_full_scale_rad = 3.14159;       ///< the end of a single-turn encoder's range [rad]
  double joint_rate_full_scale_rad_s = 50.0;     ///< [rad/s]
  /// Rejected samples in a row for longer than this: kEstimatorInputLost
  /// until the next Reset [s].
  double max_rejected_s = 0.02;
  /// Covariance check: kEstimatorUncertain while the roll or pitch standard
  /// deviation, or one of the base velocity's, is above these.
  double max_roll_pitch_std_rad = 0.1;  ///< [rad]
  double max_velocity_std_m_s = 0.5;    ///< [m/s]
  /// Innovation check: kEstimatorInconsistent while a foot's kinematic
  /// update has been gated this many times in a row [-].
  int max_consecutive_gated = 10;
};

/// config/estimator.yaml of the source tree.
std::string DefaultEstimatorParamsPath();

/// Reads a parameter file; keys not given keep the defaults above. Throws
/// EstimatorParamsError for an unreadable file, an unknown key or a bad value.
EstimatorParams LoadEstimatorParams(const std::string& path);
/// The same from YAML text; `file_label` names it in messages.
EstimatorParams ParseEstimatorParams(const std::string& yaml_text, const std::string& file_label);

}  // namespace mbc
