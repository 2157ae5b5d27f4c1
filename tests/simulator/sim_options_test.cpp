// mbc-sim's options through the one parser that mbc-sim and in-process runs
// share: values, the names given, refusals, and what they choose of SimConfig.
#include "mbc/sim_service/sim_options.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace mbc {
namespace sim {
namespace {

using ::testing::HasSubstr;

TEST(SimOptions, ParsesAsMbcSimDoesAndNamesWhatWasGiven) {
  SimOptions opt;
  std::vector<std::string> given;
  std::string error;
  ASSERT_TRUE(ParseSimOptions(
      {"--integrator=rk-merson", "--sensor-preset", "ideal", "--sensor-seed=42", "--hold-time=0.5"},
      &opt, &given, &error))
      << error;
  EXPECT_EQ(opt.integrator, "rk-merson");
  EXPECT_EQ(opt.sensor_preset, "ideal");
  EXPECT_EQ(opt.sensor_seed, 42u);
  EXPECT_TRUE(opt.sensor_seed_given);
  EXPECT_EQ(opt.hold_time, 0.5);
  EXPECT_EQ(given, (std::vector<std::string>{"--hold-time", "--integrator", "--sensor-preset",
                                             "--sensor-seed"}));
  SimOptions defaults;
  ASSERT_TRUE(ParseSimOptions({}, &defaults, &given, &error));
  EXPECT_TRUE(given.empty());
  EXPECT_FALSE(defaults.sensor_seed_given);
}

TEST(SimOptions, RefusesWhatMbcSimRefuses) {
  SimOptions opt;
  std::vector<std::string> given;
  std::string error;
  EXPECT_FALSE(ParseSimOptions({"--no-such-option"}, &opt, &given, &error));
  EXPECT_THAT(error, HasSubstr("--no-such-option"));
  EXPECT_FALSE(ParseSimOptions({"--sensor-seed=-3"}, &opt, &given, &error));
  EXPECT_FALSE(ParseSimOptions({"--hold-time=-1"}, &opt, &given, &error));
}

TEST(SimOptions, ChooseTheIntegratorAndTheSensors) {
  SimOptions opt;
  std::vector<std::string> given;
  std::string error;
  ASSERT_TRUE(ParseSimOptions(
      {"--integrator=rk-merson", "--accuracy=1e-5", "--sensor-preset=noisy3x", "--sensor-seed=7"},
      &opt, &given, &error));
  SimConfig config;
  ASSERT_TRUE(ApplySimOptions(opt, &config, &error)) << error;
  EXPECT_EQ(config.integrator, IntegratorKind::kRungeKuttaMerson);
  EXPECT_EQ(config.accuracy, 1e-5);
  EXPECT_EQ(config.sensors.preset, "noisy3x");
  EXPECT_EQ(config.sensors.seed, 7u);
  EXPECT_EQ(config.sensors.file, DefaultSensorConfigPath());
  // Without the options: the file's preset and seed.
  SimOptions none;
  ASSERT_TRUE(ApplySimOptions(none, &config, &error)) << error;
  EXPECT_EQ(config.sensors.preset, "realistic");
  EXPECT_EQ(config.sensors.seed, 1u);
  none.integrator = "euler";
  EXPECT_FALSE(ApplySimOptions(none, &config, &error));
  EXPECT_EQ(error, "--integrator: euler: unknown integrator");
  none.integrator = "rk3";
  none.sensors = "/nonexistent.yaml";
  EXPECT_FALSE(ApplySimOptions(none, &config, &error));
  EXPECT_THAT(error, HasSubstr("/nonexistent.yaml: cannot open"));
}

}  // namespace
}  // namespace sim
}  // namespace mbc
