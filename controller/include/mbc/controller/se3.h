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

/// Logarithm of a rotation: the rotation vector (axis times angle, |angle| <= pi).
Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R);

/// Logarithm of a rigid transform T = (R, p): the twist (omega, v) with
/// exp([omega, v]) = T, omega = LogSO3(R) and v = V(omega)^-1 p (Murray, Li and
/// Sastry 1994, ch. 2), both in the frame T is expressed in.
Eigen::Matrix<double, 6, 1> LogSE3(const Eigen::Isometry3d& T);

}  // namespace mbc
