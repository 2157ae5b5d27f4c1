// The controller's Eigen dynamics against Simbody on the same URDF, built into
// a Simbody system independently of RobotModel (simbody_reference.h).
#include <cmath>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "dynamics_test_util.h"
#include "mbc/controller/dynamics.h"
#include "simbody_reference.h"

namespace mbc {
namespace {

using testing::RandomState;
using testing::SimbodyReference;
using Wrenches = std::map<std::string, Eigen::Matrix<double, 6, 1>>;

constexpr int kNumStates = 100;
constexpr double kTol = 1e-9;

const RobotModel& Model() {
  static const RobotModel model = RobotModel::Default();
  return model;
}

std::vector<std::string> JointOrder() {
  std::vector<std::string> names;
  for (const ModelJoint& j : Model().joints()) names.push_back(j.name);
  return names;
}

class DynamicsSimbodyTest : public ::testing::Test {
 protected:
  DynamicsSimbodyTest() : ws_(Model()), sb_(Model().urdf_path(), JointOrder(), true) {}

  /// Random state into both codes.
  void NextState() {
    RandomState(Model(), &rng_, &q_, &v_);
    UpdateKinematics(Model(), q_, v_, &ws_);
    sb_.SetState(q_, v_);
  }
  VelocityVector RandomQdd() {
    std::uniform_real_distribution<double> u(-5.0, 5.0);
    VelocityVector qdd;
    for (int i = 0; i < kNv; ++i) qdd(i) = u(rng_);
    return qdd;
  }
  std::array<Vector6d, kNumFeet> RandomWrenches() {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::array<Vector6d, kNumFeet> w;
    for (Vector6d& wi : w) {
      wi << 20 * u(rng_), 20 * u(rng_), 5 * u(rng_), 60 * u(rng_), 60 * u(rng_),
          300 + 200 * u(rng_);
    }
    return w;
  }
  static Wrenches ToSimbody(const std::array<Vector6d, kNumFeet>& w) {
    Wrenches out;
    for (Foot f : kFeet) out[Model().foot(f).ankle_frame] = w[index(f)];
    return out;
  }

  std::mt19937 rng_{2026};
  DynamicsWorkspace ws_;
  SimbodyReference sb_;
  ConfigVector q_;
  VelocityVector v_;
};

TEST_F(DynamicsSimbodyTest, ReferenceStateMappingRoundTrips) {
  // The reference's own check: (q, v) in our layout survives the trip through
  // Simbody's Free and Pin coordinates, and Simbody's torso velocity is v's
  // base rows (base-origin velocity and angular velocity, world axes).
  for (int s = 0; s < 10; ++s) {
    NextState();
    Eigen::VectorXd q, v;
    sb_.GetState(&q, &v);
    const Eigen::Vector4d quat = q.segment<4>(3);
    const Eigen::Vector4d quat_in = q_.segment<4>(3);
    EXPECT_NEAR(std::abs(quat.dot(quat_in)), 1.0, 1e-14);  // same rotation, either sign
    MBC_EXPECT_REL(q.head<3>(), q_.head<3>(), 1e-14);
    MBC_EXPECT_REL(q.tail<kNumJoints>(), q_.tail<kNumJoints>(), 1e-14);
    MBC_EXPECT_REL(v, v_, 1e-14);
  }
}

TEST_F(DynamicsSimbodyTest, MassCenterOfMassAndCentroidalMomentum) {
  for (int s = 0; s < kNumStates; ++s) {
    NextState();
    EXPECT_NEAR(ws_.mass, sb_.Mass(), kTol * sb_.Mass());
    MBC_EXPECT_REL(ws_.p_WCom, sb_.Com(), kTol);
    MBC_EXPECT_REL(ws_.v_WCom, sb_.ComVelocity(), kTol);
    MBC_EXPECT_REL(ws_.h, sb_.CentralMomentum(), kTol);
    MBC_EXPECT_REL(ws_.h, sb_.MomentumAboutGroundOriginShiftedToCom(), kTol);
  }
}

TEST_F(DynamicsSimbodyTest, EveryLinkFrameAndFootPose) {
  for (int s = 0; s < kNumStates; ++s) {
    NextState();
    for (int i = 0; i < Model().num_bodies(); ++i) {
      const Eigen::Isometry3d ref = sb_.LinkPose(Model().body(i).name);
      MBC_EXPECT_REL(ws_.X_WB[i].matrix(), ref.matrix(), kTol) << Model().body(i).name;
    }
    // Welded links (head, arms, soles) through the body they are lumped into.
    for (const ModelFrame& fr : Model().frames()) {
      const Eigen::Isometry3d X = ws_.X_WB[fr.body] * fr.X_BF;
      MBC_EXPECT_REL(X.matrix(), sb_.LinkPose(fr.name).matrix(), kTol) << fr.name;
    }
    for (Foot f : kFeet) {
      const FootKinematics& fk = ws_.feet[index(f)];
      MBC_EXPECT_REL(fk.X_WA.matrix(), sb_.LinkPose(Model().foot(f).ankle_frame).matrix(), kTol);
      MBC_EXPECT_REL(fk.X_WS.matrix(), sb_.LinkPose(Model().foot(f).sole_frame).matrix(), kTol);
    }
  }
}

TEST_F(DynamicsSimbodyTest, FootJacobiansAndBias) {
  for (int s = 0; s < kNumStates; ++s) {
    NextState();
    for (Foot f : kFeet) {
      const FootKinematics& fk = ws_.feet[index(f)];
      const std::string& ankle = Model().foot(f).ankle_frame;
      const Eigen::MatrixXd J_ref = sb_.LinkJacobian(ankle);
      MBC_EXPECT_REL(fk.J, J_ref, kTol) << name(f);
      MBC_EXPECT_REL(fk.Jdot_v, sb_.LinkJacobianBias(ankle), kTol) << name(f);
      const Vector6d V_ref = J_ref * v_;
      MBC_EXPECT_REL(fk.V_WA, V_ref, kTol) << name(f);
    }
  }
}

TEST_F(DynamicsSimbodyTest, InverseDynamicsWithoutAndWithFootWrenches) {
  const std::array<Vector6d, kNumFeet> none = {Vector6d::Zero(), Vector6d::Zero()};
  for (int s = 0; s < kNumStates; ++s) {
    NextState();
    const VelocityVector qdd = RandomQdd();
    VelocityVector tau;
    InverseDynamics(Model(), qdd, none, &ws_, &tau);
    MBC_EXPECT_REL(tau, sb_.InverseDynamics(qdd, {}), kTol);
    const std::array<Vector6d, kNumFeet> w = RandomWrenches();
    InverseDynamics(Model(), qdd, w, &ws_, &tau);
    MBC_EXPECT_REL(tau, sb_.InverseDynamics(qdd, ToSimbody(w)), kTol);
  }
}

TEST_F(DynamicsSimbodyTest, MassMatrixAndBiasForces) {
  for (int s = 0; s < kNumStates; ++s) {
    NextState();
    MassMatrix M;
    ComputeMassMatrix(Model(), ws_, &M);
    VelocityVector C;
    ComputeBiasForces(Model(), &ws_, &C);
    const Eigen::VectorXd C_ref = sb_.InverseDynamics(VelocityVector::Zero(), {});
    MBC_EXPECT_REL(C, C_ref, kTol);
    // Column k of M is the residual for a unit acceleration k, minus the bias.
    for (int k = 0; k < kNv; ++k) {
      const Eigen::VectorXd col = sb_.InverseDynamics(VelocityVector::Unit(k), {}) - C_ref;
      EXPECT_LE(testing::RelativeError(M.col(k), col), kTol) << "column " << k;
    }
  }
}

TEST_F(DynamicsSimbodyTest, HybridInverseDynamicsAgainstSimbodyForwardDynamics) {
  // Simbody's forward dynamics under the hybrid torques and the same foot
  // wrenches, with no force on the base, must give back the joint
  // accelerations and the base acceleration.
  for (int s = 0; s < kNumStates; ++s) {
    NextState();
    const JointVector joint_qdd = RandomQdd().tail<kNumJoints>();
    const std::array<Vector6d, kNumFeet> w = RandomWrenches();
    Vector6d base_qdd;
    JointVector joint_tau;
    HybridInverseDynamics(Model(), joint_qdd, w, &ws_, &base_qdd, &joint_tau);
    const Eigen::VectorXd qdd_ref = sb_.ForwardDynamics(joint_tau, ToSimbody(w));
    MBC_EXPECT_REL(base_qdd, qdd_ref.head<6>(), kTol);
    MBC_EXPECT_REL(joint_qdd, qdd_ref.tail<kNumJoints>(), kTol);
  }
}

TEST(DynamicsSimbodyFreeFlightTest, MomentumIsConservedAlongSimbodyTrajectory) {
  // No gravity, no contact, zero joint torques: Simbody integrates the
  // motion, our code evaluates h along it. h must stay constant and the CoM
  // must move in a straight line at constant speed.
  SimbodyReference sb(Model().urdf_path(), JointOrder(), /*with_gravity=*/false);
  DynamicsWorkspace ws(Model());
  std::mt19937 rng(7);
  for (int trial = 0; trial < 3; ++trial) {
    ConfigVector q0;
    VelocityVector v0;
    RandomState(Model(), &rng, &q0, &v0);
    sb.SetState(q0, v0);
    UpdateKinematics(Model(), q0, v0, &ws);
    const Vector6d h0 = ws.h;
    const Eigen::Vector3d c0 = ws.p_WCom;
    const double step = 0.05;
    for (int k = 1; k <= 10; ++k) {
      sb.Simulate(step, 1e-12);
      Eigen::VectorXd q, v;
      sb.GetState(&q, &v);
      const ConfigVector qc = q;
      const VelocityVector vc = v;
      UpdateKinematics(Model(), qc, vc, &ws);
      MBC_EXPECT_REL(ws.h, h0, 1e-8) << "t = " << k * step;
      MBC_EXPECT_REL(ws.p_WCom, (c0 + k * step * h0.tail<3>() / ws.mass).eval(), 1e-8);
      if (k == 10) {
        // The motion is not trivial: the joints have moved.
        EXPECT_GT((qc.tail<kNumJoints>() - q0.tail<kNumJoints>()).norm(), 0.1);
      }
    }
  }
}

}  // namespace
}  // namespace mbc
