// Tests of the controller's rigid-body dynamics that need no second dynamics
// code: finite differences, hand formulas and internal consistency. The
// comparison with Simbody is in dynamics_simbody_test.cpp.
#include "mbc/controller/dynamics.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "alloc_counter.h"
#include "dynamics_test_util.h"

namespace mbc {
namespace {

using testing::Advance;
using testing::RandomState;

constexpr int kNumStates = 100;

const RobotModel& Model() {
  static const RobotModel model = RobotModel::Default();
  return model;
}

std::array<Vector6d, kNumFeet> RandomWrenches(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::array<Vector6d, kNumFeet> w;
  for (Vector6d& wi : w) {
    wi << 20 * u(*rng), 20 * u(*rng), 5 * u(*rng), 60 * u(*rng), 60 * u(*rng), 300 + 200 * u(*rng);
  }
  return w;
}

VelocityVector RandomQdd(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  VelocityVector qdd;
  for (int i = 0; i < kNv; ++i) qdd(i) = u(*rng);
  return qdd;
}

TEST(DynamicsTest, MomentumEqualsAv) {
  std::mt19937 rng(11);
  DynamicsWorkspace ws(Model());
  for (int s = 0; s < kNumStates; ++s) {
    ConfigVector q;
    VelocityVector v;
    RandomState(Model(), &rng, &q, &v);
    UpdateKinematics(Model(), q, v, &ws);
    const Vector6d Av = ws.A * v;
    MBC_EXPECT_REL(Av, ws.h, 1e-12);
    // The linear rows of A give m v_com.
    MBC_EXPECT_REL(ws.h.tail<3>(), ws.mass * ws.v_WCom, 1e-12);
  }
}

TEST(DynamicsTest, AdotVMatchesFiniteDifferenceOfAv) {
  std::mt19937 rng(12);
  DynamicsWorkspace ws(Model());
  const double dt = 1e-6;
  for (int s = 0; s < kNumStates; ++s) {
    ConfigVector q;
    VelocityVector v;
    RandomState(Model(), &rng, &q, &v);
    UpdateKinematics(Model(), Advance(q, v, dt), v, &ws);
    const Vector6d Av_plus = ws.A * v;
    UpdateKinematics(Model(), Advance(q, v, -dt), v, &ws);
    const Vector6d Av_minus = ws.A * v;
    UpdateKinematics(Model(), q, v, &ws);
    const Vector6d fd = (Av_plus - Av_minus) / (2 * dt);
    MBC_EXPECT_REL(ws.Adot_v, fd, 1e-6);
  }
}

TEST(DynamicsTest, FootJacobianAndJdotVMatchFiniteDifferences) {
  std::mt19937 rng(13);
  DynamicsWorkspace ws(Model());
  const double dt = 1e-6;
  for (int s = 0; s < kNumStates; ++s) {
    ConfigVector q;
    VelocityVector v;
    RandomState(Model(), &rng, &q, &v);
    std::array<FootKinematics, kNumFeet> plus, minus;
    UpdateKinematics(Model(), Advance(q, v, dt), v, &ws);
    plus = ws.feet;
    UpdateKinematics(Model(), Advance(q, v, -dt), v, &ws);
    minus = ws.feet;
    UpdateKinematics(Model(), q, v, &ws);
    for (Foot f : kFeet) {
      const FootKinematics& fk = ws.feet[index(f)];
      const FootKinematics& fp = plus[index(f)];
      const FootKinematics& fm = minus[index(f)];
      // J v against the motion of the ankle frame: origin velocity, and the
      // angular velocity from the rotation between the two neighbours.
      Vector6d fd_twist;
      const Eigen::AngleAxisd dR(fp.X_WA.linear() * fm.X_WA.linear().transpose());
      fd_twist.head<3>() = dR.angle() * dR.axis() / (2 * dt);
      fd_twist.tail<3>() = (fp.X_WA.translation() - fm.X_WA.translation()) / (2 * dt);
      const Vector6d Jv = fk.J * v;
      MBC_EXPECT_REL(Jv, fd_twist, 1e-6) << name(f);
      MBC_EXPECT_REL(fk.V_WA, Jv, 1e-12) << name(f);
      // Jdot v against the change of J v along the motion.
      const Vector6d fd_Jdot_v = (fp.J * v - fm.J * v) / (2 * dt);
      MBC_EXPECT_REL(fk.Jdot_v, fd_Jdot_v, 1e-6) << name(f);
      // The sole frame is the ankle frame shifted along its own axes.
      EXPECT_TRUE(fk.X_WS.isApprox(fk.X_WA * Model().foot(f).X_AS, 1e-12));
    }
  }
}

TEST(DynamicsTest, HybridInverseDynamicsIsConsistentWithInverseDynamics) {
  std::mt19937 rng(14);
  DynamicsWorkspace ws(Model());
  for (int s = 0; s < kNumStates; ++s) {
    ConfigVector q;
    VelocityVector v;
    RandomState(Model(), &rng, &q, &v);
    const VelocityVector qdd_random = RandomQdd(&rng);
    const std::array<Vector6d, kNumFeet> w = RandomWrenches(&rng);
    UpdateKinematics(Model(), q, v, &ws);
    const JointVector joint_qdd = qdd_random.tail<kNumJoints>();
    Vector6d base_qdd;
    JointVector joint_tau;
    HybridInverseDynamics(Model(), joint_qdd, w, &ws, &base_qdd, &joint_tau);
    VelocityVector qdd;
    qdd << base_qdd, joint_qdd;
    VelocityVector tau;
    InverseDynamics(Model(), qdd, w, &ws, &tau);
    // Scale for the base rows: the size of the forces involved.
    const double scale = std::max({1.0, ws.mass * 9.81, w[0].norm(), w[1].norm()});
    EXPECT_LE(tau.head<6>().norm() / scale, 1e-9) << tau.head<6>().transpose();
    MBC_EXPECT_REL(tau.tail<kNumJoints>(), joint_tau, 1e-9);
  }
}

TEST(DynamicsTest, MassMatrixAndBiasReproduceInverseDynamics) {
  std::mt19937 rng(15);
  DynamicsWorkspace ws(Model());
  for (int s = 0; s < kNumStates; ++s) {
    ConfigVector q;
    VelocityVector v;
    RandomState(Model(), &rng, &q, &v);
    const VelocityVector qdd = RandomQdd(&rng);
    const std::array<Vector6d, kNumFeet> w = RandomWrenches(&rng);
    UpdateKinematics(Model(), q, v, &ws);
    MassMatrix M;
    VelocityVector C, tau;
    ComputeMassMatrix(Model(), ws, &M);
    ComputeBiasForces(Model(), &ws, &C);
    InverseDynamics(Model(), qdd, w, &ws, &tau);
    VelocityVector expected = M * qdd + C;
    for (Foot f : kFeet) expected -= ws.feet[index(f)].J.transpose() * w[index(f)];
    MBC_EXPECT_REL(tau, expected, 1e-12);
    EXPECT_TRUE(M.isApprox(M.transpose(), 1e-14));
    // Kinetic energy: 1/2 v^T M v against the sum over bodies of
    // 1/2 (m |v_cm|^2 + w^T I w), from each body's velocity.
    double ke = 0;
    for (int i = 0; i < kNumBodies; ++i) {
      const ModelBody& b = Model().body(i);
      const Eigen::Vector3d w_i = ws.V_WB[i].head<3>();
      const Eigen::Vector3d p_cm = ws.X_WB[i] * b.p_BBcm;
      const Eigen::Vector3d v_cm = ws.V_WB[i].tail<3>() + w_i.cross(p_cm);
      const Eigen::Matrix3d R = ws.X_WB[i].linear();
      ke += 0.5 * (b.mass * v_cm.squaredNorm() + w_i.dot(R * b.I_BBcm * R.transpose() * w_i));
    }
    EXPECT_NEAR(0.5 * v.dot(M * v), ke, 1e-12 * ke);
    // The mass matrix's base block holds the total mass.
    const Eigen::Matrix3d M_lin = M.topLeftCorner<3, 3>();
    EXPECT_TRUE(M_lin.isApprox(Model().mass() * Eigen::Matrix3d::Identity(), 1e-14));
  }
}

TEST(DynamicsTest, StaticGravityLoadByHand) {
  // At rest with qdd = 0 and no contact, the base must hold the whole weight:
  // force m |g| up, torque (c - p_base) x (m |g| z) about the base origin.
  std::mt19937 rng(16);
  DynamicsWorkspace ws(Model());
  for (int s = 0; s < 20; ++s) {
    ConfigVector q;
    VelocityVector v;
    RandomState(Model(), &rng, &q, &v);
    v.setZero();
    UpdateKinematics(Model(), q, v, &ws);
    VelocityVector C;
    ComputeBiasForces(Model(), &ws, &C);
    const Eigen::Vector3d weight(0, 0, -9.81 * Model().mass());
    MBC_EXPECT_REL(C.head<3>(), -weight, 1e-12);
    const Eigen::Vector3d r = ws.p_WCom - q.head<3>();
    MBC_EXPECT_REL(C.segment<3>(3), -r.cross(weight), 1e-12);
    EXPECT_NEAR(ws.mass, Model().mass(), 1e-12);
    EXPECT_LT(ws.h.norm(), 1e-14);
    EXPECT_LT(ws.Adot_v.norm(), 1e-14);
  }
}

TEST(DynamicsTest, FootWrenchEnterAsJacobianTranspose) {
  // With one foot pushing, the base rows change by -(J^T w)'s base rows: a
  // pure force f at the ankle gives force -f and torque -(p_A - p_base) x f.
  std::mt19937 rng(17);
  DynamicsWorkspace ws(Model());
  ConfigVector q;
  VelocityVector v;
  RandomState(Model(), &rng, &q, &v);
  UpdateKinematics(Model(), q, v, &ws);
  const VelocityVector qdd = RandomQdd(&rng);
  std::array<Vector6d, kNumFeet> none = {Vector6d::Zero(), Vector6d::Zero()};
  std::array<Vector6d, kNumFeet> push = none;
  push[index(Foot::kLeft)] << 0, 0, 0, 30, -40, 500;
  VelocityVector tau0, tau1;
  InverseDynamics(Model(), qdd, none, &ws, &tau0);
  InverseDynamics(Model(), qdd, push, &ws, &tau1);
  const Eigen::Vector3d f = push[0].tail<3>();
  const Eigen::Vector3d r = ws.feet[0].X_WA.translation() - q.head<3>();
  MBC_EXPECT_REL((tau1 - tau0).head<3>(), -f, 1e-12);
  MBC_EXPECT_REL((tau1 - tau0).segment<3>(3), -r.cross(f), 1e-12);
  // The right leg's joints feel nothing from the left foot.
  EXPECT_LT((tau1 - tau0).tail<6>().norm(), 1e-9);
}

TEST(DynamicsTest, UnnormalizedQuaternionIsNormalized) {
  std::mt19937 rng(18);
  DynamicsWorkspace ws(Model());
  ConfigVector q;
  VelocityVector v;
  RandomState(Model(), &rng, &q, &v);
  UpdateKinematics(Model(), q, v, &ws);
  const Matrix6xNv A = ws.A;
  const Eigen::Isometry3d X = ws.feet[0].X_WS;
  q.segment<4>(3) *= 1.7;
  UpdateKinematics(Model(), q, v, &ws);
  EXPECT_TRUE(ws.A.isApprox(A, 1e-13));
  EXPECT_TRUE(ws.feet[0].X_WS.isApprox(X, 1e-13));
}

TEST(DynamicsTest, NaNWorkspaceGivesFiniteOutputs) {
  // Every number in the workspace (it holds only doubles) starts as NaN; one
  // update on valid input must overwrite everything it reports.
  DynamicsWorkspace ws(Model());
  static_assert(sizeof(DynamicsWorkspace) % sizeof(double) == 0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  unsigned char* bytes = reinterpret_cast<unsigned char*>(&ws);
  for (size_t k = 0; k < sizeof(ws) / sizeof(double); ++k) {
    std::memcpy(bytes + k * sizeof(double), &nan, sizeof(double));
  }
  ASSERT_TRUE(std::isnan(ws.mass));
  std::mt19937 rng(19);
  ConfigVector q;
  VelocityVector v;
  RandomState(Model(), &rng, &q, &v);
  const std::array<Vector6d, kNumFeet> w = RandomWrenches(&rng);
  UpdateKinematics(Model(), q, v, &ws);
  VelocityVector tau, C;
  InverseDynamics(Model(), RandomQdd(&rng), w, &ws, &tau);
  Vector6d base_qdd;
  JointVector joint_tau;
  HybridInverseDynamics(Model(), RandomQdd(&rng).tail<kNumJoints>(), w, &ws, &base_qdd, &joint_tau);
  MassMatrix M;
  M.setConstant(nan);
  ComputeMassMatrix(Model(), ws, &M);
  ComputeBiasForces(Model(), &ws, &C);

  EXPECT_TRUE(std::isfinite(ws.mass));
  EXPECT_TRUE(ws.p_WCom.allFinite());
  EXPECT_TRUE(ws.v_WCom.allFinite());
  EXPECT_TRUE(ws.h.allFinite());
  EXPECT_TRUE(ws.A.allFinite());
  EXPECT_TRUE(ws.A_O.allFinite());
  EXPECT_TRUE(ws.Adot_v.allFinite());
  for (int i = 0; i < kNumBodies; ++i) {
    EXPECT_TRUE(ws.X_WB[i].matrix().allFinite()) << i;
    EXPECT_TRUE(ws.V_WB[i].allFinite()) << i;
  }
  for (const FootKinematics& fk : ws.feet) {
    EXPECT_TRUE(fk.X_WA.matrix().allFinite());
    EXPECT_TRUE(fk.X_WS.matrix().allFinite());
    EXPECT_TRUE(fk.J.allFinite());
    EXPECT_TRUE(fk.Jdot_v.allFinite());
    EXPECT_TRUE(fk.V_WA.allFinite());
  }
  EXPECT_TRUE(tau.allFinite());
  EXPECT_TRUE(base_qdd.allFinite());
  EXPECT_TRUE(joint_tau.allFinite());
  EXPECT_TRUE(M.allFinite());
  EXPECT_TRUE(C.allFinite());
}

TEST(DynamicsTest, NaNInputPropagatesWithoutCrashing) {
  // Input checks belong to the caller; a NaN state must not crash and must
  // show up in the outputs so that a finiteness check downstream sees it.
  DynamicsWorkspace ws(Model());
  std::mt19937 rng(21);
  ConfigVector q;
  VelocityVector v;
  RandomState(Model(), &rng, &q, &v);
  v(9) = std::numeric_limits<double>::quiet_NaN();
  UpdateKinematics(Model(), q, v, &ws);
  EXPECT_FALSE(ws.h.allFinite());
  VelocityVector tau;
  InverseDynamics(Model(), RandomQdd(&rng), RandomWrenches(&rng), &ws, &tau);
  EXPECT_FALSE(tau.allFinite());
}

TEST(DynamicsTest, FullUpdateAllocatesNothing) {
  DynamicsWorkspace ws(Model());
  std::mt19937 rng(20);
  ConfigVector q;
  VelocityVector v;
  RandomState(Model(), &rng, &q, &v);
  const VelocityVector qdd = RandomQdd(&rng);
  const JointVector joint_qdd = qdd.tail<kNumJoints>();
  const std::array<Vector6d, kNumFeet> w = RandomWrenches(&rng);
  VelocityVector tau, C;
  Vector6d base_qdd;
  JointVector joint_tau;
  MassMatrix M;
  testing::AllocationCounter counter;
  UpdateKinematics(Model(), q, v, &ws);
  InverseDynamics(Model(), qdd, w, &ws, &tau);
  HybridInverseDynamics(Model(), joint_qdd, w, &ws, &base_qdd, &joint_tau);
  ComputeMassMatrix(Model(), ws, &M);
  ComputeBiasForces(Model(), &ws, &C);
  EXPECT_EQ(counter.count(), 0);
}

}  // namespace
}  // namespace mbc
