// PriorityNnls, the strict linear priority of Eq. (9)-(11), against a plain
// NNLS on the first level's rows and against brute-force enumeration of both
// levels (lexicographic_reference.h), on problems shaped like the
// controller's: two feet's friction pyramids, the angular rows of Eq. (9) and
// either regularisation.
#include "mbc/controller/priority_nnls.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "alloc_counter.h"
#include "lexicographic_reference.h"

namespace mbc {
namespace {

/// Unit edges of the 4-sided pyramid of coefficient mu about the z axis of R.
Eigen::Matrix<double, 3, 4> Pyramid(const Eigen::Matrix3d& R, double mu) {
  Eigen::Matrix<double, 3, 4> beta;
  const Eigen::Vector3d n = R.col(2), tx = R.col(0), ty = R.col(1);
  beta.col(0) = (n + mu * tx).normalized();
  beta.col(1) = (n - mu * tx).normalized();
  beta.col(2) = (n + mu * ty).normalized();
  beta.col(3) = (n - mu * ty).normalized();
  return beta;
}

struct Problem {
  Eigen::MatrixXd B;  // linear rows
  Eigen::VectorXd b;
  Eigen::MatrixXd C;  // angular + regularisation rows
  Eigen::VectorXd d;
};

enum class Shape { kRho, kForce };

/// Eq. (11) for `feet` feet (1 or 2): B = [beta_l beta_r], b = m (a - g);
/// C = [w delta; eps I] (kRho) or [w delta; eps blockdiag(beta)] (kForce).
/// `parallel`: both soles flat with the same mu (identical columns).
Problem MakeProblem(std::mt19937* rng, int feet, Shape shape, bool parallel) {
  std::uniform_real_distribution<double> u(-1, 1);
  const double mass = 52, w = 0.5, eps = 0.01;
  const int n = 4 * feet;
  Problem p;
  p.B.resize(3, n);
  Eigen::MatrixXd delta(3, n);
  Eigen::MatrixXd reg = Eigen::MatrixXd::Zero(shape == Shape::kRho ? n : 3 * feet, n);
  const double mu0 = 0.3 + 0.6 * (0.5 + 0.5 * u(*rng));
  for (int i = 0; i < feet; ++i) {
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    double mu = mu0;
    if (!parallel) {
      R = Eigen::AngleAxisd(0.3 * u(*rng),
                            Eigen::Vector3d(u(*rng), u(*rng), 0.2 * u(*rng)).normalized())
              .toRotationMatrix();
      mu = 0.2 + 0.8 * (0.5 + 0.5 * u(*rng));
    }
    const Eigen::Matrix<double, 3, 4> beta = Pyramid(R, mu);
    p.B.middleCols<4>(4 * i) = beta;
    const Eigen::Vector3d arm(0.05 * u(*rng), (i == 0 ? 0.1 : -0.1) + 0.03 * u(*rng),
                              -0.8 + 0.05 * u(*rng));
    for (int j = 0; j < 4; ++j) delta.col(4 * i + j) = arm.cross(beta.col(j));
    if (shape == Shape::kRho) {
      reg.block<4, 4>(4 * i, 4 * i).diagonal().setConstant(eps);
    } else {
      reg.block<3, 4>(3 * i, 4 * i) = eps * beta;
    }
  }
  // Accelerations from gentle (inside the cones) to beyond friction or pulling.
  const int kind = static_cast<int>((*rng)() % 4);
  const double reach = kind == 0 ? 1.0 : kind == 1 ? 4.0 : kind == 2 ? 12.0 : 20.0;
  Eigen::Vector3d a(reach * u(*rng), reach * u(*rng), 3.0 * u(*rng));
  if (kind == 3) a.z() = -9.81 - 2.0 * (1 + u(*rng));  // pulls the robot down: outside every cone
  p.b = mass * (a - Eigen::Vector3d(0, 0, -9.81));
  p.C.resize(3 + reg.rows(), n);
  p.C.topRows<3>() = w * delta;
  p.C.row(2) *= 10.0;  // the yaw row's own weight (forces.w_yaw)
  p.C.bottomRows(reg.rows()) = reg;
  p.d = Eigen::VectorXd::Zero(p.C.rows());
  p.d.head<3>() = w * Eigen::Vector3d(40 * u(*rng), 40 * u(*rng), 10 * u(*rng));
  p.d(2) *= 10.0;
  return p;
}

struct Solved {
  PriorityNnlsResult result;
  Eigen::VectorXd x;
};

Solved SolvePriority(const Problem& p) {
  PriorityNnls solver;
  PriorityNnls::Vector x;
  Solved s;
  s.result = solver.Solve(p.B, p.b, p.C, p.d, &x);
  s.x = x;
  return s;
}

double PlainNnlsResidual(const Problem& p) {
  Nnls nnls;
  Nnls::Vector rho;
  EXPECT_EQ(nnls.Solve(p.B, p.b, &rho).status, NnlsStatus::kConverged);
  return (p.B * Eigen::VectorXd(rho) - p.b).norm();
}

/// Both levels against the plain NNLS and the enumeration; returns whether
/// the first level's optimum had a residual (the request was not admissible).
bool ExpectLexicographicOptimum(const Problem& p, bool compare_x, int trial) {
  const Solved s = SolvePriority(p);
  EXPECT_EQ(s.result.status, PriorityNnlsStatus::kConverged) << trial;
  EXPECT_GE(s.x.minCoeff(), 0.0) << trial;
  const double scale = p.b.norm();
  const double r = (p.B * s.x - p.b).norm();
  // (a) the linear residual is the three rows' own NNLS optimum.
  const double r_nnls = PlainNnlsResidual(p);
  EXPECT_NEAR(r, r_nnls, 1e-9 * scale) << trial;
  EXPECT_NEAR(s.result.primary_residual, r_nnls, 1e-9 * scale) << trial;
  // (b) the second level's objective is the enumeration's.
  const testing::LexicographicReference ref =
      testing::SolveLexicographicByEnumeration(p.B, p.b, p.C, p.d);
  EXPECT_TRUE(ref.found) << trial;
  EXPECT_NEAR(r, ref.primary_residual, 1e-9 * scale) << trial;
  EXPECT_LT((p.B * s.x - ref.y).norm(), 1e-9 * scale) << trial;
  const double objective = (p.C * s.x - p.d).norm();
  EXPECT_NEAR(objective, ref.secondary, 1e-9 * (1 + p.d.norm() + ref.secondary))
      << trial << " iterations " << s.result.iterations;
  if (compare_x) {
    EXPECT_LT((s.x - ref.x).norm(), 1e-7 * (1 + ref.x.norm())) << trial;
  }
  return ref.primary_residual > 1e-6 * scale;
}

TEST(PriorityNnls, TwoFeetRhoRegularisationMatchesEnumeration) {
  std::mt19937 rng(1);
  int inadmissible = 0;
  for (int trial = 0; trial < 300; ++trial) {
    inadmissible +=
        ExpectLexicographicOptimum(MakeProblem(&rng, 2, Shape::kRho, false), true, trial);
  }
  EXPECT_GT(inadmissible, 100);
  EXPECT_LT(inadmissible, 250);
}

TEST(PriorityNnls, TwoFeetForceRegularisationMatchesEnumeration) {
  // eps ||beta_i rho_i|| leaves one flat direction per foot (edge pairs that
  // cancel): x is not unique there, the objective is.
  std::mt19937 rng(2);
  int inadmissible = 0;
  for (int trial = 0; trial < 300; ++trial) {
    inadmissible +=
        ExpectLexicographicOptimum(MakeProblem(&rng, 2, Shape::kForce, false), false, trial);
  }
  EXPECT_GT(inadmissible, 100);
}

TEST(PriorityNnls, ParallelFeetMatchEnumeration) {
  // Both soles flat with one mu: every edge appears twice, and a request
  // beyond friction projects onto an edge or a face that both feet share.
  std::mt19937 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    const Shape shape = trial % 2 == 0 ? Shape::kRho : Shape::kForce;
    ExpectLexicographicOptimum(MakeProblem(&rng, 2, shape, true), shape == Shape::kRho, trial);
  }
}

TEST(PriorityNnls, SingleFootMatchesEnumeration) {
  std::mt19937 rng(4);
  for (int trial = 0; trial < 300; ++trial) {
    Problem p = MakeProblem(&rng, 1, trial % 2 == 0 ? Shape::kRho : Shape::kForce, trial % 3 == 0);
    if (trial % 4 == 0) p.C.topRows<3>().setZero();  // single support, stage A: no angular rows
    ExpectLexicographicOptimum(p, false, trial);
  }
}

TEST(PriorityNnls, GeneralRandomMatricesMatchEnumeration) {
  // Not pyramid-shaped: random B (3-5 rows) and C (with or without eps I).
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0, 1);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 2 + static_cast<int>(rng() % 7), m1 = 3 + static_cast<int>(rng() % 3);
    const bool regularised = trial % 2 == 0;
    const int m2 = 2 + static_cast<int>(rng() % 4);
    Problem p;
    p.B = Eigen::MatrixXd::NullaryExpr(m1, n, [&]() { return g(rng); });
    p.b = Eigen::VectorXd::NullaryExpr(m1, [&]() { return g(rng); });
    p.C = Eigen::MatrixXd::Zero(m2 + (regularised ? n : 0), n);
    p.C.topRows(m2) = Eigen::MatrixXd::NullaryExpr(m2, n, [&]() { return g(rng); });
    if (regularised) p.C.bottomRows(n).diagonal().setConstant(0.1);
    p.d = Eigen::VectorXd::NullaryExpr(p.C.rows(), [&]() { return g(rng); });
    ExpectLexicographicOptimum(p, regularised, trial);
  }
}

TEST(PriorityNnls, ExactLinearRowsWhereTheWeightedSumMissesThem) {
  // The single weighted problem [B; C] (Eq. 11 as one NNLS) trades the linear
  // residual against the rest; the priority solve never does.
  std::mt19937 rng(6);
  int weighted_worse = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Problem p = MakeProblem(&rng, 2, Shape::kForce, false);
    Eigen::MatrixXd Phi(p.B.rows() + p.C.rows(), p.B.cols());
    Phi << p.B, p.C;
    Eigen::VectorXd xi(Phi.rows());
    xi << p.b, p.d;
    Nnls nnls;
    Nnls::Vector rho;
    ASSERT_EQ(nnls.Solve(Phi, xi, &rho).status, NnlsStatus::kConverged);
    const double r_weighted = (p.B * Eigen::VectorXd(rho) - p.b).norm();
    const Solved s = SolvePriority(p);
    const double r_priority = (p.B * s.x - p.b).norm();
    EXPECT_LE(r_priority, r_weighted + 1e-9 * p.b.norm()) << trial;
    if (r_weighted > r_priority + 1e-3) ++weighted_worse;
  }
  EXPECT_GT(weighted_worse, 50);
}

TEST(PriorityNnls, InvalidInput) {
  PriorityNnls solver;
  PriorityNnls::Vector x;
  Eigen::MatrixXd B = Eigen::MatrixXd::Identity(3, 4), C = Eigen::MatrixXd::Identity(4, 4);
  Eigen::VectorXd b = Eigen::VectorXd::Ones(3), d = Eigen::VectorXd::Ones(4);
  EXPECT_EQ(solver.Solve(B, b, C, d, &x).status, PriorityNnlsStatus::kConverged);
  B(1, 1) = std::nan("");
  EXPECT_EQ(solver.Solve(B, b, C, d, &x).status, PriorityNnlsStatus::kInvalidInput);
  EXPECT_EQ(x.size(), 4);
  EXPECT_EQ(x.norm(), 0.0);
  B(1, 1) = 1;
  d(0) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(solver.Solve(B, b, C, d, &x).status, PriorityNnlsStatus::kInvalidInput);
  d(0) = 1;
  EXPECT_EQ(solver.Solve(B, b.head(2), C, d, &x).status, PriorityNnlsStatus::kInvalidInput);
  EXPECT_EQ(solver.Solve(B, b, C.leftCols(3), d, &x).status, PriorityNnlsStatus::kInvalidInput);
  EXPECT_EQ(solver
                .Solve(Eigen::MatrixXd::Identity(3, 9), b, Eigen::MatrixXd::Identity(9, 9),
                       Eigen::VectorXd::Ones(9), &x)
                .status,
            PriorityNnlsStatus::kInvalidInput);
}

TEST(PriorityNnls, NoSecondLevelRowsIsThePlainNnls) {
  std::mt19937 rng(7);
  const Problem p = MakeProblem(&rng, 2, Shape::kRho, false);
  PriorityNnls solver;
  PriorityNnls::Vector x;
  const PriorityNnlsResult r =
      solver.Solve(p.B, p.b, Eigen::MatrixXd::Zero(0, 8), Eigen::VectorXd::Zero(0), &x);
  EXPECT_EQ(r.status, PriorityNnlsStatus::kConverged);
  EXPECT_NEAR((p.B * Eigen::VectorXd(x) - p.b).norm(), PlainNnlsResidual(p), 1e-9 * p.b.norm());
}

TEST(PriorityNnls, AllocatesNothing) {
  std::mt19937 rng(8);
  PriorityNnls solver;
  PriorityNnls::Vector x;
  for (int trial = 0; trial < 50; ++trial) {
    const Problem p = MakeProblem(&rng, 1 + trial % 2, trial % 3 == 0 ? Shape::kRho : Shape::kForce,
                                  trial % 5 == 0);
    testing::AllocationCounter counter;
    const PriorityNnlsResult r = solver.Solve(p.B, p.b, p.C, p.d, &x);
    EXPECT_EQ(counter.count(), 0) << trial;
    EXPECT_EQ(r.status, PriorityNnlsStatus::kConverged) << trial;
  }
}

}  // namespace
}  // namespace mbc
