#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mbc/controller/dynamics.h"
#include "mbc/controller/robot_model.h"

namespace mbc {

/// One leg's forward kinematics with the base at the identity: the ankle
/// frame in the base frame and the Jacobian of its origin with respect to
/// the joint angles.
struct LegKinematics {
  Eigen::Isometry3d X_BA = Eigen::Isometry3d::Identity();  ///< ankle frame in the base frame
  /// d p_BA / d q (3 x 12, base axes); only the leg's own six columns are non-zero.
  Eigen::Matrix<double, 3, kNumJoints> J_BA = Eigen::Matrix<double, 3, kNumJoints>::Zero();
};

/// Forward kinematics of foot `foot` from the joint angles alone (model
/// order), walking only the chain from the base to the foot's body.
/// Allocation-free. Writes every field of *out.
void ComputeLegKinematics(const RobotModel& model, Foot foot, const JointVector& joint_position,
                          LegKinematics* out);

}  // namespace mbc
