#include "mbc/simulator/scenario.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

namespace mbc {
namespace {

using ::testing::HasSubstr;

std::string Error(const std::string& text) {
  try {
    ParseScenario(text, "scenario.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "(no error)";
}

const char* kMinimal = "name: t\nduration_s: 1.0\n";

TEST(Scenario, DefaultsForOmittedKeys) {
  const Scenario s = ParseScenario(kMinimal, "scenario.yaml");
  EXPECT_EQ(s.name, "t");
  EXPECT_DOUBLE_EQ(s.duration_s, 1.0);
  EXPECT_EQ(s.clock, ClockMode::kLockstep);
  EXPECT_EQ(s.stance, Stance::kDouble);
  EXPECT_DOUBLE_EQ(s.control_period_s, 0.001);
  for (const PlateSpec& p : s.plates) {
    EXPECT_DOUBLE_EQ(p.roll_deg, 0.0);
    EXPECT_DOUBLE_EQ(p.pitch_deg, 0.0);
    EXPECT_DOUBLE_EQ(p.friction, 0.8);
    EXPECT_FALSE(p.moving());
  }
  EXPECT_EQ(s.initial, InitialState::kAtRest);
  EXPECT_TRUE(s.pushes.empty());
  EXPECT_EQ(s.controller.mode, ControllerMode::kBalance);
}

TEST(Scenario, DesignExampleParses) {
  const Scenario s = ParseScenario(R"(name: forward-push
duration_s: 6.0
clock: realtime
stance: right
plates:
  left:  {roll_deg: 0, pitch_deg: 10,  friction: 0.8,
          motion: {axis: [3, 0, 4], amplitude_m: 0.5, period_s: 5.0, phase_deg: 30}}
  right: {roll_deg: 5, pitch_deg: -10, friction: 0.6}
pushes:
  - {start_s: 1.0, duration_s: 0.1, force_n: [120, 0, 0], body: torso, point_m: [0, 0, 0.2]}
  - {start_s: 2.0, duration_s: 0.2, force_n: [0, 50, 0], body: head}
controller: {params: config/controller.yaml, strategy: linear_priority, mode: zero_torque}
)",
                                   "x.yaml");
  EXPECT_EQ(s.clock, ClockMode::kRealtime);
  EXPECT_EQ(s.stance, Stance::kRight);
  ASSERT_EQ(s.plates[0].motion.size(), 1u);
  EXPECT_TRUE(s.plates[0].motion[0].translates);
  EXPECT_FALSE(s.plates[0].rotates());
  EXPECT_NEAR(s.plates[0].motion[0].axis[0], 0.6, 1e-15);  // normalised
  EXPECT_NEAR(s.plates[0].motion[0].axis[2], 0.8, 1e-15);
  EXPECT_DOUBLE_EQ(s.plates[0].motion[0].phase_deg, 30.0);
  EXPECT_FALSE(s.plates[1].moving());
  EXPECT_DOUBLE_EQ(s.plates[1].roll_deg, 5.0);
  EXPECT_DOUBLE_EQ(s.plates[1].friction, 0.6);
  ASSERT_EQ(s.pushes.size(), 2u);
  EXPECT_FALSE(s.pushes[0].point_is_com);
  EXPECT_DOUBLE_EQ(s.pushes[0].point_m[2], 0.2);
  EXPECT_TRUE(s.pushes[1].point_is_com);
  EXPECT_EQ(s.pushes[1].body, "head");
  EXPECT_EQ(s.controller.mode, ControllerMode::kZeroTorque);
}

TEST(Scenario, ShippedScenariosLoad) {
  for (const char* name : {"forward-push", "lateral-push-single-support", "moving-plates",
                           "no-control-falls", "rotating-plates"}) {
    const std::string path = std::string(MBC_CONFIG_DIR) + "/scenarios/" + name + ".yaml";
    const Scenario s = LoadScenario(path);
    EXPECT_EQ(s.name, name);
    EXPECT_EQ(s.file, path);
  }
  const Scenario lateral =
      LoadScenario(std::string(MBC_CONFIG_DIR) + "/scenarios/lateral-push-single-support.yaml");
  EXPECT_EQ(lateral.stance, Stance::kLeft);
  EXPECT_DOUBLE_EQ(lateral.pushes.at(0).force_n[1], 100.0);
  const Scenario moving =
      LoadScenario(std::string(MBC_CONFIG_DIR) + "/scenarios/moving-plates.yaml");
  EXPECT_DOUBLE_EQ(moving.plates[0].pitch_deg, 10.0);
  EXPECT_DOUBLE_EQ(moving.plates[1].pitch_deg, -10.0);
  EXPECT_DOUBLE_EQ(moving.plates[1].friction, 0.6);
  EXPECT_TRUE(moving.plates[0].moving() && moving.plates[1].moving());
  const Scenario rotating =
      LoadScenario(std::string(MBC_CONFIG_DIR) + "/scenarios/rotating-plates.yaml");
  EXPECT_EQ(rotating.initial, InitialState::kWithSupports);
  EXPECT_TRUE(rotating.plates[0].rotates() && rotating.plates[1].rotates());
  const Scenario falls =
      LoadScenario(std::string(MBC_CONFIG_DIR) + "/scenarios/no-control-falls.yaml");
  EXPECT_EQ(falls.controller.mode, ControllerMode::kZeroTorque);
}

TEST(Scenario, NegativeFrictionNamesFileLineKeyValue) {
  const std::string text =
      "name: t\nduration_s: 1.0\nplates:\n  right: {}\n  left:\n    pitch_deg: 3\n"
      "    friction: -0.2\n";
  EXPECT_EQ(Error(text), "scenario.yaml:7: plates.left.friction: -0.2: must be >= 0");
}

TEST(Scenario, UnknownKeysAreErrors) {
  EXPECT_THAT(Error("name: t\nduration_s: 1.0\ngravity: 3\n"),
              HasSubstr("scenario.yaml:3: gravity: 3: unknown key"));
  EXPECT_THAT(Error("name: t\nduration_s: 1.0\nplates: {left: {frictoin: 0.5}}\n"),
              HasSubstr("scenario.yaml:3: plates.left.frictoin: 0.5: unknown key"));
  EXPECT_THAT(Error("name: t\nduration_s: 1.0\nplates: {middle: {}}\n"),
              HasSubstr("plates.middle"));
  EXPECT_THAT(Error("name: t\nduration_s: 1.0\npushes:\n  - {start_s: 1, duration_s: 0.1, "
                    "force_n: [1, 0, 0], body: torso, pont_m: [0, 0, 0]}\n"),
              HasSubstr("scenario.yaml:4: pushes[0].pont_m"));
  EXPECT_THAT(Error("name: t\nduration_s: 1.0\ncontroller: {gains: 3}\n"),
              HasSubstr("controller.gains: 3: unknown key"));
}

TEST(Scenario, BadValuesAreErrors) {
  const std::string base = kMinimal;
  EXPECT_THAT(Error(base + "plates: {left: {pitch_deg: 46}}\n"),
              HasSubstr("scenario.yaml:3: plates.left.pitch_deg: 46: must be in [-45, 45]"));
  EXPECT_THAT(Error(base + "plates: {right: {roll_deg: -50}}\n"),
              HasSubstr("plates.right.roll_deg: -50"));
  // Each angle within 45 deg but the plate normal tilted by more.
  EXPECT_THAT(Error(base + "plates: {left: {roll_deg: 40, pitch_deg: 40}}\n"),
              HasSubstr("combined incline"));
  EXPECT_THAT(Error("name: t\nduration_s: 0\n"),
              HasSubstr("scenario.yaml:2: duration_s: 0: must be > 0"));
  EXPECT_THAT(Error("name: t\nduration_s: -1\n"), HasSubstr("duration_s: -1: must be > 0"));
  EXPECT_THAT(Error("name: t\nduration_s: abc\n"), HasSubstr("duration_s: abc: must be a number"));
  EXPECT_THAT(Error(base + "clock: fast\n"),
              HasSubstr("scenario.yaml:3: clock: fast: must be lockstep or realtime"));
  EXPECT_THAT(Error(base + "stance: both\n"),
              HasSubstr("stance: both: must be double, left or right"));
  EXPECT_THAT(Error(base + "control_period_s: 0\n"), HasSubstr("control_period_s: 0"));
  EXPECT_THAT(
      Error(base + "plates: {left: {motion: {axis: [0, 0, 0], amplitude_m: 1, period_s: 1}}}\n"),
      HasSubstr("plates.left.motion.axis: [0, 0, 0]: must not be the zero vector"));
  EXPECT_THAT(
      Error(base + "plates: {left: {motion: {axis: [1, 0, 0], amplitude_m: 1, period_s: 0}}}\n"),
      HasSubstr("plates.left.motion.period_s: 0: must be > 0"));
  EXPECT_THAT(
      Error(base + "plates: {left: {motion: {axis: [1, 0], amplitude_m: 1, period_s: 1}}}\n"),
      HasSubstr("must be a list of 3 numbers"));
  EXPECT_THAT(Error(base + "plates: {left: {motion: {axis: [1, 0, 0], period_s: 1}}}\n"),
              HasSubstr("plates.left.motion.amplitude_m"));
  EXPECT_THAT(
      Error(base + "pushes:\n  - {start_s: 1, duration_s: 0, force_n: [1, 0, 0], body: torso}\n"),
      HasSubstr("pushes[0].duration_s: 0: must be > 0"));
  EXPECT_THAT(
      Error(base +
            "pushes:\n  - {start_s: 1, duration_s: 1, force_n: [.nan, 0, 0], body: torso}\n"),
      HasSubstr("pushes[0].force_n[0]: .nan: must be finite"));
  EXPECT_THAT(Error(base + "controller: {mode: off}\n"), HasSubstr("controller.mode: off"));
  EXPECT_THAT(Error("duration_s: 1\n"),
              HasSubstr("scenario.yaml:1: name: (missing): missing required key"));
  EXPECT_THAT(Error("name: [\n"), HasSubstr("invalid YAML"));
}

TEST(Scenario, PlateMotionAsAListOfTranslatingAndRotatingTerms) {
  const Scenario s =
      ParseScenario(std::string(kMinimal) +
                        "initial: with_supports\n"
                        "plates:\n"
                        "  left:\n"
                        "    motion:\n"
                        "      - {pitch_amplitude_deg: 5, period_s: 2}\n"
                        "      - {axis: [0, 0, 2], amplitude_m: 0.05, "
                        "roll_amplitude_deg: 3, period_s: 3, phase_deg: 45}\n"
                        "  right: {motion: {roll_amplitude_deg: 2.5, period_s: 1}}\n",
                    "scenario.yaml");
  EXPECT_EQ(s.initial, InitialState::kWithSupports);
  ASSERT_EQ(s.plates[0].motion.size(), 2u);
  const PlateMotion& pitch = s.plates[0].motion[0];
  EXPECT_FALSE(pitch.translates);
  EXPECT_EQ(pitch.pitch_amplitude_deg, 5.0);
  EXPECT_EQ(pitch.roll_amplitude_deg, 0.0);
  EXPECT_EQ(pitch.period_s, 2.0);
  EXPECT_EQ(pitch.phase_deg, 0.0);
  const PlateMotion& heave = s.plates[0].motion[1];
  EXPECT_TRUE(heave.translates);
  EXPECT_EQ(heave.axis[2], 1.0);  // normalised
  EXPECT_EQ(heave.amplitude_m, 0.05);
  EXPECT_EQ(heave.roll_amplitude_deg, 3.0);
  EXPECT_EQ(heave.phase_deg, 45.0);
  EXPECT_TRUE(s.plates[0].rotates());
  ASSERT_EQ(s.plates[1].motion.size(), 1u);
  EXPECT_EQ(s.plates[1].motion[0].roll_amplitude_deg, 2.5);
  EXPECT_TRUE(s.plates[1].rotates());
}

TEST(Scenario, BadPlateMotionTermsNameFileLineAndKey) {
  const std::string base = std::string(kMinimal) + "plates:\n  left:\n    motion:\n";
  EXPECT_THAT(Error(base + "      - {pitch_amplitude_deg: 5, period_s: 2}\n"
                           "      - {roll_amplitude_deg: -1, period_s: 2}\n"),
              HasSubstr("scenario.yaml:7: plates.left.motion[1].roll_amplitude_deg: -1: must be in "
                        "[0, 45]"));
  EXPECT_THAT(Error(base + "      - {pitch_amplitude_deg: 46, period_s: 2}\n"),
              HasSubstr("scenario.yaml:6: plates.left.motion[0].pitch_amplitude_deg: 46"));
  EXPECT_THAT(Error(base + "      - {pitch_amplitude_deg: 5, period_s: 0}\n"),
              HasSubstr("scenario.yaml:6: plates.left.motion[0].period_s: 0: must be > 0"));
  EXPECT_THAT(Error(base + "      - {period_s: 2, phase_deg: 10}\n"),
              HasSubstr("scenario.yaml:6: plates.left.motion[0]: {period_s: 2, phase_deg: 10}: "
                        "needs a translation (axis and amplitude_m) or a rotation"));
  EXPECT_THAT(
      Error(base + "      - {pitch_amplitude_deg: 5, yaw_amplitude_deg: 1, period_s: 2}\n"),
      HasSubstr("scenario.yaml:6: plates.left.motion[0].yaw_amplitude_deg: 1: unknown key"));
  EXPECT_THAT(Error(base + "      - {pitch_amplitude_deg: 5}\n"),
              HasSubstr("plates.left.motion[0].period_s: (missing): missing required key"));
  EXPECT_THAT(Error(base + "      - {axis: [1, 0, 0], pitch_amplitude_deg: 5, period_s: 1}\n"),
              HasSubstr("plates.left.motion[0].amplitude_m: (missing): missing required key"));
  EXPECT_THAT(Error(base + "      - {amplitude_m: 0.1, period_s: 1}\n"),
              HasSubstr("plates.left.motion[0].axis: (missing): missing required key"));
  EXPECT_THAT(Error(base + "      - {axis: [1, 0, 0], amplitude_m: -0.1, period_s: 1}\n"),
              HasSubstr("plates.left.motion[0].amplitude_m: -0.1: must be >= 0"));
  EXPECT_THAT(Error(base + "      - {pitch_amplitude_deg: 30, period_s: 2}\n"
                           "      - {pitch_amplitude_deg: 20, period_s: 3}\n"),
              HasSubstr("scenario.yaml:6: plates.left.motion: "));
  EXPECT_THAT(Error(base + "      - {pitch_amplitude_deg: 30, period_s: 2}\n"
                           "      - {pitch_amplitude_deg: 20, period_s: 3}\n"),
              HasSubstr("add up to more than 45 deg"));
  EXPECT_THAT(Error(std::string(kMinimal) + "plates: {left: {motion: []}}\n"),
              HasSubstr("scenario.yaml:3: plates.left.motion: []: must have at least one term"));
  EXPECT_THAT(Error(std::string(kMinimal) + "initial: moving\n"),
              HasSubstr("scenario.yaml:3: initial: moving: must be at_rest or with_supports"));
}

TEST(Scenario, ControllerModesAndStrategyBlends) {
  const std::string base = kMinimal;
  const Scenario blend =
      ParseScenario(base + "controller: {strategy: 0.25, mode: net_wrench}\n", "scenario.yaml");
  EXPECT_EQ(blend.controller.strategy, "0.25");
  EXPECT_EQ(blend.controller.mode, ControllerMode::kNetWrench);
  EXPECT_EQ(ParseScenario(base + "controller: {mode: joint_pd}\n", "scenario.yaml").controller.mode,
            ControllerMode::kJointPd);
  EXPECT_STREQ(ToString(ControllerMode::kJointPd), "joint_pd");
  for (ControllerMode m : {ControllerMode::kBalance, ControllerMode::kNetWrench,
                           ControllerMode::kJointPd, ControllerMode::kZeroTorque}) {
    ControllerMode parsed = ControllerMode::kZeroTorque;
    if (m == ControllerMode::kZeroTorque) parsed = ControllerMode::kBalance;
    ASSERT_TRUE(ParseControllerMode(ToString(m), &parsed)) << ToString(m);
    EXPECT_EQ(parsed, m);
  }
  ControllerMode untouched = ControllerMode::kJointPd;
  EXPECT_FALSE(ParseControllerMode("Balance", &untouched));
  EXPECT_EQ(untouched, ControllerMode::kJointPd);
  EXPECT_THAT(Error(base + "controller: {strategy: 1.5}\n"),
              HasSubstr("scenario.yaml:3: controller.strategy: 1.5: must be linear_priority, "
                        "angular_priority or a number in [0, 1]"));
  EXPECT_THAT(Error(base + "controller: {strategy: fast}\n"),
              HasSubstr("controller.strategy: fast"));
  EXPECT_THAT(
      Error(base + "controller: {mode: pid}\n"),
      HasSubstr("controller.mode: pid: must be balance, net_wrench, joint_pd or zero_torque"));
}

TEST(Scenario, ControllerState) {
  const std::string base = kMinimal;
  EXPECT_EQ(ParseScenario(base, "scenario.yaml").controller.state, "true");
  EXPECT_EQ(
      ParseScenario(base + "controller: {state: estimated}\n", "scenario.yaml").controller.state,
      "estimated");
  EXPECT_EQ(ParseScenario(base + "controller: {state: true}\n", "scenario.yaml").controller.state,
            "true");
  EXPECT_THAT(Error(base + "controller: {state: estimate}\n"),
              HasSubstr("scenario.yaml:3: controller.state: estimate: must be true or estimated"));
  EXPECT_THAT(Error(base + "controller:\n  mode: balance\n  state: [1]\n"),
              HasSubstr("scenario.yaml:5: controller.state"));
}

// A list or a mapping used as a key once escaped as yaml-cpp's own "bad
// conversion" exception, which named neither the file nor the key
// (tests/fuzz/corpus/scenario/non_scalar_keys).
TEST(Scenario, NonScalarKeysAreScenarioErrors) {
  EXPECT_EQ(Error("name: t\nduration_s: 1.0\n? [x]\n: 1\n"),
            "scenario.yaml:3: (key): [x]: a key must be a plain name");
  EXPECT_EQ(Error("name: t\nduration_s: 1.0\nplates: {? {a: 1} : 2}\n"),
            "scenario.yaml:3: plates.(key): {a: 1}: a key must be a plain name");
}

TEST(Scenario, RepeatedKeysAreErrors) {
  EXPECT_EQ(Error("name: t\nduration_s: 1.0\nname: u\n"),
            "scenario.yaml:3: name: u: repeated key (first on line 1)");
}

TEST(Scenario, PushAtTheRobotsCentreOfMass) {
  const Scenario s = ParseScenario(
      "name: t\nduration_s: 1.0\npushes:\n"
      "  - {start_s: 1, duration_s: 0.1, force_n: [120, 0, 0], body: com}\n",
      "scenario.yaml");
  ASSERT_EQ(s.pushes.size(), 1u);
  EXPECT_EQ(s.pushes[0].body, kPushBodyCom);
  EXPECT_STREQ(kPushBodyCom, "com");
  EXPECT_TRUE(s.pushes[0].point_is_com);
  // A point has no meaning there: the point is the CoM.
  EXPECT_EQ(Error("name: t\nduration_s: 1.0\npushes:\n"
                  "  - {start_s: 1, duration_s: 0.1, force_n: [1, 0, 0], body: com,\n"
                  "     point_m: [0, 0, 0.1]}\n"),
            "scenario.yaml:5: pushes[0].point_m: [0, 0, 0.1]: must be omitted with body: com (the "
            "push acts at the robot's centre of mass)");
}

TEST(Scenario, MissingFileIsAnError) {
  EXPECT_THROW(LoadScenario("/nonexistent/scenario.yaml"), ScenarioError);
  try {
    LoadScenario("/nonexistent/scenario.yaml");
  } catch (const ScenarioError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/scenario.yaml: cannot open scenario file");
  }
}

}  // namespace
}  // namespace mbc
