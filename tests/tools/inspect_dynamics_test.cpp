// `mbc inspect dynamics` through the binary: the contract's keys and shapes,
// and numbers checked by hand (statics) and by consistency (h = A v).
#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include "run_command.h"

namespace {

std::string RunCli(const std::string& args, int* status) {
  const mbc::testing::CommandResult r = mbc::testing::RunMbc(args);
  *status = r.status;
  return r.output;
}

std::string WriteState(const std::string& name, const nlohmann::json& j) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << j.dump();
  return path;
}

nlohmann::json Standing() {
  nlohmann::json q = nlohmann::json::array({0.0, 0.0, 0.9, 1.0, 0.0, 0.0, 0.0});
  for (int i = 0; i < 12; ++i) q.push_back(0.0);
  nlohmann::json v = nlohmann::json::array();
  for (int i = 0; i < 18; ++i) v.push_back(0.0);
  return {{"q", q}, {"v", v}};
}

TEST(InspectDynamicsTest, ContractShapes) {
  nlohmann::json s = Standing();
  for (int i = 0; i < 18; ++i) s["v"][i] = 0.01 * (i + 1);
  int status = -1;
  const std::string out =
      RunCli("inspect dynamics --state " + WriteState("shapes.json", s), &status);
  ASSERT_EQ(status, 0) << out;
  const nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_EQ(j.at("com").size(), 3u);
  EXPECT_EQ(j.at("com_velocity").size(), 3u);
  EXPECT_EQ(j.at("h").size(), 6u);
  ASSERT_EQ(j.at("A").size(), 6u);
  EXPECT_EQ(j.at("A")[0].size(), 18u);
  EXPECT_EQ(j.at("Adot_v").size(), 6u);
  for (const char* side : {"left", "right"}) {
    const auto& f = j.at("feet").at(side);
    EXPECT_EQ(f.at("position").size(), 3u);
    EXPECT_EQ(f.at("quaternion").size(), 4u);
    ASSERT_EQ(f.at("J").size(), 6u);
    EXPECT_EQ(f.at("J")[0].size(), 18u);
    EXPECT_EQ(f.at("Jdot_v").size(), 6u);
  }
  EXPECT_FALSE(j.contains("tau")) << "tau only with qdd";
  // h = A v, from the printed numbers.
  for (int r = 0; r < 6; ++r) {
    double hv = 0;
    for (int c = 0; c < 18; ++c) hv += j["A"][r][c].get<double>() * s["v"][c].get<double>();
    EXPECT_NEAR(hv, j["h"][r].get<double>(), 1e-12);
  }
}

TEST(InspectDynamicsTest, StaticsByHand) {
  nlohmann::json s = Standing();
  nlohmann::json qdd = nlohmann::json::array();
  for (int i = 0; i < 18; ++i) qdd.push_back(0.0);
  s["qdd"] = qdd;
  int status = -1;
  const std::string out =
      RunCli("inspect dynamics --state " + WriteState("statics.json", s), &status);
  ASSERT_EQ(status, 0) << out;
  const nlohmann::json j = nlohmann::json::parse(out);
  const double m = j["mass"].get<double>();
  EXPECT_NEAR(m, 52.0, 1e-9);
  // At rest, tau = gravity compensation: the base carries m g upward and the
  // torque of the weight about the base origin.
  const double g = 9.81;
  EXPECT_NEAR(j["tau"][0].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(j["tau"][1].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(j["tau"][2].get<double>(), m * g, 1e-9);
  const double cx = j["com"][0].get<double>(), cy = j["com"][1].get<double>();
  // r x (0, 0, m g) with r = com - base origin = (cx, cy, .)
  EXPECT_NEAR(j["tau"][3].get<double>(), cy * m * g, 1e-9);
  EXPECT_NEAR(j["tau"][4].get<double>(), -cx * m * g, 1e-9);
  EXPECT_NEAR(j["tau"][5].get<double>(), 0.0, 1e-9);
  // Holding the whole weight on the feet: two upward forces under the ankles
  // that add to m g and balance the moment leave the base unloaded.
  const double ly = j["feet"]["left"]["position"][1].get<double>();
  const double ry = j["feet"]["right"]["position"][1].get<double>();
  const double lx = j["feet"]["left"]["position"][0].get<double>();
  // Split m g so that the moment about x vanishes: fl ly + fr ry = m g cy.
  const double fl = m * g * (cy - ry) / (ly - ry), fr = m * g - fl;
  // The sagittal moment is carried by equal ankle torques.
  const double ty = -(cx - lx) * m * g / 2;
  s["wrenches"] = {{"left", {0.0, ty, 0.0, 0.0, 0.0, fl}}, {"right", {0.0, ty, 0.0, 0.0, 0.0, fr}}};
  const std::string out2 =
      RunCli("inspect dynamics --state " + WriteState("statics2.json", s), &status);
  ASSERT_EQ(status, 0) << out2;
  const nlohmann::json j2 = nlohmann::json::parse(out2);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(j2["tau"][i].get<double>(), 0.0, 1e-8) << i;
}

TEST(InspectDynamicsTest, BadStateFilesNameTheKey) {
  int status = -1;
  nlohmann::json s = Standing();
  s["q"].erase(18);
  std::string out = RunCli("inspect dynamics --state " + WriteState("short.json", s), &status);
  EXPECT_EQ(status, 2);
  EXPECT_NE(out.find("short.json: q: expected a list of 19 numbers"), std::string::npos) << out;

  s = Standing();
  s["v"][4] = "fast";
  out = RunCli("inspect dynamics --state " + WriteState("word.json", s), &status);
  EXPECT_EQ(status, 2);
  EXPECT_NE(out.find("word.json: v[4]: not a number"), std::string::npos) << out;

  s = Standing();
  s["stnace"] = "double";
  out = RunCli("inspect dynamics --state " + WriteState("typo.json", s), &status);
  EXPECT_EQ(status, 2);
  EXPECT_NE(out.find("typo.json: stnace: unknown key"), std::string::npos) << out;

  const std::string path = ::testing::TempDir() + "broken.json";
  std::ofstream(path) << "{\"q\": [1, 2,";
  out = RunCli("inspect dynamics --state " + path, &status);
  EXPECT_EQ(status, 2);
  EXPECT_NE(out.find("broken.json: JSON error"), std::string::npos) << out;
}

}  // namespace

namespace {

TEST(InspectTickTest, ContractKeysAndShapes) {
  nlohmann::json s = Standing();
  s["q"][9] = -0.3;
  s["q"][10] = 0.6;
  s["q"][11] = -0.3;
  s["q"][15] = -0.3;
  s["q"][16] = 0.6;
  s["q"][17] = -0.3;
  s["v"][0] = 0.05;
  s["stance"] = "double";
  s["friction"] = {{"left", 0.8}, {"right", 0.6}};
  int status = -1;
  const std::string out = RunCli("inspect tick --state " + WriteState("tick.json", s), &status);
  ASSERT_EQ(status, 0) << out;
  const nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_EQ(j.at("status"), "ok");
  EXPECT_EQ(j.at("ldot_desired").size(), 3u);
  EXPECT_EQ(j.at("kdot_desired").size(), 3u);
  EXPECT_EQ(j.at("rho").size(), 8u);
  EXPECT_EQ(j.at("xi").size(), 14u);
  ASSERT_EQ(j.at("Phi").size(), 14u);
  EXPECT_EQ(j.at("Phi")[0].size(), 8u);
  for (const char* side : {"left", "right"}) {
    const auto& f = j.at("feet").at(side);
    EXPECT_EQ(f.at("force").size(), 3u);
    EXPECT_EQ(f.at("cop").size(), 3u);
    EXPECT_EQ(f.at("cop_sole").size(), 2u);
    EXPECT_TRUE(f.at("normal_moment").is_number());
    EXPECT_EQ(f.at("ankle_torque").size(), 3u);
  }
  EXPECT_EQ(j.at("ldot_admissible").size(), 3u);
  EXPECT_EQ(j.at("kdot_admissible").size(), 3u);
  EXPECT_EQ(j.at("qdd").size(), 18u);
  EXPECT_EQ(j.at("tau_ff").size(), 12u);
  EXPECT_EQ(j.at("tau").size(), 12u);
  // Eq. (11) as printed: rho >= 0 and the realised left force is beta_l rho_l,
  // i.e. its vertical part is the sum of the first four columns' z entries.
  double fz = 0;
  for (int c = 0; c < 4; ++c) {
    EXPECT_GE(j["rho"][c].get<double>(), 0.0);
    fz += j["Phi"][2][c].get<double>() * j["rho"][c].get<double>();
  }
  EXPECT_NEAR(fz, j["feet"]["left"]["force"][2].get<double>(), 1e-9);
  // Eq. (5): ldot_admissible = m g + sum of the forces.
  const double lz = -52.0 * 9.81 + j["feet"]["left"]["force"][2].get<double>() +
                    j["feet"]["right"]["force"][2].get<double>();
  EXPECT_NEAR(lz, j["ldot_admissible"][2].get<double>(), 1e-6);
}

TEST(InspectTickTest, SingleSupportLeavesTheLiftedFootEmpty) {
  nlohmann::json s = Standing();
  s["q"][10] = 0.6;
  s["q"][16] = 0.6;
  s["stance"] = "left";
  int status = -1;
  const std::string out =
      RunCli("inspect tick --state " + WriteState("tick_left.json", s), &status);
  ASSERT_EQ(status, 0) << out;
  const nlohmann::json j = nlohmann::json::parse(out);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(j["feet"]["right"]["force"][i].get<double>(), 0.0);
  EXPECT_GT(j["feet"]["left"]["force"][2].get<double>(), 100.0);
}

}  // namespace
