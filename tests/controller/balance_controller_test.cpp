// The balance tick, Eq. (3)-(17), checked against properties that do not
// depend on how it is computed: friction pyramids, sole rectangles, the
// Newton-Euler sums of the realised wrenches, the constraint and momentum
// equations of Eq. (14), torque limits, allocation and finiteness.
#include "mbc/controller/balance_controller.h"

#include <cmath>
#include <cstring>
#include <optional>
#include <random>

#include <gtest/gtest.h>

#include "alloc_counter.h"
#include "lexicographic_reference.h"

namespace mbc {
namespace {

const RobotModel& Model() {
  static const RobotModel model = RobotModel::Default();
  return model;
}

BalanceParams Params(CopSolver solver = CopSolver::kActiveSet) {
  BalanceParams p = LoadBalanceParams(DefaultBalanceParamsPath());
  p.cop_solver = solver;
  return p;
}

/// Standing with bent knees, feet flat under the hips (the reference posture).
BalanceInput Standing() {
  BalanceInput in;
  in.q << 0, 0, 0.85, 1, 0, 0, 0, 0, 0, -0.3, 0.6, -0.3, 0, 0, 0, -0.3, 0.6, -0.3, 0;
  in.v.setZero();
  return in;
}

/// Standing on one foot: the support leg's hip and ankle roll set (by a
/// secant search on the model) so that the CoM is over the support sole.
BalanceInput SingleSupport(Foot support) {
  BalanceInput in = Standing();
  in.contact = {support == Foot::kLeft, support == Foot::kRight};
  const int hip_roll = (support == Foot::kLeft ? 0 : 6) + 1, ankle_roll = hip_roll + 4;
  DynamicsWorkspace dyn(Model());
  auto offset = [&](double roll) {
    in.q(7 + hip_roll) = roll;
    in.q(7 + ankle_roll) = -roll;
    UpdateKinematics(Model(), in.q, in.v, &dyn);
    return dyn.p_WCom.y() - dyn.feet[index(support)].X_WS.translation().y();
  };
  double a = 0, b = support == Foot::kLeft ? -0.1 : 0.1, fa = offset(a), fb = offset(b);
  for (int i = 0; i < 20 && std::abs(fb) > 1e-12; ++i) {
    const double c = b - fb * (b - a) / (fb - fa);
    a = b;
    fa = fb;
    b = c;
    fb = offset(b);
  }
  EXPECT_LT(std::abs(offset(b)), 1e-9);
  return in;
}

/// Sets the loaded legs' joint rates so that those feet stand still while
/// the base moves with in->v's base part (what a push does to a robot whose
/// feet stay on the ground).
void StationaryFeet(BalanceInput* in) {
  DynamicsWorkspace dyn(Model());
  UpdateKinematics(Model(), in->q, in->v, &dyn);
  for (Foot f : kFeet) {
    const int i = index(f);
    if (!in->contact[i]) continue;
    const Eigen::Matrix<double, 6, 6> J_leg = dyn.feet[i].J.block<6, 6>(0, 6 + 6 * i);
    const Eigen::Matrix<double, 6, 6> J_base = dyn.feet[i].J.leftCols<6>();
    in->v.segment<6>(6 + 6 * i) = -J_leg.fullPivLu().solve(J_base * in->v.head<6>());
  }
  UpdateKinematics(Model(), in->q, in->v, &dyn);
  for (Foot f : kFeet) {
    if (in->contact[index(f)]) {
      EXPECT_LT(dyn.feet[index(f)].V_WA.norm(), 1e-9);
    }
  }
}

/// A random state around the standing posture: base tilted, joints moved,
/// velocities large enough to ask for inadmissible momentum rates.
BalanceInput RandomState(std::mt19937* rng, double speed) {
  std::uniform_real_distribution<double> u(-1, 1);
  BalanceInput in = Standing();
  const Eigen::Quaterniond qb = Eigen::Quaterniond(
      Eigen::AngleAxisd(0.3 * u(*rng), Eigen::Vector3d(u(*rng), u(*rng), u(*rng)).normalized()));
  in.q.segment<4>(3) << qb.w(), qb.x(), qb.y(), qb.z();
  for (int i = 0; i < kNumJoints; ++i) {
    const ModelJoint& j = Model().joint(i);
    in.q(7 + i) = std::clamp(in.q(7 + i) + 0.3 * u(*rng), j.lower, j.upper);
  }
  for (int i = 0; i < kNv; ++i) in.v(i) = speed * u(*rng);
  in.friction = {0.2 + 0.5 * (1 + u(*rng)), 0.2 + 0.5 * (1 + u(*rng))};
  const int stance = static_cast<int>((*rng)() % 3);
  in.contact = {stance != 2, stance != 1};
  return in;
}

struct Tick {
  BalanceWorkspace ws;
  JointVector tau;
  explicit Tick(const BalanceParams& p) : ws(Model(), p) {}
  /// One tick on `in` from a reference reset at `reference`.
  Tick(const BalanceParams& p, const BalanceInput& reference, const BalanceInput& in) : Tick(p) {
    ResetBalanceReference(Model(), p, reference, &ws);
    ComputeBalanceTorques(Model(), p, in, &ws, &tau);
  }
};

/// The CoP of a foot wrench (ankle torque tau_A, force f) on the sole plane,
/// computed from scratch: the point p of the plane about which the moment is
/// along the normal.
Eigen::Vector3d CopOfWrench(const FootKinematics& fk, const Eigen::Vector3d& tau_A,
                            const Eigen::Vector3d& f) {
  const Eigen::Vector3d n = fk.X_WS.linear().col(2);
  const Eigen::Vector3d a = fk.X_WA.translation(), s = fk.X_WS.translation();
  // Moment about p: tau_A + (a - p) x f. With p = s + x tx + y ty, solve the
  // two tangential components for (x, y).
  const Eigen::Vector3d tx = fk.X_WS.linear().col(0), ty = fk.X_WS.linear().col(1);
  Eigen::Matrix2d M;
  Eigen::Vector2d rhs;
  const Eigen::Vector3d m0 = tau_A + (a - s).cross(f);
  const Eigen::Vector3d cx = -tx.cross(f), cy = -ty.cross(f);
  M << cx.dot(tx), cy.dot(tx), cx.dot(ty), cy.dot(ty);
  rhs << -m0.dot(tx), -m0.dot(ty);
  const Eigen::Vector2d xy = M.fullPivLu().solve(rhs);
  (void)n;
  return s + xy.x() * tx + xy.y() * ty;
}

TEST(BalanceControllerTest, EveryRealisedContactIsAdmissible) {
  std::mt19937 rng(42);
  int tested = 0, inadmissible_requests = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const double speed = (trial % 3 == 0) ? 3.0 : 0.5;
    const BalanceInput in = RandomState(&rng, speed);
    Tick t(Params());
    ComputeBalanceTorques(Model(), Params(), in, &t.ws, &t.tau);
    ASSERT_NE(t.ws.status, TickStatus::kInvalidInput) << trial;
    if (t.ws.status != TickStatus::kOk) continue;
    ++tested;
    if ((t.ws.ldot_admissible - t.ws.ldot_desired).norm() > 1e-3 ||
        (t.ws.kdot_admissible - t.ws.kdot_desired).norm() > 1e-3) {
      ++inadmissible_requests;
    }
    for (Foot f : kFeet) {
      const int i = index(f);
      const FootOutput& fo = t.ws.feet[i];
      const FootKinematics& fk = t.ws.dynamics.feet[i];
      if (!fo.loaded) {
        EXPECT_EQ(fo.force_W.norm(), 0.0);
        continue;
      }
      const Eigen::Vector3d f_S = fk.X_WS.linear().transpose() * fo.force_W;
      const double mu = in.friction[i];
      const double tol = 1e-9 * (1 + fo.force_W.norm());
      // Inside the 4-edge pyramid (a diamond section), hence inside the cone.
      EXPECT_GE(f_S.z(), -tol) << trial;
      EXPECT_LE(std::abs(f_S.x()) + std::abs(f_S.y()), mu * f_S.z() + tol) << trial;
      // CoP inside the sole rectangle and |tau_n| <= mu f_z r.
      const ModelFoot& mf = Model().foot(f);
      EXPECT_LE(std::abs(fo.cop_S.x()), mf.sole_length / 2 + 1e-9) << trial;
      EXPECT_LE(std::abs(fo.cop_S.y()), mf.sole_width / 2 + 1e-9) << trial;
      EXPECT_LE(std::abs(fo.normal_moment), mu * f_S.z() * Params().torsion_radius_m + tol)
          << trial;
      // The reported CoP is where the wrench's tangential moment vanishes.
      if (f_S.z() > 1.0) {
        EXPECT_LT((CopOfWrench(fk, fo.ankle_torque_W, fo.force_W) - fo.cop_W).norm(), 1e-7)
            << trial;
      }
    }
    // Eq. (5)-(8) by hand from the realised wrenches.
    Eigen::Vector3d l = Model().mass() * Model().gravity(), k = Eigen::Vector3d::Zero();
    for (Foot f : kFeet) {
      const FootOutput& fo = t.ws.feet[index(f)];
      l += fo.force_W;
      k += (t.ws.dynamics.feet[index(f)].X_WA.translation() - t.ws.dynamics.p_WCom)
               .cross(fo.force_W) +
           fo.ankle_torque_W;
    }
    EXPECT_LT((l - t.ws.ldot_admissible).norm(), 1e-9 * (1 + l.norm()));
    EXPECT_LT((k - t.ws.kdot_admissible).norm(), 1e-9 * (1 + k.norm()));
    for (int j = 0; j < kNumJoints; ++j) {
      EXPECT_LE(std::abs(t.tau(j)), Model().joint(j).effort_limit) << trial;
    }
  }
  EXPECT_GT(tested, 950);
  EXPECT_GT(inadmissible_requests, 100) << "the sample must include inadmissible requests";
}

TEST(BalanceControllerTest, AdmissibleDesiredRatesAreMetExactly) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const BalanceInput reference = trial % 3 == 0   ? Standing()
                                   : trial % 3 == 1 ? SingleSupport(Foot::kLeft)
                                                    : SingleSupport(Foot::kRight);
    BalanceInput in = reference;
    // Small CoM errors and momentum: admissible requests.
    for (int i = 0; i < 6; ++i) in.v(i) = 0.01 * u(rng);
    in.q(0) += 0.005 * u(rng);
    in.q(1) += 0.005 * u(rng);
    in.friction = {0.6 + 0.3 * u(rng), 0.6 + 0.3 * u(rng)};
    Tick t(Params());
    // The reference comes from the unperturbed posture.
    ResetBalanceReference(Model(), Params(), reference, &t.ws);
    ComputeBalanceTorques(Model(), Params(), in, &t.ws, &t.tau);
    ASSERT_EQ(t.ws.status, TickStatus::kOk) << trial;
    const double weight = Model().mass() * 9.81;
    EXPECT_LT((t.ws.ldot_admissible - t.ws.ldot_desired).norm(), 1e-6 * weight) << trial;
    // Eq. (13)'s regularisation eps ||eta - eta_d|| moves the normal moment
    // by about eps^2 |tau_n|: allow that on top of 1e-6.
    double tau_n = 0;
    for (const FootOutput& fo : t.ws.feet) tau_n += std::abs(fo.normal_moment);
    const double eps2 = Params().cop_epsilon * Params().cop_epsilon;
    EXPECT_LT((t.ws.kdot_admissible - t.ws.kdot_desired).norm(), 1e-6 + 2 * eps2 * tau_n) << trial;
  }
}

TEST(BalanceControllerTest, LinearPriorityKeepsLinearMomentumAngularGivesWay) {
  // Single support, the CoM moving forward at 0.1 m/s: keeping k = 0 would
  // need the CoP 0.3 m ahead of the foot, far outside the sole.
  const BalanceInput reference = SingleSupport(Foot::kLeft);
  BalanceInput in = reference;
  in.v(0) = 0.1;
  StationaryFeet(&in);
  // The extremes weight the two momenta (1, w) and (w, 1): with the paper's
  // w = 0.1 they are strict priorities.
  BalanceParams lin = Params();
  lin.force_w = 0.1;
  lin.force_w_yaw.reset();
  BalanceParams ang = lin;
  ang.strategy = 1.0;
  Tick tl(lin), ta(ang);
  ResetBalanceReference(Model(), lin, reference, &tl.ws);
  ResetBalanceReference(Model(), ang, reference, &ta.ws);
  ComputeBalanceTorques(Model(), lin, in, &tl.ws, &tl.tau);
  ComputeBalanceTorques(Model(), ang, in, &ta.ws, &ta.tau);
  ASSERT_EQ(tl.ws.status, TickStatus::kOk);
  ASSERT_EQ(ta.ws.status, TickStatus::kOk);
  const double l_err_lin = (tl.ws.ldot_admissible - tl.ws.ldot_desired).norm();
  const double k_err_lin = (tl.ws.kdot_admissible - tl.ws.kdot_desired).norm();
  const double l_err_ang = (ta.ws.ldot_admissible - ta.ws.ldot_desired).norm();
  const double k_err_ang = (ta.ws.kdot_admissible - ta.ws.kdot_desired).norm();
  EXPECT_LT(l_err_lin, 1e-6 * Model().mass() * 9.81) << "linear priority keeps ldot";
  EXPECT_GT(k_err_lin, 10.0) << "and angular momentum gives way";
  // The CoP sits on the front edge of the sole (Fig. 4 left).
  EXPECT_NEAR(tl.ws.feet[0].cop_S.x(), Model().foot(Foot::kLeft).sole_length / 2, 1e-9);
  // Angular priority does the opposite.
  EXPECT_LT(k_err_ang, 0.2 * k_err_lin);
  EXPECT_GT(l_err_ang, 10.0);
}

TEST(BalanceControllerTest, StrategyBlendKeepsTheNormalMomentWithinMuFzR) {
  // Single support, between and at the extremes of Fig. 4: the blend
  // re-solves the force with the CoP and the normal moment of the
  // linear-priority fit, and a smaller normal force lowers the torsion
  // bound |tau_n| <= mu f_z r (r = cop.torsion_radius_m, 0.05 m) below the
  // moment the fit chose. Yaw rates make the fit use torsion.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  int saturated = 0, tested = 0;
  for (int trial = 0; trial < 120; ++trial) {
    const Foot support = trial % 2 == 0 ? Foot::kLeft : Foot::kRight;
    const BalanceInput reference = SingleSupport(support);
    BalanceInput in = reference;
    for (int k = 0; k < 6; ++k) in.v(k) = 0.3 * u(rng);
    in.v(5) = 2.0 * u(rng);  // base yaw rate [rad/s]
    StationaryFeet(&in);
    in.friction = {0.5 + 0.4 * u(rng), 0.5 + 0.4 * u(rng)};
    BalanceParams p = Params();
    p.strategy = trial % 3 == 0 ? 1.0 : 0.5;
    Tick t(p, reference, in);
    if (t.ws.status != TickStatus::kOk) continue;
    ++tested;
    const int i = index(support);
    const FootOutput& fo = t.ws.feet[i];
    const Eigen::Vector3d n = t.ws.dynamics.feet[i].X_WS.linear().col(2);
    const double bound = in.friction[i] * std::max(fo.force_W.dot(n), 0.0) * p.torsion_radius_m;
    EXPECT_LE(std::abs(fo.normal_moment), bound * (1 + 1e-12) + 1e-12)
        << trial << ": f_z " << fo.force_W.dot(n) << ", mu " << in.friction[i];
    if (bound > 0 && std::abs(fo.normal_moment) >= bound * (1 - 1e-9)) ++saturated;
  }
  EXPECT_GT(tested, 100);
  EXPECT_GT(saturated, 10) << "the sample must reach the torsion bound";
}

TEST(BalanceControllerTest, StrictLinearPriorityIsExact) {
  // Linear priority (strategy 0) on random states, many of which ask for
  // more than the pyramids allow: (a) the linear rows' residual
  // ||sum beta rho - (ldot_d - m g)|| is their own optimum over rho >= 0
  // (a plain NNLS on those three rows), and (b) among the rho that reach it,
  // the rest of Eq. (11) is as small as brute-force enumeration finds.
  std::mt19937 rng(2024);
  const BalanceParams p = Params();
  int tested = 0, inadmissible = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const BalanceInput in = RandomState(&rng, trial % 2 == 0 ? 3.0 : 1.0);
    Tick t(p);
    ComputeBalanceTorques(Model(), p, in, &t.ws, &t.tau);
    if (t.ws.support == Support::kNone || t.ws.status != TickStatus::kOk) continue;
    ++tested;
    const int rows = static_cast<int>(t.ws.Phi.rows()), cols = static_cast<int>(t.ws.Phi.cols());
    const Eigen::MatrixXd B = t.ws.Phi.topRows(3), C = t.ws.Phi.bottomRows(rows - 3);
    const Eigen::VectorXd b = t.ws.xi.head(3), d = t.ws.xi.tail(rows - 3);
    const Eigen::VectorXd rho = t.ws.rho;
    ASSERT_EQ(rho.size(), cols);
    // The realised forces are beta rho.
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    for (const FootOutput& fo : t.ws.feet) f += fo.force_W;
    EXPECT_LT((f - B * rho).norm(), 1e-9 * (1 + f.norm())) << trial;
    const double weight = Model().mass() * 9.81;
    EXPECT_LT((b - (t.ws.ldot_desired - Model().mass() * Model().gravity())).norm(), 1e-9 * weight);
    Nnls nnls;
    Nnls::Vector rho_linear;
    ASSERT_EQ(nnls.Solve(B, b, &rho_linear).status, NnlsStatus::kConverged);
    const double optimum = (B * Eigen::VectorXd(rho_linear) - b).norm();
    const double residual = (B * rho - b).norm();
    EXPECT_NEAR(residual, optimum, 1e-9 * b.norm()) << trial << ": optimum " << optimum;
    const testing::LexicographicReference ref =
        testing::SolveLexicographicByEnumeration(B, b, C, d);
    ASSERT_TRUE(ref.found) << trial;
    EXPECT_NEAR(residual, ref.primary_residual, 1e-9 * b.norm()) << trial;
    EXPECT_NEAR((C * rho - d).norm(), ref.secondary, 1e-9 * (1 + d.norm() + ref.secondary))
        << trial;
    if (optimum > 1e-3) ++inadmissible;
  }
  EXPECT_GT(tested, 40);
  EXPECT_GT(inadmissible, 10) << "the sample must include inadmissible linear requests";
}

TEST(BalanceControllerTest, DoubleSupportPushLinearPriority) {
  // A forward push has left the CoM moving at 0.15 m/s: the two feet cannot
  // keep k = 0 and the desired force; linear momentum wins.
  BalanceInput in = Standing();
  in.v(0) = 0.15;
  StationaryFeet(&in);
  Tick t(Params());
  ResetBalanceReference(Model(), Params(), Standing(), &t.ws);
  ComputeBalanceTorques(Model(), Params(), in, &t.ws, &t.tau);
  ASSERT_EQ(t.ws.status, TickStatus::kOk);
  EXPECT_LT((t.ws.ldot_admissible - t.ws.ldot_desired).norm(), 1e-6 * Model().mass() * 9.81);
  EXPECT_GT((t.ws.kdot_admissible - t.ws.kdot_desired).norm(), 1.0);
}

TEST(BalanceControllerTest, FeetOnTwoInclinedPlanesRespectTheirOwnCones) {
  // Soles pitched +10 and -10 degrees (ankle pitch against the legs), a
  // slippery right support (mu 0.3) beside a good left one (mu 0.9), and a
  // sideways CoM velocity that asks for a tangential force.
  BalanceInput in = Standing();
  in.q(7 + 4) += 0.1745;
  in.q(7 + 10) -= 0.1745;
  in.friction = {0.9, 0.3};
  in.v(1) = 0.1;
  StationaryFeet(&in);
  Tick t(Params());
  ResetBalanceReference(Model(), Params(), in, &t.ws);
  ComputeBalanceTorques(Model(), Params(), in, &t.ws, &t.tau);
  ASSERT_EQ(t.ws.status, TickStatus::kOk);
  double ratio[2];
  for (Foot f : kFeet) {
    const int i = index(f);
    const Eigen::Matrix3d R = t.ws.dynamics.feet[i].X_WS.linear();
    // The two soles' normals differ by about 20 degrees.
    const Eigen::Vector3d f_S = R.transpose() * t.ws.feet[i].force_W;
    EXPECT_GE(f_S.z(), 0.0) << name(f);
    ratio[i] = f_S.z() > 0 ? (std::abs(f_S.x()) + std::abs(f_S.y())) / f_S.z() : 0.0;
    EXPECT_LE(ratio[i], in.friction[i] + 1e-9) << name(f);
  }
  const double angle = std::acos(
      t.ws.dynamics.feet[0].X_WS.linear().col(2).dot(t.ws.dynamics.feet[1].X_WS.linear().col(2)));
  EXPECT_NEAR(angle, 2 * 0.1745, 0.02);
  // The good foot carries tangential force beyond what the slippery one may.
  EXPECT_GT(ratio[0], 0.3);
}

TEST(BalanceControllerTest, JointAccelerationsMeetFootConstraintsAndMomentum) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    BalanceInput in = RandomState(&rng, 0.3);
    BalanceParams p = Params();
    const bool full_momentum = trial % 2 == 0;
    in.contact = {true, full_momentum || trial % 4 != 1};
    if (full_momentum) p.accel_w = 1.0;
    Tick t(p);
    ComputeBalanceTorques(Model(), p, in, &t.ws, &t.tau);
    if (t.ws.status != TickStatus::kOk) continue;
    const DynamicsWorkspace& dyn = t.ws.dynamics;
    for (Foot f : kFeet) {
      const int i = index(f);
      if (!t.ws.feet[i].loaded) continue;
      const Vector6d lhs = dyn.feet[i].J * t.ws.qdd + dyn.feet[i].Jdot_v;
      EXPECT_LT((lhs - t.ws.foot_accel_desired[i]).norm(), 1e-8 * (1 + lhs.norm())) << trial;
    }
    if (full_momentum) {
      // w = 1 in double support: 6 free accelerations meet the 6 momentum rows.
      Vector6d hdot_a;
      hdot_a << t.ws.kdot_admissible, t.ws.ldot_admissible;
      const Vector6d hdot = dyn.A * t.ws.qdd + dyn.Adot_v;
      EXPECT_LT((hdot - hdot_a).norm(), 1e-6 * (1 + hdot_a.norm())) << trial;
    }
  }
}

TEST(BalanceControllerTest, HybridDynamicsTorquesRealiseTheWrenches) {
  // tau_ff with the realised wrenches: plain inverse dynamics at the hybrid
  // base acceleration and the chosen joint accelerations gives zero base
  // force and the same joint torques.
  BalanceInput in = Standing();
  in.v(0) = 0.05;
  Tick t(Params());
  ComputeBalanceTorques(Model(), Params(), in, &t.ws, &t.tau);
  ASSERT_EQ(t.ws.status, TickStatus::kOk);
  VelocityVector qdd;
  qdd << t.ws.base_qdd_hybrid, t.ws.qdd.tail<kNumJoints>();
  std::array<Vector6d, kNumFeet> w;
  for (Foot f : kFeet)
    w[index(f)] << t.ws.feet[index(f)].ankle_torque_W, t.ws.feet[index(f)].force_W;
  DynamicsWorkspace dyn(Model());
  UpdateKinematics(Model(), in.q, in.v, &dyn);
  VelocityVector tau;
  InverseDynamics(Model(), qdd, w, &dyn, &tau);
  EXPECT_LT(tau.head<6>().norm(), 1e-8);
  EXPECT_LT((tau.tail<kNumJoints>() - t.ws.tau_ff).norm(), 1e-8);
}

/// The standing robot carried rigidly (joints fixed) by a support that
/// accelerates by `a` from rest: at time t the base is at p0 + a t^2 / 2,
/// moving at a t, and so are the feet.
BalanceInput Carried(const Eigen::Vector3d& a, double t) {
  BalanceInput in = Standing();
  in.q.head<3>() += 0.5 * a * t * t;
  in.v.head<3>() = a * t;
  return in;
}

TEST(BalanceMovingGroundTest, LipmReferenceLeansIntoTheMeasuredSupportAcceleration) {
  BalanceParams p = Params();
  p.com_reference = ComReference::kSupportLipm;
  const Eigen::Vector3d a(0.5, -0.3, 2.0);  // forward, rightward and upward [m/s^2]
  BalanceWorkspace ws(Model(), p);
  JointVector tau;
  const int ticks = 4000;  // the filters' time constants are 32 ms and 2 x 159 ms
  for (int k = 0; k <= ticks; ++k) {
    ComputeBalanceTorques(Model(), p, Carried(a, k * p.control_period_s), &ws, &tau);
  }
  // The filtered acceleration of the feet is the support's.
  EXPECT_LT((ws.support_acceleration - a).norm(), 1e-6) << ws.support_acceleration.transpose();
  // Hand formula: the horizontal acceleration times z / (g + a_up).
  const double h = ws.reference.com_height;
  const Eigen::Vector3d lean(0.5 * h / (9.81 + 2.0), -0.3 * h / (9.81 + 2.0), 0);
  EXPECT_LT((ws.com_lean - lean).norm(), 1e-6) << ws.com_lean.transpose();
  // The desired CoM: over the soles' mid-point at the reference height, plus the lean.
  const DynamicsWorkspace& dyn = ws.dynamics;
  const Eigen::Vector3d mid =
      0.5 * (dyn.feet[0].X_WS.translation() + dyn.feet[1].X_WS.translation());
  EXPECT_LT((ws.p_WCom_desired - (mid + Eigen::Vector3d(0, 0, h) + lean)).norm(), 1e-6);
  // Eq. (3) with the support's acceleration fed forward.
  const Eigen::Vector3d ldot =
      dyn.mass * (a + p.gamma11.cwiseProduct(ws.v_WCom_desired - dyn.v_WCom) +
                  p.gamma12.cwiseProduct(ws.p_WCom_desired - dyn.p_WCom));
  EXPECT_LT((ws.ldot_desired - ldot).norm(), 1e-6 * ldot.norm());
  // The desired CoM velocity is the feet's, through the first-order filter,
  // which lags a ramp by (1 - alpha) / alpha samples.
  const double alpha = 1 - std::exp(-2 * M_PI * p.support_velocity_cutoff_hz * p.control_period_s);
  const double lag = (1 - alpha) / alpha * p.control_period_s;
  EXPECT_LT((ws.v_WCom_desired - a * (ticks * p.control_period_s - lag)).norm(), 1e-6);
}

TEST(BalanceMovingGroundTest, SoleMidpointReferenceAsksTheFeedbackForTheSupportAcceleration) {
  const BalanceParams p = Params();  // the shipped, paper-like reference
  ASSERT_EQ(p.com_reference, ComReference::kSoleMidpoint);
  BalanceWorkspace ws(Model(), p);
  JointVector tau;
  for (int k = 0; k <= 2000; ++k) {
    ComputeBalanceTorques(Model(), p, Carried(Eigen::Vector3d(0.5, 0, 0), k * 1e-3), &ws, &tau);
  }
  EXPECT_EQ(ws.com_lean, Eigen::Vector3d::Zero());
  EXPECT_EQ(ws.com_acceleration_feedforward, Eigen::Vector3d::Zero());
  const DynamicsWorkspace& dyn = ws.dynamics;
  const Eigen::Vector3d ldot = dyn.mass * (p.gamma11.cwiseProduct(ws.v_WCom_desired - dyn.v_WCom) +
                                           p.gamma12.cwiseProduct(ws.p_WCom_desired - dyn.p_WCom));
  EXPECT_LT((ws.ldot_desired - ldot).norm(), 1e-9 * (1 + ldot.norm()));
}

TEST(BalanceMovingGroundTest, FollowSupportTurnsTheFeetsDesiredOrientationWithThePlate) {
  BalanceParams p = Params();
  p.foot_reference = FootReference::kFollowSupport;
  // The whole robot turning about the vertical through its base origin at
  // 0.2 rad/s, as on a turntable.
  const Eigen::Vector3d w(0, 0, 0.2);
  auto turned = [&](double t) {
    BalanceInput in = Standing();
    const Eigen::Quaterniond q(Eigen::AngleAxisd(w.z() * t, Eigen::Vector3d::UnitZ()));
    in.q.segment<4>(3) << q.w(), q.x(), q.y(), q.z();
    in.v.segment<3>(3) = w;
    return in;
  };
  BalanceWorkspace ws(Model(), p);
  JointVector tau;
  std::array<Eigen::Matrix3d, kNumFeet> before;
  const int settle = 1000, span = 500;
  for (int k = 0; k <= settle + span; ++k) {
    ComputeBalanceTorques(Model(), p, turned(k * 1e-3), &ws, &tau);
    if (k == settle) before = ws.R_WA_follow;
  }
  for (Foot f : kFeet) {
    const int i = index(f);
    // Over the span the desired orientation turned as the foot did: 0.1 rad about z.
    const Eigen::AngleAxisd turn(ws.R_WA_follow[i] * before[i].transpose());
    EXPECT_NEAR(turn.angle(), w.z() * span * 1e-3, 1e-6);
    EXPECT_NEAR(turn.axis().z(), 1.0, 1e-6);
    // And the foot is asked for the turntable's motion: the angular feed-forward
    // (zero: constant rate) and no orientation error beyond the filter's lag.
    EXPECT_LT(ws.foot_accel_desired[i].head<3>().norm(), p.foot_kp * 0.2 * 0.05);
  }
  // With fixed references the desired orientation stays where it started,
  // and the foot is pulled back by kp times the angle turned.
  BalanceParams fixed = Params();
  BalanceWorkspace wf(Model(), fixed);
  for (int k = 0; k <= settle + span; ++k)
    ComputeBalanceTorques(Model(), fixed, turned(k * 1e-3), &wf, &tau);
  EXPECT_NEAR(wf.foot_accel_desired[0].z(), -fixed.foot_kp * w.z() * (settle + span) * 1e-3,
              1e-6 * fixed.foot_kp);
}

TEST(BalanceMovingGroundTest, DebounceHoldsTheSupportUntilTheFlagHasChangedLongEnough) {
  BalanceParams p = Params();
  p.contact_debounce_s = 0.005;  // 5 ticks
  BalanceWorkspace ws(Model(), p);
  JointVector tau;
  BalanceInput in = Standing();
  ComputeBalanceTorques(Model(), p, in, &ws, &tau);
  EXPECT_EQ(ws.support, Support::kDouble);
  in.contact = {true, false};
  for (int k = 0; k < 4; ++k) {
    ComputeBalanceTorques(Model(), p, in, &ws, &tau);
    EXPECT_EQ(ws.support, Support::kDouble) << k;
  }
  // A flag back for one tick restarts the count.
  in.contact = {true, true};
  ComputeBalanceTorques(Model(), p, in, &ws, &tau);
  in.contact = {true, false};
  for (int k = 0; k < 4; ++k) {
    ComputeBalanceTorques(Model(), p, in, &ws, &tau);
    EXPECT_EQ(ws.support, Support::kDouble) << k;
  }
  ComputeBalanceTorques(Model(), p, in, &ws, &tau);
  EXPECT_EQ(ws.support, Support::kLeft);
  // Without a debounce the support follows the flags at once.
  BalanceWorkspace now(Model(), Params());
  ComputeBalanceTorques(Model(), Params(), Standing(), &now, &tau);
  ComputeBalanceTorques(Model(), Params(), in, &now, &tau);
  EXPECT_EQ(now.support, Support::kLeft);
}

TEST(BalanceControllerTest, InvalidInputRejectedWithZeroTorque) {
  Tick t(Params());
  BalanceInput in = Standing();
  in.q(9) = std::numeric_limits<double>::quiet_NaN();
  ComputeBalanceTorques(Model(), Params(), in, &t.ws, &t.tau);
  EXPECT_EQ(t.ws.status, TickStatus::kInvalidInput);
  EXPECT_EQ(t.tau, JointVector::Zero());
  in = Standing();
  in.q.segment<4>(3) << 0, 0, 0, 0;
  ComputeBalanceTorques(Model(), Params(), in, &t.ws, &t.tau);
  EXPECT_EQ(t.ws.status, TickStatus::kInvalidInput);
  in = Standing();
  in.friction[1] = -0.5;
  ComputeBalanceTorques(Model(), Params(), in, &t.ws, &t.tau);
  EXPECT_EQ(t.ws.status, TickStatus::kInvalidInput);
  // A good state afterwards is handled normally.
  ComputeBalanceTorques(Model(), Params(), Standing(), &t.ws, &t.tau);
  EXPECT_EQ(t.ws.status, TickStatus::kOk);
}

TEST(BalanceControllerTest, NanWorkspaceGivesFiniteOutputs) {
  for (CopSolver solver : {CopSolver::kActiveSet, CopSolver::kCeres}) {
    Tick t(Params(solver));
    ResetBalanceReference(Model(), Params(solver), Standing(), &t.ws);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    t.ws.qdd.setConstant(nan);
    t.ws.tau_ff.setConstant(nan);
    t.ws.tau_fb.setConstant(nan);
    t.ws.tau.setConstant(nan);
    t.ws.theta_a.setConstant(nan);
    t.ws.theta_dot_a.setConstant(nan);
    t.ws.ldot_desired.setConstant(nan);
    t.ws.kdot_admissible.setConstant(nan);
    for (FootOutput& fo : t.ws.feet) {
      fo.force_W.setConstant(nan);
      fo.cop_W.setConstant(nan);
      fo.ankle_torque_W.setConstant(nan);
    }
    for (auto& a : t.ws.foot_accel_desired) a.setConstant(nan);
    BalanceInput in = Standing();
    in.v(0) = 0.1;
    ComputeBalanceTorques(Model(), Params(solver), in, &t.ws, &t.tau);
    ASSERT_EQ(t.ws.status, TickStatus::kOk);
    EXPECT_TRUE(t.tau.allFinite());
    EXPECT_TRUE(t.ws.qdd.allFinite());
    EXPECT_TRUE(t.ws.tau_ff.allFinite());
    EXPECT_TRUE(t.ws.ldot_desired.allFinite());
    EXPECT_TRUE(t.ws.kdot_admissible.allFinite());
    for (const FootOutput& fo : t.ws.feet) {
      EXPECT_TRUE(fo.force_W.allFinite());
      EXPECT_TRUE(fo.cop_W.allFinite());
      EXPECT_TRUE(fo.ankle_torque_W.allFinite());
    }
  }
}

void ExpectTicksAllocateNothing(const BalanceParams& p) {
  Tick t(p);
  BalanceInput in = Standing();
  ComputeBalanceTorques(Model(), p, in, &t.ws, &t.tau);  // warm
  for (int stance = 0; stance < 3; ++stance) {
    in.contact = {stance != 2, stance != 1};
    in.v(0) = 0.2;
    mbc::testing::AllocationCounter counter;
    ComputeBalanceTorques(Model(), p, in, &t.ws, &t.tau);
    EXPECT_EQ(counter.count(), 0) << "stance " << stance;
    EXPECT_EQ(t.ws.status, TickStatus::kOk);
  }
}

TEST(BalanceControllerTest, TickAllocatesNothingWithActiveSetCopSolver) {
  for (const std::string file : {"controller.yaml", "controller-moving-ground.yaml"}) {
    BalanceParams p = LoadBalanceParams(std::string(MBC_CONFIG_DIR) + "/" + file);
    p.cop_solver = CopSolver::kActiveSet;
    p.contact_debounce_s = 0.002;
    SCOPED_TRACE(file);
    ExpectTicksAllocateNothing(p);
  }
}

TEST(BalanceControllerTest, CeresTickAllocationsAreCountedAndBounded) {
  // Ceres allocates inside Solve (the one known exception); count it so that
  // a change is seen.
  const BalanceParams p = Params(CopSolver::kCeres);
  Tick t(p);
  BalanceInput in = Standing();
  ComputeBalanceTorques(Model(), p, in, &t.ws, &t.tau);
  in.v(0) = 0.2;
  mbc::testing::AllocationCounter counter;
  ComputeBalanceTorques(Model(), p, in, &t.ws, &t.tau);
  EXPECT_EQ(t.ws.status, TickStatus::kOk);
  RecordProperty("ceres_tick_allocations", static_cast<int>(counter.count()));
  std::printf("allocations in one Ceres tick: %lld\n", static_cast<long long>(counter.count()));
  EXPECT_GT(counter.count(), 0);
  EXPECT_LT(counter.count(), 500);
}

TEST(BalanceControllerTest, CeresAndActiveSetTicksAgree) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 100; ++trial) {
    const BalanceInput in = RandomState(&rng, 0.5);
    Tick a(Params(CopSolver::kActiveSet)), c(Params(CopSolver::kCeres));
    ComputeBalanceTorques(Model(), Params(CopSolver::kActiveSet), in, &a.ws, &a.tau);
    ComputeBalanceTorques(Model(), Params(CopSolver::kCeres), in, &c.ws, &c.tau);
    if (a.ws.status != TickStatus::kOk || c.ws.status != TickStatus::kOk) continue;
    EXPECT_LT((a.ws.kdot_admissible - c.ws.kdot_admissible).norm(),
              1e-5 * (1 + a.ws.kdot_admissible.norm()))
        << trial;
  }
}

TEST(BalanceControllerTest, ForceRegularizationSplitsTheLoadWhateverTheFriction) {
  // A symmetric stance moving forward (the supports accelerating it, as a
  // moving plate does), mu 0.8 under the left foot and 0.3 under the right.
  // Penalising the pyramid magnitudes (the paper's epsilon ||rho||, unit
  // edges) prices a newton differently on each foot, so the two feet take
  // different tangential forces: a yaw couple that only torsion can cancel.
  // Penalising the forces splits them evenly. The angular rows are left out
  // (w = 0) so that the regulariser alone chooses among the splits that
  // make the desired linear momentum rate.
  BalanceInput in = Standing();
  in.friction = {0.8, 0.3};
  in.v(0) = 0.02;  // about 40 N forward-backward in all: inside both cones when split evenly
  StationaryFeet(&in);
  auto split = [&](ForceRegularization reg) {
    BalanceParams p = Params();
    p.force_w = 0;
    p.force_w_yaw = 0.0;
    p.force_regularization = reg;
    Tick t(p, Standing(), in);
    EXPECT_EQ(t.ws.status, TickStatus::kOk);
    EXPECT_GT(std::abs(t.ws.feet[0].force_W.x() + t.ws.feet[1].force_W.x()), 5.0);
    return std::abs(t.ws.feet[0].force_W.x() - t.ws.feet[1].force_W.x());
  };
  const double by_force = split(ForceRegularization::kForce),
               by_rho = split(ForceRegularization::kRho);
  EXPECT_LT(by_force, 0.01) << by_force << " vs " << by_rho;
  EXPECT_GT(by_rho, 2.0) << by_force << " vs " << by_rho;
}

TEST(BalanceControllerTest, YawRowWeightKeepsTheForcesYawMomentOnTarget) {
  // Feet on opposite 10 deg inclines at different heights (the moving-plates
  // stance) and a pitching CoM: opposed tangential forces at the two ankle
  // heights make pitch moment but, the feet side by side, also a yaw couple
  // that only torsion could cancel. Weighting the yaw row of Eq. (9) keeps
  // the forces' yaw moment near k̇_d,z.
  BalanceInput in = Standing();
  in.q(7 + 4) += 0.1745;
  in.q(7 + 10) -= 0.1745;
  in.q(7 + 3) += 0.5;  // left knee bent: the left sole higher
  in.q(7 + 2) -= 0.25;
  in.q(7 + 4) -= 0.25;
  in.v(0) = 0.1;
  in.v(4) = 0.3;
  StationaryFeet(&in);
  auto yaw_miss = [&](std::optional<double> w_yaw) {
    BalanceParams p = Params();
    p.force_w = 0.5;
    p.force_w_yaw = w_yaw;
    Tick t(p, Standing(), in);
    EXPECT_EQ(t.ws.status, TickStatus::kOk);
    double yaw = 0;
    for (Foot f : kFeet) {
      const int i = index(f);
      yaw += (t.ws.dynamics.feet[i].X_WA.translation() - t.ws.dynamics.p_WCom)
                 .cross(t.ws.feet[i].force_W)
                 .z();
    }
    return std::abs(yaw - t.ws.kdot_desired.z());
  };
  const double unweighted = yaw_miss(std::nullopt), weighted = yaw_miss(5.0);
  EXPECT_LT(weighted, 0.5 * unweighted) << unweighted << " vs " << weighted;
}

// --- baselines for the strategy comparison ---

TEST(BalanceBaselineTest, NetWrenchSplitRealisesTheNetWrenchAndSplitsByDistance) {
  // A small forward CoM velocity: the net CoP moves forward but stays inside
  // the support rectangle, so the split feet must together make exactly
  // ldot_d and kdot_d (Eq. 5-6 against Eq. 3-4), with shares that sum to 1.
  BalanceParams p = Params();
  p.method = BalanceMethod::kNetWrench;
  BalanceInput in = Standing();
  in.v(0) = 0.03;
  in.v(1) = 0.01;
  StationaryFeet(&in);
  Tick t(p, Standing(), in);
  ASSERT_EQ(t.ws.status, TickStatus::kOk);
  const double mg = Model().mass() * 9.81;
  EXPECT_LT((t.ws.ldot_admissible - t.ws.ldot_desired).norm(), 1e-9 * mg);
  EXPECT_LT((t.ws.kdot_admissible - t.ws.kdot_desired).norm(), 1e-9 * mg);
  // Shares: the foot nearer the net CoP carries more, in proportion to the
  // other foot's distance.
  const Eigen::Vector3d f_net = t.ws.ldot_desired - Model().mass() * Model().gravity();
  const Eigen::Vector3d p_net = (t.ws.feet[0].force_W.z() * t.ws.feet[0].cop_W +
                                 t.ws.feet[1].force_W.z() * t.ws.feet[1].cop_W) /
                                f_net.z();
  const double d0 = (p_net - t.ws.dynamics.feet[0].X_WS.translation()).head<2>().norm();
  const double d1 = (p_net - t.ws.dynamics.feet[1].X_WS.translation()).head<2>().norm();
  EXPECT_NEAR(t.ws.feet[0].force_W.z() / f_net.z(), d1 / (d0 + d1), 1e-9);
  EXPECT_NEAR((t.ws.feet[0].force_W + t.ws.feet[1].force_W - f_net).norm(), 0.0, 1e-9 * mg);
}

TEST(BalanceBaselineTest, NetWrenchIgnoresEachFootsFrictionCone) {
  // The paper's criticism: a net GRF split without per-foot admissibility
  // can ask a foot for more tangential force than its friction allows. With
  // mu = 0.05 under each foot and a sideways CoM velocity, the momentum
  // method keeps every force in its cone; the baseline does not.
  BalanceInput in = Standing();
  in.v(1) = 0.3;
  StationaryFeet(&in);
  in.friction = {0.05, 0.05};
  auto worst_ratio = [&](BalanceMethod method) {
    BalanceParams p = Params();
    p.method = method;
    Tick t(p, Standing(), in);
    EXPECT_EQ(t.ws.status, TickStatus::kOk);
    double worst = 0;
    for (const FootOutput& f : t.ws.feet) {
      worst = std::max(worst, f.force_W.head<2>().norm() / (0.05 * f.force_W.z()));
    }
    return worst;
  };
  EXPECT_LE(worst_ratio(BalanceMethod::kMomentum), 1.0 + 1e-9);  // pyramid inside the cone
  EXPECT_GT(worst_ratio(BalanceMethod::kNetWrench), 2.0);
}

TEST(BalanceBaselineTest, JointPdIsGravityCompensationPlusStiffness) {
  // At the reference posture at rest the PD terms vanish and the torques are
  // the static ones: the stance legs' torques carry the weight (compared
  // with the quasi-static answer J^T f of each leg for its share m g / 2 at
  // the sole centre, computed here independently from the foot Jacobians,
  // up to the legs' own weights). Moving one joint by 0.01 rad adds -kp 0.01.
  BalanceParams p = Params();
  p.method = BalanceMethod::kJointPd;
  BalanceInput in = Standing();
  Tick t(p, in, in);
  ASSERT_EQ(t.ws.status, TickStatus::kOk);
  const JointVector tau0 = t.tau;
  // Tolerance 5 % + 5 N m: the quasi-static J^T f leaves out the legs' own
  // weights (a leg is about 6 kg of the 52; its moment about the hip is a few
  // N m), while the knee and ankle pitch carry 20-40 N m.
  DynamicsWorkspace dyn(Model());
  UpdateKinematics(Model(), in.q, in.v, &dyn);
  for (Foot f : kFeet) {
    const int i = index(f);
    Vector6d wrench;
    const Eigen::Vector3d force = -Model().mass() * Model().gravity() / 2;
    wrench.head<3>() =
        (dyn.feet[i].X_WS.translation() - dyn.feet[i].X_WA.translation()).cross(force);
    wrench.tail<3>() = force;
    // Static joint torques to resist the wrench the ground puts on the foot:
    // tau = -J_leg^T w (angular rows first, DESIGN.md layout).
    const JointVector tau_static = -(dyn.feet[i].J.transpose() * wrench).tail<kNumJoints>();
    for (int j = 6 * i; j < 6 * i + 6; ++j) {
      EXPECT_NEAR(tau0(j), tau_static(j), 0.05 * std::abs(tau_static(j)) + 5.0)
          << "joint " << j << " (" << tau0.transpose() << " vs " << tau_static.transpose() << ")";
    }
  }
  BalanceInput moved = in;
  moved.q(7 + 3) += 0.01;  // left knee
  Tick t2(p);
  ResetBalanceReference(Model(), p, in, &t2.ws);
  ComputeBalanceTorques(Model(), p, moved, &t2.ws, &t2.tau);
  EXPECT_NEAR(t2.tau(3) - tau0(3), -1000 * 0.01, 2.0);
}

}  // namespace
}  // namespace mbc
