// Robot files (docs/model.md): what the shipped files say, every error a
// file can carry (file:line, key, value), the checks against the URDF, and
// the welding of a locked joint against the same URDF with that joint fixed.
#include "mbc/models/robot_file.h"

#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "mbc/controller/robot_model.h"
#include "mbc/models/robot_description.h"
#include "mbc/yaml/reader.h"

namespace mbc::models {
namespace {

std::string Read(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

std::string BipedText() { return Read(DefaultRobotFilePath()); }
std::string BipedUrdf() { return Read(std::string(MBC_MODELS_DIR) + "/biped.urdf"); }

/// The biped's URDF with its fixed `neck` made revolute about `axis`.
std::string RevoluteNeck(const std::string& axis, double lower, double upper) {
  std::ostringstream limit;
  limit << "<limit lower=\"" << lower << "\" upper=\"" << upper
        << "\" effort=\"10\" velocity=\"5\"/>";
  return Replace(
      BipedUrdf(), "<joint name=\"neck\" type=\"fixed\">",
      "<joint name=\"neck\" type=\"revolute\"><axis xyz=\"" + axis + "\"/>" + limit.str());
}

/// A robot file's text as if it were config/robots/test.yaml (so that the
/// shipped URDF resolves), loaded with its URDF as the controller does.
std::string Error(const std::string& text, const std::string& urdf_xml = "") {
  const std::string label = std::string(MBC_CONFIG_DIR) + "/robots/test.yaml";
  try {
    const RobotFile robot = ParseRobotFile(text, label);
    if (urdf_xml.empty()) {
      RobotModel::Load(robot);
    } else {
      RobotModel::Parse(urdf_xml, "test.urdf", robot);
    }
  } catch (const std::exception& e) {
    std::string what = e.what();
    const std::string dir = std::string(MBC_CONFIG_DIR) + "/robots/";
    if (what.rfind(dir, 0) == 0) what = what.substr(dir.size());
    return what;
  }
  return "(no error)";
}

/// Error(text, urdf) matches `pattern`.
#define EXPECT_ERROR_WITH_URDF(text, urdf, pattern)                                             \
  do {                                                                                          \
    const std::string err_ = Error(text, urdf);                                                 \
    EXPECT_TRUE(std::regex_search(err_, std::regex(pattern))) << err_ << "\n  vs  " << pattern; \
  } while (0)
#define EXPECT_ERROR(text, pattern) EXPECT_ERROR_WITH_URDF(text, "", pattern)

TEST(RobotFile, TheShippedBiped) {
  const RobotFile r = LoadRobotFile(DefaultRobotFilePath());
  EXPECT_EQ(r.name, "biped");
  EXPECT_EQ(r.urdf_path, std::string(MBC_CONFIG_DIR) + "/robots/../../models/biped.urdf");
  EXPECT_EQ(r.legs[0].joints[3], "l_knee");
  EXPECT_EQ(r.legs[1].joints[0], "r_hip_yaw");
  EXPECT_EQ(r.legs[0].sole.link, "l_foot");
  EXPECT_EQ(r.legs[0].sole.X_LS.translation(), Eigen::Vector3d(0.02, 0, -0.08));
  EXPECT_TRUE(r.legs[0].sole.X_LS.linear().isIdentity(0));
  EXPECT_EQ(r.legs[1].sole.length, 0.22);
  EXPECT_EQ(r.legs[1].sole.width, 0.12);
  EXPECT_TRUE(r.locked.empty());
  EXPECT_TRUE(r.driven.empty());
  EXPECT_EQ(r.push_body, "torso");
  ASSERT_TRUE(r.knee_rad.has_value());
  EXPECT_EQ(*r.knee_rad, 0.4);
  EXPECT_EQ(Error(BipedText()), "(no error)");
}

// The soles of the biped's robot file are the URDF's l_sole/r_sole frames
// and collision boxes, which the controller read before robot files.
TEST(RobotFile, BipedSolesAreTheUrdfSoleFrames) {
  const RobotModel model = RobotModel::Default();
  for (Foot f : kFeet) {
    const ModelFoot& foot = model.foot(f);
    EXPECT_EQ(foot.sole_frame, f == Foot::kLeft ? "l_sole" : "r_sole");
    EXPECT_EQ(foot.ankle_frame, f == Foot::kLeft ? "l_foot" : "r_foot");
    const ModelFrame& S = model.frames()[model.FindFrame(foot.sole_frame)];
    EXPECT_EQ(S.body, foot.body);
    EXPECT_TRUE(S.X_BF.isApprox(foot.X_BS, 0));
  }
}

TEST(RobotFileErrors, UnknownKey) {
  EXPECT_ERROR(Replace(BipedText(), "push_body: torso", "push_body: torso\npush_bdy: torso"),
               "^test\\.yaml:[0-9]+: push_bdy: torso: unknown key");
}

TEST(RobotFileErrors, ALegOfFiveJoints) {
  EXPECT_ERROR(Replace(BipedText(), "l_ankle_pitch, l_ankle_roll]", "l_ankle_pitch]"),
               "^test\\.yaml:7: legs\\.left\\.joints: .*must be a list of six joint names, hip to "
               "ankle \\(has 5\\)");
}

TEST(RobotFileErrors, AJointTwiceInALeg) {
  EXPECT_ERROR(Replace(BipedText(), "l_ankle_pitch, l_ankle_roll]", "l_ankle_pitch, l_knee]"),
               "^test\\.yaml:7: legs\\.left\\.joints\\[5\\]: l_knee: is already joint 3");
}

TEST(RobotFileErrors, AJointInBothLegs) {
  EXPECT_ERROR(
      Replace(BipedText(), "r_ankle_pitch, r_ankle_roll]", "r_ankle_pitch, l_ankle_roll]"),
      "^test\\.yaml:12: legs\\.right\\.joints\\[5\\]: l_ankle_roll: is also joint 5 of the "
      "left leg");
}

TEST(RobotFileErrors, ASoleOfZeroSize) {
  EXPECT_ERROR(Replace(BipedText(), "size_m: [0.22, 0.12]", "size_m: [0.22, 0]"),
               "^test\\.yaml:10: legs\\.left\\.sole\\.size_m\\[1\\]: 0: must be in \\(0, 1\\]");
}

TEST(RobotFileErrors, ALockedLegJoint) {
  EXPECT_ERROR(Replace(BipedText(), "locked: {}", "locked: {r_knee: 0.3}"),
               "^test\\.yaml:14: locked\\.r_knee: r_knee: a leg joint cannot be locked");
}

TEST(RobotFileErrors, AJointLockedAndDriven) {
  EXPECT_ERROR(Replace(BipedText(), "locked: {}", "locked: {neck: 0.1}\ndriven: [neck]"),
               "^test\\.yaml:15: driven\\[0\\]: neck: is also locked: a joint is either locked or "
               "driven");
}

TEST(RobotFileErrors, AMissingUrdf) {
  EXPECT_ERROR(Replace(BipedText(), "../../models/biped.urdf", "../../models/nobody.urdf"),
               "^test\\.yaml:4: urdf: \\.\\./\\.\\./models/nobody\\.urdf: no such file");
}

TEST(RobotFileErrors, AnUnsetVariable) {
  ::unsetenv("MBC_TEST_UNSET_VARIABLE");
  EXPECT_ERROR(Replace(BipedText(), "../../models/biped.urdf", "${MBC_TEST_UNSET_VARIABLE}/b.urdf"),
               "^test\\.yaml:4: urdf: .*: \\$\\{MBC_TEST_UNSET_VARIABLE\\} is not set");
}

TEST(RobotFile, VariablesExpand) {
  ::setenv("MBC_TEST_MODELS", MBC_MODELS_DIR, 1);
  const RobotFile r = ParseRobotFile(
      Replace(BipedText(), "../../models/biped.urdf", "${MBC_TEST_MODELS}/biped.urdf"),
      std::string(MBC_CONFIG_DIR) + "/robots/test.yaml");
  EXPECT_EQ(r.urdf_path, std::string(MBC_MODELS_DIR) + "/biped.urdf");
  EXPECT_THROW(ExpandVariables("$HOME"), std::invalid_argument);
  EXPECT_THROW(ExpandVariables("${HOME"), std::invalid_argument);
  EXPECT_THROW(ExpandVariables("${A-B}"), std::invalid_argument);
}

// ---- names the URDF must have, and the shape of the legs.

TEST(RobotFileErrors, AJointTheUrdfLacks) {
  EXPECT_ERROR(Replace(BipedText(), "r_hip_roll, r_hip_pitch", "r_hip_roll, r_hip_pich"),
               "^test\\.yaml:12: legs\\.right\\.joints\\[2\\]: r_hip_pich: not a joint of "
               ".*biped\\.urdf");
}

TEST(RobotFileErrors, ALegThatIsNotAChain) {
  EXPECT_ERROR(
      Replace(BipedText(), "[r_hip_yaw, r_hip_roll, r_hip_pitch,",
              "[r_hip_yaw, r_hip_pitch, r_hip_roll,"),
      "^test\\.yaml:12: legs\\.right\\.joints\\[1\\]: r_hip_pitch: not a chain: its parent "
      "link 'r_hip_roll_link' is not carried by joint 'r_hip_yaw'");
}

TEST(RobotFileErrors, ALegThatDoesNotStartAtTheTrunk) {
  EXPECT_ERROR(Replace(BipedText(),
                       "[l_hip_yaw, l_hip_roll, l_hip_pitch, l_knee, l_ankle_pitch, l_ankle_roll]",
                       "[l_hip_roll, l_hip_pitch, l_knee, l_ankle_pitch, l_ankle_roll, l_hip_yaw]"),
               "^test\\.yaml:7: legs\\.left\\.joints\\[0\\]: l_hip_roll: the leg does not start at "
               "the trunk");
}

TEST(RobotFileErrors, ASoleOffTheFoot) {
  EXPECT_ERROR(Replace(BipedText(), "link: r_foot", "link: r_shank"),
               "^test\\.yaml:13: legs\\.right\\.sole\\.link: r_shank: the sole's link must be "
               "welded to the foot \\(the child of 'r_ankle_roll'\\)");
}

TEST(RobotFileErrors, ATiltedSole) {
  EXPECT_ERROR(
      Replace(BipedText(), "rpy: [0, 0, 0], size_m: [0.22, 0.12]}\n  right",
              "rpy: [0, 0.1, 0], size_m: [0.22, 0.12]}\n  right"),
      "^test\\.yaml:10: legs\\.left\\.sole\\.link: l_foot: the sole's axes must be parallel");
}

TEST(RobotFileErrors, AnUnknownPushBody) {
  EXPECT_ERROR(Replace(BipedText(), "push_body: torso", "push_body: chest"),
               "^test\\.yaml:15: push_body: chest: not a link of");
}

TEST(RobotFileErrors, ADrivenJointIsRefusedForNow) {
  const std::string urdf = RevoluteNeck("0 0 1", -1, 1);
  EXPECT_ERROR_WITH_URDF(Replace(BipedText(), "locked: {}", "driven: [neck]"), urdf,
                         "^test\\.yaml:14: driven\\[0\\]: neck: driven upper-body joints are not "
                         "supported yet");
}

TEST(RobotFileErrors, ALockedAngleOutsideTheLimits) {
  const std::string urdf = RevoluteNeck("0 0 1", -1, 1);
  EXPECT_ERROR_WITH_URDF(
      Replace(BipedText(), "locked: {}", "locked: {neck: 1.5}"), urdf,
      "^test\\.yaml:14: locked\\.neck: neck: 1\\.5 rad is outside the joint's URDF "
      "limits \\[-1, 1\\]");
}

// A movable joint the file does not name is locked at 0; when 0 is outside
// its limits the URDF line is named, with what to do.
TEST(RobotFileErrors, AnUnnamedJointWhoseZeroIsOutsideItsLimits) {
  const std::string urdf = RevoluteNeck("0 0 1", 0.1, 1);
  EXPECT_ERROR_WITH_URDF(
      BipedText(), urdf,
      "^test\\.urdf:[0-9]+: joint 'neck': not in the robot file's legs, driven or "
      "locked, so locked at 0 rad, outside its limits \\[0\\.1, 1\\]");
}

// ---- welding: a joint locked at an angle is the URDF with that joint fixed
// and the rotation written into its origin.

TEST(RobotFile, ALockedJointIsTheJointFixedAtItsAngle) {
  const std::string label = std::string(MBC_CONFIG_DIR) + "/robots/test.yaml";
  const std::string revolute = RevoluteNeck("0 1 0", -1, 1);
  const std::string fixed = Replace(
      BipedUrdf(),
      "<joint name=\"neck\" type=\"fixed\"><parent link=\"torso\"/><child link=\"head\"/><origin "
      "xyz=\"0 0 0.46\" rpy=\"0 0 0\"/>",
      "<joint name=\"neck\" type=\"fixed\"><parent link=\"torso\"/><child link=\"head\"/><origin "
      "xyz=\"0 0 0.46\" rpy=\"0 0.7 0\"/>");
  const RobotFile locked =
      ParseRobotFile(Replace(BipedText(), "locked: {}", "locked: {neck: 0.7}"), label);
  const RobotFile plain = ParseRobotFile(BipedText(), label);
  const RobotModel a = RobotModel::Parse(revolute, "revolute.urdf", locked);
  const RobotModel b = RobotModel::Parse(fixed, "fixed.urdf", plain);
  const RobotModel upright = RobotModel::Default();
  ASSERT_EQ(a.locked().size(), 1u);
  EXPECT_EQ(a.locked()[0].first, "neck");
  EXPECT_EQ(a.locked()[0].second, 0.7);
  EXPECT_NEAR(a.mass(), b.mass(), 1e-12);
  EXPECT_TRUE(a.body(0).p_BBcm.isApprox(b.body(0).p_BBcm, 1e-12));
  EXPECT_TRUE(a.body(0).I_BBcm.isApprox(b.body(0).I_BBcm, 1e-12));
  // The head's CoM, 0.11 m above the neck, swings forward by 0.11 sin 0.7 (4 of 34 kg).
  EXPECT_NEAR(a.body(0).p_BBcm.x() - upright.body(0).p_BBcm.x(), 4.0 * 0.11 * std::sin(0.7) / 34.0,
              1e-12);
  const ModelFrame& head = a.frames()[a.FindFrame("head")];
  EXPECT_TRUE(head.X_BF.isApprox(b.frames()[b.FindFrame("head")].X_BF, 1e-12));
}

// ---- the public models of example-robot-data (scripts/install-deps.sh).

TEST(RobotFile, TalosFromItsUrdf) {
  const RobotModel m = RobotModel::LoadFile(std::string(MBC_CONFIG_DIR) + "/robots/talos.yaml");
  EXPECT_EQ(m.name(), "talos");
  EXPECT_EQ(m.robot_name(), "talos");
  EXPECT_EQ(m.joint(0).name, "leg_left_1_joint");
  EXPECT_EQ(m.joint(11).name, "leg_right_6_joint");
  EXPECT_EQ(m.num_bodies(), 13);
  EXPECT_EQ(m.body(0).name, "base_link");
  // talos_reduced.urdf has 32 revolute joints: 12 legs, 20 locked.
  EXPECT_EQ(m.locked().size(), 20u);
  EXPECT_EQ(m.foot(Foot::kLeft).ankle_frame, "leg_left_6_link");
  EXPECT_EQ(m.foot(Foot::kLeft).sole_frame, "left_sole_link");
  EXPECT_EQ(m.foot(Foot::kRight).sole_frame, "right_sole_link");
  EXPECT_EQ(m.foot(Foot::kRight).sole_length, 0.20);
  EXPECT_EQ(m.push_body(), "torso_2_link");
}

TEST(RobotFile, G1FromItsUrdf) {
  const RobotModel m = RobotModel::LoadFile(std::string(MBC_CONFIG_DIR) + "/robots/g1.yaml");
  EXPECT_EQ(m.name(), "g1");
  EXPECT_EQ(m.joint(3).name, "left_knee_joint");
  EXPECT_EQ(m.body(0).name, "pelvis");
  // g1_29dof_rev_1_0.urdf has 29 revolute joints: 12 legs, 17 locked.
  EXPECT_EQ(m.locked().size(), 17u);
  EXPECT_EQ(m.foot(Foot::kLeft).sole_frame, "left_ankle_roll_link+sole");
  EXPECT_EQ(m.foot(Foot::kLeft).sole_width, 0.06);
}

}  // namespace
}  // namespace mbc::models
