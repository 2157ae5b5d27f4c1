#include "mbc/controller/bounded_lsq.h"

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "alloc_counter.h"

namespace mbc {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
constexpr double kInf = std::numeric_limits<double>::infinity();

MatrixXd RandomMatrix(int m, int n, std::mt19937* rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  MatrixXd A(m, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < m; ++i) A(i, j) = normal(*rng);
  return A;
}

VectorXd RandomVector(int m, std::mt19937* rng, double scale = 1.0) {
  std::normal_distribution<double> normal(0.0, scale);
  VectorXd v(m);
  for (int i = 0; i < m; ++i) v(i) = normal(*rng);
  return v;
}

// Random box around zero, tight enough that a good share of variables end on a bound.
void RandomBox(int n, std::mt19937* rng, VectorXd* lo, VectorXd* hi) {
  std::uniform_real_distribution<double> uni(0.05, 1.0);
  lo->resize(n);
  hi->resize(n);
  for (int j = 0; j < n; ++j) {
    (*lo)(j) = -uni(*rng);
    (*hi)(j) = uni(*rng);
  }
}

// The CoP problem's shape (Eq. 13): 3 rows of Psi over eps I.
void CopShapedProblem(std::mt19937* rng, MatrixXd* C, VectorXd* d, VectorXd* lo, VectorXd* hi) {
  const double eps = 0.01;
  C->setZero(9, 6);
  C->topRows(3) = 200 * RandomMatrix(3, 6, rng);
  C->bottomRows(6).diagonal().setConstant(eps);
  d->resize(9);
  d->head(3) = RandomVector(3, rng, 30.0);
  d->tail(6) = eps * RandomVector(6, rng, 0.03);
  lo->resize(6);
  hi->resize(6);
  *lo << -0.11, -0.06, -40, -0.11, -0.06, -60;
  *hi = -*lo;
}

VectorXd SolveOk(const MatrixXd& C, const VectorXd& d, const VectorXd& lo, const VectorXd& hi,
                 BoundedLsqResult* result = nullptr) {
  BoundedLsq solver;
  BoundedLsq::Vector x;
  const BoundedLsqResult r = solver.Solve(C, d, lo, hi, &x);
  EXPECT_EQ(r.status, BoundedLsqStatus::kConverged);
  if (result != nullptr) *result = r;
  return x;
}

// Independent KKT check of min 1/2 ||C x - d||^2 on the box, at the given
// relative tolerance (scaled by ||C|| (||d|| + ||C|| ||x||), the size of g's terms).
void ExpectBoxKkt(const MatrixXd& C, const VectorXd& d, const VectorXd& lo, const VectorXd& hi,
                  const VectorXd& x, double rel_tol) {
  const VectorXd g = C.transpose() * (C * x - d);
  const double tol = rel_tol * C.norm() * (d.norm() + C.norm() * x.norm()) + 1e-300;
  for (int j = 0; j < x.size(); ++j) {
    ASSERT_GE(x(j), lo(j));
    ASSERT_LE(x(j), hi(j));
    if (lo(j) == hi(j)) continue;
    if (x(j) == lo(j)) {
      EXPECT_GE(g(j), -tol) << "at lower, j " << j;
    } else if (x(j) == hi(j)) {
      EXPECT_LE(g(j), tol) << "at upper, j " << j;
    } else {
      EXPECT_LE(std::abs(g(j)), tol) << "free, j " << j;
    }
  }
}

// Independent answer: every assignment of each variable to free / lower / upper
// (3^n), the unconstrained LS on the free ones with the others at their bound;
// keep the feasible ones, take the cheapest.
double EnumerateCost(const MatrixXd& C, const VectorXd& d, const VectorXd& lo, const VectorXd& hi,
                     VectorXd* best) {
  const int n = static_cast<int>(C.cols());
  int count = 1;
  for (int j = 0; j < n; ++j) count *= 3;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int code = 0; code < count; ++code) {
    VectorXd x = VectorXd::Zero(n);
    std::vector<int> free;
    int c = code;
    bool ok = true;
    for (int j = 0; j < n; ++j, c /= 3) {
      const int s = c % 3;
      if (s == 0) {
        free.push_back(j);
      } else {
        const double b = s == 1 ? lo(j) : hi(j);
        if (!std::isfinite(b)) ok = false;
        x(j) = b;
      }
    }
    if (!ok) continue;
    if (!free.empty()) {
      MatrixXd A(C.rows(), free.size());
      for (size_t k = 0; k < free.size(); ++k) A.col(k) = C.col(free[k]);
      const VectorXd rhs = d - C * x;
      const VectorXd z = A.colPivHouseholderQr().solve(rhs);
      for (size_t k = 0; k < free.size(); ++k) x(free[k]) = z(k);
    }
    bool feasible = true;
    for (int j = 0; j < n; ++j) {
      feasible = feasible && x(j) >= lo(j) - 1e-12 && x(j) <= hi(j) + 1e-12;
    }
    if (!feasible) continue;
    const double cost = (C * x - d).squaredNorm();
    if (cost < best_cost) {
      best_cost = cost;
      *best = x;
    }
  }
  return best_cost;
}

constexpr double kKktRelTol = 1e-10;

TEST(BoundedLsqTest, KktOnRandomProblems) {
  std::mt19937 rng(31);
  int at_bound = 0, total = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const int n = 1 + trial % 8;
    const int m = n + trial % 9;  // up to 16 rows
    const MatrixXd C = RandomMatrix(m, n, &rng);
    const VectorXd d = RandomVector(m, &rng, 2.0);
    VectorXd lo, hi;
    RandomBox(n, &rng, &lo, &hi);
    const VectorXd x = SolveOk(C, d, lo, hi);
    ExpectBoxKkt(C, d, lo, hi, x, kKktRelTol);
    for (int j = 0; j < n; ++j) at_bound += x(j) == lo(j) || x(j) == hi(j);
    total += n;
  }
  // The bounds are active often enough for the test to mean something.
  EXPECT_GT(at_bound, total / 5);
  EXPECT_LT(at_bound, total * 4 / 5);
}

TEST(BoundedLsqTest, KktOnCopShapedProblems) {
  std::mt19937 rng(32);
  for (int trial = 0; trial < 1000; ++trial) {
    MatrixXd C;
    VectorXd d, lo, hi;
    CopShapedProblem(&rng, &C, &d, &lo, &hi);
    ExpectBoxKkt(C, d, lo, hi, SolveOk(C, d, lo, hi), kKktRelTol);
  }
}

TEST(BoundedLsqTest, EqualsExhaustiveEnumeration) {
  std::mt19937 rng(33);
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 1 + trial % 6;
    const int m = n + (trial / 6) % 4;
    const MatrixXd C = RandomMatrix(m, n, &rng);
    const VectorXd d = RandomVector(m, &rng, 2.0);
    VectorXd lo, hi;
    RandomBox(n, &rng, &lo, &hi);
    const VectorXd x = SolveOk(C, d, lo, hi);
    VectorXd best;
    const double cost = EnumerateCost(C, d, lo, hi, &best);
    EXPECT_NEAR((C * x - d).squaredNorm(), cost, 1e-10 * (1 + cost));
    EXPECT_LE((x - best).norm(), 1e-8 * (1 + best.norm())) << "trial " << trial;
  }
}

TEST(BoundedLsqTest, CopShapeEqualsEnumeration) {
  std::mt19937 rng(34);
  for (int trial = 0; trial < 100; ++trial) {
    MatrixXd C;
    VectorXd d, lo, hi;
    CopShapedProblem(&rng, &C, &d, &lo, &hi);
    const VectorXd x = SolveOk(C, d, lo, hi);
    VectorXd best;
    const double cost = EnumerateCost(C, d, lo, hi, &best);
    EXPECT_NEAR((C * x - d).squaredNorm(), cost, 1e-10 * (1 + cost));
    EXPECT_LE(((x - best).array() / (hi - lo).array()).abs().maxCoeff(), 1e-8);
  }
}

TEST(BoundedLsqTest, WarmStartReachesSameOptimum) {
  std::mt19937 rng(35);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  BoundedLsq solver;
  for (int trial = 0; trial < 500; ++trial) {
    const int n = 6, m = 9;
    const MatrixXd C = RandomMatrix(m, n, &rng);
    const VectorXd d = RandomVector(m, &rng, 2.0);
    VectorXd lo, hi;
    RandomBox(n, &rng, &lo, &hi);
    const VectorXd x_cold = SolveOk(C, d, lo, hi);
    BoundedLsq::Vector x(n);
    for (int j = 0; j < n; ++j) {  // random start, some on bounds, some outside
      const double u = uni(rng);
      x(j) = u < 0.2 ? lo(j) : u < 0.4 ? hi(j) : lo(j) + (hi(j) - lo(j)) * (1.4 * uni(rng) - 0.2);
    }
    const BoundedLsqResult r = solver.SolveFrom(C, d, lo, hi, 1e-12, &x);
    EXPECT_EQ(r.status, BoundedLsqStatus::kConverged);
    ExpectBoxKkt(C, d, lo, hi, x, kKktRelTol);
    EXPECT_LE((x - x_cold).norm(), 1e-8 * (1 + x_cold.norm()));
    // From the optimum itself no step is needed.
    BoundedLsq::Vector x_opt = x_cold;
    EXPECT_EQ(solver.SolveFrom(C, d, lo, hi, 1e-12, &x_opt).iterations, 0);
  }
}

TEST(BoundedLsqTest, InfiniteAndEqualBounds) {
  std::mt19937 rng(36);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 5, m = 8;
    const MatrixXd C = RandomMatrix(m, n, &rng);
    const VectorXd d = RandomVector(m, &rng, 2.0);
    // No bounds at all: the unconstrained least-squares solution.
    const VectorXd lo_inf = VectorXd::Constant(n, -kInf), hi_inf = VectorXd::Constant(n, kInf);
    const VectorXd x_free = SolveOk(C, d, lo_inf, hi_inf);
    const VectorXd x_ls = C.colPivHouseholderQr().solve(d);
    EXPECT_LE((x_free - x_ls).norm(), 1e-10 * (1 + x_ls.norm()));
    // One-sided bounds and a fixed variable.
    VectorXd lo, hi;
    RandomBox(n, &rng, &lo, &hi);
    lo(0) = -kInf;
    hi(1) = kInf;
    lo(2) = hi(2) = 0.3;
    const VectorXd x = SolveOk(C, d, lo, hi);
    EXPECT_EQ(x(2), 0.3);
    ExpectBoxKkt(C, d, lo, hi, x, kKktRelTol);
    VectorXd best;
    const double cost = EnumerateCost(C, d, lo, hi, &best);
    EXPECT_NEAR((C * x - d).squaredNorm(), cost, 1e-10 * (1 + cost));
  }
}

TEST(BoundedLsqTest, RankDeficientMatrices) {
  std::mt19937 rng(37);
  for (int trial = 0; trial < 300; ++trial) {
    MatrixXd C = RandomMatrix(9, 6, &rng);
    if (trial % 3 == 0) {
      C.col(4) = C.col(1);
      C.col(5).setZero();
    } else if (trial % 3 == 1) {
      C = RandomMatrix(9, 3, &rng) * RandomMatrix(3, 6, &rng);
    } else {
      C = RandomMatrix(4, 6, &rng);  // wide
    }
    const VectorXd d = RandomVector(C.rows(), &rng, 2.0);
    VectorXd lo, hi;
    RandomBox(6, &rng, &lo, &hi);
    if (trial % 2 == 0) lo(0) = -kInf;  // unbounded side along a dependent direction
    const VectorXd x = SolveOk(C, d, lo, hi);
    ExpectBoxKkt(C, d, lo, hi, x, kKktRelTol);
    VectorXd best;
    const double cost = EnumerateCost(C, d, lo, hi, &best);
    // The enumeration's free sets may be rank deficient; the optimum cost is unique.
    EXPECT_NEAR((C * x - d).squaredNorm(), cost, 1e-9 * (1 + cost));
  }
}

TEST(BoundedLsqTest, InvalidInput) {
  std::mt19937 rng(38);
  BoundedLsq solver;
  BoundedLsq::Vector x;
  MatrixXd C = RandomMatrix(9, 6, &rng);
  const VectorXd d = RandomVector(9, &rng);
  VectorXd lo, hi;
  RandomBox(6, &rng, &lo, &hi);
  C(2, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver.Solve(C, d, lo, hi, &x).status, BoundedLsqStatus::kInvalidInput);
  EXPECT_EQ(x.size(), 6);
  EXPECT_EQ(x.norm(), 0.0);
  C(2, 2) = 0.5;
  VectorXd bad = lo;
  bad(3) = hi(3) + 0.1;  // lo > hi
  EXPECT_EQ(solver.Solve(C, d, bad, hi, &x).status, BoundedLsqStatus::kInvalidInput);
  bad = lo;
  bad(1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver.Solve(C, d, bad, hi, &x).status, BoundedLsqStatus::kInvalidInput);
  bad = lo;
  bad(1) = kInf;
  EXPECT_EQ(solver.Solve(C, d, bad, VectorXd::Constant(6, kInf), &x).status,
            BoundedLsqStatus::kInvalidInput);
  EXPECT_EQ(solver.Solve(C, d.head(8), lo, hi, &x).status, BoundedLsqStatus::kInvalidInput);
  EXPECT_EQ(
      solver.Solve(RandomMatrix(9, 9, &rng), d, VectorXd::Zero(9), VectorXd::Ones(9), &x).status,
      BoundedLsqStatus::kInvalidInput);
  EXPECT_EQ(solver.Solve(C, d, lo, hi, &x).status, BoundedLsqStatus::kConverged);
}

TEST(BoundedLsqTest, KktViolationMeasure) {
  std::mt19937 rng(39);
  MatrixXd C;
  VectorXd d, lo, hi;
  CopShapedProblem(&rng, &C, &d, &lo, &hi);
  const VectorXd x = SolveOk(C, d, lo, hi);
  const double g_scale = C.norm() * (d.norm() + C.norm() * x.norm());
  EXPECT_LE(BoxKktViolation(C, d, lo, hi, x, 1e-12), 1e-10 * g_scale);
  // Moving a free variable makes its gradient non-zero, by the exact amount.
  int free_j = -1;
  for (int j = 0; j < 6; ++j)
    if (x(j) > lo(j) && x(j) < hi(j)) free_j = j;
  ASSERT_GE(free_j, 0);
  VectorXd y = x;
  y(free_j) += 1e-3 * (hi(free_j) - lo(free_j));
  const VectorXd g = C.transpose() * (C * y - d);
  EXPECT_NEAR(BoxKktViolation(C, d, lo, hi, y, 1e-12), g.cwiseAbs().maxCoeff(),
              1e-9 * g.cwiseAbs().maxCoeff());
}

TEST(BoundedLsqTest, ZeroAllocations) {
  std::mt19937 rng(40);
  MatrixXd C_dyn;
  VectorXd d_dyn, lo_dyn, hi_dyn;
  CopShapedProblem(&rng, &C_dyn, &d_dyn, &lo_dyn, &hi_dyn);
  const Eigen::Matrix<double, 9, 6> C = C_dyn;
  const Eigen::Matrix<double, 9, 1> d = d_dyn;
  const Eigen::Matrix<double, 6, 1> lo = lo_dyn, hi = hi_dyn;
  BoundedLsq solver;
  BoundedLsq::Vector x;
  BoundedLsqResult r, r_warm;
  double violation = 0;
  {
    testing::AllocationCounter counter;
    r = solver.Solve(C, d, lo, hi, &x);
    r_warm = solver.SolveFrom(C, d, lo, hi, 1e-12, &x);
    violation = BoxKktViolation(C, d, lo, hi, x, 1e-12);
    EXPECT_EQ(counter.count(), 0);
  }
  EXPECT_EQ(r.status, BoundedLsqStatus::kConverged);
  EXPECT_EQ(r_warm.status, BoundedLsqStatus::kConverged);
  EXPECT_GT(r.iterations, 0);
  EXPECT_LE(violation, 1e-6);
}

}  // namespace
}  // namespace mbc
