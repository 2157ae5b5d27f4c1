#pragma once

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mbc/models/robot_description.h"
#include "mbc/models/robot_file.h"

namespace mbc {

constexpr int kNumJoints = 12;       ///< actuated leg joints
constexpr int kNq = 7 + kNumJoints;  ///< base position (3), quaternion w x y z (4), joints
constexpr int kNv = 6 + kNumJoints;  ///< base linear (3), base angular (3), joint rates
constexpr int kNumFeet = 2;

/// Feet are indexed left = 0, right = 1 everywhere (arrays, messages, JSON).
enum class Foot : int { kLeft = 0, kRight = 1 };
inline constexpr std::array<Foot, kNumFeet> kFeet = {Foot::kLeft, Foot::kRight};
inline constexpr int index(Foot f) { return static_cast<int>(f); }
inline constexpr const char* name(Foot f) { return f == Foot::kLeft ? "left" : "right"; }

/// One rigid body of the kinematic tree: a URDF link that moves on its own,
/// with every link welded to it by a fixed joint lumped in.
struct ModelBody {
  std::string name;  ///< URDF link name
  int parent = -1;   ///< parent body index; -1 for the floating base (body 0)
  int joint = -1;    ///< model-order index of the joint to the parent; -1 for the base
  Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();  ///< joint frame in the parent body frame
  Eigen::Vector3d axis_J = Eigen::Vector3d::UnitZ();       ///< unit joint axis, joint frame
  double mass = 0;                                         ///< lumped mass [kg]
  Eigen::Vector3d p_BBcm = Eigen::Vector3d::Zero();        ///< lumped CoM, body frame [m]
  Eigen::Matrix3d I_BBcm =
      Eigen::Matrix3d::Zero();  ///< lumped inertia about the CoM, body axes [kg m^2]
  // Structure the dynamics exploits where it holds (like Pinocchio's joint
  // types RX, RY, RZ), set at load time; the general formulas serve otherwise.
  int axis_index = -1;               ///< 0, 1, 2 when axis_J is exactly the unit x, y, z; else -1
  bool joint_frame_aligned = false;  ///< X_PJ's rotation is exactly the identity
  bool inertia_diagonal = false;     ///< I_BBcm's off-diagonal entries are exactly zero
};

/// A revolute joint in model order (the robot file's: left leg hip to ankle, right leg).
/// The joint frame is the child body's frame; q = 0 is the URDF's zero pose.
struct ModelJoint {
  std::string name;
  int body = -1;                ///< child body index
  double lower = 0, upper = 0;  ///< position limits [rad]
  double velocity_limit = 0;    ///< [rad/s]
  double effort_limit = 0;      ///< [N m]
  double damping = 0;           ///< viscous damping [N m s/rad]
  double friction = 0;          ///< Coulomb friction [N m]
};

/// Every URDF link as a frame fixed in some body (a body's own frame has X_BF = I).
struct ModelFrame {
  std::string name;
  int body = -1;
  Eigen::Isometry3d X_BF = Eigen::Isometry3d::Identity();
};

/// A foot: its ankle frame (the frame of the robot file's sole link, axes
/// parallel to the sole's) and its sole frame (centre of the sole rectangle,
/// z along the outward normal of the sole into the foot, x forward).
struct ModelFoot {
  std::string ankle_frame;  ///< URDF link name of the ankle frame (the sole's link)
  /// The URDF link at the sole frame where there is one, else "LINK+sole".
  std::string sole_frame;
  int body = -1;                                           ///< body the foot belongs to
  Eigen::Isometry3d X_BA = Eigen::Isometry3d::Identity();  ///< ankle frame in the body frame
  Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();  ///< sole frame in the body frame
  Eigen::Isometry3d X_AS = Eigen::Isometry3d::Identity();  ///< sole frame in the ankle frame
  double sole_length = 0;                                  ///< extent along sole x [m]
  double sole_width = 0;                                   ///< extent along sole y [m]
};

/// The robot as the controller sees it: built once from a robot file and its
/// URDF, then constant (STYLE.md §2). Locked joints are welded. Bodies are in
/// topological order (parent index < child index), body 0 is the floating base.
class RobotModel {
 public:
  /// Loads and checks the robot file's URDF (models::RobotDescription).
  /// Throws ModelError for the URDF, yaml::Error for the robot file.
  static RobotModel Load(const models::RobotFile& robot);
  /// Load(models::LoadRobotFile(robot_file)).
  static RobotModel LoadFile(const std::string& robot_file);
  /// The shipped biped, config/robots/biped.yaml.
  static RobotModel Default();
  /// The same from URDF text; `urdf_label` names the source in messages.
  static RobotModel Parse(const std::string& urdf_xml, const std::string& urdf_label,
                          const models::RobotFile& robot);

  const std::string& urdf_path() const { return urdf_path_; }
  /// The URDF's robot name.
  const std::string& robot_name() const { return robot_name_; }
  /// The robot file's `name`.
  const std::string& name() const { return name_; }
  const std::string& robot_file() const { return robot_file_; }
  /// The welded movable joints and their angles [rad], URDF order.
  const std::vector<std::pair<std::string, double>>& locked() const { return locked_; }
  /// The robot file's `push_body`.
  const std::string& push_body() const { return push_body_; }
  /// The robot file's `imu`, when it gives one.
  const std::optional<models::ImuSpec>& imu() const { return imu_; }
  int num_bodies() const { return static_cast<int>(bodies_.size()); }
  const std::vector<ModelBody>& bodies() const { return bodies_; }
  const ModelBody& body(int i) const { return bodies_[i]; }
  const std::array<ModelJoint, kNumJoints>& joints() const { return joints_; }
  const ModelJoint& joint(int i) const { return joints_[i]; }
  const std::vector<ModelFrame>& frames() const { return frames_; }
  const ModelFoot& foot(Foot f) const { return feet_[index(f)]; }
  double mass() const { return mass_; }
  const Eigen::Vector3d& gravity() const { return gravity_; }

  /// Index of the body or frame with this URDF link name, -1 if none.
  int FindBody(const std::string& link_name) const;
  int FindFrame(const std::string& link_name) const;

 private:
  RobotModel() = default;
  static RobotModel Build(const models::RobotDescription& description);

  std::string urdf_path_;
  std::string robot_name_;
  std::string name_;
  std::string robot_file_;
  std::vector<std::pair<std::string, double>> locked_;
  std::string push_body_;
  std::optional<models::ImuSpec> imu_;
  std::vector<ModelBody> bodies_;
  std::array<ModelJoint, kNumJoints> joints_;
  std::vector<ModelFrame> frames_;
  std::array<ModelFoot, kNumFeet> feet_;
  double mass_ = 0;
  Eigen::Vector3d gravity_{0, 0, -9.81};
};

}  // namespace mbc
