#include "mbc/controller/dynamics.h"

#include <string>

#include <Eigen/Cholesky>

namespace mbc {
namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& r) {
  Eigen::Matrix3d S;
  S << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  return S;
}

/// Ground motion vector of the base for a v-layout base velocity (v_Bo, w):
/// (w, v_Bo + p_WB x w). The base rows of v are the velocity of the base
/// origin, not the velocity of the body point at the world origin.
Vector6d BaseMotion(const Eigen::Vector3d& p_WB, const Eigen::Vector3d& lin,
                    const Eigen::Vector3d& ang) {
  Vector6d M;
  M.head<3>() = ang;
  M.tail<3>() = lin + p_WB.cross(ang);
  return M;
}

/// The base rows of S_base^T F for a ground force F: (force, torque about the
/// base origin), the layout of v's first 6.
void BaseGeneralizedForce(const Eigen::Vector3d& p_WB, const Vector6d& F,
                          Eigen::Ref<Vector6d> out) {
  out.head<3>() = F.tail<3>();
  out.tail<3>() = F.head<3>() - p_WB.cross(F.tail<3>());
}

/// Shifts a ground momentum (or force) vector about the world origin to one
/// about point p: (k_O - p x l, l).
Vector6d ShiftToPoint(const Eigen::Vector3d& p, const Vector6d& F) {
  Vector6d out;
  out.head<3>() = F.head<3>() - p.cross(F.tail<3>());
  out.tail<3>() = F.tail<3>();
  return out;
}

/// A foot wrench (torque about the ankle origin, force) as a ground force.
Vector6d WrenchAtOrigin(const Eigen::Vector3d& p_WA, const Vector6d& w_A) {
  Vector6d out;
  out.head<3>() = w_A.head<3>() + p_WA.cross(w_A.tail<3>());
  out.tail<3>() = w_A.tail<3>();
  return out;
}

/// Forward pass of the acceleration-dependent part of RNEA and the body
/// forces: a[i] = a[parent] + S_i qdd_i, f[i] = f_bias[i] + I_i a[i] - w.
/// ws->a[0] must be set by the caller.
template <typename JointAccel>
void ForwardForces(const RobotModel& model, const JointAccel& joint_qdd,
                   const std::array<Vector6d, kNumFeet>& foot_wrenches, DynamicsWorkspace* ws) {
  ws->f[0].noalias() = ws->f_bias[0] + ws->I_B[0] * ws->a[0];
  for (int i = 1; i < kNumBodies; ++i) {
    const ModelBody& b = model.body(i);
    ws->a[i].noalias() = ws->a[b.parent] + ws->S[i] * joint_qdd(b.joint);
    ws->f[i].noalias() = ws->f_bias[i] + ws->I_B[i] * ws->a[i];
  }
  for (Foot ft : kFeet) {
    const int b = model.foot(ft).body;
    ws->f[b] -= WrenchAtOrigin(ws->feet[index(ft)].X_WA.translation(), foot_wrenches[index(ft)]);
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
  const Eigen::Vector3d p_WB0 = q.head<3>();
  const Eigen::Quaterniond quat_WB0 = Eigen::Quaterniond(q(3), q(4), q(5), q(6)).normalized();
  const Eigen::Vector3d v_WB0 = v.head<3>();
  const Eigen::Vector3d w_WB0 = v.segment<3>(3);
  Eigen::Isometry3d& X0 = ws->X_WB[0];
  X0.linear() = quat_WB0.toRotationMatrix();
  X0.translation() = p_WB0;
  X0.makeAffine();
  ws->V_WB[0] = BaseMotion(p_WB0, v_WB0, w_WB0);
  ws->a_bias[0].head<3>().setZero();  // d/dt(v_Bo + p x w) at qdd = 0 is v_Bo x w
  ws->a_bias[0].tail<3>() = v_WB0.cross(w_WB0);

  // Featherstone (2008) ch. 5, RNEA first pass, in ground coordinates:
  // V_i = V_p + S_i qd_i, a_i = a_p + S_i qdd_i + V_i x S_i qd_i.
  for (int i = 1; i < kNumBodies; ++i) {
    const ModelBody& b = model.body(i);
    const Eigen::Isometry3d& Xp = ws->X_WB[b.parent];
    const double qi = q(7 + b.joint);
    const double vi = v(6 + b.joint);
    Eigen::Matrix3d R_WJ;
    R_WJ.noalias() = Xp.linear() * b.X_PJ.linear();
    Eigen::Vector3d p_WJ = Xp.translation();
    p_WJ.noalias() += Xp.linear() * b.X_PJ.translation();
    const Eigen::Vector3d axis_W = R_WJ * b.axis_J;
    Eigen::Isometry3d& X = ws->X_WB[i];
    X.linear().noalias() = R_WJ * Eigen::AngleAxisd(qi, b.axis_J).toRotationMatrix();
    X.translation() = p_WJ;
    X.makeAffine();
    ws->S[i].head<3>() = axis_W;
    ws->S[i].tail<3>() = p_WJ.cross(axis_W);
    ws->V_WB[i].noalias() = ws->V_WB[b.parent] + ws->S[i] * vi;
    ws->a_bias[i].noalias() = ws->a_bias[b.parent] + CrossMotion(ws->V_WB[i], ws->S[i]) * vi;
  }
}

void UpdateInertias(const RobotModel& model, DynamicsWorkspace* ws) {
  // Body inertias, momenta and velocity-product forces f = I a + V x* I V.
  ws->h_O.setZero();
  ws->hdot_O.setZero();
  for (int i = 0; i < kNumBodies; ++i) {
    const ModelBody& b = model.body(i);
    const Eigen::Isometry3d& X = ws->X_WB[i];
    const Eigen::Vector3d p_WCm = X * b.p_BBcm;
    Eigen::Matrix3d I_Cm_W;
    I_Cm_W.noalias() = X.linear() * b.I_BBcm * X.linear().transpose();
    ws->I_B[i] = SpatialInertia::FromMassCom(b.mass, p_WCm, I_Cm_W);
    const Vector6d h_i = ws->I_B[i] * ws->V_WB[i];
    ws->f_bias[i].noalias() = ws->I_B[i] * ws->a_bias[i] + CrossForce(ws->V_WB[i], h_i);
    ws->h_O += h_i;
    ws->hdot_O += ws->f_bias[i];
    ws->I_C[i] = ws->I_B[i];
  }
  // Composite inertias, leaves to root (Featherstone 2008, ch. 6).
  for (int i = kNumBodies - 1; i > 0; --i) ws->I_C[model.body(i).parent] += ws->I_C[i];

  const SpatialInertia& I_tot = ws->I_C[0];
  ws->mass = I_tot.m;
  ws->p_WCom = I_tot.h / I_tot.m;
  ws->v_WCom = ws->h_O.tail<3>() / I_tot.m;
  ws->h = ShiftToPoint(ws->p_WCom, ws->h_O);
}

void UpdateCentroidalMomentumMatrix(const RobotModel& model, DynamicsWorkspace* ws) {
  const Eigen::Vector3d p_WB0 = ws->X_WB[0].translation();
  const SpatialInertia& I_tot = ws->I_C[0];
  // Centroidal momentum matrix, h = A qdot of Eq. (14) (Orin, Goswami, Lee
  // 2013): in ground coordinates column j of A_O is I^C_j S_j, the momentum
  // of the subtree that joint j moves; the base's columns use the whole
  // robot. Then every column is shifted from the world origin to the CoM.
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(j);
    ws->A_O.col(j) = I_tot * BaseMotion(p_WB0, e, Eigen::Vector3d::Zero());
    ws->A_O.col(3 + j) = I_tot * BaseMotion(p_WB0, Eigen::Vector3d::Zero(), e);
  }
  for (int i = 1; i < kNumBodies; ++i) {
    ws->A_O.col(6 + model.body(i).joint) = ws->I_C[i] * ws->S[i];
  }
  for (int c = 0; c < kNv; ++c) {
    ws->A.col(c) = ShiftToPoint(ws->p_WCom, ws->A_O.col(c));
  }
  // hdot = A qdd + Adot_v; at qdd = 0 the rate of the ground momentum is the
  // sum of the velocity-product forces, and d/dt(k_G) = d/dt(k_O) - c x ldot
  // because cdot x l = 0.
  ws->Adot_v = ShiftToPoint(ws->p_WCom, ws->hdot_O);
}

void UpdateFeet(const RobotModel& model, DynamicsWorkspace* ws) {
  const Eigen::Vector3d p_WB0 = ws->X_WB[0].translation();
  for (Foot ft : kFeet) {
    const ModelFoot& mf = model.foot(ft);
    FootKinematics& fk = ws->feet[index(ft)];
    const Eigen::Isometry3d& X = ws->X_WB[mf.body];
    fk.X_WA = X * mf.X_BA;
    fk.X_WS = X * mf.X_BS;
    const Eigen::Vector3d p_WA = fk.X_WA.translation();
    const Vector6d& V = ws->V_WB[mf.body];
    fk.V_WA.head<3>() = V.head<3>();
    fk.V_WA.tail<3>() = V.tail<3>() + V.head<3>().cross(p_WA);

    fk.J.setZero();
    fk.J.block<3, 3>(3, 0).setIdentity();
    fk.J.block<3, 3>(0, 3).setIdentity();
    fk.J.block<3, 3>(3, 3) = -Skew(p_WA - p_WB0);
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
  const Eigen::Vector3d p_WB0 = ws->X_WB[0].translation();
  // Base ground acceleration from qdd's base rows (the v_Bo x w part is in
  // a_bias), minus gravity so that gravity acts on every body (Featherstone
  // 2008, ch. 5).
  ws->a[0] = BaseMotion(p_WB0, qdd.head<3>(), qdd.segment<3>(3));
  ws->a[0].tail<3>() -= model.gravity();
  ForwardForces(model, qdd.tail<kNumJoints>(), foot_wrenches, ws);
  // Backward pass: tau_i = S_i^T f_i, f_parent += f_i.
  for (int i = kNumBodies - 1; i > 0; --i) {
    const ModelBody& b = model.body(i);
    (*tau)(6 + b.joint) = ws->S[i].dot(ws->f[i]);
    ws->f[b.parent] += ws->f[i];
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
  const Eigen::Vector3d p_WB0 = ws->X_WB[0].translation();
  ws->a[0].setZero();
  ForwardForces(model, joint_qdd, foot_wrenches, ws);
  for (int i = kNumBodies - 1; i > 0; --i) ws->f[model.body(i).parent] += ws->f[i];

  // Solve I^C_0 [w; v] = F through the centroidal inertia:
  // (I_O + [h]x[h]x / m) w = F_ang - h x F_lin / m, v = (F_lin + h x w) / m.
  const SpatialInertia& Ic = ws->I_C[0];
  const Vector6d F = -ws->f[0];
  const Eigen::Matrix3d I_G =
      Ic.I_O + (Ic.h * Ic.h.transpose() - Ic.h.squaredNorm() * Eigen::Matrix3d::Identity()) / Ic.m;
  Vector6d delta;
  delta.head<3>() = I_G.llt().solve(F.head<3>() - Ic.h.cross(F.tail<3>()) / Ic.m);
  delta.tail<3>() = (F.tail<3>() + Ic.h.cross(delta.head<3>())) / Ic.m;

  for (int i = 1; i < kNumBodies; ++i) {
    (*joint_tau)(model.body(i).joint) = ws->S[i].dot(ws->f[i] + ws->I_C[i] * delta);
  }
  // Back from the ground acceleration (with gravity) to the v layout:
  // wdot = delta_ang, a_Bo = a_O + g - p x wdot.
  const Eigen::Vector3d wdot = delta.head<3>();
  base_qdd->segment<3>(3) = wdot;
  base_qdd->head<3>() = delta.tail<3>() + model.gravity() - p_WB0.cross(wdot);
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
