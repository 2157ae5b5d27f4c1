// Up to 16 state-estimator ticks (StateEstimator::Tick) on arbitrary sensor
// samples. Input: one byte of options (bit 0: Reset to a standing base
// first instead of the quiet start; bit 1: both feet on the translating,
// pitched plates of moving-plates.yaml, the sample time the sum of the
// accepted dts), then per tick dt, gyro (3),
// accelerometer (3), the 12 joint angles and both ankle wrenches (12) as
// doubles in the host's byte order. Contract: Tick returns (it is noexcept);
// a sample with a NaN in dt, the IMU or the encoders is rejected and
// counted, a NaN in an ankle wrench is counted against that sensor
// (its foot leaves the update, the sample stays); whenever the filter is
// running, the base pose and twist are finite, the quaternion is a unit one
// and every reported variance is finite and non-negative.
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "fuzz_check.h"
#include "mbc/estimator/estimator.h"

namespace {

constexpr int kDoubles = 1 + 3 + 3 + mbc::kNumJoints + 6 * mbc::kNumFeet;
constexpr std::size_t kRecord = sizeof(double) * kDoubles;
constexpr int kMaxTicks = 16;

const mbc::RobotModel& Model() {
  static const mbc::RobotModel model = mbc::RobotModel::Default();
  return model;
}

const mbc::EstimatorParams& Params() {
  // The shipped parameters, but the quiet start taken at the first sample
  // with a foot in contact whatever the IMU reads: arbitrary readings are
  // seldom quiet, and the filter is what is fuzzed.
  static const mbc::EstimatorParams params = [] {
    mbc::EstimatorParams p = mbc::LoadEstimatorParams(mbc::DefaultEstimatorParamsPath());
    p.start_quiet_s = 0;
    p.start_max_specific_force_error_m_s2 = 1e3;
    p.start_max_gyro_rad_s = 1e3;
    return p;
  }();
  return params;
}

const mbc::SupportMotion& Plates() {
  static const mbc::SupportMotion plates = [] {
    mbc::SupportMotion m;
    const double s = std::sin(10 * M_PI / 180), c = std::cos(10 * M_PI / 180);
    for (mbc::Foot f : mbc::kFeet) {
      const double sign = f == mbc::Foot::kLeft ? 1 : -1;
      m.described[mbc::index(f)] = true;
      m.normal_W[mbc::index(f)] = Eigen::Vector3d(sign * s, 0, c);
      m.terms[mbc::index(f)].push_back({Eigen::Vector3d(c, 0, -sign * s), 0.5, 5.0, 90.0});
    }
    return m;
  }();
  return plates;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1 + kRecord) return 0;
  mbc::StateEstimator est(Model(), Params(), (data[0] & 2) != 0 ? Plates() : mbc::SupportMotion{});
  double time_s = 0;
  if (data[0] & 1) {
    est.Reset(Eigen::Vector3d(0, 0, 0.85), Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero());
  }
  const std::uint8_t* p = data + 1;
  for (int tick = 0; tick < kMaxTicks && p + kRecord <= data + size; ++tick, p += kRecord) {
    double x[kDoubles];
    std::memcpy(x, p, kRecord);
    mbc::EstimatorInput in;
    in.dt_s = x[0];
    if (std::isfinite(x[0]) && x[0] > 0) time_s += x[0];
    in.time_s = time_s;
    in.gyro_I = Eigen::Vector3d(x[1], x[2], x[3]);
    in.accel_I = Eigen::Vector3d(x[4], x[5], x[6]);
    for (int j = 0; j < mbc::kNumJoints; ++j) in.joint_position(j) = x[7 + j];
    for (int f = 0; f < mbc::kNumFeet; ++f) {
      for (int i = 0; i < 6; ++i) in.ankle_wrench[f](i) = x[7 + mbc::kNumJoints + 6 * f + i];
    }
    bool has_nan = false;
    for (int i = 0; i < 7 + mbc::kNumJoints; ++i) has_nan = has_nan || std::isnan(x[i]);
    std::array<bool, mbc::kNumFeet> wrench_nan{false, false};
    for (int f = 0; f < mbc::kNumFeet; ++f) wrench_nan[f] = !in.ankle_wrench[f].allFinite();
    const std::int64_t rejected = est.output().rejected_inputs;
    std::array<std::int64_t, mbc::kNumFeet> invalid{};
    for (mbc::Foot f : mbc::kFeet) {
      invalid[mbc::index(f)] =
          est.output().sensor_faults[mbc::index(mbc::ForceTorqueSensor(f))].invalid;
    }
    const mbc::EstimatorOutput& out = est.Tick(in);
    if (has_nan) MBC_FUZZ_CHECK(out.rejected_inputs == rejected + 1);
    for (mbc::Foot f : mbc::kFeet) {
      const auto& c = out.sensor_faults[mbc::index(mbc::ForceTorqueSensor(f))];
      if (wrench_nan[mbc::index(f)]) MBC_FUZZ_CHECK(c.invalid == invalid[mbc::index(f)] + 1);
    }
    MBC_FUZZ_CHECK(out.rejected_inputs >= rejected && out.rejected_inputs <= rejected + 1);
    if (!est.initialized()) continue;
    MBC_FUZZ_CHECK(out.base_q.allFinite() && out.base_v.allFinite());
    MBC_FUZZ_CHECK(std::abs(out.base_q.tail<4>().norm() - 1) < 1e-9);
    MBC_FUZZ_CHECK(out.covariance_diagonal.allFinite());
    MBC_FUZZ_CHECK((out.covariance_diagonal.array() >= 0).all());
  }
  return 0;
}
