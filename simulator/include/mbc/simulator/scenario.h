#pragma once
// A scenario: the world, the pushes and the controller choice of one run
// (docs/scenarios.md). Parsed once at start-up, then constant.

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace mbc {

enum class ClockMode { kLockstep, kRealtime };
enum class Stance { kDouble, kLeft, kRight };
/// What the controller is asked to do; kZeroTorque = no control (the robot falls).
enum class ControllerMode { kBalance, kNetWrench, kJointPd, kZeroTorque };

/// One term of a plate's prescribed motion: with s(t) = sin(2 pi t / period + phase),
/// the plate is displaced by amplitude_m * s(t) along `axis` (unit vector after
/// parsing, in the plate's mean frame) and turned about its own origin by
/// pitch_amplitude_deg * s(t) about its y axis, then roll_amplitude_deg * s(t)
/// about its x axis (docs/scenarios.md). A plate's motion is the sum of its terms.
struct PlateMotion {
  bool translates = false;  ///< axis and amplitude_m were given
  std::array<double, 3> axis{1.0, 0.0, 0.0};
  double amplitude_m = 0.0;
  double roll_amplitude_deg = 0.0;
  double pitch_amplitude_deg = 0.0;
  double period_s = 1.0;
  double phase_deg = 0.0;

  bool rotates() const { return roll_amplitude_deg != 0.0 || pitch_amplitude_deg != 0.0; }
};

/// One support plate. Mean orientation R_WP0 = Ry(pitch) * Rx(roll) (URDF rpy order).
struct PlateSpec {
  double roll_deg = 0.0;
  double pitch_deg = 0.0;
  double friction = 0.8;
  std::vector<PlateMotion> motion;  ///< empty: the plate is still

  bool moving() const { return !motion.empty(); }
  /// Some term turns the plate (it is then not a pure translation).
  bool rotates() const;
};

/// The robot's velocity at t = 0.
enum class InitialState {
  kAtRest,        ///< all velocities zero
  kWithSupports,  ///< both soles move with their plates (docs/simulator.md, Initial state)
};

/// The push body that names the whole robot's centre of mass (docs/scenarios.md).
extern const char* const kPushBodyCom;

/// A force on a body at a body-fixed point, world axes, for [start_s, start_s + duration_s).
struct PushSpec {
  double start_s = 0.0;
  double duration_s = 0.0;
  std::array<double, 3> force_n{0.0, 0.0, 0.0};
  /// URDF link name, or kPushBodyCom: the robot's CoM at the push's start,
  /// carried by the body it lies in (point_m must then be omitted).
  std::string body;
  bool point_is_com = true;  ///< point_m omitted: the body's (lumped) centre of mass
  std::array<double, 3> point_m{0.0, 0.0, 0.0};
};

struct ControllerSpec {
  std::string params = "config/controller.yaml";  ///< relative to the source tree
  std::string strategy = "linear_priority";
  ControllerMode mode = ControllerMode::kBalance;
  /// What the controller controls on: "true" (MBC_STATE) or "estimated"
  /// (MBC_SENSORS through the state estimator; mbc-controller --state).
  std::string state = "true";
};

struct Scenario {
  std::string name;
  std::string file;  ///< path it was loaded from ("" when parsed from text)
  /// `robot`: the robot file (docs/model.md), resolved; "" = the default,
  /// config/robots/biped.yaml.
  std::string robot;
  double duration_s = 0.0;
  ClockMode clock = ClockMode::kLockstep;
  Stance stance = Stance::kDouble;
  double control_period_s = 0.001;
  std::array<PlateSpec, 2> plates;  ///< index 0 = left, 1 = right
  InitialState initial = InitialState::kAtRest;
  std::vector<PushSpec> pushes;
  ControllerSpec controller;
};

/// Thrown for any unreadable file, unknown key or bad value. what() reads
/// "FILE:LINE: KEY: VALUE: reason" (mbc/yaml/reader.h).
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A path a scenario names (controller.params, robot): an absolute path as
/// it is, else the file in the source tree when there is one, else beside
/// the scenario.
std::string ScenarioRelativePath(const std::string& path, const std::string& scenario_path);

/// Parses scenario YAML text; `file_label` names the source in messages.
Scenario ParseScenario(const std::string& yaml_text, const std::string& file_label);
/// Reads and parses a scenario file.
Scenario LoadScenario(const std::string& path);

const char* ToString(ClockMode clock);
const char* ToString(Stance stance);
const char* ToString(InitialState initial);
const char* ToString(ControllerMode mode);
/// The inverse of ToString(ControllerMode): false (and *mode untouched) for
/// any other name.
bool ParseControllerMode(const std::string& name, ControllerMode* mode);
/// "balance, net_wrench, joint_pd or zero_torque", for messages.
extern const char* const kControllerModeNames;

}  // namespace mbc
