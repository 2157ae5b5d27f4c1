#include "mbc/controller/momentum.h"

namespace mbc {

void DesiredMomentumRates(const BalanceParams& params, double mass, const Eigen::Vector3d& p_WCom,
                          const Eigen::Vector3d& v_WCom, const Eigen::Vector3d& k_W,
                          const Eigen::Vector3d& p_WCom_desired,
                          const Eigen::Vector3d& v_WCom_desired, Eigen::Vector3d* ldot_desired,
                          Eigen::Vector3d* kdot_desired) {
  // Eq. (3)
  *ldot_desired = mass * (params.gamma11.cwiseProduct(v_WCom_desired - v_WCom) +
                          params.gamma12.cwiseProduct(p_WCom_desired - p_WCom));
  // Eq. (4) with k_d = 0
  *kdot_desired = params.gamma21.cwiseProduct(-k_W);
}

Eigen::Matrix<double, 3, 4> FrictionPyramid(const Eigen::Matrix3d& R_WS, double mu) {
  const Eigen::Vector3d tx = R_WS.col(0), ty = R_WS.col(1), n = R_WS.col(2);
  Eigen::Matrix<double, 3, 4> beta;
  beta.col(0) = (n + mu * tx).normalized();
  beta.col(1) = (n - mu * tx).normalized();
  beta.col(2) = (n + mu * ty).normalized();
  beta.col(3) = (n - mu * ty).normalized();
  return beta;
}

void AdmissibleMomentumRates(double mass, const Eigen::Vector3d& gravity,
                             const Eigen::Vector3d& p_WCom,
                             const std::array<FootContact, kNumFeet>& feet,
                             Eigen::Vector3d* ldot_admissible, Eigen::Vector3d* kdot_admissible) {
  Eigen::Vector3d l = mass * gravity;  // Eq. (5)
  Eigen::Vector3d kf = Eigen::Vector3d::Zero();
  Eigen::Vector3d km = Eigen::Vector3d::Zero();
  for (const FootContact& c : feet) {
    if (!c.loaded) continue;
    l += c.f_W;
    kf += (c.p_WA - p_WCom).cross(c.f_W);  // Eq. (7)
    km += c.tau_A_W;                       // Eq. (8)
  }
  *ldot_admissible = l;
  *kdot_admissible = kf + km;  // Eq. (6)
}

}  // namespace mbc
