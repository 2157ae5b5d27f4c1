#include "mbc/simulator/world.h"

#include <algorithm>
#include <cmath>
#include <cstring>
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

namespace {
// Vectors of at most 1e6 m in magnitude and poses whose rotation entries are
// at most 2 besides (false for NaN): the bounds of MayReach() hold for them.
bool Moderate(const Vec3& v) {
  return std::abs(v[0]) <= 1e6 && std::abs(v[1]) <= 1e6 && std::abs(v[2]) <= 1e6;
}

bool Moderate(const Transform& X) {
  if (!Moderate(X.p())) return false;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (!(std::abs(X.R()[i][j]) <= 2.0)) return false;
    }
  }
  return true;
}

double MaxAbs(const Vec3& v) {
  return std::max(std::abs(v[0]), std::max(std::abs(v[1]), std::abs(v[2])));
}
}  // namespace

PointContactForce::PointContactForce(const SimTK::SimbodyMatterSubsystem& matter,
                                     const ContactParams& params, std::vector<ContactPlane> planes,
                                     std::vector<ContactPoint> points)
    : matter_(matter), params_(params), planes_(std::move(planes)), points_(std::move(points)) {
  if (planes_.empty() || planes_[0].finite) {
    throw std::invalid_argument("PointContactForce: plane 0 must be the unbounded ground");
  }
  anchor_P_.assign(points_.size() * planes_.size(), Vec3(0));
  has_anchor_.assign(points_.size() * planes_.size(), 0);
  pairs_.reserve(points_.size() * planes_.size());
  applied_.reserve(points_.size() * planes_.size());

  int max_body = 0;
  for (const ContactPoint& p : points_) max_body = std::max(max_body, static_cast<int>(p.body));
  for (const ContactPlane& p : planes_) max_body = std::max(max_body, static_cast<int>(p.body));
  slot_of_body_.assign(max_body + 1, -1);
  for (const ContactPoint& p : points_) {
    int& slot = slot_of_body_[p.body];
    if (slot < 0) {
      slot = static_cast<int>(point_bodies_.size());
      point_bodies_.push_back({p.body, p.station, p.station});
    }
    PointBody& pb = point_bodies_[slot];
    for (int k = 0; k < 3; ++k) {
      pb.lo[k] = std::min(pb.lo[k], p.station[k]);
      pb.hi[k] = std::max(pb.hi[k], p.station[k]);
    }
  }
  for (PointBody& pb : point_bodies_) {
    // Stations beyond the bounds of MayReach() (or NaN) disable its test.
    if (!Moderate(pb.lo) || !Moderate(pb.hi)) pb.lo = pb.hi = Vec3(SimTK::NaN);
    pb.size = std::max(MaxAbs(pb.lo), MaxAbs(pb.hi));
  }
  for (int b = 0; b <= max_body; ++b) {
    bool read = slot_of_body_[b] >= 0;
    for (const ContactPlane& p : planes_) read = read || static_cast<int>(p.body) == b;
    if (read) read_bodies_.push_back(SimTK::MobilizedBodyIndex(b));
  }
}

bool PointContactForce::MayReach(int slot, int plane) const {
  const PointBody& pb = point_bodies_[slot];
  const SimTK::MobilizedBodyIndex b_P = planes_[plane].body;
  if (!bounded_[pb.body] || !bounded_[b_P]) return true;
  // The height above the plane of any station s of the body is
  // n_W . (p_B - p_P) + (R_WB^T n_W) . s; its least value over the stations'
  // box, less a margin far above the rounding of this bound and of Reach()'s
  // height (both ~1e-16 relative), must be positive for Reach() to fail.
  const Transform& X_WB = X_WB_[pb.body];
  const Transform& X_WP = X_WB_[b_P];
  const Vec3 n_W = X_WP.z();
  const Vec3 n_B = ~X_WB.R() * n_W;
  double low = SimTK::dot(n_W, X_WB.p() - X_WP.p());
  for (int k = 0; k < 3; ++k) low += std::min(n_B[k] * pb.lo[k], n_B[k] * pb.hi[k]);
  const double scale = 1.0 + MaxAbs(X_WB.p()) + MaxAbs(X_WP.p()) + pb.size;
  return !(low > 1e-9 * scale);
}

const SpatialVec& PointContactForce::Velocity(const SimTK::State& state,
                                              SimTK::MobilizedBodyIndex b) const {
  if (!has_V_[b]) {
    V_WB_[b] = mobods_[b]->getBodyVelocity(state);
    has_V_[b] = 1;
  }
  return V_WB_[b];
}

void PointContactForce::Gather(const SimTK::State& state) const {
  SimTK_STAGECHECK_GE_ALWAYS(matter_.getStage(state), SimTK::Stage::Velocity,
                             "PointContactForce::Evaluate");
  const double t = state.getTime();
  const SimTK::Vector& y = state.getY();
  const int ny = y.size();
  const bool contiguous = y.hasContiguousData();
  if (gathered_ && static_cast<int>(gathered_y_.size()) == ny &&
      std::memcmp(&t, &gathered_time_, sizeof t) == 0) {
    bool same = true;
    if (contiguous) {
      same = ny == 0 ||
             std::memcmp(y.getContiguousScalarData(), gathered_y_.data(), ny * sizeof(double)) == 0;
    } else {
      for (int i = 0; i < ny && same; ++i) {
        const double yi = y[i];
        same = std::memcmp(&yi, &gathered_y_[i], sizeof yi) == 0;
      }
    }
    if (same) return;
  }
  gathered_ = false;
  forces_valid_ = false;

  const int n = matter_.getNumBodies();
  if (static_cast<int>(mobods_.size()) != n) {
    mobods_.resize(n);
    for (SimTK::MobilizedBodyIndex b(0); b < n; ++b) mobods_[b] = &matter_.getMobilizedBody(b);
    X_WB_.resize(n);
    V_WB_.resize(n);
    has_V_.assign(n, 0);
    bounded_.assign(n, 0);
  }
  for (SimTK::MobilizedBodyIndex b : read_bodies_) {
    X_WB_[b] = mobods_[b]->getBodyTransform(state);
    bounded_[b] = Moderate(X_WB_[b]);
    has_V_[b] = 0;
  }
  const int num_planes = static_cast<int>(planes_.size());
  may_reach_.resize(point_bodies_.size() * num_planes);
  may_reach_any_.resize(point_bodies_.size());
  for (int slot = 0; slot < static_cast<int>(point_bodies_.size()); ++slot) {
    may_reach_any_[slot] = 0;
    for (int j = 0; j < num_planes; ++j) {
      const bool may = MayReach(slot, j);
      may_reach_[slot * num_planes + j] = may;
      if (may) may_reach_any_[slot] = 1;
    }
  }
  pairs_.clear();
  Pair pair;
  for (int i = 0; i < static_cast<int>(points_.size()); ++i) {
    const ContactPoint& pt = points_[i];
    const int slot = slot_of_body_[pt.body];
    if (!may_reach_any_[slot]) continue;
    const char* may = &may_reach_[slot * num_planes];
    bool placed = false;
    Vec3 p_W;
    for (int j = 0; j < num_planes; ++j) {
      if (!may[j]) continue;
      if (!placed) {
        p_W = X_WB_[pt.body] * pt.station;
        placed = true;
      }
      pair.point = i;
      pair.plane = j;
      if (Reach(i, j, p_W, &pair) && Press(state, &pair)) pairs_.push_back(pair);
    }
  }

  if (static_cast<int>(gathered_y_.size()) != ny) gathered_y_.resize(ny);
  if (contiguous) {
    if (ny > 0) std::memcpy(gathered_y_.data(), y.getContiguousScalarData(), ny * sizeof(double));
  } else {
    for (int i = 0; i < ny; ++i) gathered_y_[i] = y[i];
  }
  gathered_time_ = t;
  gathered_ = true;
}

bool PointContactForce::Reach(int i, int j, const Vec3& p_W, Pair* pair) const {
  const ContactPoint& pt = points_[i];
  const ContactPlane& plane = planes_[j];
  if (pt.own_plane >= 0 && j != pt.own_plane && j != 0) return false;
  // p_P = ~X_WP * p_W row by row, the same operations as the whole product
  // (~R (p_W - p), each row a dot product): the height first.
  const Transform& X_WP = X_WB_[plane.body];
  const Vec3 d = p_W - X_WP.p();
  const SimTK::Mat33::TransposeType& R_PW = (~X_WP.R()).asMat33();
  const double z_P = R_PW[2] * d;
  const double depth = -z_P;
  if (depth <= 0.0) return false;
  const Vec3 p_P(R_PW[0] * d, R_PW[1] * d, z_P);
  const bool over = !plane.finite ||
                    (std::abs(p_P[0]) <= plane.half_length && std::abs(p_P[1]) <= plane.half_width);
  if (pt.own_plane >= 0) {
    // A sole corner: its own plate where above it, else the ground.
    if (j == pt.own_plane && !over) return false;
    if (j == 0 && pt.own_plane != 0) {
      const ContactPlane& own = planes_[pt.own_plane];
      const Transform& X_WO = X_WB_[own.body];
      const Vec3 d_O = p_W - X_WO.p();
      const SimTK::Mat33::TransposeType& R_OW = (~X_WO.R()).asMat33();
      if (std::abs(R_OW[0] * d_O) <= own.half_length && std::abs(R_OW[1] * d_O) <= own.half_width) {
        return false;
      }
    }
  } else if (!over) {
    return false;
  }
  pair->p_W = p_W;
  pair->p_P = p_P;
  pair->depth = depth;
  return true;
}

bool PointContactForce::Press(const SimTK::State& state, Pair* pair) const {
  const ContactPoint& pt = points_[pair->point];
  const ContactPlane& plane = planes_[pair->plane];
  const Transform& X_WP = X_WB_[plane.body];
  const double depth = pair->depth;
  const Vec3& p_W = pair->p_W;
  const Vec3 n_W = X_WP.z();
  const Vec3 p_contact_W = p_W + depth * n_W;
  const Transform& X_WB = X_WB_[pt.body];
  const SpatialVec& V_B = Velocity(state, pt.body);
  const SpatialVec& V_P = Velocity(state, plane.body);
  const Vec3 v_W = V_B[1] + SimTK::cross(V_B[0], p_W - X_WB.p());
  const Vec3 v_plate = V_P[1] + SimTK::cross(V_P[0], p_contact_W - X_WP.p());
  const Vec3 v_rel = v_W - v_plate;
  const double depth_rate = -SimTK::dot(v_rel, n_W);
  const double fn = params_.stiffness * depth * std::sqrt(depth) *
                    (1.0 + 1.5 * params_.dissipation * depth_rate);  // Hunt-Crossley
  if (fn <= 0.0) return false;
  pair->p_contact_W = p_contact_W;
  pair->v_rel_W = v_rel;
  pair->n_W = n_W;
  pair->fn = fn;
  return true;
}

void PointContactForce::ComputeForces() const {
  const int num_planes = static_cast<int>(planes_.size());
  applied_.clear();
  for (const Pair& pair : pairs_) {
    const int i = pair.point;
    const int j = pair.plane;
    const ContactPoint& pt = points_[i];
    const int k = i * num_planes + j;
    const Transform& X_WB = X_WB_[pt.body];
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
    Applied a;
    a.body = pt.body;
    a.F = SpatialVec(SimTK::cross(pair.p_W - X_WB.p(), f_W), f_W);
    a.sample.point = i;
    a.sample.plane = j;
    a.sample.p_W = pair.p_contact_W;
    a.sample.f_W = f_W;
    a.sample.normal_force = pair.fn;
    applied_.push_back(a);
  }
  forces_valid_ = true;
}

int PointContactForce::Evaluate(const SimTK::State& state,
                                SimTK::Vector_<SimTK::SpatialVec>* body_forces,
                                std::vector<ContactSample>* samples) const {
  Gather(state);
  if (!forces_valid_) ComputeForces();
  int count = 0;
  for (const Applied& a : applied_) {
    if (body_forces != nullptr) (*body_forces)[a.body] += a.F;
    if (samples != nullptr && count < static_cast<int>(samples->size())) {
      (*samples)[count] = a.sample;
    }
    ++count;
  }
  return count;
}

void PointContactForce::UpdateAnchors(const SimTK::State& state) {
  Gather(state);
  forces_valid_ = false;
  const int num_planes = static_cast<int>(planes_.size());
  std::size_t next = 0;  // pairs_ is in (point, plane) order
  for (int i = 0; i < static_cast<int>(points_.size()); ++i) {
    for (int j = 0; j < num_planes; ++j) {
      const int k = i * num_planes + j;
      if (next == pairs_.size() || pairs_[next].point != i || pairs_[next].plane != j) {
        has_anchor_[k] = 0;
        continue;
      }
      const Pair& pair = pairs_[next++];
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

void PointContactForce::ResetAnchors() {
  std::fill(has_anchor_.begin(), has_anchor_.end(), 0);
  forces_valid_ = false;
}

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
