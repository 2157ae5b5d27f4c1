// The fault injector's relay logic with its clock given: drop fractions,
// latency bounds, duplicates, reordering, blackout windows, seeded
// repeatability, and corruption that the receivers reject.
#include "mbc/faults/fault_relay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "mbc/bus/inbox.h"
#include "mbc/bus/seal.h"
#include "mbc/controller_service/state_check.h"
#include "mbc/lcmt_joint_command.hpp"
#include "mbc/lcmt_robot_state.hpp"

namespace mbc::faults {
namespace {

constexpr double kPeriod = 0.001;

/// A message like ours: 8 bytes of fingerprint, utime (big-endian), then k.
std::vector<std::uint8_t> Message(std::int64_t k, double t_s) {
  std::vector<std::uint8_t> m(24, 0xAB);
  const auto u = static_cast<std::uint64_t>(std::llround(t_s * 1e6));
  for (int i = 0; i < 8; ++i) m[8 + i] = static_cast<std::uint8_t>(u >> (56 - 8 * i));
  for (int i = 0; i < 8; ++i) {
    m[16 + i] = static_cast<std::uint8_t>(static_cast<std::uint64_t>(k) >> (56 - 8 * i));
  }
  return m;
}

std::int64_t IndexOf(const std::vector<std::uint8_t>& m) {
  std::uint64_t k = 0;
  for (int i = 16; i < 24; ++i) k = (k << 8) | m[i];
  return static_cast<std::int64_t>(k);
}

struct Out {
  Link link;
  std::int64_t k;
  double at;
  std::vector<std::uint8_t> bytes;
};

/// Offers n messages on `link` at 1 kHz (message time = arrival time) and
/// collects every delivery with its time, stepping the clock by 10 us.
std::vector<Out> Drive(FaultRelay* relay, int n, Link link = Link::kState,
                       bool interleave_other = false) {
  std::vector<Out> out;
  Delivery d;
  const double end = n * kPeriod + 0.5;
  int next = 0;
  for (double t = 0; t < end; t += 1e-5) {
    while (next < n && next * kPeriod <= t) {
      const std::vector<std::uint8_t> m = Message(next, next * kPeriod);
      relay->Offer(link, m.data(), m.size(), next * kPeriod);
      if (interleave_other) {
        const Link other = link == Link::kState ? Link::kCommand : Link::kState;
        relay->Offer(other, m.data(), m.size(), next * kPeriod);
      }
      ++next;
    }
    while (relay->PopDue(t, &d)) {
      if (d.link == link) out.push_back({d.link, IndexOf(d.bytes), t, d.bytes});
    }
  }
  EXPECT_EQ(relay->pending(), 0u);
  return out;
}

FaultSpec Spec(const std::string& text) { return ParseFaultSpec(text); }

TEST(FaultRelay, NoFaultsRelaysEverythingAtOnceInOrder) {
  FaultRelay relay(Spec("seed=1"));
  const std::vector<Out> out = Drive(&relay, 1000);
  ASSERT_EQ(out.size(), 1000u);
  for (int k = 0; k < 1000; ++k) {
    EXPECT_EQ(out[k].k, k);
    EXPECT_NEAR(out[k].at, k * kPeriod, 1.1e-5);
  }
  EXPECT_EQ(relay.counters(Link::kState).delivered, 1000);
  EXPECT_EQ(relay.counters(Link::kCommand).received, 0);
}

TEST(FaultRelay, DropsTheGivenFraction) {
  FaultRelay relay(Spec("state.drop=0.1,seed=7"));
  const int n = 100000;
  std::vector<std::uint8_t> m = Message(0, 0);
  Delivery d;
  for (int k = 0; k < n; ++k) {
    relay.Offer(Link::kState, m.data(), m.size(), 0);
    while (relay.PopDue(0, &d)) {
    }
  }
  const LinkCounters& c = relay.counters(Link::kState);
  EXPECT_EQ(c.received, n);
  EXPECT_EQ(c.dropped + c.delivered, n);
  // Binomial standard deviation sqrt(n p (1 - p)) = 95 messages; within 5 of them.
  EXPECT_NEAR(static_cast<double>(c.dropped) / n, 0.1, 0.005);
}

TEST(FaultRelay, SameSeedSameFateOtherSeedOtherFate) {
  auto survivors = [](const std::string& spec) {
    FaultRelay relay(Spec(spec));
    std::vector<std::int64_t> ks;
    for (const Out& o : Drive(&relay, 2000)) ks.push_back(o.k);
    return ks;
  };
  EXPECT_EQ(survivors("state.drop=0.2,seed=5"), survivors("state.drop=0.2,seed=5"));
  EXPECT_NE(survivors("state.drop=0.2,seed=5"), survivors("state.drop=0.2,seed=6"));
}

TEST(FaultRelay, OneLinksFateDoesNotDependOnTheOtherLinksTraffic) {
  FaultRelay alone(Spec("command.drop=0.3,command.jitter=0-5ms,state.drop=0.5,seed=11"));
  FaultRelay shared(Spec("command.drop=0.3,command.jitter=0-5ms,state.drop=0.5,seed=11"));
  const std::vector<Out> a = Drive(&alone, 3000, Link::kCommand, false);
  const std::vector<Out> b = Drive(&shared, 3000, Link::kCommand, true);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].k, b[i].k);
    EXPECT_DOUBLE_EQ(a[i].at, b[i].at);
  }
  EXPECT_GT(shared.counters(Link::kState).dropped, 1000);
}

TEST(FaultRelay, JitterStaysWithinItsBoundsAndReorders) {
  FaultRelay relay(Spec("command.delay=1ms,command.jitter=0-5ms,seed=3"));
  const int n = 5000;
  const std::vector<Out> out = Drive(&relay, n, Link::kCommand);
  ASSERT_EQ(out.size(), static_cast<std::size_t>(n));
  double sum = 0, lo = 1, hi = 0;
  int inversions = 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double latency = out[i].at - out[i].k * kPeriod;
    lo = std::min(lo, latency);
    hi = std::max(hi, latency);
    sum += latency;
    if (i > 0 && out[i].k < out[i - 1].k) ++inversions;
  }
  // Delivered on the first 10 us step at or after its due time.
  EXPECT_GE(lo, 0.001 - 1e-9);
  EXPECT_LE(hi, 0.006 + 1.1e-5);
  EXPECT_NEAR(sum / n, 0.0035, 0.0001);  // uniform: 1 ms + 2.5 ms on average
  EXPECT_LT(lo, 0.0011);
  EXPECT_GT(hi, 0.0059);
  EXPECT_GT(inversions, 100);  // independent latencies overtake one another
  EXPECT_LE(relay.counters(Link::kCommand).max_latency_s, 0.006);
}

TEST(FaultRelay, NothingGoesOutBeforeItIsDue) {
  FaultRelay relay(Spec("state.delay=2ms"));
  const std::vector<std::uint8_t> m = Message(0, 0);
  relay.Offer(Link::kState, m.data(), m.size(), 1.0);
  Delivery d;
  EXPECT_DOUBLE_EQ(relay.NextDue(), 1.002);
  EXPECT_FALSE(relay.PopDue(1.0019, &d));
  EXPECT_TRUE(relay.PopDue(1.002, &d));
  EXPECT_EQ(d.bytes, m);
  EXPECT_TRUE(std::isinf(relay.NextDue()));
}

TEST(FaultRelay, DuplicatesFollowTheirOriginal) {
  FaultRelay relay(Spec("state.duplicate=0.2,seed=4"));
  const std::vector<Out> out = Drive(&relay, 10000);
  const LinkCounters& c = relay.counters(Link::kState);
  EXPECT_NEAR(static_cast<double>(c.duplicated) / 10000, 0.2, 0.02);
  EXPECT_EQ(out.size(), static_cast<std::size_t>(10000 + c.duplicated));
  int copies = 0;
  for (std::size_t i = 1; i < out.size(); ++i) {
    ASSERT_GE(out[i].k, out[i - 1].k);  // in order
    if (out[i].k == out[i - 1].k) {
      ++copies;
      EXPECT_EQ(out[i].bytes, out[i - 1].bytes);
    }
  }
  EXPECT_EQ(copies, c.duplicated);
}

TEST(FaultRelay, ReorderedMessagesComeRightAfterTheirSuccessor) {
  FaultRelay relay(Spec("state.reorder=0.1,seed=8"));
  const std::vector<Out> out = Drive(&relay, 10000);
  const LinkCounters& c = relay.counters(Link::kState);
  ASSERT_EQ(out.size(), 10000u);  // nothing lost, nothing doubled
  std::set<std::int64_t> seen;
  for (const Out& o : out) seen.insert(o.k);
  EXPECT_EQ(seen.size(), 10000u);
  EXPECT_NEAR(static_cast<double>(c.reordered) / 10000, 0.1, 0.01);
  int swaps = 0;
  for (std::size_t i = 1; i < out.size(); ++i) {
    if (out[i].k < out[i - 1].k) {
      ++swaps;
      // A held message is late by one place (or a few, when its successor was held too).
      EXPECT_LE(out[i - 1].k - out[i].k, 5);
    }
  }
  EXPECT_GT(swaps, c.reordered / 2);
  EXPECT_LE(swaps, c.reordered);
}

TEST(FaultRelay, AHeldMessageWithoutSuccessorGoesOutWithin100ms) {
  FaultRelay relay(Spec("state.reorder=1"));
  const std::vector<std::uint8_t> m = Message(0, 0);
  relay.Offer(Link::kState, m.data(), m.size(), 2.0);
  Delivery d;
  EXPECT_FALSE(relay.PopDue(2.05, &d));
  EXPECT_NEAR(relay.NextDue(), 2.0 + FaultRelay::kMaxHold_s, 1e-12);
  EXPECT_TRUE(relay.PopDue(2.0 + FaultRelay::kMaxHold_s, &d));
  EXPECT_EQ(d.bytes, m);
}

TEST(FaultRelay, BlackoutByMessageTime) {
  FaultRelay relay(Spec("state.blackout=0.5+0.05,state.blackout=1.2+10ms"));
  const std::vector<Out> out = Drive(&relay, 2000);
  const LinkCounters& c = relay.counters(Link::kState);
  EXPECT_EQ(c.blacked_out, 60);  // 500..549 and 1200..1209
  ASSERT_EQ(out.size(), 1940u);
  for (const Out& o : out) {
    EXPECT_FALSE(o.k >= 500 && o.k < 550) << o.k;
    EXPECT_FALSE(o.k >= 1200 && o.k < 1210) << o.k;
  }
}

TEST(FaultRelay, EveryCorruptedStateOrCommandIsRejectedByItsReceiver) {
  FaultRelay relay(Spec("state.corrupt=1,command.corrupt=1,seed=2"));
  const RobotModel model = RobotModel::Default();
  int states_rejected = 0, commands_rejected = 0, undecodable = 0, plausible = 0;
  const int n = 5000;
  Delivery d;
  for (int k = 0; k < n; ++k) {
    lcmt_robot_state s{};
    s.utime = 1000 * k;
    s.seq = k;
    s.run_id = 5;
    s.q[3] = 1;
    for (int i = 0; i < 12; ++i) s.q[7 + i] = 0.01 * i + 1e-6 * k;
    std::uint8_t buf[512];
    int size = bus::EncodeSealed(&s, buf, sizeof(buf));
    relay.Offer(Link::kState, buf, static_cast<std::size_t>(size), k * kPeriod);
    lcmt_joint_command c{};
    c.utime = s.utime;
    c.seq = k;
    c.run_id = 5;
    for (int i = 0; i < 12; ++i) c.tau[i] = 10.0 * i - 3e-3 * k;
    size = bus::EncodeSealed(&c, buf, sizeof(buf));
    relay.Offer(Link::kCommand, buf, static_cast<std::size_t>(size), k * kPeriod);
    while (relay.PopDue(k * kPeriod, &d)) {
      // What mbc-controller's and mbc-sim's handlers do first.
      bool rejected = false;
      if (d.link == Link::kState) {
        lcmt_robot_state r;
        const bool decodes = bus::DecodeExact(d.bytes.data(), d.bytes.size(), &r);
        undecodable += decodes ? 0 : 1;
        rejected = !decodes || !bus::SealIntact(d.bytes.data(), d.bytes.size());
        states_rejected += rejected;
        // Without the crc32: would the range checks have taken it?
        StateAcceptor acceptor(model, 0);
        BalanceInput input;
        StateRejection why{};
        const char* reason = nullptr;
        plausible += decodes && acceptor.Accept(r, &input, &why, &reason);
      } else {
        lcmt_joint_command r;
        const bool decodes = bus::DecodeExact(d.bytes.data(), d.bytes.size(), &r);
        undecodable += decodes ? 0 : 1;
        rejected = !decodes || !bus::SealIntact(d.bytes.data(), d.bytes.size());
        commands_rejected += rejected;
      }
    }
  }
  EXPECT_EQ(relay.counters(Link::kState).corrupted, n);
  EXPECT_EQ(relay.counters(Link::kCommand).corrupted, n);
  // CRC-32 detects every single-byte change; a changed fingerprint fails to decode.
  EXPECT_EQ(states_rejected, n);
  EXPECT_EQ(commands_rejected, n);
  EXPECT_GT(undecodable, 0);
  // Most changed states still decode to values in range: only the crc32 tells.
  EXPECT_GT(plausible, n / 2);
  std::printf("%d of %d corrupted states would pass every range check\n", plausible, n);
}

TEST(FaultRelay, MessageTimeIsTheUtimeField) {
  lcmt_robot_state s{};
  s.utime = 2'000'123;
  std::uint8_t buf[512];
  const int n = bus::EncodeSealed(&s, buf, sizeof(buf));
  double t = 0;
  ASSERT_TRUE(MessageTime(buf, static_cast<std::size_t>(n), &t));
  EXPECT_DOUBLE_EQ(t, 2.000123);
  EXPECT_FALSE(MessageTime(buf, 15, &t));
}

}  // namespace
}  // namespace mbc::faults
