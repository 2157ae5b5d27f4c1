#include "mbc/controller/priority_nnls.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mbc {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
// A level-2 step that lowers ||C x - d|| by less than this share of the
// problem's scale (||C|| ||x|| + ||d||) is rounding: x is optimal on its face.
constexpr double kStepTolerance = 1e-11;
// A held column's multiplier above -kMultiplierTolerance ||C|| scale is >= 0.
constexpr double kMultiplierTolerance = 1e-10;
// A step component this small against the largest does not block.
constexpr double kBlockTolerance = 1e-12;

}  // namespace

PriorityNnls::PriorityNnls() : PriorityNnls(Options{}) {}

PriorityNnls::PriorityNnls(const Options& options)
    : options_(options),
      nnls_(Nnls::Options{options.max_iterations}),
      et_qr_(kSolverMaxCols, kSolverMaxRows),
      m_cod_(kSolverMaxRows, kSolverMaxCols) {
  et_qr_.setThreshold(kDependenceTolerance);
  m_cod_.setThreshold(kDependenceTolerance);
  basis_.setZero();
}

void PriorityNnls::CompleteRank(const Eigen::Ref<const Eigen::MatrixXd>& B, int n) {
  const int m1 = static_cast<int>(B.rows());
  int rank = 0;
  // Gram-Schmidt (twice) of column j against the basis held; true when it adds a direction.
  auto add = [&](int j) {
    if (rank >= m1) return false;
    auto v = basis_.col(rank).head(m1);
    v = B.col(j);
    const double norm = v.norm();
    for (int pass = 0; pass < 2; ++pass) {
      for (int k = 0; k < rank; ++k) {
        const auto e = basis_.col(k).head(m1);
        v -= e.dot(v) * e;
      }
    }
    const double rest = v.norm();
    if (!(rest > kDependenceTolerance * norm)) return false;
    v /= rest;
    ++rank;
    return true;
  };
  for (int j = 0; j < n; ++j) {
    if (!fixed_[j] && !held_[j]) add(j);
  }
  for (int j = 0; j < n; ++j) {
    if (held_[j] && add(j)) held_[j] = false;
  }
}

PriorityNnlsResult PriorityNnls::Solve(const Eigen::Ref<const Eigen::MatrixXd>& B,
                                       const Eigen::Ref<const Eigen::VectorXd>& b,
                                       const Eigen::Ref<const Eigen::MatrixXd>& C,
                                       const Eigen::Ref<const Eigen::VectorXd>& d, Vector* x) {
  PriorityNnlsResult result;
  const int m1 = static_cast<int>(B.rows());
  const int n = static_cast<int>(B.cols());
  const int m2 = static_cast<int>(C.rows());
  const bool sizes_ok = m1 >= 1 && n >= 1 && m1 <= kSolverMaxRows && n <= kSolverMaxCols &&
                        b.size() == m1 && m2 <= kSolverMaxRows && C.cols() == n && d.size() == m2;
  x->setZero(std::clamp(n, 0, kSolverMaxCols));
  if (!sizes_ok || !B.allFinite() || !b.allFinite() || !C.allFinite() || !d.allFinite()) {
    result.status = PriorityNnlsStatus::kInvalidInput;
    return result;
  }

  // Level 1.
  result.primary = nnls_.Solve(B, b, x);
  if (result.primary.status != NnlsStatus::kConverged) {
    result.status = result.primary.status == NnlsStatus::kIterationLimit
                        ? PriorityNnlsStatus::kIterationLimit
                        : PriorityNnlsStatus::kInvalidInput;
    return result;
  }
  Vector& xv = *x;
  y_.noalias() = B * xv;
  residual_ = b - y_;
  const double r_norm = residual_.norm();
  result.primary_residual = r_norm;
  // Columns with w_j = B_j^T r < 0 are zero in every level-1 minimiser (F's complement).
  const double rounding = 10.0 * kEps * B.norm() * b.norm();
  for (int j = 0; j < n; ++j) {
    const double w = B.col(j).dot(residual_);
    const bool used = xv(j) > 0;
    fixed_[j] = !used && w < -(kDependenceTolerance * B.col(j).norm() * r_norm + rounding);
    held_[j] = !fixed_[j] && !used;
    rejected_[j] = false;
  }
  if (m2 == 0) {
    result.status = PriorityNnlsStatus::kConverged;
    return result;
  }
  CompleteRank(B, n);

  // Level 2: primal active set on F from x1, B_F x_F = B x1 held by every step.
  const double c_norm = C.norm();
  int released = -1;  // the column freed last, until x moves
  for (;;) {
    num_free_ = 0;
    for (int j = 0; j < n; ++j) {
      if (!fixed_[j] && !held_[j]) free_[num_free_++] = j;
    }
    const int p = num_free_;
    residual_ = d;
    residual_.noalias() -= C * xv;  // d - C x
    const double scale = c_norm * xv.norm() + d.norm();

    // The step: least squares on the null space N of B_P (B_P^T = Q R Pi^T,
    // N = Q's columns past the rank).
    int rank = 0;
    if (p > 0) {
      Et_.resize(p, m1);
      for (int k = 0; k < p; ++k) Et_.row(k) = B.col(free_[k]).transpose();
      et_qr_.compute(Et_);
      rank = static_cast<int>(et_qr_.rank());
    }
    const int q = p - rank;
    step_.setZero(n);
    double decrease = 0;
    if (q > 0) {
      Q_ = et_qr_.householderQ();
      M_.setZero(m2, q);
      for (int k = 0; k < p; ++k) M_.noalias() += C.col(free_[k]) * Q_.block(k, rank, 1, q);
      m_cod_.compute(M_);
      u_ = m_cod_.solve(residual_);
      for (int k = 0; k < p; ++k) step_(free_[k]) = Q_.row(k).tail(q).dot(u_);
      decrease = (M_ * u_).norm();
    }

    if (!(decrease > kStepTolerance * scale)) {
      // x is optimal on its face. Multipliers of the held columns:
      // g = C^T (C x - d) = B_P^T nu on P, lambda_j = g_j - B_j^T nu.
      gradient_.noalias() = C.transpose() * residual_;
      gradient_ = -gradient_;
      nu_.setZero(m1);
      if (p > 0) {
        g_free_.resize(p);
        for (int k = 0; k < p; ++k) g_free_(k) = gradient_(free_[k]);
        nu_ = et_qr_.solve(g_free_);
      }
      int release = -1;
      double most_negative = -kMultiplierTolerance * c_norm * scale;
      for (int j = 0; j < n; ++j) {
        if (!held_[j] || rejected_[j]) continue;
        const double lambda = gradient_(j) - B.col(j).dot(nu_);
        if (lambda < most_negative) {
          most_negative = lambda;
          release = j;
        }
      }
      if (release < 0) {
        result.status = PriorityNnlsStatus::kConverged;
        return result;
      }
      if (result.iterations >= options_.max_iterations) {
        result.status = PriorityNnlsStatus::kIterationLimit;
        return result;
      }
      ++result.iterations;
      held_[release] = false;
      released = release;
      continue;
    }

    if (result.iterations >= options_.max_iterations) {
      result.status = PriorityNnlsStatus::kIterationLimit;
      return result;
    }
    ++result.iterations;
    if (released >= 0 && !(step_(released) > 0)) {
      // Rounding: the freed column would not enter x > 0. Hold it until x moves.
      held_[released] = true;
      rejected_[released] = true;
      released = -1;
      continue;
    }
    released = -1;
    // Walk towards the face's optimum until a free column reaches zero.
    const double s_max = step_.cwiseAbs().maxCoeff();
    double alpha = 1.0;
    int blocking = -1;
    for (int k = 0; k < p; ++k) {
      const int j = free_[k];
      if (step_(j) < -kBlockTolerance * s_max) {
        const double a = xv(j) / -step_(j);
        if (a < alpha) {
          alpha = a;
          blocking = j;
        }
      }
    }
    for (int k = 0; k < p; ++k) {
      const int j = free_[k];
      xv(j) = std::max(0.0, xv(j) + alpha * step_(j));
    }
    if (blocking >= 0) {
      xv(blocking) = 0;
      held_[blocking] = true;
    }
    if (alpha > 0) rejected_.fill(false);
  }
}

}  // namespace mbc
