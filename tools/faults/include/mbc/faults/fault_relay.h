#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <queue>
#include <vector>

#include "mbc/faults/fault_spec.h"

namespace mbc::faults {

/// What happened to the messages of one link.
struct LinkCounters {
  std::int64_t received = 0;     ///< offered to the relay
  std::int64_t delivered = 0;    ///< handed out, duplicates included
  std::int64_t dropped = 0;      ///< lost by the drop probability
  std::int64_t blacked_out = 0;  ///< lost in a blackout window
  std::int64_t duplicated = 0;   ///< delivered a second time
  std::int64_t reordered = 0;    ///< held back behind the next message
  std::int64_t corrupted = 0;    ///< one byte changed
  double max_latency_s = 0;      ///< largest latency added to a message [s]
};

/// One message to hand on.
struct Delivery {
  Link link = Link::kState;
  std::vector<std::uint8_t> bytes;
};

/// The fault injector's logic, without LCM or a clock of its own: messages
/// are offered with the relay time of their arrival, and taken out when due.
/// Every decision about the k-th message of a link is a function of (seed,
/// link, k) alone, so a run with the same seed loses, corrupts and delays
/// the same messages whatever the timing of the other link.
///
/// Per message, in order: a blackout window (by the message's own time
/// stamp, the utime that opens every mbc message, in simulation time) or the
/// drop probability loses it; else it may get one byte changed, is delayed by
/// delay + U(jitter_min, jitter_max) (so jitter alone can reorder messages),
/// may be duplicated (the copy right after it), and may be held back until
/// the link's next message has been delivered (at most 100 ms).
class FaultRelay {
 public:
  explicit FaultRelay(const FaultSpec& spec);

  /// A message arrived on link l at relay time now_s [s].
  void Offer(Link l, const std::uint8_t* data, std::size_t size, double now_s);
  /// Relay time at which the next delivery is due; +inf when nothing waits [s].
  double NextDue() const;
  /// Moves the next delivery due at or before now_s into *out; false when none is due.
  bool PopDue(double now_s, Delivery* out);
  /// Messages waiting (including held ones).
  std::size_t pending() const;

  const LinkCounters& counters(Link l) const { return counters_[index(l)]; }
  const FaultSpec& spec() const { return spec_; }

  /// Held-back messages go out at the latest this long after they arrived [s].
  static constexpr double kMaxHold_s = 0.1;

 private:
  struct Pending {
    double due = 0;
    std::uint64_t order = 0;
    Link link = Link::kState;
    std::vector<std::uint8_t> bytes;
  };
  struct Later {
    bool operator()(const Pending& a, const Pending& b) const {
      return a.due != b.due ? a.due > b.due : a.order > b.order;
    }
  };
  struct Held {
    Pending message;
    double release_by = 0;
  };

  /// Uniform in [0, 1) for the k-th message of a link and one decision.
  double Uniform(Link l, std::int64_t k, int decision) const;
  void Schedule(Pending p);
  void ReleaseHeld(Link l, double due);

  FaultSpec spec_;
  std::array<LinkCounters, kNumLinks> counters_{};
  std::priority_queue<Pending, std::vector<Pending>, Later> queue_;
  std::array<std::optional<Held>, kNumLinks> held_;
  std::uint64_t next_order_ = 0;
};

/// The utime (first field of every mbc message, after the 8-byte
/// fingerprint) in seconds; false when the message is too short.
bool MessageTime(const std::uint8_t* data, std::size_t size, double* t_s);

}  // namespace mbc::faults
