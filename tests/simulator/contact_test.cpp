// Contact and plate physics on a rigid box, checked against hand formulas.
#include <gtest/gtest.h>

#include <cmath>

#include "mbc/simulator/world.h"

namespace mbc {
namespace sim {
namespace {

using SimTK::Transform;
using SimTK::Vec3;

constexpr double kG = 9.81;
constexpr double kPeriod = 0.001;

// A 1 kg box 0.2 x 0.1 x 0.1 m resting on one plate, its bottom corners the
// contact points; stepped like the simulator (anchors once per period).
class BoxOnPlate {
 public:
  explicit BoxOnPlate(const PlateSpec& plate) {
    ContactParams params;
    plate_ = AddSupportPlate(&matter_, plate, Vec3(0), params);
    SimTK::Force::UniformGravity(forces_, matter_, Vec3(0, 0, -kG));
    const Vec3 half(0.1, 0.05, 0.05);
    SimTK::Body::Rigid body(
        SimTK::MassProperties(1.0, Vec3(0), SimTK::UnitInertia::brick(half[0], half[1], half[2])));
    box_ = SimTK::MobilizedBody::Free(matter_.updGround(), Transform(), body, Transform());
    std::vector<ContactPlane> planes(2);
    planes[0].body = SimTK::GroundIndex;
    planes[1].body = plate_.getMobilizedBodyIndex();
    planes[1].finite = true;
    planes[1].half_length = 10.0;
    planes[1].half_width = 10.0;
    planes[1].friction = plate.friction;
    std::vector<ContactPoint> points;
    for (int sx = -1; sx <= 1; sx += 2) {
      for (int sy = -1; sy <= 1; sy += 2) {
        ContactPoint p;
        p.body = box_.getMobilizedBodyIndex();
        p.station = Vec3(sx * half[0], sy * half[1], -half[2]);
        p.own_plane = 1;
        p.foot = 0;
        points.push_back(p);
      }
    }
    contact_ = new PointContactForce(matter_, params, planes, points);
    SimTK::Force::Custom(forces_, contact_);
    SimTK::State state = system_.realizeTopology();
    system_.realizeModel(state);
    system_.realize(state, SimTK::Stage::Time);
    system_.prescribe(state);  // the plate where its motion puts it at t = 0
    system_.realize(state, SimTK::Stage::Velocity);
    // Resting on the plate, bottom face on its surface, moving with it.
    const Transform X_WP = plate_.getBodyTransform(state);
    const SimTK::SpatialVec V_P = plate_.getBodyVelocity(state);
    const Transform X_WB = X_WP * Transform(Vec3(0, 0, half[2]));
    box_.setQToFitTransform(state, X_WB);
    system_.realize(state, SimTK::Stage::Position);
    const Vec3 r = X_WB.p() - X_WP.p();
    box_.setUToFitVelocity(state, SimTK::SpatialVec(V_P[0], V_P[1] + SimTK::cross(V_P[0], r)));
    integ_ = MakeIntegrator(IntegratorKind::kRungeKutta3, 1e-4, system_);
    integ_->initialize(state);
  }

  void Run(double duration) {
    const long n = std::lround(duration / kPeriod);
    for (long i = 0; i < n; ++i) {
      ++steps_;
      ASSERT_TRUE(StepExactlyTo(integ_.get(), steps_ * kPeriod));
      system_.realize(integ_->getState(), SimTK::Stage::Velocity);
      contact_->UpdateAnchors(integ_->getState());
      integ_->updAdvancedState().invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);
      integ_->reinitialize(SimTK::Stage::Dynamics, false);
    }
  }

  const SimTK::State& state() const { return integ_->getState(); }
  // Box origin in the plate frame.
  Vec3 p_P() const {
    return ~plate_.getBodyTransform(state()) * box_.getBodyOriginLocation(state());
  }
  // Box velocity relative to the plate, plate axes.
  Vec3 v_P() const {
    return ~plate_.getBodyRotation(state()) *
           (box_.getBodyOriginVelocity(state()) - plate_.getBodyOriginVelocity(state()));
  }
  const SimTK::MobilizedBody& plate() const { return plate_; }

 private:
  SimTK::MultibodySystem system_;
  SimTK::SimbodyMatterSubsystem matter_{system_};
  SimTK::GeneralForceSubsystem forces_{system_};
  SimTK::MobilizedBody plate_;
  SimTK::MobilizedBody box_;
  PointContactForce* contact_ = nullptr;
  std::unique_ptr<SimTK::Integrator> integ_;
  long steps_ = 0;
};

TEST(Contact, BoxStaysPutOnTenDegreeInclineAtMu08) {
  PlateSpec plate;
  plate.pitch_deg = 10.0;
  plate.friction = 0.8;
  BoxOnPlate box(plate);
  box.Run(0.5);  // settle into the contact
  const Vec3 p0 = box.p_P();
  // Resting: penetration k d^1.5 = m g cos(theta) / 4 per corner.
  const double d = std::pow(kG * std::cos(10.0 * SimTK::Pi / 180) / 4 / 5e6, 2.0 / 3.0);
  EXPECT_NEAR(p0[2], 0.05 - d, 2e-6);
  box.Run(5.0);
  const Vec3 p1 = box.p_P();
  const double creep = std::hypot(p1[0] - p0[0], p1[1] - p0[1]);
  EXPECT_LT(creep, 1e-3);
  RecordProperty("creep_m", std::to_string(creep));
  EXPECT_LT(creep, 1e-6) << "the spring friction holds without creep";
}

TEST(Contact, BoxSlidesAtMu01WithCoulombAcceleration) {
  PlateSpec plate;
  plate.pitch_deg = 10.0;
  plate.friction = 0.1;
  BoxOnPlate box(plate);
  box.Run(0.2);
  const double v0 = box.v_P()[0];
  box.Run(0.5);
  const double v1 = box.v_P()[0];
  const double theta = 10.0 * SimTK::Pi / 180;
  // Pitch +10 deg about y: the plate's x axis points down the slope.
  const double expected = kG * (std::sin(theta) - 0.1 * std::cos(theta));
  const double a = (v1 - v0) / 0.5;
  EXPECT_NEAR(a, expected, 0.05 * expected);
  RecordProperty("acceleration", std::to_string(a));
  EXPECT_GT(v1, 0.0);
}

TEST(Contact, MovingPlateFollowsItsSinusoid) {
  PlateSpec plate;
  plate.roll_deg = 5.0;
  plate.pitch_deg = -10.0;
  plate.motion.resize(1);
  plate.motion[0].translates = true;
  plate.motion[0].axis = {0.6, 0.8, 0.0};
  plate.motion[0].amplitude_m = 0.05;
  plate.motion[0].period_s = 2.0;
  plate.motion[0].phase_deg = 30.0;
  plate.friction = 0.8;
  BoxOnPlate box(plate);
  const SimTK::Rotation R_WP = PlateRotation(plate);
  const Vec3 axis_W = R_WP * Vec3(0.6, 0.8, 0.0);
  const double omega = 2 * SimTK::Pi / 2.0;
  const double phase = 30.0 * SimTK::Pi / 180;
  Vec3 p_box0(0);
  for (int k = 0; k <= 8; ++k) {
    box.Run(k == 0 ? 0.3 : 0.5);
    const double t = box.state().getTime();
    const Vec3 expected = 0.05 * std::sin(omega * t + phase) * axis_W;
    const Vec3 p = box.plate().getBodyOriginLocation(box.state());
    EXPECT_LT((p - expected).norm(), 1e-9) << "t = " << t;
    const Vec3 expected_v = 0.05 * omega * std::cos(omega * t + phase) * axis_W;
    EXPECT_LT((box.plate().getBodyOriginVelocity(box.state()) - expected_v).norm(), 1e-9);
    EXPECT_LT((box.plate().getBodyRotation(box.state()).asMat33() - R_WP.asMat33()).norm(), 1e-12);
    // The box rides along without slipping.
    const Vec3 p_box = box.p_P();
    if (k == 0) p_box0 = p_box;
    EXPECT_LT(std::hypot(p_box[0] - p_box0[0], p_box[1] - p_box0[1]), 1e-4) << "t = " << t;
  }
}

// A plate alone, its motion evaluated at any time without integrating.
class PlateAlone {
 public:
  explicit PlateAlone(const PlateSpec& plate) {
    plate_ = AddSupportPlate(&matter_, plate, p_W0_, ContactParams());
    state_ = system_.realizeTopology();
    system_.realizeModel(state_);
  }
  void At(double t) {
    state_.setTime(t);
    system_.prescribe(state_);
    system_.realize(state_, SimTK::Stage::Acceleration);
  }
  const SimTK::MobilizedBody& plate() const { return plate_; }
  const SimTK::State& state() const { return state_; }
  static Vec3 p_W0() { return Vec3(0.1, -0.2, 0.05); }

 private:
  SimTK::MultibodySystem system_;
  SimTK::SimbodyMatterSubsystem matter_{system_};
  SimTK::MobilizedBody plate_;
  SimTK::State state_;
  const Vec3 p_W0_ = p_W0();
};

// The plate's pose by the formula of docs/scenarios.md:
// R_WP = R_WP0 Ry(sum pitch_i s_i) Rx(sum roll_i s_i),
// p_WP = p_W0 + R_WP0 sum amplitude_i s_i axis_i, s_i = sin(2 pi t / T_i + phi_i).
Transform PlateFormula(const PlateSpec& plate, double t) {
  double roll = 0.0, pitch = 0.0;
  Vec3 d_P(0);
  for (const PlateMotion& m : plate.motion) {
    const double s = std::sin(2 * SimTK::Pi * t / m.period_s + m.phase_deg * SimTK::Pi / 180);
    roll += m.roll_amplitude_deg * SimTK::Pi / 180 * s;
    pitch += m.pitch_amplitude_deg * SimTK::Pi / 180 * s;
    if (m.translates) d_P += m.amplitude_m * s * Vec3(m.axis[0], m.axis[1], m.axis[2]);
  }
  const SimTK::Rotation R_WP0 = PlateRotation(plate);
  const SimTK::Rotation R =
      R_WP0 * SimTK::Rotation(pitch, SimTK::YAxis) * SimTK::Rotation(roll, SimTK::XAxis);
  return Transform(R, PlateAlone::p_W0() + R_WP0 * d_P);
}

// Spatial velocity (angular, linear of the origin) of a moving pose by central
// differences of `pose` with step h.
template <class Pose>
SimTK::SpatialVec CentralDifference(const Pose& pose, double t, double h) {
  const Transform a = pose(t - h), b = pose(t + h);
  const SimTK::Vec4 aa = (b.R() * ~a.R()).convertRotationToAngleAxis();
  return SimTK::SpatialVec(aa[0] / (2 * h) * Vec3(aa[1], aa[2], aa[3]), (b.p() - a.p()) / (2 * h));
}

PlateSpec RockingPlate() {
  PlateSpec plate;
  plate.roll_deg = 5.0;
  plate.pitch_deg = -10.0;
  plate.motion.resize(3);
  plate.motion[0].translates = true;  // heave with roll and pitch
  plate.motion[0].axis = {0.0, 0.0, 1.0};
  plate.motion[0].amplitude_m = 0.03;
  plate.motion[0].roll_amplitude_deg = 4.0;
  plate.motion[0].pitch_amplitude_deg = 6.0;
  plate.motion[0].period_s = 2.0;
  plate.motion[0].phase_deg = 30.0;
  plate.motion[1].translates = true;  // surge with a faster pitch
  plate.motion[1].axis = {0.6, 0.0, 0.8};
  plate.motion[1].amplitude_m = 0.02;
  plate.motion[1].pitch_amplitude_deg = 3.0;
  plate.motion[1].period_s = 0.7;
  plate.motion[1].phase_deg = -50.0;
  plate.motion[2].roll_amplitude_deg = 2.0;  // roll alone
  plate.motion[2].period_s = 1.3;
  return plate;
}

TEST(Contact, RotatingPlateFollowsTheSumOfItsSinusoids) {
  const PlateSpec plate = RockingPlate();
  PlateAlone alone(plate);
  const auto formula = [&](double t) { return PlateFormula(plate, t); };
  for (double t : {0.0, 0.37, 1.1, 2.9, 5.55}) {
    alone.At(t);
    const Transform X = alone.plate().getBodyTransform(alone.state());
    const Transform X_ref = formula(t);
    EXPECT_LT((X.R().asMat33() - X_ref.R().asMat33()).norm(), 1e-9) << "t = " << t;
    EXPECT_LT((X.p() - X_ref.p()).norm(), 1e-9) << "t = " << t;
    // Velocity against differences of the formula (error ~ h^2 |d3x/dt3|).
    const SimTK::SpatialVec V = alone.plate().getBodyVelocity(alone.state());
    const SimTK::SpatialVec V_ref = CentralDifference(formula, t, 1e-5);
    EXPECT_LT((V[0] - V_ref[0]).norm(), 1e-7) << "t = " << t;
    EXPECT_LT((V[1] - V_ref[1]).norm(), 1e-7) << "t = " << t;
    // Acceleration against differences of Simbody's own velocities.
    const SimTK::SpatialVec A = alone.plate().getBodyAcceleration(alone.state());
    const double h = 1e-5;
    alone.At(t - h);
    const SimTK::SpatialVec Va = alone.plate().getBodyVelocity(alone.state());
    alone.At(t + h);
    const SimTK::SpatialVec Vb = alone.plate().getBodyVelocity(alone.state());
    EXPECT_LT((A[0] - (Vb[0] - Va[0]) / (2 * h)).norm(), 1e-6) << "t = " << t;
    EXPECT_LT((A[1] - (Vb[1] - Va[1]) / (2 * h)).norm(), 1e-6) << "t = " << t;
  }
}

TEST(Contact, OneTranslationGivesTheSamePlateEitherWay) {
  // One translation is a Slider; the same term with a zero-amplitude second
  // term goes through the Bushing. Both follow the formula.
  PlateSpec slider;
  slider.roll_deg = -4.0;
  slider.pitch_deg = 12.0;
  slider.motion.resize(1);
  slider.motion[0].translates = true;
  slider.motion[0].axis = {0.6, 0.8, 0.0};
  slider.motion[0].amplitude_m = 0.5;
  slider.motion[0].period_s = 5.0;
  slider.motion[0].phase_deg = 90.0;
  PlateSpec bushing = slider;
  bushing.motion.resize(2);
  bushing.motion[1].pitch_amplitude_deg = 0.0;
  bushing.motion[1].roll_amplitude_deg = 0.0;
  PlateAlone a(slider), b(bushing);
  for (double t : {0.0, 0.8, 3.3}) {
    a.At(t);
    b.At(t);
    const Transform X_ref = PlateFormula(slider, t);
    for (const PlateAlone* p : {&a, &b}) {
      const Transform X = p->plate().getBodyTransform(p->state());
      EXPECT_LT((X.R().asMat33() - X_ref.R().asMat33()).norm(), 1e-12) << "t = " << t;
      EXPECT_LT((X.p() - X_ref.p()).norm(), 1e-12) << "t = " << t;
    }
    EXPECT_LT(
        (a.plate().getBodyOriginVelocity(a.state()) - b.plate().getBodyOriginVelocity(b.state()))
            .norm(),
        1e-12);
  }
}

TEST(Contact, BoxRidesARockingPlate) {
  PlateSpec plate;
  plate.motion.resize(1);
  plate.motion[0].pitch_amplitude_deg = 5.0;
  plate.motion[0].period_s = 2.0;
  plate.friction = 0.8;
  BoxOnPlate box(plate);
  const Vec3 p_box0 = box.p_P();
  for (int k = 0; k < 6; ++k) {
    box.Run(0.5);
    const Vec3 p_box = box.p_P();
    EXPECT_LT(std::hypot(p_box[0] - p_box0[0], p_box[1] - p_box0[1]), 1e-4)
        << "t = " << box.state().getTime();
  }
}

}  // namespace
}  // namespace sim
}  // namespace mbc
