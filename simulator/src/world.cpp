#include "mbc/simulator/world.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mbc {
namespace sim {

using SimTK::MobilizedBody;
using SimTK::Rotation;
using SimTK::SpatialVec;
using SimTK::Transform;
using SimTK::Vec3;

namespace {
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

// A plate on a Bushing whose frames are F = R_WP0 C (on ground) and M = C (on
// the plate), with C the half turn about (1, 1, 0)/sqrt(2) that swaps x and y
// and flips z. The Bushing's R_FM = Rx(q0) Ry(q1) Rz(q2) then reads
// R_WP = R_WP0 Ry(q0) Rx(q1) Rz(-q2): q0 is the pitch and q1 the roll of the
// URDF rpy order, and the translation d_P (plate's mean frame) is
// p_FM = C d_P = (d_y, d_x, -d_z).
const Rotation& SwapXY() {
  static const Rotation C =
      Rotation().setRotationFromMat33TrustMe(SimTK::Mat33(0, 1, 0, 1, 0, 0, 0, 0, -1));
  return C;
}

// Prescribes the Bushing's six q's as the sum of the plate's sinusoids, and
// their first and second time derivatives exactly.
class PlateSinusoids : public SimTK::Motion::Custom::Implementation {
 public:
  explicit PlateSinusoids(std::vector<PlateMotion> terms) : terms_(std::move(terms)) {}

  Implementation* clone() const override { return new PlateSinusoids(*this); }
  SimTK::Motion::Level getLevel(const SimTK::State&) const override {
    return SimTK::Motion::Position;
  }
  void calcPrescribedPosition(const SimTK::State& s, int nq, SimTK::Real* q) const override {
    Evaluate(s.getTime(), 0, nq, q);
  }
  void calcPrescribedPositionDot(const SimTK::State& s, int nq, SimTK::Real* qdot) const override {
    Evaluate(s.getTime(), 1, nq, qdot);
  }
  void calcPrescribedPositionDotDot(const SimTK::State& s, int nq,
                                    SimTK::Real* qdotdot) const override {
    Evaluate(s.getTime(), 2, nq, qdotdot);
  }

 private:
  // The derivative of order 0, 1 or 2 of the Bushing's q at time t.
  void Evaluate(double t, int order, int nq, SimTK::Real* q) const {
    for (int i = 0; i < nq; ++i) q[i] = 0.0;
    if (nq != 6) return;
    for (const PlateMotion& term : terms_) {
      const double w = 2.0 * SimTK::Pi / term.period_s;
      const double x = w * t + term.phase_deg * kDegToRad;
      const double f = order == 0   ? std::sin(x)
                       : order == 1 ? w * std::cos(x)
                                    : -w * w * std::sin(x);
      q[0] += term.pitch_amplitude_deg * kDegToRad * f;
      q[1] += term.roll_amplitude_deg * kDegToRad * f;
      if (term.translates) {
        const double a = term.amplitude_m * f;
        q[3] += a * term.axis[1];
        q[4] += a * term.axis[0];
        q[5] -= a * term.axis[2];
      }
    }
  }

  std::vector<PlateMotion> terms_;
};
}  // namespace

SimTK::Rotation PlateRotation(const PlateSpec& plate) {
  const Rotation R_pitch(plate.pitch_deg * kDegToRad, SimTK::YAxis);
  const Rotation R_roll(plate.roll_deg * kDegToRad, SimTK::XAxis);
  return R_pitch * R_roll;
}

SimTK::MobilizedBody AddSupportPlate(SimTK::SimbodyMatterSubsystem* matter, const PlateSpec& plate,
                                     const SimTK::Vec3& p_W0, const ContactParams& params) {
  // The plate is prescribed: its mass only matters for bookkeeping.
  SimTK::Body::Rigid body(SimTK::MassProperties(1.0, Vec3(0), SimTK::UnitInertia(1.0)));
  body.addDecoration(Transform(Vec3(0, 0, -0.5 * params.plate_thickness)),
                     SimTK::DecorativeBrick(Vec3(params.plate_half_length, params.plate_half_width,
                                                 0.5 * params.plate_thickness))
                         .setColor(SimTK::Vec3(0.55, 0.6, 0.7)));
  const Rotation R_WP = PlateRotation(plate);
  MobilizedBody& ground = matter->updGround();
  if (!plate.moving()) {
    return MobilizedBody::Weld(ground, Transform(R_WP, p_W0), body, Transform());
  }
  if (plate.motion.size() == 1 && !plate.motion[0].rotates()) {
    // One translation: a Slider along x of its frames, x aligned with the axis.
    const PlateMotion& m = plate.motion[0];
    const Vec3 axis_P(m.axis[0], m.axis[1], m.axis[2]);
    const Rotation R_PF(SimTK::UnitVec3(axis_P), SimTK::XAxis);
    MobilizedBody::Slider slider(ground, Transform(R_WP * R_PF, p_W0), body, Transform(R_PF));
    // A prescribed motion is a handle: constructing it attaches it to the
    // mobilizer, which owns it (NOLINT: no named object needed).
    SimTK::Motion::Sinusoid(slider, SimTK::Motion::Position,  // NOLINT(bugprone-unused-raii)
                            m.translates ? m.amplitude_m : 0.0, 2.0 * SimTK::Pi / m.period_s,
                            m.phase_deg * kDegToRad);
    return slider;
  }
  MobilizedBody::Bushing bushing(ground, Transform(R_WP * SwapXY(), p_W0), body,
                                 Transform(SwapXY()));
  // As above, the mobilizer owns the motion and its implementation.
  SimTK::Motion::Custom(bushing,  // NOLINT(bugprone-unused-raii)
                        new PlateSinusoids(plate.motion));
  return bushing;
}

PointContactForce::PointContactForce(const SimTK::SimbodyMatterSubsystem& matter,
                                     const ContactParams& params, std::vector<ContactPlane> planes,
                                     std::vector<ContactPoint> points)
    : matter_(matter), params_(params), planes_(std::move(planes)), points_(std::move(points)) {
  if (planes_.empty() || planes_[0].finite) {
    throw std::invalid_argument("PointContactForce: plane 0 must be the unbounded ground");
  }
  anchor_P_.assign(points_.size() * planes_.size(), Vec3(0));
  has_anchor_.assign(points_.size() * planes_.size(), 0);
}

void PointContactForce::Gather(const SimTK::State& state) const {
  const int n = matter_.getNumBodies();
  if (static_cast<int>(X_WB_.size()) != n) {
    X_WB_.resize(n);
    V_WB_.resize(n);
  }
  for (SimTK::MobilizedBodyIndex b(0); b < n; ++b) {
    const MobilizedBody& body = matter_.getMobilizedBody(b);
    X_WB_[b] = body.getBodyTransform(state);
    V_WB_[b] = body.getBodyVelocity(state);
  }
}

bool PointContactForce::Touch(int i, int j, const Vec3& p_W, Pair* pair) const {
  const ContactPoint& pt = points_[i];
  const ContactPlane& plane = planes_[j];
  if (pt.own_plane >= 0 && j != pt.own_plane && j != 0) return false;
  const Transform& X_WP = X_WB_[plane.body];
  const Vec3 p_P = ~X_WP * p_W;
  const double depth = -p_P[2];
  if (depth <= 0.0) return false;
  const bool over = !plane.finite ||
                    (std::abs(p_P[0]) <= plane.half_length && std::abs(p_P[1]) <= plane.half_width);
  if (pt.own_plane >= 0) {
    // A sole corner: its own plate where above it, else the ground.
    if (j == pt.own_plane && !over) return false;
    if (j == 0 && pt.own_plane != 0) {
      const ContactPlane& own = planes_[pt.own_plane];
      const Vec3 p_O = ~X_WB_[own.body] * p_W;
      if (std::abs(p_O[0]) <= own.half_length && std::abs(p_O[1]) <= own.half_width) return false;
    }
  } else if (!over) {
    return false;
  }
  const Vec3 n_W = X_WP.z();
  const Vec3 p_contact_W = p_W + depth * n_W;
  const Transform& X_WB = X_WB_[pt.body];
  const SpatialVec& V_B = V_WB_[pt.body];
  const SpatialVec& V_P = V_WB_[plane.body];
  const Vec3 v_W = V_B[1] + SimTK::cross(V_B[0], p_W - X_WB.p());
  const Vec3 v_plate = V_P[1] + SimTK::cross(V_P[0], p_contact_W - X_WP.p());
  const Vec3 v_rel = v_W - v_plate;
  const double depth_rate = -SimTK::dot(v_rel, n_W);
  const double fn = params_.stiffness * depth * std::sqrt(depth) *
                    (1.0 + 1.5 * params_.dissipation * depth_rate);  // Hunt-Crossley
  if (fn <= 0.0) return false;
  pair->p_W = p_W;
  pair->p_P = p_P;
  pair->p_contact_W = p_contact_W;
  pair->v_rel_W = v_rel;
  pair->n_W = n_W;
  pair->depth = depth;
  pair->fn = fn;
  return true;
}

int PointContactForce::Evaluate(const SimTK::State& state,
                                SimTK::Vector_<SimTK::SpatialVec>* body_forces,
                                std::vector<ContactSample>* samples) const {
  Gather(state);
  int count = 0;
  const int num_planes = static_cast<int>(planes_.size());
  Pair pair;
  for (int i = 0; i < static_cast<int>(points_.size()); ++i) {
    const ContactPoint& pt = points_[i];
    const Transform& X_WB = X_WB_[pt.body];
    const Vec3 p_W = X_WB * pt.station;
    for (int j = 0; j < num_planes; ++j) {
      if (!Touch(i, j, p_W, &pair)) continue;
      const int k = i * num_planes + j;
      const Transform& X_WP = X_WB_[planes_[j].body];
      const Vec3 v_t = pair.v_rel_W - SimTK::dot(pair.v_rel_W, pair.n_W) * pair.n_W;
      Vec3 f_t = -params_.tangential_damping * v_t;
      if (has_anchor_[k]) {
        Vec3 d_P = pair.p_P - anchor_P_[k];
        d_P[2] = 0.0;
        f_t -= params_.tangential_stiffness * (X_WP.R() * d_P);
      }
      const double cap = planes_[j].friction * pair.fn;
      const double ft = f_t.norm();
      if (ft > cap) f_t *= cap / ft;
      const Vec3 f_W = pair.fn * pair.n_W + f_t;
      if (body_forces != nullptr) {
        (*body_forces)[pt.body] += SpatialVec(SimTK::cross(p_W - X_WB.p(), f_W), f_W);
      }
      if (samples != nullptr && count < static_cast<int>(samples->size())) {
        ContactSample& s = (*samples)[count];
        s.point = i;
        s.plane = j;
        s.p_W = pair.p_contact_W;
        s.f_W = f_W;
        s.normal_force = pair.fn;
      }
      ++count;
    }
  }
  return count;
}

void PointContactForce::UpdateAnchors(const SimTK::State& state) {
  Gather(state);
  const int num_planes = static_cast<int>(planes_.size());
  Pair pair;
  for (int i = 0; i < static_cast<int>(points_.size()); ++i) {
    const Vec3 p_W = X_WB_[points_[i].body] * points_[i].station;
    for (int j = 0; j < num_planes; ++j) {
      const int k = i * num_planes + j;
      if (!Touch(i, j, p_W, &pair)) {
        has_anchor_[k] = 0;
        continue;
      }
      Vec3 p = pair.p_P;
      p[2] = 0.0;
      if (!has_anchor_[k]) {
        anchor_P_[k] = p;
        has_anchor_[k] = 1;
        continue;
      }
      // Drag the anchor so that the spring force does not exceed mu fn.
      const Vec3 d = p - anchor_P_[k];
      const double spring = params_.tangential_stiffness * d.norm();
      const double cap = planes_[j].friction * pair.fn;
      if (spring > cap) anchor_P_[k] = p - d * (cap / spring);
    }
  }
}

void PointContactForce::ResetAnchors() { std::fill(has_anchor_.begin(), has_anchor_.end(), 0); }

void PointContactForce::calcForce(const SimTK::State& state,
                                  SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                                  SimTK::Vector_<SimTK::Vec3>&, SimTK::Vector&) const {
  Evaluate(state, &body_forces, nullptr);
}

SimTK::Real PointContactForce::calcPotentialEnergy(const SimTK::State&) const { return 0.0; }

std::unique_ptr<SimTK::Integrator> MakeIntegrator(IntegratorKind kind, double accuracy,
                                                  const SimTK::MultibodySystem& system) {
  std::unique_ptr<SimTK::Integrator> integ;
  switch (kind) {
    case IntegratorKind::kCPodes:
      integ = std::make_unique<SimTK::CPodesIntegrator>(system, SimTK::CPodes::BDF,
                                                        SimTK::CPodes::Newton);
      break;
    case IntegratorKind::kSemiExplicitEuler2:
      integ = std::make_unique<SimTK::SemiExplicitEuler2Integrator>(system);
      break;
    case IntegratorKind::kRungeKuttaMerson:
      integ = std::make_unique<SimTK::RungeKuttaMersonIntegrator>(system);
      break;
    case IntegratorKind::kRungeKutta3:
      integ = std::make_unique<SimTK::RungeKutta3Integrator>(system);
      break;
  }
  integ->setAccuracy(accuracy);
  integ->setAllowInterpolation(false);
  integ->setProjectEveryStep(false);
  // A diverging run (e.g. an unstable controller) fails instead of crawling.
  integ->setMinimumStepSize(1e-7);
  return integ;
}

bool StepExactlyTo(SimTK::Integrator* integ, double t_final) {
  // Right after (re)initialisation stepTo can return at the start time.
  try {
    for (int attempt = 0; attempt < 1000 && integ->getTime() < t_final; ++attempt) {
      integ->stepTo(t_final);
    }
  } catch (const std::exception&) {
    return false;
  }
  return integ->getTime() >= t_final;
}

}  // namespace sim
}  // namespace mbc
