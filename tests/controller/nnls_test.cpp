#include "mbc/controller/nnls.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "alloc_counter.h"

namespace mbc {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

MatrixXd RandomMatrix(int m, int n, std::mt19937* rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  MatrixXd A(m, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < m; ++i) A(i, j) = normal(*rng);
  return A;
}

VectorXd RandomVector(int m, std::mt19937* rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  VectorXd v(m);
  for (int i = 0; i < m; ++i) v(i) = normal(*rng);
  return v;
}

// The controller's shape (footnote 1 of the paper): Phi = [beta_r beta_l; w delta_r
// w delta_l; eps I], xi = [ldot_d - m g; w kdot_d; 0], with a force scale of
// hundreds of newtons.
void ControllerProblem(int num_feet, std::mt19937* rng, MatrixXd* Phi, VectorXd* xi) {
  const int n = 4 * num_feet;
  const double w = 0.1, eps = 0.01;
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Phi->setZero(6 + n, n);
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector3d beta(0.8 * uni(*rng), 0.8 * uni(*rng), 1.0);  // pyramid edge
    const Eigen::Vector3d r(0.1 * uni(*rng), (j < 4 ? 0.1 : -0.1) + 0.02 * uni(*rng),
                            -0.8 + 0.05 * uni(*rng));  // ankle relative to the CoM
    Phi->block<3, 1>(0, j) = beta.normalized();
    Phi->block<3, 1>(3, j) = w * r.cross(beta.normalized());
    (*Phi)(6 + j, j) = eps;
  }
  xi->setZero(6 + n);
  xi->head<3>() << 60 * uni(*rng), 60 * uni(*rng), 510 + 100 * uni(*rng);
  xi->segment<3>(3) = w * 30 * Eigen::Vector3d(uni(*rng), uni(*rng), uni(*rng));
}

struct Kkt {
  double min_rho = 0;          // most negative coefficient
  double min_gradient = 0;     // most negative g_j
  double complementarity = 0;  // max |rho_j g_j|
};

Kkt CheckKkt(const MatrixXd& Phi, const VectorXd& xi, const VectorXd& rho) {
  const VectorXd g = Phi.transpose() * (Phi * rho - xi);
  Kkt k;
  k.min_rho = rho.minCoeff();
  k.min_gradient = g.minCoeff();
  k.complementarity = rho.cwiseProduct(g).cwiseAbs().maxCoeff();
  return k;
}

// Independent answer: the optimum is the unconstrained least-squares solution
// on some set of linearly independent columns; try every set, keep the
// feasible ones, take the cheapest.
double EnumerateCost(const MatrixXd& Phi, const VectorXd& xi, VectorXd* best) {
  const int n = static_cast<int>(Phi.cols());
  double best_cost = xi.squaredNorm();
  best->setZero(n);
  for (int mask = 1; mask < (1 << n); ++mask) {
    std::vector<int> cols;
    for (int j = 0; j < n; ++j)
      if (mask & (1 << j)) cols.push_back(j);
    MatrixXd A(Phi.rows(), cols.size());
    for (size_t c = 0; c < cols.size(); ++c) A.col(c) = Phi.col(cols[c]);
    Eigen::ColPivHouseholderQR<MatrixXd> qr(A);
    if (qr.rank() < static_cast<int>(cols.size())) continue;
    const VectorXd z = qr.solve(xi);
    if (z.minCoeff() < 0) continue;
    VectorXd x = VectorXd::Zero(n);
    for (size_t c = 0; c < cols.size(); ++c) x(cols[c]) = z(c);
    const double cost = (Phi * x - xi).squaredNorm();
    if (cost < best_cost) {
      best_cost = cost;
      *best = x;
    }
  }
  return best_cost;
}

VectorXd SolveOk(const MatrixXd& Phi, const VectorXd& xi, NnlsResult* result = nullptr) {
  Nnls nnls;
  Nnls::Vector rho;
  const NnlsResult r = nnls.Solve(Phi, xi, &rho);
  EXPECT_EQ(r.status, NnlsStatus::kConverged);
  if (result != nullptr) *result = r;
  return rho;
}

void ExpectKkt(const MatrixXd& Phi, const VectorXd& xi, const VectorXd& rho, double rel_tol) {
  const double tol = rel_tol * Phi.norm() * (xi.norm() + Phi.norm() * rho.norm() + 1e-300);
  const Kkt k = CheckKkt(Phi, xi, rho);
  EXPECT_GE(k.min_rho, 0.0);
  EXPECT_GE(k.min_gradient, -tol);
  EXPECT_LE(k.complementarity, tol * std::max(1.0, rho.cwiseAbs().maxCoeff()));
}

// Tolerances: 1e-10 relative to ||Phi|| (||xi|| + ||Phi|| ||rho||), the
// rounding level of g = Phi^T (Phi rho - xi) with a margin of about 1e4.
constexpr double kKktRelTol = 1e-10;

TEST(NnlsTest, KktOnRandomControllerProblems) {
  std::mt19937 rng(11);
  int total_iterations = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    MatrixXd Phi;
    VectorXd xi;
    ControllerProblem(2, &rng, &Phi, &xi);  // 14 x 8, double support
    NnlsResult r;
    const VectorXd rho = SolveOk(Phi, xi, &r);
    ExpectKkt(Phi, xi, rho, kKktRelTol);
    total_iterations += r.iterations;
  }
  EXPECT_GT(total_iterations, 1000);  // the solver did real work
}

TEST(NnlsTest, KktOnRandomGeneralProblems) {
  std::mt19937 rng(12);
  for (int trial = 0; trial < 1000; ++trial) {
    const bool big = trial % 2 == 0;
    const int m = big ? 14 : 7, n = big ? 8 : 4;
    const MatrixXd Phi = RandomMatrix(m, n, &rng);
    const VectorXd xi = RandomVector(m, &rng);
    ExpectKkt(Phi, xi, SolveOk(Phi, xi), kKktRelTol);
  }
}

TEST(NnlsTest, SingleSupportControllerShape) {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 500; ++trial) {
    MatrixXd Phi;
    VectorXd xi;
    ControllerProblem(1, &rng, &Phi, &xi);  // 10 x 4
    const VectorXd rho = SolveOk(Phi, xi);
    ExpectKkt(Phi, xi, rho, kKktRelTol);
    VectorXd best;
    const double cost = EnumerateCost(Phi, xi, &best);
    EXPECT_NEAR((Phi * rho - xi).squaredNorm(), cost, 1e-9 * (1 + cost));
  }
}

TEST(NnlsTest, EqualsExhaustiveEnumeration) {
  std::mt19937 rng(14);
  for (int trial = 0; trial < 600; ++trial) {
    const int n = 2 + trial % 5;        // 2..6
    const int m = n + (trial / 5) % 5;  // n..n+4, full column rank
    const MatrixXd Phi = RandomMatrix(m, n, &rng);
    const VectorXd xi = RandomVector(m, &rng);
    const VectorXd rho = SolveOk(Phi, xi);
    VectorXd best;
    const double cost = EnumerateCost(Phi, xi, &best);
    EXPECT_NEAR((Phi * rho - xi).squaredNorm(), cost, 1e-10 * (1 + cost));
    EXPECT_LE((rho - best).norm(), 1e-8 * (1 + best.norm())) << "trial " << trial;
  }
}

TEST(NnlsTest, WideProblemsEqualEnumerationCost) {
  std::mt19937 rng(15);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 6, m = 2 + trial % 4;  // more columns than rows: rank m < n
    const MatrixXd Phi = RandomMatrix(m, n, &rng);
    const VectorXd xi = RandomVector(m, &rng);
    const VectorXd rho = SolveOk(Phi, xi);
    ExpectKkt(Phi, xi, rho, kKktRelTol);
    VectorXd best;
    const double cost = EnumerateCost(Phi, xi, &best);
    EXPECT_NEAR((Phi * rho - xi).squaredNorm(), cost, 1e-10 * (1 + cost));
  }
}

TEST(NnlsTest, DuplicateAndZeroColumns) {
  std::mt19937 rng(16);
  for (int trial = 0; trial < 300; ++trial) {
    MatrixXd Phi = RandomMatrix(14, 8, &rng);
    Phi.col(3) = Phi.col(1);        // duplicate
    Phi.col(6) = 2.5 * Phi.col(0);  // parallel
    Phi.col(5).setZero();           // zero column
    Phi.col(7) = -Phi.col(2);       // opposite: cone contains a line
    const VectorXd xi = RandomVector(14, &rng);
    const VectorXd rho = SolveOk(Phi, xi);
    ExpectKkt(Phi, xi, rho, kKktRelTol);
    EXPECT_EQ(rho(5), 0.0);
    // Enumeration skips dependent column sets: a basic optimal solution exists.
    VectorXd best;
    const double cost = EnumerateCost(Phi, xi, &best);
    EXPECT_NEAR((Phi * rho - xi).squaredNorm(), cost, 1e-9 * (1 + cost));
  }
}

TEST(NnlsTest, RankThreePhi) {
  std::mt19937 rng(17);
  for (int trial = 0; trial < 300; ++trial) {
    const MatrixXd Phi = RandomMatrix(14, 3, &rng) * RandomMatrix(3, 8, &rng);
    const VectorXd xi = RandomVector(14, &rng);
    NnlsResult r;
    const VectorXd rho = SolveOk(Phi, xi, &r);
    ExpectKkt(Phi, xi, rho, kKktRelTol);
    EXPECT_LE((rho.array() > 0).count(), 3);  // a basic solution
    VectorXd best;
    const double cost = EnumerateCost(Phi, xi, &best);
    EXPECT_NEAR((Phi * rho - xi).squaredNorm(), cost, 1e-9 * (1 + cost));
  }
}

TEST(NnlsTest, TrivialCases) {
  std::mt19937 rng(18);
  const MatrixXd Phi = RandomMatrix(14, 8, &rng);
  // xi = 0: rho = 0.
  EXPECT_EQ(SolveOk(Phi, VectorXd::Zero(14)).norm(), 0.0);
  // xi = -Phi * positive: the cone's opposite, rho = 0 is optimal iff Phi^T xi <= 0.
  const MatrixXd Pos = Phi.cwiseAbs();
  const VectorXd xi_neg = -Pos * VectorXd::Ones(8);
  EXPECT_EQ(SolveOk(Pos, xi_neg).norm(), 0.0);
  // xi inside the cone: exact fit, rho equals the generating coefficients.
  VectorXd rho_true(8);
  rho_true << 1, 0, 2, 0, 0.5, 3, 0, 1;
  const MatrixXd Phi_tall = RandomMatrix(14, 8, &rng);
  const VectorXd rho = SolveOk(Phi_tall, Phi_tall * rho_true);
  EXPECT_LE((rho - rho_true).norm(), 1e-12 * rho_true.norm() * 1e2);
  // Zero matrix.
  EXPECT_EQ(SolveOk(MatrixXd::Zero(14, 8), RandomVector(14, &rng)).norm(), 0.0);
}

TEST(NnlsTest, InvalidInput) {
  std::mt19937 rng(19);
  Nnls nnls;
  Nnls::Vector rho;
  MatrixXd Phi = RandomMatrix(14, 8, &rng);
  VectorXd xi = RandomVector(14, &rng);
  Phi(3, 4) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(nnls.Solve(Phi, xi, &rho).status, NnlsStatus::kInvalidInput);
  EXPECT_EQ(rho.size(), 8);
  EXPECT_EQ(rho.norm(), 0.0);
  Phi(3, 4) = 1.0;
  xi(2) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(nnls.Solve(Phi, xi, &rho).status, NnlsStatus::kInvalidInput);
  xi(2) = 1.0;
  EXPECT_EQ(nnls.Solve(Phi, xi.head(13), &rho).status, NnlsStatus::kInvalidInput);
  EXPECT_EQ(nnls.Solve(RandomMatrix(17, 8, &rng), RandomVector(17, &rng), &rho).status,
            NnlsStatus::kInvalidInput);
  EXPECT_EQ(nnls.Solve(RandomMatrix(14, 9, &rng), xi, &rho).status, NnlsStatus::kInvalidInput);
  // The workspace is still good afterwards.
  EXPECT_EQ(nnls.Solve(Phi, xi, &rho).status, NnlsStatus::kConverged);
}

TEST(NnlsTest, IterationLimitLeavesFeasiblePoint) {
  std::mt19937 rng(20);
  Nnls nnls(Nnls::Options{2});
  int limited = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const MatrixXd Phi = RandomMatrix(14, 8, &rng);
    const VectorXd xi = RandomVector(14, &rng);
    Nnls::Vector rho;
    const NnlsResult r = nnls.Solve(Phi, xi, &rho);
    EXPECT_LE(r.iterations, 2);
    EXPECT_GE(rho.minCoeff(), 0.0);
    if (r.status == NnlsStatus::kIterationLimit) ++limited;
  }
  EXPECT_GT(limited, 10);
}

TEST(NnlsTest, ZeroAllocationsInSolve) {
  std::mt19937 rng(21);
  MatrixXd Phi_dyn;
  VectorXd xi_dyn;
  ControllerProblem(2, &rng, &Phi_dyn, &xi_dyn);
  const Eigen::Matrix<double, 14, 8> Phi = Phi_dyn;
  const Eigen::Matrix<double, 14, 1> xi = xi_dyn;
  Nnls nnls;
  Nnls::Vector rho;
  NnlsResult r;
  {
    testing::AllocationCounter counter;
    r = nnls.Solve(Phi, xi, &rho);
    EXPECT_EQ(counter.count(), 0);
  }
  EXPECT_EQ(r.status, NnlsStatus::kConverged);
  EXPECT_GT(r.iterations, 0);
  // Also with the max-size matrix type and a rank-deficient problem.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kSolverMaxRows, kSolverMaxCols> P =
      RandomMatrix(14, 3, &rng) * RandomMatrix(3, 8, &rng);
  {
    testing::AllocationCounter counter;
    r = nnls.Solve(P, xi, &rho);
    EXPECT_EQ(counter.count(), 0);
  }
  EXPECT_EQ(r.status, NnlsStatus::kConverged);
}

}  // namespace
}  // namespace mbc
