#include "mbc/simulator/scenario.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "mbc/yaml/reader.h"

namespace mbc {
namespace {

using yaml::Range;

constexpr double kMaxInclineDeg = 45.0;
constexpr double kPi = 3.14159265358979323846;

// The sum over a plate's terms of each rotation amplitude is bounded, so the
// plate never turns by more than this about either axis.
constexpr double kMaxMotionRotationDeg = 45.0;

PlateMotion ReadMotionTerm(const yaml::Value& value) {
  const yaml::Map m = value.Mapping({"axis", "amplitude_m", "roll_amplitude_deg",
                                     "pitch_amplitude_deg", "period_s", "phase_deg"});
  PlateMotion motion;
  const bool rotation_given = m.Has("roll_amplitude_deg") || m.Has("pitch_amplitude_deg");
  motion.translates = m.Has("axis") || m.Has("amplitude_m");
  if (!motion.translates && !rotation_given) {
    value.Fail(
        "needs a translation (axis and amplitude_m) or a rotation (roll_amplitude_deg, "
        "pitch_amplitude_deg)");
  }
  if (motion.translates) {  // both keys required
    const yaml::Value axis = m.Required("axis");
    motion.axis = axis.Vector<3>();
    const double norm =
        std::sqrt(motion.axis[0] * motion.axis[0] + motion.axis[1] * motion.axis[1] +
                  motion.axis[2] * motion.axis[2]);
    if (!(norm > 1e-12)) axis.Fail("must not be the zero vector");
    for (double& a : motion.axis) a /= norm;
    motion.amplitude_m = m.Required("amplitude_m").Number(Range::AtLeast(0));
  }
  const Range rotation = Range::Closed(0, kMaxMotionRotationDeg);
  if (m.Has("roll_amplitude_deg")) {
    motion.roll_amplitude_deg = m.Required("roll_amplitude_deg").Number(rotation);
  }
  if (m.Has("pitch_amplitude_deg")) {
    motion.pitch_amplitude_deg = m.Required("pitch_amplitude_deg").Number(rotation);
  }
  motion.period_s = m.Required("period_s").Number(Range::Above(0));
  if (m.Has("phase_deg")) motion.phase_deg = m.Required("phase_deg").Number();
  return motion;
}

// A mapping (one term) or a non-empty list of terms.
std::vector<PlateMotion> ReadMotion(const yaml::Value& value) {
  std::vector<PlateMotion> terms;
  if (!value.is_list()) {
    terms.push_back(ReadMotionTerm(value));
    return terms;
  }
  for (const yaml::Value& term : value.List()) terms.push_back(ReadMotionTerm(term));
  if (terms.empty()) value.Fail("must have at least one term");
  double roll = 0.0, pitch = 0.0;
  for (const PlateMotion& t : terms) {
    roll += t.roll_amplitude_deg;
    pitch += t.pitch_amplitude_deg;
  }
  if (roll > kMaxMotionRotationDeg + 1e-9 || pitch > kMaxMotionRotationDeg + 1e-9) {
    value.Fail("the terms' roll or pitch amplitudes add up to more than 45 deg");
  }
  return terms;
}

PlateSpec ReadPlate(const yaml::Value& value) {
  const yaml::Map m = value.Mapping({"roll_deg", "pitch_deg", "friction", "motion"});
  PlateSpec p;
  const Range incline = Range::Closed(-kMaxInclineDeg, kMaxInclineDeg);
  if (m.Has("roll_deg")) p.roll_deg = m.Required("roll_deg").Number(incline);
  if (m.Has("pitch_deg")) p.pitch_deg = m.Required("pitch_deg").Number(incline);
  // The tilt of the plate normal from vertical: cos(tilt) = cos(roll) cos(pitch).
  const double tilt_deg =
      std::acos(std::cos(p.roll_deg * kPi / 180.0) * std::cos(p.pitch_deg * kPi / 180.0)) * 180.0 /
      kPi;
  if (tilt_deg > kMaxInclineDeg + 1e-9) {
    value.Fail("combined incline of roll and pitch " + std::to_string(tilt_deg) +
               " deg exceeds 45 deg");
  }
  if (m.Has("friction")) p.friction = m.Required("friction").Number(Range::AtLeast(0));
  if (const yaml::Value motion = m.Optional("motion"); motion.present()) {
    p.motion = ReadMotion(motion);
  }
  return p;
}

PushSpec ReadPush(const yaml::Value& value) {
  const yaml::Map m = value.Mapping({"start_s", "duration_s", "force_n", "body", "point_m"});
  PushSpec p;
  p.start_s = m.Required("start_s").Number(Range::AtLeast(0));
  p.duration_s = m.Required("duration_s").Number(Range::Above(0));
  p.force_n = m.Required("force_n").Vector<3>();
  p.body = m.Required("body").String();
  if (const yaml::Value point = m.Optional("point_m"); point.present()) {
    if (p.body == kPushBodyCom) {
      point.Fail(std::string("must be omitted with body: ") + kPushBodyCom +
                 " (the push acts at the robot's centre of mass)");
    }
    p.point_is_com = false;
    p.point_m = point.Vector<3>();
  }
  return p;
}

ControllerSpec ReadController(const yaml::Value& value) {
  const yaml::Map m = value.Mapping({"params", "strategy", "mode", "state"});
  ControllerSpec c;
  if (m.Has("params")) c.params = m.Required("params").String();
  if (const yaml::Value strategy = m.Optional("strategy"); strategy.present()) {
    c.strategy = strategy.String();
    if (c.strategy != "linear_priority" && c.strategy != "angular_priority") {
      // A blend between the two extremes of Fig. 4: a number in [0, 1].
      char* end = nullptr;
      const double blend = std::strtod(c.strategy.c_str(), &end);
      if (end == c.strategy.c_str() || *end != '\0' || !(blend >= 0.0 && blend <= 1.0)) {
        strategy.Fail("must be linear_priority, angular_priority or a number in [0, 1]");
      }
    }
  }
  if (const yaml::Value mode = m.Optional("mode"); mode.present()) {
    if (!ParseControllerMode(mode.String(), &c.mode)) {
      mode.Fail(std::string("must be ") + kControllerModeNames);
    }
  }
  if (const yaml::Value state = m.Optional("state"); state.present()) {
    c.state = state.String();
    if (c.state != "true" && c.state != "estimated") state.Fail("must be true or estimated");
  }
  return c;
}

// `robot`, resolved (ScenarioRelativePath); the file must exist.
std::string RobotFileOf(const yaml::Value& v, const std::string& file) {
  const std::string resolved = ScenarioRelativePath(v.String(), file);
  std::error_code ec;  // a name too long for the file system is not a robot file either
  if (!std::filesystem::is_regular_file(resolved, ec)) v.Fail("no such robot file: " + resolved);
  return resolved;
}

Scenario ReadScenario(const yaml::Value& root, const std::string& file) {
  const yaml::Map m = root.Mapping({"name", "duration_s", "clock", "stance", "control_period_s",
                                    "plates", "initial", "pushes", "controller", "robot"});
  Scenario s;
  s.name = m.Required("name").String();
  if (m.Has("robot")) s.robot = RobotFileOf(m.Required("robot"), file);
  s.duration_s = m.Required("duration_s").Number(Range::Above(0));
  if (m.Has("clock")) {
    s.clock = m.Required("clock").Choice<ClockMode>(
        {{"lockstep", ClockMode::kLockstep}, {"realtime", ClockMode::kRealtime}});
  }
  if (m.Has("stance")) {
    s.stance = m.Required("stance").Choice<Stance>(
        {{"double", Stance::kDouble}, {"left", Stance::kLeft}, {"right", Stance::kRight}});
  }
  if (m.Has("control_period_s")) {
    s.control_period_s = m.Required("control_period_s").Number(Range::AboveUpTo(0, 0.1));
  }
  if (const yaml::Value plates = m.Optional("plates"); plates.present()) {
    const yaml::Map sides = plates.Mapping({"left", "right"});
    if (sides.Has("left")) s.plates[0] = ReadPlate(sides.Required("left"));
    if (sides.Has("right")) s.plates[1] = ReadPlate(sides.Required("right"));
  }
  if (m.Has("initial")) {
    s.initial = m.Required("initial").Choice<InitialState>(
        {{"at_rest", InitialState::kAtRest}, {"with_supports", InitialState::kWithSupports}});
  }
  if (const yaml::Value pushes = m.Optional("pushes"); pushes.present()) {
    for (const yaml::Value& push : pushes.List()) s.pushes.push_back(ReadPush(push));
  }
  if (const yaml::Value controller = m.Optional("controller"); controller.present()) {
    s.controller = ReadController(controller);
  }
  return s;
}

}  // namespace

const char* const kPushBodyCom = "com";

std::string ScenarioRelativePath(const std::string& path, const std::string& scenario_path) {
  namespace fs = std::filesystem;
  if (fs::path(path).is_absolute()) return path;
  const fs::path in_tree = fs::path(MBC_SOURCE_DIR) / path;
  std::error_code ec;
  if (fs::exists(in_tree, ec)) return in_tree.string();
  return (fs::path(scenario_path).parent_path() / path).string();
}

Scenario ParseScenario(const std::string& yaml_text, const std::string& file_label) {
  try {
    return yaml::Guard(file_label, [&] {
      return ReadScenario(yaml::Document::Parse(yaml_text, file_label).root(), file_label);
    });
  } catch (const yaml::Error& e) {
    throw ScenarioError(e.what());
  }
}

Scenario LoadScenario(const std::string& path) {
  Scenario s;
  try {
    s = yaml::Guard(path, [&] {
      return ReadScenario(yaml::Document::Load(path, "scenario file").root(), path);
    });
  } catch (const yaml::Error& e) {
    throw ScenarioError(e.what());
  }
  s.file = path;
  return s;
}

const char* ToString(ClockMode clock) {
  return clock == ClockMode::kLockstep ? "lockstep" : "realtime";
}

bool PlateSpec::rotates() const {
  for (const PlateMotion& term : motion) {
    if (term.rotates()) return true;
  }
  return false;
}

const char* ToString(InitialState initial) {
  return initial == InitialState::kAtRest ? "at_rest" : "with_supports";
}

const char* ToString(Stance stance) {
  switch (stance) {
    case Stance::kDouble:
      return "double";
    case Stance::kLeft:
      return "left";
    case Stance::kRight:
      return "right";
  }
  return "double";
}

const char* ToString(ControllerMode mode) {
  switch (mode) {
    case ControllerMode::kBalance:
      return "balance";
    case ControllerMode::kNetWrench:
      return "net_wrench";
    case ControllerMode::kJointPd:
      return "joint_pd";
    case ControllerMode::kZeroTorque:
      return "zero_torque";
  }
  return "balance";
}

const char* const kControllerModeNames = "balance, net_wrench, joint_pd or zero_torque";

bool ParseControllerMode(const std::string& name, ControllerMode* mode) {
  for (ControllerMode m : {ControllerMode::kBalance, ControllerMode::kNetWrench,
                           ControllerMode::kJointPd, ControllerMode::kZeroTorque}) {
    if (name == ToString(m)) {
      *mode = m;
      return true;
    }
  }
  return false;
}

}  // namespace mbc
