// `mbc inspect dynamics` through the binary: the contract's keys and shapes,
// and numbers checked by hand (statics) and by consistency (h = A v).
#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

std::string RunCli(const std::string& args, int* status) {
  std::string out;
  FILE* p = popen((std::string(MBC_CLI) + " " + args + " 2>&1").c_str(), "r");
  if (p == nullptr) return out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
  const int st = pclose(p);
  *status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return out;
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
