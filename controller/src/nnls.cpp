#include "mbc/controller/nnls.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mbc {

void SubsetQr::Reset(int rows) {
  rows_ = rows;
  cols_ = 0;
  keep_rhs_ = false;
}

// y <- H_i y, H_i = I - beta_i u u^T with u = (0.., 1, qr_(i+1.., i)).
void SubsetQr::ApplyReflector(int i, double* y) const {
  double s = y[i];
  for (int r = i + 1; r < rows_; ++r) s += qr_(r, i) * y[r];
  s *= beta_[i];
  y[i] -= s;
  for (int r = i + 1; r < rows_; ++r) y[r] -= s * qr_(r, i);
}

void SubsetQr::KeepRhs(const Eigen::Ref<const Eigen::VectorXd>& b) {
  qtb_.head(rows_) = b;
  for (int i = 0; i < cols_; ++i) ApplyReflector(i, qtb_.data());
  keep_rhs_ = true;
}

void SubsetQr::SolveKept(Vector* z) const {
  const int k = cols_;
  z->resize(k);
  for (int i = k - 1; i >= 0; --i) {
    double s = qtb_(i);
    for (int c = i + 1; c < k; ++c) s -= qr_(i, c) * (*z)(c);
    (*z)(i) = s / qr_(i, i);
  }
}

bool SubsetQr::Append(const Eigen::Ref<const Eigen::VectorXd>& a) {
  const int k = cols_;
  if (k >= std::min(rows_, kSolverMaxCols)) return false;
  const int m = rows_;
  auto v = work_.head(m);
  v = a;
  const double a_norm = v.norm();
  for (int i = 0; i < k; ++i) ApplyReflector(i, v.data());
  const double tail_norm = v.tail(m - k).norm();
  if (!(tail_norm > kDependenceTolerance * a_norm)) return false;
  const double x0 = v(k);
  const double alpha = x0 > 0 ? -tail_norm : tail_norm;  // H x = alpha e_0
  for (int r = 0; r < k; ++r) qr_(r, k) = v(r);
  qr_(k, k) = alpha;
  const double u0 = x0 - alpha;
  for (int r = k + 1; r < m; ++r) qr_(r, k) = v(r) / u0;
  beta_[k] = (alpha - x0) / alpha;
  cols_ = k + 1;
  if (keep_rhs_) ApplyReflector(k, qtb_.data());
  return true;
}

void SubsetQr::Truncate(int count) {
  count = std::clamp(count, 0, cols_);
  // Each H_i is its own inverse: undo the dropped ones, last first.
  if (keep_rhs_) {
    for (int i = cols_ - 1; i >= count; --i) ApplyReflector(i, qtb_.data());
  }
  cols_ = count;
}

void SubsetQr::Solve(const Eigen::Ref<const Eigen::VectorXd>& b, Vector* z) {
  const int m = rows_;
  const int k = cols_;
  auto y = work_.head(m);
  y = b;
  for (int i = 0; i < k; ++i) ApplyReflector(i, y.data());  // y = Q^T b
  z->resize(k);
  for (int i = k - 1; i >= 0; --i) {  // R z = (Q^T b)_{0..k-1}
    double s = y(i);
    for (int c = i + 1; c < k; ++c) s -= qr_(i, c) * (*z)(c);
    (*z)(i) = s / qr_(i, i);
  }
}

// Eq. (11), following the algorithm NNLS of Lawson & Hanson (1974), ch. 23:
// P is the passive set (rho_j free, here > 0), Z the rest (rho_j = 0).
NnlsResult Nnls::Solve(const Eigen::Ref<const Eigen::MatrixXd>& Phi,
                       const Eigen::Ref<const Eigen::VectorXd>& xi, Vector* rho) {
  NnlsResult result;
  const int m = static_cast<int>(Phi.rows());
  const int n = static_cast<int>(Phi.cols());
  const bool sizes_ok =
      m >= 1 && n >= 1 && m <= kSolverMaxRows && n <= kSolverMaxCols && xi.size() == m;
  rho->setZero(std::clamp(n, 0, kSolverMaxCols));
  if (!sizes_ok || !Phi.allFinite() || !xi.allFinite()) {
    result.status = NnlsStatus::kInvalidInput;
    return result;
  }

  constexpr double kEps = std::numeric_limits<double>::epsilon();
  // Rounding level of w = Phi^T (xi - Phi rho) (||xi - Phi rho|| <= ||xi||
  // throughout); a release caused by rounding is caught by the rejection rule.
  const double w_tolerance = 10.0 * kEps * Phi.norm() * xi.norm();

  qr_.Reset(m);
  qr_.KeepRhs(xi);
  num_passive_ = 0;
  in_passive_.fill(false);
  rejected_.fill(false);
  Vector& x = *rho;

  auto update_dual = [&]() {
    residual_.head(m) = xi;
    for (int p = 0; p < num_passive_; ++p) {
      residual_.head(m) -= x(passive_[p]) * Phi.col(passive_[p]);
    }
    for (int j = 0; j < n; ++j) w_(j) = in_passive_[j] ? 0.0 : Phi.col(j).dot(residual_.head(m));
  };
  update_dual();

  for (;;) {
    // Step 2-4: the most promising column of Z.
    int t = -1;
    double w_max = w_tolerance;
    for (int j = 0; j < n; ++j) {
      if (!in_passive_[j] && !rejected_[j] && w_(j) > w_max) {
        w_max = w_(j);
        t = j;
      }
    }
    if (t < 0) {
      result.status = NnlsStatus::kConverged;
      return result;
    }
    if (result.iterations >= options_.max_iterations) {
      result.status = NnlsStatus::kIterationLimit;
      return result;
    }
    ++result.iterations;

    // Step 5-6: move t to P unless its column is dependent on P, or its
    // coefficient would not come out positive (rounding; rejecting it avoids cycling).
    if (!qr_.Append(Phi.col(t))) {
      rejected_[t] = true;
      continue;
    }
    qr_.SolveKept(&z_);
    if (!(z_(num_passive_) > 0)) {
      qr_.Truncate(num_passive_);
      rejected_[t] = true;
      continue;
    }
    passive_[num_passive_++] = t;
    in_passive_[t] = true;

    // Steps 7-11: walk from x towards z, dropping the columns whose
    // coefficient reaches zero, until z is strictly positive on P.
    for (;;) {
      bool positive = true;
      for (int p = 0; p < num_passive_; ++p) positive = positive && z_(p) > 0;
      if (positive) break;
      if (result.iterations >= options_.max_iterations) {
        result.status = NnlsStatus::kIterationLimit;
        return result;
      }
      ++result.iterations;
      double alpha = 1.0;
      int blocking = -1;
      for (int p = 0; p < num_passive_; ++p) {
        if (z_(p) <= 0) {
          const double xj = x(passive_[p]);
          const double gap = xj - z_(p);
          const double a = gap > 0 ? xj / gap : 0.0;
          if (a < alpha || blocking < 0) {
            alpha = a;
            blocking = p;
          }
        }
      }
      double x_max = 0;
      for (int p = 0; p < num_passive_; ++p) {
        double& xj = x(passive_[p]);
        xj += alpha * (z_(p) - xj);
        x_max = std::max(x_max, xj);
      }
      x(passive_[blocking]) = 0;
      // Drop every column whose coefficient is now zero (up to rounding).
      const double x_floor = 8 * kEps * x_max;
      int first_removed = num_passive_;
      int kept = 0;
      for (int p = 0; p < num_passive_; ++p) {
        const int j = passive_[p];
        if (x(j) <= x_floor) {
          x(j) = 0;
          in_passive_[j] = false;
          first_removed = std::min(first_removed, p);
        } else {
          passive_[kept++] = j;
        }
      }
      num_passive_ = kept;
      // Refactor from the first removed position; the leading columns keep their factor.
      qr_.Truncate(first_removed);
      kept = first_removed;
      for (int p = first_removed; p < num_passive_; ++p) {
        const int j = passive_[p];
        if (qr_.Append(Phi.col(j))) {
          passive_[kept++] = j;
        } else {  // dependent in the new order: leaves P, its share is lost
          x(j) = 0;
          in_passive_[j] = false;
        }
      }
      num_passive_ = kept;
      qr_.SolveKept(&z_);
    }
    for (int p = 0; p < num_passive_; ++p) x(passive_[p]) = z_(p);
    rejected_.fill(false);
    update_dual();
  }
}

}  // namespace mbc
