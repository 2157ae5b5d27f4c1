#include "mbc/simulator/sensors.h"

#include <cmath>

#include "mbc/yaml/reader.h"

namespace mbc {
namespace sim {
namespace {

using yaml::Range;

constexpr double kTwoPi = 6.283185307179586476925;
/// Far beyond any encoder (2^40 counts per turn is 6e-12 rad).
constexpr long long kMaxCountsPerRev = 1LL << 40;

InertialNoise ReadInertial(const yaml::Value& value) {
  const yaml::Map m = value.Mapping({"noise_density", "bias", "bias_random_walk"});
  InertialNoise n;
  n.noise_density = m.Required("noise_density").Number(Range::AtLeast(0));
  n.bias = m.Required("bias").Number(Range::AtLeast(0));
  n.bias_random_walk = m.Required("bias_random_walk").Number(Range::AtLeast(0));
  return n;
}

SensorNoise ReadPreset(const yaml::Map& m) {
  SensorNoise n;
  n.gyro = ReadInertial(m.Required("gyro"));
  n.accelerometer = ReadInertial(m.Required("accelerometer"));
  const yaml::Map enc = m.Required("encoder").Mapping({"counts_per_rev", "noise_rad"});
  n.encoder_counts_per_rev =
      enc.Required("counts_per_rev").Integer(Range::Closed(0, kMaxCountsPerRev));
  n.encoder_noise = enc.Required("noise_rad").Number(Range::AtLeast(0));
  const yaml::Map rate = m.Required("joint_rate").Mapping({"noise_rad_s"});
  n.joint_rate_noise = rate.Required("noise_rad_s").Number(Range::AtLeast(0));
  const yaml::Map ft =
      m.Required("force_torque")
          .Mapping({"force_noise_n", "torque_noise_nm", "force_bias_n", "torque_bias_nm"});
  n.force_noise = ft.Required("force_noise_n").Number(Range::AtLeast(0));
  n.torque_noise = ft.Required("torque_noise_nm").Number(Range::AtLeast(0));
  n.force_bias = ft.Required("force_bias_n").Number(Range::AtLeast(0));
  n.torque_bias = ft.Required("torque_bias_nm").Number(Range::AtLeast(0));
  return n;
}

std::string NameList(const std::vector<std::string>& names) {
  std::string list;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) list += i + 1 == names.size() ? " or " : ", ";
    list += names[i];
  }
  return list;
}

SensorConfig ReadSensorConfig(const yaml::Value& root, const std::string& preset_override) {
  const yaml::Map m = root.Mapping({"preset", "seed", "imu", "presets"});
  SensorConfig c;
  if (const yaml::Value seed = m.Optional("seed"); seed.present()) {
    c.seed = static_cast<std::uint64_t>(seed.Integer(Range::AtLeast(0)));
  }
  const yaml::Map imu = m.Required("imu").Mapping({"link", "xyz_m", "rpy_rad"});
  c.imu_link = imu.Required("link").String();
  if (imu.Has("xyz_m")) c.imu_xyz = imu.Required("xyz_m").Vector<3>(Range::Closed(-2, 2));
  if (imu.Has("rpy_rad")) c.imu_rpy = imu.Required("rpy_rad").Vector<3>(Range::Closed(-7, 7));

  const yaml::Value presets = m.Required("presets");
  if (!presets.is_list()) presets.Fail("must be a list of presets, each with a name");
  const yaml::Value preset_key = m.Required("preset");
  const std::string wanted = preset_override.empty() ? preset_key.String() : preset_override;
  bool found = false;
  for (const yaml::Value& p : presets.List()) {
    const yaml::Map pm =
        p.Mapping({"name", "gyro", "accelerometer", "encoder", "joint_rate", "force_torque"});
    const yaml::Value name = pm.Required("name");
    const std::string n = name.String();
    for (const std::string& seen : c.preset_names) {
      if (seen == n) name.Fail("a second preset of this name");
    }
    c.preset_names.push_back(n);
    const SensorNoise noise = ReadPreset(pm);  // every preset is checked, chosen or not
    if (n == wanted) {
      c.noise = noise;
      found = true;
    }
  }
  if (c.preset_names.empty()) presets.Fail("must have at least one preset");
  if (!found) {
    const std::string why = "no such preset (the file has " + NameList(c.preset_names) + ")";
    if (preset_override.empty()) preset_key.Fail(why);
    // The name came from the command line: the file's presets are the place.
    presets.Fail("no preset " + preset_override + " (--sensor-preset): the file has " +
                 NameList(c.preset_names));
  }
  c.preset = wanted;
  return c;
}

std::uint64_t SplitMix64(std::uint64_t* x) {
  std::uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

/// The seed of one sensor's stream: the run's seed mixed with the sensor's key.
std::uint64_t StreamSeed(std::uint64_t seed, std::uint64_t key) {
  std::uint64_t x = seed ^ (key * 0xd1b54a32d192ed03ULL);
  return SplitMix64(&x);
}

}  // namespace

SensorConfig ParseSensorConfig(const std::string& yaml_text, const std::string& file_label,
                               const std::string& preset) {
  SensorConfig c;
  try {
    c = yaml::Guard(file_label, [&] {
      return ReadSensorConfig(yaml::Document::Parse(yaml_text, file_label).root(), preset);
    });
  } catch (const yaml::Error& e) {
    throw SensorConfigError(e.what());
  }
  c.file = file_label;
  return c;
}

SensorConfig LoadSensorConfig(const std::string& path, const std::string& preset) {
  SensorConfig c;
  try {
    c = yaml::Guard(path, [&] {
      return ReadSensorConfig(yaml::Document::Load(path, "sensors file").root(), preset);
    });
  } catch (const yaml::Error& e) {
    throw SensorConfigError(e.what());
  }
  c.file = path;
  return c;
}

std::string DefaultSensorConfigPath() { return std::string(MBC_CONFIG_DIR) + "/sensors.yaml"; }

GaussianStream::GaussianStream(std::uint64_t seed) {
  std::uint64_t x = seed;
  for (std::uint64_t& w : s_) w = SplitMix64(&x);
}

double GaussianStream::Uniform() {
  // xoshiro256** (Blackman and Vigna).
  const std::uint64_t result = Rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = Rotl(s_[3], 45);
  // The top 53 bits, shifted into (0, 1].
  return static_cast<double>((result >> 11) + 1) * 0x1.0p-53;
}

double GaussianStream::Next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // Box-Muller: two independent normals from two uniforms.
  const double r = std::sqrt(-2.0 * std::log(Uniform()));
  const double phi = kTwoPi * Uniform();
  spare_ = r * std::sin(phi);
  has_spare_ = true;
  return r * std::cos(phi);
}

double QuantiseAngle(double angle, std::int64_t counts_per_rev) {
  if (counts_per_rev <= 0) return angle;
  const double quantum = kTwoPi / static_cast<double>(counts_per_rev);
  return std::nearbyint(angle / quantum) * quantum;
}

SensorModel::SensorModel(const SensorNoise& noise, std::uint64_t seed, double period_s)
    : noise_(noise),
      period_s_(period_s),
      gyro_(StreamSeed(seed, 1)),
      accel_(StreamSeed(seed, 2)),
      encoder_(StreamSeed(seed, 3)),
      rate_(StreamSeed(seed, 4)),
      ft_(StreamSeed(seed, 5)) {
  if (!(period_s > 0.0)) throw std::invalid_argument("SensorModel: period must be > 0");
  // The biases at the start of the run (turn-on, after calibration).
  for (double& b : gyro_bias_) b = noise_.gyro.bias * gyro_.Next();
  for (double& b : accel_bias_) b = noise_.accelerometer.bias * accel_.Next();
  for (auto& foot : ft_bias_) {
    for (int i = 0; i < 3; ++i) foot[static_cast<std::size_t>(i)] = noise_.torque_bias * ft_.Next();
    for (int i = 3; i < 6; ++i) foot[static_cast<std::size_t>(i)] = noise_.force_bias * ft_.Next();
  }
}

void SensorModel::Measure(const SensorReadings& ideal, SensorReadings* out) {
  // A density D [unit/sqrt(Hz)] sampled every T is white noise of std D / sqrt(T);
  // a random walk of density K moves by K sqrt(T) per sample.
  const double sqrt_t = std::sqrt(period_s_);
  out->time_s = ideal.time_s;
  for (std::size_t i = 0; i < 3; ++i) {
    gyro_bias_[i] += noise_.gyro.bias_random_walk * sqrt_t * gyro_.Next();
    out->gyro[i] =
        ideal.gyro[i] + gyro_bias_[i] + noise_.gyro.noise_density / sqrt_t * gyro_.Next();
  }
  for (std::size_t i = 0; i < 3; ++i) {
    accel_bias_[i] += noise_.accelerometer.bias_random_walk * sqrt_t * accel_.Next();
    out->accelerometer[i] = ideal.accelerometer[i] + accel_bias_[i] +
                            noise_.accelerometer.noise_density / sqrt_t * accel_.Next();
  }
  for (std::size_t j = 0; j < ideal.joint_position.size(); ++j) {
    out->joint_position[j] =
        QuantiseAngle(ideal.joint_position[j] + noise_.encoder_noise * encoder_.Next(),
                      noise_.encoder_counts_per_rev);
    out->joint_velocity[j] = ideal.joint_velocity[j] + noise_.joint_rate_noise * rate_.Next();
  }
  for (std::size_t f = 0; f < 2; ++f) {
    for (std::size_t i = 0; i < 6; ++i) {
      const double sigma = i < 3 ? noise_.torque_noise : noise_.force_noise;
      out->ankle_wrench[f][i] = ideal.ankle_wrench[f][i] + ft_bias_[f][i] + sigma * ft_.Next();
    }
  }
}

}  // namespace sim
}  // namespace mbc
