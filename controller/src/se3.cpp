#include "mbc/controller/se3.h"

#include <algorithm>
#include <cmath>

namespace mbc {

Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R) {
  const double c = std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0);
  const double theta = std::acos(c);
  const Eigen::Vector3d w(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  if (theta < 1e-6) return 0.5 * (1.0 + theta * theta / 6.0) * w;  // theta / (2 sin theta)
  if (theta > M_PI - 1e-6) {
    // Near pi: axis from the largest diagonal entry of (R + I) / 2 = a a^T.
    const Eigen::Matrix3d B = 0.5 * (R + Eigen::Matrix3d::Identity());
    int k = 0;
    B.diagonal().maxCoeff(&k);
    Eigen::Vector3d a = B.col(k) / std::sqrt(std::max(B(k, k), 1e-300));
    if (a.dot(w) < 0) a = -a;
    return theta * a.normalized();
  }
  return theta / (2.0 * std::sin(theta)) * w;
}

Eigen::Matrix<double, 6, 1> LogSE3(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d w = LogSO3(T.linear());
  const double theta = w.norm();
  const Eigen::Matrix3d W = Skew(w);
  // V^-1 = I - W/2 + (1/theta^2)(1 - theta sin / (2 (1 - cos))) W^2
  double b;
  if (theta < 1e-4) {
    b = 1.0 / 12.0 + theta * theta / 720.0;
  } else {
    b = (1.0 - theta * std::sin(theta) / (2.0 * (1.0 - std::cos(theta)))) / (theta * theta);
  }
  const Eigen::Matrix3d Vinv = Eigen::Matrix3d::Identity() - 0.5 * W + b * W * W;
  Eigen::Matrix<double, 6, 1> xi;
  xi.head<3>() = w;
  xi.tail<3>() = Vinv * T.translation();
  return xi;
}

}  // namespace mbc
