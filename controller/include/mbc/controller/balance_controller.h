#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/QR>

#include "mbc/controller/balance_params.h"
#include "mbc/controller/constrained_lsq.h"
#include "mbc/controller/cop_fit.h"
#include "mbc/controller/dynamics.h"
#include "mbc/controller/nnls.h"
#include "mbc/controller/priority_nnls.h"
#include "mbc/controller/robot_model.h"

namespace mbc {

/// Outcome of one tick (same values as lcmt_controller_status.STATUS_*).
enum class TickStatus : std::uint8_t {
  kOk = 0,              ///< every stage solved
  kSolverFallback = 1,  ///< a stage failed; the last good torques were used
  kInvalidInput = 2,    ///< the state was rejected; torques are zero
};

/// Feet in contact (same values as lcmt_controller_status.SUPPORT_*).
enum class Support : std::uint8_t { kDouble = 0, kLeft = 1, kRight = 2, kNone = 3 };

/// Fault bits of BalanceWorkspace::fault_flags (same values as
/// lcmt_controller_status.FAULT_*; controller/service static_asserts it).
/// Bits 1, 2 and 32 are the service's (stale state, rejected state, deadline miss).
enum FaultFlag : std::int32_t {
  kFaultNnlsIterations = 4,       ///< the force NNLS hit its iteration cap
  kFaultCopSolver = 8,            ///< the CoP fit failed its KKT check
  kFaultTorqueClamped = 16,       ///< a torque was clamped to its URDF limit
  kFaultJointAccelerations = 64,  ///< Eq. (14)'s constrained least squares failed
};
/// Every bit the tick can set in BalanceWorkspace::fault_flags.
inline constexpr std::array<FaultFlag, 4> kFaultFlags = {
    kFaultNnlsIterations, kFaultCopSolver, kFaultTorqueClamped, kFaultJointAccelerations};

/// What the robot measures, and what perception gives (friction).
struct BalanceInput {
  ConfigVector q = ConfigVector::Zero();            ///< DESIGN.md layout
  VelocityVector v = VelocityVector::Zero();        ///< DESIGN.md layout
  std::array<bool, kNumFeet> contact{true, true};   ///< per-foot contact flags
  std::array<double, kNumFeet> friction{0.8, 0.8};  ///< per-foot friction coefficient
};

/// The realised ground reaction of one foot.
struct FootOutput {
  bool loaded = false;
  Eigen::Vector3d force_W = Eigen::Vector3d::Zero();         ///< f_i, world [N]
  Eigen::Vector3d cop_W = Eigen::Vector3d::Zero();           ///< CoP, world [m]
  Eigen::Vector2d cop_S = Eigen::Vector2d::Zero();           ///< d_i, sole frame [m]
  double normal_moment = 0;                                  ///< tau_n,i [N m]
  Eigen::Vector3d ankle_torque_W = Eigen::Vector3d::Zero();  ///< tau_i about the ankle, world [N m]
};

/// Desired posture and CoM placement, taken from one state (the first the
/// controller sees, which the simulator solves to stand at rest).
struct BalanceReference {
  bool valid = false;
  JointVector theta_desired = JointVector::Zero();  ///< desired joint angles [rad]
  double com_height = 0.8;  ///< desired CoM height above the mid-point of the loaded soles [m]
  std::array<Eigen::Matrix3d, kNumFeet> R_WA_desired{Eigen::Matrix3d::Identity(),
                                                     Eigen::Matrix3d::Identity()};
};

/// Problem sizes of Eq. (11): 3 linear + 3 angular rows, one regularisation row
/// per column; 4 pyramid edges per loaded foot.
constexpr int kForceRows = 6 + 4 * kNumFeet;
constexpr int kForceCols = 4 * kNumFeet;
using ForceMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kForceRows, kForceCols>;
using ForceVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kForceRows, 1>;

/// Everything one tick computes, sized once from the model (STYLE.md §2):
/// the per-tick function writes these fields and allocates nothing.
struct BalanceWorkspace {
  BalanceWorkspace(const RobotModel& model, const BalanceParams& params);

  DynamicsWorkspace dynamics;
  Nnls nnls;
  PriorityNnls priority_nnls;  ///< Eq. (11) with strict linear priority
  CopFit cop_fit;
  ConstrainedLeastSquares<kNv, 6 + kNumJoints, 12> accel_double;
  ConstrainedLeastSquares<kNv, 6 + kNumJoints, 6> accel_single;

  BalanceReference reference;

  // --- written by each tick ---
  TickStatus status = TickStatus::kInvalidInput;
  std::int32_t fault_flags = 0;
  Support support = Support::kDouble;
  std::array<bool, kNumFeet> contact{true, true};  ///< the contact flags after the debounce
  Eigen::Vector3d p_WCom_desired = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_WCom_desired = Eigen::Vector3d::Zero();
  Eigen::Vector3d support_acceleration =
      Eigen::Vector3d::Zero();  ///< filtered mean acceleration of the loaded feet's contact points
  Eigen::Vector3d com_lean = Eigen::Vector3d::Zero();  ///< r_lean: desired CoM offset [m]
  Eigen::Vector3d com_acceleration_feedforward = Eigen::Vector3d::Zero();  ///< in Eq. (3) [m/s^2]
  Eigen::Vector3d ldot_desired = Eigen::Vector3d::Zero();                  ///< Eq. (3) [N]
  Eigen::Vector3d kdot_desired = Eigen::Vector3d::Zero();                  ///< Eq. (4) [N m]
  ForceMatrix Phi;                                                         ///< Eq. (11)
  ForceVector xi;                                                          ///< Eq. (11)
  Nnls::Vector rho;                    ///< Eq. (10)-(11), loaded feet in order
  NnlsResult nnls_result;              ///< the (first-level) NNLS
  PriorityNnlsResult priority_result;  ///< strict priority only
  CopFitInput cop_input;
  CopFitResult cop_result;
  std::array<FootOutput, kNumFeet> feet;
  Eigen::Vector3d ldot_admissible = Eigen::Vector3d::Zero();  ///< Eq. (5) [N]
  Eigen::Vector3d kdot_admissible = Eigen::Vector3d::Zero();  ///< Eq. (6) [N m]
  std::array<Vector6d, kNumFeet> foot_accel_desired;          ///< a_d,i, Eq. (15)
  JointVector theta_ddot_desired = JointVector::Zero();       ///< posture objective of Eq. (14)
  VelocityVector qdd = VelocityVector::Zero();                ///< Eq. (14) solution
  Vector6d base_qdd_hybrid = Vector6d::Zero();  ///< base acceleration of the hybrid ID
  JointVector tau_ff = JointVector::Zero();     ///< Eq. (16) feed-forward [N m]
  JointVector tau_fb = JointVector::Zero();     ///< Eq. (17) [N m]
  JointVector tau = JointVector::Zero();        ///< clamped output [N m]

  // --- state carried across ticks ---
  std::array<Eigen::Vector3d, kNumFeet> contact_point_W{Eigen::Vector3d::Zero(),
                                                        Eigen::Vector3d::Zero()};
  bool support_velocity_valid = false;
  Eigen::Vector3d support_velocity = Eigen::Vector3d::Zero();  ///< filtered mean sole velocity
  std::array<int, kNumFeet> contact_disagreeing_ticks{0, 0};   ///< the debounce's count
  bool contact_valid = false;
  /// Each foot's measured motion, low-passed (kinematic velocities carry the
  /// joints' vibration): the contact point's velocity and acceleration, the
  /// ankle frame's twist and its derivative (angular, ankle-origin classical).
  bool foot_motion_valid = false;
  std::array<Eigen::Vector3d, kNumFeet> contact_velocity{Eigen::Vector3d::Zero(),
                                                         Eigen::Vector3d::Zero()};
  std::array<Eigen::Vector3d, kNumFeet> contact_acceleration{Eigen::Vector3d::Zero(),
                                                             Eigen::Vector3d::Zero()};
  std::array<Eigen::Vector3d, kNumFeet> contact_acceleration_raw{Eigen::Vector3d::Zero(),
                                                                 Eigen::Vector3d::Zero()};
  std::array<Vector6d, kNumFeet> ankle_twist{Vector6d::Zero(), Vector6d::Zero()};
  std::array<Vector6d, kNumFeet> ankle_acceleration{Vector6d::Zero(), Vector6d::Zero()};
  bool com_lean_valid = false;
  Eigen::Vector3d com_lean_previous = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_lean_rate = Eigen::Vector3d::Zero();  ///< filtered d/dt r_lean [m/s]
  /// A loaded foot's desired orientation when it follows its support.
  std::array<Eigen::Matrix3d, kNumFeet> R_WA_follow{Eigen::Matrix3d::Identity(),
                                                    Eigen::Matrix3d::Identity()};
  bool integrator_valid = false;
  JointVector theta_a = JointVector::Zero();  ///< integrated theta_dd_a, Eq. (17)
  JointVector theta_dot_a = JointVector::Zero();
  bool last_good_valid = false;
  JointVector last_good_tau = JointVector::Zero();
  std::int64_t ticks = 0;
  std::int64_t solver_fallbacks = 0;
  std::int64_t cop_ceres_failures =
      0;  ///< CoP fits in which Ceres gave up (CopFitResult::ceres_failed)

  // --- scratch ---
  MassMatrix mass_matrix = MassMatrix::Zero();
  Eigen::Matrix<double, 6 + kNumJoints, kNv> accel_C;
  Eigen::Matrix<double, 6 + kNumJoints, 1> accel_d;
  Eigen::Matrix<double, 12, kNv> accel_E;
  Eigen::Matrix<double, 12, 1> accel_f;
  Eigen::Matrix<double, 6, kNv> accel_E6;
  Eigen::Matrix<double, 6, 1> accel_f6;
};

/// Takes the desired posture, CoM height and foot orientations from a state
/// (the state's support from its contact flags). Writes ws->reference and
/// resets the integrator of Eq. (17). Allocates nothing.
void ResetBalanceReference(const RobotModel& model, const BalanceParams& params,
                           const BalanceInput& input, BalanceWorkspace* ws);

/// One controller tick, Eq. (3)-(17): state in, joint torques (model order,
/// within the URDF limits, always finite) out. Never throws, allocates
/// nothing in our code (Ceres' solve allocates inside), and reports its
/// status in ws->status. Takes the reference from this state when none is set.
void ComputeBalanceTorques(const RobotModel& model, const BalanceParams& params,
                           const BalanceInput& input, BalanceWorkspace* ws, JointVector* tau);

/// True when the input is usable: finite, base quaternion of norm near 1,
/// friction coefficients finite and >= 0.
bool IsValidBalanceInput(const BalanceInput& input);

}  // namespace mbc
