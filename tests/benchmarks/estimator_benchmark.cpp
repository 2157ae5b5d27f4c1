// One state-estimator tick (sensors in, base state out) in double and single
// support, and the leg kinematics it runs. The p50_us and p99_us counters are
// per-call percentiles, e.g. from
//   build/tests/benchmarks/estimator_benchmark --benchmark_min_time=2
#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "mbc/estimator/estimator.h"

namespace mbc {
namespace {

const RobotModel& Model() {
  static const RobotModel model = RobotModel::Default();
  return model;
}

/// 1024 samples of a robot standing on bent knees, with sensor noise of the
/// `realistic` figures, so that every tick updates a moving estimate.
std::vector<EstimatorInput> Samples(bool single) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0, 1);
  std::vector<EstimatorInput> samples(1024);
  for (EstimatorInput& in : samples) {
    in.dt_s = 0.001;
    in.gyro_I << 4e-3 * n(rng), 4e-3 * n(rng), 4e-3 * n(rng);
    in.accel_I << 0.02 * n(rng), 0.02 * n(rng), 9.81 + 0.02 * n(rng);
    in.joint_position << 0, 0, -0.3, 0.6, -0.3, 0, 0, 0, -0.3, 0.6, -0.3, 0;
    for (int j = 0; j < kNumJoints; ++j) in.joint_position(j) += 3e-5 * n(rng);
    // Noisy too, or the frozen check would take the feet out.
    for (Vector6d& w : in.ankle_wrench) {
      for (int i = 0; i < 6; ++i) w(i) = (i < 3 ? 0.01 : 0.25) * n(rng);
    }
    in.ankle_wrench[0](5) += 255;
    if (!single) in.ankle_wrench[1](5) += 255;
  }
  return samples;
}

/// Both feet on one floor translating 0.5 m along x, 5 s period, from rest
/// (the feet's points carried with it each tick; the samples' accelerometer
/// then also reads its acceleration).
constexpr double kFloorW = 2 * M_PI / 5.0;
SupportMotion Floor() {
  SupportMotion m;
  for (Foot f : kFeet) {
    m.described[index(f)] = true;
    m.terms[index(f)].push_back({Eigen::Vector3d::UnitX(), 0.5, 5.0, 90.0});
  }
  return m;
}

void RunTick(benchmark::State& state, bool single, bool moving = false) {
  EstimatorParams params = LoadEstimatorParams(DefaultEstimatorParamsPath());
  params.imu_xyz_m.setZero();  // the samples' accelerometer reads gravity alone
  StateEstimator est(Model(), params, moving ? Floor() : SupportMotion{});
  const std::vector<EstimatorInput> samples = Samples(single);
  est.Reset(Eigen::Vector3d(0, 0, 0.85), Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero());
  std::vector<double> us;
  us.reserve(1 << 20);
  std::size_t k = 0;
  for (auto _ : state) {
    EstimatorInput in = samples[k & 1023];
    in.time_s = 0.001 * static_cast<double>(k++);
    if (moving)
      in.accel_I.x() -= 0.5 * kFloorW * kFloorW * std::sin(kFloorW * in.time_s + M_PI / 2);
    const auto t0 = std::chrono::steady_clock::now();
    const EstimatorOutput& out = est.Tick(in);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(out.base_q);
    if (us.size() < us.capacity())
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  std::sort(us.begin(), us.end());
  if (!us.empty()) {
    state.counters["p50_us"] = us[us.size() / 2];
    state.counters["p99_us"] = us[us.size() * 99 / 100];
  }
  state.counters["healthy"] = est.output().healthy ? 1 : 0;
}

void BM_EstimatorTickDouble(benchmark::State& s) { RunTick(s, false); }
void BM_EstimatorTickSingle(benchmark::State& s) { RunTick(s, true); }
BENCHMARK(BM_EstimatorTickDouble);
void BM_EstimatorTickDoubleOnAMovingFloor(benchmark::State& s) { RunTick(s, false, true); }
BENCHMARK(BM_EstimatorTickSingle);
BENCHMARK(BM_EstimatorTickDoubleOnAMovingFloor);

void BM_LegKinematicsBothFeet(benchmark::State& state) {
  const JointVector q = Samples(false).front().joint_position;
  LegKinematics legs[2];
  for (auto _ : state) {
    ComputeLegKinematics(Model(), Foot::kLeft, q, &legs[0]);
    ComputeLegKinematics(Model(), Foot::kRight, q, &legs[1]);
    benchmark::DoNotOptimize(legs);
  }
}
BENCHMARK(BM_LegKinematicsBothFeet);

}  // namespace
}  // namespace mbc

BENCHMARK_MAIN();
