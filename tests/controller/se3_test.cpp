#include "mbc/controller/se3.h"

#include <random>

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

namespace mbc {
namespace {

// Independent answer: the matrix exponential of the 4x4 twist matrix.
Eigen::Matrix4d ExpTwist(const Eigen::Matrix<double, 6, 1>& xi) {
  Eigen::Matrix4d X = Eigen::Matrix4d::Zero();
  X.topLeftCorner<3, 3>() = Skew(xi.head<3>());
  X.topRightCorner<3, 1>() = xi.tail<3>();
  return X.exp();
}

TEST(Se3Test, ExpOfLogIsIdentityMap) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 500; ++i) {
    // Angles from tiny to near pi.
    const double angle = (i % 5 == 0) ? 1e-7 * (i + 1) : M_PI * std::abs(u(rng)) * 0.999;
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    T.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Eigen::Matrix<double, 6, 1> xi = LogSE3(T);
    EXPECT_LT((ExpTwist(xi) - T.matrix()).norm(), 1e-9) << i;
    EXPECT_NEAR(xi.head<3>().norm(), angle, 1e-9) << i;
  }
}

TEST(Se3Test, PureTranslationAndHalfTurn) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
  EXPECT_LT((LogSE3(T).tail<3>() - T.translation()).norm(), 1e-15);
  EXPECT_LT(LogSE3(T).head<3>().norm(), 1e-15);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_NEAR(std::abs(LogSO3(R).y()), M_PI, 1e-9);
}

}  // namespace
}  // namespace mbc
