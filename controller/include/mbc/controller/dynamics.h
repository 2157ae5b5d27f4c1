#pragma once

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mbc/controller/robot_model.h"
#include "mbc/controller/spatial.h"

namespace mbc {

using ConfigVector = Eigen::Matrix<double, kNq, 1>;
using VelocityVector = Eigen::Matrix<double, kNv, 1>;
using JointVector = Eigen::Matrix<double, kNumJoints, 1>;
using Matrix6xNv = Eigen::Matrix<double, 6, kNv>;
using MassMatrix = Eigen::Matrix<double, kNv, kNv>;

/// Every revolute joint moves one body, so the tree has the base plus one
/// body per joint.
constexpr int kNumBodies = 1 + kNumJoints;

/// One foot's kinematics at the current state, world axes.
struct FootKinematics {
  Eigen::Isometry3d X_WA = Eigen::Isometry3d::Identity();  ///< ankle frame pose in world
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();  ///< sole frame pose in world
  /// Jacobian of the ankle frame (6 x nv): rows (angular, linear of the
  /// ankle-frame origin), world axes; V_WA = J v.
  Matrix6xNv J = Matrix6xNv::Zero();
  Vector6d Jdot_v =
      Vector6d::Zero();  ///< d/dt(J) v: (angular, ankle-origin classical) acceleration at qdd = 0
  Vector6d V_WA =
      Vector6d::Zero();  ///< ankle twist (angular, linear of the ankle origin), world axes
};

/// Everything the dynamics functions compute, sized once from a RobotModel
/// (STYLE.md §2). Holds only numbers (no model data), so it can be copied and
/// reset freely. Spatial quantities marked "ground" use the convention of
/// spatial.h: world axes, linear parts referred to the world origin.
struct DynamicsWorkspace {
  /// Checks that the model has the biped's shape (kNumBodies bodies); throws
  /// ModelError otherwise. Not for the control tick.
  explicit DynamicsWorkspace(const RobotModel& model);

  // --- written by UpdateKinematics ---
  std::array<Eigen::Isometry3d, kNumBodies> X_WB;  ///< body poses in world
  std::array<Vector6d, kNumBodies> V_WB;           ///< body spatial velocities (ground)
  std::array<Vector6d, kNumBodies> S;  ///< joint axes as ground motion vectors (S[0] unused)
  std::array<Vector6d, kNumBodies>
      a_bias;  ///< body spatial accelerations at qdd = 0, no gravity (ground)
  std::array<Vector6d, kNumBodies> f_bias;     ///< I a_bias + V x* I V per body (ground)
  std::array<SpatialInertia, kNumBodies> I_B;  ///< body spatial inertias (ground)
  std::array<SpatialInertia, kNumBodies> I_C;  ///< composite (subtree) inertias (ground)
  Matrix6xNv A_O;   ///< momentum matrix about the world origin: h_O = A_O v
  Vector6d h_O;     ///< momentum about the world origin (ground)
  Vector6d hdot_O;  ///< its rate at qdd = 0 without gravity: sum of f_bias

  double mass = 0;                                   ///< total mass [kg]
  Eigen::Vector3d p_WCom = Eigen::Vector3d::Zero();  ///< CoM in world [m]
  Eigen::Vector3d v_WCom = Eigen::Vector3d::Zero();  ///< CoM velocity in world [m/s]
  Vector6d h = Vector6d::Zero();       ///< centroidal momentum (k about the CoM, l), world axes
  Matrix6xNv A = Matrix6xNv::Zero();   ///< centroidal momentum matrix: h = A v
  Vector6d Adot_v = Vector6d::Zero();  ///< d/dt(A) v, so that hdot = A qdd + Adot_v
  std::array<FootKinematics, kNumFeet> feet;  ///< indexed by index(Foot)

  // --- scratch of the inverse dynamics passes ---
  std::array<Vector6d, kNumBodies> a;  ///< body spatial accelerations minus gravity (ground)
  std::array<Vector6d, kNumBodies> f;  ///< subtree spatial forces (ground)
};

/// Forward kinematics of every body, their velocities and velocity-product
/// accelerations, body and composite inertias, total mass and CoM, the
/// centroidal momentum h, matrix A and bias Adot_v (Orin, Goswami, Lee 2013),
/// and both feet's poses, Jacobians J and Jdot_v (the A, Adot qdot, J and
/// Jdot qdot of Eq. (14)). The base quaternion in q is
/// normalized here. Writes every "UpdateKinematics" field of ws.
void UpdateKinematics(const RobotModel& model, const ConfigVector& q, const VelocityVector& v,
                      DynamicsWorkspace* ws);

/// The four stages of UpdateKinematics, in this order (exposed for timing
/// and for callers that need only the first ones).
/// 1. Body poses X_WB, ground velocities V_WB, joint axes S, a_bias.
void UpdateBodyKinematics(const RobotModel& model, const ConfigVector& q, const VelocityVector& v,
                          DynamicsWorkspace* ws);
/// 2. Body and composite inertias I_B, I_C, f_bias, h_O, hdot_O, mass, CoM, v_WCom, h.
void UpdateInertias(const RobotModel& model, DynamicsWorkspace* ws);
/// 3. Centroidal momentum matrix: A_O, A and Adot_v.
void UpdateCentroidalMomentumMatrix(const RobotModel& model, DynamicsWorkspace* ws);
/// 4. Both feet: poses, J, Jdot_v, V_WA.
void UpdateFeet(const RobotModel& model, DynamicsWorkspace* ws);

/// Floating-base inverse dynamics (RNEA): tau = M(q) qdd + C(q, v) - sum_f J_f^T w_f
/// (18, layout of v: force on the base in world axes, torque about the base
/// origin in world axes, 12 joint torques). qdd has the layout of v; a foot
/// wrench is (torque about the ankle-frame origin, force), world axes. C
/// includes gravity. Uses ws from UpdateKinematics at the same q, v; writes ws->a, ws->f.
void InverseDynamics(const RobotModel& model, const VelocityVector& qdd,
                     const std::array<Vector6d, kNumFeet>& foot_wrenches, DynamicsWorkspace* ws,
                     VelocityVector* tau);

/// Hybrid dynamics of the floating base (Featherstone 2008, ch. 9), the
/// feedforward torque tau_ff of Eq. (16): joint
/// accelerations given, zero generalized force on the base. Returns the base
/// acceleration (6, layout of v's first 6: classical acceleration of the base
/// origin, angular acceleration, world axes) and the 12 joint torques. Uses ws
/// from UpdateKinematics at the same q, v; writes ws->a, ws->f.
void HybridInverseDynamics(const RobotModel& model, const JointVector& joint_qdd,
                           const std::array<Vector6d, kNumFeet>& foot_wrenches,
                           DynamicsWorkspace* ws, Vector6d* base_qdd, JointVector* joint_tau);

/// Joint-space mass matrix M(q) (18 x 18, layout of v) by the composite-rigid-body
/// algorithm, from the composite inertias of UpdateKinematics.
void ComputeMassMatrix(const RobotModel& model, const DynamicsWorkspace& ws, MassMatrix* M);

/// Bias forces C(q, v) (Coriolis, centrifugal and gravity; layout of v):
/// InverseDynamics with qdd = 0 and no foot wrenches. Writes ws->a, ws->f.
void ComputeBiasForces(const RobotModel& model, DynamicsWorkspace* ws, VelocityVector* C);

}  // namespace mbc
