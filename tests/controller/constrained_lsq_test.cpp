#include "mbc/controller/constrained_lsq.h"

#include <random>

#include <gtest/gtest.h>
#include <Eigen/LU>

#include "alloc_counter.h"

namespace mbc {
namespace {

template <int N, int R, int M>
void CheckAgainstKkt(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  auto rnd = [&](auto& m) {
    for (int i = 0; i < m.size(); ++i) m.data()[i] = g(rng);
  };
  Eigen::Matrix<double, R, N> C;
  Eigen::Matrix<double, R, 1> d;
  Eigen::Matrix<double, M, N> E;
  Eigen::Matrix<double, M, 1> f;
  rnd(C);
  rnd(d);
  rnd(E);
  rnd(f);
  ConstrainedLeastSquares<N, R, M> solver;
  Eigen::Matrix<double, N, 1> x;
  ASSERT_TRUE(solver.Solve(C, d, E, f, &x));
  // Independent answer: the KKT system [C'C E'; E 0] [x; lambda] = [C'd; f].
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(N + M, N + M);
  K.topLeftCorner(N, N) = C.transpose() * C;
  K.topRightCorner(N, M) = E.transpose();
  K.bottomLeftCorner(M, N) = E;
  Eigen::VectorXd rhs(N + M);
  rhs << C.transpose() * d, f;
  const Eigen::VectorXd sol = K.fullPivLu().solve(rhs);
  EXPECT_LT((x - sol.head(N)).norm(), 1e-8 * (1 + sol.head(N).norm())) << "seed " << seed;
  EXPECT_LT((E * x - f).norm(), 1e-10 * (1 + f.norm())) << "seed " << seed;
}

TEST(ConstrainedLeastSquaresTest, DoubleSupportSizesMatchKkt) {
  for (std::uint32_t s = 0; s < 200; ++s) CheckAgainstKkt<18, 18, 12>(s);
}

TEST(ConstrainedLeastSquaresTest, SingleSupportSizesMatchKkt) {
  for (std::uint32_t s = 0; s < 200; ++s) CheckAgainstKkt<18, 18, 6>(1000 + s);
}

TEST(ConstrainedLeastSquaresTest, RankDeficientConstraintsRejected) {
  Eigen::Matrix<double, 18, 18> C = Eigen::Matrix<double, 18, 18>::Identity();
  Eigen::Matrix<double, 18, 1> d = Eigen::Matrix<double, 18, 1>::Ones();
  Eigen::Matrix<double, 6, 18> E = Eigen::Matrix<double, 6, 18>::Random();
  E.row(5) = E.row(4);
  Eigen::Matrix<double, 6, 1> f = Eigen::Matrix<double, 6, 1>::Ones();
  Eigen::Matrix<double, 18, 1> x = Eigen::Matrix<double, 18, 1>::Constant(7);
  ConstrainedLeastSquares<18, 18, 6> solver;
  EXPECT_FALSE(solver.Solve(C, d, E, f, &x));
  EXPECT_EQ(x, (Eigen::Matrix<double, 18, 1>::Constant(7)));
  E.row(5).setRandom();
  f(2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(solver.Solve(C, d, E, f, &x));
}

TEST(ConstrainedLeastSquaresTest, AllocatesNothing) {
  Eigen::Matrix<double, 18, 18> C = Eigen::Matrix<double, 18, 18>::Random();
  Eigen::Matrix<double, 18, 1> d = Eigen::Matrix<double, 18, 1>::Random();
  Eigen::Matrix<double, 12, 18> E = Eigen::Matrix<double, 12, 18>::Random();
  Eigen::Matrix<double, 12, 1> f = Eigen::Matrix<double, 12, 1>::Random();
  Eigen::Matrix<double, 18, 1> x;
  ConstrainedLeastSquares<18, 18, 12> solver;
  mbc::testing::AllocationCounter counter;
  const bool ok = solver.Solve(C, d, E, f, &x);
  EXPECT_EQ(counter.count(), 0);
  EXPECT_TRUE(ok);
}

}  // namespace
}  // namespace mbc
