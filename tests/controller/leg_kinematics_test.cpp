#include "mbc/estimator/leg_kinematics.h"

#include <random>

#include <gtest/gtest.h>

#include "alloc_counter.h"
#include "mbc/controller/dynamics.h"

namespace mbc {
namespace {

const RobotModel& Model() {
  static const RobotModel model = RobotModel::Default();
  return model;
}

TEST(LegKinematicsTest, MatchesTheWholeBodyKinematicsWithTheBaseAtTheIdentity) {
  // The reference: UpdateKinematics of the controller's dynamics, base at
  // the identity, whose ankle Jacobian's linear rows are d p_WA / d q.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  DynamicsWorkspace ws(Model());
  for (int trial = 0; trial < 20; ++trial) {
    ConfigVector q = ConfigVector::Zero();
    q(3) = 1;
    for (int j = 0; j < kNumJoints; ++j) {
      const ModelJoint& mj = Model().joint(j);
      q(7 + j) = 0.5 * (mj.lower + mj.upper) + 0.4 * (mj.upper - mj.lower) * u(rng);
    }
    UpdateKinematics(Model(), q, VelocityVector::Zero(), &ws);
    for (Foot f : kFeet) {
      LegKinematics leg;
      ComputeLegKinematics(Model(), f, q.tail<kNumJoints>(), &leg);
      const FootKinematics& fk = ws.feet[index(f)];
      EXPECT_LT((leg.X_BA.translation() - fk.X_WA.translation()).norm(), 1e-12);
      EXPECT_LT((leg.X_BA.linear() - fk.X_WA.linear()).norm(), 1e-12);
      EXPECT_LT((leg.J_BA - fk.J.block<3, kNumJoints>(3, 6)).norm(), 1e-12) << name(f);
    }
  }
}

TEST(LegKinematicsTest, JacobianMatchesFiniteDifferences) {
  JointVector q;
  q << 0.1, 0.05, -0.3, 0.6, -0.3, 0.02, -0.1, -0.05, -0.4, 0.7, -0.2, 0.0;
  for (Foot f : kFeet) {
    LegKinematics leg;
    ComputeLegKinematics(Model(), f, q, &leg);
    for (int j = 0; j < kNumJoints; ++j) {
      const double h = 1e-6;
      JointVector qp = q, qm = q;
      qp(j) += h;
      qm(j) -= h;
      LegKinematics lp, lm;
      ComputeLegKinematics(Model(), f, qp, &lp);
      ComputeLegKinematics(Model(), f, qm, &lm);
      const Eigen::Vector3d fd = (lp.X_BA.translation() - lm.X_BA.translation()) / (2 * h);
      EXPECT_LT((leg.J_BA.col(j) - fd).norm(), 1e-8) << name(f) << " joint " << j;
    }
  }
}

TEST(LegKinematicsTest, AllocatesNothing) {
  const JointVector q = JointVector::Constant(0.1);
  LegKinematics leg;
  ComputeLegKinematics(Model(), Foot::kLeft, q, &leg);
  mbc::testing::AllocationCounter counter;
  ComputeLegKinematics(Model(), Foot::kLeft, q, &leg);
  ComputeLegKinematics(Model(), Foot::kRight, q, &leg);
  EXPECT_EQ(counter.count(), 0);
}

}  // namespace
}  // namespace mbc
