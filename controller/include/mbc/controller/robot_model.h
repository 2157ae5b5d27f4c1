#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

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

/// Any problem found while loading a URDF. what() names the file, the line
/// where known, the element and the value.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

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

/// A revolute joint in model order (the URDF's order of revolute joints).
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

/// A foot: its ankle frame (origin at the ankle, axes parallel to the sole's)
/// and its sole frame (centre of the sole rectangle, z along the outward
/// normal of the sole into the foot, x forward).
struct ModelFoot {
  std::string ankle_frame;                                 ///< URDF link name of the ankle frame
  std::string sole_frame;                                  ///< URDF link name of the sole frame
  int body = -1;                                           ///< body the foot belongs to
  Eigen::Isometry3d X_BA = Eigen::Isometry3d::Identity();  ///< ankle frame in the body frame
  Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();  ///< sole frame in the body frame
  Eigen::Isometry3d X_AS = Eigen::Isometry3d::Identity();  ///< sole frame in the ankle frame
  double sole_length = 0;                                  ///< extent along sole x [m]
  double sole_width = 0;                                   ///< extent along sole y [m]
};

/// The robot as the controller sees it: built once from a URDF, then constant
/// (STYLE.md §2). Bodies are in topological order (parent index < child index),
/// body 0 is the floating base.
class RobotModel {
 public:
  /// Loads and checks a URDF. Throws ModelError naming the file and element.
  static RobotModel Load(const std::string& urdf_path);
  /// The same from URDF text; `file_label` names the source in messages.
  static RobotModel Parse(const std::string& urdf_xml, const std::string& file_label);
  /// models/biped.urdf of this source tree.
  static std::string DefaultUrdfPath();

  const std::string& urdf_path() const { return urdf_path_; }
  const std::string& robot_name() const { return robot_name_; }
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

  std::string urdf_path_;
  std::string robot_name_;
  std::vector<ModelBody> bodies_;
  std::array<ModelJoint, kNumJoints> joints_;
  std::vector<ModelFrame> frames_;
  std::array<ModelFoot, kNumFeet> feet_;
  double mass_ = 0;
  Eigen::Vector3d gravity_{0, 0, -9.81};
};

}  // namespace mbc
