// `mbc inspect model`: the binary's JSON output against the contract and
// against the URDF read independently (line by line, not through urdfdom).
#include <cstdio>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include "run_command.h"

namespace {

using Output = mbc::testing::CommandResult;

Output RunCommand(const std::string& cmd) { return mbc::testing::RunCommand(cmd, false); }

TEST(InspectModelTest, MatchesContractAndUrdf) {
  const Output o = RunCommand(std::string(MBC_CLI) + " inspect model");
  ASSERT_EQ(o.status, 0);
  const nlohmann::json j = nlohmann::json::parse(o.output);
  EXPECT_NEAR(j.at("mass").get<double>(), 52.0, 0.01);
  EXPECT_EQ(j.at("nq").get<int>(), 19);
  EXPECT_EQ(j.at("nv").get<int>(), 18);

  // Revolute joints in file order, and the sum of <mass> values, from the raw text.
  std::ifstream in(std::string(MBC_MODELS_DIR) + "/biped.urdf");
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  std::vector<std::string> revolute;
  const std::regex joint_re("<joint name=\"([^\"]+)\" type=\"revolute\"");
  for (std::sregex_iterator it(text.begin(), text.end(), joint_re), end; it != end; ++it) {
    revolute.push_back((*it)[1]);
  }
  double mass = 0;
  const std::regex mass_re("<mass value=\"([^\"]+)\"");
  for (std::sregex_iterator it(text.begin(), text.end(), mass_re), end; it != end; ++it) {
    mass += std::stod((*it)[1]);
  }
  EXPECT_EQ(j.at("joint_names").get<std::vector<std::string>>(), revolute);
  EXPECT_NEAR(j.at("mass").get<double>(), mass, 1e-9);

  for (const char* side : {"left", "right"}) {
    const auto& f = j.at("feet").at(side);
    EXPECT_TRUE(f.at("ankle_frame").is_string());
    EXPECT_TRUE(f.at("sole_frame").is_string());
    EXPECT_EQ(f.at("sole_size").size(), 2u);
    EXPECT_NEAR(f.at("sole_size")[0].get<double>(), 0.22, 1e-12);
    EXPECT_NEAR(f.at("sole_size")[1].get<double>(), 0.12, 1e-12);
  }
}

TEST(InspectModelTest, BadUrdfIsAUsageErrorWithMessage) {
  const std::string path = ::testing::TempDir() + "broken.urdf";
  std::ofstream(path) << "<robot name=\"x\"><link name=\"a\"></robot>";
  // The biped's robot file with this URDF.
  std::ifstream in(std::string(MBC_CONFIG_DIR) + "/robots/biped.yaml");
  std::string robot((std::istreambuf_iterator<char>(in)), {});
  robot.replace(robot.find("../../models/biped.urdf"), 23, path);
  const std::string robot_path = ::testing::TempDir() + "broken.yaml";
  std::ofstream(robot_path) << robot;
  const Output o = mbc::testing::RunMbc("inspect model --robot " + robot_path);
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.output.find(path + ":1: XML error"), std::string::npos) << o.output;
}

TEST(InspectModelTest, BadRobotFileIsAUsageErrorWithItsLine) {
  const std::string robot_path = ::testing::TempDir() + "bad_robot.yaml";
  std::ofstream(robot_path) << "name: x\nurdf: " << MBC_MODELS_DIR << "/biped.urdf\nlegs: 3\n";
  const Output o = mbc::testing::RunMbc("inspect model --robot " + robot_path);
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.output.find(robot_path + ":3: legs: 3: must be a mapping"), std::string::npos)
      << o.output;
}

// Another robot: TALOS from example-robot-data, its locked joints listed.
TEST(InspectModelTest, TalosListsItsLockedJoints) {
  const Output o = mbc::testing::RunMbc(std::string("inspect model --robot ") + MBC_CONFIG_DIR +
                                        "/robots/talos.yaml");
  ASSERT_EQ(o.status, 0) << o.output;
  const nlohmann::json j = nlohmann::json::parse(o.output);
  EXPECT_EQ(j.at("name"), "talos");
  EXPECT_EQ(j.at("joint_names")[0], "leg_left_1_joint");
  EXPECT_EQ(j.at("locked").size(), 20u);
  EXPECT_EQ(j.at("locked").at("arm_left_4_joint").get<double>(), -0.6);
  EXPECT_EQ(j.at("locked").at("torso_1_joint").get<double>(), 0.0);
  EXPECT_EQ(j.at("feet").at("left").at("ankle_frame"), "leg_left_6_link");
}

TEST(CliTest, HelpEverywhere) {
  for (const char* sub : {"", " inspect", " inspect model"}) {
    const Output o = RunCommand(std::string(MBC_CLI) + sub + " --help");
    EXPECT_EQ(o.status, 0) << sub;
    EXPECT_NE(o.output.find("Usage:"), std::string::npos) << sub;
  }
}

}  // namespace
