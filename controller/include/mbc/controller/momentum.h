#pragma once

#include <array>

#include <Eigen/Core>

#include "mbc/controller/balance_params.h"
#include "mbc/controller/robot_model.h"

namespace mbc {

/// Desired momentum rates, Eq. (3)-(4), world axes:
///   ldot_d = m (Gamma11 (v_d - v_G) + Gamma12 (p_d - p_G)),  kdot_d = Gamma21 (k_d - k), k_d = 0.
/// The gains are accelerations per unit error (DESIGN.md).
void DesiredMomentumRates(const BalanceParams& params, double mass, const Eigen::Vector3d& p_WCom,
                          const Eigen::Vector3d& v_WCom, const Eigen::Vector3d& k_W,
                          const Eigen::Vector3d& p_WCom_desired,
                          const Eigen::Vector3d& v_WCom_desired, Eigen::Vector3d* ldot_desired,
                          Eigen::Vector3d* kdot_desired);

/// The four unit edge vectors beta_ij of Eq. (10) spanning the friction
/// pyramid inscribed in the cone of coefficient mu about the sole normal:
/// beta = normalize(n +- mu t_x), normalize(n +- mu t_y), with n, t_x, t_y the
/// sole frame's z, x, y axes (columns of R_WS). World axes.
Eigen::Matrix<double, 3, 4> FrictionPyramid(const Eigen::Matrix3d& R_WS, double mu);

/// The contact of one foot as the momentum equations see it.
struct FootContact {
  bool loaded = false;                                ///< foot carries force
  Eigen::Vector3d p_WA = Eigen::Vector3d::Zero();     ///< ankle position r_i, world [m]
  Eigen::Vector3d f_W = Eigen::Vector3d::Zero();      ///< ground reaction force f_i, world [N]
  Eigen::Vector3d tau_A_W = Eigen::Vector3d::Zero();  ///< ankle torque tau_i about r_i, world [N m]
};

/// Admissible momentum rates of realised foot forces and ankle torques,
/// Eq. (5)-(8): ldot = m g + sum f_i, kdot = sum (r_i - r_G) x f_i + tau_i.
void AdmissibleMomentumRates(double mass, const Eigen::Vector3d& gravity,
                             const Eigen::Vector3d& p_WCom,
                             const std::array<FootContact, kNumFeet>& feet,
                             Eigen::Vector3d* ldot_admissible, Eigen::Vector3d* kdot_admissible);

/// Weights of the linear and angular terms for a strategy s in [0, 1]
/// (Fig. 4): s = 0 gives (1, w) as in Eq. (9) (linear priority), s = 1 gives
/// (w, 1) (angular priority), linear in between.
inline Eigen::Vector2d StrategyWeights(double strategy, double w) {
  return {(1 - strategy) + strategy * w, (1 - strategy) * w + strategy};
}

}  // namespace mbc
