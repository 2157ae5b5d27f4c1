#include "mbc/controller/cop_fit.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <random>

#include <glog/logging.h>
#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "alloc_counter.h"

namespace mbc {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Eta = CopFit::Eta;

// The biped's feet (models/biped.urdf): sole centre 0.08 m below and 0.02 m
// ahead of the ankle, sole 0.22 x 0.12 m.
CopFitParams BipedParams() { return CopFitParams::FromModel(RobotModel::Default()); }

// Hand formula for the moment about the ankle of the ground pressure of one
// foot: the force f acts at the CoP point C = sole centre + (d_x, d_y, 0) in
// sole axes, plus tau_n about the sole normal.
Vector3d AnkleTorque(const CopFootInput& foot, const CopFootGeometry& g, double dx, double dy,
                     double tau_n) {
  const Vector3d p_AC_W = foot.R_WS * (g.p_AS_A + Vector3d(dx, dy, 0));
  return p_AC_W.cross(foot.f_W) + tau_n * foot.R_WS.col(2);
}

Vector3d TotalTorque(const CopFitInput& in, const CopFitParams& p, const Eta& eta) {
  Vector3d k = Vector3d::Zero();
  for (int i = 0; i < kNumFeet; ++i) {
    if (eta.segment<3>(3 * i).isZero(0) && !in.feet[i].in_contact) continue;
    k += AnkleTorque(in.feet[i], p.feet[i], eta(3 * i), eta(3 * i + 1), eta(3 * i + 2));
  }
  return k;
}

Matrix3d RandomRotation(std::mt19937* rng, double max_tilt) {
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const double yaw = M_PI * uni(*rng);
  return (Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) *
          Eigen::AngleAxisd(max_tilt * uni(*rng), Vector3d::UnitX()) *
          Eigen::AngleAxisd(max_tilt * uni(*rng), Vector3d::UnitY()))
      .toRotationMatrix();
}

CopFootInput RandomFoot(std::mt19937* rng) {
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  CopFootInput foot;
  foot.in_contact = true;
  foot.mu = 0.65 + 0.35 * uni(*rng);
  foot.R_WS = RandomRotation(rng, 0.4);
  const double fz = 220 + 200 * uni(*rng);
  const Vector3d f_S(0.6 * foot.mu * fz * uni(*rng), 0.6 * foot.mu * fz * uni(*rng), fz);
  foot.f_W = foot.R_WS * f_S;
  return foot;
}

CopFitInput RandomInput(std::mt19937* rng, int num_loaded, double kdot_scale) {
  std::normal_distribution<double> normal(0.0, kdot_scale);
  CopFitInput in;
  for (int i = 0; i < kNumFeet; ++i) in.feet[i] = RandomFoot(rng);
  if (num_loaded == 1) in.feet[(*rng)() % 2].in_contact = false;
  in.kdot_m_desired = Vector3d(normal(*rng), normal(*rng), 0.3 * normal(*rng));
  return in;
}

// Independent KKT check of Eq. (13) built from the hand formula: Psi by finite
// differences of the total ankle torque (exact: it is affine), the objective
// ||k(eta) - kdot_m,d||^2 + eps^2 ||eta - eta_d||^2, and its gradient.
struct HandProblem {
  Eigen::Matrix<double, 3, 6> Psi;
  Vector3d k0;  // torque at eta = 0
  Eigen::Matrix<double, 6, 1> grad_half;
  double cost = 0;
};

HandProblem Hand(const CopFitInput& in, const CopFitParams& p, const Eta& eta_d, const Eta& eta) {
  HandProblem h;
  auto k_of = [&](const Eta& e) {
    Vector3d k = Vector3d::Zero();
    for (int i = 0; i < kNumFeet; ++i)
      if (in.feet[i].in_contact) {
        k += AnkleTorque(in.feet[i], p.feet[i], e(3 * i), e(3 * i + 1), e(3 * i + 2));
      }
    return k;
  };
  h.k0 = k_of(Eta::Zero());
  for (int j = 0; j < 6; ++j) h.Psi.col(j) = k_of(Eta::Unit(j)) - h.k0;
  const Vector3d r = h.Psi * eta + h.k0 - in.kdot_m_desired;
  const double e2 = p.epsilon * p.epsilon;
  h.cost = r.squaredNorm() + e2 * (eta - eta_d).squaredNorm();
  h.grad_half = h.Psi.transpose() * r + e2 * (eta - eta_d);
  return h;
}

// KKT of the box problem to `tol` on the gradient of half the cost, eta feasible.
void ExpectKkt(const CopFitInput& in, const CopFit& fit, const Eta& eta, double tol) {
  const HandProblem h = Hand(in, fit.params(), fit.eta_desired(), eta);
  for (int j = 0; j < 6; ++j) {
    const double lo = fit.lo()(j), hi = fit.hi()(j);
    ASSERT_GE(eta(j), lo);
    ASSERT_LE(eta(j), hi);
    if (lo == hi) continue;
    const double g = h.grad_half(j);
    if (eta(j) - lo <= 1e-10) {
      EXPECT_GE(g, -tol) << j;
    } else if (hi - eta(j) <= 1e-10) {
      EXPECT_LE(g, tol) << j;
    } else {
      EXPECT_LE(std::abs(g), tol) << j;
    }
  }
}

TEST(CopFitTest, HandBuiltBoundsAndPsi) {
  const CopFitParams params = BipedParams();
  EXPECT_NEAR(params.feet[0].p_AS_A.z(), -0.08, 1e-12);
  EXPECT_NEAR(params.feet[0].p_AS_A.x(), 0.02, 1e-12);
  EXPECT_NEAR(params.feet[1].sole_length, 0.22, 1e-12);
  CopFit fit(params);
  std::mt19937 rng(51);
  for (int trial = 0; trial < 100; ++trial) {
    const CopFitInput in = RandomInput(&rng, 2, 10.0);
    CopFitResult result;
    fit.Fit(in, CopSolver::kActiveSet, &result);
    const HandProblem h = Hand(in, params, fit.eta_desired(), result.eta);
    // Rows 0-2 of C are Psi; d_0..2 = kdot_m,d - k(0).
    EXPECT_LE((fit.C().topRows<3>() - h.Psi).norm(), 1e-9 * h.Psi.norm());
    EXPECT_LE((fit.d().head<3>() - (in.kdot_m_desired - h.k0)).norm(), 1e-9 * (1 + h.k0.norm()));
    EXPECT_NEAR(result.cost, h.cost, 1e-9 * (1 + h.cost));
    for (int i = 0; i < kNumFeet; ++i) {
      const Vector3d f_S = in.feet[i].R_WS.transpose() * in.feet[i].f_W;
      EXPECT_NEAR(fit.hi()(3 * i + 2), in.feet[i].mu * f_S.z(), 1e-9);
      EXPECT_NEAR(fit.lo()(3 * i), -0.11, 1e-12);
      EXPECT_NEAR(fit.hi()(3 * i + 1), 0.06, 1e-12);
      // eta_d: torque-free point (when inside the sole).
      const Vector3d tau_d = AnkleTorque(in.feet[i], params.feet[i], fit.eta_desired()(3 * i),
                                         fit.eta_desired()(3 * i + 1), 0.0);
      const bool inside = std::abs(fit.eta_desired()(3 * i)) < 0.11 &&
                          std::abs(fit.eta_desired()(3 * i + 1)) < 0.06;
      if (inside) {
        EXPECT_LE(tau_d.norm(), 1e-9 * in.feet[i].f_W.norm());
      }
      // Realised torque reported by the fit equals the hand formula.
      EXPECT_LE((result.feet[i].ankle_torque_W -
                 AnkleTorque(in.feet[i], params.feet[i], result.eta(3 * i), result.eta(3 * i + 1),
                             result.eta(3 * i + 2)))
                    .norm(),
                1e-9 * (1 + in.feet[i].f_W.norm()));
    }
    EXPECT_LE((result.kdot_m - TotalTorque(in, params, result.eta)).norm(), 1e-9 * 500);
  }
}

// Flat ground, vertical forces F on both feet: the problem separates and has a
// closed form. tau_i = (F d_y, -F (d_x + 0.02), tau_n); eta_d = (-0.02, 0, 0).
TEST(CopFitTest, FlatVerticalClosedForm) {
  const CopFitParams params = BipedParams();
  CopFit fit(params);
  const double F = 250, e2 = params.epsilon * params.epsilon;
  CopFitInput in;
  for (auto& foot : in.feet) {
    foot.in_contact = true;
    foot.f_W = Vector3d(0, 0, F);
    foot.mu = 0.8;
  }
  for (CopSolver solver : {CopSolver::kCeres, CopSolver::kActiveSet}) {
    // Inside the bounds: the unconstrained optimum.
    in.kdot_m_desired = Vector3d(6.0, -4.0, 3.0);
    CopFitResult r;
    fit.Fit(in, solver, &r);
    EXPECT_EQ(r.status, CopFitStatus::kConverged);
    const double y = F * 6.0 / (2 * F * F + e2);    // d_y of each foot
    const double u = -F * -4.0 / (2 * F * F + e2);  // d_x + 0.02
    const double tn = 3.0 / (2 + e2);
    for (int i = 0; i < kNumFeet; ++i) {
      EXPECT_NEAR(r.feet[i].cop_S.y(), y, 1e-9);
      EXPECT_NEAR(r.feet[i].cop_S.x(), u - 0.02, 1e-9);
      EXPECT_NEAR(r.feet[i].normal_moment, tn, 1e-9);
    }
    // Far outside: the CoPs saturate at the sole edge, tau_n at mu F.
    in.kdot_m_desired = Vector3d(100.0, 100.0, 1000.0);
    fit.Fit(in, solver, &r);
    EXPECT_EQ(r.status, CopFitStatus::kConverged);
    for (int i = 0; i < kNumFeet; ++i) {
      EXPECT_EQ(r.feet[i].cop_S.y(), 0.06);
      EXPECT_EQ(r.feet[i].cop_S.x(), -0.11);
      EXPECT_EQ(r.feet[i].normal_moment, 0.8 * F);
    }
  }
}

TEST(CopFitTest, CeresAgreesWithActiveSetAndMeetsKkt) {
  const CopFitParams params = BipedParams();
  CopFit fit(params);
  std::mt19937 rng(52);
  int on_bound = 0, ceres_iterations = 0, polish_steps = 0;
  const int kTrials = 1000;
  for (int trial = 0; trial < kTrials; ++trial) {
    const CopFitInput in = RandomInput(&rng, trial % 4 == 0 ? 1 : 2, 15.0);
    CopFitResult rc, ra;
    fit.Fit(in, CopSolver::kCeres, &rc);
    const Eta lo = fit.lo(), hi = fit.hi();
    fit.Fit(in, CopSolver::kActiveSet, &ra);
    ASSERT_EQ(rc.status, CopFitStatus::kConverged) << trial;
    ASSERT_EQ(ra.status, CopFitStatus::kConverged) << trial;
    EXPECT_TRUE(rc.kkt_ok);
    EXPECT_LE(rc.kkt_violation, 1e-6);
    ExpectKkt(in, fit, rc.eta, 1e-6);
    ExpectKkt(in, fit, ra.eta, 1e-6);
    EXPECT_LE(((rc.eta - ra.eta).array() / (hi - lo).array().max(1e-300)).abs().maxCoeff(), 1e-7)
        << "trial " << trial << "\nceres  " << rc.eta.transpose() << "\nactive "
        << ra.eta.transpose() << "\nKKT " << rc.kkt_violation << " " << ra.kkt_violation;
    EXPECT_NEAR(rc.cost, ra.cost, 1e-9 * (1 + ra.cost));
    // Both backends start near eta_d; a cold-started BVLS on the full 9 x 6
    // problem is a third path to the same optimum.
    BoundedLsq cold;
    BoundedLsq::Vector x_cold;
    ASSERT_EQ(cold.Solve(fit.C(), fit.d(), lo, hi, &x_cold).status, BoundedLsqStatus::kConverged);
    EXPECT_LE(((x_cold - ra.eta).array() / (hi - lo).array().max(1e-300)).abs().maxCoeff(), 1e-7);
    for (int j = 0; j < 6; ++j) on_bound += ra.eta(j) == lo(j) || ra.eta(j) == hi(j);
    ceres_iterations += rc.ceres_iterations;
    polish_steps += rc.active_set_iterations;
  }
  EXPECT_GT(on_bound, kTrials / 5);  // bounds are active in a good share of cases
  std::cout << "bound-active variables " << on_bound << " of " << 6 * kTrials
            << "; mean Ceres iterations " << double(ceres_iterations) / kTrials
            << "; mean polish steps " << double(polish_steps) / kTrials << "\n";
}

// Without the active-set finish, Ceres' bounded trust region stops short of
// the optimum when bounds are active; the KKT check must say so, and agree with
// an independent evaluation of the conditions.
TEST(CopFitTest, KktCheckFlagsCeresWithoutPolish) {
  const CopFitParams params = BipedParams();
  CopFit fit(params);
  CopCeresOptions options;
  options.polish = false;
  options.max_iterations = 50;
  fit.SetCeresOptions(options);
  std::mt19937 rng(58);
  int flagged = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const CopFitInput in = RandomInput(&rng, 2, 15.0);
    CopFitResult r;
    fit.Fit(in, CopSolver::kCeres, &r);
    EXPECT_EQ(r.active_set_iterations, 0);
    EXPECT_GT(r.ceres_iterations, 0);
    // Independent: largest KKT violation from the hand-built gradient.
    const HandProblem h = Hand(in, params, fit.eta_desired(), r.eta);
    double violation = 0;
    for (int j = 0; j < 6; ++j) {
      const double lo = fit.lo()(j), hi = fit.hi()(j), g = h.grad_half(j);
      ASSERT_GE(r.eta(j), lo);
      ASSERT_LE(r.eta(j), hi);
      const double v = r.eta(j) - lo <= 1e-10 ? -g : hi - r.eta(j) <= 1e-10 ? g : std::abs(g);
      violation = std::max(violation, v);
    }
    EXPECT_NEAR(r.kkt_violation, violation, 1e-9 * (1 + violation));
    EXPECT_EQ(r.kkt_ok, violation <= 1e-6);
    EXPECT_EQ(r.status == CopFitStatus::kConverged, r.kkt_ok);
    flagged += !r.kkt_ok;
  }
  EXPECT_GT(flagged, 20);
}

/// Everything written to stderr (fd 2) while f runs.
template <typename F>
std::string CapturedStderr(F f) {
  std::fflush(stderr);
  std::FILE* tmp = std::tmpfile();
  const int saved = dup(2);
  dup2(fileno(tmp), 2);
  f();
  std::fflush(stderr);
  dup2(saved, 2);
  close(saved);
  std::string text;
  std::rewind(tmp);
  for (int c = std::fgetc(tmp); c != EOF; c = std::fgetc(tmp)) text.push_back(static_cast<char>(c));
  std::fclose(tmp);
  return text;
}

// Ceres' trust-region loop reports giving up with LOG(ERROR) whatever its
// logging_type; a CopFit raises glog's threshold so that no such line comes
// out of the tick, and counts the condition in ceres_failed.
TEST(CopFitTest, CeresWritesNothingAndItsFailuresAreCounted) {
  CopFit fit(BipedParams());
  const std::string logged = CapturedStderr([] {
    LOG(ERROR) << "Terminating: Number of consecutive invalid steps more than "
                  "Solver::Options::max_num_consecutive_invalid_steps: 5";
    LOG(WARNING) << "a warning";
  });
  EXPECT_EQ(logged, "");
  std::mt19937 rng(61);
  int failed = 0;
  const std::string solver_output = CapturedStderr([&] {
    for (int trial = 0; trial < 2000; ++trial) {
      // From large requests to none (Ceres then starts at or next to the optimum).
      const double scale = trial % 3 == 0 ? 15.0 : trial % 3 == 1 ? 1e-3 : 1e-9;
      const CopFitInput in = RandomInput(&rng, trial % 4 == 0 ? 1 : 2, scale);
      CopFitResult r;
      fit.Fit(in, CopSolver::kCeres, &r);
      EXPECT_EQ(r.status, CopFitStatus::kConverged) << trial;
      failed += r.ceres_failed;
    }
  });
  EXPECT_EQ(solver_output, "");
  // (Ceres has not given up on this pool; the count is printed, not required.)
  std::cout << "Ceres gave up in " << failed << " of 2000 fits\n";
}

TEST(CopFitTest, InteriorOptimumIsTheUnconstrainedSolution) {
  const CopFitParams params = BipedParams();
  CopFit fit(params);
  std::mt19937 rng(53);
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    CopFitInput in = RandomInput(&rng, 2, 2.0);
    in.kdot_m_desired *= 0.5;
    // Unconstrained optimum of the hand problem (normal equations); eta_d and the
    // bounds are taken from the fit after one call.
    CopFitResult first;
    fit.Fit(in, CopSolver::kActiveSet, &first);
    const HandProblem h = Hand(in, params, fit.eta_desired(), Eta::Zero());
    const double eps = params.epsilon;
    Eigen::Matrix<double, 9, 6> A;
    A << h.Psi, eps * Eigen::Matrix<double, 6, 6>::Identity();
    Eigen::Matrix<double, 9, 1> b;
    b << in.kdot_m_desired - h.k0, eps * fit.eta_desired();
    const Eta eta_free = A.colPivHouseholderQr().solve(b);
    if (((eta_free - fit.lo()).array() <= 0).any() || ((fit.hi() - eta_free).array() <= 0).any()) {
      continue;
    }
    ++checked;
    for (CopSolver solver : {CopSolver::kCeres, CopSolver::kActiveSet}) {
      CopFitResult r;
      fit.Fit(in, solver, &r);
      EXPECT_EQ(r.status, CopFitStatus::kConverged);
      EXPECT_LE((r.eta - eta_free).cwiseAbs().maxCoeff(), 1e-8);
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(CopFitTest, ZeroResidualGivesZeroAnkleTorque) {
  const CopFitParams params = BipedParams();
  CopFit fit(params);
  std::mt19937 rng(54);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    CopFitInput in;
    for (auto& foot : in.feet) {
      foot.in_contact = true;
      foot.R_WS = RandomRotation(&rng, 0.3);
      // Mostly normal force: the line through the ankle meets the sole inside it.
      const double fz = 100 + 300 * std::abs(uni(rng));
      foot.f_W = foot.R_WS * Vector3d(0.3 * fz * uni(rng), 0.3 * fz * uni(rng), fz);
    }
    in.kdot_m_desired.setZero();
    for (CopSolver solver : {CopSolver::kCeres, CopSolver::kActiveSet}) {
      CopFitResult r;
      fit.Fit(in, solver, &r);
      EXPECT_EQ(r.status, CopFitStatus::kConverged);
      for (int i = 0; i < kNumFeet; ++i) {
        const Vector3d f_S = in.feet[i].R_WS.transpose() * in.feet[i].f_W;
        const Eigen::Vector2d under_ankle =
            -params.feet[i].p_AS_A.head<2>() + params.feet[i].p_AS_A.z() / f_S.z() * f_S.head<2>();
        ASSERT_LT(under_ankle.cwiseAbs().maxCoeff(), 0.06);
        EXPECT_LE((r.feet[i].cop_S - under_ankle).norm(), 1e-9);
        EXPECT_LE(r.feet[i].ankle_torque_W.norm(), 1e-7);
        EXPECT_NEAR(r.feet[i].normal_moment, 0.0, 1e-9);
      }
    }
  }
}

TEST(CopFitTest, SingleSupportAndUnloadedFoot) {
  const CopFitParams params = BipedParams();
  CopFit fit(params);
  std::mt19937 rng(55);
  for (int trial = 0; trial < 300; ++trial) {
    CopFitInput in = RandomInput(&rng, 2, 15.0);
    const int lifted = trial % 2;
    if (trial % 3 == 0) {
      in.feet[lifted].in_contact = false;  // lifted
    } else {
      in.feet[lifted].f_W = in.feet[lifted].R_WS * Vector3d(3, 1, -5);  // pulling: unloaded
    }
    CopFitResult rc, ra;
    fit.Fit(in, CopSolver::kCeres, &rc);
    fit.Fit(in, CopSolver::kActiveSet, &ra);
    for (const CopFitResult* r : {&rc, &ra}) {
      EXPECT_EQ(r->status, CopFitStatus::kConverged);
      EXPECT_FALSE(r->feet[lifted].loaded);
      EXPECT_TRUE(r->feet[1 - lifted].loaded);
      EXPECT_EQ(r->eta.segment<3>(3 * lifted).norm(), 0.0);
      EXPECT_EQ(r->feet[lifted].ankle_torque_W.norm(), 0.0);
    }
    in.feet[lifted].in_contact = false;  // the hand problem ignores it
    ExpectKkt(in, fit, rc.eta, 1e-6);
    EXPECT_LE((rc.eta - ra.eta).cwiseAbs().maxCoeff(), 1e-8);
  }
}

TEST(CopFitTest, NoFootLoaded) {
  CopFit fit(BipedParams());
  std::mt19937 rng(59);
  CopFitInput in = RandomInput(&rng, 2, 5.0);
  in.feet[0].in_contact = false;
  in.feet[1].f_W = in.feet[1].R_WS * Vector3d(0, 0, -10);  // pulling: unloaded
  for (CopSolver solver : {CopSolver::kCeres, CopSolver::kActiveSet}) {
    CopFitResult r;
    fit.Fit(in, solver, &r);
    EXPECT_EQ(r.status, CopFitStatus::kConverged);
    EXPECT_EQ(r.eta.norm(), 0.0);
    EXPECT_EQ(r.kdot_m.norm(), 0.0);
    EXPECT_EQ(r.ceres_iterations, 0);
    EXPECT_NEAR(r.cost, in.kdot_m_desired.squaredNorm(), 1e-12);
  }
}

TEST(CopFitTest, BadParametersAreRejected) {
  CopFitParams p = BipedParams();
  p.feet[1].sole_width = 0;
  EXPECT_THROW(CopFit{p}, std::invalid_argument);
  p = BipedParams();
  p.epsilon = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(CopFit{p}, std::invalid_argument);
  p = BipedParams();
  p.feet[0].p_AS_A.z() = 0.01;  // ankle below the sole
  EXPECT_THROW(CopFit{p}, std::invalid_argument);
  p = BipedParams();
  p.ceres.max_iterations = 0;
  EXPECT_THROW(CopFit{p}, std::invalid_argument);
  CopFit fit(BipedParams());
  CopCeresOptions o;
  o.function_tolerance = -1;
  EXPECT_THROW(fit.SetCeresOptions(o), std::invalid_argument);
  try {
    p = BipedParams();
    p.feet[1].sole_length = -0.2;
    CopFit bad(p);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("feet[right].sole_length"), std::string::npos) << e.what();
  }
}

TEST(CopFitTest, InvalidInput) {
  CopFit fit(BipedParams());
  std::mt19937 rng(56);
  CopFitInput in = RandomInput(&rng, 2, 5.0);
  in.feet[1].f_W.x() = std::numeric_limits<double>::quiet_NaN();
  CopFitResult r;
  fit.Fit(in, &r);
  EXPECT_EQ(r.status, CopFitStatus::kInvalidInput);
  EXPECT_EQ(r.eta.norm(), 0.0);
  in = RandomInput(&rng, 2, 5.0);
  in.kdot_m_desired.z() = std::numeric_limits<double>::infinity();
  fit.Fit(in, CopSolver::kActiveSet, &r);
  EXPECT_EQ(r.status, CopFitStatus::kInvalidInput);
  in.kdot_m_desired.z() = 0;
  fit.Fit(in, &r);
  EXPECT_EQ(r.status, CopFitStatus::kConverged);
}

TEST(CopFitTest, Allocations) {
  CopFit fit(BipedParams());
  std::mt19937 rng(57);
  const CopFitInput warm = RandomInput(&rng, 2, 15.0);
  const CopFitInput in = RandomInput(&rng, 2, 15.0);
  CopFitResult r;
  fit.Fit(warm, CopSolver::kCeres, &r);
  fit.Fit(warm, CopSolver::kActiveSet, &r);
  {
    testing::AllocationCounter counter;
    fit.Fit(in, CopSolver::kActiveSet, &r);
    EXPECT_EQ(counter.count(), 0);
  }
  EXPECT_EQ(r.status, CopFitStatus::kConverged);
  std::int64_t ceres_allocations = 0;
  {
    testing::AllocationCounter counter;
    fit.Fit(in, CopSolver::kCeres, &r);
    ceres_allocations = counter.count();
  }
  EXPECT_EQ(r.status, CopFitStatus::kConverged);
  ::testing::Test::RecordProperty("ceres_allocations_per_fit", static_cast<int>(ceres_allocations));
  std::cout << "Ceres backend: " << ceres_allocations << " allocations per fit (not required 0)\n";
}

}  // namespace
}  // namespace mbc
