// The sensors file and the noise model: the shipped presets, the loader's
// errors, and the statistics of the noise against the figures it is given
// (white-noise std = density * sqrt(rate), bias random walk growing as
// sqrt(t), initial bias std), reproducibility by seed, quantisation, and
// no allocation per sample.
#include "mbc/simulator/sensors.h"

#include "alloc_counter.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace mbc {
namespace sim {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr double kPi = 3.14159265358979323846;
constexpr double kPeriod = 0.001;  // the shipped scenarios' control period [s]

SensorConfig Shipped(const std::string& preset = "") {
  return LoadSensorConfig(std::string(MBC_CONFIG_DIR) + "/sensors.yaml", preset);
}

const char* const kMinimal = R"(preset: a
imu: {link: torso}
presets:
  - name: a
    gyro: {noise_density: 1e-4, bias: 0, bias_random_walk: 0}
    accelerometer: {noise_density: 1e-3, bias: 0.01, bias_random_walk: 0}
    encoder: {counts_per_rev: 4096, noise_rad: 0}
    joint_rate: {noise_rad_s: 0}
    force_torque: {force_noise_n: 0, torque_noise_nm: 0, force_bias_n: 0, torque_bias_nm: 0}
)";

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// The message of ParseSensorConfig(text) ("" when it parses).
std::string ParseError(const std::string& text, const std::string& preset = "") {
  try {
    ParseSensorConfig(text, "s.yaml", preset);
  } catch (const SensorConfigError& e) {
    return e.what();
  }
  return "";
}

/// Sample standard deviation.
double Std(const std::vector<double>& x) {
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  double ss = 0.0;
  for (double v : x) ss += (v - mean) * (v - mean);
  return std::sqrt(ss / static_cast<double>(x.size() - 1));
}

/// Root mean square (for zero-mean quantities whose mean is known).
double Rms(const std::vector<double>& x) {
  double ss = 0.0;
  for (double v : x) ss += v * v;
  return std::sqrt(ss / static_cast<double>(x.size()));
}

TEST(SensorConfig, TheShippedFileHasThreePresetsAndRealisticIsTheDefault) {
  const SensorConfig c = Shipped();
  EXPECT_EQ(c.preset, "realistic");
  EXPECT_EQ(c.preset_names, (std::vector<std::string>{"ideal", "realistic", "noisy3x"}));
  EXPECT_EQ(c.imu_link, "torso");
  EXPECT_EQ(c.noise.encoder_counts_per_rev, 131072);  // 17 bit
  EXPECT_GT(c.noise.gyro.noise_density, 0.0);
  const SensorNoise ideal = Shipped("ideal").noise;
  for (double x :
       {ideal.gyro.noise_density, ideal.gyro.bias, ideal.gyro.bias_random_walk,
        ideal.accelerometer.noise_density, ideal.accelerometer.bias,
        ideal.accelerometer.bias_random_walk, ideal.encoder_noise, ideal.joint_rate_noise,
        ideal.force_noise, ideal.torque_noise, ideal.force_bias, ideal.torque_bias}) {
    EXPECT_EQ(x, 0.0);
  }
}

TEST(SensorConfig, Noisy3xIsThreeTimesRealistic) {
  const SensorNoise r = Shipped("realistic").noise;
  const SensorNoise n = Shipped("noisy3x").noise;
  const double pairs[][2] = {{r.gyro.noise_density, n.gyro.noise_density},
                             {r.gyro.bias, n.gyro.bias},
                             {r.gyro.bias_random_walk, n.gyro.bias_random_walk},
                             {r.accelerometer.noise_density, n.accelerometer.noise_density},
                             {r.accelerometer.bias, n.accelerometer.bias},
                             {r.accelerometer.bias_random_walk, n.accelerometer.bias_random_walk},
                             {r.encoder_noise, n.encoder_noise},
                             {r.joint_rate_noise, n.joint_rate_noise},
                             {r.force_noise, n.force_noise},
                             {r.torque_noise, n.torque_noise},
                             {r.force_bias, n.force_bias},
                             {r.torque_bias, n.torque_bias}};
  for (const auto& p : pairs) {
    EXPECT_GT(p[0], 0.0);
    EXPECT_NEAR(p[1], 3.0 * p[0], 1e-12 * p[1]);
  }
  EXPECT_EQ(n.encoder_counts_per_rev, r.encoder_counts_per_rev);
}

TEST(SensorConfig, ParsesTheFiguresAndThePlacement) {
  const SensorConfig c = ParseSensorConfig(
      Replace(kMinimal, "imu: {link: torso}",
              "seed: 42\nimu: {link: l_foot, xyz_m: [0.1, -0.2, 0.3], rpy_rad: [0, 0.5, 1]}"),
      "s.yaml");
  EXPECT_EQ(c.seed, 42u);
  EXPECT_EQ(c.imu_link, "l_foot");
  EXPECT_EQ(c.imu_xyz, (std::array<double, 3>{0.1, -0.2, 0.3}));
  EXPECT_EQ(c.imu_rpy, (std::array<double, 3>{0, 0.5, 1}));
  EXPECT_EQ(c.noise.gyro.noise_density, 1e-4);
  EXPECT_EQ(c.noise.accelerometer.bias, 0.01);
  EXPECT_EQ(c.noise.encoder_counts_per_rev, 4096);
  EXPECT_EQ(c.file, "s.yaml");
}

TEST(SensorConfig, ErrorsNameFileLineKeyAndValue) {
  // Unknown key, line 5.
  EXPECT_EQ(ParseError(Replace(kMinimal, "bias_random_walk: 0}", "bias_random_walk: 0, drift: 1}")),
            "s.yaml:5: presets[0].gyro.drift: 1: unknown key (expected one of: noise_density, "
            "bias, bias_random_walk)");
  std::string e = ParseError(Replace(kMinimal, "noise_density: 1e-4", "noise_density: -1e-4"));
  EXPECT_THAT(e, StartsWith("s.yaml:5: presets[0].gyro.noise_density: -1e-4: "));
  EXPECT_THAT(e, HasSubstr(">= 0"));
  e = ParseError(Replace(kMinimal, "    joint_rate: {noise_rad_s: 0}\n", ""));
  EXPECT_THAT(e, StartsWith("s.yaml:4: presets[0].joint_rate"));
  EXPECT_THAT(e, HasSubstr("missing"));
  e = ParseError(Replace(kMinimal, "preset: a", "preset: b"));
  EXPECT_EQ(e, "s.yaml:1: preset: b: no such preset (the file has a)");
  e = ParseError(kMinimal, "noisy");
  EXPECT_THAT(e, StartsWith("s.yaml:4: presets: "));
  EXPECT_THAT(e, HasSubstr("no preset noisy (--sensor-preset): the file has a"));
  const std::string minimal_preset =
      std::string(kMinimal).substr(std::string(kMinimal).find("  - name"));
  e = ParseError(kMinimal + minimal_preset);
  EXPECT_EQ(e, "s.yaml:10: presets[1].name: a: a second preset of this name");
  e = ParseError(Replace(kMinimal, "counts_per_rev: 4096", "counts_per_rev: 0.5"));
  EXPECT_THAT(e, StartsWith("s.yaml:7: presets[0].encoder.counts_per_rev: 0.5: "));
  e = ParseError(Replace(kMinimal, "imu: {link: torso}", "imu: {link: torso, xyz_m: [0, 0]}"));
  EXPECT_THAT(e, StartsWith("s.yaml:2: imu.xyz_m: "));
  // A preset that is not chosen is checked all the same.
  const std::string minimal = kMinimal;
  const std::string second =
      Replace(minimal.substr(minimal.find("  - name")), "name: a", "name: b");
  EXPECT_EQ(ParseError(minimal + second), "");
  e = ParseError(minimal + Replace(second, "force_bias_n: 0", "force_bias_n: x"));
  EXPECT_THAT(e, StartsWith("s.yaml:15: presets[1].force_torque.force_bias_n: x: "));
  try {
    LoadSensorConfig("/nonexistent/sensors.yaml");
    ADD_FAILURE() << "no error for a missing file";
  } catch (const SensorConfigError& err) {
    EXPECT_THAT(err.what(), StartsWith("/nonexistent/sensors.yaml: cannot open"));
  }
}

TEST(GaussianStream, IsStandardNormalAndReproducible) {
  GaussianStream a(7), b(7), c(8);
  const int n = 400000;
  std::vector<double> x(n);
  bool differs = false;
  for (int i = 0; i < n; ++i) {
    x[static_cast<std::size_t>(i)] = a.Next();
    const double y = b.Next();
    EXPECT_EQ(std::memcmp(&x[static_cast<std::size_t>(i)], &y, sizeof(double)), 0);
    if (c.Next() != y) differs = true;
  }
  EXPECT_TRUE(differs);
  double mean = 0.0, fourth = 0.0;
  for (double v : x) mean += v / n;
  const double sd = Std(x);
  for (double v : x) fourth += std::pow((v - mean) / sd, 4) / n;
  // Standard errors: mean 1/sqrt(n) = 1.6e-3, std 1/sqrt(2n) = 1.1e-3,
  // kurtosis sqrt(24/n) = 7.7e-3; bounds at about 4 of them.
  EXPECT_NEAR(mean, 0.0, 6.5e-3);
  EXPECT_NEAR(sd, 1.0, 4.5e-3);
  EXPECT_NEAR(fourth, 3.0, 0.031);  // a normal's kurtosis
}

TEST(QuantiseAngle, RoundsToTheNearestCount) {
  const std::int64_t counts = 131072;
  const double quantum = 2.0 * kPi / static_cast<double>(counts);
  EXPECT_DOUBLE_EQ(QuantiseAngle(5.0 * quantum + 0.49 * quantum, counts), 5.0 * quantum);
  EXPECT_DOUBLE_EQ(QuantiseAngle(-5.0 * quantum - 0.51 * quantum, counts), -6.0 * quantum);
  for (int i = 0; i < 10000; ++i) {
    const double q = -3.0 + 6.0 * i / 10000.0 + 1e-7;
    const double m = QuantiseAngle(q, counts);
    EXPECT_LE(std::abs(m - q), 0.5 * quantum * (1 + 1e-9));
    EXPECT_NEAR(std::remainder(m, quantum), 0.0, 1e-9 * quantum);
  }
  EXPECT_EQ(QuantiseAngle(0.123456789, 0), 0.123456789);
}

SensorReadings SomeIdealReadings() {
  SensorReadings r;
  r.time_s = 1.5;
  r.gyro = {0.1, -0.2, 0.3};
  r.accelerometer = {0.5, -0.4, 9.81};
  for (int j = 0; j < kSensorJoints; ++j) {
    r.joint_position[static_cast<std::size_t>(j)] = 0.1 * j - 0.55 + 1e-6 * j;
    r.joint_velocity[static_cast<std::size_t>(j)] = 0.3 - 0.05 * j;
  }
  for (std::size_t f = 0; f < 2; ++f) {
    for (std::size_t i = 0; i < 6; ++i) r.ankle_wrench[f][i] = 10.0 * f + i;
  }
  return r;
}

TEST(SensorModel, IdealReadsTheTruthWithEncodersWithinHalfACount) {
  const SensorNoise ideal = Shipped("ideal").noise;
  SensorModel model(ideal, 3, kPeriod);
  const SensorReadings truth = SomeIdealReadings();
  SensorReadings out;
  const double quantum = 2.0 * kPi / static_cast<double>(ideal.encoder_counts_per_rev);
  for (int k = 0; k < 100; ++k) {
    model.Measure(truth, &out);
    EXPECT_EQ(out.time_s, truth.time_s);
    EXPECT_EQ(out.gyro, truth.gyro);
    EXPECT_EQ(out.accelerometer, truth.accelerometer);
    EXPECT_EQ(out.joint_velocity, truth.joint_velocity);
    EXPECT_EQ(out.ankle_wrench, truth.ankle_wrench);
    for (std::size_t j = 0; j < out.joint_position.size(); ++j) {
      EXPECT_LE(std::abs(out.joint_position[j] - truth.joint_position[j]), 0.5 * quantum);
    }
  }
}

TEST(SensorModel, WhiteNoiseStdIsTheDensityTimesTheSquareRootOfTheRate) {
  const SensorNoise noise = Shipped("realistic").noise;
  SensorModel model(noise, 11, kPeriod);
  const SensorReadings truth = SomeIdealReadings();
  SensorReadings out;
  const int n = 100000;
  std::vector<double> gyro, accel, force, torque, rate, encoder;
  for (int k = 0; k < n; ++k) {
    model.Measure(truth, &out);
    // The white part: the reading less the truth and the bias it carries now.
    for (std::size_t i = 0; i < 3; ++i) {
      gyro.push_back(out.gyro[i] - truth.gyro[i] - model.gyro_bias()[i]);
      accel.push_back(out.accelerometer[i] - truth.accelerometer[i] -
                      model.accelerometer_bias()[i]);
    }
    for (std::size_t f = 0; f < 2; ++f) {
      for (std::size_t i = 0; i < 3; ++i) {
        torque.push_back(out.ankle_wrench[f][i] - truth.ankle_wrench[f][i] -
                         model.ankle_wrench_bias()[f][i]);
        force.push_back(out.ankle_wrench[f][3 + i] - truth.ankle_wrench[f][3 + i] -
                        model.ankle_wrench_bias()[f][3 + i]);
      }
    }
    for (std::size_t j = 0; j < out.joint_velocity.size(); ++j) {
      rate.push_back(out.joint_velocity[j] - truth.joint_velocity[j]);
      encoder.push_back(out.joint_position[j] - truth.joint_position[j]);
    }
  }
  const double rate_hz = 1.0 / kPeriod;
  // At least 3e5 samples each: the std's standard error is under 0.13 %;
  // the bounds are 1 %.
  EXPECT_NEAR(Rms(gyro) / (noise.gyro.noise_density * std::sqrt(rate_hz)), 1.0, 0.01);
  EXPECT_NEAR(Rms(accel) / (noise.accelerometer.noise_density * std::sqrt(rate_hz)), 1.0, 0.01);
  EXPECT_NEAR(Rms(force) / noise.force_noise, 1.0, 0.01);
  EXPECT_NEAR(Rms(torque) / noise.torque_noise, 1.0, 0.01);
  EXPECT_NEAR(Rms(rate) / noise.joint_rate_noise, 1.0, 0.01);
  // Encoders: noise then rounding to a count; the two add their variances
  // (noise sigma^2 + quantum^2 / 12) when the noise is not much under a count.
  const double quantum = 2.0 * kPi / static_cast<double>(noise.encoder_counts_per_rev);
  EXPECT_NEAR(Rms(encoder) /
                  std::sqrt(noise.encoder_noise * noise.encoder_noise + quantum * quantum / 12.0),
              1.0, 0.03);
}

TEST(SensorModel, BiasesStartAtTheirStdAndWalkAsTheSquareRootOfTime) {
  const SensorNoise noise = Shipped("realistic").noise;
  const int runs = 3000;
  const int n1 = 100, n2 = 400;  // samples: 0.1 s and 0.4 s
  std::vector<double> start, walk1, walk2, accel_start, force_start, torque_start;
  const SensorReadings truth;
  SensorReadings out;
  for (int r = 0; r < runs; ++r) {
    SensorModel model(noise, 1000 + static_cast<std::uint64_t>(r), kPeriod);
    const std::array<double, 3> b0 = model.gyro_bias();
    for (std::size_t i = 0; i < 3; ++i) {
      start.push_back(b0[i]);
      accel_start.push_back(model.accelerometer_bias()[i]);
      torque_start.push_back(model.ankle_wrench_bias()[0][i]);
      force_start.push_back(model.ankle_wrench_bias()[1][3 + i]);
    }
    for (int k = 1; k <= n2; ++k) {
      model.Measure(truth, &out);
      for (std::size_t i = 0; i < 3; ++i) {
        if (k == n1) walk1.push_back(model.gyro_bias()[i] - b0[i]);
        if (k == n2) walk2.push_back(model.gyro_bias()[i] - b0[i]);
      }
    }
  }
  // 9000 samples each: standard error of a std 0.75 %; bounds 3 %.
  EXPECT_NEAR(Rms(start) / noise.gyro.bias, 1.0, 0.03);
  EXPECT_NEAR(Rms(accel_start) / noise.accelerometer.bias, 1.0, 0.03);
  EXPECT_NEAR(Rms(torque_start) / noise.torque_bias, 1.0, 0.03);
  EXPECT_NEAR(Rms(force_start) / noise.force_bias, 1.0, 0.03);
  // A random walk of density K: std K sqrt(t) after t.
  const double k = noise.gyro.bias_random_walk;
  EXPECT_NEAR(Rms(walk1) / (k * std::sqrt(n1 * kPeriod)), 1.0, 0.03);
  EXPECT_NEAR(Rms(walk2) / (k * std::sqrt(n2 * kPeriod)), 1.0, 0.03);
  // Four times the time, twice the spread.
  EXPECT_NEAR(Rms(walk2) / Rms(walk1), 2.0, 0.1);
}

TEST(SensorModel, TheSameSeedGivesTheSameBytesAndAnotherSeedOthers) {
  const SensorNoise noise = Shipped("realistic").noise;
  SensorModel a(noise, 5, kPeriod), b(noise, 5, kPeriod), c(noise, 6, kPeriod);
  const SensorReadings truth = SomeIdealReadings();
  SensorReadings ra, rb, rc;
  int same_as_other_seed = 0;
  for (int k = 0; k < 1000; ++k) {
    a.Measure(truth, &ra);
    b.Measure(truth, &rb);
    c.Measure(truth, &rc);
    ASSERT_EQ(std::memcmp(&ra, &rb, sizeof(ra)), 0) << "sample " << k;
    if (ra.gyro == rc.gyro || ra.accelerometer == rc.accelerometer ||
        ra.ankle_wrench == rc.ankle_wrench || ra.joint_velocity == rc.joint_velocity) {
      ++same_as_other_seed;
    }
  }
  EXPECT_EQ(same_as_other_seed, 0);
}

TEST(SensorModel, MeasureAllocatesNothing) {
  SensorModel model(Shipped("noisy3x").noise, 9, kPeriod);
  const SensorReadings truth = SomeIdealReadings();
  SensorReadings out;
  model.Measure(truth, &out);
  testing::AllocationCounter counter;
  for (int k = 0; k < 100; ++k) model.Measure(truth, &out);
  EXPECT_EQ(counter.count(), 0);
}

}  // namespace
}  // namespace sim
}  // namespace mbc
