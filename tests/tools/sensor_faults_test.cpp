// The sensor faults of the fault injector (tools/faults/src/sensor_faults.cpp):
// which readings a freeze, saturate or nan window changes, and that the
// changed sample is sealed again as the simulator seals it.
#include "mbc/faults/sensor_faults.h"

#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "mbc/bus/inbox.h"
#include "mbc/bus/seal.h"

namespace mbc::faults {
namespace {

/// A sample at time t [s] whose every reading differs from one sample to the next.
lcmt_sensors Sample(double t) {
  lcmt_sensors m{};
  m.utime = std::llround(t * 1e6);
  m.run_id = 5;
  m.seq = std::llround(t * 1e3);
  for (int i = 0; i < 3; ++i) {
    m.gyro[i] = 0.1 * (i + 1) + t;
    m.accelerometer[i] = (i == 2 ? 9.8 : -0.2) + t;
  }
  for (int j = 0; j < 12; ++j) {
    m.joint_position[j] = 0.01 * j - t;
    m.joint_velocity[j] = -0.02 * j + t;
  }
  for (int f = 0; f < 2; ++f) {
    for (int i = 0; i < 6; ++i) m.ankle_wrench[f][i] = (i == 5 ? 250.0 : -3.0) + 10 * f + t;
  }
  return m;
}

std::vector<std::uint8_t> Sealed(lcmt_sensors m) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  EXPECT_GT(bus::EncodeSealed(&m, bytes.data(), static_cast<int>(bytes.size())), 0);
  return bytes;
}

/// Runs samples at 1 ms from 0 to end_s through a faulter; the decoded outputs.
std::vector<lcmt_sensors> Through(SensorFaulter* f, double end_s) {
  std::vector<lcmt_sensors> out;
  std::vector<std::uint8_t> bytes;
  for (int k = 0; k * 1e-3 < end_s - 1e-12; ++k) {
    const std::vector<std::uint8_t> in = Sealed(Sample(k * 1e-3));
    f->Apply(in.data(), in.size(), &bytes);
    EXPECT_TRUE(bus::SealIntact(bytes.data(), bytes.size())) << k;
    lcmt_sensors m{};
    EXPECT_TRUE(bus::DecodeExact(bytes.data(), bytes.size(), &m)) << k;
    out.push_back(m);
  }
  return out;
}

TEST(SensorFaulter, FreezeRepeatsTheLastReadingBeforeTheWindowOnlyForThatSensor) {
  SensorFaulter f(ParseFaultSpec("sensors.gyro.freeze=0.010+0.005"));
  const std::vector<lcmt_sensors> out = Through(&f, 0.03);
  for (int k = 0; k < 30; ++k) {
    const lcmt_sensors truth = Sample(k * 1e-3);
    const bool frozen = k >= 10 && k < 15;
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(out[k].gyro[i], frozen ? Sample(9 * 1e-3).gyro[i] : truth.gyro[i]) << k;
      EXPECT_EQ(out[k].accelerometer[i], truth.accelerometer[i]) << k;
    }
    EXPECT_EQ(out[k].ankle_wrench[1][5], truth.ankle_wrench[1][5]);
    EXPECT_EQ(out[k].seq, truth.seq);
  }
  EXPECT_EQ(f.counters().received, 30);
  EXPECT_EQ(f.counters().changed, 5);
  EXPECT_EQ(f.counters().frozen[index(SensorId::kGyro)], 5);
  EXPECT_EQ(f.counters().frozen[index(SensorId::kAccel)], 0);
}

TEST(SensorFaulter, SaturateSetsEveryValueToTheFullScaleWithItsSign) {
  SensorFaulter f(
      ParseFaultSpec("sensors.accel.saturate=0.002+0.002,sensors.encoders.saturate=0.002+0.001,"
                     "sensors.ft_left.saturate=0.003+0.001@500"));
  const std::vector<lcmt_sensors> out = Through(&f, 0.006);
  for (int k : {2, 3}) {
    EXPECT_EQ(out[k].accelerometer[0], -156.9) << k;  // the reading was negative
    EXPECT_EQ(out[k].accelerometer[2], 156.9) << k;
    EXPECT_EQ(out[k].gyro[0], Sample(k * 1e-3).gyro[0]) << k;
  }
  EXPECT_EQ(out[2].joint_position[0], -3.14159);  // -t, t > 0: negative
  EXPECT_EQ(out[2].joint_position[5], 3.14159);
  EXPECT_EQ(out[2].joint_velocity[0], 50.0);
  EXPECT_EQ(out[3].joint_position[5], Sample(3 * 1e-3).joint_position[5]);
  EXPECT_EQ(out[3].ankle_wrench[0][0], -500.0);
  EXPECT_EQ(out[3].ankle_wrench[0][5], 500.0);
  EXPECT_EQ(out[3].ankle_wrench[1][5], Sample(3 * 1e-3).ankle_wrench[1][5]);
  EXPECT_EQ(out[4].accelerometer[2], Sample(4 * 1e-3).accelerometer[2]);
  EXPECT_EQ(f.counters().saturated[index(SensorId::kAccel)], 2);
  EXPECT_EQ(f.counters().saturated[index(SensorId::kEncoders)], 1);
  EXPECT_EQ(f.counters().saturated[index(SensorId::kFtLeft)], 1);
  EXPECT_EQ(f.counters().changed, 2);
}

TEST(SensorFaulter, NanMakesEveryValueOfTheSensorNaN) {
  SensorFaulter f(ParseFaultSpec("sensors.ft_right.nan=0.001+0.002"));
  const std::vector<lcmt_sensors> out = Through(&f, 0.004);
  for (int k = 0; k < 4; ++k) {
    for (int i = 0; i < 6; ++i) {
      EXPECT_EQ(std::isnan(out[k].ankle_wrench[1][i]), k == 1 || k == 2) << k << " " << i;
      EXPECT_FALSE(std::isnan(out[k].ankle_wrench[0][i]));
    }
  }
  EXPECT_EQ(f.counters().nan[index(SensorId::kFtRight)], 2);
}

TEST(SensorFaulter, FreezeWinsOverNanAndABrokenSealIsHandedOnUnchanged) {
  SensorFaulter f(ParseFaultSpec("sensors.gyro.nan=0.001+0.003,sensors.gyro.freeze=0.002+0.001"));
  const std::vector<lcmt_sensors> out = Through(&f, 0.004);
  EXPECT_TRUE(std::isnan(out[1].gyro[0]));
  // Frozen at the last reading handed on: sample 1's, a NaN.
  EXPECT_TRUE(std::isnan(out[2].gyro[0]));
  EXPECT_TRUE(std::isnan(out[3].gyro[0]));
  EXPECT_EQ(f.counters().frozen[0], 1);
  EXPECT_EQ(f.counters().nan[0], 2);

  SensorFaulter g(ParseFaultSpec("sensors.gyro.nan=0+1"));
  std::vector<std::uint8_t> in = Sealed(Sample(0.5));
  in[20] ^= 0x10;  // a change the seal catches
  std::vector<std::uint8_t> out_bytes;
  g.Apply(in.data(), in.size(), &out_bytes);
  EXPECT_EQ(out_bytes, in);
  EXPECT_EQ(g.counters().passed_unsealed, 1);
  EXPECT_EQ(g.counters().changed, 0);
  const std::uint8_t junk[3] = {1, 2, 3};
  g.Apply(junk, sizeof(junk), &out_bytes);
  EXPECT_EQ(out_bytes.size(), 3u);
  EXPECT_EQ(g.counters().passed_unsealed, 2);
}

}  // namespace
}  // namespace mbc::faults
