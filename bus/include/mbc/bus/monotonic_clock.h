#pragma once
// CLOCK_MONOTONIC in integer nanoseconds, and sleeping to an absolute time on
// it: the wall clock of the processes' fixed-rate loops. Allocation-free and
// safe in the control loop.

#include <time.h>

#include <cerrno>
#include <cstdint>

namespace mbc::bus {

/// CLOCK_MONOTONIC now [ns].
inline std::int64_t MonotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

/// Sleeps until CLOCK_MONOTONIC reaches t_ns (absolute, so a loop of
/// deadlines does not drift); returns at once when t_ns is past. A signal
/// does not cut the sleep short.
inline void SleepUntilNs(std::int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1000000000);
  ts.tv_nsec = static_cast<long>(t_ns % 1000000000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace mbc::bus
