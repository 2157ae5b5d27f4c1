// One balance tick (state in, torques out) with each CoP solver, and its
// stages. The p50_us and p99_us counters are per-call percentiles, e.g. from
//   build/tests/benchmarks/tick_benchmark --benchmark_min_time=2
#include <algorithm>
#include <chrono>
#include <vector>

#include <benchmark/benchmark.h>

#include "mbc/controller/balance_controller.h"

namespace mbc {
namespace {

const RobotModel& Model() {
  static const RobotModel model = RobotModel::Default();
  return model;
}

BalanceInput PushedStanding() {
  BalanceInput in;
  in.q << 0, 0, 0.85, 1, 0, 0, 0, 0, 0, -0.3, 0.6, -0.3, 0, 0, 0, -0.3, 0.6, -0.3, 0;
  in.v.setZero();
  in.v(0) = 0.1;  // after a push: the CoP fit is active on its bounds
  return in;
}

void RunTick(benchmark::State& state, CopSolver solver, bool single) {
  BalanceParams params = LoadBalanceParams(DefaultBalanceParamsPath());
  params.cop_solver = solver;
  BalanceWorkspace ws(Model(), params);
  BalanceInput in = PushedStanding();
  if (single) in.contact = {true, false};
  ResetBalanceReference(Model(), params, in, &ws);
  JointVector tau;
  std::vector<double> us;
  us.reserve(1 << 20);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    ComputeBalanceTorques(Model(), params, in, &ws, &tau);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(tau);
    if (us.size() < us.capacity())
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  std::sort(us.begin(), us.end());
  if (!us.empty()) {
    state.counters["p50_us"] = us[us.size() / 2];
    state.counters["p99_us"] = us[us.size() * 99 / 100];
  }
  state.counters["status_ok"] = ws.status == TickStatus::kOk ? 1 : 0;
}

void BM_TickActiveSetDouble(benchmark::State& s) { RunTick(s, CopSolver::kActiveSet, false); }
void BM_TickCeresDouble(benchmark::State& s) { RunTick(s, CopSolver::kCeres, false); }
void BM_TickActiveSetSingle(benchmark::State& s) { RunTick(s, CopSolver::kActiveSet, true); }
void BM_TickCeresSingle(benchmark::State& s) { RunTick(s, CopSolver::kCeres, true); }
BENCHMARK(BM_TickActiveSetDouble);
BENCHMARK(BM_TickCeresDouble);
BENCHMARK(BM_TickActiveSetSingle);
BENCHMARK(BM_TickCeresSingle);

// Stages, on the same state (each after a full tick has filled the workspace).
void BM_StageKinematics(benchmark::State& state) {
  DynamicsWorkspace ws(Model());
  const BalanceInput in = PushedStanding();
  for (auto _ : state) {
    UpdateKinematics(Model(), in.q, in.v, &ws);
    benchmark::DoNotOptimize(ws.A);
  }
}
BENCHMARK(BM_StageKinematics);

void BM_StageNnls(benchmark::State& state) {
  BalanceParams params = LoadBalanceParams(DefaultBalanceParamsPath());
  BalanceWorkspace ws(Model(), params);
  JointVector tau;
  ComputeBalanceTorques(Model(), params, PushedStanding(), &ws, &tau);
  Nnls nnls;
  Nnls::Vector rho;
  for (auto _ : state) {
    benchmark::DoNotOptimize(nnls.Solve(ws.Phi, ws.xi, &rho));
  }
}
BENCHMARK(BM_StageNnls);

// The strict linear priority of the tick (strategy 0): both levels.
void BM_StagePriorityNnls(benchmark::State& state) {
  BalanceParams params = LoadBalanceParams(DefaultBalanceParamsPath());
  BalanceWorkspace ws(Model(), params);
  JointVector tau;
  ComputeBalanceTorques(Model(), params, PushedStanding(), &ws, &tau);
  const int rows = static_cast<int>(ws.Phi.rows());
  PriorityNnls solver;
  PriorityNnls::Vector rho;
  for (auto _ : state) {
    benchmark::DoNotOptimize(solver.Solve(ws.Phi.topRows(3), ws.xi.head<3>(),
                                          ws.Phi.bottomRows(rows - 3), ws.xi.tail(rows - 3), &rho));
  }
}
BENCHMARK(BM_StagePriorityNnls);

void BM_StageCopFit(benchmark::State& state) {
  BalanceParams params = LoadBalanceParams(DefaultBalanceParamsPath());
  BalanceWorkspace ws(Model(), params);
  JointVector tau;
  ComputeBalanceTorques(Model(), params, PushedStanding(), &ws, &tau);
  const CopSolver solver = state.range(0) == 0 ? CopSolver::kActiveSet : CopSolver::kCeres;
  CopFitResult result;
  for (auto _ : state) {
    ws.cop_fit.Fit(ws.cop_input, solver, &result);
    benchmark::DoNotOptimize(result.eta);
  }
}
BENCHMARK(BM_StageCopFit)->Arg(0)->Arg(1);

void BM_StageJointAccelerations(benchmark::State& state) {
  BalanceParams params = LoadBalanceParams(DefaultBalanceParamsPath());
  BalanceWorkspace ws(Model(), params);
  JointVector tau;
  ComputeBalanceTorques(Model(), params, PushedStanding(), &ws, &tau);
  VelocityVector qdd;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        ws.accel_double.Solve(ws.accel_C, ws.accel_d, ws.accel_E, ws.accel_f, &qdd));
  }
}
BENCHMARK(BM_StageJointAccelerations);

void BM_StageHybridInverseDynamics(benchmark::State& state) {
  BalanceParams params = LoadBalanceParams(DefaultBalanceParamsPath());
  BalanceWorkspace ws(Model(), params);
  JointVector tau;
  ComputeBalanceTorques(Model(), params, PushedStanding(), &ws, &tau);
  std::array<Vector6d, kNumFeet> w;
  for (Foot f : kFeet) w[index(f)] << ws.feet[index(f)].ankle_torque_W, ws.feet[index(f)].force_W;
  Vector6d base;
  JointVector jt;
  for (auto _ : state) {
    HybridInverseDynamics(Model(), ws.qdd.tail<kNumJoints>(), w, &ws.dynamics, &base, &jt);
    benchmark::DoNotOptimize(jt);
  }
}
BENCHMARK(BM_StageHybridInverseDynamics);

}  // namespace
}  // namespace mbc

BENCHMARK_MAIN();
