#include "mbc/estimator/estimator.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

#include "mbc/controller/se3.h"

namespace mbc {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using namespace est;

/// Exp of so(3) and the SO(3) integrals of Hartley et al. (2020), after
/// Barrau: Gamma0 = Exp(phi), Gamma1 = sum_n [phi]x^n / (n+1)! (the left
/// Jacobian J_l), Gamma2 = sum_n [phi]x^n / (n+2)!. For a body turning at a
/// constant rate w and accelerating at a constant a (body axes) over dt, with
/// phi = w dt: R(dt) = R Gamma0, v(dt) = v + R Gamma1 a dt + g dt,
/// p(dt) = p + v dt + R Gamma2 a dt^2 + g dt^2 / 2.
struct SO3Integrals {
  Matrix3d G0, G1, G2;
};

void ComputeSO3Integrals(const Vector3d& phi, SO3Integrals* g) {
  const double t2 = phi.squaredNorm();
  const double t = std::sqrt(t2);
  const Matrix3d K = Skew(phi);
  const Matrix3d K2 = K * K;
  double a0, b0, a1, b1, a2, b2;  // Gamma_i = c I + a_i K + b_i K^2
  if (t < 1e-4) {
    // Taylor series to the order below double precision at this angle.
    a0 = 1 - t2 / 6;
    b0 = 0.5 - t2 / 24;
    a1 = 0.5 - t2 / 24;
    b1 = 1.0 / 6 - t2 / 120;
    a2 = 1.0 / 6 - t2 / 120;
    b2 = 1.0 / 24 - t2 / 720;
  } else {
    const double s = std::sin(t), c = std::cos(t);
    a0 = s / t;
    b0 = (1 - c) / t2;
    a1 = (1 - c) / t2;
    b1 = (t - s) / (t2 * t);
    a2 = (t - s) / (t2 * t);
    b2 = (t2 + 2 * c - 2) / (2 * t2 * t2);
  }
  g->G0 = Matrix3d::Identity() + a0 * K + b0 * K2;
  g->G1 = Matrix3d::Identity() + a1 * K + b1 * K2;
  g->G2 = 0.5 * Matrix3d::Identity() + a2 * K + b2 * K2;
}

/// Diagonal of the covariance of e_x + L e_R, from the blocks of P at x and R.
Vector3d MappedVariance(const EstimatorCovariance& P, int x, const Matrix3d& L) {
  const Matrix3d C = P.block<3, 3>(x, x) + L * P.block<3, 3>(kRot, x) +
                     P.block<3, 3>(x, kRot) * L.transpose() +
                     L * P.block<3, 3>(kRot, kRot) * L.transpose();
  return C.diagonal();
}

Matrix3d RotationFromRpy(const Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace

void SupportMotion::Evaluate(Foot f, double t, Vector3d* p, Vector3d* v, Vector3d* a) const {
  p->setZero();
  v->setZero();
  a->setZero();
  for (const SupportTranslation& term : terms[index(f)]) {
    const double w = 2.0 * M_PI / term.period_s;
    const double x = w * t + term.phase_deg * (M_PI / 180.0);
    const double s = std::sin(x), c = std::cos(x);
    *p += term.amplitude_m * s * term.axis_W;
    *v += term.amplitude_m * w * c * term.axis_W;
    *a -= term.amplitude_m * w * w * s * term.axis_W;
  }
}

namespace {

/// "FOOT:X1,...,Xn" with FOOT left or right and n finite numbers; on error
/// says why (naming `what`, the numbers' names).
bool ParseFootNumbers(const std::string& text, int n, const char* what, Foot* foot, double* x,
                      std::string* error) {
  const std::size_t colon = text.find(':');
  const std::string side = text.substr(0, colon);
  if (colon == std::string::npos || (side != "left" && side != "right")) {
    *error = "'" + text + "': must start with left: or right:";
    return false;
  }
  const char* p = text.c_str() + colon + 1;
  for (int i = 0; i < n; ++i) {
    char* end = nullptr;
    errno = 0;
    x[i] = std::strtod(p, &end);
    const char want = i < n - 1 ? ',' : '\0';
    if (end == p || errno != 0 || *end != want || !std::isfinite(x[i])) {
      *error = "'" + text + "': needs " + std::to_string(n) + " numbers " + what;
      return false;
    }
    p = end + 1;
  }
  *foot = side == "left" ? Foot::kLeft : Foot::kRight;
  return true;
}

/// A direction given as text: nonzero, and kept bit for bit when it is a
/// unit vector already (the launcher passes one), else normalised.
bool UnitDirection(const Vector3d& v, const std::string& text, const char* name, Vector3d* out,
                   std::string* error) {
  if (!(v.norm() > 1e-9)) {
    *error = "'" + text + "': the " + name + " is zero";
    return false;
  }
  *out = std::abs(v.norm() - 1.0) <= 1e-12 ? v : v.normalized();
  return true;
}

}  // namespace

bool ParseSupportTranslation(const std::string& text, Foot* foot, SupportTranslation* term,
                             std::string* error) {
  double x[6];
  if (!ParseFootNumbers(text, 6, "AX,AY,AZ,AMPLITUDE_M,PERIOD_S,PHASE_DEG", foot, x, error) ||
      !UnitDirection(Vector3d(x[0], x[1], x[2]), text, "axis", &term->axis_W, error)) {
    return false;
  }
  if (!(x[4] > 0)) {
    *error = "'" + text + "': the period must be positive";
    return false;
  }
  term->amplitude_m = x[3];
  term->period_s = x[4];
  term->phase_deg = x[5];
  return true;
}

bool ParseSupportNormal(const std::string& text, Foot* foot, Vector3d* normal_W,
                        std::string* error) {
  double x[3];
  return ParseFootNumbers(text, 3, "NX,NY,NZ", foot, x, error) &&
         UnitDirection(Vector3d(x[0], x[1], x[2]), text, "normal", normal_W, error);
}

StateEstimator::StateEstimator(const RobotModel& model, const EstimatorParams& params)
    : StateEstimator(model, params, SupportMotion()) {}

StateEstimator::StateEstimator(const RobotModel& model, const EstimatorParams& params,
                               const SupportMotion& support)
    : model_(model), params_(params), support_(support), gravity_(model.gravity()) {
  for (Foot f : kFeet) {
    const Vector3d& n = support_.normal_W[index(f)];
    if (support_.described[index(f)] && (!n.allFinite() || std::abs(n.norm() - 1.0) > 1e-9)) {
      throw EstimatorParamsError("estimator: support motion: a normal must be a unit vector");
    }
    if (!support_.terms[index(f)].empty() && !support_.described[index(f)]) {
      throw EstimatorParamsError(
          "estimator: support motion: a moving support needs its normal (--support-normal)");
    }
  }
  for (const std::vector<SupportTranslation>& terms : support_.terms) {
    for (const SupportTranslation& term : terms) {
      if (!(term.period_s > 0) || !std::isfinite(term.amplitude_m) ||
          !std::isfinite(term.phase_deg) || !term.axis_W.allFinite() ||
          std::abs(term.axis_W.norm() - 1.0) > 1e-9) {
        throw EstimatorParamsError(
            "estimator: support motion: a term needs a unit axis, a finite amplitude and phase "
            "and a positive period");
      }
    }
  }
  // The robot file's IMU, when it names one, replaces the parameters'.
  if (const std::optional<models::ImuSpec>& imu = model.imu()) {
    params_.imu_link = imu->link;
    params_.imu_xyz_m = Vector3d(imu->xyz[0], imu->xyz[1], imu->xyz[2]);
    params_.imu_rpy_rad = Vector3d(imu->rpy[0], imu->rpy[1], imu->rpy[2]);
  }
  const std::string& imu_link = params_.imu_link;
  const int frame = model.FindFrame(imu_link);
  if (frame < 0) {
    throw EstimatorParamsError("estimator: imu.link: " + imu_link + ": no such link in " +
                               model.urdf_path());
  }
  if (model.frames()[frame].body != 0) {
    throw EstimatorParamsError("estimator: imu.link: " + imu_link +
                               ": not welded to the floating base " + model.body(0).name);
  }
  if (!(params.contact_off_n < params.contact_on_n)) {
    throw EstimatorParamsError("estimator: contact.off_threshold_n must be below on_threshold_n");
  }
  Eigen::Isometry3d X_LI = Eigen::Isometry3d::Identity();
  X_LI.linear() = RotationFromRpy(params_.imu_rpy_rad);
  X_LI.translation() = params_.imu_xyz_m;
  X_BI_ = model.frames()[frame].X_BF * X_LI;
  for (Vector6d& r : last_reading_) r.setZero();
  out_.faults = kEstimatorNotInitialized;
}

void StateEstimator::Reset(const Eigen::Vector3d& p_WB, const Eigen::Quaterniond& quat_WB,
                           const Eigen::Vector3d& v_WB, const Eigen::Vector3d& w_WB) {
  const Matrix3d R_WB = quat_WB.normalized().toRotationMatrix();
  const Vector3d r_W = R_WB * X_BI_.translation();  // base origin to IMU origin
  R_ = R_WB * X_BI_.linear();
  p_ = p_WB + r_W;
  v_ = v_WB + w_WB.cross(r_W);
  bg_.setZero();
  ba_.setZero();
  P_.setZero();
  P_.block<3, 3>(kRot, kRot).diagonal() << std::pow(params_.initial_roll_pitch_std_rad, 2),
      std::pow(params_.initial_roll_pitch_std_rad, 2), std::pow(params_.initial_yaw_std_rad, 2);
  P_.block<3, 3>(kVel, kVel).diagonal().setConstant(std::pow(params_.initial_velocity_std_m_s, 2));
  P_.block<3, 3>(kPos, kPos).diagonal().setConstant(std::pow(params_.initial_position_std_m, 2));
  for (Foot f : kFeet) {
    // Until a foot joins, its block is the position's, as AddFoot would make it.
    d_[index(f)] = p_;
    P_.block<3, 3>(FootBlock(f), FootBlock(f)) = P_.block<3, 3>(kPos, kPos);
    foot_in_filter_[index(f)] = false;
  }
  P_.block<3, 3>(kGyroBias, kGyroBias)
      .diagonal()
      .setConstant(std::pow(params_.initial_gyro_bias_std_rad_s, 2));
  P_.block<3, 3>(kAccelBias, kAccelBias)
      .diagonal()
      .setConstant(std::pow(params_.initial_accelerometer_bias_std_m_s2, 2));
  initialized_ = true;
  reset_pending_ = true;
  settled_ = true;  // a known state; the quiet start clears it
  no_contact_s_ = 0;
  rejected_s_ = 0;
  gated_in_row_ = {0, 0};
  out_.faults &= ~(kEstimatorNotInitialized | kEstimatorCovarianceInvalid | kEstimatorInputLost);
}

const char* SensorName(Sensor s) {
  switch (s) {
    case Sensor::kGyro:
      return "gyro";
    case Sensor::kAccelerometer:
      return "accelerometer";
    case Sensor::kEncoders:
      return "encoders";
    case Sensor::kForceTorqueLeft:
      return "ft_left";
    case Sensor::kForceTorqueRight:
      return "ft_right";
  }
  return "?";
}

std::vector<std::string> EstimatorFaultNames(std::uint32_t faults) {
  static const char* const kNames[] = {
      "not_initialized", "input_rejected", "innovation_gated", "no_contact", "covariance_invalid",
      "settling",        "sensor_fault",   "input_lost",       "uncertain",  "inconsistent"};
  std::vector<std::string> names;
  for (std::size_t i = 0; i < sizeof(kNames) / sizeof(kNames[0]); ++i) {
    if ((faults & (1u << i)) != 0) names.emplace_back(kNames[i]);
  }
  return names;
}

bool StateEstimator::DtValid(const EstimatorInput& in) const {
  // (The time only matters on moving supports, but a sample without one is
  // no sample.)
  return std::isfinite(in.dt_s) && in.dt_s > 0 && in.dt_s <= params_.max_dt_s &&
         std::isfinite(in.time_s);
}

int StateEstimator::Judge(Sensor s, const double* x, int n, double max_norm,
                          const double* full_scale) {
  double norm2 = 0;
  bool finite = true, saturated = false, zero = true, same = true;
  Vector6d& last = last_reading_[index(s)];
  for (int i = 0; i < n; ++i) {
    finite = finite && std::isfinite(x[i]);
    norm2 += x[i] * x[i];
    saturated = saturated || std::abs(x[i]) >= full_scale[i];
    zero = zero && x[i] == 0;
    // Bit-identical: -0.0 and 0.0 differ, NaN is never the same.
    same = same && std::memcmp(&x[i], &last(i), sizeof(double)) == 0;
    last(i) = x[i];
  }
  int& repeats = repeats_[index(s)];
  repeats = same ? repeats + 1 : 0;
  // An axis at full scale explains a norm beyond the range: saturated first.
  if (!finite) return 1;
  if (saturated) return 2;
  if (!(std::sqrt(norm2) <= max_norm)) return 1;
  if (params_.frozen_samples > 0 && !zero && repeats + 1 >= params_.frozen_samples) return 3;
  return 0;
}

void StateEstimator::CheckSensors(const EstimatorInput& in) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  out_.bad_sensors = 0;
  auto count = [this](Sensor s, int verdict) {
    if (verdict == 0) return;
    SensorFaultCounts& c = out_.sensor_faults[index(s)];
    ++(verdict == 1 ? c.invalid : verdict == 2 ? c.saturated : c.frozen);
    out_.bad_sensors |= 1u << index(s);
  };
  const double fs_gyro[3] = {params_.gyro_full_scale_rad_s, params_.gyro_full_scale_rad_s,
                             params_.gyro_full_scale_rad_s};
  count(Sensor::kGyro, Judge(Sensor::kGyro, in.gyro_I.data(), 3, params_.max_gyro_rad_s, fs_gyro));
  const double a = params_.accelerometer_full_scale_m_s2;
  const double fs_accel[3] = {a, a, a};
  count(Sensor::kAccelerometer, Judge(Sensor::kAccelerometer, in.accel_I.data(), 3,
                                      params_.max_specific_force_m_s2, fs_accel));
  // The encoders: not finite first, then at the end of the range; no frozen check.
  int encoders = 0;
  for (int j = 0; j < kNumJoints; ++j) {
    const double q = in.joint_position(j), qd = in.joint_velocity(j);
    if (!std::isfinite(q) || !std::isfinite(qd)) {
      encoders = 1;
      break;
    }
    if (std::abs(q) >= params_.encoder_full_scale_rad ||
        std::abs(qd) >= params_.joint_rate_full_scale_rad_s) {
      encoders = 2;
    }
  }
  count(Sensor::kEncoders, encoders);
  const double t = params_.torque_full_scale_nm, f = params_.force_full_scale_n;
  const double fs_wrench[6] = {t, t, t, f, f, f};
  for (Foot foot : kFeet) {
    const Sensor s = ForceTorqueSensor(foot);
    count(s, Judge(s, in.ankle_wrench[index(foot)].data(), 6, kInf, fs_wrench));
  }
}

void StateEstimator::UpdateContacts(const EstimatorInput& in, double dt) {
  // A Schmitt trigger per foot: on at >= on_n, off at <= off_n, each change
  // only after its condition has held for contact_dwell_s.
  for (Foot f : kFeet) {
    const int i = index(f);
    // A refused reading holds the foot's contact state; the foot is left
    // out of the update (usable_contact_, below) until its sensor reads again.
    if ((out_.bad_sensors & (1u << index(ForceTorqueSensor(f)))) != 0) {
      dwell_s_[i] = 0;
      continue;
    }
    const double fz = in.ankle_wrench[i](5);
    const bool wants_change =
        contact_[i] ? fz <= params_.contact_off_n : fz >= params_.contact_on_n;
    if (!wants_change) {
      dwell_s_[i] = 0;
      continue;
    }
    dwell_s_[i] += dt;
    if (dwell_s_[i] >= params_.contact_dwell_s) {
      contact_[i] = !contact_[i];
      dwell_s_[i] = 0;
    }
  }
  for (Foot f : kFeet) {
    const int i = index(f);
    usable_contact_[i] =
        contact_[i] && (out_.bad_sensors & (1u << index(ForceTorqueSensor(f)))) == 0;
  }
}

bool StateEstimator::SupportUnderContacts(double t, Vector3d* v, Vector3d* a) const {
  v->setZero();
  a->setZero();
  if (support_.still()) return false;
  int feet = 0;
  for (Foot f : kFeet) {
    if (!usable_contact_[index(f)]) continue;
    Vector3d p_f, v_f, a_f;
    support_.Evaluate(f, t, &p_f, &v_f, &a_f);
    *v += v_f;
    *a += a_f;
    ++feet;
  }
  if (feet == 0) return false;
  *v /= feet;
  *a /= feet;
  return true;
}

bool StateEstimator::StartOnSupport(const EstimatorInput& in) {
  // On moving supports the IMU is not quiet (the support accelerates, and a
  // robot only held in its posture rocks on it), so the tilt comes from the
  // feet instead: at the touch-down a foot stands flat on its support, whose
  // normal is known, so the sole's normal measured by the kinematics in IMU
  // axes, u, is that normal in world, n_W: R_WI u = n_W. R_WI = Q R0, with
  // R0 u = e_z at yaw initial_yaw_rad (as the quiet start's) and Q the
  // shortest turn of e_z onto n_W: the yaw is initial_yaw_rad on the
  // support (a ramp's slope, for a pitched plate, is under Q exactly).
  Vector3d u = Vector3d::Zero(), n_W = Vector3d::Zero();
  const Eigen::Isometry3d X_IB = X_BI_.inverse();
  for (Foot f : kFeet) {
    const int i = index(f);
    if (!usable_contact_[i] || !support_.described[i]) continue;
    const Matrix3d R_BS = legs_[i].X_BA.linear() * model_.foot(f).X_AS.linear();
    u += X_IB.linear() * R_BS.col(2);
    n_W += support_.normal_W[i];
  }
  if (!(u.norm() > 0.5)) return false;  // no described support in contact
  u.normalize();
  Vector3d v_S, a_S;
  SupportUnderContacts(in.time_s, &v_S, &a_S);
  const Matrix3d R_WI =
      Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), n_W.normalized()).toRotationMatrix() *
      TiltFromUp(u);
  StartAt(R_WI, v_S, params_.start_support_roll_pitch_std_rad);
  return true;
}

Matrix3d StateEstimator::TiltFromUp(const Vector3d& u) const {
  // u: the world's z in IMU axes, R_WI^T e_z = (-sin(pitch), cos(pitch)
  // sin(roll), cos(pitch) cos(roll)) for R_WI = Rz(yaw) Ry(pitch) Rx(roll).
  const double roll = std::atan2(u.y(), u.z());
  const double pitch = std::atan2(-u.x(), std::hypot(u.y(), u.z()));
  return RotationFromRpy(Vector3d(roll, pitch, params_.initial_yaw_rad));
}

void StateEstimator::StartAt(const Matrix3d& R_WI, const Vector3d& v_WB, double roll_pitch_std) {
  // The world origin at the mid-point of the sole centres in contact.
  const Eigen::Isometry3d X_IB = X_BI_.inverse();
  Vector3d mid_I = Vector3d::Zero();
  int feet = 0;
  for (Foot f : kFeet) {
    if (!usable_contact_[index(f)]) continue;
    mid_I += X_IB * (legs_[index(f)].X_BA * model_.foot(f).X_AS.translation());
    ++feet;
  }
  mid_I /= feet;
  const Matrix3d R_WB = R_WI * X_BI_.linear().transpose();
  const Vector3d p_WI = -R_WI * mid_I;
  Reset(p_WI - R_WB * X_BI_.translation(), Eigen::Quaterniond(R_WB), v_WB);
  P_(kRot, kRot) = P_(kRot + 1, kRot + 1) = std::pow(roll_pitch_std, 2);
  settled_ = !(params_.start_settled_roll_pitch_std_rad > 0) ||
             roll_pitch_std <= params_.start_settled_roll_pitch_std_rad;
}

bool StateEstimator::StartQuiet(const EstimatorInput& in, double dt) {
  if (!support_.still()) return StartOnSupport(in);
  // At rest on its support: a foot in contact, the specific force of
  // gravity's size and the rate small, for start_quiet_s on end. A landing or
  // a push is not quiet, so that its transient is not read as the tilt.
  const bool quiet = (usable_contact_[0] || usable_contact_[1]) &&
                     std::abs(in.accel_I.norm() - gravity_.norm()) <=
                         params_.start_max_specific_force_error_m_s2 &&
                     in.gyro_I.norm() <= params_.start_max_gyro_rad_s;
  if (!quiet) {
    quiet_s_ = 0;
    quiet_accel_sum_.setZero();
    quiet_samples_ = 0;
    return false;
  }
  quiet_s_ += dt;
  quiet_accel_sum_ += in.accel_I;
  ++quiet_samples_;
  // (The sum of the intervals, with a margin for its rounding.)
  if (quiet_s_ + 1e-9 < params_.start_quiet_s) return false;
  // At rest the specific force is gravity's opposite: its direction in IMU
  // axes is the world's z; the mean over the quiet samples averages the
  // accelerometer's noise.
  StartAt(TiltFromUp((quiet_accel_sum_ / quiet_samples_).normalized()), Vector3d::Zero(),
          params_.start_roll_pitch_std_rad);
  return true;
}

void StateEstimator::Propagate(const Vector3d& w_I, const Vector3d& a_I, double dt, double t) {
  // Covariance first, linearised at the prior state. The right-invariant
  // error of Hartley et al. (2020) with the biases appended obeys
  // d/dt xi = A xi + G w with (blocks R, v, p, d_l, d_r, b_g, b_a)
  //   A[v,R] = [g]x, A[p,v] = I, A[R,bg] = -R, A[v,bg] = -[v]x R,
  //   A[p,bg] = -[p]x R, A[d,bg] = -[d]x R, A[v,ba] = -R,
  // nilpotent (A^4 = 0), so Phi = exp(A dt) = I + A dt + A^2 dt^2/2 + A^3 dt^3/6
  // exactly for A held over the step.
  const double dt2 = dt * dt, dt3 = dt2 * dt;
  const Matrix3d gx = Skew(gravity_);
  EstimatorCovariance Phi = EstimatorCovariance::Identity();
  Phi.block<3, 3>(kVel, kRot) = gx * dt;
  Phi.block<3, 3>(kPos, kRot) = 0.5 * gx * dt2;
  Phi.block<3, 3>(kPos, kVel) = Matrix3d::Identity() * dt;
  const Matrix3d gxR = gx * R_;
  const Matrix3d vxR = Skew(v_) * R_;
  Phi.block<3, 3>(kRot, kGyroBias) = -R_ * dt;
  Phi.block<3, 3>(kVel, kGyroBias) = -vxR * dt - 0.5 * gxR * dt2;
  Phi.block<3, 3>(kPos, kGyroBias) = -Skew(p_) * R_ * dt - 0.5 * vxR * dt2 - gxR * (dt3 / 6);
  for (Foot f : kFeet) {
    Phi.block<3, 3>(FootBlock(f), kGyroBias) = -Skew(d_[index(f)]) * R_ * dt;
  }
  Phi.block<3, 3>(kVel, kAccelBias) = -R_ * dt;
  Phi.block<3, 3>(kPos, kAccelBias) = -0.5 * R_ * dt2;
  // A foot on a moving support moves with it: d <- d + D, D the support's
  // displacement over the step, a known input. The right-invariant error of
  // d is then xi_d + (I - exp(xi_R)) D = xi_d + [D]x xi_R to first order.
  std::array<Vector3d, kNumFeet> D{Vector3d::Zero(), Vector3d::Zero()};
  if (!support_.still()) {
    for (Foot f : kFeet) {
      Vector3d p1, p0, v, a;
      support_.Evaluate(f, t, &p1, &v, &a);
      support_.Evaluate(f, t - dt, &p0, &v, &a);
      D[index(f)] = p1 - p0;
      Phi.block<3, 3>(FootBlock(f), kRot) = Skew(D[index(f)]);
    }
  }

  // G Q G^T: gyro noise enters as -Ad_X (e_gyro), isotropic, so its part is
  // sigma_g^2 S S^T with S = [I; [v]x; [p]x; [d_l]x; [d_r]x]; the
  // accelerometer's sigma_a^2 I on v; contact slip sigma_d^2 I on each foot;
  // the bias random walks on the biases.
  std::array<Matrix3d, 5> S;
  S[0].setIdentity();
  S[1] = Skew(v_);
  S[2] = Skew(p_);
  S[3] = Skew(d_[0]);
  S[4] = Skew(d_[1]);
  const double qg = params_.gyro_noise_density * params_.gyro_noise_density;
  for (Eigen::Index i = 0; i < 5; ++i) {
    for (Eigen::Index j = i; j < 5; ++j) {
      const Matrix3d B = qg * dt * (S[i] * S[j].transpose());
      P_.block<3, 3>(3 * i, 3 * j) += B;
      if (j != i) P_.block<3, 3>(3 * j, 3 * i) += B.transpose();
    }
  }
  const double qa = params_.accelerometer_noise_density * params_.accelerometer_noise_density;
  const double qd = params_.foot_velocity_noise_density * params_.foot_velocity_noise_density;
  P_.block<3, 3>(kVel, kVel).diagonal().array() += qa * dt;
  for (Foot f : kFeet) P_.block<3, 3>(FootBlock(f), FootBlock(f)).diagonal().array() += qd * dt;
  P_.block<3, 3>(kGyroBias, kGyroBias).diagonal().array() +=
      params_.gyro_bias_random_walk * params_.gyro_bias_random_walk * dt;
  P_.block<3, 3>(kAccelBias, kAccelBias).diagonal().array() +=
      params_.accelerometer_bias_random_walk * params_.accelerometer_bias_random_walk * dt;
  // P <- Phi (P + G Q G^T dt) Phi^T, the discrete noise Phi G Q G^T Phi^T dt
  // of Hartley et al. (2020).
  EstimatorCovariance PhiP;
  PhiP.noalias() = Phi * P_;
  P_.noalias() = PhiP * Phi.transpose();

  // The mean, exactly for w and a held over the step.
  SO3Integrals g;
  ComputeSO3Integrals(w_I * dt, &g);
  p_ += v_ * dt + R_ * (g.G2 * a_I) * dt2 + 0.5 * gravity_ * dt2;
  v_ += R_ * (g.G1 * a_I) * dt + gravity_ * dt;
  const Matrix3d R_next = R_ * g.G0;
  R_ = Eigen::Quaterniond(R_next).normalized().toRotationMatrix();
  if (!support_.still()) {
    for (Foot f : kFeet) d_[index(f)] += D[index(f)];
  }
}

void StateEstimator::AddFoot(Foot f, const Vector3d& p_IA, const Matrix3d& N_W) {
  // d = p + R p_IA: in the right-invariant error the new point's error is
  // the position's plus the kinematics' noise, xi_d = xi_p + R n, so its
  // rows and columns are copies of the position's (Hartley et al. 2020,
  // state augmentation at a new contact).
  const int b = FootBlock(f);
  d_[index(f)] = p_ + R_ * p_IA;
  P_.block<3, kEstimatorDim>(b, 0) = P_.block<3, kEstimatorDim>(kPos, 0);
  P_.block<kEstimatorDim, 3>(0, b) = P_.block<kEstimatorDim, 3>(0, kPos);
  P_.block<3, 3>(b, b) += N_W;
  foot_in_filter_[index(f)] = true;
}

void StateEstimator::CorrectFoot(Foot f, const Vector3d& p_IA, const Matrix3d& N_W) {
  // Right-invariant observation Y = X^-1 b + V (Hartley et al. 2020): the
  // kinematics gives the ankle point in IMU axes, p_IA = R^T (d - p) + n.
  // Innovation r = R p_IA - (d - p) = H xi + R n with H = [0 0 -I I 0 0 0].
  const int b = FootBlock(f);
  const int i = index(f);
  const Vector3d r = R_ * p_IA - (d_[i] - p_);
  Eigen::Matrix<double, 3, kEstimatorDim> HP =
      P_.block<3, kEstimatorDim>(b, 0) - P_.block<3, kEstimatorDim>(kPos, 0);
  Matrix3d S = HP.block<3, 3>(0, b) - HP.block<3, 3>(0, kPos) + N_W;
  S = 0.5 * (S + S.transpose()).eval();
  const Eigen::LLT<Matrix3d> llt(S);
  if (llt.info() != Eigen::Success) {
    out_.faults |= kEstimatorCovarianceInvalid;
    return;
  }
  const Vector3d Sinv_r = llt.solve(r);
  const double nis = r.dot(Sinv_r);
  out_.nis[i] = nis;
  out_.innovation[i] = r;
  if (!(nis <= params_.nis_gate)) {
    // Not slip noise: the foot moved (or a reading jumped). The base state
    // is left alone and the point restarts from this kinematics, as at a
    // touch-down, so that a foot that slid and stopped is tracked again.
    ++out_.gated_updates;
    ++gated_in_row_[i];
    out_.faults |= kEstimatorInnovationGated;
    AddFoot(f, p_IA, N_W);
    return;
  }
  gated_in_row_[i] = 0;
  // K = P H^T S^-1; delta = K r; P <- P - K H P.
  Eigen::Matrix<double, kEstimatorDim, 3> K = llt.solve(HP).transpose();
  const EstimatorVector delta = K * r;
  P_.noalias() -= K * HP;
  P_ = 0.5 * (P_ + P_.transpose()).eval();

  Apply(delta);
}

void StateEstimator::Apply(const EstimatorVector& delta) {
  // X <- exp(delta) X on SE_4(3); the biases add.
  SO3Integrals g;
  ComputeSO3Integrals(delta.segment<3>(kRot), &g);
  R_ = Eigen::Quaterniond(g.G0 * R_).normalized().toRotationMatrix();
  v_ = g.G0 * v_ + g.G1 * delta.segment<3>(kVel);
  p_ = g.G0 * p_ + g.G1 * delta.segment<3>(kPos);
  for (Foot ft : kFeet) {
    d_[index(ft)] = g.G0 * d_[index(ft)] + g.G1 * delta.segment<3>(FootBlock(ft));
  }
  bg_ += delta.segment<3>(kGyroBias);
  ba_ += delta.segment<3>(kAccelBias);
}

bool StateEstimator::CorrectSoleTilt(Foot f, const Vector3d& u_I) {
  // A loaded sole lies flat on its support, whose normal n is known: the
  // sole's normal from the kinematics in IMU axes, u, is n in world, R u = n
  // (the orientation part of the flat-foot contact of Hartley et al. 2020,
  // with the contact frame's yaw left free). With the right-invariant error
  // R = exp(xi_R) R^, n - R^ u = -[R^ u]x xi_R to first order; only the two
  // components across n are observed (a turn about n leaves it), so r and H
  // are taken in a basis T of the plane normal to n. This is what tells the
  // tilt from the accelerometer's bias when the robot stands still.
  const int i = index(f);
  const Vector3d& n = support_.normal_W[i];
  const Vector3d u_W = R_ * u_I;
  const Vector3d t1 = n.unitOrthogonal();
  Eigen::Matrix<double, 2, 3> T;
  T.row(0) = t1.transpose();
  T.row(1) = n.cross(t1).transpose();
  const Eigen::Vector2d r = T * (n - u_W);
  const Eigen::Matrix<double, 2, 3> H = -T * Skew(u_W);
  const Eigen::Matrix<double, 2, kEstimatorDim> HP = H * P_.block<3, kEstimatorDim>(kRot, 0);
  Eigen::Matrix2d S = HP.block<2, 3>(0, kRot) * H.transpose();
  S.diagonal().array() += params_.sole_tilt_noise_rad * params_.sole_tilt_noise_rad;
  S = 0.5 * (S + S.transpose()).eval();
  const Eigen::LLT<Eigen::Matrix2d> llt(S);
  if (llt.info() != Eigen::Success) {
    out_.faults |= kEstimatorCovarianceInvalid;
    return false;
  }
  // A sole rocking on an edge, or a support turning, is not flat on it:
  // chi-square(2) at 1 - 1e-6 (params_.sole_tilt_gate).
  if (!(r.dot(llt.solve(r)) <= params_.sole_tilt_gate)) return false;
  const Eigen::Matrix<double, kEstimatorDim, 2> K = llt.solve(HP).transpose();
  const EstimatorVector delta = K * r;
  P_.noalias() -= K * HP;
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  Apply(delta);
  return true;
}

void StateEstimator::Kinematics() {
  const Matrix3d R_IB = X_BI_.linear().transpose();
  const Matrix3d R_WB = R_ * R_IB;
  const double enc2 = params_.encoder_noise_rad * params_.encoder_noise_rad;
  const double kin2 = params_.kinematics_noise_m * params_.kinematics_noise_m;
  for (Foot f : kFeet) {
    const int i = index(f);
    out_.nis[i] = 0;
    out_.innovation[i].setZero();
    if (!usable_contact_[i]) {
      foot_in_filter_[i] = false;
      gated_in_row_[i] = 0;
      continue;
    }
    const LegKinematics& leg = legs_[i];
    const Vector3d p_IA = R_IB * (leg.X_BA.translation() - X_BI_.translation());
    // Encoder noise through the leg Jacobian, plus the model's error, world axes.
    Matrix3d N_B;
    N_B.noalias() = enc2 * leg.J_BA * leg.J_BA.transpose();
    N_B.diagonal().array() += kin2;
    const Matrix3d N_W = R_WB * N_B * R_WB.transpose();
    if (!foot_in_filter_[i]) {
      AddFoot(f, p_IA, N_W);  // the measurement is spent on the new point
      continue;
    }
    const std::int64_t gated = out_.gated_updates;
    CorrectFoot(f, p_IA, N_W);
    // The sole's tilt: in double support (a robot on one sole rocks it on
    // its edges), on a described support that does not move (on a
    // translating plate the foot's tilt on it follows the plate's
    // acceleration; docs/estimation.md has both measured), and not when the
    // foot just moved (a gated update re-anchored it).
    if (usable_contact_[0] && usable_contact_[1] && support_.described[i] &&
        support_.terms[i].empty() && params_.sole_tilt_noise_rad > 0 &&
        out_.gated_updates == gated) {
      const Matrix3d R_BS = leg.X_BA.linear() * model_.foot(f).X_AS.linear();
      CorrectSoleTilt(f, R_IB * R_BS.col(2));
    }
  }
}

void StateEstimator::WriteOutput(const Vector3d& w_I) {
  const Matrix3d R_WB = R_ * X_BI_.linear().transpose();
  const Vector3d r_W = -R_WB * X_BI_.translation();  // IMU origin to base origin
  const Vector3d p_WB = p_ + r_W;
  const Vector3d w_W = R_ * w_I;
  const Eigen::Quaterniond quat(R_WB);
  out_.base_q << p_WB, quat.w(), quat.x(), quat.y(), quat.z();
  out_.base_v << v_ + w_W.cross(r_W), w_W;
  out_.contact = contact_;
  out_.covariance_diagonal.segment<3>(kRot) = P_.block<3, 3>(kRot, kRot).diagonal();
  out_.covariance_diagonal.segment<3>(kVel) =
      MappedVariance(P_, kVel, -(Skew(v_) + Skew(w_W) * Skew(r_W)));
  out_.covariance_diagonal.segment<3>(kPos) = MappedVariance(P_, kPos, -Skew(p_WB));
  for (Foot f : kFeet) {
    out_.covariance_diagonal.segment<3>(FootBlock(f)) =
        MappedVariance(P_, FootBlock(f), -Skew(d_[index(f)]));
  }
  out_.covariance_diagonal.tail<6>() = P_.diagonal().tail<6>();
  if (!P_.diagonal().allFinite() || (P_.diagonal().array() < 0).any()) {
    out_.faults |= kEstimatorCovarianceInvalid;
  }
  // The covariance check (xi_R in world axes: its x and y are roll and pitch).
  const double rp2 = params_.max_roll_pitch_std_rad * params_.max_roll_pitch_std_rad;
  const double v2 = params_.max_velocity_std_m_s * params_.max_velocity_std_m_s;
  if (P_(kRot, kRot) > rp2 || P_(kRot + 1, kRot + 1) > rp2 ||
      (out_.covariance_diagonal.segment<3>(kVel).array() > v2).any()) {
    out_.faults |= kEstimatorUncertain;
  } else {
    out_.faults &= ~kEstimatorUncertain;
  }
}

const EstimatorOutput& StateEstimator::Tick(const EstimatorInput& in) noexcept {
  out_.faults &= ~(kEstimatorInputRejected | kEstimatorInnovationGated | kEstimatorSensorFault);
  CheckSensors(in);
  if (out_.bad_sensors != 0) out_.faults |= kEstimatorSensorFault;
  // Without the IMU there is nothing to propagate with, without the
  // encoders no state to give: the sample goes; a bad force/torque sensor
  // only takes its foot out (UpdateContacts).
  constexpr std::uint32_t kWholeSample = 1u << index(Sensor::kGyro) |
                                         1u << index(Sensor::kAccelerometer) |
                                         1u << index(Sensor::kEncoders);
  const bool dt_valid = DtValid(in);
  if (!dt_valid || (out_.bad_sensors & kWholeSample) != 0) {
    ++out_.rejected_inputs;
    if (dt_valid) {
      pending_dt_ += in.dt_s;
      rejected_s_ += in.dt_s;
    }
    // (With a margin for the rounding of the sum of the intervals.)
    if (initialized_ && rejected_s_ > params_.max_rejected_s + 1e-9) {
      out_.faults |= kEstimatorInputLost;
    }
    out_.faults |= kEstimatorInputRejected;
    out_.healthy = false;
    return out_;
  }
  rejected_s_ = 0;
  const double dt = in.dt_s + pending_dt_;
  pending_dt_ = 0;
  UpdateContacts(in, dt);
  for (Foot f : kFeet) ComputeLegKinematics(model_, f, in.joint_position, &legs_[index(f)]);

  if (!initialized_ && !StartQuiet(in, dt)) {
    previous_gyro_I_ = in.gyro_I;
    previous_accel_I_ = in.accel_I;
    out_.contact = contact_;
    out_.faults |= kEstimatorNotInitialized;
    out_.healthy = false;
    return out_;
  }
  if (reset_pending_) {
    reset_pending_ = false;  // the reset state is the state at this sample
  } else {
    // The rates and specific forces at both ends of the interval, averaged.
    const Vector3d w = 0.5 * (previous_gyro_I_ + in.gyro_I) - bg_;
    const Vector3d a = 0.5 * (previous_accel_I_ + in.accel_I) - ba_;
    Propagate(w, a, dt, in.time_s);
  }
  previous_gyro_I_ = in.gyro_I;
  previous_accel_I_ = in.accel_I;
  Kinematics();

  bool inconsistent = false;
  for (int g : gated_in_row_) inconsistent = inconsistent || g >= params_.max_consecutive_gated;
  if (inconsistent) {
    out_.faults |= kEstimatorInconsistent;
  } else {
    out_.faults &= ~kEstimatorInconsistent;
  }
  no_contact_s_ = (usable_contact_[0] || usable_contact_[1]) ? 0 : no_contact_s_ + dt;
  if (no_contact_s_ > params_.max_no_contact_s) {
    out_.faults |= kEstimatorNoContact;
  } else {
    out_.faults &= ~kEstimatorNoContact;
  }
  ++out_.ticks;
  WriteOutput(in.gyro_I - bg_);
  if (!settled_) {
    // xi_R is in world axes: its x and y are the roll and pitch errors.
    const double limit = std::pow(params_.start_settled_roll_pitch_std_rad, 2);
    settled_ = P_(kRot, kRot) <= limit && P_(kRot + 1, kRot + 1) <= limit;
  }
  if (settled_) {
    out_.faults &= ~kEstimatorSettling;
  } else {
    out_.faults |= kEstimatorSettling;
  }
  out_.healthy = out_.faults == 0;
  return out_;
}

}  // namespace mbc
