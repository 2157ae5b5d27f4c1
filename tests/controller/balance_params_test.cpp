#include "mbc/controller/balance_params.h"

#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace mbc {
namespace {

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

std::string Error(const std::string& path) {
  try {
    LoadBalanceParams(path);
  } catch (const ParamsError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(BalanceParamsTest, PaperFileHasThePaperValues) {
  const BalanceParams p = LoadBalanceParams(std::string(MBC_CONFIG_DIR) + "/controller-paper.yaml");
  // DESIGN.md: the paper's gains in our z-up world.
  EXPECT_EQ(p.gamma11, Eigen::Vector3d(40, 40, 20));
  EXPECT_EQ(p.gamma12, Eigen::Vector3d(8, 8, 3));
  EXPECT_EQ(p.gamma21, Eigen::Vector3d(20, 20, 20));
  EXPECT_EQ(p.force_w, 0.1);
  EXPECT_FALSE(p.force_w_yaw.has_value());
  EXPECT_EQ(p.force_regularization, ForceRegularization::kRho);
  EXPECT_EQ(p.force_epsilon, 0.01);
  EXPECT_EQ(p.cop_epsilon, 0.01);
}

TEST(BalanceParamsTest, ShippedDefaultsDifferFromThePaperInTheCoMGainsAndTheForceStage) {
  const BalanceParams p = LoadBalanceParams(DefaultBalanceParamsPath());
  // docs/controller.md: horizontal CoM gains with a 1 s slow pole instead of 5 s.
  EXPECT_EQ(p.gamma11, Eigen::Vector3d(40, 30, 20));
  EXPECT_EQ(p.gamma12, Eigen::Vector3d(40, 30, 3));
  EXPECT_EQ(p.gamma21, Eigen::Vector3d(20, 20, 20));
  // docs/controller.md: w = 0.5, a yaw row weighted 5 and epsilon on the
  // forces keep the feet on the moving +-10 deg plates.
  EXPECT_EQ(p.force_w, 0.5);
  ASSERT_TRUE(p.force_w_yaw.has_value());
  EXPECT_EQ(*p.force_w_yaw, 5.0);
  EXPECT_EQ(p.force_regularization, ForceRegularization::kForce);
  EXPECT_EQ(p.force_epsilon, 0.01);
  EXPECT_EQ(p.cop_epsilon, 0.01);
  EXPECT_EQ(p.strategy, 0.0);
  EXPECT_EQ(p.cop_solver, CopSolver::kCeres);
  EXPECT_FALSE(p.com_height_m.has_value());
  EXPECT_EQ(p.stale_period_s, 0.02);
}

TEST(BalanceParamsTest, PartialFileKeepsDefaults) {
  const BalanceParams p =
      LoadBalanceParams(Write("partial.yaml", "strategy: 0.5\ncop: {solver: active_set}\n"));
  EXPECT_EQ(p.strategy, 0.5);
  EXPECT_EQ(p.cop_solver, CopSolver::kActiveSet);
  EXPECT_EQ(p.force_w, BalanceParams{}.force_w);
}

TEST(BalanceParamsTest, UnknownKeyNamesFileLineAndKey) {
  const std::string path = Write("unknown.yaml", "strategy: 0\nforces:\n  w: 0.1\n  wieght: 3\n");
  EXPECT_EQ(Error(path), path +
                             ":4: forces.wieght: 3: unknown key (expected one of: w, w_yaw, "
                             "epsilon, nnls_max_iterations, regularize)");
}

TEST(BalanceParamsTest, OutOfRangeValueNamesValue) {
  const std::string path = Write("range.yaml", "strategy: 1.5\n");
  EXPECT_EQ(Error(path), path + ":1: strategy: 1.5: must be in [0, 1]");
}

TEST(BalanceParamsTest, NotANumber) {
  const std::string path = Write("nan.yaml", "momentum:\n  gamma11: [40, .nan, 20]\n");
  EXPECT_EQ(Error(path), path + ":2: momentum.gamma11[1]: .nan: must be finite");
  const std::string path2 = Write("word.yaml", "cop:\n  epsilon: small\n");
  EXPECT_EQ(Error(path2), path2 + ":2: cop.epsilon: small: must be a number");
}

TEST(BalanceParamsTest, WrongShape) {
  const std::string path = Write("shape.yaml", "momentum:\n  gamma21: [1, 2]\n");
  EXPECT_EQ(Error(path), path + ":2: momentum.gamma21: [1, 2]: must be a list of 3 numbers");
}

TEST(BalanceParamsTest, UnknownSolver) {
  const std::string path = Write("solver.yaml", "cop:\n  solver: lbfgs\n");
  EXPECT_EQ(Error(path), path + ":2: cop.solver: lbfgs: must be ceres or active_set");
}

TEST(BalanceParamsTest, ForceStageKeys) {
  const BalanceParams p =
      LoadBalanceParams(Write("forces.yaml", "forces: {w: 0.3, w_yaw: 2, regularize: rho}\n"));
  EXPECT_EQ(p.force_w, 0.3);
  EXPECT_EQ(p.force_w_yaw.value_or(-1), 2.0);
  EXPECT_EQ(p.force_regularization, ForceRegularization::kRho);
  EXPECT_FALSE(LoadBalanceParams(Write("yaw_null.yaml", "forces: {w_yaw: null}\n")).force_w_yaw);
  const std::string path = Write("reg.yaml", "forces:\n  regularize: lasso\n");
  EXPECT_EQ(Error(path), path + ":2: forces.regularize: lasso: must be rho or force");
  const std::string path2 = Write("yaw.yaml", "forces:\n  w_yaw: -1\n");
  EXPECT_EQ(Error(path2), path2 + ":2: forces.w_yaw: -1: must be in [0, 1e+12]");
}

TEST(BalanceParamsTest, MalformedYaml) {
  const std::string path = Write("malformed.yaml", "forces: {w: 0.1\n");
  EXPECT_NE(Error(path).find(path + ":"), std::string::npos);
  EXPECT_NE(Error(path).find(": (document): "), std::string::npos) << Error(path);
  EXPECT_NE(Error(path).find(": invalid YAML: "), std::string::npos) << Error(path);
  EXPECT_EQ(Error("/nonexistent.yaml"), "/nonexistent.yaml: cannot open parameter file");
}

TEST(BalanceParamsTest, ShapesThatAreNotValues) {
  // An iteration count is a whole number.
  const std::string count = Write("count.yaml", "forces:\n  nnls_max_iterations: 1.5\n");
  EXPECT_EQ(Error(count), count + ":2: forces.nnls_max_iterations: 1.5: must be an integer");
  const std::string sub = Write("sub.yaml", "cop: 3\n");
  EXPECT_EQ(Error(sub), sub + ":1: cop: 3: must be a mapping");
  const std::string top = Write("top.yaml", "- 1\n- 2\n");
  EXPECT_EQ(Error(top), top + ":1: (document): [1, 2]: must be a mapping");
  const std::string twice = Write("twice.yaml", "strategy: 0\nstrategy: 1\n");
  EXPECT_EQ(Error(twice), twice + ":2: strategy: 1: repeated key (first on line 1)");
  // A list or a mapping as a key, or as a number, is an error naming the
  // file and line, never yaml-cpp's own exception.
  const std::string key = Write("key.yaml", "forces:\n  ? [w]\n  : 1\n");
  EXPECT_EQ(Error(key), key + ":2: forces.(key): [w]: a key must be a plain name");
  const std::string map = Write("map.yaml", "strategy: {a: 1}\n");
  EXPECT_EQ(Error(map), map + ":1: strategy: {a: 1}: must be a number");
  // An empty file keeps every default.
  EXPECT_EQ(LoadBalanceParams(Write("empty.yaml", "")).force_w, BalanceParams{}.force_w);
}

TEST(BalanceParamsTest, StrategyNamesAndNumbers) {
  EXPECT_EQ(ParseStrategy("linear_priority"), 0.0);
  EXPECT_EQ(ParseStrategy("angular_priority"), 1.0);
  EXPECT_EQ(ParseStrategy("0.25"), 0.25);
  EXPECT_EQ(ParseStrategy("1"), 1.0);
  for (const char* bad : {"", "1.5", "-0.1", "0.5x", "nan", "fast"}) {
    EXPECT_FALSE(ParseStrategy(bad).has_value()) << bad;
  }
}

}  // namespace
TEST(BalanceParamsTest, MovingGroundKeys) {
  const BalanceParams p =
      LoadBalanceParams(Write("moving.yaml",
                              "momentum: {reference: lipm, support_acceleration_cutoff_hz: 0.5}\n"
                              "joint_accelerations: {foot_reference: follow_support}\n"
                              "contact: {debounce_s: 0.004}\n"));
  EXPECT_EQ(p.com_reference, ComReference::kSupportLipm);
  EXPECT_EQ(p.support_acceleration_cutoff_hz, 0.5);
  EXPECT_EQ(p.foot_reference, FootReference::kFollowSupport);
  EXPECT_EQ(p.contact_debounce_s, 0.004);
  // The paper's references are the built-in ones.
  EXPECT_EQ(BalanceParams{}.com_reference, ComReference::kSoleMidpoint);
  EXPECT_EQ(BalanceParams{}.foot_reference, FootReference::kFixed);
  EXPECT_NE(Error(Write("badref.yaml", "momentum: {reference: zmp}\n"))
                .find("badref.yaml:1: momentum.reference: zmp: must be sole_midpoint or lipm"),
            std::string::npos);
  EXPECT_NE(Error(Write("baddebounce.yaml", "contact:\n  debounce_s: 2\n"))
                .find("baddebounce.yaml:2: contact.debounce_s: 2"),
            std::string::npos);
}

TEST(BalanceParamsTest, ExtendsStartsFromTheNamedFileRelativeToThisOne) {
  Write("base.yaml", "strategy: 0.25\nforces: {w: 0.3, epsilon: 0.02}\n");
  const BalanceParams p =
      LoadBalanceParams(Write("variant.yaml", "extends: base.yaml\nforces: {w: 0.7}\n"));
  EXPECT_EQ(p.strategy, 0.25);       // from the base
  EXPECT_EQ(p.force_epsilon, 0.02);  // from the base, its mapping not replaced wholesale
  EXPECT_EQ(p.force_w, 0.7);         // the variant's own
  // The shipped variants: the moving-ground file differs from controller.yaml
  // in its references only.
  const BalanceParams shipped = LoadBalanceParams(DefaultBalanceParamsPath());
  const BalanceParams moving =
      LoadBalanceParams(std::string(MBC_CONFIG_DIR) + "/controller-moving-ground.yaml");
  EXPECT_EQ(moving.com_reference, ComReference::kSupportLipm);
  EXPECT_EQ(moving.foot_reference, FootReference::kFollowSupport);
  EXPECT_EQ(moving.gamma12, shipped.gamma12);
  EXPECT_EQ(moving.force_w, shipped.force_w);
  EXPECT_EQ(moving.force_regularization, shipped.force_regularization);
}

TEST(BalanceParamsTest, ExtendsErrorsNameTheFileTheyAreIn) {
  Write("broken-base.yaml", "forces:\n  w: -1\n");
  EXPECT_NE(Error(Write("uses-broken.yaml", "extends: broken-base.yaml\n"))
                .find("broken-base.yaml:2: forces.w: -1"),
            std::string::npos);
  EXPECT_NE(
      Error(Write("uses-missing.yaml", "extends: no-such-file.yaml\n")).find("no-such-file.yaml"),
      std::string::npos);
  EXPECT_NE(Error(Write("uses-device.yaml", "extends: /dev/zero\n"))
                .find("uses-device.yaml:1: extends: /dev/zero: not a readable regular file"),
            std::string::npos);
  // A file that extends itself stops at the nesting limit, not the stack.
  EXPECT_NE(Error(Write("self.yaml", "extends: self.yaml\n")).find("extends nests more than 4"),
            std::string::npos);
}

}  // namespace mbc
