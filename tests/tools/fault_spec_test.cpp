// The fault specification of `mbc faults` and `mbc run --faults`: the list
// and YAML forms, units, and one clear error per bad item.
#include "mbc/faults/fault_spec.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace mbc::faults {
namespace {

using ::testing::HasSubstr;

std::string ErrorOf(const std::string& text) {
  try {
    ParseFaultSpec(text);
  } catch (const FaultSpecError& e) {
    return e.what();
  }
  return "";
}

TEST(FaultSpec, ListForm) {
  const FaultSpec s = ParseFaultSpec(
      "state.drop=0.1, command.jitter=0-5ms,state.blackout=2.0+0.05,seed=7,"
      "command.delay=2ms,state.duplicate=0.01,state.reorder=0.02,command.corrupt=1");
  EXPECT_EQ(s.seed, 7u);
  const LinkFaults& st = s.of(Link::kState);
  const LinkFaults& cmd = s.of(Link::kCommand);
  EXPECT_DOUBLE_EQ(st.drop, 0.1);
  EXPECT_DOUBLE_EQ(st.duplicate, 0.01);
  EXPECT_DOUBLE_EQ(st.reorder, 0.02);
  ASSERT_EQ(st.blackouts.size(), 1u);
  EXPECT_DOUBLE_EQ(st.blackouts[0].start_s, 2.0);
  EXPECT_DOUBLE_EQ(st.blackouts[0].duration_s, 0.05);
  EXPECT_DOUBLE_EQ(cmd.jitter_min_s, 0.0);
  EXPECT_DOUBLE_EQ(cmd.jitter_max_s, 0.005);
  EXPECT_DOUBLE_EQ(cmd.delay_s, 0.002);
  EXPECT_DOUBLE_EQ(cmd.corrupt, 1.0);
  EXPECT_EQ(cmd.drop, 0.0);
  EXPECT_TRUE(s.any());
  EXPECT_TRUE(s.loses());
  EXPECT_FALSE(ParseFaultSpec("command.jitter=1ms").loses());
}

TEST(FaultSpec, UnitsAndRepeatedBlackouts) {
  const FaultSpec s =
      ParseFaultSpec("state.blackout=2s+50ms,state.blackout=3+0.1,command.jitter=500us-0.002");
  ASSERT_EQ(s.of(Link::kState).blackouts.size(), 2u);
  EXPECT_DOUBLE_EQ(s.of(Link::kState).blackouts[0].duration_s, 0.05);
  EXPECT_DOUBLE_EQ(s.of(Link::kState).blackouts[1].start_s, 3.0);
  EXPECT_DOUBLE_EQ(s.of(Link::kCommand).jitter_min_s, 0.0005);
  EXPECT_DOUBLE_EQ(s.of(Link::kCommand).jitter_max_s, 0.002);
  // A bare maximum is jitter from zero; "1-3ms" puts both ends in ms.
  EXPECT_DOUBLE_EQ(ParseFaultSpec("state.jitter=3ms").of(Link::kState).jitter_max_s, 0.003);
  EXPECT_DOUBLE_EQ(ParseFaultSpec("state.jitter=1-3ms").of(Link::kState).jitter_min_s, 0.001);
  EXPECT_EQ(ParseFaultSpec("seed=18446744073709551615").seed, 18446744073709551615ull);
}

TEST(FaultSpec, CanonicalFormReadsBack) {
  const FaultSpec s =
      ParseFaultSpec("seed=3,command.drop=0.1,command.jitter=0-5ms,state.blackout=2+0.05");
  const std::string text = FormatFaultSpec(s);
  EXPECT_EQ(text, "seed=3,state.blackout=2+0.05,command.drop=0.1,command.jitter=0-0.005");
  EXPECT_EQ(FormatFaultSpec(ParseFaultSpec(text)), text);
}

TEST(FaultSpec, BadItemsNameTheItemAndTheValue) {
  EXPECT_EQ(ErrorOf("state.dorp=0.1"),
            "state.dorp: unknown fault 'dorp' (one of drop, duplicate, reorder, corrupt, delay, "
            "jitter, blackout)");
  EXPECT_EQ(ErrorOf("state.drop=1.5"), "state.drop: 1.5: expected a probability in [0, 1]");
  EXPECT_EQ(ErrorOf("state.drop=-0.1"), "state.drop: -0.1: expected a probability in [0, 1]");
  EXPECT_EQ(ErrorOf("state.drop=10%"), "state.drop: 10%: expected a probability in [0, 1]");
  EXPECT_THAT(ErrorOf("command.jitter=5-1ms"),
              HasSubstr("command.jitter: 5-1ms: expected MIN-MAX"));
  EXPECT_THAT(ErrorOf("command.delay=2min"), HasSubstr("command.delay: 2min: expected a duration"));
  EXPECT_THAT(ErrorOf("state.blackout=2.0"),
              HasSubstr("state.blackout: 2.0: expected START+LENGTH"));
  EXPECT_THAT(ErrorOf("state.blackout=2.0+0"), HasSubstr("LENGTH > 0"));
  EXPECT_EQ(ErrorOf("seed=-1"), "seed: -1: expected an unsigned integer");
  EXPECT_THAT(ErrorOf("plate.drop=0.1"), HasSubstr("plate.drop: unknown item"));
  EXPECT_THAT(ErrorOf("plate.drop=0.1"), HasSubstr("sensors.SENSOR.FAULT"));
  EXPECT_THAT(ErrorOf("state=0.1"), HasSubstr("state: expected state.FAULT"));
  EXPECT_THAT(ErrorOf("state.drop"), HasSubstr("state.drop: expected ITEM=VALUE"));
  EXPECT_THAT(ErrorOf("state.drop=0.1,,seed=2"), HasSubstr("two commas in a row"));
  EXPECT_THAT(ErrorOf(""), HasSubstr("no faults given"));
  EXPECT_THAT(ErrorOf("state.drop=nan"), HasSubstr("expected a probability"));
}

TEST(FaultSpec, YamlFile) {
  const std::string dir = ::testing::TempDir();
  const std::string path = dir + "faults_test.yaml";
  std::ofstream(path) << "seed: 9\n"
                         "state:\n"
                         "  drop: 0.05\n"
                         "  blackout: [2.0+0.05, 4+10ms]\n"
                         "command: {jitter: 0-5ms, duplicate: 0.1}\n";
  const FaultSpec s = ParseFaultSpec(path);
  EXPECT_EQ(s.seed, 9u);
  EXPECT_DOUBLE_EQ(s.of(Link::kState).drop, 0.05);
  ASSERT_EQ(s.of(Link::kState).blackouts.size(), 2u);
  EXPECT_DOUBLE_EQ(s.of(Link::kState).blackouts[1].duration_s, 0.01);
  EXPECT_DOUBLE_EQ(s.of(Link::kCommand).jitter_max_s, 0.005);
  EXPECT_DOUBLE_EQ(s.of(Link::kCommand).duplicate, 0.1);

  const std::string bad = dir + "faults_bad.yaml";
  std::ofstream(bad) << "seed: 9\nstate:\n  drop: 0.05\n  dorp: 0.1\n";
  EXPECT_EQ(ErrorOf(bad), bad +
                              ":4: state.dorp: 0.1: unknown key (expected one of: drop, duplicate, "
                              "reorder, corrupt, delay, jitter, blackout)");
  std::ofstream(bad) << "seed: 9\ncommand:\n  drop: 2\n";
  EXPECT_EQ(ErrorOf(bad), bad + ":3: command.drop: 2: expected a probability in [0, 1]");
  std::ofstream(bad) << "sead: 9\n";
  EXPECT_EQ(ErrorOf(bad),
            bad + ":1: sead: 9: unknown key (expected one of: seed, state, command, sensors)");
  std::ofstream(bad) << "state: [1, 2\n";
  EXPECT_THAT(ErrorOf(bad), HasSubstr("invalid YAML"));
  EXPECT_EQ(ErrorOf(bad).rfind(bad + ":", 0), 0u);
  std::ofstream(bad) << "seed: -1\n";
  EXPECT_EQ(ErrorOf(bad), bad + ":1: seed: -1: expected an unsigned integer");
  std::ofstream(bad) << "seed: [1]\n";
  EXPECT_EQ(ErrorOf(bad), bad + ":1: seed: [1]: must be a single value");
  std::ofstream(bad) << "state:\n  blackout:\n    - 2.0+0.05\n    - 3.0\n";
  EXPECT_EQ(ErrorOf(bad), bad +
                              ":4: state.blackout[1]: 3.0: expected START+LENGTH of simulation "
                              "time with LENGTH > 0 (e.g. 2.0+50ms)");
  std::ofstream(bad) << "command:\n  drop: [0.1]\n";
  EXPECT_EQ(ErrorOf(bad), bad + ":2: command.drop: [0.1]: must be a single value");
  std::ofstream(bad) << "command: 0.1\n";
  EXPECT_EQ(ErrorOf(bad), bad + ":1: command: 0.1: must be a mapping");
  std::ofstream(bad) << "state: {drop: 0.1, drop: 0.2}\n";
  EXPECT_EQ(ErrorOf(bad), bad + ":1: state.drop: 0.2: repeated key (first on line 1)");
  EXPECT_EQ(ErrorOf(dir + "missing.yaml"), dir + "missing.yaml: cannot open fault file");
  std::filesystem::remove(path);
  std::filesystem::remove(bad);
}

TEST(FaultSpec, SensorFaultsInTheListForm) {
  const FaultSpec s = ParseFaultSpec(
      "sensors.gyro.freeze=2.0+0.5,sensors.accel.saturate=2.0+500ms,"
      "sensors.ft_left.nan=1+0.2,sensors.ft_left.nan=3+10ms,sensors.encoders.saturate=1+0.1@2.5,"
      "sensors.ft_right.freeze=0.5+0.25");
  ASSERT_EQ(s.of(SensorId::kGyro).freeze.size(), 1u);
  EXPECT_DOUBLE_EQ(s.of(SensorId::kGyro).freeze[0].start_s, 2.0);
  EXPECT_DOUBLE_EQ(s.of(SensorId::kGyro).freeze[0].duration_s, 0.5);
  ASSERT_EQ(s.of(SensorId::kAccel).saturate.size(), 1u);
  EXPECT_DOUBLE_EQ(s.of(SensorId::kAccel).saturate[0].window.duration_s, 0.5);
  EXPECT_EQ(s.of(SensorId::kAccel).saturate[0].level, 0.0);  // the full scale
  ASSERT_EQ(s.of(SensorId::kFtLeft).nan.size(), 2u);
  EXPECT_DOUBLE_EQ(s.of(SensorId::kFtLeft).nan[1].duration_s, 0.01);
  EXPECT_DOUBLE_EQ(s.of(SensorId::kEncoders).saturate[0].level, 2.5);
  EXPECT_EQ(s.of(SensorId::kFtRight).freeze.size(), 1u);
  EXPECT_TRUE(s.any_sensor());
  EXPECT_TRUE(s.any());
  // They change readings and lose no message: allowed in lockstep.
  EXPECT_FALSE(s.loses());
  EXPECT_FALSE(ParseFaultSpec("state.delay=1ms").any_sensor());
  const std::string text = FormatFaultSpec(s);
  EXPECT_EQ(text,
            "seed=1,sensors.gyro.freeze=2+0.5,sensors.accel.saturate=2+0.5,"
            "sensors.encoders.saturate=1+0.1@2.5,sensors.ft_left.nan=1+0.2,"
            "sensors.ft_left.nan=3+0.01,sensors.ft_right.freeze=0.5+0.25");
  EXPECT_EQ(FormatFaultSpec(ParseFaultSpec(text)), text);
}

TEST(FaultSpec, BadSensorItemsNameTheItemAndTheValue) {
  EXPECT_EQ(ErrorOf("sensors.gyro=2+1"), "sensors.gyro: expected sensors.SENSOR.FAULT");
  EXPECT_EQ(ErrorOf("sensors.sonar.nan=2+1"),
            "sensors.sonar.nan: unknown sensor 'sonar' (one of gyro, accel, encoders, ft_left, "
            "ft_right)");
  EXPECT_EQ(ErrorOf("sensors.gyro.melt=2+1"),
            "sensors.gyro.melt: unknown sensor fault 'melt' (one of freeze, saturate, nan)");
  EXPECT_EQ(ErrorOf("sensors.gyro.freeze=2"),
            "sensors.gyro.freeze: 2: expected START+LENGTH of simulation time with LENGTH > 0 "
            "(e.g. 2.0+50ms)");
  EXPECT_THAT(ErrorOf("sensors.accel.nan=2+0"), HasSubstr("sensors.accel.nan: 2+0: "));
  EXPECT_THAT(ErrorOf("sensors.accel.nan=-1+1"), HasSubstr("expected START+LENGTH"));
  EXPECT_EQ(ErrorOf("sensors.accel.saturate=2+1@0"),
            "sensors.accel.saturate: 2+1@0: expected START+LENGTH@LEVEL with LEVEL > 0 in the "
            "sensor's unit (e.g. 2.0+0.5@10)");
  EXPECT_THAT(ErrorOf("sensors.accel.saturate=2+1@5ms"), HasSubstr("LEVEL > 0"));
  EXPECT_THAT(ErrorOf("sensors.accel.saturate=2+1@nan"), HasSubstr("LEVEL > 0"));
  EXPECT_THAT(ErrorOf("sensors.accel.saturate=2@1"),
              HasSubstr("sensors.accel.saturate: 2@1: expected START+LENGTH"));
}

TEST(FaultSpec, SensorFaultsInAYamlFile) {
  const std::string dir = ::testing::TempDir();
  const std::string path = dir + "sensor_faults_test.yaml";
  std::ofstream(path) << "seed: 2\n"
                         "sensors:\n"
                         "  gyro: {freeze: [2.0+0.5, 4+10ms]}\n"
                         "  ft_right:\n"
                         "    saturate: 1+0.2@500\n"
                         "    nan: 3+0.1\n";
  const FaultSpec s = ParseFaultSpec(path);
  EXPECT_EQ(s.of(SensorId::kGyro).freeze.size(), 2u);
  EXPECT_DOUBLE_EQ(s.of(SensorId::kFtRight).saturate[0].level, 500.0);
  EXPECT_EQ(s.of(SensorId::kFtRight).nan.size(), 1u);
  EXPECT_FALSE(s.of(Link::kState).any());
  const std::string bad = dir + "sensor_faults_bad.yaml";
  std::ofstream(bad) << "sensors:\n  gyro: {freeze: 2.0}\n";
  EXPECT_EQ(ErrorOf(bad), bad +
                              ":2: sensors.gyro.freeze: 2.0: expected START+LENGTH of simulation "
                              "time with LENGTH > 0 (e.g. 2.0+50ms)");
  std::ofstream(bad) << "sensors:\n  sonar: {nan: 1+1}\n";
  EXPECT_EQ(ErrorOf(bad), bad +
                              ":2: sensors.sonar: {nan: 1+1}: unknown key (expected one of: gyro, "
                              "accel, encoders, ft_left, ft_right)");
  std::ofstream(bad) << "sensors:\n  accel:\n    saturate:\n      - 1+1\n      - 2+1@-3\n";
  EXPECT_THAT(ErrorOf(bad), HasSubstr(":5: sensors.accel.saturate[1]: 2+1@-3: expected START"));
  std::ofstream(bad) << "sensors:\n  accel: {melt: 1+1}\n";
  EXPECT_THAT(ErrorOf(bad), HasSubstr(":2: sensors.accel.melt: 1+1: unknown key"));
  std::filesystem::remove(path);
  std::filesystem::remove(bad);
}

}  // namespace
}  // namespace mbc::faults
