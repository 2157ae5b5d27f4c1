#include "mbc/controller/robot_model.h"

#include <functional>
#include <map>
#include <optional>

#include <urdf_parser/urdf_parser.h>

namespace mbc {

using models::LinkInertia;
using models::ToIsometry;

int RobotModel::FindBody(const std::string& link_name) const {
  for (int i = 0; i < num_bodies(); ++i) {
    if (bodies_[i].name == link_name) return i;
  }
  return -1;
}

int RobotModel::FindFrame(const std::string& link_name) const {
  for (size_t i = 0; i < frames_.size(); ++i) {
    if (frames_[i].name == link_name) return static_cast<int>(i);
  }
  return -1;
}

RobotModel RobotModel::Load(const models::RobotFile& robot) {
  return Build(models::RobotDescription::Load(robot));
}

RobotModel RobotModel::LoadFile(const std::string& robot_file) {
  return Load(models::LoadRobotFile(robot_file));
}

RobotModel RobotModel::Default() { return LoadFile(models::DefaultRobotFilePath()); }

RobotModel RobotModel::Parse(const std::string& urdf_xml, const std::string& urdf_label,
                             const models::RobotFile& robot) {
  return Build(models::RobotDescription::Parse(urdf_xml, urdf_label, robot));
}

RobotModel RobotModel::Build(const models::RobotDescription& ld) {
  const urdf::ModelInterface* const urdf = &ld.urdf();
  RobotModel model;
  model.urdf_path_ = ld.urdf_path();
  model.robot_name_ = urdf->getName();
  model.name_ = ld.robot().name;
  model.robot_file_ = ld.robot().path;
  model.locked_ = ld.locked();
  model.push_body_ = ld.robot().push_body;
  model.imu_ = ld.robot().imu;

  // Joints in model order (the description checked them).
  std::map<std::string, int> joint_index;
  if (static_cast<int>(ld.joints().size()) != kNumJoints) {
    ld.Fail("the robot file drives " + std::to_string(ld.joints().size()) +
            " joints; the controller drives exactly " + std::to_string(kNumJoints));
  }
  for (int k = 0; k < kNumJoints; ++k) {
    const std::string& jn = ld.joints()[k];
    const urdf::JointConstSharedPtr j = urdf->getJoint(jn);
    joint_index[jn] = k;
    ModelJoint& mj = model.joints_[k];
    mj.name = jn;
    mj.lower = j->limits->lower;
    mj.upper = j->limits->upper;
    mj.velocity_limit = j->limits->velocity;
    mj.effort_limit = j->limits->effort;
    if (j->dynamics) {
      mj.damping = j->dynamics->damping;
      mj.friction = j->dynamics->friction;
    }
  }

  // Bodies in depth-first order from the root; fixed-joint children are
  // welded into their parent's body as frames.
  const urdf::LinkConstSharedPtr root = urdf->getRoot();
  std::vector<LinkInertia> lumped_parts;
  std::function<void(const urdf::Link&, int, const Eigen::Isometry3d&)> visit =
      [&](const urdf::Link& link, int body, const Eigen::Isometry3d& X_BL) {
        model.frames_.push_back({link.name, body, X_BL});
        const LinkInertia li = ld.Inertia(link);
        if (li.mass > 0) {
          ModelBody& b = model.bodies_[body];
          const Eigen::Vector3d p_BLcm = X_BL * li.p_LLcm;
          const Eigen::Matrix3d I_BLcm = X_BL.linear() * li.I_LLcm * X_BL.linear().transpose();
          // Lump (m, c, I) into the body: new CoM, then parallel-axis terms.
          const double m = b.mass + li.mass;
          const Eigen::Vector3d c = (b.mass * b.p_BBcm + li.mass * p_BLcm) / m;
          const Eigen::Vector3d d1 = b.p_BBcm - c, d2 = p_BLcm - c;
          const Eigen::Matrix3d E = Eigen::Matrix3d::Identity();
          b.I_BBcm = b.I_BBcm + b.mass * (d1.squaredNorm() * E - d1 * d1.transpose()) + I_BLcm +
                     li.mass * (d2.squaredNorm() * E - d2 * d2.transpose());
          b.mass = m;
          b.p_BBcm = c;
        }
        for (const urdf::JointSharedPtr& j : link.child_joints) {
          const urdf::LinkConstSharedPtr child = urdf->getLink(j->child_link_name);
          if (!child) ld.Fail("joint '" + j->name + "': unknown child link", ld.JointLine(j->name));
          const Eigen::Isometry3d X_LJ = ToIsometry(j->parent_to_joint_origin_transform);
          if (const std::optional<double> angle = ld.WeldAngle(*j)) {
            if (j->type == urdf::Joint::FIXED) {
              visit(*child, body, X_BL * X_LJ);
            } else {  // a locked joint: welded at its angle
              const Eigen::Vector3d axis =
                  Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z).normalized();
              visit(*child, body, X_BL * X_LJ * Eigen::AngleAxisd(*angle, axis));
            }
          } else {
            ModelBody nb;
            nb.name = child->name;
            nb.parent = body;
            nb.joint = joint_index.at(j->name);
            nb.X_PJ = X_BL * X_LJ;
            nb.axis_J = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z).normalized();
            model.bodies_.push_back(nb);
            const int nbi = model.num_bodies() - 1;
            model.joints_[nb.joint].body = nbi;
            visit(*child, nbi, Eigen::Isometry3d::Identity());
          }
        }
      };
  ModelBody base;
  base.name = root->name;
  model.bodies_.push_back(base);
  visit(*root, 0, Eigen::Isometry3d::Identity());

  for (const ModelBody& b : model.bodies_) {
    if (b.mass <= 0) {
      ld.Fail("link '" + b.name + "': a moving body needs an <inertial> with positive mass",
              ld.LinkLine(b.name));
    }
    model.mass_ += b.mass;
  }
  for (ModelBody& b : model.bodies_) {
    for (int k = 0; k < 3; ++k) {
      if (b.axis_J == Eigen::Vector3d::Unit(k)) b.axis_index = k;
    }
    b.joint_frame_aligned = b.X_PJ.linear() == Eigen::Matrix3d::Identity();
    b.inertia_diagonal = b.I_BBcm == Eigen::Matrix3d(b.I_BBcm.diagonal().asDiagonal());
  }

  // Feet from the robot file: the ankle frame is the sole's link frame.
  for (Foot f : kFeet) {
    const models::SoleSpec& sole = ld.robot().legs[index(f)].sole;
    ModelFoot& mf = model.feet_[index(f)];
    mf.ankle_frame = sole.link;
    const ModelFrame& A = model.frames_[model.FindFrame(sole.link)];
    if (!sole.X_LS.linear().isIdentity(1e-9)) {
      ld.robot().Fail(sole.where_link, sole.link,
                      "the sole's axes must be parallel to its link's (the ankle frame's): rpy 0");
    }
    mf.body = A.body;
    mf.X_BA = A.X_BF;
    mf.X_AS = sole.X_LS;
    mf.X_BS = A.X_BF * sole.X_LS;
    mf.sole_length = sole.length;
    mf.sole_width = sole.width;
    // The sole frame's name: a URDF link at the sole frame, if there is one.
    mf.sole_frame = sole.link + "+sole";
    for (const ModelFrame& F : model.frames_) {
      if (F.body == mf.body && F.X_BF.isApprox(mf.X_BS, 1e-12) &&
          (F.X_BF.translation() - mf.X_BS.translation()).norm() < 1e-12) {
        mf.sole_frame = F.name;
        break;
      }
    }
  }
  return model;
}

}  // namespace mbc
