#include "mbc/controller/balance_controller.h"

#include <cmath>

#include "mbc/controller/momentum.h"
#include "mbc/controller/se3.h"

namespace mbc {
namespace {

CopFitParams MakeCopFitParams(const RobotModel& model, const BalanceParams& params) {
  CopFitParams p = CopFitParams::FromModel(model);
  for (CopFootGeometry& g : p.feet) {
    g.sole_length -= 2 * params.cop_margin_m;
    g.sole_width -= 2 * params.cop_margin_m;
  }
  p.epsilon = params.cop_epsilon;
  p.torsion_radius = params.torsion_radius_m;
  p.solver = params.cop_solver;
  return p;
}

Support SupportOf(const std::array<bool, kNumFeet>& contact) {
  const bool l = contact[index(Foot::kLeft)], r = contact[index(Foot::kRight)];
  if (l && r) return Support::kDouble;
  if (l) return Support::kLeft;
  if (r) return Support::kRight;
  return Support::kNone;
}

bool Loaded(Support s, Foot f) {
  if (s == Support::kDouble) return true;
  if (s == Support::kLeft) return f == Foot::kLeft;
  if (s == Support::kRight) return f == Foot::kRight;
  return false;
}

/// Velocity of the foot point at p_W, world [m/s].
Eigen::Vector3d PointVelocity(const FootKinematics& fk, const Eigen::Vector3d& p_W) {
  return fk.V_WA.tail<3>() + fk.V_WA.head<3>().cross(p_W - fk.X_WA.translation());
}

/// Gain of a first-order low-pass with this cutoff, sampled every dt.
double LowPassGain(double cutoff_hz, double dt) {
  return 1.0 - std::exp(-2.0 * M_PI * cutoff_hz * dt);
}

/// The contact flags the tick uses: a foot's flag changes only after the
/// measured one has disagreed with it for contact.debounce_s (a chattering
/// flag at touch-down or on an edge otherwise switches the support, and with
/// it the force distribution, every few ticks).
void DebounceContact(const BalanceParams& params, const BalanceInput& input, BalanceWorkspace* ws) {
  const auto hold =
      static_cast<int>(std::lround(params.contact_debounce_s / params.control_period_s));
  for (Foot f : kFeet) {
    const int i = index(f);
    if (!ws->contact_valid || hold == 0 || input.contact[i] == ws->contact[i]) {
      ws->contact[i] = input.contact[i];
      ws->contact_disagreeing_ticks[i] = 0;
    } else if (++ws->contact_disagreeing_ticks[i] >= hold) {
      ws->contact[i] = input.contact[i];
      ws->contact_disagreeing_ticks[i] = 0;
    }
  }
  ws->contact_valid = true;
}

/// Each foot's measured motion, low-passed: the contact point's velocity
/// (momentum.support_velocity_cutoff_hz) and its derivative
/// (momentum.support_acceleration_cutoff_hz), and the same for the ankle
/// frame's twist. Only the robot's own kinematics enter: the controller is
/// not told how its supports move.
void UpdateFootMotion(const BalanceParams& params, BalanceWorkspace* ws) {
  const double dt = params.control_period_s;
  const double av = LowPassGain(params.support_velocity_cutoff_hz, dt);
  const double aa = LowPassGain(params.support_acceleration_cutoff_hz, dt);
  for (Foot f : kFeet) {
    const int i = index(f);
    const FootKinematics& fk = ws->dynamics.feet[i];
    const Eigen::Vector3d v = PointVelocity(fk, fk.X_WS.translation());
    if (!ws->foot_motion_valid) {
      ws->contact_velocity[i] = v;
      ws->contact_acceleration[i].setZero();
      ws->contact_acceleration_raw[i].setZero();
      ws->ankle_twist[i] = fk.V_WA;
      ws->ankle_acceleration[i].setZero();
      continue;
    }
    const Eigen::Vector3d v_previous = ws->contact_velocity[i];
    ws->contact_velocity[i] += av * (v - ws->contact_velocity[i]);
    ws->contact_acceleration_raw[i] +=
        aa * ((ws->contact_velocity[i] - v_previous) / dt - ws->contact_acceleration_raw[i]);
    ws->contact_acceleration[i] +=
        aa * (ws->contact_acceleration_raw[i] - ws->contact_acceleration[i]);
    const Vector6d V_previous = ws->ankle_twist[i];
    ws->ankle_twist[i] += av * (fk.V_WA - ws->ankle_twist[i]);
    ws->ankle_acceleration[i] +=
        aa * ((ws->ankle_twist[i] - V_previous) / dt - ws->ankle_acceleration[i]);
  }
  ws->foot_motion_valid =
      ws->ankle_twist[0].allFinite() && ws->ankle_twist[1].allFinite() &&
      ws->ankle_acceleration[0].allFinite() && ws->ankle_acceleration[1].allFinite() &&
      ws->contact_acceleration[0].allFinite() && ws->contact_acceleration[1].allFinite();
}

/// The CoM lean of a linear inverted pendulum whose ZMP stays at the support
/// centre while the support accelerates by a: the CoM must then accelerate
/// with it, which gravity does when the CoM is a_h z / (g + a_v) ahead of
/// the ZMP (a_h the horizontal part of a, a_v the upward part). Pinned over
/// the support instead, the CoM's acceleration a asks for a CoP z a / g
/// behind it: 12 cm at 1.2 m/s^2, off the sole. (Kajita et al., ICRA 2003,
/// the cart-table model, with the table's base accelerating.)
Eigen::Vector3d ComLean(const Eigen::Vector3d& gravity, double height, const Eigen::Vector3d& a) {
  const double g = gravity.norm();
  if (!(g > 0)) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d up = -gravity / g;
  const double a_up = a.dot(up);
  const Eigen::Vector3d a_h = a - a_up * up;
  // A support falling away faster than 0.7 g leaves nothing to lean on; the
  // lean is capped there rather than growing without bound.
  const double g_effective = std::max(g + a_up, 0.3 * g);
  return a_h * (height / g_effective);
}

/// Mid-point of the loaded soles, and the mean velocity of their contact
/// points (each foot's CoP of the previous tick): the foot point that stays
/// on the support, so that a foot rocking on its CoP does not read as a
/// moving support.
void SupportCentre(const DynamicsWorkspace& dyn, Support s,
                   const std::array<Eigen::Vector3d, kNumFeet>& p_W_contact, Eigen::Vector3d* p,
                   Eigen::Vector3d* v) {
  p->setZero();
  v->setZero();
  int n = 0;
  for (Foot f : kFeet) {
    if (!Loaded(s, f)) continue;
    *p += dyn.feet[index(f)].X_WS.translation();
    *v += PointVelocity(dyn.feet[index(f)], p_W_contact[index(f)]);
    ++n;
  }
  if (n > 0) {
    *p /= n;
    *v /= n;
  }
}

JointVector Joints(const VelocityVector& x) { return x.tail<kNumJoints>(); }

void ClampTorques(const RobotModel& model, JointVector* tau, std::int32_t* flags) {
  for (int i = 0; i < kNumJoints; ++i) {
    const double lim = model.joint(i).effort_limit;
    if (!std::isfinite((*tau)(i))) (*tau)(i) = 0;
    if ((*tau)(i) > lim || (*tau)(i) < -lim) {
      (*tau)(i) = std::clamp((*tau)(i), -lim, lim);
      *flags |= kFaultTorqueClamped;
    }
  }
}

/// Solves Eq. (11) for the loaded feet's pyramid magnitudes; writes ws->Phi,
/// ws->xi, ws->rho and each loaded foot's force. angular_weight 0 leaves out
/// the angular rows' influence (single support, stage A). p_W_moment is the
/// point about which each foot's force acts in the angular rows (the ankle in
/// double support, Eq. (7)), and kdot_target the angular target.
/// linear_priority makes the priority strict: Eq. (9) weighs the angular term
/// by w rather than ordering it after the linear one, so the linear rows are
/// solved first (their own NNLS optimum) and the angular and regularisation
/// rows then only choose among the rho that keep that optimum (PriorityNnls).
bool SolveForces(const BalanceParams& params, double mass, const Eigen::Vector3d& gravity,
                 const Eigen::Vector3d& p_WCom, const std::array<Eigen::Vector3d, kNumFeet>& p_Wact,
                 const std::array<Eigen::Matrix<double, 3, 4>, kNumFeet>& beta,
                 const std::array<bool, kNumFeet>& loaded, const Eigen::Vector3d& kdot_target,
                 double w_linear, double w_angular, bool linear_priority, BalanceWorkspace* ws) {
  int cols = 0;
  for (Foot f : kFeet) cols += loaded[index(f)] ? 4 : 0;
  const int rows = 6 + cols;
  ws->Phi.setZero(rows, cols);
  ws->xi.setZero(rows);
  int c = 0;
  for (Foot f : kFeet) {
    const int i = index(f);
    if (!loaded[i]) continue;
    ws->Phi.block<3, 4>(0, c) = w_linear * beta[i];
    for (int j = 0; j < 4; ++j) {
      ws->Phi.block<3, 1>(3, c + j) = w_angular * (p_Wact[i] - p_WCom).cross(beta[i].col(j));
    }
    c += 4;
  }
  if (params.force_regularization == ForceRegularization::kForce) {
    // epsilon ||f_i|| = epsilon ||beta_i rho_i||: the same cost for a newton
    // whatever the foot's friction. Four rows per foot as for epsilon ||rho||
    // (the fourth zero), so Phi keeps the shape of footnote 1.
    Eigen::Index k = 0;
    for (Foot f : kFeet) {
      const int i = index(f);
      if (!loaded[i]) continue;
      ws->Phi.block<3, 4>(6 + 4 * k, 4 * k) = params.force_epsilon * beta[i];
      ++k;
    }
  } else {
    ws->Phi.bottomRightCorner(cols, cols).diagonal().setConstant(params.force_epsilon);
  }
  // Footnote 1: xi = [(ldot_d - m g); w kdot_d; 0].
  ws->xi.head<3>() = w_linear * (ws->ldot_desired - mass * gravity);
  ws->xi.segment<3>(3) = w_angular * kdot_target;
  // The vertical (yaw) row: the feet's CoPs can make roll and pitch moments
  // of tens of N m but a yaw moment only by torsion, |tau_n| <= mu f_z r, a
  // few N m; yaw the forces leave is left to that (forces.w_yaw).
  const double w_yaw = params.force_w_yaw.value_or(params.force_w);
  if (params.force_w > 0 && w_yaw != params.force_w) {
    const double k = w_yaw / params.force_w;
    ws->Phi.row(5) *= k;
    ws->xi(5) *= k;
  }
  if (linear_priority) {
    ws->priority_result =
        ws->priority_nnls.Solve(ws->Phi.topRows(3), ws->xi.head<3>(), ws->Phi.bottomRows(rows - 3),
                                ws->xi.tail(rows - 3), &ws->rho);
    ws->nnls_result = ws->priority_result.primary;
    if (ws->priority_result.status == PriorityNnlsStatus::kIterationLimit) {
      ws->fault_flags |= kFaultNnlsIterations;
    }
    if (ws->priority_result.status != PriorityNnlsStatus::kConverged) return false;
  } else {
    ws->priority_result = PriorityNnlsResult{};
    ws->nnls_result = ws->nnls.Solve(ws->Phi, ws->xi, &ws->rho);
    if (ws->nnls_result.status == NnlsStatus::kIterationLimit)
      ws->fault_flags |= kFaultNnlsIterations;
    if (ws->nnls_result.status != NnlsStatus::kConverged) return false;
  }
  c = 0;
  for (Foot f : kFeet) {
    const int i = index(f);
    ws->feet[i].force_W.setZero();
    if (!loaded[i]) continue;
    ws->feet[i].force_W.noalias() = beta[i] * ws->rho.segment<4>(c);  // Eq. (10)
    c += 4;
  }
  return true;
}

/// Eq. (12)-(13) for the current foot forces; writes ws->cop_input/cop_result
/// and each foot's CoP, normal moment and ankle torque.
bool FitCops(const BalanceInput& input, const std::array<bool, kNumFeet>& loaded,
             const Eigen::Vector3d& p_WCom, BalanceWorkspace* ws) {
  Eigen::Vector3d kdot_f = Eigen::Vector3d::Zero();
  for (Foot f : kFeet) {
    const int i = index(f);
    const FootKinematics& fk = ws->dynamics.feet[i];
    CopFootInput& in = ws->cop_input.feet[i];
    in.in_contact = loaded[i];
    in.f_W = ws->feet[i].force_W;
    in.R_WS = fk.X_WS.linear();
    in.mu = input.friction[i];
    if (loaded[i])
      kdot_f += (fk.X_WA.translation() - p_WCom).cross(ws->feet[i].force_W);  // Eq. (7)
  }
  ws->cop_input.kdot_m_desired = ws->kdot_desired - kdot_f;  // k_m,d = k_d - k_f
  ws->cop_fit.Fit(ws->cop_input, &ws->cop_result);
  if (ws->cop_result.ceres_failed) ++ws->cop_ceres_failures;
  if (ws->cop_result.status != CopFitStatus::kConverged || !ws->cop_result.kkt_ok) {
    ws->fault_flags |= kFaultCopSolver;
    return false;
  }
  for (Foot f : kFeet) {
    const int i = index(f);
    const FootKinematics& fk = ws->dynamics.feet[i];
    const CopFootResult& r = ws->cop_result.feet[i];
    FootOutput& out = ws->feet[i];
    out.loaded = loaded[i];
    out.cop_S = r.cop_S;
    out.normal_moment = r.normal_moment;
    out.ankle_torque_W = r.ankle_torque_W;
    out.cop_W = loaded[i] ? Eigen::Vector3d(fk.X_WA * r.p_AC_A) : Eigen::Vector3d::Zero();
  }
  return true;
}

/// Single support, angular part of the strategy blend (Fig. 4 right): with
/// the CoP held where the linear-priority fit put it, re-solve the force so
/// that (p - r_G) x f + n tau_n approaches kdot_d. strategy 0 reproduces the
/// linear-priority force.
bool BlendSingleSupport(const BalanceParams& params, double mass, const Eigen::Vector3d& gravity,
                        const Eigen::Vector3d& p_WCom,
                        const std::array<Eigen::Matrix<double, 3, 4>, kNumFeet>& beta,
                        const std::array<bool, kNumFeet>& loaded, int i, BalanceWorkspace* ws) {
  const FootKinematics& fk = ws->dynamics.feet[i];
  const Eigen::Vector3d n = fk.X_WS.linear().col(2);
  const Eigen::Vector3d p = ws->feet[i].cop_W;
  const double tau_n = ws->feet[i].normal_moment;
  std::array<Eigen::Vector3d, kNumFeet> p_act;
  p_act[i] = p;
  p_act[1 - i] = p;
  const double s = params.strategy;
  if (!SolveForces(params, mass, gravity, p_WCom, p_act, beta, loaded, ws->kdot_desired - n * tau_n,
                   (1 - s) + s * params.force_w, s, false, ws)) {
    return false;
  }
  FootOutput& out = ws->feet[i];
  const Eigen::Vector3d f = out.force_W;
  const double fz = f.dot(n);
  // The same bound as the fit's, for the new force.
  const double tau_n_max = ws->cop_fit.params().NormalMomentLimit(ws->cop_input.feet[i].mu, fz);
  out.normal_moment = std::clamp(tau_n, -tau_n_max, tau_n_max);
  out.ankle_torque_W = (p - fk.X_WA.translation()).cross(f) + n * out.normal_moment;  // Eq. (12)
  return true;
}

/// Eq. (15) for a loaded foot: orientation feedback towards its desired
/// orientation, no translational feedback (the support may move; the
/// controller is not told how), damping of the foot's rotation. With
/// foot_reference: follow_support the desired orientation and the feed-forward
/// acceleration are the foot's own measured motion, low-passed, so that a
/// foot on a rotating or accelerating plate is asked to move as the plate
/// does rather than to stay where it was; with `fixed` they are the
/// reference orientation and zero.
Vector6d FootAccelerationDesired(const BalanceParams& params, const FootKinematics& fk,
                                 const Eigen::Matrix3d& R_WA_desired, const Vector6d& twist_desired,
                                 const Vector6d& acceleration_feedforward) {
  const Eigen::Matrix3d& R = fk.X_WA.linear();
  Vector6d a;
  a.head<3>() = params.foot_kp * (R * LogSO3(R.transpose() * R_WA_desired)) -
                params.foot_kd * (fk.V_WA.head<3>() - twist_desired.head<3>());
  a.tail<3>().setZero();
  a += acceleration_feedforward;
  return a;
}

/// The desired orientation of a foot that follows its support: while loaded
/// it turns with the foot's filtered angular velocity; unloaded, it is the
/// foot's own orientation, so that it lands holding the orientation it lands in.
void UpdateFollowOrientation(const BalanceParams& params, const std::array<bool, kNumFeet>& loaded,
                             BalanceWorkspace* ws) {
  for (Foot f : kFeet) {
    const int i = index(f);
    const Eigen::Matrix3d& R = ws->dynamics.feet[i].X_WA.linear();
    if (!loaded[i]) {
      ws->R_WA_follow[i] = R;
      continue;
    }
    const Eigen::Vector3d turn = params.control_period_s * ws->ankle_twist[i].head<3>();
    const double angle = turn.norm();
    if (angle > 0 && std::isfinite(angle)) {
      ws->R_WA_follow[i] =
          Eigen::AngleAxisd(angle, turn / angle).toRotationMatrix() * ws->R_WA_follow[i];
    }
  }
}

/// Eq. (14): min w ||hdot_a - A qdd - Adot v||^2 + (1 - w) ||theta_dd_d - theta_dd||^2
/// subject to J qdd + Jdot v = a_d for the loaded feet.
bool SolveJointAccelerations(const BalanceParams& params, const std::array<bool, kNumFeet>& loaded,
                             BalanceWorkspace* ws) {
  const DynamicsWorkspace& dyn = ws->dynamics;
  const double sw = std::sqrt(params.accel_w), sp = std::sqrt(1 - params.accel_w);
  // w trades accelerations against accelerations: the momentum rows are
  // divided by the robot's mass (linear) and by the mean principal moment of
  // its locked centroidal inertia, A's angular-by-base-angular block
  // (angular). Unscaled, the momentum rows outweigh the posture rows by about
  // m^2 and the posture drifts freely in the momentum's null space.
  const double inertia = dyn.A.block<3, 3>(0, 3).trace() / 3.0;
  const double sk = sw / inertia, sl = sw / dyn.mass;
  ws->accel_C.setZero();
  ws->accel_C.topRows<3>() = sk * dyn.A.topRows<3>();
  ws->accel_C.middleRows<3>(3) = sl * dyn.A.middleRows<3>(3);
  ws->accel_C.bottomRightCorner<kNumJoints, kNumJoints>().diagonal().setConstant(sp);
  ws->accel_d.head<3>() = sk * (ws->kdot_admissible - dyn.Adot_v.head<3>());
  ws->accel_d.segment<3>(3) = sl * (ws->ldot_admissible - dyn.Adot_v.tail<3>());
  ws->accel_d.tail<kNumJoints>() = sp * ws->theta_ddot_desired;
  const int n_loaded = (loaded[0] ? 1 : 0) + (loaded[1] ? 1 : 0);
  if (n_loaded == 2) {
    for (Foot f : kFeet) {
      const int i = index(f);
      const Eigen::Index row = 6 * static_cast<Eigen::Index>(i);
      ws->accel_E.middleRows<6>(row) = dyn.feet[i].J;
      ws->accel_f.segment<6>(row) = ws->foot_accel_desired[i] - dyn.feet[i].Jdot_v;
    }
    return ws->accel_double.Solve(ws->accel_C, ws->accel_d, ws->accel_E, ws->accel_f, &ws->qdd);
  }
  const int i = loaded[0] ? 0 : 1;
  ws->accel_E6 = dyn.feet[i].J;
  ws->accel_f6 = ws->foot_accel_desired[i] - dyn.feet[i].Jdot_v;
  return ws->accel_single.Solve(ws->accel_C, ws->accel_d, ws->accel_E6, ws->accel_f6, &ws->qdd);
}

/// The baseline the paper calls the seemingly straightforward way: one net
/// ground reaction f = ldot_d - m g and one net CoP p for the whole robot,
/// from kdot_d on the horizontal plane through the loaded soles' mid-point,
/// with p kept inside the loaded soles' bounding rectangle; then f and the
/// moment split between the feet in proportion to the other foot's distance
/// from p. Nothing checks a foot's friction, unilaterality or CoP.
void SplitNetWrench(const RobotModel& model, const std::array<bool, kNumFeet>& loaded,
                    const Eigen::Vector3d& gravity, BalanceWorkspace* ws) {
  const DynamicsWorkspace& dyn = ws->dynamics;
  const Eigen::Vector3d f = ws->ldot_desired - dyn.mass * gravity;
  const Eigen::Vector3d& r = dyn.p_WCom;
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  double z0 = 0;
  int n = 0;
  for (Foot foot : kFeet) {
    const int i = index(foot);
    if (!loaded[i]) continue;
    const ModelFoot& mf = model.foot(foot);
    const Eigen::Isometry3d& X = dyn.feet[i].X_WS;
    for (double sx : {-0.5, 0.5}) {
      for (double sy : {-0.5, 0.5}) {
        const Eigen::Vector3d corner =
            X * Eigen::Vector3d(sx * mf.sole_length, sy * mf.sole_width, 0);
        lo = lo.cwiseMin(corner.head<2>());
        hi = hi.cwiseMax(corner.head<2>());
      }
    }
    z0 += X.translation().z();
    ++n;
  }
  z0 /= n;
  const double fz = std::max(f.z(), 1e-6);
  const Eigen::Vector3d& k = ws->kdot_desired;
  // kdot = (p - r) x f + tau_z e_z with p on z = z0.
  Eigen::Vector3d p(r.x() + ((z0 - r.z()) * f.x() - k.y()) / fz,
                    r.y() + (k.x() + (z0 - r.z()) * f.y()) / fz, z0);
  p.head<2>() = p.head<2>().cwiseMax(lo).cwiseMin(hi);
  const Eigen::Vector3d arm = p - r;
  const double tau_z = k.z() - arm.cross(f).z();
  std::array<double, kNumFeet> share{loaded[0] ? 1.0 : 0.0, loaded[1] ? 1.0 : 0.0};
  if (n == 2) {
    const double d0 = (p - dyn.feet[0].X_WS.translation()).head<2>().norm();
    const double d1 = (p - dyn.feet[1].X_WS.translation()).head<2>().norm();
    share[0] = d0 + d1 > 1e-9 ? d1 / (d0 + d1) : 0.5;
    share[1] = 1.0 - share[0];
  }
  // Foot CoPs: each sole centre moved by the same horizontal offset, so that
  // their share-weighted mean is p.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (Foot foot : kFeet) centre += share[index(foot)] * dyn.feet[index(foot)].X_WS.translation();
  const Eigen::Vector3d offset(p.x() - centre.x(), p.y() - centre.y(), 0);
  for (Foot foot : kFeet) {
    const int i = index(foot);
    FootOutput& out = ws->feet[i];
    out.loaded = loaded[i];
    if (!loaded[i]) continue;
    const FootKinematics& fk = dyn.feet[i];
    out.force_W = share[i] * f;
    out.cop_W = fk.X_WS.translation() + offset;
    out.cop_S = (fk.X_WS.linear().transpose() * (out.cop_W - fk.X_WS.translation())).head<2>();
    out.normal_moment = share[i] * tau_z;
    out.ankle_torque_W = (out.cop_W - fk.X_WA.translation()).cross(out.force_W) +
                         Eigen::Vector3d::UnitZ() * out.normal_moment;
  }
}

/// The joint-PD baseline: gravity compensation (hybrid inverse dynamics at
/// zero joint acceleration with the weight carried equally by the loaded soles'
/// centres) plus PD towards the reference posture, kJointPdKp (theta_d - theta)
/// - kd theta_dot. The stiffness is one number for every joint: per unit of
/// the floating-base joint inertia (Eq. 17's scaling) an ankle, which moves
/// only its foot, would get almost none and the robot falls over its ankles
/// (it needs more than m g z_CoM = 460 N m/rad). kd is capped at half the
/// joint's inertia over the period, so that a light joint's 1 ms hold stays
/// stable.
constexpr double kJointPdKp = 1000;  // [N m/rad]
constexpr double kJointPdKd = 20;    // [N m s/rad]

void JointPdTorques(const RobotModel& model, const BalanceParams& params, const BalanceInput& input,
                    const std::array<bool, kNumFeet>& loaded, BalanceWorkspace* ws) {
  DynamicsWorkspace& dyn = ws->dynamics;
  const JointVector theta = input.q.tail<kNumJoints>();
  const JointVector theta_hold = ws->reference.valid ? ws->reference.theta_desired : theta;
  const int n = (loaded[0] ? 1 : 0) + (loaded[1] ? 1 : 0);
  std::array<Vector6d, kNumFeet> wrenches;
  for (Foot f : kFeet) {
    const int i = index(f);
    wrenches[i].setZero();
    if (!loaded[i] || n == 0) continue;
    const Eigen::Vector3d force = -dyn.mass * model.gravity() / n;
    wrenches[i].head<3>() =
        (dyn.feet[i].X_WS.translation() - dyn.feet[i].X_WA.translation()).cross(force);
    wrenches[i].tail<3>() = force;
  }
  HybridInverseDynamics(model, JointVector::Zero(), wrenches, &dyn, &ws->base_qdd_hybrid,
                        &ws->tau_ff);
  ComputeMassMatrix(model, dyn, &ws->mass_matrix);
  const JointVector kd =
      (0.5 / params.control_period_s * ws->mass_matrix.diagonal().tail<kNumJoints>())
          .cwiseMin(kJointPdKd);
  ws->tau_fb = kJointPdKp * (theta_hold - theta) - kd.cwiseProduct(input.v.tail<kNumJoints>());
  ws->tau = ws->tau_ff + ws->tau_fb;
  ClampTorques(model, &ws->tau, &ws->fault_flags);
}

void Fallback(const RobotModel& model, const BalanceParams& params, const BalanceInput& input,
              BalanceWorkspace* ws) {
  ws->status = TickStatus::kSolverFallback;
  ++ws->solver_fallbacks;
  if (ws->last_good_valid) {
    ws->tau = ws->last_good_tau;
  } else {
    ws->tau = -params.safe_damping * Joints(input.v);
  }
  ClampTorques(model, &ws->tau, &ws->fault_flags);
}

}  // namespace

BalanceWorkspace::BalanceWorkspace(const RobotModel& model, const BalanceParams& params)
    : dynamics(model),
      nnls(Nnls::Options{params.nnls_max_iterations}),
      priority_nnls(PriorityNnls::Options{params.nnls_max_iterations}),
      cop_fit(MakeCopFitParams(model, params)) {
  for (auto& a : foot_accel_desired) a.setZero();
}

bool IsValidBalanceInput(const BalanceInput& input) {
  if (!input.q.allFinite() || !input.v.allFinite()) return false;
  const double qn = input.q.segment<4>(3).norm();
  if (qn < 0.9 || qn > 1.1) return false;
  for (double mu : input.friction) {
    if (!std::isfinite(mu) || mu < 0) return false;
  }
  return true;
}

void ResetBalanceReference(const RobotModel& model, const BalanceParams& params,
                           const BalanceInput& input, BalanceWorkspace* ws) {
  UpdateKinematics(model, input.q, input.v, &ws->dynamics);
  BalanceReference& ref = ws->reference;
  ref.theta_desired = input.q.tail<kNumJoints>();
  Eigen::Vector3d p_mid, v_mid;
  const Support s = SupportOf(input.contact);
  for (Foot f : kFeet)
    ws->contact_point_W[index(f)] = ws->dynamics.feet[index(f)].X_WS.translation();
  SupportCentre(ws->dynamics, s == Support::kNone ? Support::kDouble : s, ws->contact_point_W,
                &p_mid, &v_mid);
  ref.com_height = params.com_height_m ? *params.com_height_m : ws->dynamics.p_WCom.z() - p_mid.z();
  for (Foot f : kFeet) {
    ref.R_WA_desired[index(f)] = ws->dynamics.feet[index(f)].X_WA.linear();
    ws->R_WA_follow[index(f)] = ref.R_WA_desired[index(f)];
  }
  ref.valid = true;
  ws->integrator_valid = false;
  ws->support_velocity_valid = false;
  ws->foot_motion_valid = false;
  ws->com_lean_valid = false;
}

void ComputeBalanceTorques(const RobotModel& model, const BalanceParams& params,
                           const BalanceInput& input, BalanceWorkspace* ws, JointVector* tau) {
  ws->fault_flags = 0;
  ++ws->ticks;
  if (!IsValidBalanceInput(input)) {
    ws->status = TickStatus::kInvalidInput;
    ws->tau.setZero();
    *tau = ws->tau;
    return;
  }
  // The reference is taken from the first state in contact (the first state
  // of a run may come before the soles carry load).
  if (!ws->reference.valid && SupportOf(input.contact) != Support::kNone) {
    ResetBalanceReference(model, params, input, ws);
  }
  DynamicsWorkspace& dyn = ws->dynamics;
  UpdateKinematics(model, input.q, input.v, &dyn);
  const double mass = dyn.mass;
  const Eigen::Vector3d& g = model.gravity();
  const JointVector theta = input.q.tail<kNumJoints>();
  const JointVector theta_dot = input.v.tail<kNumJoints>();
  if (!ws->integrator_valid || !ws->theta_a.allFinite() || !ws->theta_dot_a.allFinite()) {
    ws->theta_a = theta;
    ws->theta_dot_a = theta_dot;
    ws->integrator_valid = true;
  }

  DebounceContact(params, input, ws);
  ws->support = SupportOf(ws->contact);
  std::array<bool, kNumFeet> loaded{};
  for (Foot f : kFeet) loaded[index(f)] = Loaded(ws->support, f);
  // The contact point of each foot for the support velocity: last tick's CoP
  // when the foot was loaded, else its sole centre.
  for (Foot f : kFeet) {
    const int i = index(f);
    const bool usable = ws->feet[i].loaded && ws->feet[i].cop_W.allFinite();
    ws->contact_point_W[i] = usable ? ws->feet[i].cop_W : dyn.feet[i].X_WS.translation();
  }
  UpdateFootMotion(params, ws);
  for (FootOutput& fo : ws->feet) fo = FootOutput{};
  ws->rho.setZero(0);
  ws->Phi.resize(0, 0);
  ws->xi.resize(0);
  ws->cop_result = CopFitResult{};

  if (params.method == BalanceMethod::kJointPd) {
    ws->support = SupportOf(ws->contact);
    for (Foot f : kFeet) loaded[index(f)] = Loaded(ws->support, f);
    JointPdTorques(model, params, input, loaded, ws);
    ws->status = TickStatus::kOk;
    *tau = ws->tau;
    return;
  }

  if (ws->support == Support::kNone) {
    // In the air: hold the posture (the reference's, or this state's before
    // any contact) by joint PD only.
    const JointVector theta_hold = ws->reference.valid ? ws->reference.theta_desired : theta;
    ws->ldot_desired.setZero();
    ws->kdot_desired.setZero();
    ws->ldot_admissible = mass * g;
    ws->kdot_admissible.setZero();
    ws->qdd.setZero();
    ws->tau_ff.setZero();
    ComputeMassMatrix(model, dyn, &ws->mass_matrix);
    const JointVector inertia = ws->mass_matrix.diagonal().tail<kNumJoints>();
    ws->tau_fb =
        inertia.cwiseProduct(params.gamma_p * (theta_hold - theta) - params.gamma_d * theta_dot);
    ws->tau = ws->tau_fb;
    ClampTorques(model, &ws->tau, &ws->fault_flags);
    ws->status = TickStatus::kOk;
    ws->integrator_valid = false;
    *tau = ws->tau;
    return;
  }

  // Desired CoM: over the mid-point of the loaded soles, moving with them.
  Eigen::Vector3d p_mid, v_mid;
  SupportCentre(dyn, ws->support, ws->contact_point_W, &p_mid, &v_mid);
  ws->p_WCom_desired = p_mid + Eigen::Vector3d(0, 0, ws->reference.com_height);
  // The soles' kinematic velocity carries every joint's vibration; the
  // support itself moves slowly, so the desired CoM velocity is low-passed.
  if (!ws->support_velocity_valid || !ws->support_velocity.allFinite()) {
    ws->support_velocity = v_mid;
    ws->support_velocity_valid = true;
  } else {
    const double a =
        1.0 - std::exp(-2.0 * M_PI * params.support_velocity_cutoff_hz * params.control_period_s);
    ws->support_velocity += a * (v_mid - ws->support_velocity);
  }
  ws->v_WCom_desired = ws->support_velocity;
  ws->support_acceleration.setZero();
  ws->com_lean.setZero();
  ws->com_acceleration_feedforward.setZero();
  if (params.com_reference == ComReference::kSupportLipm) {
    int n = 0;
    for (Foot f : kFeet) {
      if (!loaded[index(f)]) continue;
      ws->support_acceleration += ws->contact_acceleration[index(f)];
      ++n;
    }
    ws->support_acceleration /= n;
    // The desired CoM trajectory is the support's plus the lean: its
    // velocity gets the lean's (filtered) rate, its acceleration the
    // support's, fed forward, so that Eq. (3)'s feedback acts on the error
    // alone and not on following the support.
    ws->com_lean = ComLean(g, ws->reference.com_height, ws->support_acceleration);
    const double dt = params.control_period_s;
    if (!ws->com_lean_valid) {
      ws->com_lean_rate.setZero();
    } else {
      const double a = LowPassGain(params.support_acceleration_cutoff_hz, dt);
      ws->com_lean_rate += a * ((ws->com_lean - ws->com_lean_previous) / dt - ws->com_lean_rate);
    }
    ws->com_lean_previous = ws->com_lean;
    ws->com_lean_valid = ws->com_lean_rate.allFinite();
    ws->p_WCom_desired += ws->com_lean;
    ws->v_WCom_desired += ws->com_lean_rate;
    ws->com_acceleration_feedforward = ws->support_acceleration;
  }
  DesiredMomentumRates(params, mass, dyn.p_WCom, dyn.v_WCom, dyn.h.head<3>(), ws->p_WCom_desired,
                       ws->v_WCom_desired, &ws->ldot_desired, &ws->kdot_desired);
  ws->ldot_desired += mass * ws->com_acceleration_feedforward;

  std::array<Eigen::Matrix<double, 3, 4>, kNumFeet> beta;
  std::array<Eigen::Vector3d, kNumFeet> p_WA;
  for (Foot f : kFeet) {
    const int i = index(f);
    beta[i] = FrictionPyramid(dyn.feet[i].X_WS.linear(), input.friction[i]);
    p_WA[i] = dyn.feet[i].X_WA.translation();
  }

  bool ok = true;
  if (params.method == BalanceMethod::kNetWrench) {
    SplitNetWrench(model, loaded, g, ws);
  } else if (ws->support == Support::kDouble) {
    // Eq. (9)-(11), then Eq. (12)-(13).
    const Eigen::Vector2d w = StrategyWeights(params.strategy, params.force_w);
    ok = SolveForces(params, mass, g, dyn.p_WCom, p_WA, beta, loaded, ws->kdot_desired, w(0), w(1),
                     params.strategy == 0, ws) &&
         FitCops(input, loaded, dyn.p_WCom, ws);
  } else {
    // Eq. (1)-(2) when admissible; otherwise keep the force and move the CoP
    // into the sole (Fig. 4 left), then blend towards Fig. 4 right.
    const int i = ws->support == Support::kLeft ? 0 : 1;
    ok = SolveForces(params, mass, g, dyn.p_WCom, p_WA, beta, loaded, ws->kdot_desired, 1.0, 0.0,
                     true, ws) &&
         FitCops(input, loaded, dyn.p_WCom, ws);
    if (ok && params.strategy > 0) {
      ok = BlendSingleSupport(params, mass, g, dyn.p_WCom, beta, loaded, i, ws);
    }
  }
  if (!ok) {
    Fallback(model, params, input, ws);
    *tau = ws->tau;
    return;
  }

  // Eq. (5)-(8) from the realised forces and ankle torques.
  std::array<FootContact, kNumFeet> contacts;
  std::array<Vector6d, kNumFeet> wrenches;
  for (Foot f : kFeet) {
    const int i = index(f);
    contacts[i] = {loaded[i], p_WA[i], ws->feet[i].force_W, ws->feet[i].ankle_torque_W};
    wrenches[i].head<3>() = ws->feet[i].ankle_torque_W;
    wrenches[i].tail<3>() = ws->feet[i].force_W;
  }
  const bool follow = params.foot_reference == FootReference::kFollowSupport;
  if (follow) UpdateFollowOrientation(params, loaded, ws);
  for (Foot f : kFeet) {
    const int i = index(f);
    if (!loaded[i]) {
      ws->foot_accel_desired[i].setZero();
    } else if (follow) {
      ws->foot_accel_desired[i] = FootAccelerationDesired(
          params, dyn.feet[i], ws->R_WA_follow[i], ws->ankle_twist[i], ws->ankle_acceleration[i]);
    } else {
      ws->foot_accel_desired[i] = FootAccelerationDesired(
          params, dyn.feet[i], ws->reference.R_WA_desired[i], Vector6d::Zero(), Vector6d::Zero());
    }
  }
  AdmissibleMomentumRates(mass, g, dyn.p_WCom, contacts, &ws->ldot_admissible,
                          &ws->kdot_admissible);

  // Eq. (14)-(15).
  ws->theta_ddot_desired =
      params.posture_kp * (ws->reference.theta_desired - theta) - params.posture_kd * theta_dot;
  if (!SolveJointAccelerations(params, loaded, ws)) {
    ws->fault_flags |= kFaultJointAccelerations;
    Fallback(model, params, input, ws);
    *tau = ws->tau;
    return;
  }

  // Eq. (16)-(17): hybrid inverse dynamics with the realised foot wrenches,
  // plus PD on the integrated joint trajectory.
  HybridInverseDynamics(model, Joints(ws->qdd), wrenches, &dyn, &ws->base_qdd_hybrid, &ws->tau_ff);
  const double dt = params.control_period_s;
  ws->theta_dot_a += dt * Joints(ws->qdd);
  ws->theta_a += dt * ws->theta_dot_a;
  // Anti-windup: the integrated trajectory may not run away from the robot.
  // A joint held at the limit also stops integrating its rate, else theta_dot_a
  // keeps growing and the rate term of Eq. (17) becomes a standing torque.
  for (int j = 0; j < kNumJoints; ++j) {
    const double e = ws->theta_a(j) - theta(j);
    if (std::abs(e) > params.tracking_limit_rad) {
      ws->theta_a(j) = theta(j) + std::copysign(params.tracking_limit_rad, e);
      ws->theta_dot_a(j) = theta_dot(j);
    }
  }
  // Gains per unit of each joint's own inertia, so that light distal joints
  // get gains their 1 ms zero-order hold can carry.
  ComputeMassMatrix(model, dyn, &ws->mass_matrix);
  const JointVector inertia = ws->mass_matrix.diagonal().tail<kNumJoints>();
  ws->tau_fb = inertia.cwiseProduct(params.gamma_p * (ws->theta_a - theta) +
                                    params.gamma_d * (ws->theta_dot_a - theta_dot));
  ws->tau = ws->tau_ff + ws->tau_fb;
  if (!ws->tau.allFinite()) {
    ws->integrator_valid = false;
    Fallback(model, params, input, ws);
    *tau = ws->tau;
    return;
  }
  ClampTorques(model, &ws->tau, &ws->fault_flags);
  ws->status = TickStatus::kOk;
  ws->last_good_tau = ws->tau;
  ws->last_good_valid = true;
  *tau = ws->tau;
}

}  // namespace mbc
