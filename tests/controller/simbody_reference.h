#pragma once

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Simbody.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mbc::testing {

/// An independent reference for the controller's dynamics: the URDF read with
/// urdfdom straight into a Simbody system (Free mobilizer for the root link,
/// Pin mobilizers for revolute joints with their frames turned so that Pin's z
/// is the URDF axis, Weld mobilizers for massive fixed-joint links, massless
/// fixed links kept as frames). It shares nothing with RobotModel but the
/// joint order, which it takes by name.
///
/// Inputs and outputs use the controller's layouts: q = (p, quaternion w x y z,
/// joints), v = (base-origin velocity, angular velocity, joint rates), world
/// axes; 6-vectors (angular, linear); wrenches (torque, force).
class SimbodyReference {
 public:
  SimbodyReference(const std::string& urdf_path, const std::vector<std::string>& joint_order,
                   bool with_gravity);

  int nq() const { return 7 + num_joints(); }
  int nv() const { return 6 + num_joints(); }
  int num_joints() const { return static_cast<int>(pins_.size()); }

  /// Sets the state and realizes it through Stage::Velocity.
  void SetState(const Eigen::VectorXd& q, const Eigen::VectorXd& v);
  /// The state as (q, v) in the controller's layout.
  void GetState(Eigen::VectorXd* q, Eigen::VectorXd* v) const;

  double Mass() const;
  Eigen::Vector3d Com() const;
  Eigen::Vector3d ComVelocity() const;
  /// Simbody's central momentum (angular about the CoM, linear), world axes.
  Eigen::Matrix<double, 6, 1> CentralMomentum() const;
  /// Momentum about the world origin, shifted to the CoM by k_G = k_O - c x l.
  Eigen::Matrix<double, 6, 1> MomentumAboutGroundOriginShiftedToCom() const;

  /// Pose in world of any URDF link frame.
  Eigen::Isometry3d LinkPose(const std::string& link) const;
  /// Frame Jacobian at the link frame's origin (6 x nv, columns in the v layout).
  Eigen::MatrixXd LinkJacobian(const std::string& link) const;
  /// Jdot * u at the link frame's origin (angular, linear).
  Eigen::Matrix<double, 6, 1> LinkJacobianBias(const std::string& link) const;

  /// tau = M qdd + C - sum J^T w, layout of v; wrenches (torque about the
  /// given link frame's origin, force) in world axes, keyed by link name.
  Eigen::VectorXd InverseDynamics(
      const Eigen::VectorXd& qdd,
      const std::map<std::string, Eigen::Matrix<double, 6, 1>>& wrenches) const;
  /// Forward dynamics: qdd (layout of v) for joint torques tau (num_joints)
  /// with zero force on the base, plus the wrenches.
  Eigen::VectorXd ForwardDynamics(
      const Eigen::VectorXd& joint_tau,
      const std::map<std::string, Eigen::Matrix<double, 6, 1>>& wrenches) const;

  /// Integrates with zero joint torques (and whatever gravity the system has)
  /// to time t with a tight-accuracy Runge-Kutta-Merson integrator.
  void Simulate(double duration, double accuracy);

 private:
  struct LinkFrame {
    SimTK::MobilizedBodyIndex mobod;
    SimTK::Transform X_BL;  ///< link frame in the mobilized body's frame
  };
  void Build(const std::string& urdf_path, const std::vector<std::string>& joint_order,
             bool with_gravity);
  SimTK::Vector_<SimTK::SpatialVec> BodyForces(
      const std::map<std::string, Eigen::Matrix<double, 6, 1>>& wrenches) const;
  /// Simbody u index of each v index.
  int UIndexOfV(int k) const { return u_of_v_[k]; }

  SimTK::MultibodySystem system_;
  SimTK::SimbodyMatterSubsystem matter_;
  SimTK::GeneralForceSubsystem forces_;
  SimTK::MobilizedBody::Free base_;
  std::vector<SimTK::MobilizedBody::Pin> pins_;  ///< in the controller's joint order
  std::map<std::string, LinkFrame> links_;
  std::vector<int> u_of_v_;
  bool with_gravity_ = true;
  SimTK::State state_;
};

}  // namespace mbc::testing
