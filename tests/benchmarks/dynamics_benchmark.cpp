// Cost of one dynamics update of the controller tick, and its split by part.
// Run: build/tests/benchmarks/dynamics_benchmark [--benchmark_repetitions=N]
// BM_FullUpdatePercentiles times every iteration and reports p50/p99/max.
#include <algorithm>
#include <chrono>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "mbc/controller/dynamics.h"

namespace mbc {
namespace {

const RobotModel& Model() {
  static const RobotModel model = RobotModel::Default();
  return model;
}

/// A fixed, plausible state: standing pose with a moving base and legs.
struct Inputs {
  ConfigVector q;
  VelocityVector v;
  VelocityVector qdd;
  std::array<Vector6d, kNumFeet> wrenches;
  Inputs() {
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    q.setZero();
    q.head<3>() << 0.1, -0.05, 0.9;
    const Eigen::Quaterniond quat =
        Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d(0.3, 0.5, 0.8).normalized()));
    q.segment<4>(3) << quat.w(), quat.x(), quat.y(), quat.z();
    for (int j = 0; j < kNumJoints; ++j) {
      const ModelJoint& mj = Model().joint(j);
      q(7 + j) = 0.5 * (mj.lower + mj.upper) + 0.2 * u(rng);
    }
    for (int i = 0; i < kNv; ++i) v(i) = u(rng);
    for (int i = 0; i < kNv; ++i) qdd(i) = 3 * u(rng);
    for (Vector6d& w : wrenches) w << 2 * u(rng), 2 * u(rng), u(rng), 20 * u(rng), 20 * u(rng), 255;
  }
};

void BM_UpdateBodyKinematics(benchmark::State& state) {
  const Inputs in;
  DynamicsWorkspace ws(Model());
  for (auto _ : state) {
    UpdateBodyKinematics(Model(), in.q, in.v, &ws);
    benchmark::DoNotOptimize(ws.a_bias.back());
  }
}
BENCHMARK(BM_UpdateBodyKinematics);

void BM_UpdateInertias(benchmark::State& state) {
  const Inputs in;
  DynamicsWorkspace ws(Model());
  UpdateKinematics(Model(), in.q, in.v, &ws);
  for (auto _ : state) {
    UpdateInertias(Model(), &ws);
    benchmark::DoNotOptimize(ws.h);
  }
}
BENCHMARK(BM_UpdateInertias);

void BM_UpdateCentroidalMomentumMatrix(benchmark::State& state) {
  const Inputs in;
  DynamicsWorkspace ws(Model());
  UpdateKinematics(Model(), in.q, in.v, &ws);
  for (auto _ : state) {
    UpdateCentroidalMomentumMatrix(Model(), &ws);
    benchmark::DoNotOptimize(ws.A);
  }
}
BENCHMARK(BM_UpdateCentroidalMomentumMatrix);

void BM_UpdateFeet(benchmark::State& state) {
  const Inputs in;
  DynamicsWorkspace ws(Model());
  UpdateKinematics(Model(), in.q, in.v, &ws);
  for (auto _ : state) {
    UpdateFeet(Model(), &ws);
    benchmark::DoNotOptimize(ws.feet);
  }
}
BENCHMARK(BM_UpdateFeet);

void BM_UpdateKinematics(benchmark::State& state) {
  const Inputs in;
  DynamicsWorkspace ws(Model());
  for (auto _ : state) {
    UpdateKinematics(Model(), in.q, in.v, &ws);
    benchmark::DoNotOptimize(ws.A);
  }
}
BENCHMARK(BM_UpdateKinematics);

void BM_InverseDynamics(benchmark::State& state) {
  const Inputs in;
  DynamicsWorkspace ws(Model());
  UpdateKinematics(Model(), in.q, in.v, &ws);
  VelocityVector tau;
  for (auto _ : state) {
    InverseDynamics(Model(), in.qdd, in.wrenches, &ws, &tau);
    benchmark::DoNotOptimize(tau);
  }
}
BENCHMARK(BM_InverseDynamics);

void BM_HybridInverseDynamics(benchmark::State& state) {
  const Inputs in;
  DynamicsWorkspace ws(Model());
  UpdateKinematics(Model(), in.q, in.v, &ws);
  const JointVector joint_qdd = in.qdd.tail<kNumJoints>();
  Vector6d base_qdd;
  JointVector joint_tau;
  for (auto _ : state) {
    HybridInverseDynamics(Model(), joint_qdd, in.wrenches, &ws, &base_qdd, &joint_tau);
    benchmark::DoNotOptimize(joint_tau);
  }
}
BENCHMARK(BM_HybridInverseDynamics);

void BM_MassMatrix(benchmark::State& state) {
  const Inputs in;
  DynamicsWorkspace ws(Model());
  UpdateKinematics(Model(), in.q, in.v, &ws);
  MassMatrix M;
  for (auto _ : state) {
    ComputeMassMatrix(Model(), ws, &M);
    benchmark::DoNotOptimize(M);
  }
}
BENCHMARK(BM_MassMatrix);

/// The full update of the target: kinematics, CoM, h, A, Adot_v, both feet's
/// poses, J and Jdot_v, and one inverse dynamics call.
void BM_FullUpdate(benchmark::State& state) {
  const Inputs in;
  DynamicsWorkspace ws(Model());
  VelocityVector tau;
  for (auto _ : state) {
    UpdateKinematics(Model(), in.q, in.v, &ws);
    InverseDynamics(Model(), in.qdd, in.wrenches, &ws, &tau);
    benchmark::DoNotOptimize(tau);
  }
}
BENCHMARK(BM_FullUpdate);
// A fixed number of iterations, for instruction counts under
//   valgrind --tool=callgrind dynamics_benchmark --benchmark_filter=BM_FullUpdate/iterations
BENCHMARK(BM_FullUpdate)->Iterations(10000);

/// The same, timed per iteration to give the tail: counters p50_us, p99_us,
/// max_us over all iterations of the run.
void BM_FullUpdatePercentiles(benchmark::State& state) {
  const Inputs in;
  DynamicsWorkspace ws(Model());
  VelocityVector tau;
  std::vector<double> times_us;
  times_us.reserve(1 << 22);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    UpdateKinematics(Model(), in.q, in.v, &ws);
    InverseDynamics(Model(), in.qdd, in.wrenches, &ws, &tau);
    benchmark::DoNotOptimize(tau);
    const auto t1 = std::chrono::steady_clock::now();
    if (times_us.size() < times_us.capacity()) {
      times_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
  }
  std::sort(times_us.begin(), times_us.end());
  auto at = [&](double p) {
    return times_us[std::min(times_us.size() - 1, static_cast<size_t>(p * times_us.size()))];
  };
  state.counters["p50_us"] = at(0.5);
  state.counters["p99_us"] = at(0.99);
  state.counters["max_us"] = times_us.back();
}
BENCHMARK(BM_FullUpdatePercentiles)->Iterations(200000);

}  // namespace
}  // namespace mbc

BENCHMARK_MAIN();
