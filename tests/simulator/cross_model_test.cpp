// Simbody (the simulator) against an independent Eigen forward kinematics on
// the controller's URDF loader: sole poses, CoM and centroidal momentum at a
// random state, and the published state layout (DESIGN.md conventions).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "mbc/controller/robot_model.h"
#include "mbc/simulator/simulator.h"

namespace mbc {
namespace {

struct Kinematics {
  std::vector<Eigen::Isometry3d> X_WB;
  std::vector<Eigen::Vector3d> w_W, v_W;  // angular velocity, body-origin velocity
};

// q, v in the DESIGN.md layout.
Kinematics Forward(const RobotModel& model, const std::array<double, 19>& q,
                   const std::array<double, 18>& v) {
  Kinematics k;
  const int n = model.num_bodies();
  k.X_WB.resize(n);
  k.w_W.resize(n);
  k.v_W.resize(n);
  const Eigen::Quaterniond quat(q[3], q[4], q[5], q[6]);
  k.X_WB[0] = Eigen::Translation3d(q[0], q[1], q[2]) * quat.normalized();
  k.v_W[0] = Eigen::Vector3d(v[0], v[1], v[2]);
  k.w_W[0] = Eigen::Vector3d(v[3], v[4], v[5]);
  for (int b = 1; b < n; ++b) {
    const ModelBody& body = model.body(b);
    const int p = body.parent;
    const double angle = q[7 + body.joint];
    const double rate = v[6 + body.joint];
    const Eigen::Isometry3d X_WJ = k.X_WB[p] * body.X_PJ;
    k.X_WB[b] = X_WJ * Eigen::AngleAxisd(angle, body.axis_J);
    const Eigen::Vector3d axis_W = X_WJ.linear() * body.axis_J;
    const Eigen::Vector3d r = k.X_WB[b].translation() - k.X_WB[p].translation();
    k.w_W[b] = k.w_W[p] + axis_W * rate;
    k.v_W[b] = k.v_W[p] + k.w_W[p].cross(r);
  }
  return k;
}

// The robot files of config/robots/ and the total mass of each URDF's links
// (summed by hand from the files: welded or not, every link's mass counts).
struct Robot {
  const char* file;
  double mass;
};
class CrossModel : public ::testing::TestWithParam<Robot> {};

TEST_P(CrossModel, SimbodyMatchesEigenKinematicsAndMomentum) {
  const std::string file = std::string(MBC_CONFIG_DIR) + "/robots/" + GetParam().file;
  const RobotModel model = RobotModel::LoadFile(file);
  sim::SimConfig config;
  config.robot_file = file;
  sim::Simulator simulator(config);
  ASSERT_EQ(model.num_bodies(), static_cast<int>(simulator.body_names().size()));
  for (int i = 0; i < kNumJoints; ++i) EXPECT_EQ(model.joint(i).name, simulator.joint_names()[i]);
  EXPECT_NEAR(model.mass(), GetParam().mass, 1e-9);

  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::array<double, 19> q{};
  std::array<double, 18> v{};
  Eigen::Quaterniond quat(1.0 + 0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng));
  quat.normalize();
  q[0] = u(rng);
  q[1] = u(rng);
  q[2] = 1.0 + u(rng);
  q[3] = quat.w();
  q[4] = quat.x();
  q[5] = quat.y();
  q[6] = quat.z();
  for (int i = 0; i < kNumJoints; ++i) q[7 + i] = 0.5 * u(rng);
  for (int i = 0; i < 18; ++i) v[i] = u(rng);
  simulator.SetRobotState(q, v);

  // The published state reads back what was set (layout and frames).
  sim::RobotState s;
  simulator.GetRobotState(&s);
  for (int i = 0; i < 19; ++i) EXPECT_NEAR(s.q[i], q[i], 1e-12) << "q " << i;
  for (int i = 0; i < 18; ++i) EXPECT_NEAR(s.v[i], v[i], 1e-12) << "v " << i;

  const Kinematics k = Forward(model, q, v);
  for (Foot f : kFeet) {
    const ModelFoot& foot = model.foot(f);
    const Eigen::Isometry3d X_WS = k.X_WB[foot.body] * foot.X_BS;
    double p[3], R[9];
    simulator.SolePose(index(f), p, R);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(p[i], X_WS.translation()[i], 1e-12);
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(R[3 * i + j], X_WS.linear()(i, j), 1e-12);
    }
  }
  Eigen::Vector3d com = Eigen::Vector3d::Zero(), l = Eigen::Vector3d::Zero();
  for (int b = 0; b < model.num_bodies(); ++b) {
    const ModelBody& body = model.body(b);
    com += body.mass * (k.X_WB[b] * body.p_BBcm);
  }
  com /= model.mass();
  Eigen::Vector3d kc = Eigen::Vector3d::Zero();
  for (int b = 0; b < model.num_bodies(); ++b) {
    const ModelBody& body = model.body(b);
    const Eigen::Matrix3d R = k.X_WB[b].linear();
    const Eigen::Vector3d c = k.X_WB[b] * body.p_BBcm;
    const Eigen::Vector3d vc = k.v_W[b] + k.w_W[b].cross(c - k.X_WB[b].translation());
    l += body.mass * vc;
    kc += R * body.I_BBcm * R.transpose() * k.w_W[b] + body.mass * (c - com).cross(vc);
  }
  sim::SimTruth t;
  simulator.GetTruth(&t);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(t.com[i], com[i], 1e-12) << "com " << i;
    EXPECT_NEAR(t.momentum[i], kc[i], 1e-10) << "k " << i;
    EXPECT_NEAR(t.momentum[3 + i], l[i], 1e-10) << "l " << i;
    EXPECT_NEAR(t.com_velocity[i], l[i] / model.mass(), 1e-12) << "com velocity " << i;
  }
}

// talos_reduced.urdf: 90.272192 kg over its links; g1_29dof_rev_1_0.urdf: 33.34114202 kg.
INSTANTIATE_TEST_SUITE_P(Robots, CrossModel,
                         ::testing::Values(Robot{"biped.yaml", 52.0},
                                           Robot{"talos.yaml", 90.272192},
                                           Robot{"g1.yaml", 33.34114202}),
                         [](const ::testing::TestParamInfo<Robot>& robot) {
                           const std::string f = robot.param.file;
                           return f.substr(0, f.find('.'));
                         });

}  // namespace
}  // namespace mbc
