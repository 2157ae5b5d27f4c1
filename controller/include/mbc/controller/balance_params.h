#pragma once

#include <optional>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include "mbc/controller/cop_fit.h"

namespace mbc {

/// A bad parameter file or value; what() reads "FILE:LINE: KEY: VALUE: reason"
/// (mbc/yaml/reader.h).
class ParamsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What the epsilon term of Eq. (9) penalises.
enum class ForceRegularization {
  kRho,    ///< the pyramid magnitudes rho (the paper)
  kForce,  ///< each foot's force f_i = beta_i rho_i
};

/// Where Eq. (3) wants the CoM on moving ground.
enum class ComReference {
  kSoleMidpoint,  ///< over the loaded soles' mid-point, moving with it (the support's acceleration
                  ///< is asked of the CoM through the feedback alone)
  kSupportLipm,   ///< leaning into the measured support acceleration so that the LIPM's ZMP stays
                  ///< at the mid-point, with that acceleration fed forward
};

/// A loaded foot's desired motion in Eq. (15).
enum class FootReference {
  kFixed,          ///< the orientation at the reference, no translational acceleration
  kFollowSupport,  ///< the foot's own measured (filtered) motion: its orientation integrates
                   ///< its angular velocity, its acceleration is fed forward
};

/// How the tick turns desired momentum rates into torques.
enum class BalanceMethod {
  kMomentum,   ///< the paper: per-foot forces (Eq. 9-11) and CoPs (Eq. 12-13)
  kNetWrench,  ///< baseline: one net GRF and net CoP, split between the feet by distance
  kJointPd,    ///< baseline: joint PD towards the reference posture, no momentum
};

/// Controller parameters (config/controller.yaml documents each with its unit).
/// Parsed once at start-up, then constant.
struct BalanceParams {
  double control_period_s = 0.001;
  double default_friction = 0.8;

  // Eq. (3)-(4)
  Eigen::Vector3d gamma11{40, 40, 20};
  Eigen::Vector3d gamma12{8, 8, 3};
  Eigen::Vector3d gamma21{20, 20, 20};
  std::optional<double> com_height_m;
  double support_velocity_cutoff_hz = 5.0;  ///< low-pass on the desired CoM velocity
  ComReference com_reference = ComReference::kSoleMidpoint;
  double support_acceleration_cutoff_hz = 1.0;  ///< low-pass on the differentiated velocities

  // Eq. (9)-(11)
  double force_w = 0.1;
  std::optional<double>
      force_w_yaw;  ///< weight of the vertical (yaw) angular row of Eq. (9); unset = force_w
  double force_epsilon = 0.01;
  int nnls_max_iterations = 60;
  ForceRegularization force_regularization = ForceRegularization::kRho;

  // Eq. (12)-(13)
  double cop_epsilon = 0.01;
  CopSolver cop_solver = CopSolver::kCeres;
  double cop_margin_m = 0.0;
  double torsion_radius_m = 0.05;  ///< |tau_n| <= mu f_z r

  double strategy = 0.0;  ///< Fig. 4: 0 linear priority, 1 angular priority
  BalanceMethod method = BalanceMethod::kMomentum;  ///< set by the service (--mode), not the file

  // Eq. (14)-(15)
  double accel_w = 0.97;
  double foot_kp = 400;
  double foot_kd = 0;
  FootReference foot_reference = FootReference::kFixed;
  double posture_kp = 100;
  double posture_kd = 20;

  // Eq. (16)-(17): Gamma_p = gamma_p diag(M), Gamma_d = gamma_d diag(M)
  double gamma_p = 100;
  double gamma_d = 20;
  double tracking_limit_rad = 0.1;  ///< |theta_a - theta| is kept below this (anti-windup)

  double contact_debounce_s = 0.0;  ///< a contact flag must hold this long to change the support

  double stale_period_s = 0.02;
  double safe_damping = 5.0;
  /// --state estimated, until the estimate starts: joint PD to the first
  /// measured posture, tau = hold_kp (theta_0 - theta) - hold_kd theta_dot.
  double hold_kp = 500.0;  ///< [N m/rad]
  double hold_kd = 10.0;   ///< hips and knees [N m s/rad]
  /// The two ankle joints of each leg: a loaded foot rocks on its compliant
  /// support, and more damping there chatters at half the control rate.
  double hold_ankle_kd = 1.0;  ///< [N m s/rad]
};

/// Reads and checks a parameter file; keys not in the file keep their
/// defaults. Throws ParamsError for unknown keys and bad values.
BalanceParams LoadBalanceParams(const std::string& path);

/// config/controller.yaml of this source tree.
std::string DefaultBalanceParamsPath();

/// A Fig. 4 strategy as the command lines take it: linear_priority (0),
/// angular_priority (1) or a number in [0, 1]. nullopt for anything else.
std::optional<double> ParseStrategy(const std::string& text);

}  // namespace mbc
