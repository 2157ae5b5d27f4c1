#pragma once
// The floating-base state estimator (docs/estimation.md): the contact-aided
// invariant EKF of Hartley, Ghaffari, Eustice and Grizzle, "Contact-aided
// invariant extended Kalman filtering for robot state estimation", IJRR 39(4),
// 2020, with the IMU biases appended to the group state as in their paper.
// The state is the IMU frame's orientation R, velocity v and position p and
// the two ankle points d_l, d_r in world, as one element of SE_4(3), plus the
// gyro and accelerometer biases. The IMU drives the prediction; the leg
// kinematics of each foot in contact is the measurement. Contact comes from
// the ankle force/torque sensors, never from the simulator.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mbc/controller/dynamics.h"
#include "mbc/controller/robot_model.h"
#include "mbc/estimator/estimator_params.h"
#include "mbc/estimator/leg_kinematics.h"

namespace mbc {

/// Error-state size: rotation, velocity, position, two feet, gyro bias,
/// accelerometer bias (3 each).
constexpr int kEstimatorDim = 21;
using EstimatorCovariance = Eigen::Matrix<double, kEstimatorDim, kEstimatorDim>;
using EstimatorVector = Eigen::Matrix<double, kEstimatorDim, 1>;

/// Offsets of the blocks of the error state.
namespace est {
constexpr int kRot = 0, kVel = 3, kPos = 6, kFoot = 9, kGyroBias = 15, kAccelBias = 18;
constexpr int FootBlock(Foot f) { return kFoot + 3 * index(f); }
}  // namespace est

/// The sensors the estimator checks (EstimatorOutput::sensor_faults).
enum class Sensor : int {
  kGyro = 0,
  kAccelerometer = 1,
  kEncoders = 2,  ///< joint angles and rates
  kForceTorqueLeft = 3,
  kForceTorqueRight = 4,
};
inline constexpr int kNumSensors = 5;
inline constexpr int index(Sensor s) { return static_cast<int>(s); }
inline constexpr Sensor ForceTorqueSensor(Foot f) {
  return f == Foot::kLeft ? Sensor::kForceTorqueLeft : Sensor::kForceTorqueRight;
}
/// "gyro", "accelerometer", "encoders", "ft_left", "ft_right".
const char* SensorName(Sensor s);

/// How many samples of one sensor were refused, by why.
struct SensorFaultCounts {
  std::int64_t invalid = 0;    ///< NaN, infinite, or beyond the accepted range
  std::int64_t saturated = 0;  ///< an axis at or over its full scale
  std::int64_t frozen = 0;     ///< bit-identical for frozen_samples samples in a row
};

/// One term of a support's known translation: the support, and a foot that
/// stands still on it, is displaced by amplitude_m * sin(2 pi t / period_s +
/// phase_deg) along axis_W (a unit vector, world axes) at time t.
struct SupportTranslation {
  Eigen::Vector3d axis_W = Eigen::Vector3d::UnitX();
  double amplitude_m = 0;
  double period_s = 1;
  double phase_deg = 0;
};

/// What the robot is told about the ground under each foot, as it is told
/// the friction (docs/estimation.md, Moving supports): a moving platform
/// whose trajectory is commanded, a walkway, a vehicle's deck whose motion is
/// measured apart from the robot. Per foot: whether its support is
/// described, its surface normal (world axes), and the sum of its
/// translation terms (none: it is still). Turning supports are not
/// described.
struct SupportMotion {
  std::array<bool, kNumFeet> described{false, false};
  std::array<Eigen::Vector3d, kNumFeet> normal_W{Eigen::Vector3d::UnitZ(),
                                                 Eigen::Vector3d::UnitZ()};
  std::array<std::vector<SupportTranslation>, kNumFeet> terms;

  bool still() const { return terms[0].empty() && terms[1].empty(); }
  /// Foot f's support at time t: displacement, velocity and acceleration,
  /// world axes [m, m/s, m/s^2]. Allocates nothing.
  void Evaluate(Foot f, double t, Eigen::Vector3d* p, Eigen::Vector3d* v, Eigen::Vector3d* a) const;
};

/// Reads one term as mbc-controller's --support-motion gives it,
/// "FOOT:AX,AY,AZ,AMPLITUDE_M,PERIOD_S,PHASE_DEG" with FOOT left or right and
/// (AX, AY, AZ) the world axis (normalised here). On error returns false and
/// says why in *error.
bool ParseSupportTranslation(const std::string& text, Foot* foot, SupportTranslation* term,
                             std::string* error);
/// Reads a support's normal as mbc-controller's --support-normal gives it,
/// "FOOT:NX,NY,NZ" (world axes; normalised here).
bool ParseSupportNormal(const std::string& text, Foot* foot, Eigen::Vector3d* normal_W,
                        std::string* error);

/// One sample of every sensor the estimator reads (what MBC_SENSORS carries).
struct EstimatorInput {
  double dt_s = 0;    ///< time since the previous sample given to Tick, accepted or not [s]
  double time_s = 0;  ///< the sample's time, the clock of SupportMotion [s]
  Eigen::Vector3d gyro_I = Eigen::Vector3d::Zero();   ///< angular velocity, IMU axes [rad/s]
  Eigen::Vector3d accel_I = Eigen::Vector3d::Zero();  ///< specific force a - g, IMU axes [m/s^2]
  JointVector joint_position = JointVector::Zero();   ///< encoder angles, model order [rad]
  JointVector joint_velocity = JointVector::Zero();  ///< joint rates, model order (checked) [rad/s]
  /// Per foot (index(Foot)): the wrench the foot exerts on the leg at the
  /// ankle, torque about the ankle-frame origin then force, ankle-frame
  /// axes [N m, N]. Its force z is the foot's normal load.
  std::array<Vector6d, kNumFeet> ankle_wrench{Vector6d::Zero(), Vector6d::Zero()};
};

/// Why the estimate is not healthy, as bits of EstimatorOutput::faults.
enum EstimatorFault : std::uint32_t {
  kEstimatorNotInitialized = 1u << 0,  ///< no Reset yet and not yet quiet for the start
  kEstimatorInputRejected = 1u << 1,   ///< this tick's input was rejected (state kept)
  /// A foot's innovation failed the NIS gate this tick: not applied, the
  /// foot's point restarted from the kinematics.
  kEstimatorInnovationGated = 1u << 2,
  kEstimatorNoContact = 1u << 3,          ///< no foot in contact for longer than max_no_contact_s
  kEstimatorCovarianceInvalid = 1u << 4,  ///< the covariance lost finiteness or positivity
  /// Started without a Reset, and the roll and pitch not yet known to
  /// start_settled_roll_pitch_std_rad (the covariance says so).
  kEstimatorSettling = 1u << 5,
  /// A sensor's reading was refused this tick (EstimatorOutput::bad_sensors
  /// says which): the IMU's or the encoders' reject the sample, a foot's
  /// force/torque sensor takes that foot out of the kinematic update.
  kEstimatorSensorFault = 1u << 6,
  /// Samples rejected in a row for longer than max_rejected_s: the IMU was
  /// not integrated over that gap, so the estimate stays unusable until the
  /// next Reset.
  kEstimatorInputLost = 1u << 7,
  /// Covariance check: the roll or pitch, or the base velocity, is less
  /// certain than max_roll_pitch_std_rad, max_velocity_std_m_s.
  kEstimatorUncertain = 1u << 8,
  /// Innovation check: a foot's kinematic update gated max_consecutive_gated
  /// times in a row (the kinematics and the IMU disagree for good).
  kEstimatorInconsistent = 1u << 9,
};

/// The names of the bits set in `faults` (EstimatorFault), lowest first:
/// not_initialized, input_rejected, innovation_gated, no_contact,
/// covariance_invalid, settling, sensor_fault, input_lost, uncertain,
/// inconsistent. Not for the control tick.
std::vector<std::string> EstimatorFaultNames(std::uint32_t faults);

/// What one tick gives the controller, in the layouts of q and v (DESIGN.md).
struct EstimatorOutput {
  /// Base position in world (3), base orientation (4, w x y z): q's first 7.
  Eigen::Matrix<double, 7, 1> base_q =
      (Eigen::Matrix<double, 7, 1>() << 0, 0, 0, 1, 0, 0, 0).finished();
  /// Velocity of the base origin (3) and base angular velocity (3), world axes: v's first 6.
  Vector6d base_v = Vector6d::Zero();
  std::array<bool, kNumFeet> contact{false, false};  ///< Schmitt trigger on the ankle normal force
  /// Variances of the errors in physical terms: base orientation (world axes,
  /// rad^2), base velocity (m^2/s^2), base position (m^2), left and right ankle
  /// points (m^2), gyro bias ((rad/s)^2), accelerometer bias ((m/s^2)^2).
  EstimatorVector covariance_diagonal = EstimatorVector::Zero();
  /// Per foot: the normalised innovation squared r^T S^-1 r of this tick's
  /// kinematic update (chi-square with 3 degrees of freedom when the filter
  /// is consistent); 0 when the foot had no update.
  std::array<double, kNumFeet> nis{0, 0};
  /// Per foot: the innovation r (measured minus predicted ankle point relative
  /// to the IMU, world axes) [m]; zero when the foot had no update.
  std::array<Eigen::Vector3d, kNumFeet> innovation{Eigen::Vector3d::Zero(),
                                                   Eigen::Vector3d::Zero()};
  std::uint32_t faults = kEstimatorNotInitialized;  ///< EstimatorFault bits; 0 when healthy
  bool healthy = false;                             ///< faults == 0
  std::int64_t ticks = 0;                           ///< accepted ticks
  std::int64_t rejected_inputs = 0;                 ///< rejected ticks, in total
  std::int64_t gated_updates = 0;  ///< kinematic updates refused by the gate, in total
  std::uint32_t bad_sensors = 0;   ///< bit index(Sensor) for each sensor refused this tick
  std::array<SensorFaultCounts, kNumSensors> sensor_faults{};  ///< by index(Sensor), in total
};

/// The estimator: constructed once from the model and the parameters, then
/// ticked once per sensor sample. Tick allocates nothing and throws nothing.
class StateEstimator {
 public:
  /// Throws EstimatorParamsError when the IMU link is unknown or not welded
  /// to the floating base, or a parameter is inconsistent.
  /// `support`: the known motion of the ground under each foot; each foot's
  /// contact point moves with its support. Without it the ground is still.
  /// (Two constructors, not a default argument: clang 14 emits no
  /// std::vector constructor for a default argument's temporary of this
  /// type, and the sanitizer build fails to link.)
  StateEstimator(const RobotModel& model, const EstimatorParams& params,
                 const SupportMotion& support);
  StateEstimator(const RobotModel& model, const EstimatorParams& params);

  /// Starts from a known base state at the time of the next sample (world):
  /// position, orientation, velocity of the base origin, angular velocity.
  /// The biases start at zero, the ankle points from the kinematics of the
  /// next sample; the covariance is diagonal in the error xi, from the
  /// initial_* parameters. Not for the control tick.
  void Reset(const Eigen::Vector3d& p_WB, const Eigen::Quaterniond& quat_WB,
             const Eigen::Vector3d& v_WB, const Eigen::Vector3d& w_WB = Eigen::Vector3d::Zero());

  /// One sample: check it, update the contacts, predict with the IMU over
  /// dt_s, correct with each foot in contact. Without a Reset, the filter
  /// starts once a foot has been in contact and the IMU quiet for
  /// start_quiet_s (EstimatorParams): roll and pitch from the mean specific
  /// force of those samples, yaw = initial_yaw_rad, the mid-point of the
  /// soles in contact at the world origin, at rest. On moving supports
  /// (SupportMotion) it starts at the first contact with a described support
  /// instead, roll and pitch from that sole lying flat on it, moving with
  /// it. A rejected sample changes
  /// nothing but the counters and faults. Returns output().
  const EstimatorOutput& Tick(const EstimatorInput& in) noexcept;

  const EstimatorOutput& output() const { return out_; }
  bool initialized() const { return initialized_; }

  // The filter's own state (IMU frame in world, world axes).
  const Eigen::Matrix3d& R_WI() const { return R_; }
  const Eigen::Vector3d& v_WI() const { return v_; }
  const Eigen::Vector3d& p_WI() const { return p_; }
  const Eigen::Vector3d& p_WA(Foot f) const { return d_[index(f)]; }  ///< ankle point
  const Eigen::Vector3d& gyro_bias() const { return bg_; }
  const Eigen::Vector3d& accel_bias() const { return ba_; }
  /// Covariance of the right-invariant error xi (docs/estimation.md):
  /// X_true = exp(xi) X_estimate on the group, b_true = b_estimate + xi_b.
  const EstimatorCovariance& covariance() const { return P_; }
  /// The IMU frame in the base frame.
  const Eigen::Isometry3d& X_BI() const { return X_BI_; }

 private:
  bool DtValid(const EstimatorInput& in) const;
  void CheckSensors(const EstimatorInput& in);
  /// The verdict on one reading of n values: 0 good, 1 invalid (not finite,
  /// or the norm over max_norm), 2 saturated (checked before the norm), 3
  /// frozen; updates the sensor's frozen history.
  int Judge(Sensor s, const double* x, int n, double max_norm, const double* full_scale);
  void UpdateContacts(const EstimatorInput& in, double dt);
  /// The start without a Reset: StartOnSupport on moving supports, else
  /// the quiet start.
  bool StartQuiet(const EstimatorInput& in, double dt);
  bool StartOnSupport(const EstimatorInput& in);
  /// R_WI from u, the world's z in IMU axes, and initial_yaw_rad.
  Eigen::Matrix3d TiltFromUp(const Eigen::Vector3d& u) const;
  /// Reset at R_WI, the sole mid-point of the contacts at the origin, the
  /// base at v_WB, roll and pitch known to roll_pitch_std.
  void StartAt(const Eigen::Matrix3d& R_WI, const Eigen::Vector3d& v_WB, double roll_pitch_std);
  void Propagate(const Eigen::Vector3d& w_I, const Eigen::Vector3d& a_I, double dt, double t);
  /// The support velocity and acceleration under the usable contacts at t,
  /// averaged; false (both zero) when there is none or the ground is still.
  bool SupportUnderContacts(double t, Eigen::Vector3d* v, Eigen::Vector3d* a) const;
  void AddFoot(Foot f, const Eigen::Vector3d& p_IA, const Eigen::Matrix3d& N_W);
  void CorrectFoot(Foot f, const Eigen::Vector3d& p_IA, const Eigen::Matrix3d& N_W);
  /// The tilt from a loaded sole flat on its described support (u_I: the
  /// sole's normal in IMU axes); false when gated or not applied.
  bool CorrectSoleTilt(Foot f, const Eigen::Vector3d& u_I);
  /// X <- exp(delta) X, the biases added.
  void Apply(const EstimatorVector& delta);
  void Kinematics();
  void WriteOutput(const Eigen::Vector3d& w_I);

  const RobotModel& model_;
  EstimatorParams params_;
  SupportMotion support_;
  Eigen::Isometry3d X_BI_;
  Eigen::Vector3d gravity_;

  bool initialized_ = false;
  bool reset_pending_ = false;  ///< Reset given; the feet join at the next tick
  Eigen::Matrix3d R_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d v_ = Eigen::Vector3d::Zero(), p_ = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, kNumFeet> d_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  Eigen::Vector3d bg_ = Eigen::Vector3d::Zero(), ba_ = Eigen::Vector3d::Zero();
  EstimatorCovariance P_ = EstimatorCovariance::Identity();

  // Sensor history and contact state.
  Eigen::Vector3d previous_gyro_I_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d previous_accel_I_ = Eigen::Vector3d::Zero();
  double pending_dt_ = 0;  ///< dt of rejected samples, added to the next accepted one
  std::array<bool, kNumFeet> contact_{false, false};
  /// Per foot: in contact and its force/torque sensor's reading accepted.
  std::array<bool, kNumFeet> usable_contact_{false, false};
  std::array<int, kNumFeet> gated_in_row_{0, 0};
  double rejected_s_ = 0;  ///< how long samples have been rejected in a row [s]
  // The frozen check: each sensor's last reading (up to 6 values; the
  // encoders have none) and how many times in a row it repeated.
  std::array<Vector6d, kNumSensors> last_reading_{};
  std::array<int, kNumSensors> repeats_{};
  std::array<bool, kNumFeet> foot_in_filter_{false, false};  ///< d_f tracks a contact
  std::array<double, kNumFeet> dwell_s_{0, 0};
  double no_contact_s_ = 0;
  // The quiet start: how long the IMU has been quiet with a foot in contact,
  // and the specific forces of those samples.
  double quiet_s_ = 0;
  Eigen::Vector3d quiet_accel_sum_ = Eigen::Vector3d::Zero();
  int quiet_samples_ = 0;
  bool settled_ = true;  ///< false from a quiet start until the tilt's variance is small

  // Per-tick scratch.
  std::array<LegKinematics, kNumFeet> legs_;
  EstimatorOutput out_;
};

}  // namespace mbc
