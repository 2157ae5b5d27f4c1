#include "mbc/controller/bounded_lsq.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mbc {

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

}  // namespace

bool BoundedLsq::CheckInput(const Eigen::Ref<const Eigen::MatrixXd>& C,
                            const Eigen::Ref<const Eigen::VectorXd>& d,
                            const Eigen::Ref<const Eigen::VectorXd>& lo,
                            const Eigen::Ref<const Eigen::VectorXd>& hi) const {
  const int m = static_cast<int>(C.rows());
  const int n = static_cast<int>(C.cols());
  if (m < 1 || n < 1 || m > kSolverMaxRows || n > kSolverMaxCols || d.size() != m ||
      lo.size() != n || hi.size() != n) {
    return false;
  }
  if (!C.allFinite() || !d.allFinite()) return false;
  for (int j = 0; j < n; ++j) {
    // NaN fails every comparison; an infinite bound is allowed on its own side only.
    if (!(lo(j) <= hi(j)) || lo(j) == std::numeric_limits<double>::infinity() ||
        hi(j) == -std::numeric_limits<double>::infinity()) {
      return false;
    }
  }
  return true;
}

BoundedLsqResult BoundedLsq::Solve(const Eigen::Ref<const Eigen::MatrixXd>& C,
                                   const Eigen::Ref<const Eigen::VectorXd>& d,
                                   const Eigen::Ref<const Eigen::VectorXd>& lo,
                                   const Eigen::Ref<const Eigen::VectorXd>& hi, Vector* x) {
  const int n = static_cast<int>(C.cols());
  x->setZero(std::clamp(n, 0, kSolverMaxCols));
  if (!CheckInput(C, d, lo, hi)) return BoundedLsqResult{};
  num_free_ = 0;
  for (int j = 0; j < n; ++j) {
    if (std::isfinite(lo(j))) {
      (*x)(j) = lo(j);
      state_[j] = VariableState::kAtLower;
    } else if (std::isfinite(hi(j))) {
      (*x)(j) = hi(j);
      state_[j] = VariableState::kAtUpper;
    } else {
      state_[j] = VariableState::kHeld;
    }
  }
  return Run(C, d, lo, hi, x);
}

BoundedLsqResult BoundedLsq::SolveFrom(const Eigen::Ref<const Eigen::MatrixXd>& C,
                                       const Eigen::Ref<const Eigen::VectorXd>& d,
                                       const Eigen::Ref<const Eigen::VectorXd>& lo,
                                       const Eigen::Ref<const Eigen::VectorXd>& hi,
                                       double bound_tolerance, Vector* x) {
  const int n = static_cast<int>(C.cols());
  if (!CheckInput(C, d, lo, hi) || x->size() != n) {
    x->setZero(std::clamp(n, 0, kSolverMaxCols));
    return BoundedLsqResult{};
  }
  num_free_ = 0;
  for (int j = 0; j < n; ++j) {
    double& xj = (*x)(j);
    if (!std::isfinite(xj)) xj = std::isfinite(lo(j)) ? lo(j) : std::isfinite(hi(j)) ? hi(j) : 0.0;
    xj = std::clamp(xj, lo(j), hi(j));
    if (lo(j) == hi(j) || xj - lo(j) <= bound_tolerance) {
      xj = lo(j);
      state_[j] = VariableState::kAtLower;
    } else if (hi(j) - xj <= bound_tolerance) {
      xj = hi(j);
      state_[j] = VariableState::kAtUpper;
    } else {
      state_[j] = VariableState::kFree;
      free_[num_free_++] = j;
    }
  }
  return Run(C, d, lo, hi, x);
}

// The active-set iteration. On entry x is feasible, state_ and free_ agree with it.
void BoundedLsq::RefactorFree(const Eigen::Ref<const Eigen::MatrixXd>& C, int from) {
  int kept = from;
  for (int p = from; p < num_free_; ++p) {
    const int j = free_[p];
    if (qr_.Append(C.col(j))) {
      free_[kept++] = j;
    } else {
      state_[j] = VariableState::kHeld;
    }
  }
  num_free_ = kept;
}

BoundedLsqResult BoundedLsq::Run(const Eigen::Ref<const Eigen::MatrixXd>& C,
                                 const Eigen::Ref<const Eigen::VectorXd>& d,
                                 const Eigen::Ref<const Eigen::VectorXd>& lo,
                                 const Eigen::Ref<const Eigen::VectorXd>& hi, Vector* x_out) {
  BoundedLsqResult result;
  Vector& x = *x_out;
  const int m = static_cast<int>(C.rows());
  const int n = static_cast<int>(C.cols());
  const double c_norm = C.norm();
  const double d_norm = d.norm();
  rejected_.fill(false);

  // Factor the free columns; a dependent one is held where it stands.
  qr_.Reset(m);
  RefactorFree(C, 0);

  // z_ = argmin ||C_F z - (d - C_H x_H)||, the held variables at their values.
  auto solve_free = [&]() {
    rhs_.head(m) = d;
    for (int j = 0; j < n; ++j) {
      if (state_[j] != VariableState::kFree && x(j) != 0) rhs_.head(m) -= x(j) * C.col(j);
    }
    qr_.Solve(rhs_.head(m), &z_);
  };

  // Moves x towards z_ while the free variables stay feasible, holding the
  // variables that reach a bound, until z_ itself is feasible. False at the cap.
  auto walk = [&]() {
    for (;;) {
      bool feasible = true;
      for (int p = 0; p < num_free_; ++p) {
        const int j = free_[p];
        feasible = feasible && z_(p) >= lo(j) && z_(p) <= hi(j);
      }
      if (feasible) {
        for (int p = 0; p < num_free_; ++p) x(free_[p]) = z_(p);
        return true;
      }
      if (result.iterations >= options_.max_iterations) return false;
      ++result.iterations;
      double alpha = 1.0;
      int blocking = -1;
      for (int p = 0; p < num_free_; ++p) {
        const int j = free_[p];
        double a = 2.0;
        if (z_(p) < lo(j)) {
          const double gap = x(j) - z_(p);
          a = gap > 0 ? (x(j) - lo(j)) / gap : 0.0;
        } else if (z_(p) > hi(j)) {
          const double gap = z_(p) - x(j);
          a = gap > 0 ? (hi(j) - x(j)) / gap : 0.0;
        }
        if (a <= 1.0 && (blocking < 0 || a < alpha)) {
          alpha = a;
          blocking = p;
        }
      }
      for (int p = 0; p < num_free_; ++p) {
        const int j = free_[p];
        x(j) = std::clamp(x(j) + alpha * (z_(p) - x(j)), lo(j), hi(j));
      }
      // Hold the blocking variable, and any other that reached its bound too.
      int first_removed = num_free_;
      int kept = 0;
      for (int p = 0; p < num_free_; ++p) {
        const int j = free_[p];
        const double tol_j = 8 * kEps * std::max(std::abs(x(j)), 1.0);
        if (p == blocking ? z_(p) < lo(j) : (z_(p) < lo(j) && x(j) - lo(j) <= tol_j)) {
          x(j) = lo(j);
          state_[j] = VariableState::kAtLower;
        } else if (p == blocking || (z_(p) > hi(j) && hi(j) - x(j) <= tol_j)) {
          x(j) = hi(j);
          state_[j] = VariableState::kAtUpper;
        } else {
          free_[kept++] = j;
          continue;
        }
        first_removed = std::min(first_removed, p);
      }
      num_free_ = kept;
      // Refactor from the first removed position; the leading columns keep their factor.
      qr_.Truncate(first_removed);
      RefactorFree(C, first_removed);
      solve_free();
    }
  };

  if (num_free_ > 0) {
    solve_free();
    if (!walk()) {
      result.status = BoundedLsqStatus::kIterationLimit;
      return result;
    }
  }

  for (;;) {
    // g = C^T (C x - d), and its rounding level.
    rhs_.head(m) = -d;
    double scale = d_norm;
    for (int j = 0; j < n; ++j) {
      if (x(j) != 0) {
        rhs_.head(m) += x(j) * C.col(j);
        scale += std::abs(x(j)) * C.col(j).norm();
      }
    }
    for (int j = 0; j < n; ++j) g_(j) = C.col(j).dot(rhs_.head(m));
    // Kept near the rounding level: with a weak regularisation (eps^2 = 1e-4 in
    // the CoP problem) a looser test leaves x visibly short of the optimum. A
    // release caused by rounding is caught by the rejection rule below.
    const double g_tolerance = 10.0 * kEps * c_norm * scale;

    // The held variable that most violates its KKT sign.
    int t = -1;
    double violation_max = g_tolerance;
    for (int j = 0; j < n; ++j) {
      if (state_[j] == VariableState::kFree || rejected_[j] || lo(j) == hi(j)) continue;
      const double v = state_[j] == VariableState::kAtLower   ? -g_(j)
                       : state_[j] == VariableState::kAtUpper ? g_(j)
                                                              : std::abs(g_(j));
      if (v > violation_max) {
        violation_max = v;
        t = j;
      }
    }
    if (t < 0) {
      result.status = BoundedLsqStatus::kConverged;
      return result;
    }
    if (result.iterations >= options_.max_iterations) {
      result.status = BoundedLsqStatus::kIterationLimit;
      return result;
    }
    ++result.iterations;

    // Release t unless its column is dependent on the free set or its
    // least-squares value moves against its gradient (rounding; avoids cycling).
    if (!qr_.Append(C.col(t))) {
      rejected_[t] = true;
      continue;
    }
    const VariableState previous = state_[t];
    state_[t] = VariableState::kFree;
    free_[num_free_++] = t;
    solve_free();
    const double step = z_(num_free_ - 1) - x(t);
    if (!(step * -g_(t) > 0)) {
      --num_free_;
      qr_.Truncate(num_free_);
      state_[t] = previous;
      rejected_[t] = true;
      continue;
    }
    if (!walk()) {
      result.status = BoundedLsqStatus::kIterationLimit;
      return result;
    }
    rejected_.fill(false);
  }
}

double BoxKktViolation(const Eigen::Ref<const Eigen::MatrixXd>& C,
                       const Eigen::Ref<const Eigen::VectorXd>& d,
                       const Eigen::Ref<const Eigen::VectorXd>& lo,
                       const Eigen::Ref<const Eigen::VectorXd>& hi,
                       const Eigen::Ref<const Eigen::VectorXd>& x, double bound_tolerance) {
  const int n = static_cast<int>(C.cols());
  double violation = 0;
  for (int j = 0; j < n; ++j) {
    double r_dot_c = 0;  // g_j = c_j^T (C x - d), without a temporary
    for (int i = 0; i < C.rows(); ++i) {
      double r_i = -d(i);
      for (int k = 0; k < n; ++k) r_i += C(i, k) * x(k);
      r_dot_c += C(i, j) * r_i;
    }
    const double g = r_dot_c;
    const bool at_lower = x(j) - lo(j) <= bound_tolerance;
    const bool at_upper = hi(j) - x(j) <= bound_tolerance;
    double v = 0;
    if (at_lower && at_upper) {
      v = 0;
    } else if (at_lower) {
      v = std::max(0.0, -g);
    } else if (at_upper) {
      v = std::max(0.0, g);
    } else {
      v = std::abs(g);
    }
    v = std::max({v, lo(j) - x(j), x(j) - hi(j)});
    if (!(v <= violation)) violation = std::isnan(v) ? std::numeric_limits<double>::infinity() : v;
  }
  return violation;
}

}  // namespace mbc
