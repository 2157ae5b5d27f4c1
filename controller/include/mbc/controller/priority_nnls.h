#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/QR>

#include "mbc/controller/nnls.h"

namespace mbc {

/// Outcome of PriorityNnls::Solve.
enum class PriorityNnlsStatus : std::uint8_t {
  kConverged,       ///< both levels meet their optimality conditions to rounding
  kIterationLimit,  ///< a level stopped at its cap; x >= 0, the first level's B x kept if it
                    ///< converged
  kInvalidInput,    ///< NaN/Inf in the input or sizes out of range; x is set to zero
};

struct PriorityNnlsResult {
  PriorityNnlsStatus status = PriorityNnlsStatus::kInvalidInput;
  NnlsResult primary;           ///< the first level's Lawson-Hanson solve
  int iterations = 0;           ///< second level: steps and working-set changes
  double primary_residual = 0;  ///< ||B x - b|| at the first level's optimum
};

/// Lexicographic (two-level) non-negative least squares: among the minimisers
/// of the first level, the one that is best for the second,
///   level 1:  r* = min ||B x - b||  over x >= 0,
///   level 2:  min ||C x - d||  over x >= 0 with ||B x - b|| = r*.
/// B is m1 x n, C is m2 x n (m1, m2 <= kSolverMaxRows, n <= kSolverMaxCols).
/// This is the strict linear-momentum priority of Eq. (9)-(11): B, b are the
/// linear rows of Phi and xi, C, d the angular and regularisation rows.
///
/// Level 1 is Lawson-Hanson (Nnls), giving x1. Every minimiser x of level 1
/// has B x = B x1 (the projection of b onto the cone of B's columns is
/// unique), so it has the same residual r = b - B x1 and dual w = B^T r, and
/// x_j = 0 wherever w_j < 0. Level 2 is therefore
///   min ||C x - d||  s.t.  B_F x_F = B x1,  x_F >= 0,  x_j = 0 off F,
/// F = {j : w_j = 0}, solved exactly by a primal active-set method (Nocedal &
/// Wright 2006, Alg. 16.3) started at x1: each step is the least-squares step
/// within the null space of the equality and the free columns (QR of B_P^T,
/// then a complete orthogonal decomposition of C_P N, so a rank-deficient C or
/// B is fine); a column held at zero is freed when its multiplier is negative.
/// The working set keeps B_P at the rank of B_F, so that the multipliers are
/// unique. Construct once; Solve allocates nothing.
class PriorityNnls {
 public:
  using Vector = Nnls::Vector;

  struct Options {
    int max_iterations = 64;  ///< cap on each level's steps and set changes
  };

  PriorityNnls();
  explicit PriorityNnls(const Options& options);

  /// Solves both levels. B, b, C, d are read only; x (n) is written.
  /// Pass plain column-major matrices or blocks of them, so that they bind to
  /// the Refs without a copy.
  PriorityNnlsResult Solve(const Eigen::Ref<const Eigen::MatrixXd>& B,
                           const Eigen::Ref<const Eigen::VectorXd>& b,
                           const Eigen::Ref<const Eigen::MatrixXd>& C,
                           const Eigen::Ref<const Eigen::VectorXd>& d, Vector* x);

  const Options& options() const { return options_; }

  /// Relative size below which a column's part outside the others' span, or
  /// its dual w_j against the first level's residual, counts as zero.
  static constexpr double kDependenceTolerance = 1e-9;

 private:
  using RowsVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kSolverMaxRows, 1>;
  using ColsVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kSolverMaxCols, 1>;
  using EqualityT = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kSolverMaxCols,
                                  kSolverMaxRows>;  // B_P^T, p x m1
  using Square =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kSolverMaxCols, kSolverMaxCols>;
  using Reduced = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kSolverMaxRows,
                                kSolverMaxCols>;  // C_P N, m2 x q

  /// Frees held columns (of F) that raise the rank of B_P, in column order,
  /// until B_P spans what B_F spans.
  void CompleteRank(const Eigen::Ref<const Eigen::MatrixXd>& B, int n);

  Options options_;
  Nnls nnls_;
  std::array<bool, kSolverMaxCols> fixed_{};  // off F: zero in every level-1 minimiser
  std::array<bool, kSolverMaxCols> held_{};   // in the working set (at zero)
  std::array<bool, kSolverMaxCols> rejected_{};
  std::array<int, kSolverMaxCols> free_{};  // the free columns P, in column order
  int num_free_ = 0;

  RowsVector y_;                                                 // B x1
  RowsVector residual_;                                          // b - B x1, then d - C x
  Eigen::Matrix<double, kSolverMaxRows, kSolverMaxRows> basis_;  // orthonormal span of B_P
  EqualityT Et_;
  Eigen::ColPivHouseholderQR<EqualityT> et_qr_;
  Square Q_;
  Reduced M_;
  Eigen::CompleteOrthogonalDecomposition<Reduced> m_cod_;
  ColsVector u_;
  ColsVector step_;      // s over all n columns
  ColsVector gradient_;  // C^T (C x - d) over all n columns
  ColsVector g_free_;
  RowsVector nu_;
};

}  // namespace mbc
