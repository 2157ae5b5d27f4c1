#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mbc {

/// Skew-symmetric matrix [a]x with [a]x b = a x b.
inline Eigen::Matrix3d Skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d S;
  S << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return S;
}

/// Logarithm of a rotation: the rotation vector (axis times angle, 0 <= angle <= pi),
/// by Eigen::AngleAxisd. Allocates nothing. At angle pi the sign of the axis is either.
Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R);

}  // namespace mbc
