#include "simbody_reference.h"

#include <cmath>
#include <functional>
#include <stdexcept>

#include <urdf_parser/urdf_parser.h>

namespace mbc::testing {
namespace {

using SimTK::Vec3;

SimTK::Transform ToTransform(const urdf::Pose& p) {
  const SimTK::Quaternion quat(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  return SimTK::Transform(SimTK::Rotation(quat), Vec3(p.position.x, p.position.y, p.position.z));
}

/// Mass properties of a URDF link about its own frame origin (Simbody's
/// MassProperties take the inertia about the body origin).
SimTK::MassProperties LinkMassProperties(const urdf::Link& link) {
  if (!link.inertial) throw std::runtime_error("link '" + link.name + "' has no inertial");
  const urdf::Inertial& in = *link.inertial;
  const SimTK::Transform X_LC = ToTransform(in.origin);
  SimTK::Mat33 I_C(in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz);
  SimTK::Mat33 I_L = X_LC.R() * I_C * ~X_LC.R();
  I_L = 0.5 * (I_L + ~I_L);
  const SimTK::Inertia central(I_L);
  return SimTK::MassProperties(in.mass, X_LC.p(), central.shiftFromMassCenter(X_LC.p(), in.mass));
}

Eigen::Vector3d ToEigen(const Vec3& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

}  // namespace

SimbodyReference::SimbodyReference(const std::string& urdf_path,
                                   const std::vector<std::string>& joint_order, bool with_gravity)
    : matter_(system_), forces_(system_), with_gravity_(with_gravity) {
  Build(urdf_path, joint_order, with_gravity);
}

void SimbodyReference::Build(const std::string& urdf_path,
                             const std::vector<std::string>& joint_order, bool with_gravity) {
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDFFile(urdf_path);
  if (!urdf) throw std::runtime_error("urdfdom could not parse " + urdf_path);
  if (with_gravity) SimTK::Force::Gravity(forces_, matter_, Vec3(0, 0, -9.81));
  pins_.resize(joint_order.size());
  std::vector<bool> seen(joint_order.size(), false);

  const urdf::LinkConstSharedPtr root = urdf->getRoot();
  base_ =
      SimTK::MobilizedBody::Free(matter_.Ground(), SimTK::Transform(),
                                 SimTK::Body::Rigid(LinkMassProperties(*root)), SimTK::Transform());
  links_[root->name] = {base_.getMobilizedBodyIndex(), SimTK::Transform()};

  std::function<void(const urdf::Link&)> visit = [&](const urdf::Link& link) {
    const LinkFrame parent = links_.at(link.name);
    SimTK::MobilizedBody& parent_mobod = matter_.updMobilizedBody(parent.mobod);
    for (const urdf::JointSharedPtr& j : link.child_joints) {
      const urdf::Link& child = *urdf->getLink(j->child_link_name);
      const SimTK::Transform X_BJ = parent.X_BL * ToTransform(j->parent_to_joint_origin_transform);
      if (j->type == urdf::Joint::FIXED) {
        if (child.inertial && child.inertial->mass > 0) {
          SimTK::MobilizedBody::Weld weld(parent_mobod, X_BJ,
                                          SimTK::Body::Rigid(LinkMassProperties(child)),
                                          SimTK::Transform());
          links_[child.name] = {weld.getMobilizedBodyIndex(), SimTK::Transform()};
        } else {
          links_[child.name] = {parent.mobod, X_BJ};
        }
      } else if (j->type == urdf::Joint::REVOLUTE) {
        size_t k = 0;
        while (k < joint_order.size() && joint_order[k] != j->name) ++k;
        if (k == joint_order.size()) throw std::runtime_error("joint not in order: " + j->name);
        // Pin turns about the shared z of its F and M frames: turn both so z is the URDF axis.
        const SimTK::Rotation R_JZ(SimTK::UnitVec3(j->axis.x, j->axis.y, j->axis.z), SimTK::ZAxis);
        pins_[k] = SimTK::MobilizedBody::Pin(parent_mobod, X_BJ * SimTK::Transform(R_JZ),
                                             SimTK::Body::Rigid(LinkMassProperties(child)),
                                             SimTK::Transform(R_JZ));
        seen[k] = true;
        links_[child.name] = {pins_[k].getMobilizedBodyIndex(), SimTK::Transform()};
      } else {
        throw std::runtime_error("unsupported joint type: " + j->name);
      }
      visit(child);
    }
  };
  visit(*root);
  for (size_t k = 0; k < seen.size(); ++k) {
    if (!seen[k]) throw std::runtime_error("joint missing from URDF: " + joint_order[k]);
  }

  state_ = system_.realizeTopology();
  if (matter_.getNumMobilities() != nv()) throw std::runtime_error("unexpected mobility count");
  // Free's u is (w_FM, v_FM); v is (v, w).
  const int u0 = base_.getFirstUIndex(state_);
  u_of_v_.resize(nv());
  for (int i = 0; i < 3; ++i) {
    u_of_v_[i] = u0 + 3 + i;
    u_of_v_[3 + i] = u0 + i;
  }
  for (int k = 0; k < num_joints(); ++k) u_of_v_[6 + k] = pins_[k].getFirstUIndex(state_);
}

void SimbodyReference::SetState(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  const SimTK::Quaternion quat(q(3), q(4), q(5), q(6));
  base_.setQToFitTransform(state_, SimTK::Transform(SimTK::Rotation(quat), Vec3(q(0), q(1), q(2))));
  for (int k = 0; k < num_joints(); ++k) pins_[k].setOneQ(state_, 0, q(7 + k));
  system_.realize(state_, SimTK::Stage::Position);
  base_.setUToFitVelocity(state_,
                          SimTK::SpatialVec(Vec3(v(3), v(4), v(5)), Vec3(v(0), v(1), v(2))));
  for (int k = 0; k < num_joints(); ++k) pins_[k].setOneU(state_, 0, v(6 + k));
  system_.realize(state_, SimTK::Stage::Dynamics);
}

void SimbodyReference::GetState(Eigen::VectorXd* q, Eigen::VectorXd* v) const {
  q->resize(nq());
  v->resize(nv());
  const SimTK::Transform& X = base_.getBodyTransform(state_);
  const SimTK::Quaternion quat = X.R().convertRotationToQuaternion();
  q->head<3>() = ToEigen(X.p());
  for (int i = 0; i < 4; ++i) (*q)(3 + i) = quat[i];
  const SimTK::SpatialVec& V = base_.getBodyVelocity(state_);
  v->head<3>() = ToEigen(V[1]);
  v->segment<3>(3) = ToEigen(V[0]);
  for (int k = 0; k < num_joints(); ++k) {
    (*q)(7 + k) = pins_[k].getOneQ(state_, 0);
    (*v)(6 + k) = pins_[k].getOneU(state_, 0);
  }
}

double SimbodyReference::Mass() const { return matter_.calcSystemMass(state_); }
Eigen::Vector3d SimbodyReference::Com() const {
  return ToEigen(matter_.calcSystemMassCenterLocationInGround(state_));
}
Eigen::Vector3d SimbodyReference::ComVelocity() const {
  return ToEigen(matter_.calcSystemMassCenterVelocityInGround(state_));
}
Eigen::Matrix<double, 6, 1> SimbodyReference::CentralMomentum() const {
  const SimTK::SpatialVec h = matter_.calcSystemCentralMomentum(state_);
  Eigen::Matrix<double, 6, 1> out;
  out << ToEigen(h[0]), ToEigen(h[1]);
  return out;
}
Eigen::Matrix<double, 6, 1> SimbodyReference::MomentumAboutGroundOriginShiftedToCom() const {
  const SimTK::SpatialVec h = matter_.calcSystemMomentumAboutGroundOrigin(state_);
  const Eigen::Vector3d l = ToEigen(h[1]);
  Eigen::Matrix<double, 6, 1> out;
  out << ToEigen(h[0]) - Com().cross(l), l;
  return out;
}

Eigen::Isometry3d SimbodyReference::LinkPose(const std::string& link) const {
  const LinkFrame& lf = links_.at(link);
  const SimTK::Transform X = matter_.getMobilizedBody(lf.mobod).getBodyTransform(state_) * lf.X_BL;
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.linear()(r, c) = X.R().asMat33()(r, c);
  }
  out.translation() = ToEigen(X.p());
  return out;
}

Eigen::MatrixXd SimbodyReference::LinkJacobian(const std::string& link) const {
  const LinkFrame& lf = links_.at(link);
  SimTK::Matrix JF;
  matter_.calcFrameJacobian(state_, lf.mobod, lf.X_BL.p(), JF);
  Eigen::MatrixXd J(6, nv());
  for (int r = 0; r < 6; ++r) {
    for (int k = 0; k < nv(); ++k) J(r, k) = JF(r, UIndexOfV(k));
  }
  return J;
}

Eigen::Matrix<double, 6, 1> SimbodyReference::LinkJacobianBias(const std::string& link) const {
  const LinkFrame& lf = links_.at(link);
  const SimTK::SpatialVec b = matter_.calcBiasForFrameJacobian(state_, lf.mobod, lf.X_BL.p());
  Eigen::Matrix<double, 6, 1> out;
  out << ToEigen(b[0]), ToEigen(b[1]);
  return out;
}

SimTK::Vector_<SimTK::SpatialVec> SimbodyReference::BodyForces(
    const std::map<std::string, Eigen::Matrix<double, 6, 1>>& wrenches) const {
  SimTK::Vector_<SimTK::SpatialVec> F(matter_.getNumBodies(), SimTK::SpatialVec(Vec3(0), Vec3(0)));
  if (with_gravity_) F = system_.getRigidBodyForces(state_, SimTK::Stage::Dynamics);
  for (const auto& [link, w] : wrenches) {
    const LinkFrame& lf = links_.at(link);
    const SimTK::Transform& X_GB = matter_.getMobilizedBody(lf.mobod).getBodyTransform(state_);
    const Vec3 r = X_GB.R() * lf.X_BL.p();  // body origin to link origin, world axes
    const Vec3 torque(w(0), w(1), w(2)), force(w(3), w(4), w(5));
    F[lf.mobod] += SimTK::SpatialVec(torque + r % force, force);
  }
  return F;
}

Eigen::VectorXd SimbodyReference::InverseDynamics(
    const Eigen::VectorXd& qdd,
    const std::map<std::string, Eigen::Matrix<double, 6, 1>>& wrenches) const {
  SimTK::Vector udot(nv(), 0.0), residual;
  for (int k = 0; k < nv(); ++k) udot[UIndexOfV(k)] = qdd(k);
  matter_.calcResidualForceIgnoringConstraints(state_, SimTK::Vector(), BodyForces(wrenches), udot,
                                               residual);
  Eigen::VectorXd tau(nv());
  for (int k = 0; k < nv(); ++k) tau(k) = residual[UIndexOfV(k)];
  return tau;
}

Eigen::VectorXd SimbodyReference::ForwardDynamics(
    const Eigen::VectorXd& joint_tau,
    const std::map<std::string, Eigen::Matrix<double, 6, 1>>& wrenches) const {
  SimTK::Vector mobility(nv(), 0.0), udot;
  for (int k = 0; k < num_joints(); ++k) mobility[UIndexOfV(6 + k)] = joint_tau(k);
  SimTK::Vector_<SimTK::SpatialVec> A_GB;
  matter_.calcAccelerationIgnoringConstraints(state_, mobility, BodyForces(wrenches), udot, A_GB);
  Eigen::VectorXd qdd(nv());
  for (int k = 0; k < nv(); ++k) qdd(k) = udot[UIndexOfV(k)];
  return qdd;
}

void SimbodyReference::Simulate(double duration, double accuracy) {
  SimTK::RungeKuttaMersonIntegrator integ(system_);
  integ.setAccuracy(accuracy);
  SimTK::TimeStepper stepper(system_, integ);
  const double t_end = state_.getTime() + duration;
  stepper.initialize(state_);
  stepper.stepTo(t_end);
  state_ = integ.getState();
  if (std::abs(state_.getTime() - t_end) > 1e-12) {
    throw std::runtime_error("Simbody integration stopped short of the end time");
  }
  system_.realize(state_, SimTK::Stage::Dynamics);
}

}  // namespace mbc::testing
