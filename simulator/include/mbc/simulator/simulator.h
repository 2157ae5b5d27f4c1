#pragma once
// The Simbody world of mbc: the biped of models/biped.urdf, a ground plane and
// one support plate under each foot (inclined, optionally moving), compliant
// point contact with friction, joint torques and pushes. No LCM here.
//
// Conventions (DESIGN.md): q(19) = base position world, base quaternion
// w x y z, 12 joint angles in model order; v(18) = base-origin linear
// velocity world, base angular velocity world, 12 joint rates.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "mbc/simulator/scenario.h"
#include "mbc/simulator/sensors.h"

namespace mbc {
namespace sim {

constexpr int kNq = 19;
constexpr int kNv = 18;
constexpr int kNumJoints = 12;
constexpr int kMaxActivePushes = 8;
/// Pushes beyond these are refused (SchedulePush).
constexpr double kMaxPushForce_N = 1e4;        ///< per world axis
constexpr double kMaxPushPointOffset_m = 2.0;  ///< per body axis, from the body origin
constexpr double kMaxPushDuration_s = 60.0;

enum class IntegratorKind { kCPodes, kSemiExplicitEuler2, kRungeKuttaMerson, kRungeKutta3 };
/// Parses "cpodes", "semi-explicit-euler2", "rk-merson", "rk3"; false when unknown.
bool ParseIntegratorKind(const std::string& text, IntegratorKind* kind);
const char* ToString(IntegratorKind kind);

/// Compliant point contact: Hunt-Crossley normal force
/// fn = k d^1.5 (1 + 1.5 c d_dot), d = penetration, and spring-damper
/// (elastic-plastic) Coulomb friction: ft = -kt (p - a) - ct v_t, capped at
/// mu fn, where the anchor a (fixed in the plate) is updated once per control
/// period and dragged along while the point slides. A point that has just
/// touched and has no anchor yet gets the damper term only.
struct ContactParams {
  double stiffness = 5e6;             ///< k [N / m^1.5] per contact point
  double dissipation = 2.0;           ///< c [s/m]
  double tangential_stiffness = 2e5;  ///< kt [N/m] per contact point
  double tangential_damping = 200.0;  ///< ct [N s/m] per contact point
  double ground_friction = 0.8;       ///< mu between non-sole links and the ground
  double plate_half_length = 0.5;     ///< plate rectangle half size along its x [m]
  double plate_half_width = 0.09;     ///< ... along its y [m]
  double plate_thickness = 0.04;      ///< drawn only [m]
};

struct SimConfig {
  std::string robot_file;  ///< robot file (docs/model.md); "" = config/robots/biped.yaml
  double control_period_s = 0.001;
  Stance stance = Stance::kDouble;
  std::array<PlateSpec, 2> plates;  ///< left, right
  InitialState initial = InitialState::kAtRest;
  bool gravity = true;
  bool contact = true;
  bool joint_damping = true;  ///< URDF <dynamics damping>
  /// A compliant stop at each driven joint's URDF position limits
  /// (docs/simulator.md, The multibody system).
  bool joint_stops = true;
  IntegratorKind integrator = IntegratorKind::kRungeKutta3;
  double accuracy = 1e-3;
  double lifted_foot_clearance_m = 0.04;
  double initial_knee_rad = 0.4;
  ContactParams contact_params;
  /// The IMU's link and pose, and the noise figures SimService applies
  /// (default: ideal sensors on the trunk origin).
  SensorConfig sensors;
  bool visualize = false;
};

/// Builds the SimConfig of a scenario (plates, stance, initial state, control period).
SimConfig ConfigFromScenario(const Scenario& scenario);

/// A push being scheduled or applied. Force in world axes at a body-fixed point.
struct Push {
  int body = -1;  ///< index into Simulator::body_names()
  std::array<double, 3> point_B{0, 0, 0};
  /// true: `body` and `point_B` are ignored; when the push starts, the robot's
  /// CoM then becomes its point, carried from then on by the body it lies in
  /// (the first body, trunk first, whose collision shape holds it; else the
  /// trunk).
  bool at_robot_com = false;
  std::array<double, 3> force_W{0, 0, 0};
  double start_s = 0.0;
  double duration_s = 0.0;
};

/// A push named by URDF link (scenario files, MBC_PUSH).
struct LinkPush {
  std::string link;     ///< or kPushBodyCom ("com"): Push::at_robot_com, point_L zero
  bool at_com = false;  ///< true: at the lumped CoM of the link's body
  std::array<double, 3> point_L{0, 0, 0};  ///< in the link frame, when !at_com
  std::array<double, 3> force_W{0, 0, 0};
  double start_s = 0.0;  ///< < now means now
  double duration_s = 0.0;
};
LinkPush LinkPushFromSpec(const PushSpec& spec);

/// What a robot would measure; the message MBC_STATE.
struct RobotState {
  double time_s = 0.0;
  std::array<double, kNq> q{};
  std::array<double, kNv> v{};
  std::array<bool, 2> foot_contact{};
};

/// Ground truth; the message MBC_SIM_TRUTH. Index 0 = left foot.
struct SimTruth {
  double time_s = 0.0;
  double foot_wrench[2][6] = {};  ///< torque about the sole origin, force; world [N m, N]
  double foot_cop[2][3] = {};     ///< on the plate, world; zero when unloaded [m]
  bool foot_loaded[2] = {};
  double foot_slip[2] = {};  ///< horizontal sole displacement w.r.t. its plate [m]
  double plate_position[2][3] = {};
  double plate_quaternion[2][4] = {};
  double plate_velocity[2][3] = {};
  double com[3] = {};
  double com_velocity[3] = {};
  double trunk_height = 0.0;  ///< torso origin above the ground plane [m]
  double push_force[3] = {};  ///< sum of the pushes acting now, world [N]
  double push_point[3] = {};  ///< point of the first one, world [m]
  bool other_contact = false;
  int other_contact_link = -1;  ///< URDF link order index, -1 = none
  double energy = 0.0;          ///< kinetic + gravitational potential [J]
  double momentum[6] = {};      ///< robot h = (k about CoM, l), world
};

class Simulator {
 public:
  /// Builds the system and solves the initial posture; throws std::runtime_error
  /// (start-up only) when the model or the initial posture fails.
  explicit Simulator(const SimConfig& config);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Sets the joint torques held during the next Step(). Rejects (returns
  /// false, keeps the previous torques) non-finite values. Allocation-free.
  bool SetJointTorques(const double* tau, int size);
  /// Integrates one control period; pushes act exactly over their intervals.
  /// Allocation-free apart from what Simbody's integrator does internally.
  /// False (and failed() from then on) when the integration failed, e.g. a
  /// diverging closed loop; the state then stays where it failed.
  bool Step();
  bool failed() const;

  /// Validates and schedules a push (start_s < now means now). Returns false
  /// and writes a reason when the body is unknown, a value is not finite,
  /// the duration is not positive, a value is beyond the kMaxPush* bounds,
  /// or too many pushes are pending.
  bool SchedulePush(const Push& push, std::string* why);
  /// As SchedulePush, for a push named by link; an unknown link is rejected,
  /// and so is a non-zero point with the link kPushBodyCom.
  bool SchedulePushOnLink(const LinkPush& push, std::string* why);
  /// Body index of a URDF link name (a welded link maps to its body), -1 if none.
  int FindBody(const std::string& link_name) const;
  /// Lumped centre of mass of body `body` in its frame.
  std::array<double, 3> BodyCom(int body) const;

  /// Replaces the robot state (tests: e.g. free flight with a given velocity).
  void SetRobotState(const std::array<double, kNq>& q, const std::array<double, kNv>& v);
  void GetRobotState(RobotState* out) const;
  void GetTruth(SimTruth* out) const;
  /// What ideal sensors read now (sensors.h): the IMU of config().sensors
  /// (specific force from the accelerations at Stage::Acceleration, with the
  /// torques and pushes of the period just integrated), the joint angles and
  /// rates, and at each ankle the wrench the foot exerts on the leg through
  /// its ankle joint (Simbody's mobilizer reaction, which includes the joint
  /// torque), in the foot link's frame at that joint. Leaves *out unchanged
  /// when the state cannot be realized. Simbody allocates twice in the
  /// realization of Stage::Acceleration.
  void GetIdealSensors(SensorReadings* out) const;
  const SimConfig& config() const;

  double time() const;
  long steps() const;
  double control_period() const;
  double initial_trunk_height() const;
  const std::vector<std::string>& joint_names() const;
  const std::vector<std::string>& body_names() const;
  const std::vector<std::string>& link_names() const;  ///< URDF link order
  /// Torque limits from the URDF, model order [N m].
  const std::array<double, kNumJoints>& effort_limits() const;
  /// Sole pose in world: position (3) and rotation matrix rows (9); plate normal.
  void SolePose(int foot, double p_W[3], double R_WS[9]) const;
  void PlatePose(int foot, double p_W[3], double R_WP[9]) const;
  /// Spatial velocity of the sole frame (angular w_W, then linear v_W of its
  /// origin), world axes.
  void SoleVelocity(int foot, double w_W[3], double v_W[3]) const;
  /// Largest penetration of the foot's sole corners into its plate [m] (>0 = into).
  double SolePenetration(int foot) const;
  std::string integrator_name() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// The simulator of a scenario read from `scenario_path`, built with `config`
/// (ConfigFromScenario's, with the caller's integrator and visualizer), with
/// the scenario's pushes scheduled. Throws std::runtime_error: the model's
/// error, or a push refused (file, pushes[i].body, value and why).
std::unique_ptr<Simulator> MakeScenarioSimulator(const Scenario& scenario,
                                                 const std::string& scenario_path,
                                                 const SimConfig& config);

}  // namespace sim
}  // namespace mbc
