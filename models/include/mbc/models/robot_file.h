#pragma once
// The robot file (../shared/DESIGN.md, "Robot files"; docs/model.md): which
// URDF, which joints are the legs hip to ankle, where the soles are, and what
// becomes of every other movable joint. Start-up code only: this allocates
// and throws mbc::yaml::Error ("FILE:LINE: KEY: VALUE: REASON").

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mbc::models {

/// Joints per leg, hip to ankle.
constexpr int kLegJoints = 6;

/// Where in the robot file a name was written, to name it in a later error
/// (a joint the URDF does not have, say).
struct Where {
  int line = 0;
  std::string key;  ///< dotted key path, e.g. "legs.left.joints[3]"
};

/// A sole: a rectangle in the plane z = 0 of its frame, fixed in `link`.
struct SoleSpec {
  std::string link;                                        ///< URDF link it is fixed to
  Eigen::Isometry3d X_LS = Eigen::Isometry3d::Identity();  ///< sole frame in the link frame
  double length = 0;                                       ///< along sole x [m]
  double width = 0;                                        ///< along sole y [m]
  Where where_link;
};

struct LegSpec {
  std::array<std::string, kLegJoints> joints;  ///< hip to ankle
  std::array<Where, kLegJoints> where;
  SoleSpec sole;
};

/// The IMU: a frame fixed in `link` (URDF xyz [m] and rpy [rad]).
struct ImuSpec {
  std::string link;
  std::array<double, 3> xyz{0, 0, 0};
  std::array<double, 3> rpy{0, 0, 0};
  Where where_link;
};

struct RobotFile {
  std::string path;       ///< the file itself
  std::string name;       ///< `name`
  std::string urdf_path;  ///< `urdf`, expanded and resolved against the file's folder
  /// `packages`: where package://NAME/... resolves (NAME, folder), file order.
  std::vector<std::pair<std::string, std::string>> packages;
  std::array<LegSpec, 2> legs;  ///< left = 0, right = 1
  /// `locked`: joint -> angle [rad], file order, with where each was named.
  std::vector<std::pair<std::string, double>> locked;
  std::vector<Where> where_locked;
  std::vector<std::string> driven;  ///< `driven`, file order
  std::vector<Where> where_driven;
  std::string push_body;  ///< `push_body`
  Where where_push_body;
  std::optional<double> knee_rad;  ///< `knee_rad` [rad]
  /// `imu`: where the IMU is; when given, it replaces config/sensors.yaml's
  /// and config/estimator.yaml's placement (the simulator's sensor and the
  /// estimator's model of it).
  std::optional<ImuSpec> imu;
  std::string params_path;  ///< `params`, resolved; "" when not given

  /// The angle of a joint the file locks, or nullopt.
  std::optional<double> LockedAngle(const std::string& joint) const;
  /// Throws the robot file's Error for `where` with `value` and `reason`.
  [[noreturn]] void Fail(const Where& where, const std::string& value,
                         const std::string& reason) const;
};

/// Reads and checks a robot file (every key, unknown keys refused). Names are
/// checked against the URDF later, by RobotDescription.
RobotFile LoadRobotFile(const std::string& path);
/// The same from text; `path` names it and is the base of relative paths.
RobotFile ParseRobotFile(const std::string& text, const std::string& path);
/// config/robots/biped.yaml of this source tree: the default robot.
std::string DefaultRobotFilePath();
/// `path`, or DefaultRobotFilePath() when it is empty (a scenario or an
/// option that names no robot).
std::string RobotFileOrDefault(const std::string& path);

/// Expands ${VAR} from the environment. ROBOT_DATA, when not set, is the
/// robots folder of the example-robot-data package that
/// scripts/install-deps.sh installs (docs/model.md). Throws
/// std::invalid_argument naming an unset variable or a malformed ${.
std::string ExpandVariables(const std::string& text);

}  // namespace mbc::models
