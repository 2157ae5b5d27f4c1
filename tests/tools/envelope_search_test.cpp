// The envelope's bounds and its search, without a simulation: the
// ankle-strategy bound against a numerical integration of the linear
// inverted pendulum, and SearchLargestSurvived on survival functions whose
// answer is known, monotonic or not.
#include <cmath>
#include <map>
#include <vector>

#include <gtest/gtest.h>

#include "mbc/envelope/envelope.h"

namespace {

using mbc::envelope::AnkleBoundNs;
using mbc::envelope::CaptureBoundNs;
using mbc::envelope::SearchLargestSurvived;
using mbc::envelope::SearchResult;

/// Divergent component of motion ξ = x + ẋ/ω at the end of a push of force
/// `force` lasting `duration`, the CoP held at `d` from the CoM's start:
/// ẍ = ω² (x − d) + F/m from rest, by RK4 in small steps.
double DcmAfterPush(double mass, double z, double d, double force, double duration) {
  const double w2 = 9.81 / z;
  const int steps = 20000;
  const double h = duration / steps;
  double x = 0, v = 0;
  auto acc = [&](double xx) { return w2 * (xx - d) + force / mass; };
  for (int i = 0; i < steps; ++i) {
    const double k1x = v, k1v = acc(x);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x);
    x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
  return x + v / std::sqrt(w2);
}

TEST(EnvelopeBound, AnkleBoundLeavesTheDcmAtTheEdge) {
  const double m = 52, z = 0.9, half_x = 0.11, half_y = 0.15;
  for (double duration : {0.02, 0.1, 0.3}) {
    const double bound = AnkleBoundNs(m, z, 0.0, half_x, half_y, duration);
    // The largest constant force of this duration ends the push with ξ on the edge.
    EXPECT_NEAR(DcmAfterPush(m, z, half_x, bound / duration, duration), half_x, 1e-9) << duration;
    EXPECT_GT(DcmAfterPush(m, z, half_x, 1.01 * bound / duration, duration), half_x) << duration;
  }
  // Sideways the nearer edge in that direction limits, as for the capture bound.
  const double side = AnkleBoundNs(m, z, M_PI / 2, half_x, half_y, 0.1);
  EXPECT_NEAR(DcmAfterPush(m, z, half_y, side / 0.1, 0.1), half_y, 1e-9);
}

/// Whether the pendulum, pushed by `impulse` spread evenly over `duration`
/// with the CoP at `d` from the push's start on, turns back (its CoM velocity
/// reaches zero) before its CoM passes the edge: ẍ = ω²(x − d) + F/m from
/// rest, by RK4 in steps of duration / 1000 (the push ends on a step), for at
/// most 20 s.
bool TurnsBack(double mass, double z, double d, double impulse, double duration) {
  const double w2 = 9.81 / z;
  const int push_steps = 1000;
  const double h = duration / push_steps;
  double x = 0, v = 0;
  for (int k = 0; h * k < 20; ++k) {
    const double f = k < push_steps ? impulse / duration / mass : 0.0;
    auto acc = [&](double xx) { return w2 * (xx - d) + f; };
    const double k1x = v, k1v = acc(x);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x);
    x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (k >= push_steps && v <= 0) return true;
    if (x > d) return false;
  }
  ADD_FAILURE() << "undecided after 20 s at " << impulse << " N s";
  return false;
}

TEST(EnvelopeBound, AnkleBoundIsTheLargestImpulseWhosePendulumTurnsBack) {
  // The largest impulse found by bisection on the integrated pendulum alone,
  // without the divergent component of motion.
  const double m = 52, z = 0.922, d = 0.11;
  for (double duration : {0.05, 0.1, 0.2}) {
    double lo = 0, hi = 3 * CaptureBoundNs(m, z, 0, d, 0.15);
    while (hi - lo > 1e-4) {
      const double mid = 0.5 * (lo + hi);
      (TurnsBack(m, z, d, mid, duration) ? lo : hi) = mid;
    }
    EXPECT_NEAR(0.5 * (lo + hi), AnkleBoundNs(m, z, 0, d, 0.15, duration), 1e-3) << duration;
  }
}

TEST(EnvelopeBound, AnkleBoundTendsToTheCaptureBound) {
  const double m = 52, z = 0.9;
  for (double angle : {0.0, 0.7, M_PI / 2, 2.5}) {
    const double instant = CaptureBoundNs(m, z, angle, 0.11, 0.06);
    EXPECT_NEAR(AnkleBoundNs(m, z, angle, 0.11, 0.06, 1e-9), instant, 1e-8 * instant);
    EXPECT_NEAR(AnkleBoundNs(m, z, angle, 0.11, 0.06, 0.0), instant, 1e-12 * instant);
  }
  // A 0.1 s push: the capture bound times ωT / (1 − e^(−ωT)), ω = √(9.81 / 0.9).
  const double w = std::sqrt(9.81 / 0.9);
  EXPECT_NEAR(AnkleBoundNs(m, z, 0, 0.11, 0.06, 0.1) / CaptureBoundNs(m, z, 0, 0.11, 0.06),
              0.1 * w / (1 - std::exp(-0.1 * w)), 1e-12);
}

/// Runs the search on `survives`, recording every trial, and checks what its
/// result must say of those trials whatever the survival function is.
SearchResult SearchAndCheck(
    const std::function<bool(double)>& survives, double max_impulse, double tolerance,
    std::map<double, bool>* trials,
    const std::vector<double>& probes = std::vector<double>(mbc::envelope::kProbeFractions.begin(),
                                                            mbc::envelope::kProbeFractions.end())) {
  SearchResult r;
  EXPECT_TRUE(SearchLargestSurvived(
      max_impulse, tolerance,
      [&](double x) {
        EXPECT_EQ(trials->count(x), 0u) << "impulse " << x << " tried twice";
        EXPECT_GT(x, 0);
        EXPECT_LT(x, max_impulse);
        (*trials)[x] = survives(x);
        return (*trials)[x] ? 1 : 0;
      },
      {}, &r, probes));
  EXPECT_EQ(r.trials, static_cast<int>(trials->size()));
  double smallest_fall = max_impulse, largest_survivor = 0;
  for (const auto& [x, ok] : *trials) {
    if (ok) largest_survivor = std::max(largest_survivor, x);
    if (!ok) smallest_fall = std::min(smallest_fall, x);
    if (x <= r.impulse_ns) {
      EXPECT_TRUE(ok) << "a trial at " << x << " below the answer fell";
    }
  }
  EXPECT_EQ(r.falls_at_ns, smallest_fall);
  EXPECT_EQ(r.largest_survived_ns, largest_survivor);
  EXPECT_EQ(r.monotonic, largest_survivor < smallest_fall);
  EXPECT_LE(r.falls_at_ns - r.impulse_ns, tolerance);
  if (r.impulse_ns > 0) {
    EXPECT_TRUE(trials->at(r.impulse_ns));
  }
  return r;
}

TEST(EnvelopeSearch, MonotonicSurvivalIsBracketedToTheTolerance) {
  std::map<double, bool> trials;
  const SearchResult r = SearchAndCheck([](double x) { return x < 18.1; }, 60, 0.5, &trials);
  EXPECT_LE(r.impulse_ns, 18.1);
  EXPECT_GT(r.falls_at_ns, 18.1);
  EXPECT_TRUE(r.monotonic);
  // Each probe below the answer was tried, and survived.
  for (double f : mbc::envelope::kProbeFractions) EXPECT_TRUE(trials.at(f * r.impulse_ns));
}

TEST(EnvelopeSearch, AFallBelowTheBisectionsAnswerIsFoundAndReported) {
  // Falls above 20 N s and in a window just below where the bisection closes.
  auto survives = [](double x) { return x < 20 && !(x > 18.3 && x < 18.6); };
  std::map<double, bool> trials;
  const SearchResult r = SearchAndCheck(survives, 60, 1.0, &trials);
  EXPECT_LT(r.impulse_ns, 18.3);
  EXPECT_GT(r.falls_at_ns, 18.3);
  EXPECT_LT(r.falls_at_ns, 18.6);
  EXPECT_FALSE(r.monotonic) << "it survived " << r.largest_survived_ns << " N s, above the fall";
  EXPECT_GT(r.largest_survived_ns, 18.6);
}

// Survival with a narrow window of falls below impulses that survive, as the
// forward push has near its limit (docs/results.md): here 17.5 and 18.125 N s
// survive, 17.8125 and 18.75 N s fall, so a search up to 40 N s with a 1 N s
// bracket meets 18.125 and stops there, and one up to 60 meets 17.8125 and
// answers 16.875.
bool ForwardLikeSurvives(double x) { return x < 18.5 && !(x > 17.7 && x < 17.9); }

TEST(EnvelopeSearch, WithoutProbesTheAnswerDependsOnWhereTheBisectionLands) {
  std::map<double, bool> to40, to60;
  const SearchResult r40 = SearchAndCheck(ForwardLikeSurvives, 40, 1.0, &to40, {});
  const SearchResult r60 = SearchAndCheck(ForwardLikeSurvives, 60, 1.0, &to60, {});
  EXPECT_EQ(r40.impulse_ns, 18.125);
  EXPECT_EQ(r40.falls_at_ns, 18.75);
  EXPECT_EQ(r60.impulse_ns, 16.875);
  EXPECT_EQ(r60.falls_at_ns, 17.8125);
  // Plain bisection: ceil(log2(range / tolerance)) trials, each a midpoint.
  EXPECT_EQ(r40.trials, 6);
  EXPECT_EQ(r60.trials, 6);
  // Neither saw a survivor above a fall.
  EXPECT_TRUE(r40.monotonic);
  EXPECT_TRUE(r60.monotonic);
}

TEST(EnvelopeSearch, ProbesCloseToTheAnswerFindTheFallBelowIt) {
  // The default probes (97 % of 18.125 is 17.58) step over the narrow window
  // of falls; of probes at 99 and 98 % (17.94, 17.76) the second lands in it.
  std::map<double, bool> coarse, fine;
  const SearchResult rc = SearchAndCheck(ForwardLikeSurvives, 40, 1.0, &coarse);
  EXPECT_EQ(rc.impulse_ns, 18.125);
  const SearchResult rf = SearchAndCheck(ForwardLikeSurvives, 40, 1.0, &fine, {0.99, 0.98});
  EXPECT_FALSE(rf.monotonic);
  EXPECT_EQ(rf.largest_survived_ns, 18.125);
  EXPECT_GT(rf.falls_at_ns, 17.7);
  EXPECT_LT(rf.falls_at_ns, 17.9);
  EXPECT_EQ(rf.impulse_ns, 17.5) << "the largest survivor below the fall";
  // Both searches now report a fall in the window, and the answer of the one
  // up to 40 is no longer above the one up to 60.
  std::map<double, bool> to60;
  const SearchResult r60 = SearchAndCheck(ForwardLikeSurvives, 60, 1.0, &to60, {0.99, 0.98});
  EXPECT_LT(r60.falls_at_ns, 17.9);
  EXPECT_LE(r60.impulse_ns, rf.impulse_ns);
}

TEST(EnvelopeSearch, ProbeFractionsParse) {
  std::vector<double> f = {0.5};
  EXPECT_TRUE(mbc::envelope::ParseProbeFractions("0.9,0.97,0.7", &f));
  EXPECT_EQ(f, (std::vector<double>{0.97, 0.9, 0.7})) << "largest first";
  EXPECT_TRUE(mbc::envelope::ParseProbeFractions("none", &f));
  EXPECT_TRUE(f.empty());
  f = {0.5};
  for (const char* bad : {"", "1", "0", "-0.5", "0.9,", ",0.9", "0.9,,0.8", "0.9x", "abc", "nan"}) {
    EXPECT_FALSE(mbc::envelope::ParseProbeFractions(bad, &f)) << bad;
    EXPECT_EQ(f, std::vector<double>{0.5}) << bad;
  }
}

TEST(EnvelopeSearch, TheReportSaysWhichProbesTheSearchTried) {
  mbc::envelope::EnvelopeOptions options;
  options.probe_fractions = {0.99, 0.5};
  options.push_duration_s = 0.2;
  mbc::envelope::DirectionResult r;
  r.impulse_ns = 10;
  r.falls_at_ns = 11;
  r.largest_survived_ns = 12;
  r.monotonic = false;
  const nlohmann::json report = mbc::envelope::EnvelopeReport(options, {r}, 52, 0.9, 0.11, 0.15);
  EXPECT_EQ(report["probe_fractions"], nlohmann::json({0.99, 0.5}));
  const nlohmann::json& d = report["directions"][0];
  EXPECT_EQ(d["largest_survived_ns"], 12.0);
  EXPECT_EQ(d["monotonic"], false);
  EXPECT_DOUBLE_EQ(d["ankle_bound_ns"].get<double>(), AnkleBoundNs(52, 0.9, 0, 0.11, 0.15, 0.2));
  EXPECT_DOUBLE_EQ(d["capture_bound_ns"].get<double>(), CaptureBoundNs(52, 0.9, 0, 0.11, 0.15));
}

TEST(EnvelopeSearch, NothingSurvivesAndNothingFalls) {
  std::map<double, bool> none, all;
  const SearchResult fell = SearchAndCheck([](double) { return false; }, 40, 1, &none);
  EXPECT_EQ(fell.impulse_ns, 0);
  EXPECT_LE(fell.falls_at_ns, 1);
  const SearchResult held = SearchAndCheck([](double) { return true; }, 40, 1, &all);
  EXPECT_EQ(held.falls_at_ns, 40) << "no fall: the search's upper end";
  EXPECT_GE(held.impulse_ns, 39);
  EXPECT_TRUE(held.monotonic);
}

TEST(EnvelopeSearch, ATrialThatCannotRunStopsTheSearch) {
  SearchResult r;
  int calls = 0;
  EXPECT_FALSE(SearchLargestSurvived(
      60, 0.5, [&](double) { return ++calls == 3 ? 2 : 1; }, {}, &r));
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(r.trials, 2);
}

TEST(EnvelopeSearch, TheSameTrialsGiveTheSameAnswer) {
  auto survives = [](double x) { return x < 13.7 || (x > 15 && x < 15.5); };
  std::map<double, bool> a, b;
  const SearchResult ra = SearchAndCheck(survives, 60, 0.25, &a);
  const SearchResult rb = SearchAndCheck(survives, 60, 0.25, &b);
  EXPECT_EQ(a, b);
  EXPECT_EQ(ra.impulse_ns, rb.impulse_ns);
  EXPECT_EQ(ra.falls_at_ns, rb.falls_at_ns);
}

}  // namespace
