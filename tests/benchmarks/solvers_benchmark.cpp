// Timing of the controller's small solvers: NNLS (Eq. 11), bounded least
// squares and the CoP fit (Eq. 13) with each backend and several Ceres
// settings. Every call is timed on its own; the counters give the median and
// the 99th percentile in microseconds, and for the Ceres settings the distance
// from the exact (active-set) optimum.
//   build/tests/benchmarks/solvers_benchmark --benchmark_min_time=0.5

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Core>

#include "mbc/controller/bounded_lsq.h"
#include "mbc/controller/cop_fit.h"
#include "mbc/controller/nnls.h"
#include "mbc/controller/robot_model.h"

namespace mbc {
namespace {

using Clock = std::chrono::steady_clock;
using Eigen::Vector3d;
constexpr int kPool = 512;

// Per-call samples, preallocated; reports p50 and p99 as counters.
class Samples {
 public:
  Samples() { us_.reserve(1 << 21); }
  void Add(Clock::duration d) {
    if (us_.size() < us_.capacity()) {
      us_.push_back(std::chrono::duration<double, std::micro>(d).count());
    }
  }
  void Report(benchmark::State* state) {
    if (us_.empty()) return;
    std::sort(us_.begin(), us_.end());
    state->counters["p50_us"] = us_[us_.size() / 2];
    state->counters["p99_us"] = us_[std::min(us_.size() - 1, us_.size() * 99 / 100)];
  }

 private:
  std::vector<double> us_;
};

// Foot-force problem of footnote 1: Phi = [beta_r beta_l; w delta_r w delta_l; eps I].
struct NnlsProblem {
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kSolverMaxRows, kSolverMaxCols> Phi;
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kSolverMaxRows, 1> xi;
};

std::vector<NnlsProblem> NnlsPool(int num_feet) {
  std::mt19937 rng(101 + num_feet);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const double w = 0.1, eps = 0.01, mu = 0.8;
  std::vector<NnlsProblem> pool(kPool);
  for (NnlsProblem& p : pool) {
    const int n = 4 * num_feet;
    p.Phi.setZero(6 + n, n);
    for (int foot = 0; foot < num_feet; ++foot) {
      const double yaw = 0.3 * uni(rng), tilt = 0.15 * uni(rng);
      const Eigen::Matrix3d R =
          (Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) * Eigen::AngleAxisd(tilt, Vector3d::UnitY()))
              .toRotationMatrix();
      const Vector3d r(0.05 * uni(rng), (foot == 0 ? 0.1 : -0.1) + 0.02 * uni(rng), -0.8);
      for (int e = 0; e < 4; ++e) {
        const double a = M_PI / 4 + e * M_PI / 2;
        const Vector3d beta = (R * Vector3d(mu * std::cos(a), mu * std::sin(a), 1.0)).normalized();
        const int j = 4 * foot + e;
        p.Phi.block<3, 1>(0, j) = beta;
        p.Phi.block<3, 1>(3, j) = w * r.cross(beta);
        p.Phi(6 + j, j) = eps;
      }
    }
    p.xi.setZero(6 + n);
    p.xi.head<3>() << 80 * uni(rng), 80 * uni(rng), 510 + 150 * uni(rng);
    p.xi.segment<3>(3) = w * 40 * Vector3d(uni(rng), uni(rng), uni(rng));
  }
  return pool;
}

void BM_Nnls(benchmark::State& state) {
  const auto pool = NnlsPool(static_cast<int>(state.range(0)));
  Nnls nnls;
  Nnls::Vector rho;
  Samples samples;
  long iterations = 0, calls = 0, not_converged = 0;
  for (auto _ : state) {
    const NnlsProblem& p = pool[calls % kPool];
    const auto t0 = Clock::now();
    const NnlsResult r = nnls.Solve(p.Phi, p.xi, &rho);
    samples.Add(Clock::now() - t0);
    benchmark::DoNotOptimize(rho.data());
    iterations += r.iterations;
    not_converged += r.status != NnlsStatus::kConverged;
    ++calls;
  }
  samples.Report(&state);
  state.counters["mean_iter"] = double(iterations) / calls;
  state.counters["not_conv"] = double(not_converged);
}
BENCHMARK(BM_Nnls)->Arg(2)->Arg(1)->ArgName("feet");

// Bounded LS of the CoP problem's shape, 9 x 6 (3 rows of Psi over eps I).
struct BoxProblem {
  Eigen::Matrix<double, 9, 6> C;
  Eigen::Matrix<double, 9, 1> d;
  Eigen::Matrix<double, 6, 1> lo, hi;
};

void BM_BoundedLsq(benchmark::State& state) {
  std::mt19937 rng(103);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<BoxProblem> pool(kPool);
  for (BoxProblem& p : pool) {
    p.C.setZero();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 6; ++j) p.C(i, j) = 200 * normal(rng);
    p.C.bottomRows<6>().diagonal().setConstant(0.01);
    for (int i = 0; i < 3; ++i) p.d(i) = 30 * normal(rng);
    for (int i = 3; i < 9; ++i) p.d(i) = 0.01 * 0.03 * normal(rng);
    p.lo << -0.11, -0.06, -40, -0.11, -0.06, -60;
    p.hi = -p.lo;
  }
  BoundedLsq solver;
  BoundedLsq::Vector x;
  Samples samples;
  long iterations = 0, calls = 0;
  for (auto _ : state) {
    const BoxProblem& p = pool[calls % kPool];
    const auto t0 = Clock::now();
    const BoundedLsqResult r = solver.Solve(p.C, p.d, p.lo, p.hi, &x);
    samples.Add(Clock::now() - t0);
    benchmark::DoNotOptimize(x.data());
    iterations += r.iterations;
    ++calls;
  }
  samples.Report(&state);
  state.counters["mean_iter"] = double(iterations) / calls;
}
BENCHMARK(BM_BoundedLsq);

// CoP fit inputs like the controller's: 220 +- 200 N per foot inside 0.6 of the
// friction cone, soles tilted up to 0.4 rad, kdot_m,d ~ N(0, 15 N m).
std::vector<CopFitInput> CopPool(int num_feet) {
  std::mt19937 rng(104 + num_feet);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::normal_distribution<double> normal(0.0, 15.0);
  std::vector<CopFitInput> pool(kPool);
  for (CopFitInput& in : pool) {
    for (auto& foot : in.feet) {
      foot.in_contact = true;
      foot.mu = 0.65 + 0.35 * uni(rng);
      foot.R_WS = (Eigen::AngleAxisd(M_PI * uni(rng), Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(0.4 * uni(rng), Vector3d::UnitX()) *
                   Eigen::AngleAxisd(0.4 * uni(rng), Vector3d::UnitY()))
                      .toRotationMatrix();
      const double fz = 220 + 200 * uni(rng);
      const double ft = 0.6 * foot.mu * fz;
      foot.f_W = foot.R_WS * Vector3d(ft * uni(rng), ft * uni(rng), fz);
    }
    if (num_feet == 1) in.feet[1].in_contact = false;
    in.kdot_m_desired = Vector3d(normal(rng), normal(rng), 0.3 * normal(rng));
  }
  return pool;
}

struct CeresSetting {
  const char* name;
  CopCeresOptions options;
};

std::vector<CeresSetting> CeresSettings() {
  using LS = CopCeresOptions::LinearSolver;
  using TR = CopCeresOptions::TrustRegion;
  std::vector<CeresSetting> s;
  auto add = [&](const char* name, LS ls, TR tr, int max_it, double tol_scale, bool line_search,
                 bool polish) {
    CopCeresOptions o;
    o.linear_solver = ls;
    o.trust_region = tr;
    o.max_iterations = max_it;
    // Ceres' defaults (1e-6, 1e-10, 1e-8) times tol_scale.
    o.function_tolerance = 1e-6 * tol_scale;
    o.gradient_tolerance = 1e-10 * tol_scale;
    o.parameter_tolerance = 1e-8 * tol_scale;
    o.projected_line_search = line_search;
    o.polish = polish;
    s.push_back({name, o});
  };
  const TR lm = TR::kLevenbergMarquardt;
  add("QR/LM/tol1/50/LS", LS::kDenseQr, lm, 50, 1, true, false);
  add("QR/LM/tol1/50/LS+polish", LS::kDenseQr, lm, 50, 1, true, true);
  add("QR/LM/tol1/50", LS::kDenseQr, lm, 50, 1, false, false);
  add("QR/LM/tol1/50+polish", LS::kDenseQr, lm, 50, 1, false, true);
  add("Chol/LM/tol1/50", LS::kDenseNormalCholesky, lm, 50, 1, false, false);
  add("Chol/LM/tol1/50+polish", LS::kDenseNormalCholesky, lm, 50, 1, false, true);
  add("QR/Dogleg/tol1/50", LS::kDenseQr, TR::kDogleg, 50, 1, false, false);
  add("QR/Dogleg/tol1/50+polish", LS::kDenseQr, TR::kDogleg, 50, 1, false, true);
  add("QR/LM/tol1e-7/500", LS::kDenseQr, lm, 500, 1e-7, false, false);
  add("Chol/LM/tol1e-7/500", LS::kDenseNormalCholesky, lm, 500, 1e-7, false, false);
  add("QR/LM/tol1e3/50+polish", LS::kDenseQr, lm, 50, 1e3, false, true);
  add("QR/LM/tol1/10+polish(default)", LS::kDenseQr, lm, 10, 1, false, true);
  add("QR/LM/tol1/3+polish", LS::kDenseQr, lm, 3, 1, false, true);
  add("QR/LM/tol1/1+polish", LS::kDenseQr, lm, 1, 1, false, true);
  return s;
}

// range(0): feet in contact; range(1): -1 = active-set backend, else index into CeresSettings.
void BM_CopFit(benchmark::State& state) {
  const int num_feet = static_cast<int>(state.range(0));
  const int setting = static_cast<int>(state.range(1));
  const auto pool = CopPool(num_feet);
  const CopFitParams params = CopFitParams::FromModel(RobotModel::Default());
  CopFit fit(params);
  // Exact optimum of every problem, for the distance of each Ceres setting from it.
  std::vector<double> optimum(kPool);
  std::vector<CopFit::Eta> eta_opt(kPool);
  for (int i = 0; i < kPool; ++i) {
    CopFitResult r;
    fit.Fit(pool[i], CopSolver::kActiveSet, &r);
    optimum[i] = r.cost;
    eta_opt[i] = r.eta;
  }
  CopSolver solver = CopSolver::kActiveSet;
  if (setting >= 0) {
    const auto settings = CeresSettings();
    fit.SetCeresOptions(settings[setting].options);
    state.SetLabel(settings[setting].name);
    solver = CopSolver::kCeres;
  } else {
    state.SetLabel("active-set");
  }
  Samples samples;
  long calls = 0, kkt_fail = 0, ceres_iterations = 0, polish = 0;
  double gap_sum = 0, gap_max = 0, eta_max = 0, kkt_max = 0;
  CopFitResult r;
  for (auto _ : state) {
    const int i = static_cast<int>(calls % kPool);
    const auto t0 = Clock::now();
    fit.Fit(pool[i], solver, &r);
    samples.Add(Clock::now() - t0);
    const double gap = r.cost - optimum[i];
    gap_sum += gap;
    gap_max = std::max(gap_max, gap);
    eta_max = std::max(eta_max, (r.eta - eta_opt[i]).cwiseAbs().maxCoeff());
    kkt_max = std::max(kkt_max, r.kkt_violation);
    kkt_fail += !r.kkt_ok;
    ceres_iterations += r.ceres_iterations;
    polish += r.active_set_iterations;
    ++calls;
  }
  samples.Report(&state);
  state.counters["kkt_fail_%"] = 100.0 * kkt_fail / calls;
  state.counters["kkt_max"] = kkt_max;
  state.counters["gap_mean"] = gap_sum / calls;
  state.counters["gap_max"] = gap_max;
  state.counters["eta_err_max"] = eta_max;
  state.counters["ceres_it"] = double(ceres_iterations) / calls;
  state.counters["as_it"] = double(polish) / calls;
}
BENCHMARK(BM_CopFit)
    ->ArgsProduct({{2, 1}, {-1, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13}})
    ->ArgNames({"feet", "setting"});

}  // namespace
}  // namespace mbc

BENCHMARK_MAIN();
