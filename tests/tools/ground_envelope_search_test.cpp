// The moving-ground envelope without a simulation: its LIPM bound against a
// hand calculation and against the pendulum integrated on a moving support,
// the trials' scenarios read back, the ridden verdict, a search on a fake
// trial function and the merge of its shards.
#include <cmath>

#include <gtest/gtest.h>

#include "mbc/envelope/ground.h"

namespace {

using mbc::envelope::GroundBoundM;
using mbc::envelope::GroundFamily;
using mbc::envelope::GroundKind;
using mbc::envelope::GroundOptions;

TEST(GroundBound, ByHand) {
  // T = 2 s: w = pi, k = pi^2 0.9 / 9.81 = 0.905470; A = 0.11 (1 + k) / k = 0.231484.
  EXPECT_NEAR(GroundBoundM(0.9, 0.11, 2.0), 0.231484, 1e-6);
  // T = 6 s: w = pi / 3, k = 0.100608; A = 0.11 * 1.100608 / 0.100608 = 1.203357.
  EXPECT_NEAR(GroundBoundM(0.9, 0.11, 6.0), 1.203357, 1e-5);
  // Slow motion needs almost no sway: the bound grows as T^2.
  EXPECT_GT(GroundBoundM(0.9, 0.11, 8.0), GroundBoundM(0.9, 0.11, 6.0));
}

/// Largest |x - x_p| over `periods` periods of the LIPM x'' = (g / z)(x - p)
/// with its ZMP p at the support x_p = A cos(w t), started on the periodic
/// orbit x = A cos(w t) / (1 + k) at rest, by RK4.
double LargestSway(double z, double amplitude, double period, int periods) {
  const double w = 2 * M_PI / period, g_z = 9.81 / z, k = w * w / g_z;
  double x = amplitude / (1 + k), v = 0, t = 0, largest = 0;
  const int steps = 20000 * periods;
  const double h = periods * period / steps;
  auto acc = [&](double tt, double xx) { return g_z * (xx - amplitude * std::cos(w * tt)); };
  for (int i = 0; i < steps; ++i) {
    const double k1x = v, k1v = acc(t, x);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(t + 0.5 * h, x + 0.5 * h * k1x);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(t + 0.5 * h, x + 0.5 * h * k2x);
    const double k4x = v + h * k3v, k4v = acc(t + h, x + h * k3x);
    x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    t += h;
    largest = std::max(largest, std::abs(x - amplitude * std::cos(w * t)));
  }
  return largest;
}

TEST(GroundBound, ThePendulumAtTheBoundSwaysByD) {
  // At the bound the CoM rides the support with its ZMP at the feet's
  // centre and stays within d of it, reaching d at the turning points.
  for (double period : {2.0, 4.0, 8.0}) {
    const double a = GroundBoundM(0.9, 0.1, period);
    // (The orbit is unstable: RK4's rounding grows as e^(sqrt(g/z) t), 1e-4 m in 8 s.)
    EXPECT_NEAR(LargestSway(0.9, a, period, 1), 0.1, 1e-3) << period;
    EXPECT_GT(LargestSway(0.9, 1.05 * a, period, 1), 0.104) << period;
  }
}

TEST(GroundFamilyTest, ParsesAndPrints) {
  GroundFamily f;
  ASSERT_TRUE(mbc::envelope::ParseGroundFamily("two-period-y", &f));
  EXPECT_EQ(f.kind, GroundKind::kTwoPeriod);
  EXPECT_EQ(f.axis, 1);
  EXPECT_EQ(mbc::envelope::ToString(f), "two-period-y");
  for (const char* bad : {"flat", "flat-z", "tilted-x", "-x", "flat-xy"}) {
    GroundFamily g;
    EXPECT_FALSE(mbc::envelope::ParseGroundFamily(bad, &g)) << bad;
  }
}

TEST(GroundScenarioTest, TrialsParseBack) {
  const mbc::Scenario base =
      mbc::LoadScenario(std::string(MBC_CONFIG_DIR) + "/scenarios/forward-push.yaml");
  GroundOptions opt;
  opt.incline_deg = -4;
  ASSERT_TRUE(mbc::envelope::ParseGroundFamily("rolled-y", &opt.family));
  mbc::Scenario s = mbc::ParseScenario(
      mbc::envelope::ScenarioYaml(mbc::envelope::GroundScenario(base, opt, 0.07, 3.0)), "trial");
  EXPECT_TRUE(s.pushes.empty());
  EXPECT_EQ(s.initial, mbc::InitialState::kAtRest);
  EXPECT_DOUBLE_EQ(s.duration_s, 2.5 * 3 + 1);
  for (const mbc::PlateSpec& p : s.plates) {
    EXPECT_EQ(p.roll_deg, -4);
    EXPECT_EQ(p.pitch_deg, 0);
    ASSERT_EQ(p.motion.size(), 1u);
    EXPECT_EQ(p.motion[0].axis[1], 1);
    EXPECT_EQ(p.motion[0].amplitude_m, 0.07);
    EXPECT_EQ(p.motion[0].phase_deg, 90) << "at rest at the turning point";
    EXPECT_EQ(p.motion[0].period_s, 3);
  }
  EXPECT_EQ(s.plates[0].friction, base.plates[0].friction);

  ASSERT_TRUE(mbc::envelope::ParseGroundFamily("opposed-x", &opt.family));
  s = mbc::envelope::GroundScenario(base, opt, 0.05, 2.0);
  EXPECT_EQ(s.plates[0].roll_deg, 0);
  EXPECT_EQ(s.plates[0].motion[0].axis[0], 1);
  EXPECT_EQ(s.plates[1].motion[0].phase_deg - s.plates[0].motion[0].phase_deg, 180);
  EXPECT_EQ(s.plates[0].motion[0].phase_deg, 0) << "at the mean: the feet at the nominal stance";
  EXPECT_EQ(s.initial, mbc::InitialState::kWithSupports) << "the plates move at t = 0";

  ASSERT_TRUE(mbc::envelope::ParseGroundFamily("two-period-x", &opt.family));
  s = mbc::envelope::GroundScenario(base, opt, 0.05, 2.0);
  EXPECT_EQ(s.plates[1].motion[0].period_s, 3.0);
  EXPECT_DOUBLE_EQ(s.duration_s, 2.5 * 3 + 1) << "the slower plate's periods";
}

TEST(RiddenVerdictTest, FirstFailingCriterion) {
  using mbc::envelope::RiddenVerdict;
  nlohmann::json s = {{"survived", true}, {"max_foot_slip_m", 0.01}, {"max_com_error_m", 0.1}};
  EXPECT_EQ(RiddenVerdict(s), "");
  s["max_com_error_m"] = 0.15;
  EXPECT_EQ(RiddenVerdict(s), "com_error");
  s["max_foot_slip_m"] = 0.02;
  EXPECT_EQ(RiddenVerdict(s), "slip");
  s["survived"] = false;
  EXPECT_EQ(RiddenVerdict(s), "fell");
  EXPECT_EQ(RiddenVerdict(nlohmann::json::object()), "fell");
}

TEST(GroundSearch, FakeTrialsFindTheThreshold) {
  // Ridden below 0.137 m; a 1 cm bracket on [0, 0.4] m.
  mbc::envelope::SearchResult r;
  ASSERT_TRUE(mbc::envelope::SearchLargestSurvived(
      0.4, 0.01, [](double a) { return a < 0.137 ? 1 : 0; }, {}, &r));
  EXPECT_LT(r.impulse_ns, 0.137);
  EXPECT_GE(r.falls_at_ns, 0.137);
  EXPECT_LE(r.falls_at_ns - r.impulse_ns, 0.01);
  EXPECT_TRUE(r.monotonic);
}

nlohmann::json Period(int index) {
  return {{"index", index}, {"period_s", 2.0 + index}, {"amplitude_m", 0.1 * index}};
}

TEST(GroundMerge, PeriodsOfShardsJoin) {
  const nlohmann::json common = {{"family", "flat-x"}, {"periods_total", 3}};
  nlohmann::json a = common, b = common;
  a["shard"] = "0/2";
  // json::array: a braced list of one object is that object itself to some
  // compilers (clang), an array of it to others (gcc).
  a["periods"] = nlohmann::json::array({Period(0), Period(2)});
  b["shard"] = "1/2";
  b["periods"] = nlohmann::json::array({Period(1)});
  const nlohmann::json m =
      mbc::envelope::MergeReports({a, b}, {"a", "b"}, "periods", "periods_total");
  ASSERT_EQ(m["periods"].size(), 3u);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(m["periods"][k], Period(k));
  EXPECT_FALSE(m.contains("shard"));
  b["family"] = "flat-y";
  EXPECT_THROW(mbc::envelope::MergeReports({a, b}, {"a", "b"}, "periods", "periods_total"),
               std::runtime_error);
}

}  // namespace
