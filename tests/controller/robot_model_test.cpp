#include "mbc/controller/robot_model.h"

#include <cstdio>
#include <fstream>
#include <regex>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

namespace mbc {
namespace {

const RobotModel& Model() {
  static const RobotModel model = RobotModel::Default();
  return model;
}

TEST(RobotModelTest, TotalMassIs52Kg) { EXPECT_NEAR(Model().mass(), 52.0, 0.01); }

TEST(RobotModelTest, TwelveJointsInDocumentedOrder) {
  const char* kExpected[kNumJoints] = {
      "l_hip_yaw", "l_hip_roll", "l_hip_pitch", "l_knee", "l_ankle_pitch", "l_ankle_roll",
      "r_hip_yaw", "r_hip_roll", "r_hip_pitch", "r_knee", "r_ankle_pitch", "r_ankle_roll"};
  for (int i = 0; i < kNumJoints; ++i) EXPECT_EQ(Model().joint(i).name, kExpected[i]) << i;
}

TEST(RobotModelTest, BodiesAreTopologicallyOrdered) {
  const RobotModel& m = Model();
  ASSERT_EQ(m.num_bodies(), 1 + kNumJoints);
  EXPECT_EQ(m.body(0).name, "torso");
  EXPECT_EQ(m.body(0).parent, -1);
  for (int i = 1; i < m.num_bodies(); ++i) {
    EXPECT_LT(m.body(i).parent, i);
    EXPECT_GE(m.body(i).parent, 0);
    EXPECT_EQ(m.joint(m.body(i).joint).body, i);
    EXPECT_NEAR(m.body(i).axis_J.norm(), 1.0, 1e-12);
  }
}

TEST(RobotModelTest, EveryInertiaIsPhysical) {
  for (const ModelBody& b : Model().bodies()) {
    EXPECT_GT(b.mass, 0) << b.name;
    EXPECT_TRUE(b.I_BBcm.isApprox(b.I_BBcm.transpose(), 1e-12)) << b.name;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(b.I_BBcm);
    const Eigen::Vector3d d = eig.eigenvalues();
    EXPECT_GT(d.minCoeff(), 0) << b.name;
    EXPECT_GE(d(0) + d(1), d(2)) << b.name;
    EXPECT_GE(d(1) + d(2), d(0)) << b.name;
    EXPECT_GE(d(0) + d(2), d(1)) << b.name;
  }
}

TEST(RobotModelTest, TorsoLumpsHeadAndArms) {
  // torso 24 kg + head 4 kg + two arms of 3 kg, welded by fixed joints.
  EXPECT_NEAR(Model().body(0).mass, 34.0, 1e-12);
  // Hand formula for the lumped CoM height: (24*0.20 + 4*(0.46+0.11) + 6*(0.40-0.25)) / 34.
  EXPECT_NEAR(Model().body(0).p_BBcm.z(), (24 * 0.20 + 4 * 0.57 + 6 * 0.15) / 34.0, 1e-12);
}

TEST(RobotModelTest, EveryJointHasLimits) {
  for (const ModelJoint& j : Model().joints()) {
    EXPECT_LT(j.lower, j.upper) << j.name;
    EXPECT_GT(j.velocity_limit, 0) << j.name;
    EXPECT_GT(j.effort_limit, 0) << j.name;
  }
}

TEST(RobotModelTest, SoleFramesPresentAndParallelToAnkle) {
  for (Foot f : kFeet) {
    const ModelFoot& foot = Model().foot(f);
    EXPECT_GE(Model().FindFrame(foot.sole_frame), 0);
    EXPECT_GE(Model().FindFrame(foot.ankle_frame), 0);
    EXPECT_NEAR(foot.sole_length, 0.22, 1e-12);
    EXPECT_NEAR(foot.sole_width, 0.12, 1e-12);
    EXPECT_TRUE(foot.X_AS.linear().isIdentity(1e-12));
    // The ankle is a few cm above the sole.
    EXPECT_NEAR(foot.X_AS.translation().z(), -0.08, 1e-12);
  }
}

// ---- malformed URDFs: each gives an error naming the file and the element.

std::string ReadDefault() {
  std::ifstream in(RobotModel::Default().urdf_path());
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

// The biped's robot file with its URDF replaced.
std::string LoadError(const std::string& urdf_path) {
  models::RobotFile robot = models::LoadRobotFile(models::DefaultRobotFilePath());
  robot.urdf_path = urdf_path;
  try {
    RobotModel::Load(robot);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

TEST(RobotModelLoadErrors, MissingFile) {
  const std::string err = LoadError("/nonexistent/robot.urdf");
  EXPECT_NE(err.find("/nonexistent/robot.urdf: cannot open URDF"), std::string::npos) << err;
}

TEST(RobotModelLoadErrors, MalformedXmlNamesLine) {
  const std::string path =
      WriteTemp("bad_xml.urdf", "<robot name=\"x\">\n<link name=\"a\">\n</robot>\n");
  const std::string err = LoadError(path);
  EXPECT_TRUE(std::regex_search(err, std::regex("bad_xml\\.urdf:[0-9]+: XML error"))) << err;
}

TEST(RobotModelLoadErrors, NonPositiveDefiniteInertia) {
  const std::string text =
      Replace(ReadDefault(), "<mass value=\"4\"/>\n      <inertia ixx=\"0.0517333\"",
              "<mass value=\"4\"/>\n      <inertia ixx=\"-0.0517333\"");
  const std::string err = LoadError(WriteTemp("bad_inertia.urdf", text));
  EXPECT_TRUE(std::regex_search(
      err, std::regex("bad_inertia\\.urdf:[0-9]+: link 'l_thigh'.*not positive semi-definite")))
      << err;
}

TEST(RobotModelLoadErrors, TriangleInequality) {
  const std::string text = Replace(ReadDefault(), "izz=\"0.0072\"", "izz=\"0.2\"");
  const std::string err = LoadError(WriteTemp("bad_triangle.urdf", text));
  EXPECT_NE(err.find("link 'l_thigh'"), std::string::npos) << err;
  EXPECT_NE(err.find("triangle inequality"), std::string::npos) << err;
}

TEST(RobotModelLoadErrors, UnexpectedJointType) {
  const std::string text =
      Replace(ReadDefault(), "<joint name=\"neck\" type=\"fixed\">",
              "<joint name=\"neck\" type=\"prismatic\"><axis xyz=\"0 0 1\"/>"
              "<limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"5\"/>");
  const std::string err = LoadError(WriteTemp("bad_type.urdf", text));
  EXPECT_TRUE(std::regex_search(
      err, std::regex("bad_type\\.urdf:[0-9]+: joint 'neck': type 'prismatic' is not supported")))
      << err;
}

// A leg joint of the robot file that the URDF makes prismatic: the robot
// file's line is named.
TEST(RobotModelLoadErrors, LegJointNotRevolute) {
  const std::string text = Replace(ReadDefault(), "<joint name=\"l_knee\" type=\"revolute\">",
                                   "<joint name=\"l_knee\" type=\"prismatic\">");
  const std::string err = LoadError(WriteTemp("bad_leg_type.urdf", text));
  EXPECT_TRUE(std::regex_search(
      err, std::regex("biped\\.yaml:[0-9]+: legs\\.left\\.joints\\[3\\]: l_knee: a leg joint "
                      "must be revolute \\(it is prismatic\\)")))
      << err;
}

TEST(RobotModelLoadErrors, MissingLimit) {
  std::string text = ReadDefault();
  const std::regex limit("(<joint name=\"r_knee\"[^]*?)<limit [^>]*/>");
  text = std::regex_replace(text, limit, "$1", std::regex_constants::format_first_only);
  const std::string err = LoadError(WriteTemp("bad_limit.urdf", text));
  EXPECT_NE(err.find("bad_limit.urdf: urdfdom rejected the model"), std::string::npos) << err;
  EXPECT_NE(err.find("r_knee"), std::string::npos) << err;
}

TEST(RobotModelLoadErrors, ZeroEffortLimit) {
  const std::string text = Replace(ReadDefault(), "effort=\"200\"", "effort=\"0\"");
  const std::string err = LoadError(WriteTemp("bad_effort.urdf", text));
  EXPECT_TRUE(std::regex_search(
      err, std::regex("bad_effort\\.urdf:[0-9]+: joint 'l_knee': <limit> effort=0")))
      << err;
}

TEST(RobotModelLoadErrors, MissingSoleLink) {
  const std::string text =
      std::regex_replace(ReadDefault(), std::regex("\"r_foot\""), "\"r_foot_plate\"");
  const std::string err = LoadError(WriteTemp("bad_sole.urdf", text));
  EXPECT_TRUE(std::regex_search(
      err, std::regex("biped\\.yaml:[0-9]+: legs\\.right\\.sole\\.link: r_foot: not a link of "
                      ".*bad_sole\\.urdf")))
      << err;
}

TEST(RobotModelLoadErrors, MassMissingOnMovingBody) {
  std::string text = ReadDefault();
  const std::regex inertial("(<link name=\"r_shank\">\\s*)<inertial>[^]*?</inertial>");
  text = std::regex_replace(text, inertial, "$1", std::regex_constants::format_first_only);
  const std::string err = LoadError(WriteTemp("bad_mass.urdf", text));
  EXPECT_TRUE(std::regex_search(
      err, std::regex("bad_mass\\.urdf:[0-9]+: link 'r_shank': a moving body needs")))
      << err;
}

// A link with two parents, or a loop of joints: urdfdom links such a graph
// into a cycle of shared pointers and leaks it when it rejects the model
// (found by fuzz_urdf; tests/fuzz/corpus/urdf/two_parents). The loader
// refuses both first, naming the joint.
TEST(RobotModelLoadErrors, ALinkWithTwoParents) {
  const std::string text =
      Replace(ReadDefault(), "<parent link=\"r_shank\"/><child link=\"r_ankle_link\"/>",
              "<parent link=\"r_shank\"/><child link=\"r_hip_roll_link\"/>");
  const std::string err = LoadError(WriteTemp("two_parents.urdf", text));
  EXPECT_TRUE(std::regex_search(
      err, std::regex("two_parents\\.urdf:[0-9]+: joint 'r_ankle_pitch': link 'r_hip_roll_link' is "
                      "already the child of joint 'r_hip_roll' \\(line [0-9]+\\): a kinematic tree "
                      "has one parent per link")))
      << err;
}

TEST(RobotModelLoadErrors, ALoopOfJoints) {
  const std::string text = Replace(ReadDefault(), "<parent link=\"torso\"/><child link=\"head\"/>",
                                   "<parent link=\"l_sole\"/><child link=\"torso\"/>");
  const std::string err = LoadError(WriteTemp("loop.urdf", text));
  EXPECT_TRUE(std::regex_search(
      err, std::regex("loop\\.urdf:[0-9]+: joint '[a-z_]+': link '[a-z_]+' is its own ancestor "
                      "\\(the joints form a loop\\)")))
      << err;
}

}  // namespace
}  // namespace mbc
