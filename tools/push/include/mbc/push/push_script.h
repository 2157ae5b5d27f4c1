#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace mbc::push {

/// A bad push script; what() reads "FILE:LINE: KEY: VALUE: reason" (mbc/yaml/reader.h).
class PushScriptError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One push for the simulator to apply (lcmt_push_request).
struct PushSpec {
  /// URDF link name, "com" (the robot's CoM), or "" (the simulator's robot
  /// file's push_body: torso on the biped)
  std::string body;
  std::array<double, 3> force_n{0, 0, 0};  ///< world axes [N]
  std::array<double, 3> point_m{0, 0, 0};  ///< body frame [m]
  double start_s = -1;                     ///< simulation time; negative = on receipt [s]
  double duration_s = 0.1;                 ///< [s]
};

/// Parses a push script:
///   pushes:
///     - {start_s: 2.0, duration_s: 0.1, force_n: [100, 0, 0], body: torso, point_m: [0, 0, 0]}
/// (the keys of a scenario's pushes; `body: com` is the robot's centre of mass
/// at the push's start and takes no point_m). Unknown keys and bad values are
/// errors naming the file, line, key and value.
std::vector<PushSpec> LoadPushScript(const std::string& path);
/// Parses push script text; `file_label` names the source in messages.
std::vector<PushSpec> ParsePushScript(const std::string& yaml_text, const std::string& file_label);

/// Checks one push (finite force and point, positive duration, no point with
/// body "com"; no body is the robot file's push_body).
/// Returns an empty string when it is fine, else the reason.
std::string CheckPush(const PushSpec& p);

}  // namespace mbc::push
