#pragma once

#include <Eigen/Core>

namespace mbc {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Spatial algebra in world (ground) coordinates, after Featherstone (2008),
/// ch. 2: a motion vector is (angular, linear) and its linear part is the
/// velocity of the body point that coincides with the world origin; a force
/// vector is (moment about the world origin, force). Both in world axes.
///
/// Motion cross product  V x M  (Featherstone's crm(V) M).
inline Vector6d CrossMotion(const Vector6d& V, const Vector6d& M) {
  Vector6d out;
  out.head<3>() = V.head<3>().cross(M.head<3>());
  out.tail<3>() = V.head<3>().cross(M.tail<3>()) + V.tail<3>().cross(M.head<3>());
  return out;
}

/// Force cross product  V x* F  (Featherstone's crf(V) F).
inline Vector6d CrossForce(const Vector6d& V, const Vector6d& F) {
  Vector6d out;
  out.head<3>() = V.head<3>().cross(F.head<3>()) + V.tail<3>().cross(F.tail<3>());
  out.tail<3>() = V.head<3>().cross(F.tail<3>());
  return out;
}

/// Spatial inertia about the world origin, world axes, stored as mass m,
/// first moment h = m c (c the CoM in world) and rotational inertia about the
/// world origin I_O = I_c + m [c]x [c]x^T. As a 6x6 matrix it reads
/// [[I_O, [h]x], [[h]x^T, m 1]].
struct SpatialInertia {
  double m = 0;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I_O = Eigen::Matrix3d::Zero();

  /// From mass, CoM position in world and inertia about the CoM in world axes.
  static SpatialInertia FromMassCom(double mass, const Eigen::Vector3d& p_WCm,
                                    const Eigen::Matrix3d& I_Cm_W) {
    SpatialInertia I;
    I.m = mass;
    I.h = mass * p_WCm;
    const double c2 = p_WCm.squaredNorm();
    // I_Cm_W + mass (c2 1 - p p^T) entry by entry; 0.0 - x as in c2 * 0 - x,
    // so that the numbers equal those of the matrix expression.
    for (int c = 0; c < 3; ++c) {
      for (int r = 0; r < 3; ++r) {
        const double d = (r == c ? c2 : 0.0) - p_WCm(r) * p_WCm(c);
        I.I_O(r, c) = I_Cm_W(r, c) + mass * d;
      }
    }
    return I;
  }

  /// Force (momentum) I * V for a motion vector V = (w, v_O).
  Vector6d operator*(const Vector6d& V) const {
    Vector6d out;
    out.head<3>().noalias() = I_O * V.head<3>();
    out.head<3>() += h.cross(V.tail<3>());
    out.tail<3>() = m * V.tail<3>() - h.cross(V.head<3>());
    return out;
  }

  SpatialInertia& operator+=(const SpatialInertia& o) {
    m += o.m;
    h += o.h;
    I_O += o.I_O;
    return *this;
  }

  /// The full 6x6 matrix (for tests and for the base solve).
  Eigen::Matrix<double, 6, 6> Matrix() const {
    Eigen::Matrix<double, 6, 6> M;
    Eigen::Matrix3d hx;
    hx << 0, -h.z(), h.y(), h.z(), 0, -h.x(), -h.y(), h.x(), 0;
    M.topLeftCorner<3, 3>() = I_O;
    M.topRightCorner<3, 3>() = hx;
    M.bottomLeftCorner<3, 3>() = hx.transpose();
    M.bottomRightCorner<3, 3>() = m * Eigen::Matrix3d::Identity();
    return M;
  }
};

}  // namespace mbc
