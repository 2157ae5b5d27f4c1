#include "mbc/controller/robot_model.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>

namespace mbc {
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

/// Line numbers of <link> and <joint> elements, and the file order of joints.
struct XmlIndex {
  std::map<std::string, int> link_line;
  std::map<std::string, int> joint_line;
  std::vector<std::string> joint_order;
};

class Loader {
 public:
  explicit Loader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void Fail(const std::string& what, int line = 0) const {
    std::ostringstream os;
    os << path_;
    if (line > 0) os << ":" << line;
    os << ": " << what;
    throw ModelError(os.str());
  }
  int LinkLine(const std::string& n) const { return Lookup(index_.link_line, n); }
  int JointLine(const std::string& n) const { return Lookup(index_.joint_line, n); }

  std::string ReadFile() const {
    std::ifstream in(path_, std::ios::binary);
    if (!in) Fail(std::string("cannot open URDF: ") + std::strerror(errno));
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  void IndexXml(const std::string& xml) {
    TiXmlDocument doc;
    doc.Parse(xml.c_str());
    if (doc.Error()) {
      Fail(std::string("XML error: ") + doc.ErrorDesc(), doc.ErrorRow());
    }
    const TiXmlElement* robot = doc.FirstChildElement("robot");
    if (robot == nullptr) Fail("no <robot> element");
    for (const TiXmlElement* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const char* n = e->Attribute("name");
      if (n == nullptr) continue;
      if (std::strcmp(e->Value(), "link") == 0) index_.link_line[n] = e->Row();
      if (std::strcmp(e->Value(), "joint") == 0) {
        index_.joint_line[n] = e->Row();
        index_.joint_order.push_back(n);
        NoteTreeEdge(n, *e);
      }
    }
    CheckTree();
  }

  urdf::ModelInterfaceSharedPtr Parse(const std::string& xml) const {
    CapturingOutputHandler handler;
    console_bridge::useOutputHandler(&handler);
    urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(xml);
    console_bridge::restorePreviousOutputHandler();
    if (!urdf) {
      Fail("urdfdom rejected the model: " +
           (handler.first_error.empty() ? std::string("(no message)") : handler.first_error));
    }
    return urdf;
  }

  const std::string& path() const { return path_; }
  const XmlIndex& index() const { return index_; }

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
      Fail(std::string("joint '") + joint + "': link '" + c + "' is already the child of joint '" +
               it->second.joint + "' (line " + std::to_string(it->second.line) +
               "): a kinematic tree has one parent per link",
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
          Fail("joint '" + up->second.joint + "': link '" + at +
                   "' is its own ancestor (the joints form a loop)",
               up->second.line);
        }
        at = up->second.parent;
      }
    }
  }

  std::map<std::string, Edge> parent_of_;  // child link -> its joint
  static int Lookup(const std::map<std::string, int>& m, const std::string& n) {
    auto it = m.find(n);
    return it == m.end() ? 0 : it->second;
  }
  std::string path_;
  XmlIndex index_;
};

Eigen::Isometry3d ToIsometry(const urdf::Pose& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  X.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return X;
}

struct LinkInertia {
  double mass = 0;
  Eigen::Vector3d p_LLcm = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I_LLcm = Eigen::Matrix3d::Zero();
};

/// Checks one link's <inertial>: finite positive mass, symmetric positive
/// definite inertia whose principal moments satisfy the triangle inequality.
LinkInertia CheckedInertia(const Loader& ld, const urdf::Link& link) {
  LinkInertia out;
  if (!link.inertial) return out;
  const urdf::Inertial& in = *link.inertial;
  const int line = ld.LinkLine(link.name);
  const std::string where = "link '" + link.name + "': <inertial> ";
  if (!std::isfinite(in.mass) || in.mass <= 0) {
    std::ostringstream os;
    os << where << "mass " << in.mass << " must be positive";
    ld.Fail(os.str(), line);
  }
  Eigen::Matrix3d I_C;
  I_C << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!I_C.allFinite()) ld.Fail(where + "inertia has a non-finite entry", line);
  const Eigen::Isometry3d X_LC = ToIsometry(in.origin);
  out.mass = in.mass;
  out.p_LLcm = X_LC.translation();
  out.I_LLcm = X_LC.linear() * I_C * X_LC.linear().transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I_C);
  const Eigen::Vector3d& m = eig.eigenvalues();
  if (m.minCoeff() <= 0) {
    std::ostringstream os;
    os << where << "inertia is not positive definite (principal moments " << m.transpose() << ")";
    ld.Fail(os.str(), line);
  }
  const double tol = 1e-12 * m.sum();
  if (m(0) + m(1) < m(2) - tol || m(1) + m(2) < m(0) - tol || m(0) + m(2) < m(1) - tol) {
    std::ostringstream os;
    os << where << "principal moments " << m.transpose() << " violate the triangle inequality";
    ld.Fail(os.str(), line);
  }
  return out;
}

void CheckJoint(const Loader& ld, const urdf::Joint& j) {
  const int line = ld.JointLine(j.name);
  const std::string where = "joint '" + j.name + "': ";
  if (j.type == urdf::Joint::FIXED) return;
  if (j.type != urdf::Joint::REVOLUTE) {
    static const std::map<int, const char*> kNames = {{urdf::Joint::CONTINUOUS, "continuous"},
                                                      {urdf::Joint::PRISMATIC, "prismatic"},
                                                      {urdf::Joint::FLOATING, "floating"},
                                                      {urdf::Joint::PLANAR, "planar"},
                                                      {urdf::Joint::UNKNOWN, "unknown"}};
    auto it = kNames.find(j.type);
    ld.Fail(where + "type '" + (it == kNames.end() ? "?" : it->second) +
                "' is not supported (only revolute and fixed)",
            line);
  }
  if (!j.limits) ld.Fail(where + "missing <limit>", line);
  const urdf::JointLimits& l = *j.limits;
  std::ostringstream os;
  if (!std::isfinite(l.lower) || !std::isfinite(l.upper) || !(l.lower < l.upper)) {
    os << where << "<limit> lower=" << l.lower << " upper=" << l.upper
       << ": needs finite lower < upper";
    ld.Fail(os.str(), line);
  }
  if (!std::isfinite(l.effort) || l.effort <= 0) {
    os << where << "<limit> effort=" << l.effort << ": needs a positive effort limit";
    ld.Fail(os.str(), line);
  }
  if (!std::isfinite(l.velocity) || l.velocity <= 0) {
    os << where << "<limit> velocity=" << l.velocity << ": needs a positive velocity limit";
    ld.Fail(os.str(), line);
  }
  const Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
  if (!axis.allFinite() || axis.norm() < 1e-9) ld.Fail(where + "<axis> must be non-zero", line);
}

}  // namespace

std::string RobotModel::DefaultUrdfPath() { return std::string(MBC_MODELS_DIR) + "/biped.urdf"; }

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

RobotModel RobotModel::Load(const std::string& urdf_path) {
  return Parse(Loader(urdf_path).ReadFile(), urdf_path);
}

RobotModel RobotModel::Parse(const std::string& xml, const std::string& urdf_path) {
  Loader ld(urdf_path);
  ld.IndexXml(xml);
  const urdf::ModelInterfaceSharedPtr urdf = ld.Parse(xml);

  RobotModel model;
  model.urdf_path_ = urdf_path;
  model.robot_name_ = urdf->getName();

  // Joints: check every one, and number the revolute ones in file order.
  std::map<std::string, int> joint_index;
  for (const std::string& jn : ld.index().joint_order) {
    const urdf::JointConstSharedPtr j = urdf->getJoint(jn);
    if (!j) continue;
    CheckJoint(ld, *j);
    if (j->type != urdf::Joint::REVOLUTE) continue;
    const int k = static_cast<int>(joint_index.size());
    if (k >= kNumJoints) {
      ld.Fail("joint '" + jn + "': more than " + std::to_string(kNumJoints) +
                  " revolute joints (the controller drives exactly 12 leg joints)",
              ld.JointLine(jn));
    }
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
      if (!std::isfinite(mj.damping) || mj.damping < 0 || !std::isfinite(mj.friction) ||
          mj.friction < 0) {
        ld.Fail("joint '" + jn + "': <dynamics> damping and friction must be finite and >= 0",
                ld.JointLine(jn));
      }
    }
  }
  if (static_cast<int>(joint_index.size()) != kNumJoints) {
    ld.Fail("found " + std::to_string(joint_index.size()) + " revolute joints, need " +
            std::to_string(kNumJoints));
  }

  // Bodies in depth-first order from the root; fixed-joint children are
  // welded into their parent's body as frames.
  const urdf::LinkConstSharedPtr root = urdf->getRoot();
  if (!root) ld.Fail("no root link");
  std::vector<LinkInertia> lumped_parts;
  std::function<void(const urdf::Link&, int, const Eigen::Isometry3d&)> visit =
      [&](const urdf::Link& link, int body, const Eigen::Isometry3d& X_BL) {
        model.frames_.push_back({link.name, body, X_BL});
        const LinkInertia li = CheckedInertia(ld, link);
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
          if (j->type == urdf::Joint::FIXED) {
            visit(*child, body, X_BL * X_LJ);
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

  // Feet, by the naming convention of docs/model.md.
  const char* kAnkle[2] = {"l_foot", "r_foot"};
  const char* kSole[2] = {"l_sole", "r_sole"};
  for (Foot f : kFeet) {
    ModelFoot& mf = model.feet_[index(f)];
    mf.ankle_frame = kAnkle[index(f)];
    mf.sole_frame = kSole[index(f)];
    const int ia = model.FindFrame(mf.ankle_frame);
    const int is = model.FindFrame(mf.sole_frame);
    if (ia < 0) ld.Fail(std::string("missing ankle frame link '") + mf.ankle_frame + "'");
    if (is < 0) ld.Fail(std::string("missing sole frame link '") + mf.sole_frame + "'");
    const ModelFrame& A = model.frames_[ia];
    const ModelFrame& S = model.frames_[is];
    if (A.body != S.body) {
      ld.Fail(
          "link '" + S.name + "': sole frame must be welded to its ankle frame '" + A.name + "'",
          ld.LinkLine(S.name));
    }
    mf.body = A.body;
    mf.X_BA = A.X_BF;
    mf.X_BS = S.X_BF;
    mf.X_AS = A.X_BF.inverse() * S.X_BF;
    if (!mf.X_AS.linear().isIdentity(1e-9)) {
      ld.Fail("link '" + S.name + "': sole frame axes must be parallel to the ankle frame's",
              ld.LinkLine(S.name));
    }
    const urdf::LinkConstSharedPtr sole = urdf->getLink(S.name);
    const urdf::Box* box = nullptr;
    if (sole->collision && sole->collision->geometry &&
        sole->collision->geometry->type == urdf::Geometry::BOX) {
      box = static_cast<const urdf::Box*>(sole->collision->geometry.get());
    }
    if (box == nullptr) {
      ld.Fail("link '" + S.name + "': sole link needs a <collision> <box> giving the sole size",
              ld.LinkLine(S.name));
    }
    mf.sole_length = box->dim.x;
    mf.sole_width = box->dim.y;
    if (!(mf.sole_length > 0) || !(mf.sole_width > 0)) {
      ld.Fail("link '" + S.name + "': sole box must have positive length and width",
              ld.LinkLine(S.name));
    }
  }
  return model;
}

}  // namespace mbc
