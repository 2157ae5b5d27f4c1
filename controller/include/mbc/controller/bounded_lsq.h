#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Core>

#include "mbc/controller/nnls.h"

namespace mbc {

/// Outcome of BoundedLsq::Solve.
enum class BoundedLsqStatus : std::uint8_t {
  kConverged,       ///< the KKT conditions hold to rounding
  kIterationLimit,  ///< stopped at Options::max_iterations; x is feasible, not optimal
  kInvalidInput,    ///< NaN in the input, lo > hi, or sizes out of range; x is set to zero
};

struct BoundedLsqResult {
  BoundedLsqStatus status = BoundedLsqStatus::kInvalidInput;
  int iterations = 0;  ///< changes of the free set (releases plus blocking steps)
};

/// Exact active-set bounded-variable least squares (BVLS, Stark & Parker 1995):
/// min ||C x - d|| subject to lo <= x <= hi. C is m x n with m <= kSolverMaxRows,
/// n <= kSolverMaxCols. Bounds may be infinite; lo_j == hi_j fixes x_j. The object
/// is the workspace: construct it once, then Solve allocates nothing.
///
/// Each variable is free or held at a value (its lower or upper bound, or, for a
/// variable without finite bounds, where it stands). The outer loop releases
/// the held variable whose gradient most violates its KKT sign; the inner loop
/// moves from x towards the least-squares solution on the free set and holds
/// the first variable that reaches a bound. A column dependent on the free set
/// is not released, a released variable whose least-squares value moves the
/// wrong way is rejected until x changes, and the number of steps is capped.
class BoundedLsq {
 public:
  using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kSolverMaxCols, 1>;

  enum class VariableState : std::uint8_t { kFree, kAtLower, kAtUpper, kHeld };

  struct Options {
    int max_iterations = 64;  ///< cap on free-set changes
  };

  BoundedLsq() = default;
  explicit BoundedLsq(const Options& options) : options_(options) {}

  /// Solves from scratch, every variable starting on a bound (lower if finite,
  /// else upper, else held at 0). C (m x n), d (m), lo and hi (n) are read only;
  /// x (n) is written.
  BoundedLsqResult Solve(const Eigen::Ref<const Eigen::MatrixXd>& C,
                         const Eigen::Ref<const Eigen::VectorXd>& d,
                         const Eigen::Ref<const Eigen::VectorXd>& lo,
                         const Eigen::Ref<const Eigen::VectorXd>& hi, Vector* x);

  /// Same problem, started from *x (clamped into the bounds; a variable within
  /// `bound_tolerance` of a bound starts on it, the others start free). Used to
  /// finish an approximate solution from another solver in a few steps.
  BoundedLsqResult SolveFrom(const Eigen::Ref<const Eigen::MatrixXd>& C,
                             const Eigen::Ref<const Eigen::VectorXd>& d,
                             const Eigen::Ref<const Eigen::VectorXd>& lo,
                             const Eigen::Ref<const Eigen::VectorXd>& hi, double bound_tolerance,
                             Vector* x);

  /// State of variable j after the last solve.
  VariableState state(int j) const { return state_[j]; }
  const Options& options() const { return options_; }

 private:
  /// Appends the free columns from position `from` on to the factor (which
  /// holds the ones before it); a column dependent on those is held instead.
  void RefactorFree(const Eigen::Ref<const Eigen::MatrixXd>& C, int from);
  BoundedLsqResult Run(const Eigen::Ref<const Eigen::MatrixXd>& C,
                       const Eigen::Ref<const Eigen::VectorXd>& d,
                       const Eigen::Ref<const Eigen::VectorXd>& lo,
                       const Eigen::Ref<const Eigen::VectorXd>& hi, Vector* x);
  bool CheckInput(const Eigen::Ref<const Eigen::MatrixXd>& C,
                  const Eigen::Ref<const Eigen::VectorXd>& d,
                  const Eigen::Ref<const Eigen::VectorXd>& lo,
                  const Eigen::Ref<const Eigen::VectorXd>& hi) const;

  Options options_;
  SubsetQr qr_;
  std::array<VariableState, kSolverMaxCols> state_{};
  std::array<int, kSolverMaxCols> free_{};  // free variables, in QR order
  int num_free_ = 0;
  std::array<bool, kSolverMaxCols> rejected_{};
  Eigen::Matrix<double, kSolverMaxCols, 1> g_;  // gradient C^T (C x - d)
  SubsetQr::Vector z_;                          // free-set LS solution, QR order
  Eigen::Matrix<double, kSolverMaxRows, 1> rhs_;
};

/// Largest violation of the KKT conditions of min 1/2 ||C x - d||^2, lo <= x <= hi
/// at x, with g = C^T (C x - d): |g_j| for a variable strictly inside, max(0, -g_j)
/// on the lower bound, max(0, g_j) on the upper bound (x_j within `bound_tolerance`
/// of a bound counts as on it; on both when lo_j == hi_j, i.e. no condition), and
/// the distance outside the box. In the units of g. Allocation free.
double BoxKktViolation(const Eigen::Ref<const Eigen::MatrixXd>& C,
                       const Eigen::Ref<const Eigen::VectorXd>& d,
                       const Eigen::Ref<const Eigen::VectorXd>& lo,
                       const Eigen::Ref<const Eigen::VectorXd>& hi,
                       const Eigen::Ref<const Eigen::VectorXd>& x, double bound_tolerance);

}  // namespace mbc
