#include "mbc/estimator/estimator.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "alloc_counter.h"
#include "mbc/controller/dynamics.h"
#include "mbc/controller/se3.h"

namespace mbc {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using namespace est;

constexpr double kDt = 0.001;
constexpr double kLoad = 250;  // normal force on a loaded foot [N]

const RobotModel& Model() {
  static const RobotModel model = RobotModel::Default();
  return model;
}

Matrix3d Exp(const Vector3d& phi) {
  const double t = phi.norm();
  if (t < 1e-12) return Matrix3d::Identity();
  return Eigen::AngleAxisd(t, phi / t).toRotationMatrix();
}

/// An IMU off the base origin and turned, so that the lever arm and the
/// mounting rotation are exercised.
EstimatorParams Params() {
  EstimatorParams p;
  p.imu_xyz_m = Vector3d(0.05, -0.02, 0.20);
  p.imu_rpy_rad = Vector3d(0.1, -0.05, 0.2);
  // Without a Reset, start at the first quiet sample and use it at once
  // (QuietStart* and Settling* test the waits).
  p.start_quiet_s = 0;
  p.start_settled_roll_pitch_std_rad = 0;
  // The synthetic samples repeat bit for bit (a standing robot without
  // noise); the Frozen* tests switch the check on.
  p.frozen_samples = 0;
  return p;
}

Eigen::Isometry3d ImuInBase(const EstimatorParams& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(p.imu_rpy_rad.z(), Vector3d::UnitZ()) *
                Eigen::AngleAxisd(p.imu_rpy_rad.y(), Vector3d::UnitY()) *
                Eigen::AngleAxisd(p.imu_rpy_rad.x(), Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = p.imu_xyz_m;
  return X;  // torso is the base, so its frame is the base frame
}

/// The true motion at one instant: the base and what ideal sensors read.
struct Sample {
  double t = 0;
  Matrix3d R_WB;
  Vector3d p_WB, v_WB, w_W;  // base origin, world axes
  Matrix3d R_WI;
  Vector3d p_WI, v_WI;  // IMU origin
  EstimatorInput in;
};

/// A base swaying about a fixed axis (body axes) and along a smooth path,
/// R(t) = R0 Exp(n theta(t)), p(t) = p0 + c sin(W t + phase): angular velocity
/// n theta' and acceleration n theta'' in body axes, both exact. The feet stay
/// where they are at t = 0; the joint angles follow by inverse kinematics.
class Trajectory {
 public:
  Trajectory(const EstimatorParams& params, double sway) : X_BI_(ImuInBase(params)), sway_(sway) {
    q0_ << 0, 0, 0.85, 1, 0, 0, 0, 0, 0, -0.3, 0.6, -0.3, 0, 0, 0, -0.3, 0.6, -0.3, 0;
    DynamicsWorkspace ws(Model());
    UpdateKinematics(Model(), q0_, VelocityVector::Zero(), &ws);
    for (Foot f : kFeet) X_WA_[index(f)] = ws.feet[index(f)].X_WA;
    joints_ = q0_.tail<kNumJoints>();
  }

  const Eigen::Isometry3d& X_WA(Foot f) const { return X_WA_[index(f)]; }
  /// Moves where a foot stands from now on (a step).
  void SetFoot(Foot f, const Eigen::Isometry3d& X_WA) { X_WA_[index(f)] = X_WA; }
  /// Puts the robot, feet and all, on a support translating by
  /// amplitude sin(W t + phase) along `axis` (world): the feet stand still on
  /// it, the sway is relative to it.
  void SetSupport(const Vector3d& axis, double amplitude_m, double period_s, double phase_deg) {
    support_axis_ = axis.normalized();
    support_amplitude_ = amplitude_m;
    support_w_ = 2 * M_PI / period_s;
    support_phase_ = phase_deg * M_PI / 180;
  }
  /// The support's displacement and velocity at t.
  Vector3d SupportP(double t) const {
    return support_amplitude_ * std::sin(support_w_ * t + support_phase_) * support_axis_;
  }
  Vector3d SupportV(double t) const {
    return support_amplitude_ * support_w_ * std::cos(support_w_ * t + support_phase_) *
           support_axis_;
  }

  Sample At(double t) {
    const Vector3d n = Vector3d(0.6, 0.8, 0.3).normalized();
    const double W = 2 * M_PI * 0.7;
    const double th = sway_ * 0.06 * std::sin(W * t);
    const double thd = sway_ * 0.06 * W * std::cos(W * t);
    const double thdd = -sway_ * 0.06 * W * W * std::sin(W * t);
    const Vector3d c = sway_ * Vector3d(0.03, 0.02, 0.015);
    const Vector3d ph(0.0, 1.0, 2.0);
    const double Wp = 2 * M_PI * 0.5;
    Sample s;
    s.t = t;
    s.R_WB = Exp(n * th);
    s.p_WB = q0_.head<3>();
    Vector3d a_WB;
    for (int k = 0; k < 3; ++k) {
      s.p_WB(k) += c(k) * std::sin(Wp * t + ph(k));
      s.v_WB(k) = c(k) * Wp * std::cos(Wp * t + ph(k));
      a_WB(k) = -c(k) * Wp * Wp * std::sin(Wp * t + ph(k));
    }
    // On a moving support: its displacement, velocity and acceleration added.
    const double sx = support_w_ * t + support_phase_;
    s.p_WB += support_amplitude_ * std::sin(sx) * support_axis_;
    s.v_WB += support_amplitude_ * support_w_ * std::cos(sx) * support_axis_;
    a_WB -= support_amplitude_ * support_w_ * support_w_ * std::sin(sx) * support_axis_;
    const Vector3d w_B = n * thd, wd_B = n * thdd;
    s.w_W = s.R_WB * w_B;
    const Vector3d r_B = X_BI_.translation();
    s.R_WI = s.R_WB * X_BI_.linear();
    s.p_WI = s.p_WB + s.R_WB * r_B;
    s.v_WI = s.v_WB + s.R_WB * w_B.cross(r_B);
    const Vector3d a_WI = a_WB + s.R_WB * (wd_B.cross(r_B) + w_B.cross(w_B.cross(r_B)));
    s.in.dt_s = kDt;
    s.in.gyro_I = X_BI_.linear().transpose() * w_B;
    s.in.accel_I = s.R_WI.transpose() * (a_WI - Model().gravity());
    s.in.time_s = t;
    s.in.joint_position = SolveLegs(s.R_WB, s.p_WB, SupportP(t));
    for (Vector6d& w : s.in.ankle_wrench) w << 0, 0, 0, 0, 0, kLoad;
    return s;
  }

 private:
  /// Newton's method on each leg's six joints for the ankle poses of t = 0,
  /// warm-started from the last answer; the ankle Jacobian is the controller's.
  JointVector SolveLegs(const Matrix3d& R_WB, const Vector3d& p_WB, const Vector3d& support) {
    ConfigVector q = q0_;
    const Eigen::Quaterniond quat(R_WB);
    q.head<3>() = p_WB;
    q.segment<4>(3) << quat.w(), quat.x(), quat.y(), quat.z();
    q.tail<kNumJoints>() = joints_;
    DynamicsWorkspace ws(Model());
    double err = 0;
    for (int it = 0; it < 20; ++it) {
      UpdateKinematics(Model(), q, VelocityVector::Zero(), &ws);
      err = 0;
      for (Foot f : kFeet) {
        const FootKinematics& fk = ws.feet[index(f)];
        Vector6d e;
        e.head<3>() = LogSO3(X_WA_[index(f)].linear() * fk.X_WA.linear().transpose());
        e.tail<3>() = X_WA_[index(f)].translation() + support - fk.X_WA.translation();
        err = std::max(err, e.norm());
        const int c = 6 + 6 * index(f);
        const Eigen::Matrix<double, 6, 6> J = fk.J.block<6, 6>(0, c);
        q.segment<6>(7 + 6 * index(f)) += J.partialPivLu().solve(e);
      }
      if (err < 1e-13) break;
    }
    EXPECT_LT(err, 1e-13) << "inverse kinematics did not converge";
    joints_ = q.tail<kNumJoints>();
    return joints_;
  }

  Eigen::Isometry3d X_BI_;
  double sway_;
  Vector3d support_axis_ = Vector3d::UnitX();
  double support_amplitude_ = 0, support_w_ = 1, support_phase_ = 0;
  ConfigVector q0_;
  std::array<Eigen::Isometry3d, kNumFeet> X_WA_;
  JointVector joints_;
};

double RotationError(const Matrix3d& A, const Matrix3d& B) {
  return LogSO3(A * B.transpose()).norm();
}

Matrix3d BaseRotation(const EstimatorOutput& out) {
  return Eigen::Quaterniond(out.base_q(3), out.base_q(4), out.base_q(5), out.base_q(6))
      .toRotationMatrix();
}

TEST(StateEstimatorTest, IdealSensorsTrackASwayingBaseExactly) {
  const EstimatorParams p = Params();
  Trajectory traj(p, 1.0);
  StateEstimator est(Model(), p);
  Sample s = traj.At(0);
  est.Reset(s.p_WB, Eigen::Quaterniond(s.R_WB), s.v_WB, s.w_W);
  double max_rot = 0, max_pos = 0, max_vel = 0, max_w = 0;
  for (int k = 0; k <= 4000; ++k) {
    s = traj.At(k * kDt);
    const EstimatorOutput& out = est.Tick(s.in);
    ASSERT_TRUE(out.healthy) << "tick " << k << " faults " << out.faults;
    max_rot = std::max(max_rot, RotationError(BaseRotation(out), s.R_WB));
    max_pos = std::max(max_pos, (out.base_q.head<3>() - s.p_WB).norm());
    max_vel = std::max(max_vel, (out.base_v.head<3>() - s.v_WB).norm());
    max_w = std::max(max_w, (out.base_v.tail<3>() - s.w_W).norm());
    EXPECT_TRUE(out.contact[0] && out.contact[1]);
  }
  std::printf(
      "max errors: rotation %.3g rad, position %.3g m, velocity %.3g m/s, rate %.3g rad/s\n",
      max_rot, max_pos, max_vel, max_w);
  // The mean is integrated exactly for rates held over a step; what is left
  // is the second-order error of holding the average of the two ends
  // (about 4e-7 here, against a sway of 0.06 rad and 3 cm).
  EXPECT_LT(max_rot, 1e-6);
  EXPECT_LT(max_pos, 1e-6);
  EXPECT_LT(max_vel, 2e-6);
  EXPECT_LT(max_w, 1e-6);
  for (Foot f : kFeet) {
    EXPECT_LT((est.p_WA(f) - traj.X_WA(f).translation()).norm(), 1e-6);
  }
  EXPECT_LT(est.gyro_bias().norm(), 1e-6);
  EXPECT_LT(est.accel_bias().norm(), 1e-4);
}

/// The moving-plates scenario's left plate: pitched 10 deg, 0.5 m along its
/// own x axis, 5 s period, starting at rest at its turning point.
const Vector3d kPlateAxis(std::cos(10 * M_PI / 180), 0, -std::sin(10 * M_PI / 180));
SupportMotion PlateMotion(const Vector3d& normal) {
  SupportMotion m;
  for (Foot f : kFeet) {
    m.described[index(f)] = true;
    m.normal_W[index(f)] = normal;
    m.terms[index(f)].push_back({kPlateAxis, 0.5, 5.0, 90.0});
  }
  return m;
}

TEST(StateEstimatorTest, OnAKnownMovingSupportTheFeetMoveWithItAndTheBaseIsTrackedExactly) {
  const EstimatorParams p = Params();
  Trajectory traj(p, 1.0);
  traj.SetSupport(kPlateAxis, 0.5, 5.0, 90.0);
  // The same samples to an estimator told the support's motion and to one
  // that takes the ground for still.
  StateEstimator told(Model(), p, PlateMotion(Vector3d::UnitZ()));
  StateEstimator still(Model(), p);
  Sample s = traj.At(0);
  for (StateEstimator* est : {&told, &still}) {
    est->Reset(s.p_WB, Eigen::Quaterniond(s.R_WB), s.v_WB, s.w_W);
  }
  double max_rot = 0, max_vel = 0, max_foot = 0, still_vel = 0;
  for (int k = 0; k <= 2500; ++k) {  // half a period: 1 m of travel
    s = traj.At(k * kDt);
    const EstimatorOutput& out = told.Tick(s.in);
    ASSERT_TRUE(out.healthy) << "tick " << k << " faults " << out.faults;
    max_rot = std::max(max_rot, RotationError(BaseRotation(out), s.R_WB));
    max_vel = std::max(max_vel, (out.base_v.head<3>() - s.v_WB).norm());
    for (Foot f : kFeet) {
      max_foot = std::max(max_foot,
                          (told.p_WA(f) - traj.X_WA(f).translation() - traj.SupportP(s.t)).norm());
    }
    still_vel = std::max(still_vel, (still.Tick(s.in).base_v.head<3>() - s.v_WB).norm());
  }
  std::printf(
      "riding a plate at up to %.2f m/s: max errors rotation %.3g rad, velocity %.3g m/s, "
      "ankle points %.3g m; taken for still ground, velocity %.3g m/s\n",
      0.5 * 2 * M_PI / 5.0, max_rot, max_vel, max_foot, still_vel);
  EXPECT_LT(max_rot, 1e-6);
  EXPECT_LT(max_vel, 1e-5);
  EXPECT_LT(max_foot, 1e-6);
  // The feet taken for still: the base is held back by them (the plate
  // reaches 0.63 m/s at the end).
  EXPECT_GT(still_vel, 0.3);
}

TEST(StateEstimatorTest, OnAMovingSupportTheStartTakesTheTiltFromASoleFlatOnIt) {
  EstimatorParams p = Params();
  p.start_settled_roll_pitch_std_rad = 0.0087;
  Trajectory traj(p, 0.0);
  traj.SetSupport(kPlateAxis, 0.5, 5.0, 90.0);
  // The whole robot on a plate pitched 10 deg, at rest on it, at t = 0.4 s
  // (the plate at 0.59 m/s, accelerating): the feet flat on it, so that the
  // robot is tilted as the plate is. An accelerometer at rest on it reads
  // the plate's acceleration less g, which is not what a robot at rest on
  // still ground reads.
  const Matrix3d R_P = Eigen::AngleAxisd(10 * M_PI / 180, Vector3d::UnitY()).toRotationMatrix();
  const double t0 = 0.4;
  Sample s = traj.At(t0);
  const Vector3d a_S =
      -0.5 * std::pow(2 * M_PI / 5.0, 2) * std::sin(2 * M_PI / 5.0 * t0 + M_PI / 2) * kPlateAxis;
  // The robot is turned about z so that its IMU frame (mounted with yaw
  // imu_rpy_rad.z) has yaw 0 = initial_yaw_rad on the plate.
  const Matrix3d R_WI =
      R_P * Eigen::AngleAxisd(-p.imu_rpy_rad.z(), Vector3d::UnitZ()).toRotationMatrix() * s.R_WI;
  s.in.accel_I = R_WI.transpose() * (a_S - Model().gravity());
  s.in.gyro_I.setZero();
  StateEstimator est(Model(), p, PlateMotion(R_P.col(2)));
  EstimatorInput no_contact = s.in;
  for (Vector6d& w : no_contact.ankle_wrench) w.setZero();
  EXPECT_FALSE(est.Tick(no_contact).healthy);
  EXPECT_FALSE(est.initialized()) << "no foot on its support yet";
  s.in.time_s = t0 + kDt;
  est.Tick(s.in);
  ASSERT_TRUE(est.initialized()) << "the first sample with a foot on its support starts it";
  // The orientation exact: roll and pitch from the sole on the plate, yaw
  // initial_yaw_rad on the plate.
  EXPECT_LT(RotationError(est.R_WI(), R_WI), 1e-12);
  // Moving with the plate, and usable at once: the sole on it gives the tilt
  // to support_roll_pitch_std_rad, below the settling limit.
  EXPECT_LT((est.v_WI() - traj.SupportV(t0 + kDt)).norm(), 1e-12);
  EXPECT_TRUE(est.output().healthy) << est.output().faults;
  EXPECT_NEAR(std::sqrt(est.covariance()(kRot, kRot)), p.start_support_roll_pitch_std_rad, 1e-9);
  // Taken for still ground, the same sample is quiet (its specific force is
  // within start_max_specific_force_error_m_s2 of g's size), and the plate's
  // 0.69 m/s^2 is read as a tilt of about 4 deg.
  StateEstimator still(Model(), p);
  still.Tick(no_contact);
  still.Tick(s.in);
  ASSERT_TRUE(still.initialized());
  const double still_tilt = std::acos(std::min(
      1.0,
      (still.R_WI().transpose() * Vector3d::UnitZ()).dot(R_WI.transpose() * Vector3d::UnitZ())));
  std::printf("start on the moving plate taken for still ground: tilt off by %.2f deg\n",
              still_tilt * 180 / M_PI);
  EXPECT_GT(still_tilt, 0.06);
}

/// The angle between the true and the estimated world z in IMU axes: the
/// roll and pitch error, yaw aside [rad].
double TiltError(const Matrix3d& R_WI_est, const Matrix3d& R_WI) {
  const double c =
      (R_WI_est.transpose() * Vector3d::UnitZ()).dot(R_WI.transpose() * Vector3d::UnitZ());
  return std::acos(std::min(1.0, c));
}

// Standing still, an accelerometer bias b reads as a tilt of |b|/g: without
// the soles' tilt the filter cannot tell the two apart. With still ground
// described (its normal, e_z), a loaded sole flat on it measures the tilt,
// and the bias becomes observable: the tilt error falls far below |b|/g
// and the bias is estimated.
TEST(StateEstimatorTest, ASoleFlatOnKnownGroundTellsTheTiltFromTheAccelerometerBias) {
  const Vector3d bias_I(0.05, -0.04, 0.0);  // [m/s^2], 0.37 deg of tilt if read as one
  SupportMotion still;
  for (Foot f : kFeet) {
    still.described[index(f)] = true;
    still.normal_W[index(f)] = Vector3d::UnitZ();
  }
  for (double tilt_noise : {2e-3, 0.0}) {
    SCOPED_TRACE(tilt_noise > 0 ? "sole tilt read" : "sole tilt not read");
    EstimatorParams p = Params();
    p.sole_tilt_noise_rad = tilt_noise;
    Trajectory traj(p, 0.0);
    StateEstimator est(Model(), p, still);
    Sample s;
    for (int k = 0; k <= 5000; ++k) {
      s = traj.At(k * kDt);
      s.in.accel_I += bias_I;
      est.Tick(s.in);
    }
    ASSERT_TRUE(est.output().healthy) << est.output().faults;
    const double tilt = TiltError(est.R_WI(), s.R_WI);
    const double bias_tilt = std::hypot(bias_I.x(), bias_I.y()) / 9.81;
    if (tilt_noise > 0) {
      EXPECT_LT(tilt, 0.05 * bias_tilt);
      EXPECT_LT((est.accel_bias() - bias_I).norm(), 0.005);
    } else {
      EXPECT_GT(tilt, 0.5 * bias_tilt);
    }
  }
}

/// The mid-point of the sole centres of `feet` in the estimate's world.
Vector3d SoleMidpoint(const EstimatorOutput& out, const JointVector& q, std::vector<Foot> feet) {
  Vector3d mid = Vector3d::Zero();
  for (Foot f : feet) {
    LegKinematics leg;
    ComputeLegKinematics(Model(), f, q, &leg);
    const Eigen::Isometry3d X_WB =
        Eigen::Translation3d(out.base_q.head<3>()) * Eigen::Isometry3d(BaseRotation(out));
    mid += (X_WB * (leg.X_BA * Model().foot(f).X_AS.translation())) / feet.size();
  }
  return mid;
}

TEST(StateEstimatorTest, QuietStartWaitsForAQuietImuAndTakesTheTiltFromItsMeanSpecificForce) {
  EstimatorParams p = Params();
  p.start_quiet_s = 0.03;
  Trajectory traj(p, 0.0);
  Sample s = traj.At(0);
  // Tilt the whole standing robot (feet included) by 0.05 rad roll and
  // -0.03 pitch, the IMU frame's yaw kept at 0: the readings of a robot at rest.
  const Matrix3d R_WI =
      (Eigen::AngleAxisd(-0.03, Vector3d::UnitY()) * Eigen::AngleAxisd(0.05, Vector3d::UnitX()))
          .toRotationMatrix();
  const Vector3d f_I = R_WI.transpose() * -Model().gravity();
  // A horizontal wobble of +-0.3 m/s^2 on alternate samples: quiet, and its
  // mean is the specific force at rest.
  const Vector3d wobble = 0.3 * R_WI.transpose() * Vector3d::UnitX();
  StateEstimator est(Model(), p);
  EstimatorInput landing = s.in;
  landing.accel_I = 1.5 * f_I;  // a landing's transient: not quiet
  EXPECT_FALSE(est.Tick(landing).healthy);
  for (int k = 0; k < 29; ++k) {
    s.in.accel_I = f_I + (k % 2 == 0 ? wobble : Vector3d(-wobble));
    EXPECT_FALSE(est.Tick(s.in).healthy) << k;
    EXPECT_TRUE(est.output().faults & kEstimatorNotInitialized);
  }
  // A rate above the limit starts the wait again.
  EstimatorInput turning = s.in;
  turning.gyro_I = Vector3d(0, 1.1 * p.start_max_gyro_rad_s, 0);
  EXPECT_FALSE(est.Tick(turning).healthy);
  for (int k = 0; k < 30; ++k) {
    s.in.accel_I = f_I + (k % 2 == 0 ? wobble : Vector3d(-wobble));
    est.Tick(s.in);
    EXPECT_EQ(est.initialized(), k == 29) << k;
    if (est.initialized()) break;
  }
  ASSERT_TRUE(est.initialized());
  EXPECT_TRUE(est.output().healthy) << est.output().faults;
  EXPECT_LT(RotationError(est.R_WI(), R_WI), 1e-12);
  // At rest, the mid-point of the sole centres at the world origin.
  EXPECT_LT(est.v_WI().norm(), 1e-15);
  EXPECT_LT(SoleMidpoint(est.output(), s.in.joint_position, {Foot::kLeft, Foot::kRight}).norm(),
            1e-12);
}

TEST(StateEstimatorTest, QuietStartOnOneFootPutsItsSoleAtTheOriginAndNoFootIsNoStart) {
  const EstimatorParams p = Params();
  Trajectory traj(p, 0.0);
  Sample s = traj.At(0);
  s.in.ankle_wrench[index(Foot::kLeft)](5) = 0;
  StateEstimator one(Model(), p);
  ASSERT_TRUE(one.Tick(s.in).healthy) << one.output().faults;
  EXPECT_FALSE(one.output().contact[index(Foot::kLeft)]);
  EXPECT_LT(SoleMidpoint(one.output(), s.in.joint_position, {Foot::kRight}).norm(), 1e-12);
  s.in.ankle_wrench[index(Foot::kRight)](5) = 0;
  StateEstimator none(Model(), p);
  EXPECT_FALSE(none.Tick(s.in).healthy);
  EXPECT_FALSE(none.initialized());
  EXPECT_TRUE(none.output().faults & kEstimatorNotInitialized);
}

TEST(StateEstimatorTest, SettlingAfterAQuietStartLastsUntilTheTiltVarianceIsBelowItsLimit) {
  EstimatorParams p = Params();
  p.start_roll_pitch_std_rad = 0.05;
  p.start_settled_roll_pitch_std_rad = 0.0087;
  Trajectory traj(p, 0.0);
  const Sample s = traj.At(0);
  StateEstimator est(Model(), p);
  est.Tick(s.in);
  ASSERT_TRUE(est.initialized());
  // The start's roll and pitch variance is the quiet start's, not Reset's.
  EXPECT_DOUBLE_EQ(est.covariance()(kRot, kRot), 0.05 * 0.05);
  EXPECT_DOUBLE_EQ(est.covariance()(kRot + 1, kRot + 1), 0.05 * 0.05);
  const double limit = p.start_settled_roll_pitch_std_rad * p.start_settled_roll_pitch_std_rad;
  int settled_at = -1;
  for (int k = 0; k < 2000 && settled_at < 0; ++k) {
    const EstimatorOutput& out = est.Tick(s.in);
    const bool small =
        est.covariance()(kRot, kRot) <= limit && est.covariance()(kRot + 1, kRot + 1) <= limit;
    EXPECT_EQ((out.faults & kEstimatorSettling) == 0, small) << k;
    EXPECT_EQ(out.healthy, small) << k;
    if (small) settled_at = k;
  }
  // Standing still the tilt is known to about sigma(b_a)/g = 0.05/9.81 =
  // 0.0051 rad: below the limit, so it settles (measured: in about 0.2 s).
  ASSERT_GT(settled_at, 0);
  // Once settled it stays so, whatever the variance does next.
  EstimatorInput lifted = s.in;
  lifted.ankle_wrench[0](5) = lifted.ankle_wrench[1](5) = 0;
  for (int k = 0; k < 100; ++k) {
    EXPECT_FALSE(est.Tick(lifted).faults & kEstimatorSettling) << k;
  }
  // A Reset from a known state needs no settling.
  StateEstimator known(Model(), p);
  known.Reset(Vector3d::Zero(), Eigen::Quaterniond::Identity(), Vector3d::Zero());
  EXPECT_TRUE(known.Tick(s.in).healthy) << known.output().faults;
}

/// One seeded run with noisy sensors; returns the NEES of the filter's
/// right-invariant error at the end.
double NoisyRunNees(const EstimatorParams& p, const std::vector<Sample>& ideal,
                    const std::array<Vector3d, kNumFeet>& p_WA, std::uint32_t seed, double* nis_sum,
                    int* nis_count) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N(0, 1);
  auto gauss = [&] { return Vector3d(N(rng), N(rng), N(rng)); };
  // The initial error is drawn from the initial covariance: X = exp(e0) X_hat.
  const Sample& s0 = ideal.front();
  const Vector3d eR(p.initial_roll_pitch_std_rad * N(rng), p.initial_roll_pitch_std_rad * N(rng),
                    p.initial_yaw_std_rad * N(rng));
  const Vector3d ev = p.initial_velocity_std_m_s * gauss();
  const Vector3d ep = p.initial_position_std_m * gauss();
  const Matrix3d dR = Exp(eR);
  const Matrix3d R_WI_hat = dR.transpose() * s0.R_WI;
  const Vector3d v_WI_hat = dR.transpose() * (s0.v_WI - ev);
  const Vector3d p_WI_hat = dR.transpose() * (s0.p_WI - ep);
  Vector3d bg = p.initial_gyro_bias_std_rad_s * gauss();
  Vector3d ba = p.initial_accelerometer_bias_std_m_s2 * gauss();

  StateEstimator est(Model(), p);
  const Eigen::Isometry3d X_BI = ImuInBase(p);
  const Matrix3d R_WB_hat = R_WI_hat * X_BI.linear().transpose();
  // The base state whose IMU frame is the estimate above, turning at the true rate.
  const Vector3d r_W = R_WB_hat * X_BI.translation();
  est.Reset(p_WI_hat - r_W, Eigen::Quaterniond(R_WB_hat), v_WI_hat - s0.w_W.cross(r_W), s0.w_W);

  const double sg = p.gyro_noise_density / std::sqrt(kDt);
  const double sa = p.accelerometer_noise_density / std::sqrt(kDt);
  for (const Sample& s : ideal) {
    EstimatorInput in = s.in;
    in.gyro_I += bg + sg * gauss();
    in.accel_I += ba + sa * gauss();
    for (int j = 0; j < kNumJoints; ++j) in.joint_position(j) += p.encoder_noise_rad * N(rng);
    const EstimatorOutput& out = est.Tick(in);
    for (double nis : out.nis) {
      if (nis > 0) {
        *nis_sum += nis;
        ++*nis_count;
      }
    }
    bg += p.gyro_bias_random_walk * std::sqrt(kDt) * gauss();
    ba += p.accelerometer_bias_random_walk * std::sqrt(kDt) * gauss();
  }
  EXPECT_TRUE(est.output().healthy);
  // The error the covariance describes: X_true X_hat^-1 = exp(e) to first order.
  const Sample& s = ideal.back();
  const Matrix3d D = s.R_WI * est.R_WI().transpose();
  EstimatorVector e;
  e.segment<3>(kRot) = LogSO3(D);
  e.segment<3>(kVel) = s.v_WI - D * est.v_WI();
  e.segment<3>(kPos) = s.p_WI - D * est.p_WI();
  for (Foot f : kFeet) e.segment<3>(FootBlock(f)) = p_WA[index(f)] - D * est.p_WA(f);
  // Biases: the truth's was advanced after the last tick; the difference is
  // one step of the random walk, far below the covariance's scale.
  e.segment<3>(kGyroBias) = bg - est.gyro_bias();
  e.segment<3>(kAccelBias) = ba - est.accel_bias();
  return e.dot(est.covariance().ldlt().solve(e));
}

TEST(StateEstimatorTest, NoisyErrorsAreConsistentWithTheReportedCovariance) {
  EstimatorParams p = Params();
  // The truth has no slip and no kinematic model error; the filter is told so.
  p.foot_velocity_noise_density = 1e-5;
  p.kinematics_noise_m = 1e-6;
  p.encoder_noise_rad = 1e-4;
  Trajectory traj(p, 0.5);
  std::vector<Sample> ideal;
  for (int k = 0; k <= 2000; ++k) ideal.push_back(traj.At(k * kDt));
  std::array<Vector3d, kNumFeet> p_WA;
  for (Foot f : kFeet) p_WA[index(f)] = traj.X_WA(f).translation();
  constexpr int kRuns = 30;
  double sum = 0, nis_sum = 0;
  int nis_count = 0;
  for (int run = 0; run < kRuns; ++run) {
    sum += NoisyRunNees(p, ideal, p_WA, 100 + run, &nis_sum, &nis_count);
  }
  const double mean = sum / kRuns;
  // kRuns * mean NEES ~ chi-square with 21 kRuns degrees of freedom when the
  // filter is consistent: 630 +- 3.29 sqrt(1260) at 0.999, a mean in [17.1, 24.9].
  RecordProperty("mean_nees", std::to_string(mean));
  std::printf("mean NEES over %d runs: %.2f (21 states); mean NIS %.3f over %d updates\n", kRuns,
              mean, nis_sum / nis_count, nis_count);
  EXPECT_GT(mean, 17.1);
  EXPECT_LT(mean, 24.9);
  // The innovations' NIS is chi-square with 3 degrees of freedom: mean 3,
  // with a standard error of about 0.01 over this many updates.
  EXPECT_NEAR(nis_sum / nis_count, 3.0, 0.1);
}

TEST(StateEstimatorTest, YawAndPositionAreUnobservedWhileTiltAndVelocityConverge) {
  EstimatorParams p = Params();
  p.initial_roll_pitch_std_rad = 0.05;
  p.initial_yaw_std_rad = 0.05;
  p.initial_velocity_std_m_s = 0.2;
  p.initial_accelerometer_bias_std_m_s2 = 0.01;
  Trajectory traj(p, 0.0);
  const Sample s = traj.At(0);
  StateEstimator est(Model(), p);
  // Start 0.03 rad off in roll, -0.02 in pitch, 0.02 in yaw and 0.1 m/s off.
  const Matrix3d R_err = Exp(Vector3d(0.03, -0.02, 0.02));
  est.Reset(s.p_WB, Eigen::Quaterniond(R_err * s.R_WB), s.v_WB + Vector3d(0.1, -0.05, 0.05));
  est.Tick(s.in);
  std::vector<EstimatorVector> var;
  for (int k = 1; k <= 5000; ++k) {
    est.Tick(s.in);
    if (k % 1000 == 0) var.push_back(est.output().covariance_diagonal);
  }
  const EstimatorOutput& out = est.output();
  ASSERT_TRUE(out.healthy);
  const Vector3d e = LogSO3(s.R_WB * BaseRotation(out).transpose());
  EXPECT_LT(std::abs(e.x()), 1e-3);
  EXPECT_LT(std::abs(e.y()), 1e-3);
  EXPECT_NEAR(e.z(), -0.02, 1e-3);  // the yaw error is never seen
  EXPECT_LT((out.base_v.head<3>() - s.v_WB).norm(), 1e-3);
  // Variances: roll, pitch and velocity shrink far below their start; yaw
  // and the three position axes only grow.
  EXPECT_LT(out.covariance_diagonal(kRot), 1e-3 * std::pow(0.05, 2));
  EXPECT_LT(out.covariance_diagonal(kRot + 1), 1e-3 * std::pow(0.05, 2));
  for (int i = 0; i < 3; ++i) EXPECT_LT(out.covariance_diagonal(kVel + i), 1e-3 * std::pow(0.2, 2));
  for (std::size_t k = 1; k < var.size(); ++k) {
    EXPECT_GT(var[k](kRot + 2), var[k - 1](kRot + 2)) << k;
    for (int i = 0; i < 3; ++i) EXPECT_GT(var[k](kPos + i), var[k - 1](kPos + i)) << k;
  }
  EXPECT_GT(var.back()(kRot + 2), std::pow(0.05, 2));
}

EstimatorInput StandingInput() {
  static Trajectory traj(Params(), 0.0);
  static const Sample s = traj.At(0);
  return s.in;
}

TEST(StateEstimatorTest, ContactIsASchmittTriggerOnTheAnkleNormalForce) {
  EstimatorParams p = Params();
  p.contact_on_n = 60;
  p.contact_off_n = 30;
  StateEstimator est(Model(), p);
  EstimatorInput in = StandingInput();
  in.ankle_wrench[1](5) = 0;  // the right foot stays unloaded
  const std::vector<std::pair<double, bool>> steps = {
      {0, false},  {59, false}, {60, true},    {45, true},  {31, true},
      {30, false}, {45, false}, {59.9, false}, {200, true}, {29, false}};
  for (const auto& [fz, contact] : steps) {
    in.ankle_wrench[0](5) = fz;
    // The torque and the tangential force do not decide.
    in.ankle_wrench[0].head<5>().setConstant(fz > 50 ? -80 : 80);
    EXPECT_EQ(est.Tick(in).contact[0], contact) << fz;
    EXPECT_FALSE(est.output().contact[1]);
  }
}

TEST(StateEstimatorTest, ContactDwellIgnoresShortSpikes) {
  EstimatorParams p = Params();
  p.contact_dwell_s = 0.0045;  // five 1 ms samples
  StateEstimator est(Model(), p);
  EstimatorInput in = StandingInput();
  in.ankle_wrench[0](5) = 0;
  auto run = [&](double fz, int n) {
    in.ankle_wrench[0](5) = fz;
    for (int i = 0; i < n; ++i) est.Tick(in);
    return est.output().contact[0];
  };
  EXPECT_FALSE(run(0, 3));
  EXPECT_FALSE(run(300, 4));  // four samples are not enough
  EXPECT_FALSE(run(0, 1));
  EXPECT_FALSE(run(300, 4));
  EXPECT_TRUE(run(300, 1));  // the fifth in a row
  EXPECT_TRUE(run(0, 4));
  EXPECT_TRUE(run(45, 1));  // between the thresholds: the count restarts
  EXPECT_TRUE(run(0, 4));
  EXPECT_FALSE(run(0, 1));
}

TEST(StateEstimatorTest, BadSamplesAreRejectedCountedAndLeaveTheStateAlone) {
  const EstimatorParams p = Params();
  StateEstimator est(Model(), p);
  const EstimatorInput good = StandingInput();
  for (int k = 0; k < 50; ++k) est.Tick(good);
  ASSERT_TRUE(est.output().healthy);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<EstimatorInput> bad(9, good);
  bad[0].gyro_I.x() = nan;
  bad[1].accel_I.z() = inf;
  bad[2].joint_position(3) = nan;
  bad[3].joint_velocity(7) = -inf;
  bad[4].dt_s = 0;
  bad[5].dt_s = -kDt;
  bad[6].dt_s = nan;
  bad[7].dt_s = 2 * p.max_dt_s;
  bad[8].gyro_I.setConstant(100);  // beyond the gyro's range
  const EstimatorCovariance P = est.covariance();
  const Matrix3d R = est.R_WI();
  const Vector3d v = est.v_WI(), pos = est.p_WI();
  const std::int64_t ticks = est.output().ticks;
  for (std::size_t i = 0; i < bad.size(); ++i) {
    const EstimatorOutput& out = est.Tick(bad[i]);
    EXPECT_EQ(out.rejected_inputs, static_cast<std::int64_t>(i + 1));
    EXPECT_FALSE(out.healthy);
    EXPECT_TRUE(out.faults & kEstimatorInputRejected);
    EXPECT_TRUE(out.base_q.allFinite() && out.base_v.allFinite());
  }
  EXPECT_EQ(est.output().ticks, ticks);
  EXPECT_EQ(est.covariance(), P);
  EXPECT_EQ(est.R_WI(), R);
  EXPECT_EQ(est.v_WI(), v);
  EXPECT_EQ(est.p_WI(), pos);
  EXPECT_TRUE(est.Tick(good).healthy);
}

TEST(StateEstimatorTest, RejectedSamplesTimeIsCarriedToTheNextOne) {
  // A rejected sample's interval is not lost: NaN then dt gives the state
  // that one sample after 2 dt gives.
  const EstimatorParams p = Params();
  EstimatorInput in = StandingInput();
  in.accel_I += Vector3d(0.3, -0.2, 0.1);  // something to integrate
  StateEstimator a(Model(), p), b(Model(), p);
  a.Tick(in);
  b.Tick(in);
  EstimatorInput nan = in;
  nan.gyro_I.y() = std::numeric_limits<double>::quiet_NaN();
  a.Tick(nan);
  a.Tick(in);
  EstimatorInput twice = in;
  twice.dt_s = 2 * kDt;
  b.Tick(twice);
  EXPECT_TRUE(a.v_WI().isApprox(b.v_WI(), 1e-14));
  EXPECT_TRUE(a.p_WI().isApprox(b.p_WI(), 1e-14));
  EXPECT_TRUE(a.covariance().isApprox(b.covariance(), 1e-14));
  EXPECT_GT((a.v_WI()).norm(), 1e-6);
}

TEST(StateEstimatorTest, LiftOffAndTouchDownRestartTheFootFromTheKinematics) {
  const EstimatorParams p = Params();
  StateEstimator est(Model(), p);
  EstimatorInput in = StandingInput();
  for (int k = 0; k < 100; ++k) est.Tick(in);
  const double var_before = est.covariance()(FootBlock(Foot::kRight), FootBlock(Foot::kRight));
  in.ankle_wrench[1](5) = 0;
  for (int k = 0; k < 200; ++k) ASSERT_TRUE(est.Tick(in).healthy);
  EXPECT_FALSE(est.output().contact[1]);
  EXPECT_EQ(est.output().nis[1], 0);
  in.ankle_wrench[1](5) = kLoad;
  est.Tick(in);
  EXPECT_TRUE(est.output().contact[1]);
  // The new point is p + R p_IA and its block is the position's plus the
  // kinematics' noise: at least the position's variance.
  const Eigen::Isometry3d X_IB = est.X_BI().inverse();
  LegKinematics leg;
  ComputeLegKinematics(Model(), Foot::kRight, in.joint_position, &leg);
  const Vector3d expected = est.p_WI() + est.R_WI() * (X_IB * leg.X_BA.translation());
  EXPECT_LT((est.p_WA(Foot::kRight) - expected).norm(), 1e-12);
  const int b = FootBlock(Foot::kRight);
  EXPECT_GE(est.covariance()(b, b), est.covariance()(kPos, kPos));
  EXPECT_GT(est.covariance()(b, b), var_before);
  // The next sample updates the new point: its variance falls.
  const double var_new = est.covariance()(b, b);
  est.Tick(in);
  EXPECT_LT(est.covariance()(b, b), var_new);
}

TEST(StateEstimatorTest, AStepElsewhereKeepsTheBaseExactAndAnchorsTheNewFoothold) {
  // Ideal sensors, the base swaying; the right foot lifts, its joints swing
  // freely, and it comes down 6 cm forward and 2 cm outward.
  const EstimatorParams p = Params();
  Trajectory traj(p, 0.5);
  StateEstimator est(Model(), p);
  Sample s = traj.At(0);
  est.Reset(s.p_WB, Eigen::Quaterniond(s.R_WB), s.v_WB, s.w_W);
  Eigen::Isometry3d X_WA_new = traj.X_WA(Foot::kRight);
  X_WA_new.translation() += Vector3d(0.06, -0.02, 0);
  double max_rot = 0, max_pos = 0, max_vel = 0;
  for (int k = 0; k <= 1500; ++k) {
    const double t = k * kDt;
    const bool swing = t >= 0.4 && t < 0.8;
    if (k == 800) traj.SetFoot(Foot::kRight, X_WA_new);
    s = traj.At(t);
    if (swing) {
      // Any joint motion in the air: the knee and hip pitch wave.
      s.in.joint_position(9) += 0.3 * std::sin(M_PI * (t - 0.4) / 0.4);
      s.in.joint_position(8) -= 0.2 * std::sin(M_PI * (t - 0.4) / 0.4);
      s.in.ankle_wrench[1](5) = 5;
    }
    const EstimatorOutput& out = est.Tick(s.in);
    ASSERT_TRUE(out.healthy) << k;
    EXPECT_EQ(out.contact[1], !swing) << k;
    max_rot = std::max(max_rot, RotationError(BaseRotation(out), s.R_WB));
    max_pos = std::max(max_pos, (out.base_q.head<3>() - s.p_WB).norm());
    max_vel = std::max(max_vel, (out.base_v.head<3>() - s.v_WB).norm());
  }
  EXPECT_LT(max_rot, 1e-6);
  EXPECT_LT(max_pos, 1e-6);
  EXPECT_LT(max_vel, 2e-6);
  EXPECT_LT((est.p_WA(Foot::kRight) - X_WA_new.translation()).norm(), 1e-6);
  EXPECT_LT((est.p_WA(Foot::kLeft) - traj.X_WA(Foot::kLeft).translation()).norm(), 1e-6);
}

TEST(StateEstimatorTest, AnInnovationBeyondTheGateIsNotApplied) {
  const EstimatorParams p = Params();
  StateEstimator est(Model(), p);
  EstimatorInput in = StandingInput();
  for (int k = 0; k < 100; ++k) est.Tick(in);
  const Vector3d p_before = est.p_WI();
  // A knee reading 0.2 rad off moves the left ankle by centimetres: a jump,
  // not slip noise.
  in.joint_position(3) += 0.2;
  const EstimatorOutput& out = est.Tick(in);
  EXPECT_GT(out.nis[0], p.nis_gate);
  EXPECT_TRUE(out.faults & kEstimatorInnovationGated);
  EXPECT_EQ(out.gated_updates, 1);
  EXPECT_LT((est.p_WI() - p_before).norm(), 1e-6);
  // The point restarted where the kinematics now puts it, so the foot is
  // tracked again from the next sample (a foot that slid and stopped).
  LegKinematics leg;
  ComputeLegKinematics(Model(), Foot::kLeft, in.joint_position, &leg);
  const Vector3d p_WA = est.p_WI() + est.R_WI() * (est.X_BI().inverse() * leg.X_BA.translation());
  EXPECT_LT((est.p_WA(Foot::kLeft) - p_WA).norm(), 1e-12);
  EXPECT_TRUE(est.Tick(in).healthy);
  EXPECT_LT(est.output().nis[0], 1.0);
  EXPECT_EQ(est.output().gated_updates, 1);
}

TEST(StateEstimatorTest, NoContactForLongIsUnhealthy) {
  EstimatorParams p = Params();
  p.max_no_contact_s = 0.05;
  StateEstimator est(Model(), p);
  EstimatorInput in = StandingInput();
  est.Tick(in);
  in.ankle_wrench[0](5) = in.ankle_wrench[1](5) = 0;
  for (int k = 0; k < 45; ++k) EXPECT_TRUE(est.Tick(in).healthy) << k;
  for (int k = 0; k < 10; ++k) est.Tick(in);
  EXPECT_FALSE(est.output().healthy);
  EXPECT_TRUE(est.output().faults & kEstimatorNoContact);
}

/// Standing samples that differ from one to the next in every reading, as
/// a real sensor's noise makes them: tiny offsets the filter does not mind.
EstimatorInput Wobbled(const EstimatorInput& in, int k) {
  EstimatorInput out = in;
  const double e = 1e-9 * static_cast<double>(1 + k % 7);
  out.gyro_I.array() += e;
  out.accel_I.array() += e;
  for (Vector6d& w : out.ankle_wrench) w.array() += 1e3 * e;
  return out;
}

TEST(StateEstimatorTest, NanReadingsAreRefusedAndCountedPerSensorAndNeverReachTheFilter) {
  const EstimatorParams p = Params();
  StateEstimator est(Model(), p);
  const EstimatorInput good = StandingInput();
  for (int k = 0; k < 50; ++k) est.Tick(good);
  ASSERT_TRUE(est.output().healthy);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // The IMU's and the encoders' readings take the sample with them.
  std::vector<std::pair<Sensor, EstimatorInput>> whole;
  for (Sensor s : {Sensor::kGyro, Sensor::kAccelerometer, Sensor::kEncoders}) {
    EstimatorInput in = good;
    if (s == Sensor::kGyro) in.gyro_I.z() = nan;
    if (s == Sensor::kAccelerometer) in.accel_I.y() = nan;
    if (s == Sensor::kEncoders) in.joint_position(5) = nan;
    whole.emplace_back(s, in);
  }
  const Matrix3d R = est.R_WI();
  const Vector3d v = est.v_WI();
  for (const auto& [sensor, in] : whole) {
    const EstimatorOutput& out = est.Tick(in);
    EXPECT_EQ(out.bad_sensors, 1u << index(sensor)) << SensorName(sensor);
    EXPECT_EQ(out.sensor_faults[index(sensor)].invalid, 1) << SensorName(sensor);
    EXPECT_TRUE(out.faults & kEstimatorSensorFault);
    EXPECT_TRUE(out.faults & kEstimatorInputRejected);
    EXPECT_TRUE(out.base_q.allFinite() && out.base_v.allFinite());
  }
  EXPECT_EQ(est.R_WI(), R);
  EXPECT_EQ(est.v_WI(), v);
  EXPECT_EQ(est.output().rejected_inputs, 3);
  // A NaN ankle wrench takes only its foot out of the update: the sample
  // is used, the left foot has no innovation, the right foot still has one.
  EstimatorInput ft = good;
  ft.ankle_wrench[0](3) = nan;
  const EstimatorOutput& out = est.Tick(ft);
  EXPECT_EQ(out.bad_sensors, 1u << index(Sensor::kForceTorqueLeft));
  EXPECT_EQ(out.sensor_faults[index(Sensor::kForceTorqueLeft)].invalid, 1);
  EXPECT_EQ(out.rejected_inputs, 3);
  EXPECT_EQ(out.nis[0], 0);
  EXPECT_TRUE(out.contact[0]);  // held while its sensor is out
  EXPECT_TRUE(out.covariance_diagonal.allFinite());
  EXPECT_EQ(out.faults, static_cast<std::uint32_t>(kEstimatorSensorFault));
  // Back: both feet again, healthy; the counts stay.
  EXPECT_TRUE(est.Tick(good).healthy);
  for (Sensor s :
       {Sensor::kGyro, Sensor::kAccelerometer, Sensor::kEncoders, Sensor::kForceTorqueLeft}) {
    EXPECT_EQ(est.output().sensor_faults[index(s)].invalid, 1) << SensorName(s);
  }
  EXPECT_EQ(est.output().sensor_faults[index(Sensor::kForceTorqueRight)].invalid, 0);
}

TEST(StateEstimatorTest, FrozenGyroIsCaughtAfterFrozenSamplesAndMakesTheEstimateUnusable) {
  EstimatorParams p = Params();
  p.frozen_samples = 10;
  p.max_rejected_s = 0.02;
  StateEstimator est(Model(), p);
  const EstimatorInput standing = StandingInput();
  for (int k = 0; k < 50; ++k) ASSERT_TRUE(est.Tick(Wobbled(standing, k)).healthy) << k;
  // From sample 50 on, the gyro repeats its reading of sample 49.
  const Vector3d stuck = Wobbled(standing, 49).gyro_I;
  int first_frozen = -1, first_lost = -1;
  for (int k = 50; k < 100; ++k) {
    EstimatorInput in = Wobbled(standing, k);
    in.gyro_I = stuck;
    const EstimatorOutput& out = est.Tick(in);
    if (first_frozen < 0 && (out.bad_sensors & (1u << index(Sensor::kGyro)))) first_frozen = k;
    if (first_lost < 0 && (out.faults & kEstimatorInputLost)) first_lost = k;
  }
  // Sample 49 and the nine after it are ten identical readings: the tenth,
  // sample 58, is the first refused.
  EXPECT_EQ(first_frozen, 58);
  EXPECT_EQ(est.output().sensor_faults[index(Sensor::kGyro)].frozen, 100 - 58);
  EXPECT_EQ(est.output().sensor_faults[index(Sensor::kGyro)].invalid, 0);
  // Rejected for longer than 20 ms: the 21st rejected sample.
  EXPECT_EQ(first_lost, 58 + 20);
  // The gyro reads again: the estimate stays unusable until a Reset.
  for (int k = 100; k < 110; ++k) est.Tick(Wobbled(standing, k));
  EXPECT_TRUE(est.output().faults & kEstimatorInputLost);
  EXPECT_EQ(est.output().bad_sensors, 0u);
  est.Reset(Vector3d(0, 0, 0.85), Eigen::Quaterniond::Identity(), Vector3d::Zero());
  EXPECT_FALSE(est.output().faults & kEstimatorInputLost);
}

TEST(StateEstimatorTest, FrozenForceTorqueTakesItsFootOutAndTheOtherFootCarries) {
  EstimatorParams p = Params();
  p.frozen_samples = 5;
  p.max_no_contact_s = 0.05;
  StateEstimator est(Model(), p);
  const EstimatorInput standing = StandingInput();
  for (int k = 0; k < 50; ++k) ASSERT_TRUE(est.Tick(Wobbled(standing, k)).healthy) << k;
  const Vector6d stuck = Wobbled(standing, 49).ankle_wrench[1];
  const int b = FootBlock(Foot::kRight);
  double var_at_refusal = 0;
  for (int k = 50; k < 150; ++k) {
    EstimatorInput in = Wobbled(standing, k);
    in.ankle_wrench[1] = stuck;
    const EstimatorOutput& out = est.Tick(in);
    const bool refused = k >= 53;  // samples 49..53 are five identical readings
    EXPECT_EQ((out.bad_sensors & (1u << index(Sensor::kForceTorqueRight))) != 0, refused) << k;
    if (refused) {
      EXPECT_EQ(out.nis[1], 0) << k;
    }
    if (k == 53) var_at_refusal = est.covariance()(b, b);
    // The left foot carries the estimate: usable, only the sensor bit.
    EXPECT_EQ(out.faults & ~static_cast<std::uint32_t>(kEstimatorSensorFault), 0u) << k;
  }
  EXPECT_EQ(est.output().sensor_faults[index(Sensor::kForceTorqueRight)].frozen, 150 - 53);
  // Not updated: the right ankle point's variance grows by the slip noise alone.
  EXPECT_GT(est.covariance()(b, b),
            var_at_refusal + 90 * kDt * std::pow(p.foot_velocity_noise_density, 2));
  // Both feet frozen: no foot is known to be in contact, and after
  // max_no_contact_s the estimate is unusable.
  const Vector6d stuck_left = Wobbled(standing, 149).ankle_wrench[0];
  for (int k = 150; k < 260; ++k) {
    EstimatorInput in = Wobbled(standing, k);
    in.ankle_wrench = {stuck_left, stuck};
    est.Tick(in);
  }
  EXPECT_TRUE(est.output().faults & kEstimatorNoContact);
}

TEST(StateEstimatorTest, SaturatedAccelerometerIsRefusedCountedAndTimesOut) {
  EstimatorParams p = Params();
  p.max_rejected_s = 0.005;
  StateEstimator est(Model(), p);
  EstimatorInput in = StandingInput();
  for (int k = 0; k < 50; ++k) est.Tick(in);
  ASSERT_TRUE(est.output().healthy);
  // One axis at its full scale: refused, though the norm is below the
  // accepted range only just (156.9 < 160).
  in.accel_I << 0, 0, p.accelerometer_full_scale_m_s2;
  for (int k = 0; k < 5; ++k) {
    const EstimatorOutput& out = est.Tick(in);
    EXPECT_EQ(out.bad_sensors, 1u << index(Sensor::kAccelerometer));
    EXPECT_FALSE(out.faults & kEstimatorInputLost) << k;
  }
  EXPECT_TRUE(est.Tick(in).faults & kEstimatorInputLost);  // the 6th: over 5 ms
  EXPECT_EQ(est.output().sensor_faults[index(Sensor::kAccelerometer)].saturated, 6);
  // Just below full scale on every axis is a reading, though an
  // implausible one (its norm beyond 160 m/s^2): counted as invalid.
  in.accel_I.setConstant(p.accelerometer_full_scale_m_s2 - 1);
  est.Tick(in);
  EXPECT_EQ(est.output().sensor_faults[index(Sensor::kAccelerometer)].invalid, 1);
  // Every axis at full scale, as a clipped reading is: saturated, though
  // its norm is beyond the range too.
  in.accel_I.setConstant(-p.accelerometer_full_scale_m_s2);
  est.Tick(in);
  EXPECT_EQ(est.output().sensor_faults[index(Sensor::kAccelerometer)].saturated, 7);
  EXPECT_EQ(est.output().sensor_faults[index(Sensor::kAccelerometer)].invalid, 1);
  // Each sensor's own full scale: a gyro axis, an ankle force, a joint rate.
  StateEstimator other(Model(), p);
  EstimatorInput s = StandingInput();
  other.Tick(s);
  s.gyro_I.x() = -p.gyro_full_scale_rad_s;
  s.ankle_wrench[0](4) = p.force_full_scale_n;
  s.joint_velocity(2) = p.joint_rate_full_scale_rad_s;
  const EstimatorOutput& out = other.Tick(s);
  for (Sensor sensor : {Sensor::kGyro, Sensor::kForceTorqueLeft, Sensor::kEncoders}) {
    EXPECT_EQ(out.sensor_faults[index(sensor)].saturated, 1) << SensorName(sensor);
  }
  EXPECT_EQ(out.sensor_faults[index(Sensor::kForceTorqueRight)].saturated, 0);
}

TEST(StateEstimatorTest, CovarianceCheckFlagsAVelocityLessCertainThanItsLimit) {
  EstimatorParams p = Params();
  p.initial_velocity_std_m_s = 0.05;
  p.max_velocity_std_m_s = 0.04;
  StateEstimator est(Model(), p);
  const EstimatorInput in = StandingInput();
  est.Reset(Vector3d(0, 0, 0.85), Eigen::Quaterniond::Identity(), Vector3d::Zero());
  est.Tick(in);
  // Right after the start the velocity is known to 0.05 m/s only.
  EXPECT_TRUE(est.output().faults & kEstimatorUncertain);
  EXPECT_GT(est.output().covariance_diagonal(kVel), 0.04 * 0.04);
  // The kinematics of the feet in contact pins it down within a few samples.
  int cleared = -1;
  for (int k = 0; k < 100 && cleared < 0; ++k) {
    if (!(est.Tick(in).faults & kEstimatorUncertain)) cleared = k;
  }
  EXPECT_GE(cleared, 0);
  EXPECT_LE(est.output().covariance_diagonal.segment<3>(kVel).maxCoeff(), 0.04 * 0.04);
  // Both ankle sensors out (NaN) for long: no update, and the tilt's
  // variance, with a limit just above it, grows past it.
  EstimatorParams q = Params();
  StateEstimator drift(Model(), q);
  for (int k = 0; k < 200; ++k) drift.Tick(in);
  const double rp = std::sqrt(drift.covariance()(kRot, kRot));
  EstimatorParams tight = Params();
  tight.max_roll_pitch_std_rad = 1.2 * rp;
  StateEstimator est2(Model(), tight);
  for (int k = 0; k < 200; ++k) est2.Tick(in);
  ASSERT_FALSE(est2.output().faults & kEstimatorUncertain);
  EstimatorInput blind = in;
  blind.ankle_wrench[0](5) = blind.ankle_wrench[1](5) = std::numeric_limits<double>::quiet_NaN();
  int flagged = -1;
  for (int k = 0; k < 20000 && flagged < 0; ++k) {
    if (est2.Tick(blind).faults & kEstimatorUncertain) flagged = k;
  }
  EXPECT_GT(flagged, 0);
}

TEST(StateEstimatorTest, InnovationCheckFlagsKinematicsThatKeepDisagreeing) {
  EstimatorParams p = Params();
  p.max_consecutive_gated = 10;
  StateEstimator est(Model(), p);
  EstimatorInput in = StandingInput();
  for (int k = 0; k < 100; ++k) est.Tick(in);
  ASSERT_TRUE(est.output().healthy);
  // A knee encoder that jumps by 0.2 rad every sample (within its range,
  // finite, never repeating): every left-foot update is gated.
  const double knee = in.joint_position(3);
  for (int k = 0; k < 12; ++k) {
    in.joint_position(3) = knee + (k % 2 == 0 ? 0.2 : 0.0);
    const EstimatorOutput& out = est.Tick(in);
    EXPECT_TRUE(out.faults & kEstimatorInnovationGated) << k;
    EXPECT_EQ((out.faults & kEstimatorInconsistent) != 0, k >= 9) << k;
  }
  // It settles: the next update passes and the flag goes.
  in.joint_position(3) = knee;
  est.Tick(in);
  est.Tick(in);
  EXPECT_FALSE(est.output().faults & kEstimatorInconsistent);
  EXPECT_EQ(est.output().sensor_faults[index(Sensor::kEncoders)].invalid, 0);
}

TEST(StateEstimatorTest, FaultNamesFollowTheBits) {
  EXPECT_EQ(EstimatorFaultNames(0), std::vector<std::string>{});
  EXPECT_EQ(EstimatorFaultNames(kEstimatorInputLost | kEstimatorNotInitialized),
            (std::vector<std::string>{"not_initialized", "input_lost"}));
  EXPECT_EQ(EstimatorFaultNames(kEstimatorInconsistent), std::vector<std::string>{"inconsistent"});
}

TEST(StateEstimatorTest, TickAllocatesNothing) {
  const EstimatorParams p = Params();
  StateEstimator est(Model(), p);
  EstimatorInput in = StandingInput();
  est.Tick(in);
  est.Tick(in);
  EstimatorInput nan = in;
  nan.accel_I.x() = std::numeric_limits<double>::quiet_NaN();
  mbc::testing::AllocationCounter counter;
  est.Tick(in);  // both feet
  in.ankle_wrench[0](5) = 0;
  est.Tick(in);  // one foot
  in.ankle_wrench[0](5) = kLoad;
  est.Tick(in);   // touch-down
  est.Tick(nan);  // rejected
  EstimatorInput ft = in;
  ft.ankle_wrench[1](0) = std::numeric_limits<double>::quiet_NaN();
  est.Tick(ft);  // one foot out
  est.Tick(in);
  EXPECT_EQ(counter.count(), 0);
  EXPECT_TRUE(est.output().healthy);
}

TEST(StateEstimatorTest, TickOnAMovingSupportAllocatesNothing) {
  const EstimatorParams p = Params();
  StateEstimator est(Model(), p, PlateMotion(Vector3d::UnitZ()));
  EstimatorInput in = StandingInput();
  mbc::testing::AllocationCounter counter;
  est.Tick(in);  // the start on the support
  in.time_s += kDt;
  est.Tick(in);  // the feet carried by it
  EXPECT_EQ(counter.count(), 0);
  EXPECT_TRUE(est.initialized());
}

TEST(StateEstimatorTest, SupportMotionTextIsReadExactlyAndBadTextSaysWhy) {
  Foot foot{};
  SupportTranslation term;
  std::string error;
  ASSERT_TRUE(ParseSupportTranslation("right:0.98480775301220802,0,-0.17364817766693033,0.5,5,90",
                                      &foot, &term, &error))
      << error;
  EXPECT_EQ(foot, Foot::kRight);
  EXPECT_EQ(term.axis_W, Vector3d(0.98480775301220802, 0, -0.17364817766693033));  // kept as given
  EXPECT_EQ(term.amplitude_m, 0.5);
  EXPECT_EQ(term.period_s, 5.0);
  EXPECT_EQ(term.phase_deg, 90.0);
  ASSERT_TRUE(ParseSupportTranslation("left:2,0,0,0.1,1,0", &foot, &term, &error));
  EXPECT_EQ(foot, Foot::kLeft);
  EXPECT_EQ(term.axis_W, Vector3d::UnitX());  // normalised
  for (const char* bad :
       {"middle:1,0,0,0.1,1,0", "1,0,0,0.1,1,0", "left:1,0,0,0.1,1", "left:1,0,0,0.1,1,0,7",
        "left:0,0,0,0.1,1,0", "left:1,0,0,0.1,0,0", "left:1,0,0,nan,1,0", "left:1,0,x,0.1,1,0"}) {
    error.clear();
    EXPECT_FALSE(ParseSupportTranslation(bad, &foot, &term, &error)) << bad;
    EXPECT_NE(error.find(bad), std::string::npos) << error;
  }
  Vector3d n;
  ASSERT_TRUE(ParseSupportNormal("left:0,0,2", &foot, &n, &error));
  EXPECT_EQ(n, Vector3d::UnitZ());
  for (const char* bad : {"left:0,0,0", "left:0,1", "up:0,0,1", "left:0,0,1,"}) {
    EXPECT_FALSE(ParseSupportNormal(bad, &foot, &n, &error)) << bad;
  }
  // A moving support without its normal, or a term that is no motion, is
  // refused when the estimator is made.
  SupportMotion m;
  m.terms[0].push_back({Vector3d::UnitX(), 0.1, 1.0, 0.0});
  EXPECT_THROW(StateEstimator(Model(), Params(), m), EstimatorParamsError);
  m.described[0] = true;
  m.terms[0][0].period_s = 0;
  EXPECT_THROW(StateEstimator(Model(), Params(), m), EstimatorParamsError);
}

}  // namespace
}  // namespace mbc
