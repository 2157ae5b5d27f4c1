#pragma once
// Building blocks of the simulated world, usable on their own (tests build a
// box on a plate with them): support plates with prescribed motion and the
// compliant point-contact force.

#include <Simbody.h>

#include <vector>

#include "mbc/simulator/scenario.h"
#include "mbc/simulator/simulator.h"

namespace mbc {
namespace sim {

/// Mean plate orientation R_WP0 = Ry(pitch) Rx(roll).
SimTK::Rotation PlateRotation(const PlateSpec& plate);

/// Adds a plate body whose frame P has origin `p_W0` (at motion zero) and
/// orientation PlateRotation(plate); z of P is the surface normal. Prescribed,
/// so it does not react to the robot: a still plate is welded; a plate with one
/// translation term and no rotation is a Slider along its axis driven by
/// Motion::Sinusoid; any other motion is a Bushing whose six coordinates a
/// Motion::Custom sets to the sum of the terms (docs/simulator.md).
SimTK::MobilizedBody AddSupportPlate(SimTK::SimbodyMatterSubsystem* matter, const PlateSpec& plate,
                                     const SimTK::Vec3& p_W0, const ContactParams& params);

/// A contact surface: the plane z = 0 of a body frame, the top face of a
/// rectangle when `finite` (plates) or unbounded (the ground).
struct ContactPlane {
  SimTK::MobilizedBodyIndex body;
  bool finite = false;
  double half_length = 0.0;
  double half_width = 0.0;
  double friction = 0.8;
};

/// A body-fixed contact point. own_plane >= 0 (a sole corner): touches that
/// plane where it lies over it, the ground plane elsewhere. own_plane < 0 (any
/// other link): touches every plane.
struct ContactPoint {
  SimTK::MobilizedBodyIndex body;
  SimTK::Vec3 station;
  int own_plane = -1;
  int link = -1;  ///< URDF link order index (reporting only)
  int foot = -1;  ///< 0 left sole, 1 right sole, -1 other
};

/// One active point contact, world frame.
struct ContactSample {
  int point = -1;
  int plane = -1;
  SimTK::Vec3 p_W;  ///< contact point on the plane
  SimTK::Vec3 f_W;  ///< force on the point's body
  double normal_force = 0.0;
};

/// Hunt-Crossley point contact with spring-damper Coulomb friction (see
/// ContactParams). Plane 0 must be the ground. The friction anchors are
/// inputs held outside the State; UpdateAnchors() advances them.
class PointContactForce : public SimTK::Force::Custom::Implementation {
 public:
  PointContactForce(const SimTK::SimbodyMatterSubsystem& matter, const ContactParams& params,
                    std::vector<ContactPlane> planes, std::vector<ContactPoint> points);

  /// Evaluates every point at `state` (Stage::Velocity). When `samples` is not
  /// null it receives the active contacts (capacity points().size(), never
  /// reallocated); returns their number. Repeated calls at the same time and
  /// state variables (bitwise) with the same anchors reuse the forces found
  /// by the first: the simulator evaluates the end of each period several
  /// times (truth, state, sensors, the next step's start).
  int Evaluate(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>* body_forces,
               std::vector<ContactSample>* samples) const;

  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<SimTK::Vec3>& particle_forces,
                 SimTK::Vector& mobility_forces) const override;
  SimTK::Real calcPotentialEnergy(const SimTK::State& state) const override;

  /// Sets, drags or drops each point's friction anchor from `state`
  /// (Stage::Velocity); called once per control period. Allocation-free.
  void UpdateAnchors(const SimTK::State& state);
  /// Forgets all anchors (after the state was replaced).
  void ResetAnchors();

  const std::vector<ContactPoint>& points() const { return points_; }
  const std::vector<ContactPlane>& planes() const { return planes_; }

 private:
  const SimTK::SimbodyMatterSubsystem& matter_;
  ContactParams params_;
  std::vector<ContactPlane> planes_;
  std::vector<ContactPoint> points_;
  std::vector<SimTK::Vec3> anchor_P_;  // per (point, plane), plate frame
  std::vector<char> has_anchor_;

  // One point touching one plane.
  struct Pair {
    int point = -1, plane = -1;
    SimTK::Vec3 p_W, p_P, p_contact_W, v_rel_W, n_W;
    double depth = 0.0, fn = 0.0;
  };
  // The stations of the points on one body bound by a box in its frame.
  struct PointBody {
    SimTK::MobilizedBodyIndex body;
    SimTK::Vec3 lo, hi;
    double size = 0.0;  // largest |coordinate| of lo and hi
  };
  // The pose part of the contact test (depth, over the face); false when not
  // in contact.
  bool Reach(int point, int plane, const SimTK::Vec3& p_W, Pair* pair) const;
  // The velocity part (normal force > 0); false when not in contact.
  bool Press(const SimTK::State& state, Pair* pair) const;
  // False when no station of point_bodies_[slot] can be below `plane`.
  bool MayReach(int slot, int plane) const;
  const SimTK::SpatialVec& Velocity(const SimTK::State& state, SimTK::MobilizedBodyIndex b) const;
  // Finds the touching pairs of `state` unless the time and the state
  // variables are those of the last call (bitwise).
  void Gather(const SimTK::State& state) const;
  // The force of each touching pair with the current anchors.
  void ComputeForces() const;

  std::vector<PointBody> point_bodies_;  // bodies carrying points, in index order
  std::vector<int> slot_of_body_;        // per mobilized body: index in point_bodies_ or -1
  std::vector<SimTK::MobilizedBodyIndex> read_bodies_;  // carrying points or planes
  // Per state (Gather): body poses, velocities (read when a pair needs them),
  // which (point body, plane) may touch, the touching pairs.
  mutable std::vector<const SimTK::MobilizedBody*> mobods_;  // per mobilized body
  mutable std::vector<SimTK::Transform> X_WB_;
  mutable std::vector<SimTK::SpatialVec> V_WB_;
  mutable std::vector<char> has_V_;
  mutable std::vector<char> bounded_;        // per mobilized body: pose finite and moderate
  mutable std::vector<char> may_reach_;      // per (point body, plane)
  mutable std::vector<char> may_reach_any_;  // per point body
  mutable std::vector<Pair> pairs_;          // (point, plane) order
  mutable bool gathered_ = false;
  mutable double gathered_time_ = 0.0;
  mutable std::vector<double> gathered_y_;
  // Per state and anchors (ComputeForces).
  struct Applied {
    SimTK::MobilizedBodyIndex body;
    SimTK::SpatialVec F;  // on body, about its origin
    ContactSample sample;
  };
  mutable std::vector<Applied> applied_;  // one per pair
  mutable bool forces_valid_ = false;
};

/// Makes an integrator of the given kind for `system` with the accuracy set
/// and interpolation off (each stepTo lands exactly on its target time).
std::unique_ptr<SimTK::Integrator> MakeIntegrator(IntegratorKind kind, double accuracy,
                                                  const SimTK::MultibodySystem& system);

/// Advances `integ` to exactly `t_final`: repeats stepTo until reached
/// (stepTo may return without advancing right after a reinitialisation).
/// False when the integrator failed (step size below its minimum).
bool StepExactlyTo(SimTK::Integrator* integ, double t_final);

}  // namespace sim
}  // namespace mbc
