#pragma once
// Brute-force reference for two-level non-negative least squares (the strict
// linear priority of Eq. 9-11), independent of the solvers under test: every
// subset S of the columns is tried, each problem on S solved without bounds
// by SVD (minimum norm), and the best solution that comes out >= 0 kept.
// Exponential in the number of columns: for tests only (n <= 10).

#include <cmath>
#include <limits>

#include <Eigen/Core>
#include <Eigen/SVD>

namespace mbc::testing {

struct LexicographicReference {
  double primary_residual = std::numeric_limits<double>::infinity();  ///< min ||B x - b||, x >= 0
  Eigen::VectorXd y;  ///< B x at that minimum (unique)
  double secondary =
      std::numeric_limits<double>::infinity();  ///< min ||C x - d|| with B x = y, x >= 0
  Eigen::VectorXd x;                            ///< a minimiser of both levels
  bool found = false;
};

namespace internal {

inline Eigen::MatrixXd Columns(const Eigen::MatrixXd& A, unsigned mask) {
  int k = 0;
  for (int j = 0; j < A.cols(); ++j) k += (mask >> j) & 1u;
  Eigen::MatrixXd S(A.rows(), k);
  k = 0;
  for (int j = 0; j < A.cols(); ++j) {
    if ((mask >> j) & 1u) S.col(k++) = A.col(j);
  }
  return S;
}

inline Eigen::VectorXd Scatter(const Eigen::VectorXd& z, unsigned mask, int n) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  int k = 0;
  for (int j = 0; j < n; ++j) {
    if ((mask >> j) & 1u) x(j) = z(k++);
  }
  return x;
}

inline Eigen::JacobiSVD<Eigen::MatrixXd> Svd(const Eigen::MatrixXd& A) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  svd.setThreshold(1e-11);
  return svd;
}

}  // namespace internal

/// tol: how far below zero a component may come out (relative to the scale
/// of the solution) and still count as >= 0.
inline LexicographicReference SolveLexicographicByEnumeration(const Eigen::MatrixXd& B,
                                                              const Eigen::VectorXd& b,
                                                              const Eigen::MatrixXd& C,
                                                              const Eigen::VectorXd& d,
                                                              double tol = 1e-10) {
  using internal::Columns;
  using internal::Scatter;
  const int n = static_cast<int>(B.cols());
  LexicographicReference ref;
  // Level 1: the projection of b onto the cone of B's columns.
  Eigen::VectorXd x1 = Eigen::VectorXd::Zero(n);
  ref.primary_residual = b.norm();
  for (unsigned mask = 1; mask < (1u << n); ++mask) {
    const Eigen::MatrixXd S = Columns(B, mask);
    const Eigen::VectorXd z = internal::Svd(S).solve(b);
    if (z.minCoeff() < -tol * (1 + z.cwiseAbs().maxCoeff())) continue;
    const Eigen::VectorXd x = Scatter(z.cwiseMax(0.0), mask, n);
    const double r = (B * x - b).norm();
    if (r < ref.primary_residual) {
      ref.primary_residual = r;
      x1 = x;
    }
  }
  ref.y = B * x1;
  // Level 2: min ||C x - d|| on B_S z = y for every S.
  const double y_tol = 1e-9 * (1 + ref.y.norm());
  for (unsigned mask = 0; mask < (1u << n); ++mask) {
    Eigen::VectorXd z;
    if (mask == 0) {
      if (ref.y.norm() > y_tol) continue;
      z.resize(0);
    } else {
      const Eigen::MatrixXd BS = Columns(B, mask), CS = Columns(C, mask);
      const auto svd = internal::Svd(BS);
      const Eigen::VectorXd z0 = svd.solve(ref.y);
      if ((BS * z0 - ref.y).norm() > y_tol) continue;
      const int rank = static_cast<int>(svd.rank());
      const Eigen::MatrixXd N = svd.matrixV().rightCols(BS.cols() - rank);
      z = z0;
      if (N.cols() > 0) {
        const Eigen::MatrixXd CN = CS * N;
        z += N * internal::Svd(CN).solve(d - CS * z0);
      }
      if (z.minCoeff() < -tol * (1 + z.cwiseAbs().maxCoeff())) continue;
    }
    const Eigen::VectorXd x = mask == 0 ? Eigen::VectorXd::Zero(n) : Scatter(z, mask, n);
    const double objective = (C * x - d).norm();
    if (objective < ref.secondary) {
      ref.secondary = objective;
      ref.x = x;
      ref.found = true;
    }
  }
  return ref;
}

}  // namespace mbc::testing
