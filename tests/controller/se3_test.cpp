#include "mbc/controller/se3.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "alloc_counter.h"

namespace mbc {
namespace {

struct Case {
  double angle;
  Eigen::Vector3d axis;
};

/// Angles from 1e-10 to pi: log-spaced small ones, uniform ones, and ones
/// 1e-3 ... 1e-10 short of pi, about random axes.
std::vector<Case> Cases() {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Case> cases;
  auto axis = [&] { return Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized(); };
  for (int i = 0; i < 200; ++i)
    cases.push_back({std::pow(10.0, -10 + 7 * (0.5 + 0.5 * u(rng))), axis()});
  for (int i = 0; i < 500; ++i) cases.push_back({M_PI * (0.5 + 0.5 * u(rng)), axis()});
  for (int k = 3; k <= 10; ++k) {
    for (int i = 0; i < 20; ++i)
      cases.push_back({M_PI - std::pow(10.0, -k) * (1 + u(rng) * 0.5), axis()});
  }
  return cases;
}

TEST(Se3Test, LogOfAKnownRotationIsItsRotationVector) {
  for (const Case& c : Cases()) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(c.angle, c.axis).toRotationMatrix();
    const Eigen::Vector3d w = LogSO3(R);
    EXPECT_LT((w - c.angle * c.axis).norm(), 1e-12) << c.angle;
  }
  EXPECT_EQ(LogSO3(Eigen::Matrix3d::Identity()), Eigen::Vector3d::Zero());
  // At pi either sign of the axis is the log.
  const Eigen::Vector3d a = Eigen::Vector3d(1, -2, 2) / 3;
  const Eigen::Vector3d w = LogSO3(Eigen::AngleAxisd(M_PI, a).toRotationMatrix());
  EXPECT_LT(std::min((w - M_PI * a).norm(), (w + M_PI * a).norm()), 1e-12);
}

TEST(Se3Test, ExpOfLogIsTheRotation) {
  // Independent of how the log is computed: the matrix exponential of [w]x.
  for (const Case& c : Cases()) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(c.angle, c.axis).toRotationMatrix();
    const Eigen::Matrix3d W = Skew(LogSO3(R));
    EXPECT_LT((W.exp() - R).norm(), 1e-12) << c.angle;
  }
}

TEST(Se3Test, AgreesWithTheClosedFormAwayFromPi) {
  // Rodrigues read backwards: sin = |vee(R - R^T)| / 2, cos = (tr R - 1) / 2,
  // accurate where the antisymmetric part still carries the axis.
  for (const Case& c : Cases()) {
    if (c.angle > 3.0) continue;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(c.angle, c.axis).toRotationMatrix();
    const Eigen::Vector3d v(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
    const double angle = std::atan2(0.5 * v.norm(), 0.5 * (R.trace() - 1));
    EXPECT_LT((LogSO3(R) - angle * v.normalized()).norm(), 1e-12) << c.angle;
  }
}

TEST(Se3Test, AllocatesNothing) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Vector3d w;
  testing::AllocationCounter counter;
  w = LogSO3(R);
  EXPECT_EQ(counter.count(), 0);
  EXPECT_NEAR(w.z(), 0.3, 1e-15);
}

}  // namespace
}  // namespace mbc
