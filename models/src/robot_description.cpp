#include "mbc/models/robot_description.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>

namespace mbc::models {
namespace {

/// Collects urdfdom's error messages instead of letting them go to stderr.
class CapturingOutputHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error.empty())
      first_error = text;
  }
  std::string first_error;
};

[[noreturn]] void FailAt(const std::string& path, const std::string& what, int line) {
  std::ostringstream os;
  os << path;
  if (line > 0) os << ":" << line;
  os << ": " << what;
  throw ModelError(os.str());
}

/// The XML pass before urdfdom: line numbers of <link> and <joint>, the
/// document order of both, and the tree check.
class XmlIndex {
 public:
  explicit XmlIndex(std::string path) : path_(std::move(path)) {}

  void Read(const std::string& xml) {
    TiXmlDocument doc;
    doc.Parse(xml.c_str());
    if (doc.Error()) FailAt(path_, std::string("XML error: ") + doc.ErrorDesc(), doc.ErrorRow());
    const TiXmlElement* robot = doc.FirstChildElement("robot");
    if (robot == nullptr) FailAt(path_, "no <robot> element", 0);
    for (const TiXmlElement* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const char* n = e->Attribute("name");
      if (n == nullptr) continue;
      if (std::strcmp(e->Value(), "link") == 0) {
        link_line.emplace_back(n, e->Row());
        link_order.push_back(n);
      }
      if (std::strcmp(e->Value(), "joint") == 0) {
        joint_line.emplace_back(n, e->Row());
        joint_order.push_back(n);
        NoteTreeEdge(n, *e);
      }
    }
    CheckTree();
  }

  std::vector<std::pair<std::string, int>> link_line;
  std::vector<std::pair<std::string, int>> joint_line;
  std::vector<std::string> link_order;
  std::vector<std::string> joint_order;

 private:
  struct Edge {
    std::string parent, joint;
    int line = 0;
  };

  // One joint's <parent link> -> <child link>. A link that is the child of
  // two joints is refused here, before urdfdom sees it: urdfdom links such a
  // graph into a cycle of shared pointers, which it leaks when it then
  // rejects the model (found by fuzz_urdf).
  void NoteTreeEdge(const char* joint, const TiXmlElement& e) {
    const TiXmlElement* parent = e.FirstChildElement("parent");
    const TiXmlElement* child = e.FirstChildElement("child");
    const char* p = parent ? parent->Attribute("link") : nullptr;
    const char* c = child ? child->Attribute("link") : nullptr;
    if (p == nullptr || c == nullptr) return;  // urdfdom names what is missing
    auto [it, fresh] = parent_of_.emplace(c, Edge{p, joint, e.Row()});
    if (!fresh) {
      FailAt(path_,
             std::string("joint '") + joint + "': link '" + c +
                 "' is already the child of joint '" + it->second.joint + "' (line " +
                 std::to_string(it->second.line) + "): a kinematic tree has one parent per link",
             e.Row());
    }
  }

  // Refuses a loop of joints (each link with one parent, but a link its own
  // ancestor), which urdfdom would leak in the same way.
  void CheckTree() const {
    for (const auto& start : parent_of_) {
      std::string at = start.first;
      for (std::size_t steps = 0;; ++steps) {
        auto up = parent_of_.find(at);
        if (up == parent_of_.end()) break;
        if (steps > parent_of_.size()) {  // more steps than joints: `at` is on the loop
          FailAt(path_,
                 "joint '" + up->second.joint + "': link '" + at +
                     "' is its own ancestor (the joints form a loop)",
                 up->second.line);
        }
        at = up->second.parent;
      }
    }
  }

  std::map<std::string, Edge> parent_of_;  // child link -> its joint
  std::string path_;
};

int Lookup(const std::vector<std::pair<std::string, int>>& lines, const std::string& name) {
  for (const auto& [n, line] : lines) {
    if (n == name) return line;
  }
  return 0;
}

const char* TypeName(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    case urdf::Joint::FIXED:
      return "fixed";
    default:
      return "unknown";
  }
}

}  // namespace

Eigen::Isometry3d ToIsometry(const urdf::Pose& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  X.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return X;
}

int RobotDescription::LinkLine(const std::string& link) const { return Lookup(link_line_, link); }
int RobotDescription::JointLine(const std::string& joint) const {
  return Lookup(joint_line_, joint);
}

void RobotDescription::Fail(const std::string& what, int line) const {
  FailAt(urdf_path_, what, line);
}

int RobotDescription::JointIndex(const std::string& joint) const {
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    if (joints_[i] == joint) return static_cast<int>(i);
  }
  return -1;
}

std::optional<double> RobotDescription::WeldAngle(const urdf::Joint& joint) const {
  if (joint.type == urdf::Joint::FIXED) return 0.0;
  for (const auto& [name, angle] : locked_) {
    if (name == joint.name) return angle;
  }
  return std::nullopt;
}

/// Checks one link's <inertial>: finite non-negative mass, symmetric positive
/// semi-definite inertia whose principal moments satisfy the triangle
/// inequality. Zero moments are a point mass or a thin rod (public URDFs give
/// their frame links a small mass and no inertia).
LinkInertia RobotDescription::Inertia(const urdf::Link& link) const {
  LinkInertia out;
  if (!link.inertial) return out;
  const urdf::Inertial& in = *link.inertial;
  const int line = LinkLine(link.name);
  const std::string where = "link '" + link.name + "': <inertial> ";
  if (!std::isfinite(in.mass) || in.mass < 0) {
    std::ostringstream os;
    os << where << "mass " << in.mass << " must be >= 0 (0: a massless frame)";
    Fail(os.str(), line);
  }
  if (in.mass == 0) return out;  // a frame: no mass, its inertia is not read
  Eigen::Matrix3d I_C;
  I_C << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!I_C.allFinite()) Fail(where + "inertia has a non-finite entry", line);
  const Eigen::Isometry3d X_LC = ToIsometry(in.origin);
  out.mass = in.mass;
  out.p_LLcm = X_LC.translation();
  out.I_LLcm = X_LC.linear() * I_C * X_LC.linear().transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I_C);
  const Eigen::Vector3d& m = eig.eigenvalues();
  const double tol = 1e-12 * std::max(m.cwiseAbs().sum(), 1e-300);
  if (m.minCoeff() < -tol) {
    std::ostringstream os;
    os << where << "inertia is not positive semi-definite (principal moments " << m.transpose()
       << ")";
    Fail(os.str(), line);
  }
  if (m(0) + m(1) < m(2) - tol || m(1) + m(2) < m(0) - tol || m(0) + m(2) < m(1) - tol) {
    std::ostringstream os;
    os << where << "principal moments " << m.transpose() << " violate the triangle inequality";
    Fail(os.str(), line);
  }
  return out;
}

RobotDescription RobotDescription::Load(const RobotFile& robot) {
  std::ifstream in(robot.urdf_path, std::ios::binary);
  if (!in) FailAt(robot.urdf_path, std::string("cannot open URDF: ") + std::strerror(errno), 0);
  std::ostringstream ss;
  ss << in.rdbuf();
  return Parse(ss.str(), robot.urdf_path, robot);
}

RobotDescription RobotDescription::Parse(const std::string& xml, const std::string& urdf_label,
                                         const RobotFile& robot) {
  RobotDescription d;
  d.robot_ = robot;
  d.urdf_path_ = urdf_label;
  XmlIndex index(urdf_label);
  index.Read(xml);
  d.link_order_ = index.link_order;
  d.link_line_ = index.link_line;
  d.joint_line_ = index.joint_line;

  CapturingOutputHandler handler;
  console_bridge::useOutputHandler(&handler);
  d.urdf_ = urdf::parseURDF(xml);
  console_bridge::restorePreviousOutputHandler();
  if (!d.urdf_) {
    d.Fail("urdfdom rejected the model: " +
           (handler.first_error.empty() ? std::string("(no message)") : handler.first_error));
  }
  const urdf::ModelInterface& u = *d.urdf_;
  if (!u.getRoot()) d.Fail("no root link");

  // The legs, hip to ankle: revolute joints of the URDF, each the next of a
  // chain whose first joint hangs from the trunk (the root's body).
  auto joint_of = [&](const std::string& name, const Where& where) {
    const urdf::JointConstSharedPtr j = u.getJoint(name);
    if (!j) robot.Fail(where, name, "not a joint of " + urdf_label);
    return j;
  };
  // The link a chain of welded joints hangs from: every joint but the legs'
  // and the driven ones is welded (fixed, or locked).
  auto moves = [&](const std::string& joint) {
    for (const LegSpec& leg : robot.legs) {
      for (const std::string& j : leg.joints) {
        if (j == joint) return true;
      }
    }
    for (const std::string& j : robot.driven) {
      if (j == joint) return true;
    }
    return false;
  };
  auto moving_ancestor = [&](std::string link) {
    for (;;) {
      const urdf::LinkConstSharedPtr l = u.getLink(link);
      if (!l || !l->parent_joint) return link;
      const urdf::Joint& pj = *l->parent_joint;
      if (pj.type != urdf::Joint::FIXED && moves(pj.name)) return link;
      link = pj.parent_link_name;
    }
  };
  for (int f = 0; f < 2; ++f) {
    const LegSpec& leg = robot.legs[f];
    std::string previous_child = u.getRoot()->name;
    for (int k = 0; k < kLegJoints; ++k) {
      const urdf::JointConstSharedPtr j = joint_of(leg.joints[k], leg.where[k]);
      if (j->type != urdf::Joint::REVOLUTE) {
        robot.Fail(leg.where[k], leg.joints[k],
                   std::string("a leg joint must be revolute (it is ") + TypeName(j->type) + ")");
      }
      const std::string from = moving_ancestor(j->parent_link_name);
      if (from != moving_ancestor(previous_child)) {
        robot.Fail(leg.where[k], leg.joints[k],
                   k == 0 ? "the leg does not start at the trunk (its parent link '" +
                                j->parent_link_name + "' moves on a joint of its own)"
                          : "not a chain: its parent link '" + j->parent_link_name +
                                "' is not carried by joint '" + leg.joints[k - 1] + "'");
      }
      previous_child = j->child_link_name;
      d.joints_.push_back(leg.joints[k]);
    }
    const urdf::LinkConstSharedPtr sole = u.getLink(leg.sole.link);
    if (!sole) robot.Fail(leg.sole.where_link, leg.sole.link, "not a link of " + urdf_label);
    if (moving_ancestor(leg.sole.link) != moving_ancestor(previous_child)) {
      robot.Fail(
          leg.sole.where_link, leg.sole.link,
          "the sole's link must be welded to the foot (the child of '" + leg.joints[5] + "')");
    }
  }
  for (std::size_t i = 0; i < robot.driven.size(); ++i) {
    const urdf::JointConstSharedPtr j = joint_of(robot.driven[i], robot.where_driven[i]);
    (void)j;
    robot.Fail(robot.where_driven[i], robot.driven[i],
               "driven upper-body joints are not supported yet (the controller drives the 12 "
               "leg joints): lock it instead");
  }
  for (std::size_t i = 0; i < robot.locked.size(); ++i) {
    const auto& [name, angle] = robot.locked[i];
    const urdf::JointConstSharedPtr j = joint_of(name, robot.where_locked[i]);
    if (j->type != urdf::Joint::REVOLUTE && j->type != urdf::Joint::CONTINUOUS) {
      robot.Fail(robot.where_locked[i], name,
                 std::string("only a revolute or continuous joint can be locked (it is ") +
                     TypeName(j->type) + ")");
    }
    if (j->type == urdf::Joint::REVOLUTE && j->limits &&
        (angle < j->limits->lower || angle > j->limits->upper)) {
      std::ostringstream os;
      os << angle << " rad is outside the joint's URDF limits [" << j->limits->lower << ", "
         << j->limits->upper << "]";
      robot.Fail(robot.where_locked[i], name, os.str());
    }
  }
  if (!u.getLink(robot.push_body)) {
    robot.Fail(robot.where_push_body, robot.push_body, "not a link of " + urdf_label);
  }
  if (robot.imu && !u.getLink(robot.imu->link)) {
    robot.Fail(robot.imu->where_link, robot.imu->link, "not a link of " + urdf_label);
  }

  // Every joint: the driven ones fully checked, every other movable joint
  // welded at its angle in the file, else at 0.
  for (const std::string& jn : index.joint_order) {
    const urdf::JointConstSharedPtr j = u.getJoint(jn);
    if (!j || j->type == urdf::Joint::FIXED) continue;
    const int line = d.JointLine(jn);
    const std::string where = "joint '" + jn + "': ";
    if (d.JointIndex(jn) < 0) {
      if (j->type != urdf::Joint::REVOLUTE && j->type != urdf::Joint::CONTINUOUS) {
        d.Fail(where + "type '" + TypeName(j->type) +
                   "' is not supported (revolute, continuous locked in the robot file, and fixed)",
               line);
      }
      const std::optional<double> angle = robot.LockedAngle(jn);
      if (!angle && j->type == urdf::Joint::REVOLUTE && j->limits &&
          (j->limits->lower > 0 || j->limits->upper < 0)) {
        std::ostringstream os;
        os << where << "not in the robot file's legs, driven or locked, so locked at 0 rad, "
           << "outside its limits [" << j->limits->lower << ", " << j->limits->upper
           << "]: lock it in " << robot.path << " at an angle inside them";
        d.Fail(os.str(), line);
      }
      d.locked_.emplace_back(jn, angle ? *angle : 0.0);
      continue;
    }
    if (!j->limits) d.Fail(where + "missing <limit>", line);
    const urdf::JointLimits& l = *j->limits;
    std::ostringstream os;
    if (!std::isfinite(l.lower) || !std::isfinite(l.upper) || !(l.lower < l.upper)) {
      os << where << "<limit> lower=" << l.lower << " upper=" << l.upper
         << ": needs finite lower < upper";
      d.Fail(os.str(), line);
    }
    if (!std::isfinite(l.effort) || l.effort <= 0) {
      os << where << "<limit> effort=" << l.effort << ": needs a positive effort limit";
      d.Fail(os.str(), line);
    }
    if (!std::isfinite(l.velocity) || l.velocity <= 0) {
      os << where << "<limit> velocity=" << l.velocity << ": needs a positive velocity limit";
      d.Fail(os.str(), line);
    }
    if (j->dynamics && (!std::isfinite(j->dynamics->damping) || j->dynamics->damping < 0 ||
                        !std::isfinite(j->dynamics->friction) || j->dynamics->friction < 0)) {
      d.Fail(where + "<dynamics> damping and friction must be finite and >= 0", line);
    }
  }
  for (const std::string& jn : index.joint_order) {
    const urdf::JointConstSharedPtr j = u.getJoint(jn);
    if (!j) continue;
    const Eigen::Vector3d axis(j->axis.x, j->axis.y, j->axis.z);
    if (j->type != urdf::Joint::FIXED && (!axis.allFinite() || axis.norm() < 1e-9)) {
      d.Fail("joint '" + jn + "': <axis> must be non-zero", d.JointLine(jn));
    }
  }
  for (const std::string& ln : d.link_order_) {
    const urdf::LinkConstSharedPtr l = u.getLink(ln);
    if (l) d.Inertia(*l);
  }
  return d;
}

}  // namespace mbc::models
