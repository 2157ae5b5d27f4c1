#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mbc/msgs/message_types.h"

namespace mbc::monitor {

/// Statistics of one channel at one moment.
struct ChannelSnapshot {
  std::string channel;
  std::string type;                ///< "mbc.lcmt_robot_state", or "?" until a message decoded
  std::int64_t fingerprint = 0;    ///< of the last message (0: none)
  std::int64_t count = 0;          ///< messages since start (decoded or not)
  std::int64_t decode_errors = 0;  ///< messages that did not decode as any known type
  double rate_hz = 0;              ///< messages per second over the window
  double jitter_ms = 0;  ///< standard deviation of the inter-arrival intervals in the window [ms]
  double bandwidth_Bps = 0;    ///< bytes per second over the window
  double mean_size_bytes = 0;  ///< mean message size in the window
  double age_s = -1;           ///< time since the last message [s]; -1: none
};

/// Arrival times and sizes of one channel in a sliding window (a ring).
///
/// Over the window W before `now`, with n arrivals in it: when the channel
/// has existed longer than W (and the ring holds the whole window),
/// rate = n / W and bandwidth = bytes / W, so a channel that falls silent
/// decays to 0 within W; otherwise (young channel, or more than `capacity`
/// arrivals per window) rate = (n - 1) / (t_last - t_first) over the
/// samples held. Jitter is the population standard deviation of the n - 1
/// intervals between arrivals in the window.
class ChannelStats {
 public:
  explicit ChannelStats(double window_s = 1.0, std::size_t capacity = 20000);

  /// One arrival at t_us [us] (non-decreasing) of size bytes.
  void Add(std::int64_t t_us, std::size_t size);
  void AddDecodeError() { ++decode_errors_; }
  void Reset();

  /// Fills the numeric fields of *out for the time now_us [us].
  void Fill(std::int64_t now_us, ChannelSnapshot* out) const;

 private:
  struct Sample {
    std::int64_t t_us;
    std::size_t size;
  };
  std::int64_t window_us_;
  std::vector<Sample> ring_;
  std::size_t head_ = 0;  // next write
  std::size_t held_ = 0;
  std::int64_t count_ = 0;
  std::int64_t decode_errors_ = 0;
  std::int64_t first_us_ = 0;
  std::int64_t last_us_ = 0;
};

/// Every channel heard on a bus: statistics, message type by fingerprint
/// and the newest decodable message (for the field view). Not thread-safe:
/// feed and read it from one thread.
class ChannelTable {
 public:
  explicit ChannelTable(double window_s = 1.0) : window_s_(window_s) {}

  /// One message as received: its type is looked up by its first 8 bytes
  /// (the fingerprint); a message of no known type, or one that does not
  /// decode exactly, counts as a decode error of its channel. LCM's own
  /// LCM_SELF_TEST is ignored.
  void OnMessage(const std::string& channel, std::int64_t recv_us, const void* data,
                 std::size_t size);

  /// Every channel, sorted by name.
  std::vector<ChannelSnapshot> Snapshot(std::int64_t now_us) const;
  /// The newest decodable message of a channel, flattened; false if none.
  bool LatestFields(const std::string& channel, std::vector<msgs::Field>* fields) const;
  void ResetCounters();

 private:
  struct Entry {
    explicit Entry(double window_s) : stats(window_s) {}
    ChannelStats stats;
    const msgs::MessageType* type = nullptr;
    std::int64_t fingerprint = 0;
    std::vector<std::uint8_t> latest;  // newest message that decoded
  };
  double window_s_;
  std::map<std::string, Entry> channels_;
};

/// The snapshot as JSON: {"channels": [{"channel", "type", "fingerprint",
/// "count", "decode_errors", "rate_hz", "jitter_ms", "bandwidth_bytes_per_s",
/// "mean_size_bytes", "age_s"}, ...]}.
nlohmann::json SnapshotJson(const std::vector<ChannelSnapshot>& snapshot);

}  // namespace mbc::monitor
