#pragma once
// The simulated sensors of mbc-sim (docs/simulator.md, Sensors): their
// configuration, read once from config/sensors.yaml, and the noise model that
// turns ideal readings into measured ones. No Simbody and no LCM here: the
// simulator computes the ideal readings (Simulator::GetIdealSensors).

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace mbc {
namespace sim {

constexpr int kSensorJoints = 12;

/// An inertial sensor's error model per axis: white noise of density
/// `noise_density`, a bias drawn once per run from N(0, bias^2) that then
/// walks with density `bias_random_walk`.
struct InertialNoise {
  double noise_density = 0.0;     ///< gyro [rad/s/sqrt(Hz)], accelerometer [m/s^2/sqrt(Hz)]
  double bias = 0.0;              ///< initial bias, std per axis: [rad/s], [m/s^2]
  double bias_random_walk = 0.0;  ///< gyro [rad/s^2/sqrt(Hz)], accelerometer [m/s^3/sqrt(Hz)]
};

/// The error figures of one preset of config/sensors.yaml.
struct SensorNoise {
  InertialNoise gyro;
  InertialNoise accelerometer;
  std::int64_t encoder_counts_per_rev = 0;  ///< 0 = not quantised [-]
  double encoder_noise = 0.0;               ///< white, std, before quantisation [rad]
  double joint_rate_noise = 0.0;            ///< white, std per sample [rad/s]
  double force_noise = 0.0;                 ///< F/T white noise, std per axis [N]
  double torque_noise = 0.0;                ///< [N m]
  double force_bias = 0.0;                  ///< F/T bias, drawn once per run, std per axis [N]
  double torque_bias = 0.0;                 ///< [N m]
};

/// config/sensors.yaml after reading: where the IMU is, the seed, and the
/// figures of the preset chosen.
struct SensorConfig {
  std::string file;                        ///< where it was read from ("" = built in)
  std::string imu_link = "torso";          ///< URDF link the IMU is fixed to
  std::array<double, 3> imu_xyz{0, 0, 0};  ///< IMU origin in that link's frame [m]
  std::array<double, 3> imu_rpy{0, 0, 0};  ///< IMU axes in that link's frame, URDF rpy [rad]
  std::uint64_t seed = 1;                  ///< of every noise stream
  std::string preset = "exact";            ///< name of the preset whose figures `noise` holds
  SensorNoise noise;                      ///< default (no file, "exact"): no noise, no quantisation
  std::vector<std::string> preset_names;  ///< every preset of the file, in file order
};

/// Thrown for an unreadable file, an unknown key or a bad value; what() reads
/// "FILE:LINE: KEY: VALUE: reason" (mbc/yaml/reader.h).
class SensorConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parses sensors YAML text; `file_label` names it in messages. `preset`
/// chooses the preset ("" = the file's `preset` key); an unknown name is an
/// error naming the file's presets.
SensorConfig ParseSensorConfig(const std::string& yaml_text, const std::string& file_label,
                               const std::string& preset = "");
/// Reads and parses a sensors file.
SensorConfig LoadSensorConfig(const std::string& path, const std::string& preset = "");
/// config/sensors.yaml of the source tree.
std::string DefaultSensorConfigPath();

/// What ideal sensors read at one instant (Simulator::GetIdealSensors).
struct SensorReadings {
  double time_s = 0.0;
  std::array<double, 3> gyro{};                        ///< IMU angular velocity, IMU axes [rad/s]
  std::array<double, 3> accelerometer{};               ///< specific force a - g, IMU axes [m/s^2]
  std::array<double, kSensorJoints> joint_position{};  ///< model order [rad]
  std::array<double, kSensorJoints> joint_velocity{};  ///< [rad/s]
  /// Wrench the foot exerts on the leg at the ankle joint: torque about the
  /// foot frame origin, then force, foot frame axes [N m, N]. 0 = left.
  std::array<std::array<double, 6>, 2> ankle_wrench{};
};

/// A normal random stream of its own (xoshiro256** seeded by splitmix64,
/// Box-Muller), so that the numbers are the same on every standard library.
class GaussianStream {
 public:
  explicit GaussianStream(std::uint64_t seed);
  /// The next N(0, 1) number. Allocation-free.
  double Next();
  /// The next uniform number in (0, 1]. Allocation-free.
  double Uniform();

 private:
  std::array<std::uint64_t, 4> s_{};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// Turns ideal readings into measured ones, one sample per control period:
/// white noise, biases with their random walks, encoder quantisation. The
/// streams are seeded from (seed, sensor), so a run's readings depend only
/// on the seed and the ideal readings.
class SensorModel {
 public:
  /// `period_s`: the time between samples [s] (> 0).
  SensorModel(const SensorNoise& noise, std::uint64_t seed, double period_s);

  /// Measures one sample: advances the biases by one period, then writes
  /// ideal + bias + noise (encoders quantised). Allocation-free.
  void Measure(const SensorReadings& ideal, SensorReadings* out);

  const std::array<double, 3>& gyro_bias() const { return gyro_bias_; }
  const std::array<double, 3>& accelerometer_bias() const { return accel_bias_; }
  const std::array<std::array<double, 6>, 2>& ankle_wrench_bias() const { return ft_bias_; }

 private:
  SensorNoise noise_;
  double period_s_;
  GaussianStream gyro_, accel_, encoder_, rate_, ft_;
  std::array<double, 3> gyro_bias_{};
  std::array<double, 3> accel_bias_{};
  std::array<std::array<double, 6>, 2> ft_bias_{};
};

/// The encoder angle of `angle` [rad] with `counts_per_rev` counts per turn
/// (0: `angle` itself): the nearest multiple of 2 pi / counts_per_rev.
double QuantiseAngle(double angle, std::int64_t counts_per_rev);

}  // namespace sim
}  // namespace mbc
