#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Core>

namespace mbc {

/// Upper limits on the size of the small dense least-squares problems solved in
/// the control tick (the foot-force problem is 14 x 8, the CoP problem 9 x 6).
/// Storage is fixed at these sizes; the problem size is a run-time value.
constexpr int kSolverMaxRows = 16;
constexpr int kSolverMaxCols = 8;

/// Householder QR of a growing set of columns of one matrix, C_S = Q R, kept in
/// compact form (LAPACK style). Columns are appended one at a time and the last
/// ones can be dropped, so an active-set method can change its set without
/// refactoring from scratch. A column that is numerically a combination of the
/// ones already held is refused, which keeps R well conditioned when the
/// problem matrix is rank deficient. Shared by Nnls and BoundedLsq; no
/// allocation anywhere.
class SubsetQr {
 public:
  using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kSolverMaxRows, 1>;

  /// Relative size below which the part of a new column orthogonal to the
  /// columns held counts as zero (the column is then refused).
  static constexpr double kDependenceTolerance = 1e-10;

  /// Empties the factor for columns of length `rows` (1..kSolverMaxRows).
  void Reset(int rows);
  /// Appends column `a` (length rows()). Returns false and leaves the factor
  /// unchanged when the factor is full (cols() == min(rows, kSolverMaxCols)) or
  /// `a` lies numerically in the span of the columns held.
  bool Append(const Eigen::Ref<const Eigen::VectorXd>& a);
  /// Keeps only the first `count` columns.
  void Truncate(int count);
  /// Least-squares solution z (length cols()) of min ||C_S z - b||; b has length rows().
  void Solve(const Eigen::Ref<const Eigen::VectorXd>& b, Vector* z);
  /// Keeps Q^T b for a fixed b up to date through Append and Truncate, so that
  /// SolveKept costs one back substitution. Reset forgets b.
  void KeepRhs(const Eigen::Ref<const Eigen::VectorXd>& b);
  /// Solve for the b given to KeepRhs.
  void SolveKept(Vector* z) const;

  int rows() const { return rows_; }
  int cols() const { return cols_; }

 private:
  int rows_ = 0;
  int cols_ = 0;
  // R on and above the diagonal, the reflectors below it.
  Eigen::Matrix<double, kSolverMaxRows, kSolverMaxCols> qr_;
  std::array<double, kSolverMaxCols> beta_{};  // reflector scales
  void ApplyReflector(int i, double* y) const;

  Eigen::Matrix<double, kSolverMaxRows, 1> work_;
  Eigen::Matrix<double, kSolverMaxRows, 1> qtb_;  // Q^T b for the kept b
  bool keep_rhs_ = false;
};

/// Outcome of Nnls::Solve.
enum class NnlsStatus : std::uint8_t {
  kConverged,       ///< the KKT conditions hold to rounding
  kIterationLimit,  ///< stopped at Options::max_iterations; rho is feasible, not optimal
  kInvalidInput,    ///< NaN/Inf in the input or sizes out of range; rho is set to zero
};

struct NnlsResult {
  NnlsStatus status = NnlsStatus::kInvalidInput;
  int iterations = 0;  ///< changes of the passive set (additions plus removal steps)
};

/// Lawson-Hanson non-negative least squares (Lawson & Hanson 1974, ch. 23):
/// min ||Phi rho - xi|| subject to rho >= 0, Eq. (11). Phi is m x n with
/// m <= kSolverMaxRows, n <= kSolverMaxCols. The object is the workspace:
/// construct it once, then Solve allocates nothing.
///
/// Safeguards: a column numerically dependent on the passive set is not
/// admitted (rank-deficient Phi), a column whose least-squares coefficient
/// comes out non-positive on entry is rejected until rho changes (Lawson and
/// Hanson's anti-cycling rule), and the number of set changes is capped.
class Nnls {
 public:
  using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kSolverMaxCols, 1>;

  struct Options {
    int max_iterations = 64;  ///< cap on passive-set changes
  };

  Nnls() = default;
  explicit Nnls(const Options& options) : options_(options) {}

  /// Solves Eq. (11). Phi (m x n) and xi (m) are read only; rho (n) is written.
  /// Pass Phi as a plain column-major Eigen matrix (fixed, max-size or dynamic)
  /// so that it binds to the Ref without a copy.
  NnlsResult Solve(const Eigen::Ref<const Eigen::MatrixXd>& Phi,
                   const Eigen::Ref<const Eigen::VectorXd>& xi, Vector* rho);

  const Options& options() const { return options_; }

 private:
  Options options_;
  SubsetQr qr_;
  std::array<int, kSolverMaxCols> passive_{};  // column indices, in QR order
  int num_passive_ = 0;
  std::array<bool, kSolverMaxCols> in_passive_{};
  std::array<bool, kSolverMaxCols> rejected_{};
  Eigen::Matrix<double, kSolverMaxCols, 1> w_;  // dual vector Phi^T (xi - Phi rho)
  SubsetQr::Vector z_;                          // passive-set LS solution, QR order
  Eigen::Matrix<double, kSolverMaxRows, 1> residual_;
};

}  // namespace mbc
