#include "mbc/controller/dynamics.h"

#include <cmath>
#include <string>

#include <Eigen/Cholesky>

namespace mbc {
namespace {

using Eigen::Vector3d;

// The hot loops below keep every spatial vector as its two 3-vector halves
// (angular, linear), reading and writing each half as a whole. A 6-vector
// written half by half and then read whole (or the reverse) costs a
// store-forwarding stall per access on x86, which took about a third of the
// time spent here. Each half sees the same floating-point operations in the
// same order as the 6-vector formulas of spatial.h, so the numbers are the
// same to the bit.

/// Ground motion vector of the base for a v-layout base velocity (v_Bo, w):
/// (w, v_Bo + p_WB x w). The base rows of v are the velocity of the base
/// origin, not the velocity of the body point at the world origin.
template <typename Lin, typename Ang>
void SetBaseMotion(const Vector3d& p_WB, const Lin& lin, const Ang& ang, Vector6d* M) {
  M->head<3>() = ang;
  M->tail<3>() = lin + p_WB.cross(ang);
}

/// The base rows of S_base^T F for a ground force F: (force, torque about the
/// base origin), the layout of v's first 6.
template <typename Force, typename Out>
void BaseGeneralizedForce(const Vector3d& p_WB, const Force& F, Out&& out) {
  out.template head<3>() = F.template tail<3>();
  out.template tail<3>() = F.template head<3>() - p_WB.cross(F.template tail<3>());
}

/// Shifts a ground momentum (or force) vector about the world origin to one
/// about point p: (k_O - p x l, l).
void ShiftToPoint(const Vector3d& p, const Vector6d& F, Vector6d* out) {
  out->head<3>() = F.head<3>() - p.cross(F.tail<3>());
  out->tail<3>() = F.tail<3>();
}

/// I V for a motion vector V = (w, v_O) given by halves: the force (k, l) of
/// SpatialInertia::operator*.
template <typename W, typename V>
EIGEN_ALWAYS_INLINE void InertiaTimesMotion(const SpatialInertia& I, const W& w, const V& v_O,
                                            Vector3d* k, Vector3d* l) {
  k->noalias() = I.I_O * w;
  *k += I.h.cross(v_O);
  *l = I.m * v_O - I.h.cross(w);
}

/// a . b for 6-vectors given by halves, summed in the order of Eigen's
/// two-lane (SSE2) dot product of Vector6d: even and odd entries apart.
template <typename A0, typename A1, typename B0, typename B1>
EIGEN_ALWAYS_INLINE double Dot6(const A0& a0, const A1& a1, const B0& b0, const B1& b1) {
  const double even = a0(0) * b0(0) + (a0(2) * b0(2) + a1(1) * b1(1));
  const double odd = a0(1) * b0(1) + (a1(0) * b1(0) + a1(2) * b1(2));
  return even + odd;
}

double Dot6(const Vector6d& a, const Vector6d& b) {
  return Dot6(a.head<3>(), a.tail<3>(), b.head<3>(), b.tail<3>());
}

/// R_WB = R_WP Rot(e_k, angle) for a joint about the unit axis e_k of a frame
/// aligned with the parent's. Rot has one zero in every row and column, so
/// each entry is a sum of at most two products: the same numbers as the full
/// product with Eigen's AngleAxis matrix, for a third of the work.
void JointRotationAboutUnitAxis(const Eigen::Isometry3d& X_WP, int k, double angle,
                                Eigen::Isometry3d* X_WB) {
  const int i = (k + 1) % 3, j = (k + 2) % 3;
  const double s = std::sin(angle), c = std::cos(angle);
  const auto R_WP = X_WP.linear();
  auto R_WB = X_WB->linear();
  R_WB.col(i) = R_WP.col(i) * c + R_WP.col(j) * s;
  R_WB.col(j) = R_WP.col(i) * (-s) + R_WP.col(j) * c;
  R_WB.col(k) = R_WP.col(k) * ((1 - c) + c);
}

/// X_AC = X_AB X_BC written in place: Eigen's product of two isometries builds
/// a temporary and copies it, which costs as much again.
void Compose(const Eigen::Isometry3d& X_AB, const Eigen::Isometry3d& X_BC,
             Eigen::Isometry3d* X_AC) {
  X_AC->linear().noalias() = X_AB.linear() * X_BC.linear();
  X_AC->translation().noalias() = X_AB.linear() * X_BC.translation();
  X_AC->translation() += X_AB.translation();
  X_AC->makeAffine();
}

/// Forward pass of the acceleration-dependent part of RNEA and the body
/// forces: a[i] = a[parent] + S_i qdd_i, f[i] = f_bias[i] + I_i a[i] - w.
/// ws->a[0] must be set by the caller.
template <typename JointAccel>
void ForwardForces(const RobotModel& model, const JointAccel& joint_qdd,
                   const std::array<Vector6d, kNumFeet>& foot_wrenches, DynamicsWorkspace* ws) {
  auto body_force = [ws](int i) {
    Vector3d k, l;
    InertiaTimesMotion(ws->I_B[i], ws->a[i].head<3>(), ws->a[i].tail<3>(), &k, &l);
    ws->f[i].head<3>() = ws->f_bias[i].head<3>() + k;
    ws->f[i].tail<3>() = ws->f_bias[i].tail<3>() + l;
  };
  body_force(0);
  for (int i = 1; i < kNumBodies; ++i) {
    const ModelBody& b = model.body(i);
    const double qdd_i = joint_qdd(b.joint);
    ws->a[i].head<3>() = ws->a[b.parent].head<3>() + ws->S[i].head<3>() * qdd_i;
    ws->a[i].tail<3>() = ws->a[b.parent].tail<3>() + ws->S[i].tail<3>() * qdd_i;
    body_force(i);
  }
  // A foot wrench (torque about the ankle origin, force) as a ground force.
  for (Foot ft : kFeet) {
    const int b = model.foot(ft).body;
    const Vector6d& w_A = foot_wrenches[index(ft)];
    const Vector3d& p_WA = ws->feet[index(ft)].X_WA.translation();
    ws->f[b].head<3>() -= w_A.head<3>() + p_WA.cross(w_A.tail<3>());
    ws->f[b].tail<3>() -= w_A.tail<3>();
  }
}

/// Backward pass of the subtree forces, f_parent += f_i, leaves to root.
void AccumulateForces(const RobotModel& model, DynamicsWorkspace* ws) {
  for (int i = kNumBodies - 1; i > 0; --i) {
    const int p = model.body(i).parent;
    ws->f[p].head<3>() += ws->f[i].head<3>();
    ws->f[p].tail<3>() += ws->f[i].tail<3>();
  }
}

}  // namespace

DynamicsWorkspace::DynamicsWorkspace(const RobotModel& model) {
  if (model.num_bodies() != kNumBodies) {
    throw ModelError(model.urdf_path() + ": dynamics needs " + std::to_string(kNumBodies) +
                     " bodies (base and one per joint), the model has " +
                     std::to_string(model.num_bodies()));
  }
  for (int i = 0; i < kNumBodies; ++i) {
    X_WB[i].setIdentity();
    V_WB[i].setZero();
    S[i].setZero();
    a_bias[i].setZero();
    f_bias[i].setZero();
    a[i].setZero();
    f[i].setZero();
  }
  A_O.setZero();
  h_O.setZero();
  hdot_O.setZero();
}

void UpdateBodyKinematics(const RobotModel& model, const ConfigVector& q, const VelocityVector& v,
                          DynamicsWorkspace* ws) {
  // Base: pose, ground velocity and velocity-product acceleration.
  const Vector3d p_WB0 = q.head<3>();
  const Eigen::Quaterniond quat_WB0 = Eigen::Quaterniond(q(3), q(4), q(5), q(6)).normalized();
  const Vector3d v_WB0 = v.head<3>();
  const Vector3d w_WB0 = v.segment<3>(3);
  Eigen::Isometry3d& X0 = ws->X_WB[0];
  X0.linear() = quat_WB0.toRotationMatrix();
  X0.translation() = p_WB0;
  X0.makeAffine();
  SetBaseMotion(p_WB0, v_WB0, w_WB0, &ws->V_WB[0]);
  ws->a_bias[0].head<3>().setZero();  // d/dt(v_Bo + p x w) at qdd = 0 is v_Bo x w
  ws->a_bias[0].tail<3>() = v_WB0.cross(w_WB0);

  // Featherstone (2008) ch. 5, RNEA first pass, in ground coordinates:
  // V_i = V_p + S_i qd_i, a_i = a_p + S_i qdd_i + V_i x S_i qd_i.
  for (int i = 1; i < kNumBodies; ++i) {
    const ModelBody& b = model.body(i);
    const Eigen::Isometry3d& Xp = ws->X_WB[b.parent];
    const double qi = q(7 + b.joint);
    const double vi = v(6 + b.joint);
    Vector3d p_WJ = Xp.translation();
    p_WJ.noalias() += Xp.linear() * b.X_PJ.translation();
    Eigen::Isometry3d& X = ws->X_WB[i];
    Vector3d axis_W;
    if (b.axis_index >= 0 && b.joint_frame_aligned) {
      JointRotationAboutUnitAxis(Xp, b.axis_index, qi, &X);
      axis_W = Xp.linear().col(b.axis_index);
    } else {
      Eigen::Matrix3d R_WJ;
      R_WJ.noalias() = Xp.linear() * b.X_PJ.linear();
      axis_W = R_WJ * b.axis_J;
      X.linear().noalias() = R_WJ * Eigen::AngleAxisd(qi, b.axis_J).toRotationMatrix();
    }
    X.translation() = p_WJ;
    X.makeAffine();
    const Vector3d s_lin = p_WJ.cross(axis_W);
    ws->S[i].head<3>() = axis_W;
    ws->S[i].tail<3>() = s_lin;
    const Vector6d& Vp = ws->V_WB[b.parent];
    const Vector3d w = Vp.head<3>() + axis_W * vi;
    const Vector3d v_O = Vp.tail<3>() + s_lin * vi;
    ws->V_WB[i].head<3>() = w;
    ws->V_WB[i].tail<3>() = v_O;
    // a_p + (V x S) qd, CrossMotion of spatial.h.
    const Vector6d& ap = ws->a_bias[b.parent];
    ws->a_bias[i].head<3>() = ap.head<3>() + w.cross(axis_W) * vi;
    ws->a_bias[i].tail<3>() = ap.tail<3>() + (w.cross(s_lin) + v_O.cross(axis_W)) * vi;
  }
}

void UpdateInertias(const RobotModel& model, DynamicsWorkspace* ws) {
  // Body inertias, momenta and velocity-product forces f = I a + V x* I V.
  Vector3d k_O = Vector3d::Zero(), l_O = Vector3d::Zero();
  Vector3d kdot_O = Vector3d::Zero(), ldot_O = Vector3d::Zero();
  for (int i = 0; i < kNumBodies; ++i) {
    const ModelBody& b = model.body(i);
    const Eigen::Isometry3d& X = ws->X_WB[i];
    const Vector3d p_WCm = X * b.p_BBcm;
    Eigen::Matrix3d I_Cm_W;
    if (b.inertia_diagonal) {
      // R I, column by column: each entry of R I is then one product, as in the full product.
      Eigen::Matrix3d RI;
      for (int k = 0; k < 3; ++k) RI.col(k) = X.linear().col(k) * b.I_BBcm(k, k);
      I_Cm_W.noalias() = RI * X.linear().transpose();
    } else {
      I_Cm_W.noalias() = X.linear() * b.I_BBcm * X.linear().transpose();
    }
    const SpatialInertia I = SpatialInertia::FromMassCom(b.mass, p_WCm, I_Cm_W);
    const auto w = ws->V_WB[i].head<3>();
    const auto v_O = ws->V_WB[i].tail<3>();
    Vector3d k, l, fk, fl;
    InertiaTimesMotion(I, w, v_O, &k, &l);
    InertiaTimesMotion(I, ws->a_bias[i].head<3>(), ws->a_bias[i].tail<3>(), &fk, &fl);
    // I a + V x* (k, l), CrossForce of spatial.h.
    fk += w.cross(k) + v_O.cross(l);
    fl += w.cross(l);
    ws->f_bias[i].head<3>() = fk;
    ws->f_bias[i].tail<3>() = fl;
    k_O += k;
    l_O += l;
    kdot_O += fk;
    ldot_O += fl;
    ws->I_B[i] = I;
    ws->I_C[i] = I;
  }
  // Composite inertias, leaves to root (Featherstone 2008, ch. 6).
  for (int i = kNumBodies - 1; i > 0; --i) ws->I_C[model.body(i).parent] += ws->I_C[i];

  ws->h_O.head<3>() = k_O;
  ws->h_O.tail<3>() = l_O;
  ws->hdot_O.head<3>() = kdot_O;
  ws->hdot_O.tail<3>() = ldot_O;
  const SpatialInertia& I_tot = ws->I_C[0];
  ws->mass = I_tot.m;
  ws->p_WCom = I_tot.h / I_tot.m;
  ws->v_WCom = l_O / I_tot.m;
  ShiftToPoint(ws->p_WCom, ws->h_O, &ws->h);
}

void UpdateCentroidalMomentumMatrix(const RobotModel& model, DynamicsWorkspace* ws) {
  const Vector3d p_WB0 = ws->X_WB[0].translation();
  const SpatialInertia& I_tot = ws->I_C[0];
  // Centroidal momentum matrix, h = A qdot of Eq. (14) (Orin, Goswami, Lee
  // 2013): in ground coordinates column j of A_O is I^C_j S_j, the momentum
  // of the subtree that joint j moves; the base's columns use the whole
  // robot. Then every column is shifted from the world origin to the CoM.
  const Vector3d& p_WCom = ws->p_WCom;
  auto set_column = [&](int c, const SpatialInertia& I, const auto& w, const auto& v_O) {
    Vector3d k, l;
    InertiaTimesMotion(I, w, v_O, &k, &l);
    ws->A_O.col(c).head<3>() = k;
    ws->A_O.col(c).tail<3>() = l;
    ws->A.col(c).head<3>() = k - p_WCom.cross(l);
    ws->A.col(c).tail<3>() = l;
  };
  for (int j = 0; j < 3; ++j) {
    Vector6d M;
    SetBaseMotion(p_WB0, Vector3d::Unit(j), Vector3d::Zero(), &M);
    set_column(j, I_tot, M.head<3>(), M.tail<3>());
    SetBaseMotion(p_WB0, Vector3d::Zero(), Vector3d::Unit(j), &M);
    set_column(3 + j, I_tot, M.head<3>(), M.tail<3>());
  }
  for (int i = 1; i < kNumBodies; ++i) {
    set_column(6 + model.body(i).joint, ws->I_C[i], ws->S[i].head<3>(), ws->S[i].tail<3>());
  }
  // hdot = A qdd + Adot_v; at qdd = 0 the rate of the ground momentum is the
  // sum of the velocity-product forces, and d/dt(k_G) = d/dt(k_O) - c x ldot
  // because cdot x l = 0.
  ShiftToPoint(ws->p_WCom, ws->hdot_O, &ws->Adot_v);
}

void UpdateFeet(const RobotModel& model, DynamicsWorkspace* ws) {
  const Vector3d p_WB0 = ws->X_WB[0].translation();
  for (Foot ft : kFeet) {
    const ModelFoot& mf = model.foot(ft);
    FootKinematics& fk = ws->feet[index(ft)];
    const Eigen::Isometry3d& X = ws->X_WB[mf.body];
    Compose(X, mf.X_BA, &fk.X_WA);
    Compose(X, mf.X_BS, &fk.X_WS);
    const Vector3d p_WA = fk.X_WA.translation();
    const Vector6d& V = ws->V_WB[mf.body];
    fk.V_WA.head<3>() = V.head<3>();
    fk.V_WA.tail<3>() = V.tail<3>() + V.head<3>().cross(p_WA);

    fk.J.setZero();
    fk.J.block<3, 3>(3, 0).setIdentity();
    fk.J.block<3, 3>(0, 3).setIdentity();
    // -[p_WA - p_WB0]x, entry by entry (a matrix built by scalars and read
    // back by packets stalls); -0.0 on the diagonal as the negated skew has.
    const Vector3d d = p_WA - p_WB0;
    fk.J.block<3, 3>(3, 3) << -0.0, d.z(), -d.y(), -d.z(), -0.0, d.x(), d.y(), -d.x(), -0.0;
    for (int i = mf.body; i > 0; i = model.body(i).parent) {
      const Vector6d& Si = ws->S[i];
      const int c = 6 + model.body(i).joint;
      fk.J.col(c).head<3>() = Si.head<3>();
      fk.J.col(c).tail<3>() = Si.tail<3>() + Si.head<3>().cross(p_WA);
    }
    // Classical acceleration of the ankle origin from the ground acceleration:
    // d/dt(v_O + w x p) = a_O + wdot x p + w x pdot.
    const Vector6d& ab = ws->a_bias[mf.body];
    fk.Jdot_v.head<3>() = ab.head<3>();
    fk.Jdot_v.tail<3>() =
        ab.tail<3>() + ab.head<3>().cross(p_WA) + V.head<3>().cross(fk.V_WA.tail<3>());
  }
}

void UpdateKinematics(const RobotModel& model, const ConfigVector& q, const VelocityVector& v,
                      DynamicsWorkspace* ws) {
  UpdateBodyKinematics(model, q, v, ws);
  UpdateInertias(model, ws);
  UpdateCentroidalMomentumMatrix(model, ws);
  UpdateFeet(model, ws);
}

void InverseDynamics(const RobotModel& model, const VelocityVector& qdd,
                     const std::array<Vector6d, kNumFeet>& foot_wrenches, DynamicsWorkspace* ws,
                     VelocityVector* tau) {
  const Vector3d p_WB0 = ws->X_WB[0].translation();
  // Base ground acceleration from qdd's base rows (the v_Bo x w part is in
  // a_bias), minus gravity so that gravity acts on every body (Featherstone
  // 2008, ch. 5).
  SetBaseMotion(p_WB0, qdd.head<3>(), qdd.segment<3>(3), &ws->a[0]);
  ws->a[0].tail<3>() -= model.gravity();
  ForwardForces(model, qdd.tail<kNumJoints>(), foot_wrenches, ws);
  // Backward pass: tau_i = S_i^T f_i, f_parent += f_i.
  for (int i = kNumBodies - 1; i > 0; --i) {
    const ModelBody& b = model.body(i);
    (*tau)(6 + b.joint) = Dot6(ws->S[i], ws->f[i]);
    ws->f[b.parent].head<3>() += ws->f[i].head<3>();
    ws->f[b.parent].tail<3>() += ws->f[i].tail<3>();
  }
  BaseGeneralizedForce(p_WB0, ws->f[0], tau->head<6>());
}

void HybridInverseDynamics(const RobotModel& model, const JointVector& joint_qdd,
                           const std::array<Vector6d, kNumFeet>& foot_wrenches,
                           DynamicsWorkspace* ws, Vector6d* base_qdd, JointVector* joint_tau) {
  // tau_ff of Eq. (16). Featherstone (2008) ch. 9: run RNEA with the base's (gravity-shifted)
  // ground acceleration at zero, then find the base acceleration delta that
  // cancels the net force on the whole robot, I^C_0 delta = -f_0. In ground
  // coordinates delta adds to every body's acceleration, so each subtree force
  // grows by I^C_i delta.
  const Vector3d p_WB0 = ws->X_WB[0].translation();
  ws->a[0].setZero();
  ForwardForces(model, joint_qdd, foot_wrenches, ws);
  AccumulateForces(model, ws);

  // Solve I^C_0 [w; v] = F through the centroidal inertia:
  // (I_O + [h]x[h]x / m) w = F_ang - h x F_lin / m, v = (F_lin + h x w) / m.
  const SpatialInertia& Ic = ws->I_C[0];
  const Vector3d F_ang = -ws->f[0].head<3>();
  const Vector3d F_lin = -ws->f[0].tail<3>();
  const Eigen::Matrix3d I_G =
      Ic.I_O + (Ic.h * Ic.h.transpose() - Ic.h.squaredNorm() * Eigen::Matrix3d::Identity()) / Ic.m;
  const Vector3d wdot = I_G.llt().solve(F_ang - Ic.h.cross(F_lin) / Ic.m);
  const Vector3d a_O = (F_lin + Ic.h.cross(wdot)) / Ic.m;

  for (int i = 1; i < kNumBodies; ++i) {
    Vector3d k, l;
    InertiaTimesMotion(ws->I_C[i], wdot, a_O, &k, &l);
    const Vector6d& S = ws->S[i];
    (*joint_tau)(model.body(i).joint) =
        Dot6(S.head<3>(), S.tail<3>(), ws->f[i].head<3>() + k, ws->f[i].tail<3>() + l);
  }
  // Back from the ground acceleration (with gravity) to the v layout:
  // wdot = delta_ang, a_Bo = a_O + g - p x wdot.
  base_qdd->segment<3>(3) = wdot;
  base_qdd->head<3>() = a_O + model.gravity() - p_WB0.cross(wdot);
}

void ComputeMassMatrix(const RobotModel& model, const DynamicsWorkspace& ws, MassMatrix* M) {
  // CRBA (Featherstone 2008, ch. 6) in ground coordinates: the column
  // F_j = I^C_j S_j is A_O's column j; M_ij = S_i^T F_j for i on j's path to the root.
  const Eigen::Vector3d p_WB0 = ws.X_WB[0].translation();
  M->setZero();  // joints on different branches do not couple
  for (int c = 0; c < 6; ++c) {
    Vector6d col;
    BaseGeneralizedForce(p_WB0, ws.A_O.col(c), col);
    M->col(c).head<6>() = col;
  }
  for (int i = 1; i < kNumBodies; ++i) {
    const int ci = 6 + model.body(i).joint;
    const Vector6d F = ws.A_O.col(ci);
    (*M)(ci, ci) = ws.S[i].dot(F);
    for (int j = model.body(i).parent; j > 0; j = model.body(j).parent) {
      const int cj = 6 + model.body(j).joint;
      (*M)(cj, ci) = (*M)(ci, cj) = ws.S[j].dot(F);
    }
    Vector6d col;
    BaseGeneralizedForce(p_WB0, F, col);
    M->col(ci).head<6>() = col;
    M->row(ci).head<6>() = col.transpose();
  }
}

void ComputeBiasForces(const RobotModel& model, DynamicsWorkspace* ws, VelocityVector* C) {
  const std::array<Vector6d, kNumFeet> no_wrench = {Vector6d::Zero(), Vector6d::Zero()};
  InverseDynamics(model, VelocityVector::Zero(), no_wrench, ws, C);
}

}  // namespace mbc
