#include "mbc/simulator/simulator.h"

#include <urdf_parser/urdf_parser.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "mbc/models/robot_description.h"
#include "mbc/models/robot_file.h"
#include "mbc/simulator/world.h"

namespace mbc {
namespace sim {

using SimTK::MobilizedBody;
using SimTK::Rotation;
using SimTK::SpatialVec;
using SimTK::State;
using SimTK::Transform;
using SimTK::Vec3;

namespace {

static_assert(kSensorJoints == kNumJoints, "one encoder per joint");

constexpr double kGravity = 9.81;
constexpr double kContactFlagForce = 1.0;  // [N] normal force above which a foot "touches"
constexpr double kTimeEps = 1e-12;
// Joint stops: the stop's torque reaches the joint's effort limit this far
// past the limit [rad]; the dissipation coefficient d of k x (1 + d q') [s/rad].
constexpr double kStopTravel_rad = 0.05;
constexpr double kStopDissipation_s_per_rad = 1.0;

Transform ToTransform(const urdf::Pose& pose) {
  const SimTK::Quaternion quat(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  return Transform(Rotation(quat), Vec3(pose.position.x, pose.position.y, pose.position.z));
}

Vec3 RotationVector(const Rotation& R) {
  const SimTK::Vec4 aa = R.convertRotationToAngleAxis();
  return aa[0] * Vec3(aa[1], aa[2], aa[3]);
}

// Link data gathered from the URDF.
struct LinkInfo {
  std::string name;
  int body = -1;   // lumped Simbody body index
  Transform X_BL;  // link frame in its body's frame
};

// A movable body: the floating base or the child of a revolute joint.
struct BodyInfo {
  std::string name;
  int parent = -1;
  Transform X_PJ;  // joint frame in the parent body's frame
  Vec3 axis_J{0, 0, 1};
  double damping = 0.0;
  double effort = 0.0;
  double lower = -SimTK::Infinity, upper = SimTK::Infinity;  // URDF <limit> [rad]
  double mass = 0.0;
  Vec3 first_moment{0};            // sum m c, body frame
  SimTK::Mat33 inertia_origin{0};  // about the body origin, body frame
};

// A collision shape in its body's frame: a box of half sizes `half`, or a
// cylinder along z of radius half[0] and half length half[2].
struct Shape {
  int body = -1;
  Transform X_BG;
  bool box = true;
  Vec3 half{0};

  bool Contains(const Vec3& p_B) const {
    const Vec3 p = ~X_BG * p_B;
    if (std::abs(p[2]) > half[2]) return false;
    if (box) return std::abs(p[0]) <= half[0] && std::abs(p[1]) <= half[1];
    return p[0] * p[0] + p[1] * p[1] <= half[0] * half[0];
  }
};

// Joint torques and pushes held constant over one integration interval.
class ActuationForce : public SimTK::Force::Custom::Implementation {
 public:
  struct ActivePush {
    SimTK::MobilizedBodyIndex body;
    Vec3 station;
    Vec3 force;
  };

  explicit ActuationForce(const SimTK::SimbodyMatterSubsystem& matter) : matter_(matter) {}

  void calcForce(const State& state, SimTK::Vector_<SpatialVec>& body_forces, SimTK::Vector_<Vec3>&,
                 SimTK::Vector& mobility_forces) const override {
    for (int i = 0; i < kNumJoints; ++i) {
      if (joints_[i] == nullptr) continue;
      joints_[i]->applyOneMobilityForce(state, 0, tau_[i], mobility_forces);
    }
    for (int i = 0; i < num_active_; ++i) {
      matter_.getMobilizedBody(active_[i].body)
          .applyForceToBodyPoint(state, active_[i].station, active_[i].force, body_forces);
    }
  }
  SimTK::Real calcPotentialEnergy(const State&) const override { return 0.0; }

  std::array<const MobilizedBody*, kNumJoints> joints_{};  // the matter subsystem's handles
  std::array<double, kNumJoints> tau_{};
  std::array<ActivePush, kMaxActivePushes> active_;
  int num_active_ = 0;

 private:
  const SimTK::SimbodyMatterSubsystem& matter_;
};

}  // namespace

bool ParseIntegratorKind(const std::string& text, IntegratorKind* kind) {
  if (text == "cpodes") {
    *kind = IntegratorKind::kCPodes;
  } else if (text == "semi-explicit-euler2") {
    *kind = IntegratorKind::kSemiExplicitEuler2;
  } else if (text == "rk-merson") {
    *kind = IntegratorKind::kRungeKuttaMerson;
  } else if (text == "rk3") {
    *kind = IntegratorKind::kRungeKutta3;
  } else {
    return false;
  }
  return true;
}

const char* ToString(IntegratorKind kind) {
  switch (kind) {
    case IntegratorKind::kCPodes:
      return "cpodes";
    case IntegratorKind::kSemiExplicitEuler2:
      return "semi-explicit-euler2";
    case IntegratorKind::kRungeKuttaMerson:
      return "rk-merson";
    case IntegratorKind::kRungeKutta3:
      return "rk3";
  }
  return "cpodes";
}

SimConfig ConfigFromScenario(const Scenario& scenario) {
  SimConfig config;
  config.control_period_s = scenario.control_period_s;
  config.stance = scenario.stance;
  config.plates = scenario.plates;
  config.initial = scenario.initial;
  config.robot_file = scenario.robot;
  return config;
}

struct Simulator::Impl {
  SimConfig config;
  std::vector<LinkInfo> links;   // URDF document order
  std::vector<BodyInfo> bodies;  // 0 = base, then one per joint in model order
  std::vector<std::string> body_names;
  std::vector<std::string> link_names;
  std::vector<std::string> joint_names;
  std::array<double, kNumJoints> effort{};
  std::array<int, 2> sole_link{{-1, -1}};
  std::array<Transform, 2> X_BS;  // sole frame in its body frame
  std::array<Vec3, 2> sole_half;  // half the sole rectangle's length and width (z 0)
  std::string push_body;          // the robot file's: pushes that name no body
  std::array<int, 2> sole_body{{-1, -1}};
  int imu_body = 0;
  Transform X_BI;             // IMU frame in its body's frame
  std::vector<Shape> shapes;  // every collision shape, in body order

  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  std::vector<MobilizedBody> mobods;  // per body
  std::array<MobilizedBody, 2> plates;
  PointContactForce* contact = nullptr;  // owned by the Force::Custom handle
  ActuationForce* actuation = nullptr;   // owned by the Force::Custom handle
  std::unique_ptr<SimTK::Integrator> integ;
  std::unique_ptr<SimTK::Visualizer> viz;
  mutable std::vector<ContactSample> samples;

  std::array<Push, kMaxActivePushes> pending;
  int num_pending = 0;
  long steps = 0;
  bool failed = false;
  double t0 = 0.0;
  double trunk_height0 = 0.0;
  std::array<Vec3, 2> sole_p_P0;  // sole origin in its plate frame at start
  double next_viz_time = 0.0;

  void LoadRobot(const models::RobotDescription& description);
  void PlaceImu(const std::string& urdf_path);
  void SolveInitialPosture(State* state) const;
  void MoveWithSupports(State* state) const;
  // Per body, the mass properties read from the State once (Stage::Instance).
  struct BodyMass {
    double mass = 0.0;
    Vec3 com_B{0};          // mass centre, body frame (BodyInfo's first_moment / mass)
    Vec3 mass_center_B{0};  // Simbody's
    SimTK::Mat33 I_c_B{0};  // central inertia, body frame
  };
  std::vector<BodyMass> body_mass;
  void ReadMassProperties(const State& s);
  Vec3 RobotCom(const State& s, Vec3* v_com) const;
  // Momentum about `com` (RobotCom(s)) and, when energy is not null, energy.
  void RobotMomentum(const State& s, const Vec3& com, double h[6], double* energy) const;
  const State& S() const { return integ->getState(); }
  // realize() that reports failure (a diverged state) instead of throwing.
  bool Realize(const State& s, SimTK::Stage stage) const {
    try {
      system.realize(s, stage);
      return true;
    } catch (const std::exception&) {
      return false;
    }
  }
  void ApplyInputs(double t);
  void SelectPushes(double t);
  bool PlaceAtRobotCom(Push* p) const;
};

void Simulator::Impl::LoadRobot(const models::RobotDescription& d) {
  const urdf::ModelInterface& model = d.urdf();
  const std::string& path = d.urdf_path();
  link_names = d.links();
  const std::string root = model.getRoot()->name;

  // Bodies: the root, then the child of each joint that moves, in model order.
  std::map<std::string, int> body_of_link;
  BodyInfo base;
  base.name = root;
  bodies.push_back(base);
  body_of_link[root] = 0;
  for (const std::string& jn : d.joints()) {
    const urdf::JointConstSharedPtr j = model.getJoint(jn);
    BodyInfo b;
    b.name = j->child_link_name;
    b.X_PJ = ToTransform(j->parent_to_joint_origin_transform);
    b.axis_J = Vec3(j->axis.x, j->axis.y, j->axis.z).normalize();
    b.damping = j->dynamics ? j->dynamics->damping : 0.0;
    b.effort = j->limits ? j->limits->effort : 0.0;
    if (j->limits && j->limits->lower < j->limits->upper) {
      b.lower = j->limits->lower;
      b.upper = j->limits->upper;
    }
    body_of_link[b.name] = static_cast<int>(bodies.size());
    joint_names.push_back(jn);
    bodies.push_back(b);
  }
  if (static_cast<int>(joint_names.size()) != kNumJoints) {
    throw std::runtime_error(path + ": the robot file drives " +
                             std::to_string(joint_names.size()) + " joints, the simulator " +
                             std::to_string(kNumJoints));
  }
  for (int i = 0; i < kNumJoints; ++i) effort[i] = bodies[i + 1].effort;

  // Every link: its body and its pose in that body, walking up the welded
  // joints (fixed, or locked at their angle by the robot file).
  for (const std::string& ln : link_names) {
    LinkInfo li;
    li.name = ln;
    Transform X_BL;
    std::string cur = ln;
    while (body_of_link.count(cur) == 0) {
      const urdf::LinkConstSharedPtr l = model.getLink(cur);
      const urdf::JointSharedPtr pj = l->parent_joint;
      Transform X_PC = ToTransform(pj->parent_to_joint_origin_transform);
      if (pj->type != urdf::Joint::FIXED) {
        const Vec3 axis = Vec3(pj->axis.x, pj->axis.y, pj->axis.z).normalize();
        X_PC = X_PC * Transform(Rotation(*d.WeldAngle(*pj), SimTK::UnitVec3(axis)));
      }
      X_BL = X_PC * X_BL;
      cur = pj->parent_link_name;
    }
    li.body = body_of_link[cur];
    li.X_BL = X_BL;
    links.push_back(li);
  }
  // Parents of the movable bodies, joint frames expressed in the parent body.
  for (std::size_t b = 1; b < bodies.size(); ++b) {
    const urdf::JointConstSharedPtr j = model.getJoint(joint_names[b - 1]);
    int pl = -1;
    for (std::size_t i = 0; i < links.size(); ++i) {
      if (links[i].name == j->parent_link_name) pl = static_cast<int>(i);
    }
    bodies[b].parent = links[pl].body;
    bodies[b].X_PJ = links[pl].X_BL * bodies[b].X_PJ;
    if (bodies[b].parent >= static_cast<int>(b)) {
      throw std::runtime_error(path + ": joints are not in topological order");
    }
  }
  // Lumped mass properties.
  for (const LinkInfo& li : links) {
    const urdf::LinkConstSharedPtr l = model.getLink(li.name);
    if (!l->inertial) continue;
    const urdf::Inertial& in_l = *l->inertial;
    const Transform X_BI = li.X_BL * ToTransform(in_l.origin);
    SimTK::Mat33 I_c(in_l.ixx, in_l.ixy, in_l.ixz, in_l.ixy, in_l.iyy, in_l.iyz, in_l.ixz, in_l.iyz,
                     in_l.izz);
    const SimTK::Mat33 R = X_BI.R().asMat33();
    const Vec3& c = X_BI.p();
    const SimTK::Mat33 shift =
        in_l.mass * (SimTK::dot(c, c) * SimTK::Mat33(1) -
                     SimTK::Mat33(c[0] * c[0], c[0] * c[1], c[0] * c[2], c[1] * c[0], c[1] * c[1],
                                  c[1] * c[2], c[2] * c[0], c[2] * c[1], c[2] * c[2]));
    BodyInfo& b = bodies[li.body];
    b.mass += in_l.mass;
    b.first_moment += in_l.mass * c;
    b.inertia_origin += R * I_c * ~R + shift;
  }
  for (const BodyInfo& b : bodies) {
    if (!(b.mass > 0.0)) throw std::runtime_error(path + ": body " + b.name + " has no mass");
    body_names.push_back(b.name);
  }
  push_body = d.robot().push_body;
  // Soles: the robot file's rectangles, in their links' frames.
  for (int f = 0; f < 2; ++f) {
    const models::SoleSpec& sole = d.robot().legs[f].sole;
    for (std::size_t i = 0; i < links.size(); ++i) {
      if (links[i].name == sole.link) sole_link[f] = static_cast<int>(i);
    }
    sole_body[f] = links[sole_link[f]].body;
    const Eigen::Quaterniond q(sole.X_LS.linear());
    const Eigen::Vector3d& p = sole.X_LS.translation();
    X_BS[f] =
        links[sole_link[f]].X_BL *
        Transform(Rotation(SimTK::Quaternion(q.w(), q.x(), q.y(), q.z())), Vec3(p[0], p[1], p[2]));
    sole_half[f] = Vec3(0.5 * sole.length, 0.5 * sole.width, 0.0);
  }

  // Contact points: each sole rectangle's corners (at its link, in URDF
  // order); the corners of every collision shape off the feet (boxes;
  // cylinders as 8 points on their end circles). Meshes and spheres are not
  // contact geometry; shapes on a foot are drawn, the sole stands for them.
  std::vector<ContactPoint> points;
  std::vector<std::vector<std::pair<Transform, SimTK::DecorativeGeometry>>> decorations(
      bodies.size());
  for (std::size_t i = 0; i < links.size(); ++i) {
    const urdf::LinkConstSharedPtr l = model.getLink(links[i].name);
    const int foot = (static_cast<int>(i) == sole_link[0])   ? 0
                     : (static_cast<int>(i) == sole_link[1]) ? 1
                                                             : -1;
    if (foot >= 0) {
      for (int sx = -1; sx <= 1; sx += 2) {
        for (int sy = -1; sy <= 1; sy += 2) {
          ContactPoint p;
          p.body = SimTK::MobilizedBodyIndex(links[i].body);  // fixed up in Build()
          p.station = X_BS[foot] * Vec3(sx * sole_half[foot][0], sy * sole_half[foot][1], 0.0);
          p.own_plane = foot + 1;
          p.link = static_cast<int>(i);
          p.foot = foot;
          points.push_back(p);
        }
      }
    }
    const bool on_foot = links[i].body == sole_body[0] || links[i].body == sole_body[1];
    for (const urdf::CollisionSharedPtr& col : l->collision_array) {
      if (!col->geometry) continue;
      const Transform X_BG = links[i].X_BL * ToTransform(col->origin);
      std::vector<Vec3> corners_G;
      if (col->geometry->type == urdf::Geometry::BOX) {
        const auto box = std::dynamic_pointer_cast<urdf::Box>(col->geometry);
        const Vec3 h(0.5 * box->dim.x, 0.5 * box->dim.y, 0.5 * box->dim.z);
        decorations[links[i].body].push_back({X_BG, SimTK::DecorativeBrick(h)});
        shapes.push_back({links[i].body, X_BG, true, h});
        for (int sz = -1; sz <= 1; sz += 2) {
          for (int sx = -1; sx <= 1; sx += 2)
            for (int sy = -1; sy <= 1; sy += 2)
              corners_G.push_back(Vec3(sx * h[0], sy * h[1], sz * h[2]));
        }
      } else if (col->geometry->type == urdf::Geometry::CYLINDER) {
        const auto cyl = std::dynamic_pointer_cast<urdf::Cylinder>(col->geometry);
        const double r = cyl->radius;
        const double hl = 0.5 * cyl->length;
        shapes.push_back({links[i].body, X_BG, false, Vec3(r, r, hl)});
        // DecorativeCylinder's axis is y; the URDF cylinder's is z.
        decorations[links[i].body].push_back(
            {X_BG * Transform(Rotation(SimTK::Pi / 2, SimTK::XAxis)),
             SimTK::DecorativeCylinder(r, hl)});
        for (int sz = -1; sz <= 1; sz += 2) {
          corners_G.push_back(Vec3(r, 0, sz * hl));
          corners_G.push_back(Vec3(-r, 0, sz * hl));
          corners_G.push_back(Vec3(0, r, sz * hl));
          corners_G.push_back(Vec3(0, -r, sz * hl));
        }
      }
      if (on_foot) continue;
      for (const Vec3& c : corners_G) {
        ContactPoint p;
        p.body = SimTK::MobilizedBodyIndex(links[i].body);  // fixed up in Build()
        p.station = X_BG * c;
        p.own_plane = -1;
        p.link = static_cast<int>(i);
        p.foot = -1;
        points.push_back(p);
      }
    }
  }

  std::stable_sort(shapes.begin(), shapes.end(),
                   [](const Shape& a, const Shape& b) { return a.body < b.body; });

  // Build the multibody tree.
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    const BodyInfo& bi = bodies[b];
    const Vec3 com = bi.first_moment / bi.mass;
    SimTK::Body::Rigid body(SimTK::MassProperties(bi.mass, com, SimTK::Inertia(bi.inertia_origin)));
    for (auto& deco : decorations[b]) {
      body.addDecoration(deco.first,
                         deco.second.setColor(b == 0 ? Vec3(0.8, 0.7, 0.5) : Vec3(0.6, 0.6, 0.6)));
    }
    if (b == 0) {
      mobods.push_back(MobilizedBody::Free(matter.updGround(), Transform(), body, Transform()));
    } else {
      // Pin rotates about z of its frames: align z with the URDF axis.
      const Rotation R_JF(SimTK::UnitVec3(bi.axis_J), SimTK::ZAxis);
      MobilizedBody& parent = mobods[bi.parent];
      mobods.push_back(
          MobilizedBody::Pin(parent, bi.X_PJ * Transform(R_JF), body, Transform(R_JF)));
    }
  }
  for (ContactPoint& p : points) p.body = mobods[p.body].getMobilizedBodyIndex();

  // Plates: frame origin at each sole's nominal position (zero configuration).
  std::vector<ContactPlane> planes;
  ContactPlane ground;
  ground.body = SimTK::GroundIndex;
  ground.friction = config.contact_params.ground_friction;
  planes.push_back(ground);
  {
    // Nominal sole positions from the zero configuration.
    std::vector<Transform> X_W_body(bodies.size());
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      const BodyInfo& bi = bodies[b];
      X_W_body[b] = (b == 0) ? Transform() : X_W_body[bi.parent] * bi.X_PJ;
    }
    for (int f = 0; f < 2; ++f) {
      // The centre of the plate's motion is under the nominal sole, so the
      // feet swing about the robot's nominal stance; each foot starts at the
      // plate's origin wherever the phase puts it at t = 0.
      const Vec3 p_nominal = (X_W_body[sole_body[f]] * X_BS[f]).p();
      const Vec3 p_W0(p_nominal[0], p_nominal[1], 0.0);
      plates[f] = AddSupportPlate(&matter, config.plates[f], p_W0, config.contact_params);
      ContactPlane plane;
      plane.body = plates[f].getMobilizedBodyIndex();
      plane.finite = true;
      plane.half_length = config.contact_params.plate_half_length;
      plane.half_width = config.contact_params.plate_half_width;
      plane.friction = config.plates[f].friction;
      planes.push_back(plane);
    }
  }
  if (config.gravity) SimTK::Force::UniformGravity(forces, matter, Vec3(0, 0, -kGravity));
  if (config.joint_damping) {
    for (int i = 0; i < kNumJoints; ++i) {
      if (bodies[i + 1].damping > 0.0) {
        SimTK::Force::MobilityLinearDamper(forces, mobods[i + 1], 0, bodies[i + 1].damping);
      }
    }
  }
  if (config.joint_stops) {
    // A compliant stop at each URDF position limit (Hunt-Crossley-like: no
    // force inside the limits, k x (1 + d q') past one, never pulling): k
    // holds the joint's own effort limit kStopTravel past it.
    for (int i = 0; i < kNumJoints; ++i) {
      const BodyInfo& b = bodies[i + 1];
      if (!std::isfinite(b.lower) || b.effort <= 0.0) continue;
      SimTK::Force::MobilityLinearStop(forces, mobods[i + 1], SimTK::MobilizerQIndex(0),
                                       b.effort / kStopTravel_rad, kStopDissipation_s_per_rad,
                                       b.lower, b.upper);
    }
  }
  actuation = new ActuationForce(matter);
  for (int i = 0; i < kNumJoints; ++i)
    actuation->joints_[i] = &matter.getMobilizedBody(mobods[i + 1].getMobilizedBodyIndex());
  // Simbody's force elements are handles: constructing one adds it to the
  // subsystem, which owns it (and the implementation passed in); the
  // temporary handle is not needed.
  SimTK::Force::Custom(forces, actuation);  // NOLINT(bugprone-unused-raii)
  if (config.contact) {
    contact = new PointContactForce(matter, config.contact_params, planes, points);
    SimTK::Force::Custom(forces, contact);  // NOLINT(bugprone-unused-raii)
    samples.resize(points.size() * 3);
  }
  matter.setShowDefaultGeometry(false);
}

// The IMU frame of config.sensors on its link's body: X_BI = X_BL X_LI,
// X_LI from xyz and URDF rpy (R = Rz(yaw) Ry(pitch) Rx(roll)).
void Simulator::Impl::PlaceImu(const std::string& urdf_path) {
  const SensorConfig& c = config.sensors;
  const LinkInfo* link = nullptr;
  for (const LinkInfo& l : links) {
    if (l.name == c.imu_link) link = &l;
  }
  if (link == nullptr) {
    throw std::runtime_error((c.file.empty() ? std::string("sensors") : c.file) +
                             ": imu.link: " + c.imu_link + ": not a link of " + urdf_path);
  }
  const Rotation R_LI = Rotation(c.imu_rpy[2], SimTK::ZAxis) *
                        Rotation(c.imu_rpy[1], SimTK::YAxis) * Rotation(c.imu_rpy[0], SimTK::XAxis);
  imu_body = link->body;
  X_BI = link->X_BL * Transform(R_LI, Vec3(c.imu_xyz[0], c.imu_xyz[1], c.imu_xyz[2]));
}

void Simulator::Impl::ReadMassProperties(const State& s) {
  body_mass.resize(mobods.size());
  for (std::size_t b = 0; b < mobods.size(); ++b) {
    const SimTK::MassProperties& mp = mobods[b].getBodyMassProperties(s);
    BodyMass& bm = body_mass[b];
    bm.mass = mp.getMass();
    bm.com_B = bodies[b].first_moment / bodies[b].mass;
    bm.mass_center_B = mp.getMassCenter();
    bm.I_c_B = mp.calcCentralInertia().toMat33();
  }
}

// Station positions and velocities as MobilizedBody's findStation*InGround
// compute them, from one read of the body's pose and velocity.
Vec3 Simulator::Impl::RobotCom(const State& s, Vec3* v_com) const {
  double m = 0.0;
  Vec3 c(0), v(0);
  for (std::size_t b = 0; b < mobods.size(); ++b) {
    const double mb = bodies[b].mass;
    const Vec3& com_B = body_mass[b].com_B;
    const Transform& X = mobods[b].getBodyTransform(s);
    c += mb * (X * com_B);
    if (v_com != nullptr) {
      const SpatialVec& V = mobods[b].getBodyVelocity(s);
      v += mb * (V[1] + V[0] % (X.R() * com_B));
    }
    m += mb;
  }
  if (v_com != nullptr) *v_com = v / m;
  return c / m;
}

void Simulator::Impl::RobotMomentum(const State& s, const Vec3& com, double h[6],
                                    double* energy) const {
  Vec3 k(0), l(0);
  double kinetic = 0.0, potential = 0.0;
  const double g = config.gravity ? kGravity : 0.0;
  for (std::size_t b = 0; b < mobods.size(); ++b) {
    const BodyMass& bm = body_mass[b];
    const Transform& X = mobods[b].getBodyTransform(s);
    const SpatialVec& V = mobods[b].getBodyVelocity(s);
    const Vec3 p = X * bm.mass_center_B;
    const Vec3 v = V[1] + V[0] % (X.R() * bm.mass_center_B);
    const Vec3& w = V[0];
    const Rotation& R = X.R();
    const SimTK::Mat33 I_W = R.asMat33() * bm.I_c_B * ~R.asMat33();
    const Vec3 Iw = I_W * w;
    k += Iw + bm.mass * SimTK::cross(p - com, v);
    l += bm.mass * v;
    kinetic += 0.5 * bm.mass * v.normSqr() + 0.5 * SimTK::dot(w, Iw);
    potential += bm.mass * g * p[2];
  }
  for (int i = 0; i < 3; ++i) {
    h[i] = k[i];
    h[3 + i] = l[i];
  }
  if (energy != nullptr) *energy = kinetic + potential;
}

// Damped least squares on the Simbody model: loaded soles flat on their
// plates, the lifted sole `clearance` above its plate, CoM over the support,
// trunk upright, loaded knees at the nominal bend.
void Simulator::Impl::SolveInitialPosture(State* state) const {
  system.realize(*state, SimTK::Stage::Position);
  std::array<Transform, 2> X_WS_target;
  std::array<bool, 2> loaded{{config.stance != Stance::kRight, config.stance != Stance::kLeft}};
  for (int f = 0; f < 2; ++f) {
    // The sole centre on the plate's origin (the plate's centre at t = 0).
    const Transform& X_WP = plates[f].getBodyTransform(*state);
    Vec3 p = X_WP.p();
    if (!loaded[f]) p += config.lifted_foot_clearance_m * X_WP.z();
    X_WS_target[f] = Transform(X_WP.R(), p);
  }
  Vec3 support(0);
  int nloaded = 0;
  for (int f = 0; f < 2; ++f) {
    if (loaded[f]) {
      support += X_WS_target[f].p();
      ++nloaded;
    }
  }
  support /= nloaded;
  // Bodies moved by the leg joints (model order: six per leg, hip to ankle):
  // the knee is the fourth; the hip and ankle pitch joints are those of the
  // hip's three and the ankle's two whose axes, in the zero pose, are nearest
  // the trunk's y axis (pitch_sign: +1 when along +y).
  std::vector<Rotation> R_0B(bodies.size());  // body axes in the base's, zero pose
  for (std::size_t b = 1; b < bodies.size(); ++b)
    R_0B[b] = R_0B[bodies[b].parent] * bodies[b].X_PJ.R();
  auto pitch_joint = [&](int f, int first, int count, double* sign) {
    int best = -1;
    double best_dot = 0.0;
    for (int k = first; k < first + count; ++k) {
      const int b = 1 + 6 * f + k;
      const double dot = (R_0B[b] * bodies[b].axis_J)[1];
      if (best < 0 || std::abs(dot) > std::abs(best_dot)) {
        best = b;
        best_dot = dot;
      }
    }
    *sign = best_dot < 0 ? -1.0 : 1.0;
    return best;
  };
  const int knees[2] = {1 + 3, 1 + 6 + 3};
  std::array<double, 2> knee_weight{
      {loaded[0] ? 1.0 / nloaded : 0.0, loaded[1] ? 1.0 / nloaded : 0.0}};
  if (nloaded == 2) {
    const double dz = X_WS_target[0].p()[2] - X_WS_target[1].p()[2];
    if (std::abs(dz) > 1e-6)
      knee_weight = dz < 0 ? std::array<double, 2>{{1.0, 0.0}} : std::array<double, 2>{{0.0, 1.0}};
  }

  auto residual = [&](const State& s, Eigen::Matrix<double, 18, 1>* r) {
    system.realize(s, SimTK::Stage::Position);
    int row = 0;
    for (int f = 0; f < 2; ++f) {
      const Transform X_WS = mobods[sole_body[f]].getBodyTransform(s) * X_BS[f];
      const Vec3 dp = X_WS_target[f].p() - X_WS.p();
      const Vec3 dr = RotationVector(X_WS_target[f].R() * ~X_WS.R());
      for (int i = 0; i < 3; ++i) (*r)[row++] = dp[i];
      for (int i = 0; i < 3; ++i) (*r)[row++] = dr[i];
    }
    const Vec3 com = RobotCom(s, nullptr);
    (*r)[row++] = support[0] - com[0];
    (*r)[row++] = support[1] - com[1];
    const Vec3 dr = RotationVector(~mobods[0].getBodyRotation(s));
    for (int i = 0; i < 3; ++i) (*r)[row++] = dr[i];
    // The leg of the lower loaded sole bends its knee by initial_knee_rad (both
    // legs on average when the soles are level); a sole standing higher
    // (inclined plates part the feet's heights) bends its knee more.
    double knee = 0.0;
    for (int f = 0; f < 2; ++f) {
      if (knee_weight[f] > 0) knee += knee_weight[f] * mobods[knees[f]].getOneQ(s, 0);
    }
    (*r)[row++] = config.initial_knee_rad - knee;
  };
  auto apply = [&](const Eigen::Matrix<double, 18, 1>& dx, State* s) {
    system.realize(*s, SimTK::Stage::Position);
    const Transform X = mobods[0].getMobilizerTransform(*s);
    const Vec3 dth(dx[3], dx[4], dx[5]);
    const double angle = dth.norm();
    const Rotation dR = angle > 0 ? Rotation(angle, SimTK::UnitVec3(dth)) : Rotation();
    mobods[0].setQToFitTransform(*s, Transform(dR * X.R(), X.p() + Vec3(dx[0], dx[1], dx[2])));
    for (int i = 0; i < kNumJoints; ++i) {
      mobods[i + 1].setOneQ(*s, 0, mobods[i + 1].getOneQ(*s, 0) + dx[6 + i]);
    }
  };

  // Initial guess: legs bent, trunk above the support.
  for (int f = 0; f < 2; ++f) {
    double hip_sign = 1.0, ankle_sign = 1.0;
    const int hip = pitch_joint(f, 0, 3, &hip_sign);
    const int ankle = pitch_joint(f, 4, 2, &ankle_sign);
    mobods[hip].setOneQ(*state, 0, hip_sign * (-0.5 * config.initial_knee_rad));
    mobods[knees[f]].setOneQ(*state, 0, config.initial_knee_rad);
    mobods[ankle].setOneQ(*state, 0, ankle_sign * (-0.5 * config.initial_knee_rad));
  }
  mobods[0].setQToFitTransform(*state, Transform(Vec3(0, 0, support[2] + 0.9)));

  Eigen::Matrix<double, 18, 1> r, r2, dx;
  Eigen::Matrix<double, 18, 18> J;
  double norm = 0.0;
  for (int iter = 0; iter < 100; ++iter) {
    residual(*state, &r);
    norm = r.norm();
    if (norm < 1e-12) break;
    const double h = 1e-7;
    for (int c = 0; c < 18; ++c) {
      State probe = *state;
      Eigen::Matrix<double, 18, 1> e = Eigen::Matrix<double, 18, 1>::Zero();
      e[c] = h;
      apply(e, &probe);
      residual(probe, &r2);
      J.col(c) = (r2 - r) / h;
    }
    // r(x + dx) ~ r + J dx = 0, damped.
    const double lambda = 1e-8;
    dx = -(J.transpose() * J + lambda * Eigen::Matrix<double, 18, 18>::Identity())
              .ldlt()
              .solve(J.transpose() * r);
    const double step_max = 0.2;
    if (dx.norm() > step_max) dx *= step_max / dx.norm();
    apply(dx, state);
  }
  residual(*state, &r);
  if (!(r.norm() < 1e-8)) {
    std::ostringstream os;
    os << "initial posture: inverse kinematics did not converge (residual " << r.norm() << ")";
    throw std::runtime_error(os.str());
  }
}

// Sets the robot's velocities at the state's time so that each sole frame
// moves with its plate (as if fixed to it), and the robot's momentum is the
// one the controller asks for: no angular momentum about the CoM, the CoM
// moving with the mean velocity of the loaded soles. 12 + 6 linear equations
// in the 18 velocities, each column found by setting that one velocity.
void Simulator::Impl::MoveWithSupports(State* state) const {
  system.realize(*state, SimTK::Stage::Velocity);
  const std::array<bool, 2> loaded{
      {config.stance != Stance::kRight, config.stance != Stance::kLeft}};
  Eigen::Matrix<double, kNv, 1> target;
  Eigen::Vector3d v_support = Eigen::Vector3d::Zero();
  double mass = 0.0;
  for (const BodyInfo& b : bodies) mass += b.mass;
  for (int f = 0; f < 2; ++f) {
    const SpatialVec& V_P = plates[f].getBodyVelocity(*state);
    const Vec3 p_P = plates[f].getBodyOriginLocation(*state);
    const Vec3 p_S = (mobods[sole_body[f]].getBodyTransform(*state) * X_BS[f]).p();
    const Vec3 v_S = V_P[1] + SimTK::cross(V_P[0], p_S - p_P);
    for (int k = 0; k < 3; ++k) {
      target[6 * f + k] = V_P[0][k];
      target[6 * f + 3 + k] = v_S[k];
    }
    if (loaded[f]) v_support += Eigen::Vector3d(v_S[0], v_S[1], v_S[2]);
  }
  v_support /= (loaded[0] && loaded[1]) ? 2.0 : 1.0;
  target.segment<3>(12).setZero();           // k
  target.segment<3>(15) = mass * v_support;  // l

  // Robot velocities in the layout of Simbody's u: base (angular, linear), joints.
  auto set_u = [&](const Eigen::Matrix<double, kNv, 1>& u) {
    for (int i = 0; i < 6; ++i) mobods[0].setOneU(*state, i, u[i]);
    for (int i = 0; i < kNumJoints; ++i) mobods[i + 1].setOneU(*state, 0, u[6 + i]);
    system.realize(*state, SimTK::Stage::Velocity);
  };
  auto outputs = [&](Eigen::Matrix<double, kNv, 1>* y) {
    for (int f = 0; f < 2; ++f) {
      const MobilizedBody& foot = mobods[sole_body[f]];
      const Vec3 w = foot.getBodyAngularVelocity(*state);
      const Vec3 v = foot.findStationVelocityInGround(*state, X_BS[f].p());
      for (int k = 0; k < 3; ++k) {
        (*y)[6 * f + k] = w[k];
        (*y)[6 * f + 3 + k] = v[k];
      }
    }
    double h[6];
    RobotMomentum(*state, RobotCom(*state, nullptr), h, nullptr);
    for (int k = 0; k < 6; ++k) (*y)[12 + k] = h[k];
  };
  Eigen::Matrix<double, kNv, kNv> M;
  Eigen::Matrix<double, kNv, 1> u, y;
  for (int c = 0; c < kNv; ++c) {
    u.setZero();
    u[c] = 1.0;
    set_u(u);
    outputs(&y);
    M.col(c) = y;
  }
  u = M.fullPivLu().solve(target);
  set_u(u);
  outputs(&y);
  const double residual = (y - target).norm();
  if (!(residual <= 1e-9 * (1.0 + target.norm()))) {
    std::ostringstream os;
    os << "initial state with_supports: no robot velocity moves the soles with their plates "
          "(residual "
       << residual << ")";
    throw std::runtime_error(os.str());
  }
}

Simulator::Simulator(const SimConfig& config) : impl_(new Impl) {
  Impl& m = *impl_;
  m.config = config;
  if (!(config.control_period_s > 0.0)) throw std::runtime_error("control period must be > 0");
  const models::RobotDescription robot = models::RobotDescription::Load(
      models::LoadRobotFile(models::RobotFileOrDefault(config.robot_file)));
  m.LoadRobot(robot);
  if (const std::optional<models::ImuSpec>& imu = robot.robot().imu) {
    m.config.sensors.imu_link = imu->link;
    m.config.sensors.imu_xyz = imu->xyz;
    m.config.sensors.imu_rpy = imu->rpy;
  }
  m.PlaceImu(robot.urdf_path());
  if (robot.robot().knee_rad) m.config.initial_knee_rad = *robot.robot().knee_rad;
  if (config.visualize) {
    try {
      m.viz = std::make_unique<SimTK::Visualizer>(m.system);
    } catch (const std::exception& e) {
      throw std::runtime_error(
          std::string("cannot start Simbody's visualizer (simbody-visualizer_d next to the "
                      "executable; is DISPLAY set?): ") +
          e.what());
    }
  }
  State state = m.system.realizeTopology();
  m.system.realizeModel(state);
  m.system.realize(state, SimTK::Stage::Time);
  m.ReadMassProperties(state);
  m.system.prescribe(state);  // plates at their t = 0 positions before the posture is solved
  m.SolveInitialPosture(&state);
  m.system.realize(state, SimTK::Stage::Velocity);
  if (config.initial == InitialState::kWithSupports) m.MoveWithSupports(&state);
  m.integ = MakeIntegrator(config.integrator, config.accuracy, m.system);
  m.integ->initialize(state);
  const State& s = m.integ->getState();
  m.trunk_height0 = m.mobods[0].getBodyOriginLocation(s)[2];
  for (int f = 0; f < 2; ++f) {
    const Transform X_WS = m.mobods[m.sole_body[f]].getBodyTransform(s) * m.X_BS[f];
    m.sole_p_P0[f] = ~m.plates[f].getBodyTransform(s) * X_WS.p();
  }
  if (m.viz) {
    // z up, ground at z = 0, paced at real time, looking at the robot from
    // front-left.
    m.viz->setSystemUpDirection(SimTK::ZAxis);
    m.viz->setGroundHeight(0.0);
    m.viz->setBackgroundType(SimTK::Visualizer::GroundAndSky);
    m.viz->setMode(SimTK::Visualizer::RealTime);
    m.viz->setDesiredFrameRate(30.0);
    // The camera looks along its -z axis with y up. Built by hand:
    // pointCameraAt() after setCameraTransform() left a blank (white) view in
    // Simbody 3.7.
    const Vec3 p_camera(2.2, 1.6, 1.3), p_target(0, 0, 0.55);
    const SimTK::UnitVec3 z_c(p_camera - p_target);
    const SimTK::UnitVec3 x_c(SimTK::cross(Vec3(0, 0, 1), Vec3(z_c)));
    const SimTK::UnitVec3 y_c(SimTK::cross(Vec3(z_c), Vec3(x_c)));
    SimTK::Rotation R_camera;
    R_camera.setRotationFromUnitVecsTrustMe(x_c, y_c, z_c);
    m.viz->setCameraTransform(Transform(R_camera, p_camera));
    m.viz->report(s);
  }
}

Simulator::~Simulator() = default;

bool Simulator::SetJointTorques(const double* tau, int size) {
  if (tau == nullptr || size != kNumJoints) return false;
  for (int i = 0; i < kNumJoints; ++i) {
    if (!std::isfinite(tau[i])) return false;
  }
  for (int i = 0; i < kNumJoints; ++i) impl_->actuation->tau_[i] = tau[i];
  return true;
}

// Selects the pushes acting on [t, next breakpoint) and restarts the
// integrator on the new inputs.
void Simulator::Impl::ApplyInputs(double t) {
  SelectPushes(t);
  integ->updAdvancedState().invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);
  integ->reinitialize(SimTK::Stage::Dynamics, false);
}

// A push at the robot's CoM: the CoM now (the push's start), as a point of
// the first body (trunk first) whose collision shape holds it, else of the
// trunk. From then on the push acts at that material point.
bool Simulator::Impl::PlaceAtRobotCom(Push* p) const {
  const State& s = S();
  if (!Realize(s, SimTK::Stage::Position)) return false;
  const Vec3 com = RobotCom(s, nullptr);
  int body = 0;
  for (const Shape& shape : shapes) {
    if (shape.Contains(mobods[shape.body].findStationAtGroundPoint(s, com))) {
      body = shape.body;
      break;
    }
  }
  const Vec3 p_B = mobods[body].findStationAtGroundPoint(s, com);
  p->body = body;
  for (int i = 0; i < 3; ++i) p->point_B[i] = p_B[i];
  return true;
}

void Simulator::Impl::SelectPushes(double t) {
  actuation->num_active_ = 0;
  for (int i = 0; i < num_pending; ++i) {
    Push& p = pending[i];
    if (p.start_s <= t + kTimeEps && t + kTimeEps < p.start_s + p.duration_s) {
      if (p.body < 0 && !(p.at_robot_com && PlaceAtRobotCom(&p))) continue;
      ActuationForce::ActivePush& a = actuation->active_[actuation->num_active_++];
      a.body = mobods[p.body].getMobilizedBodyIndex();
      a.station = Vec3(p.point_B[0], p.point_B[1], p.point_B[2]);
      a.force = Vec3(p.force_W[0], p.force_W[1], p.force_W[2]);
    }
  }
}

bool Simulator::failed() const { return impl_->failed; }

bool Simulator::Step() {
  Impl& m = *impl_;
  if (m.failed) return false;
  const double t_end = m.t0 + static_cast<double>(m.steps + 1) * m.config.control_period_s;
  double t = m.integ->getTime();
  while (t < t_end - kTimeEps) {
    // Next breakpoint: the end of the period or a push start or end.
    double t_next = t_end;
    for (int i = 0; i < m.num_pending; ++i) {
      const double a = m.pending[i].start_s;
      const double b = a + m.pending[i].duration_s;
      if (a > t + kTimeEps && a < t_next) t_next = a;
      if (b > t + kTimeEps && b < t_next) t_next = b;
    }
    m.ApplyInputs(t);
    if (!StepExactlyTo(m.integ.get(), t_next)) {
      m.failed = true;
      return false;
    }
    t = m.integ->getTime();
  }
  // Drop finished pushes.
  int kept = 0;
  for (int i = 0; i < m.num_pending; ++i) {
    if (m.pending[i].start_s + m.pending[i].duration_s > t + kTimeEps)
      m.pending[kept++] = m.pending[i];
  }
  m.num_pending = kept;
  try {
    const State& s = m.integ->getState();
    for (int i = 0; i < s.getNY(); ++i) {
      if (!std::isfinite(s.getY()[i])) throw std::runtime_error("non-finite state");
    }
    m.system.realize(s, SimTK::Stage::Velocity);
    if (m.contact != nullptr) m.contact->UpdateAnchors(s);
  } catch (const std::exception&) {
    m.failed = true;
    return false;
  }
  // The pushes acting from now on, for the truth output; the next Step()
  // restarts the integrator on them.
  m.SelectPushes(t);
  ++m.steps;
  if (m.viz && t >= m.next_viz_time - kTimeEps) {
    m.viz->report(m.integ->getState());
    m.next_viz_time += 1.0 / 30.0;
  }
  return true;
}

bool Simulator::SchedulePush(const Push& push, std::string* why) {
  Impl& m = *impl_;
  auto fail = [why](const std::string& text) {
    if (why != nullptr) *why = text;
    return false;
  };
  if (!push.at_robot_com && (push.body < 0 || push.body >= static_cast<int>(m.mobods.size()))) {
    return fail("unknown body");
  }
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(push.force_W[i])) return fail("force is not finite");
    if (!std::isfinite(push.point_B[i])) return fail("point is not finite");
  }
  if (!std::isfinite(push.start_s)) return fail("start time is not finite");
  if (!std::isfinite(push.duration_s) || !(push.duration_s > 0.0)) {
    return fail("duration must be finite and > 0");
  }
  // Far beyond any push a person or a test gives, and enough to keep a
  // forged request from driving the integration to failure.
  for (int i = 0; i < 3; ++i) {
    if (std::abs(push.force_W[i]) > kMaxPushForce_N) return fail("force beyond 10 kN per axis");
    if (std::abs(push.point_B[i]) > kMaxPushPointOffset_m) {
      return fail("point more than 2 m from the body");
    }
  }
  if (push.duration_s > kMaxPushDuration_s) return fail("duration longer than 60 s");
  if (m.num_pending >= kMaxActivePushes) return fail("too many pending pushes");
  Push p = push;
  if (p.at_robot_com) {
    p.body = -1;  // chosen when the push starts
    p.point_B = {0, 0, 0};
  }
  p.start_s = std::max(p.start_s, m.integ->getTime());
  m.pending[m.num_pending++] = p;
  m.SelectPushes(m.integ->getTime());
  return true;
}

LinkPush LinkPushFromSpec(const PushSpec& spec) {
  LinkPush p;
  p.link = spec.body;
  p.at_com = spec.point_is_com;
  p.point_L = spec.point_m;
  p.force_W = spec.force_n;
  p.start_s = spec.start_s;
  p.duration_s = spec.duration_s;
  return p;
}

bool Simulator::SchedulePushOnLink(const LinkPush& push, std::string* why) {
  const Impl& m = *impl_;
  if (push.link == kPushBodyCom) {
    if (push.point_L != std::array<double, 3>{0, 0, 0}) {
      if (why != nullptr) {
        *why = std::string("a point with body ") + kPushBodyCom +
               " (the push acts at the robot's centre of mass)";
      }
      return false;
    }
    Push p;
    p.at_robot_com = true;
    p.force_W = push.force_W;
    p.start_s = push.start_s;
    p.duration_s = push.duration_s;
    return SchedulePush(p, why);
  }
  // No body named: the robot file's push_body.
  const std::string& name = push.link.empty() ? m.push_body : push.link;
  const LinkInfo* link = nullptr;
  for (const LinkInfo& l : m.links) {
    if (l.name == name) link = &l;
  }
  if (link == nullptr) {
    if (why != nullptr) *why = "unknown body '" + name + "' (not a URDF link)";
    return false;
  }
  Push p;
  p.body = link->body;
  const Vec3 point_B = push.at_com
                           ? m.bodies[link->body].first_moment / m.bodies[link->body].mass
                           : link->X_BL * Vec3(push.point_L[0], push.point_L[1], push.point_L[2]);
  for (int i = 0; i < 3; ++i) p.point_B[i] = point_B[i];
  p.force_W = push.force_W;
  p.start_s = push.start_s;
  p.duration_s = push.duration_s;
  return SchedulePush(p, why);
}

int Simulator::FindBody(const std::string& link_name) const {
  for (const LinkInfo& l : impl_->links) {
    if (l.name == link_name) return l.body;
  }
  return -1;
}

std::array<double, 3> Simulator::BodyCom(int body) const {
  const BodyInfo& b = impl_->bodies.at(body);
  const Vec3 c = b.first_moment / b.mass;
  return {c[0], c[1], c[2]};
}

void Simulator::SetRobotState(const std::array<double, kNq>& q, const std::array<double, kNv>& v) {
  Impl& m = *impl_;
  State s = m.integ->getState();
  const SimTK::Quaternion quat(SimTK::Vec4(q[3], q[4], q[5], q[6]));
  m.mobods[0].setQToFitTransform(s, Transform(Rotation(quat), Vec3(q[0], q[1], q[2])));
  for (int i = 0; i < kNumJoints; ++i) m.mobods[i + 1].setOneQ(s, 0, q[7 + i]);
  m.system.realize(s, SimTK::Stage::Position);
  m.mobods[0].setUToFitVelocity(s, SpatialVec(Vec3(v[3], v[4], v[5]), Vec3(v[0], v[1], v[2])));
  for (int i = 0; i < kNumJoints; ++i) m.mobods[i + 1].setOneU(s, 0, v[6 + i]);
  m.system.realize(s, SimTK::Stage::Velocity);
  m.integ->initialize(s);
  if (m.contact != nullptr) m.contact->ResetAnchors();
}

void Simulator::GetRobotState(RobotState* out) const {
  const Impl& m = *impl_;
  const State& s = m.S();
  if (!m.Realize(s, SimTK::Stage::Velocity)) return;
  out->time_s = s.getTime();
  const Transform& X = m.mobods[0].getBodyTransform(s);
  const SimTK::Quaternion quat = X.R().convertRotationToQuaternion();
  for (int i = 0; i < 3; ++i) out->q[i] = X.p()[i];
  for (int i = 0; i < 4; ++i) out->q[3 + i] = quat[i];
  const SpatialVec& V = m.mobods[0].getBodyVelocity(s);
  for (int i = 0; i < 3; ++i) {
    out->v[i] = V[1][i];
    out->v[3 + i] = V[0][i];
  }
  for (int i = 0; i < kNumJoints; ++i) {
    out->q[7 + i] = m.mobods[i + 1].getOneQ(s, 0);
    out->v[6 + i] = m.mobods[i + 1].getOneU(s, 0);
  }
  double fn[2] = {0.0, 0.0};
  if (m.contact != nullptr) {
    const int n = m.contact->Evaluate(s, nullptr, &m.samples);
    for (int i = 0; i < n && i < static_cast<int>(m.samples.size()); ++i) {
      const int foot = m.contact->points()[m.samples[i].point].foot;
      if (foot >= 0) fn[foot] += m.samples[i].normal_force;
    }
  }
  for (int f = 0; f < 2; ++f) out->foot_contact[f] = fn[f] > kContactFlagForce;
}

void Simulator::GetTruth(SimTruth* out) const {
  const Impl& m = *impl_;
  const State& s = m.S();
  if (!m.Realize(s, SimTK::Stage::Velocity)) return;
  *out = SimTruth();
  out->time_s = s.getTime();
  std::array<Vec3, 2> p_S;
  for (int f = 0; f < 2; ++f) {
    const Transform X_WS = m.mobods[m.sole_body[f]].getBodyTransform(s) * m.X_BS[f];
    p_S[f] = X_WS.p();
    const Transform& X_WP = m.plates[f].getBodyTransform(s);
    const Vec3 d = ~X_WP * p_S[f] - m.sole_p_P0[f];
    out->foot_slip[f] = std::sqrt(d[0] * d[0] + d[1] * d[1]);
    const SimTK::Quaternion quat = X_WP.R().convertRotationToQuaternion();
    const Vec3 v_P = m.plates[f].getBodyOriginVelocity(s);
    for (int i = 0; i < 3; ++i) {
      out->plate_position[f][i] = X_WP.p()[i];
      out->plate_velocity[f][i] = v_P[i];
    }
    for (int i = 0; i < 4; ++i) out->plate_quaternion[f][i] = quat[i];
  }
  if (m.contact != nullptr) {
    const int n = m.contact->Evaluate(s, nullptr, &m.samples);
    double fn[2] = {0.0, 0.0};
    Vec3 cop_sum[2] = {Vec3(0), Vec3(0)};
    for (int i = 0; i < n && i < static_cast<int>(m.samples.size()); ++i) {
      const ContactSample& c = m.samples[i];
      const ContactPoint& pt = m.contact->points()[c.point];
      if (pt.foot < 0) {
        if (!out->other_contact) out->other_contact_link = pt.link;
        out->other_contact = true;
        continue;
      }
      const int f = pt.foot;
      const Vec3 torque = SimTK::cross(c.p_W - p_S[f], c.f_W);
      for (int k = 0; k < 3; ++k) {
        out->foot_wrench[f][k] += torque[k];
        out->foot_wrench[f][3 + k] += c.f_W[k];
      }
      fn[f] += c.normal_force;
      cop_sum[f] += c.normal_force * c.p_W;
    }
    for (int f = 0; f < 2; ++f) {
      out->foot_loaded[f] = fn[f] > 0.0;
      if (fn[f] > 0.0) {
        for (int k = 0; k < 3; ++k) out->foot_cop[f][k] = cop_sum[f][k] / fn[f];
      }
    }
  }
  Vec3 v_com;
  const Vec3 com = m.RobotCom(s, &v_com);
  for (int i = 0; i < 3; ++i) {
    out->com[i] = com[i];
    out->com_velocity[i] = v_com[i];
  }
  out->trunk_height = m.mobods[0].getBodyOriginLocation(s)[2];
  for (int i = 0; i < m.actuation->num_active_; ++i) {
    const auto& a = m.actuation->active_[i];
    for (int k = 0; k < 3; ++k) out->push_force[k] += a.force[k];
    if (i == 0) {
      const Vec3 p = m.matter.getMobilizedBody(a.body).findStationLocationInGround(s, a.station);
      for (int k = 0; k < 3; ++k) out->push_point[k] = p[k];
    }
  }
  m.RobotMomentum(s, com, out->momentum, &out->energy);
}

void Simulator::GetIdealSensors(SensorReadings* out) const {
  const Impl& m = *impl_;
  const State& s = m.S();
  // The accelerations of the state as it is: realizing does not change the
  // state, and the next Step() restarts the integrator at Stage::Dynamics.
  if (!m.Realize(s, SimTK::Stage::Acceleration)) return;
  out->time_s = s.getTime();
  const MobilizedBody& imu = m.mobods[m.imu_body];
  const Rotation R_WI = imu.getBodyRotation(s) * m.X_BI.R();
  const Vec3 g_W(0, 0, m.config.gravity ? -kGravity : 0.0);
  const Vec3 w_I = ~R_WI * imu.getBodyAngularVelocity(s);
  const Vec3 f_I = ~R_WI * (imu.findStationAccelerationInGround(s, m.X_BI.p()) - g_W);
  for (int i = 0; i < 3; ++i) {
    out->gyro[i] = w_I[i];
    out->accelerometer[i] = f_I[i];
  }
  for (int i = 0; i < kNumJoints; ++i) {
    out->joint_position[i] = m.mobods[i + 1].getOneQ(s, 0);
    out->joint_velocity[i] = m.mobods[i + 1].getOneU(s, 0);
  }
  for (int f = 0; f < 2; ++f) {
    // The mobilizer's wrench on the foot at the foot frame origin (the ankle
    // joint's centre: a URDF child link's frame is its joint's frame); the
    // foot exerts the opposite on the leg.
    const MobilizedBody& foot = m.mobods[m.sole_body[f]];
    const SpatialVec on_foot_W = foot.findMobilizerReactionOnBodyAtOriginInGround(s);
    const Rotation& R_WF = foot.getBodyRotation(s);
    const Vec3 torque_F = -(~R_WF * on_foot_W[0]);
    const Vec3 force_F = -(~R_WF * on_foot_W[1]);
    for (int i = 0; i < 3; ++i) {
      out->ankle_wrench[f][i] = torque_F[i];
      out->ankle_wrench[f][3 + i] = force_F[i];
    }
  }
}

const SimConfig& Simulator::config() const { return impl_->config; }

double Simulator::time() const { return impl_->integ->getTime(); }
long Simulator::steps() const { return impl_->steps; }
double Simulator::control_period() const { return impl_->config.control_period_s; }
double Simulator::initial_trunk_height() const { return impl_->trunk_height0; }
const std::vector<std::string>& Simulator::joint_names() const { return impl_->joint_names; }
const std::vector<std::string>& Simulator::body_names() const { return impl_->body_names; }
const std::vector<std::string>& Simulator::link_names() const { return impl_->link_names; }
const std::array<double, kNumJoints>& Simulator::effort_limits() const { return impl_->effort; }
std::string Simulator::integrator_name() const { return impl_->integ->getMethodName(); }

void Simulator::SolePose(int foot, double p_W[3], double R_WS[9]) const {
  const Impl& m = *impl_;
  const State& s = m.S();
  if (!m.Realize(s, SimTK::Stage::Position)) return;
  const Transform X = m.mobods[m.sole_body[foot]].getBodyTransform(s) * m.X_BS[foot];
  for (int i = 0; i < 3; ++i) {
    p_W[i] = X.p()[i];
    for (int j = 0; j < 3; ++j) R_WS[3 * i + j] = X.R()[i][j];
  }
}

void Simulator::PlatePose(int foot, double p_W[3], double R_WP[9]) const {
  const Impl& m = *impl_;
  const State& s = m.S();
  if (!m.Realize(s, SimTK::Stage::Position)) return;
  const Transform& X = m.plates[foot].getBodyTransform(s);
  for (int i = 0; i < 3; ++i) {
    p_W[i] = X.p()[i];
    for (int j = 0; j < 3; ++j) R_WP[3 * i + j] = X.R()[i][j];
  }
}

void Simulator::SoleVelocity(int foot, double w_W[3], double v_W[3]) const {
  const Impl& m = *impl_;
  const State& s = m.S();
  if (!m.Realize(s, SimTK::Stage::Velocity)) return;
  const MobilizedBody& body = m.mobods[m.sole_body[foot]];
  const Vec3 w = body.getBodyAngularVelocity(s);
  const Vec3 v = body.findStationVelocityInGround(s, m.X_BS[foot].p());
  for (int i = 0; i < 3; ++i) {
    w_W[i] = w[i];
    v_W[i] = v[i];
  }
}

double Simulator::SolePenetration(int foot) const {
  const Impl& m = *impl_;
  const State& s = m.S();
  if (!m.Realize(s, SimTK::Stage::Position)) return std::nan("");
  const Transform& X_WP = m.plates[foot].getBodyTransform(s);
  double worst = -1e9;
  for (const ContactPoint& p : m.contact ? m.contact->points() : std::vector<ContactPoint>()) {
    if (p.foot != foot) continue;
    const Vec3 p_W = m.matter.getMobilizedBody(p.body).findStationLocationInGround(s, p.station);
    worst = std::max(worst, -(~X_WP * p_W)[2]);
  }
  return worst;
}

std::unique_ptr<Simulator> MakeScenarioSimulator(const Scenario& scenario,
                                                 const std::string& scenario_path,
                                                 const SimConfig& config) {
  auto sim = std::make_unique<Simulator>(config);
  for (std::size_t i = 0; i < scenario.pushes.size(); ++i) {
    const PushSpec& ps = scenario.pushes[i];
    std::string why;
    if (!sim->SchedulePushOnLink(LinkPushFromSpec(ps), &why)) {
      std::string message = scenario_path;
      message += ": pushes[" + std::to_string(i) + "].body: ";
      message += ps.body;
      message += ": ";
      message += why;
      throw std::runtime_error(message);
    }
  }
  return sim;
}

}  // namespace sim
}  // namespace mbc
