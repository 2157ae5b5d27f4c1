#pragma once

#include <Eigen/Core>
#include <Eigen/QR>

namespace mbc {

/// Equality-constrained least squares with N unknowns, R objective rows and
/// M constraint rows, all sizes fixed at compile time:
///   min ||C x - d||^2  subject to  E x = f,
/// by the null-space method (Golub and Van Loan, 2013, sec. 6.2): a QR of E^T
/// splits x into a particular solution of the constraints and a free part in
/// the null space of E, which a second QR fits to the objective. Exact on the
/// constraints up to rounding; allocates nothing.
template <int N, int R, int M>
class ConstrainedLeastSquares {
  static_assert(M < N, "need fewer constraints than unknowns");

 public:
  using VectorN = Eigen::Matrix<double, N, 1>;
  static constexpr int kFree = N - M;

  /// Returns false (and leaves *x unchanged) when E is rank deficient or the
  /// reduced objective is, or any input is not finite.
  bool Solve(const Eigen::Matrix<double, R, N>& C, const Eigen::Matrix<double, R, 1>& d,
             const Eigen::Matrix<double, M, N>& E, const Eigen::Matrix<double, M, 1>& f,
             VectorN* x) {
    if (!C.allFinite() || !d.allFinite() || !E.allFinite() || !f.allFinite()) return false;
    Et_ = E.transpose();
    qr_e_.compute(Et_);
    // R_e (M x M) upper triangular; check its diagonal for rank.
    const auto Re =
        qr_e_.matrixQR().template topLeftCorner<M, M>().template triangularView<Eigen::Upper>();
    const double scale = qr_e_.matrixQR().diagonal().cwiseAbs().maxCoeff();
    if (!(scale > 0) || qr_e_.matrixQR().diagonal().cwiseAbs().minCoeff() < 1e-12 * scale)
      return false;
    Q_ = qr_e_.householderQ();
    // Particular solution x_p = Q1 R_e^-T f.
    y_ = f;
    Re.transpose().solveInPlace(y_);
    x_p_.noalias() = Q_.template leftCols<M>() * y_;
    // Free part: min ||C Q2 z - (d - C x_p)||.
    B_.noalias() = C * Q_.template rightCols<kFree>();
    e_ = d;
    e_.noalias() -= C * x_p_;
    qr_b_.compute(B_);
    const double bscale = qr_b_.matrixQR().diagonal().cwiseAbs().maxCoeff();
    if (!(bscale > 0) || qr_b_.matrixQR().diagonal().cwiseAbs().minCoeff() < 1e-12 * bscale) {
      return false;
    }
    z_ = qr_b_.solve(e_);
    x->noalias() = x_p_;
    x->noalias() += Q_.template rightCols<kFree>() * z_;
    return x->allFinite();
  }

 private:
  Eigen::Matrix<double, N, M> Et_;
  Eigen::HouseholderQR<Eigen::Matrix<double, N, M>> qr_e_;
  Eigen::Matrix<double, N, N> Q_;
  Eigen::Matrix<double, M, 1> y_;
  VectorN x_p_;
  Eigen::Matrix<double, R, kFree> B_;
  Eigen::Matrix<double, R, 1> e_;
  Eigen::HouseholderQR<Eigen::Matrix<double, R, kFree>> qr_b_;
  Eigen::Matrix<double, kFree, 1> z_;
};

}  // namespace mbc
