#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace mbc::replay {

/// One logged message, its time relative to the log's first event.
struct ReplayEvent {
  double t_s = 0;  ///< log time [s] (time stamp minus the first event's)
  std::string channel;
  std::vector<std::uint8_t> data;
};

/// Which events of a log to replay.
struct ReplaySelection {
  double from_s = 0;                                      ///< log time [s]
  double to_s = std::numeric_limits<double>::infinity();  ///< log time [s], inclusive
  std::string channels_regex;                             ///< whole channel name; empty = all
};

/// A file that cannot be read or is not an LCM log; what() names the file.
class LogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws LogError unless path is readable and starts as an LCM event log
/// does: with LCM's sync word 0xEDA1DA01 (an empty file is a log of no events).
/// LCM's reader would skip anything else as noise and find no events.
void CheckLcmLog(const std::string& path);

/// Reads the selected events of an LCM log, in log order. Throws LogError
/// when the log cannot be opened or is not an LCM log (CheckLcmLog),
/// std::regex_error for a bad pattern.
std::vector<ReplayEvent> LoadReplayEvents(const std::string& path,
                                          const ReplaySelection& selection);

struct ReplayOptions {
  double speed = 1.0;  ///< 1 = the log's pace, 2 = twice as fast, 0 = as fast as possible
  bool loop = false;   ///< start again after the last event, until interrupted
};

/// Where a replay is, for progress lines.
struct ReplayProgress {
  std::int64_t published = 0;  ///< events published so far (all passes)
  double t_s = 0;              ///< log time of the last event published [s]
  int pass = 0;                ///< 0 for the first pass, 1 after the first loop...
};

/// Pause and single steps, set from another thread (the keyboard).
struct ReplayControl {
  std::atomic<bool> paused{false};
  std::atomic<int> steps{0};  ///< while paused: publish this many more events, one by one
};

/// Publishes the events in order, event k at start + (t_k - t_0) / speed on
/// CLOCK_MONOTONIC, sleeping to absolute deadlines (clock_nanosleep), so
/// that errors do not accumulate. A late event is published at once and the
/// schedule is kept. progress (may be empty) is called after each event.
/// Stops when *interrupt (may be null) becomes true. With control (may be
/// null) paused, it waits before the next event; a step publishes it at
/// once; either way the schedule restarts from that event, so the log's
/// intervals hold again after a pause. Returns the number of events published.
std::int64_t ReplayEvents(const std::vector<ReplayEvent>& events, const ReplayOptions& options,
                          const std::function<void(const ReplayEvent&)>& publish,
                          const std::function<void(const ReplayProgress&)>& progress,
                          const std::atomic<bool>* interrupt, ReplayControl* control = nullptr);

}  // namespace mbc::replay
