#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace mbc::faults {

/// A bad fault specification; what() is one line naming the item and the value
/// ("FILE:LINE: KEY: VALUE: reason" for a YAML file).
class FaultSpecError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The two channels between the simulator and the controller.
enum class Link { kState = 0, kCommand = 1 };
inline constexpr int kNumLinks = 2;
inline constexpr std::array<Link, kNumLinks> kLinks = {Link::kState, Link::kCommand};
inline int index(Link l) { return static_cast<int>(l); }
/// "state" or "command".
const char* LinkName(Link l);

/// A time window [start_s, start_s + duration_s) of message time (the
/// simulation time a message carries in its utime) [s].
struct TimeWindow {
  double start_s = 0;
  double duration_s = 0;
};

/// What happens to the messages of one link. Probabilities are per message.
struct LinkFaults {
  double drop = 0;          ///< lost [-]
  double duplicate = 0;     ///< delivered twice [-]
  double reorder = 0;       ///< held back and delivered after the next message [-]
  double corrupt = 0;       ///< one byte changed [-]
  double delay_s = 0;       ///< added to every message's latency [s]
  double jitter_min_s = 0;  ///< plus a uniform latency in [jitter_min_s, jitter_max_s] [s]
  double jitter_max_s = 0;
  std::vector<TimeWindow> blackouts;  ///< nothing delivered whose time stamp falls inside

  bool any() const;
  /// Faults that lose messages (drop, corrupt, blackout).
  bool loses() const { return drop > 0 || corrupt > 0 || !blackouts.empty(); }
};

/// The sensors of MBC_SENSORS (lcmt_sensors) a sensor fault acts on.
enum class SensorId {
  kGyro = 0,
  kAccel = 1,
  kEncoders = 2,  ///< joint_position and joint_velocity
  kFtLeft = 3,    ///< ankle_wrench[0]
  kFtRight = 4,   ///< ankle_wrench[1]
};
inline constexpr int kNumSensorIds = 5;
inline constexpr std::array<SensorId, kNumSensorIds> kSensorIds = {
    SensorId::kGyro, SensorId::kAccel, SensorId::kEncoders, SensorId::kFtLeft, SensorId::kFtRight};
inline int index(SensorId s) { return static_cast<int>(s); }
/// "gyro", "accel", "encoders", "ft_left" or "ft_right".
const char* SensorIdName(SensorId s);

/// A saturation window: every value of the sensor at +-level, its sign kept.
struct SaturateWindow {
  TimeWindow window;
  double level = 0;  ///< 0: the sensor's full scale (DefaultFullScale) [sensor's unit]
};

/// What happens to one sensor's readings, by the time stamp of the sample.
struct SensorFaults {
  std::vector<TimeWindow> freeze;        ///< repeats its last reading from before the window
  std::vector<SaturateWindow> saturate;  ///< reads +-full scale
  std::vector<TimeWindow> nan;           ///< reads NaN

  bool any() const { return !freeze.empty() || !saturate.empty() || !nan.empty(); }
};

/// The full scale a saturated reading of a sensor's value i shows by default:
/// the estimator's default `checks` (config/estimator.yaml): gyro 34.9
/// rad/s, accelerometer 156.9 m/s^2, encoder angle 3.14159 rad (i < 12) and
/// rate 50 rad/s, ankle torque 120 N m (i < 3) and force 2800 N.
double DefaultFullScale(SensorId s, int i);

struct FaultSpec {
  std::uint64_t seed = 1;
  std::array<LinkFaults, kNumLinks> link;
  std::array<SensorFaults, kNumSensorIds> sensor;

  const LinkFaults& of(Link l) const { return link[index(l)]; }
  const SensorFaults& of(SensorId s) const { return sensor[index(s)]; }
  bool any_sensor() const;
  bool any() const { return link[0].any() || link[1].any() || any_sensor(); }
  /// Sensor faults lose nothing: they change readings, by time stamp.
  bool loses() const { return link[0].loses() || link[1].loses(); }
};

/// Parses a fault specification: either a comma-separated list
///   state.drop=0.1,command.jitter=0-5ms,state.blackout=2.0+0.05,seed=7
/// or, when `text` names an existing file (or ends in .yaml/.yml), a YAML
/// file with the same items:
///   seed: 7
///   state: {drop: 0.1, blackout: [2.0+0.05]}
///   command: {jitter: 0-5ms}
/// Items: LINK.drop, .duplicate, .reorder, .corrupt = probability in [0, 1];
/// LINK.delay = duration; LINK.jitter = MIN-MAX or MAX (uniform, from 0);
/// LINK.blackout = START+LENGTH (repeatable); seed = unsigned integer;
/// sensors.SENSOR.freeze, .nan = START+LENGTH and sensors.SENSOR.saturate =
/// START+LENGTH or START+LENGTH@LEVEL (all repeatable; SENSOR is gyro,
/// accel, encoders, ft_left or ft_right), in YAML
///   sensors: {gyro: {freeze: [2.0+0.5]}, ft_left: {saturate: 1+0.2@500}}
/// Durations are seconds unless suffixed with s, ms or us; in a jitter range
/// a bare minimum takes the maximum's unit ("0-5ms"), in a blackout a bare
/// start is seconds ("2.0+50ms"). Throws FaultSpecError.
FaultSpec ParseFaultSpec(const std::string& text);

/// The canonical one-line form, e.g. "seed=7,state.drop=0.1,command.jitter=0-0.005".
std::string FormatFaultSpec(const FaultSpec& spec);

}  // namespace mbc::faults
