#include "mbc/controller/cop_fit.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <ceres/ceres.h>
#include <glog/logging.h>

namespace mbc {

namespace {

// A variable this close to a bound counts as on it (Ceres projects exactly).
constexpr double kBoundTolerance = 1e-10;

}  // namespace

CopFitParams CopFitParams::FromModel(const RobotModel& model) {
  CopFitParams params;
  for (Foot f : kFeet) {
    const ModelFoot& foot = model.foot(f);
    CopFootGeometry& g = params.feet[index(f)];
    g.p_AS_A = foot.X_AS.translation();
    g.sole_length = foot.sole_length;
    g.sole_width = foot.sole_width;
  }
  return params;
}

// The residual r(eta) = C eta - d of Eq. (13), reading C and d in place from
// the CopFit that owns them, so the problem is built once.
template <int kR, int kC>
class CopCostFunction final : public ceres::SizedCostFunction<kR, kC> {
 public:
  using MatrixType = Eigen::Matrix<double, kR, kC>;
  using ResidualType = Eigen::Matrix<double, kR, 1>;
  CopCostFunction(const MatrixType* C, const ResidualType* d) : C_(C), d_(d) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Map<const Eigen::Matrix<double, kC, 1>> eta(parameters[0]);
    Eigen::Map<ResidualType> r(residuals);
    r.noalias() = *C_ * eta;
    r -= *d_;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, kR, kC, Eigen::RowMajor>> J(jacobians[0]);
      J = *C_;
    }
    return true;
  }

 private:
  const MatrixType* C_;
  const ResidualType* d_;
};

// One Ceres problem with one parameter block of kC values, built once.
template <int kR, int kC>
struct CeresBlockProblem {
  CeresBlockProblem(const Eigen::Matrix<double, kR, kC>* C, const Eigen::Matrix<double, kR, 1>* d)
      : cost(C, d), problem(ProblemOptions()) {
    std::fill(std::begin(x), std::end(x), 0.0);
    problem.AddResidualBlock(&cost, nullptr, static_cast<double*>(x));
  }

  static ceres::Problem::Options ProblemOptions() {
    ceres::Problem::Options o;
    o.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    o.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    return o;
  }

  // Starts at x0, with the bounds given (lo < hi), and returns the steps taken.
  template <typename Vec>
  int Solve(const ceres::Solver::Options& options, const Vec& x0, const Vec& lo, const Vec& hi,
            ceres::Solver::Summary* summary, Vec* x_out) {
    for (int j = 0; j < kC; ++j) {
      x[j] = x0(j);
      problem.SetParameterLowerBound(x, j, lo(j));
      problem.SetParameterUpperBound(x, j, hi(j));
    }
    ceres::Solve(options, &problem, summary);
    for (int j = 0; j < kC; ++j) (*x_out)(j) = std::clamp(x[j], lo(j), hi(j));
    return static_cast<int>(summary->iterations.size()) - 1;  // entry 0 is the start point
  }

  CopCostFunction<kR, kC> cost;
  ceres::Problem problem;
  double x[kC];
};

struct CopFit::CeresBackend {
  CeresBackend(const Matrix* C, const RowVector* d, const SingleMatrix* C1,
               const SingleRowVector* d1)
      : both(C, d), single(C1, d1) {
    // logging_type = SILENT does not reach every line: Ceres' trust-region
    // loop LOG(ERROR)s "Terminating: Number of consecutive invalid steps ..."
    // when it gives up, from inside the tick. Only glog's own threshold stops
    // that (set here, at start-up; FATAL still prints). The condition is
    // counted in CopFitResult::ceres_failed instead.
    if (FLAGS_minloglevel < google::GLOG_FATAL) FLAGS_minloglevel = google::GLOG_FATAL;
  }

  void SetOptions(const CopCeresOptions& o) {
    if (!(o.max_iterations >= 1) || !(o.function_tolerance >= 0) || !(o.gradient_tolerance >= 0) ||
        !(o.parameter_tolerance >= 0)) {
      throw std::invalid_argument(
          "CopCeresOptions: max_iterations must be >= 1 and the tolerances >= 0 (max_iterations " +
          std::to_string(o.max_iterations) + ")");
    }
    options = ceres::Solver::Options();
    options.minimizer_type = ceres::TRUST_REGION;
    options.linear_solver_type = o.linear_solver == CopCeresOptions::LinearSolver::kDenseQr
                                     ? ceres::DENSE_QR
                                     : ceres::DENSE_NORMAL_CHOLESKY;
    options.trust_region_strategy_type =
        o.trust_region == CopCeresOptions::TrustRegion::kLevenbergMarquardt
            ? ceres::LEVENBERG_MARQUARDT
            : ceres::DOGLEG;
    options.dense_linear_algebra_library_type = ceres::EIGEN;
    options.max_num_iterations = o.max_iterations;
    options.function_tolerance = o.function_tolerance;
    options.gradient_tolerance = o.gradient_tolerance;
    options.parameter_tolerance = o.parameter_tolerance;
    options.max_num_line_search_step_size_iterations = o.projected_line_search ? 20 : 0;
    options.num_threads = 1;
    options.logging_type = ceres::SILENT;
    options.minimizer_progress_to_stdout = false;
    std::string message;
    if (!options.IsValid(&message)) {
      throw std::invalid_argument("CopCeresOptions rejected by Ceres: " + message);
    }
    polish = o.polish;
  }

  CeresBlockProblem<kRows, kCols> both;  // double support, eta (6)
  CeresBlockProblem<6, 3> single;        // single support, the loaded foot's (d_x, d_y, tau_n)
  ceres::Solver::Options options;
  ceres::Solver::Summary summary;
  bool polish = true;
};

namespace {

const CopFitParams& Checked(const CopFitParams& p) {
  auto fail = [](const std::string& what, double value) {
    throw std::invalid_argument("CopFitParams: " + what + " = " + std::to_string(value));
  };
  for (int i = 0; i < kNumFeet; ++i) {
    const CopFootGeometry& g = p.feet[i];
    const std::string foot = std::string("feet[") + name(static_cast<Foot>(i)) + "].";
    if (!(g.sole_length > 0) || !std::isfinite(g.sole_length)) {
      fail(foot + "sole_length", g.sole_length);
    }
    if (!(g.sole_width > 0) || !std::isfinite(g.sole_width))
      fail(foot + "sole_width", g.sole_width);
    // The ankle must be above the sole plane for eta_d (and Eq. 12's h) to make sense.
    if (!(g.p_AS_A.z() < 0) || !g.p_AS_A.allFinite()) fail(foot + "p_AS_A.z", g.p_AS_A.z());
  }
  if (!(p.epsilon > 0) || !std::isfinite(p.epsilon)) fail("epsilon", p.epsilon);
  if (!(p.min_normal_force >= 0)) fail("min_normal_force", p.min_normal_force);
  if (!(p.torsion_radius > 0)) fail("torsion_radius", p.torsion_radius);
  if (!(p.kkt_tolerance > 0)) fail("kkt_tolerance", p.kkt_tolerance);
  if (!(p.max_active_set_iterations >= 1)) {
    fail("max_active_set_iterations", p.max_active_set_iterations);
  }
  return p;
}

}  // namespace

CopFit::CopFit(const CopFitParams& params)
    : params_(Checked(params)),
      active_set_(BoundedLsq::Options{params.max_active_set_iterations}),
      ceres_(std::make_unique<CeresBackend>(&C_, &d_, &C1_, &d1_)) {
  for (auto& c : c_W_) c.setZero();
  x_.setZero(kCols);
  ceres_->SetOptions(params_.ceres);
}

CopFit::~CopFit() = default;

void CopFit::SetCeresOptions(const CopCeresOptions& options) {
  params_.ceres = options;
  ceres_->SetOptions(options);
}

// Eq. (12) for each foot i (axes of the sole frame S = axes of the ankle frame A):
//   tau_i = (R_i p_AC) x f_i + R_i z tau_n,i,  p_AC = p_AS + (d_x, d_y, 0),
// which is linear in eta_i = (d_x, d_y, tau_n):
//   tau_i = Psi_i eta_i + c_i,  Psi_i = [(R_i x) x f_i, (R_i y) x f_i, R_i z],
//   c_i = (R_i p_AS) x f_i.
// Eq. (13) is then min ||Psi eta + c - k̇m,d||^2 + eps^2 ||eta - eta_d||^2.
bool CopFit::Build(const CopFitInput& input) {
  if (!input.kdot_m_desired.allFinite()) return false;
  for (const CopFootInput& foot : input.feet) {
    if (!foot.f_W.allFinite() || !foot.R_WS.allFinite() || !std::isfinite(foot.mu) || foot.mu < 0) {
      return false;
    }
  }
  const double eps = params_.epsilon;
  C_.setZero();
  d_.setZero();
  Eigen::Vector3d target = input.kdot_m_desired;
  for (int i = 0; i < kNumFeet; ++i) {
    const CopFootInput& foot = input.feet[i];
    const CopFootGeometry& geom = params_.feet[i];
    const int k = 3 * i;
    const Eigen::Vector3d f_S = foot.R_WS.transpose() * foot.f_W;
    loaded_[i] = foot.in_contact && f_S.z() > params_.min_normal_force;
    if (!loaded_[i]) {
      c_W_[i].setZero();
      lo_.segment<3>(k).setZero();
      hi_.segment<3>(k).setZero();
      eta_d_.segment<3>(k).setZero();
      continue;
    }
    const Eigen::Vector3d& f = foot.f_W;
    C_.block<3, 1>(0, k) = foot.R_WS.col(0).cross(f);
    C_.block<3, 1>(0, k + 1) = foot.R_WS.col(1).cross(f);
    C_.block<3, 1>(0, k + 2) = foot.R_WS.col(2);
    c_W_[i] = (foot.R_WS * geom.p_AS_A).cross(f);
    target -= c_W_[i];

    const double half_l = 0.5 * geom.sole_length;
    const double half_w = 0.5 * geom.sole_width;
    const double tau_n_max = params_.NormalMomentLimit(foot.mu, f_S.z());
    lo_.segment<3>(k) << -half_l, -half_w, -tau_n_max;
    hi_.segment<3>(k) << half_l, half_w, tau_n_max;
    // eta_d: the sole point on the line through the ankle along f (tau_i = 0
    // there with tau_n = 0). The ankle is at -p_AS in the sole frame; the line
    // -p_AS + s f_S meets the sole plane z = 0 at s = p_AS,z / f_S,z.
    const double s = geom.p_AS_A.z() / f_S.z();
    const Eigen::Vector2d d_zero = -geom.p_AS_A.head<2>() + s * f_S.head<2>();
    eta_d_(k) = std::clamp(d_zero.x(), -half_l, half_l);
    eta_d_(k + 1) = std::clamp(d_zero.y(), -half_w, half_w);
    eta_d_(k + 2) = 0;
    for (int j = k; j < k + 3; ++j) {
      C_(3 + j, j) = eps;
      d_(3 + j) = eps * eta_d_(j);
    }
  }
  d_.head<3>() = target;
  return true;
}

void CopFit::Fit(const CopFitInput& input, CopFitResult* result) {
  Fit(input, params_.solver, result);
}

void CopFit::Fit(const CopFitInput& input, CopSolver solver, CopFitResult* result) {
  *result = CopFitResult();
  if (!Build(input)) {
    result->status = CopFitStatus::kInvalidInput;
    return;
  }
  const int num_loaded = static_cast<int>(loaded_[0]) + static_cast<int>(loaded_[1]);
  bool solver_ok = true;
  x_.setZero(kCols);
  if (num_loaded == 2) {
    solver_ok = SolveBox(solver, &ceres_->both, C_, d_, lo_, hi_, eta_d_, result, &x_);
  } else if (num_loaded == 1) {
    // Single support: the 6 x 3 problem of the loaded foot (its Psi over eps I).
    const int k = loaded_[0] ? 0 : 3;
    C1_.topRows<3>() = C_.block<3, 3>(0, k);
    C1_.bottomRows<3>() = C_.block<3, 3>(3 + k, k);
    d1_.head<3>() = d_.head<3>();
    d1_.tail<3>() = d_.segment<3>(3 + k);
    const SingleEta lo1 = lo_.segment<3>(k), hi1 = hi_.segment<3>(k), eta_d1 = eta_d_.segment<3>(k);
    x1_.setZero(3);
    solver_ok = SolveBox(solver, &ceres_->single, C1_, d1_, lo1, hi1, eta_d1, result, &x1_);
    x_.segment<3>(k) = x1_;
  }
  result->eta = x_;
  result->kkt_violation = BoxKktViolation(C_, d_, lo_, hi_, result->eta, kBoundTolerance);
  result->kkt_ok = result->kkt_violation <= params_.kkt_tolerance;
  result->status =
      solver_ok && result->kkt_ok ? CopFitStatus::kConverged : CopFitStatus::kNotConverged;
  Finish(input, result);
}

template <typename Problem, typename Mat, typename Vec, typename EtaType>
bool CopFit::SolveBox(CopSolver solver, Problem* problem, const Mat& C, const Vec& d,
                      const EtaType& lo, const EtaType& hi, const EtaType& start,
                      CopFitResult* result, BoundedLsq::Vector* x) {
  if (solver == CopSolver::kActiveSet) {
    *x = start;
    const BoundedLsqResult r = active_set_.SolveFrom(C, d, lo, hi, kBoundTolerance, x);
    result->active_set_iterations = r.iterations;
    return r.status == BoundedLsqStatus::kConverged;
  }
  EtaType x_ceres;
  result->ceres_iterations =
      problem->Solve(ceres_->options, start, lo, hi, &ceres_->summary, &x_ceres);
  result->ceres_failed = ceres_->summary.termination_type == ceres::FAILURE;
  *x = x_ceres;
  if (!ceres_->polish) return ceres_->summary.IsSolutionUsable();
  const BoundedLsqResult r = active_set_.SolveFrom(C, d, lo, hi, kBoundTolerance, x);
  result->active_set_iterations = r.iterations;
  return r.status == BoundedLsqStatus::kConverged;
}

void CopFit::Finish(const CopFitInput& input, CopFitResult* result) const {
  result->cost = (C_ * result->eta - d_).squaredNorm();
  result->kdot_m.setZero();
  for (int i = 0; i < kNumFeet; ++i) {
    CopFootResult& out = result->feet[i];
    out.loaded = loaded_[i];
    if (!loaded_[i]) continue;
    const CopFootInput& foot = input.feet[i];
    const Eigen::Index at = 3 * static_cast<Eigen::Index>(i);  // eta = (c_x, c_y, tau_n) per foot
    out.cop_S = result->eta.segment<2>(at);
    out.normal_moment = result->eta(at + 2);
    out.p_AC_A = params_.feet[i].p_AS_A + Eigen::Vector3d(out.cop_S.x(), out.cop_S.y(), 0);
    // Eq. (12)
    out.ankle_torque_W =
        (foot.R_WS * out.p_AC_A).cross(foot.f_W) + foot.R_WS.col(2) * out.normal_moment;
    result->kdot_m += out.ankle_torque_W;  // Eq. (8)
  }
}

}  // namespace mbc
