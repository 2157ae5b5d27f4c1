// MBC_SENSORS in a closed-loop run (`mbc run --in-process`, the balance
// controller standing on flat ground): one message per state with its seq;
// with the `ideal` preset, standing still, the accelerometer reads gravity in
// IMU axes, the gyro the base rate, the encoders the joint angles within half
// a count, and the ankles carry the weight above them; the controller's
// commands are the same whatever the sensors' noise (it does not read them);
// a preset the file lacks stops the run with the file and line.
#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "mbc/bus/channels.h"
#include "mbc/bus/inbox.h"
#include "mbc/lcmt_robot_state.hpp"
#include "mbc/lcmt_sensors.hpp"
#include "mbc/lcmt_sim_truth.hpp"
#include "run_command.h"

namespace {

namespace fs = std::filesystem;

constexpr double kG = 9.81;
constexpr double kPi = 3.14159265358979323846;

/// A standing scenario of `duration_s` in the test's temporary folder.
std::string StandScenario(double duration_s) {
  const std::string path = ::testing::TempDir() + "mbc_sensors_stand.yaml";
  std::ofstream(path) << "name: stand\nduration_s: " << duration_s
                      << "\nclock: lockstep\nstance: double\n";
  return path;
}

mbc::testing::CommandResult RunInProcess(const std::string& scenario, const std::string& out,
                                         const std::string& extra) {
  fs::remove_all(out);
  return mbc::testing::RunCommand(std::string(MBC_CLI) + " run " + scenario + " --out " + out +
                                  " --quiet --in-process " + extra);
}

nlohmann::json Summary(const std::string& out) {
  std::ifstream in(out + "/summary.json");
  return in ? nlohmann::json::parse(in, nullptr, false)
            : nlohmann::json(nlohmann::json::value_t::discarded);
}

struct Logged {
  std::map<std::int64_t, mbc::lcmt_robot_state> states;
  std::map<std::int64_t, mbc::lcmt_sensors> sensors;
  std::map<std::int64_t, mbc::lcmt_sim_truth> truths;
};

Logged ReadLog(const std::string& path) {
  Logged out;
  lcm::LogFile log(path, "r");
  EXPECT_TRUE(log.good()) << path;
  if (!log.good()) return out;
  for (const lcm::LogEvent* ev = log.readNextEvent(); ev != nullptr; ev = log.readNextEvent()) {
    const auto size = static_cast<std::size_t>(ev->datalen);
    if (ev->channel == mbc::bus::kStateChannel) {
      mbc::lcmt_robot_state m;
      EXPECT_TRUE(mbc::bus::DecodeExact(ev->data, size, &m));
      out.states[m.seq] = m;
    } else if (ev->channel == mbc::bus::kSensorsChannel) {
      mbc::lcmt_sensors m;
      EXPECT_TRUE(mbc::bus::DecodeExact(ev->data, size, &m));
      EXPECT_EQ(out.sensors.count(m.seq), 0u) << "seq " << m.seq << " twice";
      out.sensors[m.seq] = m;
    } else if (ev->channel == mbc::bus::kSimTruthChannel) {
      mbc::lcmt_sim_truth m;
      EXPECT_TRUE(mbc::bus::DecodeExact(ev->data, size, &m));
      out.truths[m.seq] = m;
    }
  }
  return out;
}

TEST(SensorsRun, IdealSensorsStandingStillReadGravityTheStateAndTheWeight) {
  const std::string out = ::testing::TempDir() + "mbc_sensors_ideal";
  const mbc::testing::CommandResult r =
      RunInProcess(StandScenario(3.0), out, "--sim-arg=--sensor-preset=ideal");
  ASSERT_EQ(r.status, 0) << r.output;
  const Logged log = ReadLog(out + "/log.lcm");
  ASSERT_FALSE(log.states.empty());
  ASSERT_EQ(log.sensors.size(), log.states.size());
  // The shipped IMU: on the torso (the base), 0.2 m above its origin, axes
  // parallel to it. Feet: the links below the ankle roll joints, 1 kg each
  // in models/biped.urdf; the robot 52 kg.
  const double weight_above = (52.0 - 2.0 * 1.0) * kG;
  const double half_count = kPi / 131072.0;
  double worst_accel = 0.0, worst_gyro = 0.0, worst_encoder = 0.0, worst_force = 0.0;
  double worst_com_accel = 0.0;
  int looked = 0;
  for (const auto& [seq, s] : log.sensors) {
    ASSERT_EQ(log.states.count(seq), 1u) << seq;
    const mbc::lcmt_robot_state& x = log.states.at(seq);
    EXPECT_EQ(s.utime, x.utime);
    if (s.utime < 2000000 || log.truths.count(seq - 1) == 0 || log.truths.count(seq + 1) == 0) {
      continue;  // settled after 2 s
    }
    ++looked;
    const Eigen::Matrix3d R_WI =
        Eigen::Quaterniond(x.q[3], x.q[4], x.q[5], x.q[6]).normalized().toRotationMatrix();
    const Eigen::Vector3d gravity_I = R_WI.transpose() * Eigen::Vector3d(0, 0, kG);
    worst_accel = std::max(
        worst_accel,
        (Eigen::Vector3d(s.accelerometer[0], s.accelerometer[1], s.accelerometer[2]) - gravity_I)
            .norm());
    const Eigen::Vector3d w_I = R_WI.transpose() * Eigen::Vector3d(x.v[3], x.v[4], x.v[5]);
    worst_gyro =
        std::max(worst_gyro, (Eigen::Vector3d(s.gyro[0], s.gyro[1], s.gyro[2]) - w_I).norm());
    for (int j = 0; j < 12; ++j) {
      worst_encoder = std::max(worst_encoder, std::abs(s.joint_position[j] - x.q[7 + j]));
      EXPECT_EQ(s.joint_velocity[j], x.v[6 + j]);
    }
    // Flat ground, feet flat: foot z is world z.
    worst_force =
        std::max(worst_force, std::abs(s.ankle_wrench[0][5] + s.ankle_wrench[1][5] - weight_above));
    const double a_com_z =
        (log.truths.at(seq + 1).com_velocity[2] - log.truths.at(seq - 1).com_velocity[2]) / 2e-3;
    worst_com_accel = std::max(worst_com_accel, std::abs(a_com_z));
  }
  ASSERT_GT(looked, 900);
  EXPECT_LT(worst_gyro, 1e-12);
  EXPECT_LE(worst_encoder, half_count);
  // Standing still: the CoM accelerates by under 1e-5 m/s^2 (seen 2e-6), so
  // the bodies above the ankles need M a_com < 5e-4 N beyond their weight,
  // and the IMU's own acceleration is as small (seen 4.6e-6 m/s^2; the
  // ankles' sum within 1.0e-4 N of 490.5 N). Bounds: 1e-4 m/s^2, 0.01 N
  // (the feet's tilt on the compliant contact included).
  EXPECT_LT(worst_com_accel, 1e-5);
  EXPECT_LT(worst_accel, 1e-4);
  EXPECT_LT(worst_force, 0.01);
}

TEST(SensorsRun, TheCommandsDoNotDependOnTheSensorsNoise) {
  const std::string scenario = StandScenario(1.0);
  std::string hash;
  for (const char* preset : {"ideal", "realistic", "noisy3x"}) {
    const std::string out = ::testing::TempDir() + "mbc_sensors_" + preset;
    const mbc::testing::CommandResult r =
        RunInProcess(scenario, out, std::string("--sim-arg=--sensor-preset=") + preset);
    ASSERT_EQ(r.status, 0) << preset << ": " << r.output;
    const nlohmann::json summary = Summary(out);
    ASSERT_TRUE(summary.is_object()) << preset;
    if (hash.empty()) hash = summary["command_stream_hash"].get<std::string>();
    EXPECT_EQ(summary["command_stream_hash"].get<std::string>(), hash) << preset;
    EXPECT_EQ(summary["log"]["messages"][mbc::bus::kSensorsChannel],
              summary["log"]["messages"][mbc::bus::kStateChannel])
        << preset;
  }
}

TEST(SensorsRun, AnUnknownPresetStopsTheRunNamingTheFile) {
  const std::string out = ::testing::TempDir() + "mbc_sensors_unknown";
  const mbc::testing::CommandResult r =
      RunInProcess(StandScenario(1.0), out, "--sim-arg=--sensor-preset=nope");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("config/sensors.yaml:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no preset nope (--sensor-preset): the file has ideal, realistic or "
                          "noisy3x"),
            std::string::npos)
      << r.output;
}

}  // namespace
