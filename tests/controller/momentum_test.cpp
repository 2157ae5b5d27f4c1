#include "mbc/controller/momentum.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

namespace mbc {
namespace {

TEST(MomentumTest, DesiredRatesByHand) {
  BalanceParams p;
  Eigen::Vector3d ldot, kdot;
  // CoM 1 cm behind and 2 cm below the target, moving forward at 0.1 m/s.
  DesiredMomentumRates(p, 52.0, Eigen::Vector3d(-0.01, 0, 0.78), Eigen::Vector3d(0.1, 0, 0),
                       Eigen::Vector3d(1, -2, 3), Eigen::Vector3d(0, 0, 0.80),
                       Eigen::Vector3d::Zero(), &ldot, &kdot);
  EXPECT_NEAR(ldot.x(), 52.0 * (40 * -0.1 + 8 * 0.01), 1e-12);
  EXPECT_NEAR(ldot.y(), 0.0, 1e-12);
  EXPECT_NEAR(ldot.z(), 52.0 * (3 * 0.02), 1e-12);
  EXPECT_EQ(kdot, Eigen::Vector3d(-20, 40, -60));
}

TEST(MomentumTest, PyramidEdgesLieOnTheConeAndSpanIt) {
  std::mt19937 rng(1);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Matrix3d R = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    const double mu = 0.1 + 0.01 * i;
    const Eigen::Matrix<double, 3, 4> beta = FrictionPyramid(R, mu);
    const Eigen::Vector3d n = R.col(2);
    for (int j = 0; j < 4; ++j) {
      EXPECT_NEAR(beta.col(j).norm(), 1.0, 1e-12);
      // Each edge makes the friction angle atan(mu) with the normal.
      EXPECT_NEAR(std::acos(beta.col(j).dot(n)), std::atan(mu), 1e-9);
    }
    // The sum of the edges points along the normal.
    EXPECT_LT((beta.rowwise().sum().normalized() - n).norm(), 1e-12);
  }
}

TEST(MomentumTest, AdmissibleRatesByHand) {
  std::array<FootContact, kNumFeet> feet;
  feet[0] = {true, Eigen::Vector3d(0, 0.1, 0.08), Eigen::Vector3d(0, 0, 300),
             Eigen::Vector3d(1, 2, 3)};
  feet[1] = {true, Eigen::Vector3d(0, -0.1, 0.08), Eigen::Vector3d(10, 0, 210),
             Eigen::Vector3d::Zero()};
  const Eigen::Vector3d com(0, 0, 0.8);
  Eigen::Vector3d l, k;
  AdmissibleMomentumRates(51.0, Eigen::Vector3d(0, 0, -10), com, feet, &l, &k);
  EXPECT_EQ(l, Eigen::Vector3d(10, 0, 0));
  // (0, 0.1, -0.72) x (0, 0, 300) = (30, 0, 0); (0, -0.1, -0.72) x (10, 0, 210) = (-21, -7.2, 1).
  EXPECT_LT((k - Eigen::Vector3d(30 - 21 + 1, -7.2 + 2, 1 + 3)).norm(), 1e-12);
  feet[1].loaded = false;
  AdmissibleMomentumRates(51.0, Eigen::Vector3d(0, 0, -10), com, feet, &l, &k);
  EXPECT_EQ(l, Eigen::Vector3d(0, 0, -210));
}

TEST(MomentumTest, StrategyWeightsSwapAtTheEnds) {
  EXPECT_EQ(StrategyWeights(0, 0.1), Eigen::Vector2d(1, 0.1));
  EXPECT_EQ(StrategyWeights(1, 0.1), Eigen::Vector2d(0.1, 1));
  EXPECT_NEAR(StrategyWeights(0.5, 0.1).x(), 0.55, 1e-15);
}

}  // namespace
}  // namespace mbc
