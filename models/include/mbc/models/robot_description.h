#pragma once
// A URDF checked and resolved against its robot file: the one model loader
// of the controller and the simulator (docs/model.md). It decides which
// joints move and in what order; each side builds its own tree from it.
// Start-up code only: this allocates and throws.

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mbc/models/robot_file.h"

namespace urdf {
class ModelInterface;
class Link;
class Joint;
class Pose;
}  // namespace urdf

namespace mbc {

/// Any problem found while loading a URDF. what() names the file, the line
/// where known, the element and the value.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace mbc

namespace mbc::models {

/// A link's checked <inertial>: mass, CoM and inertia about the CoM in the
/// link frame (zero mass when the link has none).
struct LinkInertia {
  double mass = 0;
  Eigen::Vector3d p_LLcm = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I_LLcm = Eigen::Matrix3d::Zero();
};

/// urdf::Pose as an isometry (rotation from its normalized quaternion).
Eigen::Isometry3d ToIsometry(const urdf::Pose& pose);

class RobotDescription {
 public:
  /// Reads the robot file's URDF and checks it against the file: the tree,
  /// joint types and limits, inertias, every name the file uses, each leg a
  /// chain of six revolute joints from the trunk, each sole on its foot.
  /// Throws ModelError for the URDF, mbc::yaml::Error for the robot file.
  static RobotDescription Load(const RobotFile& robot);
  /// The same with the URDF given as text; `urdf_label` names it in messages.
  static RobotDescription Parse(const std::string& urdf_xml, const std::string& urdf_label,
                                const RobotFile& robot);

  const RobotFile& robot() const { return robot_; }
  const std::string& urdf_path() const { return urdf_path_; }
  const urdf::ModelInterface& urdf() const { return *urdf_; }
  /// Link names in the URDF's document order.
  const std::vector<std::string>& links() const { return link_order_; }
  /// The joints that move, in model order: the left leg hip to ankle, the
  /// right leg, then the driven joints in the robot file's order.
  const std::vector<std::string>& joints() const { return joints_; }
  /// Model index of a joint; -1 for a fixed or locked joint.
  int JointIndex(const std::string& joint) const;
  /// A joint that does not move (fixed, or a movable joint locked): its
  /// angle (0 for a fixed joint); nullopt for a joint in joints().
  std::optional<double> WeldAngle(const urdf::Joint& joint) const;
  /// Every movable joint welded at an angle, URDF document order.
  const std::vector<std::pair<std::string, double>>& locked() const { return locked_; }
  /// The link's checked inertia.
  LinkInertia Inertia(const urdf::Link& link) const;
  int LinkLine(const std::string& link) const;
  int JointLine(const std::string& joint) const;
  /// Throws ModelError "URDF:LINE: what" (no line when line is 0).
  [[noreturn]] void Fail(const std::string& what, int line = 0) const;

 private:
  RobotDescription() = default;

  RobotFile robot_;
  std::string urdf_path_;
  std::shared_ptr<urdf::ModelInterface> urdf_;
  std::vector<std::string> link_order_;
  std::vector<std::pair<std::string, int>> link_line_;
  std::vector<std::pair<std::string, int>> joint_line_;
  std::vector<std::string> joints_;
  std::vector<std::pair<std::string, double>> locked_;
};

}  // namespace mbc::models
