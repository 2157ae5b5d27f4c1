#include "mbc/estimator/leg_kinematics.h"

namespace mbc {

void ComputeLegKinematics(const RobotModel& model, Foot foot, const JointVector& joint_position,
                          LegKinematics* out) {
  // The chain from the foot's body up to the base, then composed downwards:
  // X_B,child = X_B,parent X_PJ Rot(axis_J, q) (the joint frame is the child's frame).
  std::array<int, kNumBodies> chain{};
  int n = 0;
  for (int i = model.foot(foot).body; i > 0 && n < kNumBodies; i = model.body(i).parent) {
    chain[n++] = i;
  }
  std::array<Eigen::Isometry3d, kNumBodies> X_BBody;
  std::array<Eigen::Vector3d, kNumBodies> axis_B;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int k = n - 1; k >= 0; --k) {
    const ModelBody& b = model.body(chain[k]);
    Eigen::Isometry3d X_BJ;
    X_BJ.linear().noalias() = X.linear() * b.X_PJ.linear();
    X_BJ.translation().noalias() = X.linear() * b.X_PJ.translation();
    X_BJ.translation() += X.translation();
    X_BJ.makeAffine();
    axis_B[k].noalias() = X_BJ.linear() * b.axis_J;
    X.linear().noalias() =
        X_BJ.linear() * Eigen::AngleAxisd(joint_position(b.joint), b.axis_J).toRotationMatrix();
    X.translation() = X_BJ.translation();
    X_BBody[k] = X;
  }
  const Eigen::Isometry3d& X_BA_body = model.foot(foot).X_BA;
  out->X_BA.linear().noalias() = X.linear() * X_BA_body.linear();
  out->X_BA.translation().noalias() = X.linear() * X_BA_body.translation();
  out->X_BA.translation() += X.translation();
  out->X_BA.makeAffine();
  // A revolute joint moves the ankle point at axis x (p_A - joint origin).
  out->J_BA.setZero();
  const Eigen::Vector3d p_BA = out->X_BA.translation();
  for (int k = 0; k < n; ++k) {
    const int j = model.body(chain[k]).joint;
    out->J_BA.col(j) = axis_B[k].cross(p_BA - X_BBody[k].translation());
  }
}

}  // namespace mbc
