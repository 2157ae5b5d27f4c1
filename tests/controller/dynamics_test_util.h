#pragma once

#include <algorithm>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mbc/controller/dynamics.h"

namespace mbc::testing {

/// A random state: joint angles within their limits, base anywhere in a 2 m
/// cube with a uniformly random orientation, random twist and joint rates.
inline void RandomState(const RobotModel& model, std::mt19937* rng, ConfigVector* q,
                        VelocityVector* v) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  q->head<3>() << u(*rng), u(*rng), u(*rng);
  Eigen::Vector4d quat(n(*rng), n(*rng), n(*rng), n(*rng));
  q->segment<4>(3) = quat.normalized();
  for (int j = 0; j < kNumJoints; ++j) {
    std::uniform_real_distribution<double> lim(model.joint(j).lower, model.joint(j).upper);
    (*q)(7 + j) = lim(*rng);
  }
  for (int i = 0; i < 3; ++i) (*v)(i) = u(*rng);
  for (int i = 3; i < 6; ++i) (*v)(i) = 2.0 * u(*rng);
  for (int j = 0; j < kNumJoints; ++j) (*v)(6 + j) = 3.0 * u(*rng);
}

/// q advanced by v for time dt with v held constant: base position by the
/// base-origin velocity, orientation by the world angular velocity
/// (R(t) = exp([w] t) R0), joints by their rates.
inline ConfigVector Advance(const ConfigVector& q, const VelocityVector& v, double dt) {
  ConfigVector out = q;
  out.head<3>() += dt * v.head<3>();
  const Eigen::Vector3d w = v.segment<3>(3);
  const Eigen::Quaterniond q0(q(3), q(4), q(5), q(6));
  const Eigen::Quaterniond dq(Eigen::AngleAxisd(w.norm() * dt, w.normalized()));
  const Eigen::Quaterniond q1 = dq * q0;
  out.segment<4>(3) << q1.w(), q1.x(), q1.y(), q1.z();
  out.tail<kNumJoints>() += dt * v.tail<kNumJoints>();
  return out;
}

/// Relative error ||actual - expected|| / max(||expected||, 1) (the floor of 1
/// keeps near-zero references from turning round-off into large ratios).
template <typename A, typename B>
double RelativeError(const A& actual, const B& expected) {
  return (actual - expected).norm() / std::max(expected.norm(), 1.0);
}

#define MBC_EXPECT_REL(actual, expected, tol)                           \
  EXPECT_LE(::mbc::testing::RelativeError((actual), (expected)), (tol)) \
      << #actual << " =\n"                                              \
      << (actual) << "\nexpected\n"                                     \
      << (expected)

}  // namespace mbc::testing
