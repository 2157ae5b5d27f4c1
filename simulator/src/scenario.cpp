#include "mbc/simulator/scenario.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <sstream>

namespace mbc {
namespace {

constexpr double kMaxInclineDeg = 45.0;
constexpr double kPi = 3.14159265358979323846;

// Carries the file label so every message can name file, line, key and value.
class Parser {
 public:
  explicit Parser(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& key,
                         const std::string& reason) const {
    std::ostringstream os;
    os << file_ << ":" << (node.Mark().line + 1) << ": " << key << ": " << Text(node) << ": "
       << reason;
    throw ScenarioError(os.str());
  }

  [[noreturn]] void Missing(const YAML::Node& parent, const std::string& key) const {
    std::ostringstream os;
    os << file_ << ":" << (parent.Mark().line + 1) << ": " << key
       << ": (missing): missing required key";
    throw ScenarioError(os.str());
  }

  static std::string Text(const YAML::Node& node) {
    if (!node.IsDefined() || node.IsNull()) return "(empty)";
    if (node.IsScalar()) return node.Scalar();
    YAML::Emitter out;
    out << YAML::Flow << node;
    return out.c_str();
  }

  void RequireMap(const YAML::Node& node, const std::string& key) const {
    if (!node.IsMap()) Fail(node, key, "must be a mapping");
  }

  // Every key of `node` must be one of `allowed`.
  void CheckKeys(const YAML::Node& node, const std::string& prefix,
                 std::initializer_list<const char*> allowed) const {
    for (const auto& kv : node) {
      // A list or a mapping as a key ("? [a]: 1") has no name to check.
      if (!kv.first.IsScalar()) Fail(kv.first, Join(prefix, "(key)"), "a key must be a plain name");
      const std::string key = kv.first.Scalar();
      bool known = false;
      std::string list;
      for (const char* a : allowed) {
        if (key == a) known = true;
        list += list.empty() ? a : std::string(", ") + a;
      }
      if (!known) {
        std::ostringstream os;
        os << file_ << ":" << (kv.first.Mark().line + 1) << ": " << Join(prefix, key) << ": "
           << Text(kv.second) << ": unknown key (expected one of: " << list << ")";
        throw ScenarioError(os.str());
      }
    }
  }

  double Number(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) Fail(node, key, "must be a number");
    double value = 0.0;
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      Fail(node, key, "must be a number");
    }
    if (!std::isfinite(value)) Fail(node, key, "must be finite");
    return value;
  }

  std::string String(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar() || node.Scalar().empty()) Fail(node, key, "must be a non-empty string");
    return node.Scalar();
  }

  std::array<double, 3> Vec3(const YAML::Node& node, const std::string& key) const {
    if (!node.IsSequence() || node.size() != 3) Fail(node, key, "must be a list of 3 numbers");
    std::array<double, 3> v{};
    for (std::size_t i = 0; i < 3; ++i) v[i] = Number(node[i], key);
    return v;
  }

  static std::string Join(const std::string& prefix, const std::string& key) {
    return prefix.empty() ? key : prefix + "." + key;
  }

  PlateMotion Motion(const YAML::Node& node, const std::string& prefix) const {
    RequireMap(node, prefix);
    CheckKeys(node, prefix, {"axis", "amplitude_m", "period_s", "phase_deg"});
    PlateMotion m;
    for (const char* required : {"axis", "amplitude_m", "period_s"}) {
      if (!node[required]) Missing(node, Join(prefix, required));
    }
    const std::string axis_key = Join(prefix, "axis");
    m.axis = Vec3(node["axis"], axis_key);
    const double norm =
        std::sqrt(m.axis[0] * m.axis[0] + m.axis[1] * m.axis[1] + m.axis[2] * m.axis[2]);
    if (!(norm > 1e-12)) Fail(node["axis"], axis_key, "must not be the zero vector");
    for (double& a : m.axis) a /= norm;
    m.amplitude_m = Number(node["amplitude_m"], Join(prefix, "amplitude_m"));
    if (m.amplitude_m < 0.0) Fail(node["amplitude_m"], Join(prefix, "amplitude_m"), "must be >= 0");
    m.period_s = Number(node["period_s"], Join(prefix, "period_s"));
    if (!(m.period_s > 0.0)) Fail(node["period_s"], Join(prefix, "period_s"), "must be > 0");
    if (node["phase_deg"]) m.phase_deg = Number(node["phase_deg"], Join(prefix, "phase_deg"));
    return m;
  }

  PlateSpec Plate(const YAML::Node& node, const std::string& prefix) const {
    RequireMap(node, prefix);
    CheckKeys(node, prefix, {"roll_deg", "pitch_deg", "friction", "motion"});
    PlateSpec p;
    for (const char* k : {"roll_deg", "pitch_deg"}) {
      if (!node[k]) continue;
      const double deg = Number(node[k], Join(prefix, k));
      if (std::abs(deg) > kMaxInclineDeg)
        Fail(node[k], Join(prefix, k), "incline must be within +-45 deg");
      (std::string(k) == "roll_deg" ? p.roll_deg : p.pitch_deg) = deg;
    }
    // The tilt of the plate normal from vertical: cos(tilt) = cos(roll) cos(pitch).
    const double tilt_deg =
        std::acos(std::cos(p.roll_deg * kPi / 180.0) * std::cos(p.pitch_deg * kPi / 180.0)) *
        180.0 / kPi;
    if (tilt_deg > kMaxInclineDeg + 1e-9) {
      Fail(
          node, prefix,
          "combined incline of roll and pitch " + std::to_string(tilt_deg) + " deg exceeds 45 deg");
    }
    if (node["friction"]) {
      p.friction = Number(node["friction"], Join(prefix, "friction"));
      if (p.friction < 0.0) Fail(node["friction"], Join(prefix, "friction"), "must be >= 0");
    }
    if (node["motion"]) {
      p.moving = true;
      p.motion = Motion(node["motion"], Join(prefix, "motion"));
    }
    return p;
  }

  PushSpec Push(const YAML::Node& node, const std::string& prefix) const {
    RequireMap(node, prefix);
    CheckKeys(node, prefix, {"start_s", "duration_s", "force_n", "body", "point_m"});
    for (const char* required : {"start_s", "duration_s", "force_n", "body"}) {
      if (!node[required]) Missing(node, Join(prefix, required));
    }
    PushSpec p;
    p.start_s = Number(node["start_s"], Join(prefix, "start_s"));
    if (p.start_s < 0.0) Fail(node["start_s"], Join(prefix, "start_s"), "must be >= 0");
    p.duration_s = Number(node["duration_s"], Join(prefix, "duration_s"));
    if (!(p.duration_s > 0.0)) Fail(node["duration_s"], Join(prefix, "duration_s"), "must be > 0");
    p.force_n = Vec3(node["force_n"], Join(prefix, "force_n"));
    p.body = String(node["body"], Join(prefix, "body"));
    if (node["point_m"]) {
      p.point_is_com = false;
      p.point_m = Vec3(node["point_m"], Join(prefix, "point_m"));
    }
    return p;
  }

  ControllerSpec Controller(const YAML::Node& node, const std::string& prefix) const {
    RequireMap(node, prefix);
    CheckKeys(node, prefix, {"params", "strategy", "mode"});
    ControllerSpec c;
    if (node["params"]) c.params = String(node["params"], Join(prefix, "params"));
    if (node["strategy"]) {
      c.strategy = String(node["strategy"], Join(prefix, "strategy"));
      if (c.strategy != "linear_priority" && c.strategy != "angular_priority") {
        // A blend between the two extremes of Fig. 4: a number in [0, 1].
        char* end = nullptr;
        const double blend = std::strtod(c.strategy.c_str(), &end);
        if (end == c.strategy.c_str() || *end != '\0' || !(blend >= 0.0 && blend <= 1.0)) {
          Fail(node["strategy"], Join(prefix, "strategy"),
               "must be linear_priority, angular_priority or a number in [0, 1]");
        }
      }
    }
    if (node["mode"]) {
      const std::string mode = String(node["mode"], Join(prefix, "mode"));
      if (!ParseControllerMode(mode, &c.mode)) {
        Fail(node["mode"], Join(prefix, "mode"), std::string("must be ") + kControllerModeNames);
      }
    }
    return c;
  }

  Scenario Parse(const YAML::Node& root) const {
    if (!root.IsMap()) Fail(root, "(document)", "a scenario must be a mapping");
    CheckKeys(root, "",
              {"name", "duration_s", "clock", "stance", "control_period_s", "plates", "pushes",
               "controller"});
    for (const char* required : {"name", "duration_s"}) {
      if (!root[required]) Missing(root, required);
    }
    Scenario s;
    s.name = String(root["name"], "name");
    s.duration_s = Number(root["duration_s"], "duration_s");
    if (!(s.duration_s > 0.0)) Fail(root["duration_s"], "duration_s", "must be > 0");
    if (root["clock"]) {
      const std::string clock = String(root["clock"], "clock");
      if (clock == "lockstep") {
        s.clock = ClockMode::kLockstep;
      } else if (clock == "realtime") {
        s.clock = ClockMode::kRealtime;
      } else {
        Fail(root["clock"], "clock", "must be lockstep or realtime");
      }
    }
    if (root["stance"]) {
      const std::string stance = String(root["stance"], "stance");
      if (stance == "double") {
        s.stance = Stance::kDouble;
      } else if (stance == "left") {
        s.stance = Stance::kLeft;
      } else if (stance == "right") {
        s.stance = Stance::kRight;
      } else {
        Fail(root["stance"], "stance", "must be double, left or right");
      }
    }
    if (root["control_period_s"]) {
      s.control_period_s = Number(root["control_period_s"], "control_period_s");
      if (!(s.control_period_s > 0.0) || s.control_period_s > 0.1) {
        Fail(root["control_period_s"], "control_period_s", "must be in (0, 0.1]");
      }
    }
    if (root["plates"]) {
      const YAML::Node plates = root["plates"];
      RequireMap(plates, "plates");
      CheckKeys(plates, "plates", {"left", "right"});
      if (plates["left"]) s.plates[0] = Plate(plates["left"], "plates.left");
      if (plates["right"]) s.plates[1] = Plate(plates["right"], "plates.right");
    }
    if (root["pushes"]) {
      const YAML::Node pushes = root["pushes"];
      if (!pushes.IsSequence()) Fail(pushes, "pushes", "must be a list");
      for (std::size_t i = 0; i < pushes.size(); ++i) {
        s.pushes.push_back(Push(pushes[i], "pushes[" + std::to_string(i) + "]"));
      }
    }
    if (root["controller"]) s.controller = Controller(root["controller"], "controller");
    return s;
  }

 private:
  std::string file_;
};

}  // namespace

Scenario ParseScenario(const std::string& yaml_text, const std::string& file_label) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(file_label + ":" + std::to_string(e.mark.line + 1) +
                        ": invalid YAML: " + e.msg);
  }
  return Parser(file_label).Parse(root);
}

Scenario LoadScenario(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ScenarioError(path + ": cannot open scenario file");
  std::ostringstream text;
  text << in.rdbuf();
  Scenario s = ParseScenario(text.str(), path);
  s.file = path;
  return s;
}

const char* ToString(ClockMode clock) {
  return clock == ClockMode::kLockstep ? "lockstep" : "realtime";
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
    case ControllerMode::kBalance: return "balance";
    case ControllerMode::kNetWrench: return "net_wrench";
    case ControllerMode::kJointPd: return "joint_pd";
    case ControllerMode::kZeroTorque: return "zero_torque";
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
