#include "mbc/replay/replay.h"

#include <time.h>

#include <cerrno>
#include <cmath>
#include <regex>
#include <stdexcept>

#include <lcm/lcm-cpp.hpp>

namespace mbc::replay {
namespace {

std::int64_t NowNs() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

/// Sleeps until the absolute CLOCK_MONOTONIC time (or until interrupted,
/// checked every 100 ms so Ctrl-C works during long pauses of a log).
void SleepUntilNs(std::int64_t deadline_ns, const std::atomic<bool>* interrupt) {
  constexpr std::int64_t kSlice = 100'000'000;
  for (;;) {
    if (interrupt != nullptr && interrupt->load()) return;
    const std::int64_t now = NowNs();
    if (now >= deadline_ns) return;
    const std::int64_t until = deadline_ns - now > kSlice ? now + kSlice : deadline_ns;
    timespec t{};
    t.tv_sec = static_cast<time_t>(until / 1'000'000'000);
    t.tv_nsec = static_cast<long>(until % 1'000'000'000);
    const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr);
    if (rc != 0 && rc != EINTR) return;
  }
}

}  // namespace

std::vector<ReplayEvent> LoadReplayEvents(const std::string& path, const ReplaySelection& sel) {
  lcm::LogFile log(path, "r");
  if (!log.good()) throw std::runtime_error("cannot open LCM log " + path);
  const bool all = sel.channels_regex.empty();
  const std::regex pattern(all ? ".*" : sel.channels_regex);
  const std::int64_t from_us = std::llround(sel.from_s * 1e6);
  const std::int64_t to_us = std::isfinite(sel.to_s) ? std::llround(sel.to_s * 1e6) : -1;
  std::vector<ReplayEvent> out;
  bool first = true;
  std::int64_t first_us = 0;
  for (const lcm::LogEvent* ev = log.readNextEvent(); ev != nullptr; ev = log.readNextEvent()) {
    if (first) {
      first_us = ev->timestamp;
      first = false;
    }
    // Compared in whole microseconds, the log's resolution.
    const std::int64_t dt_us = ev->timestamp - first_us;
    if (dt_us < from_us || (to_us >= 0 && dt_us > to_us)) continue;
    const double t = static_cast<double>(dt_us) * 1e-6;
    if (!all && !std::regex_match(ev->channel, pattern)) continue;
    ReplayEvent e;
    e.t_s = t;
    e.channel = ev->channel;
    const auto* b = static_cast<const std::uint8_t*>(ev->data);
    e.data.assign(b, b + ev->datalen);
    out.push_back(std::move(e));
  }
  return out;
}

std::int64_t ReplayEvents(const std::vector<ReplayEvent>& events, const ReplayOptions& opt,
                          const std::function<void(const ReplayEvent&)>& publish,
                          const std::function<void(const ReplayProgress&)>& progress,
                          const std::atomic<bool>* interrupt) {
  ReplayProgress p;
  if (events.empty()) return 0;
  const bool paced = opt.speed > 0 && std::isfinite(opt.speed);
  do {
    const std::int64_t start_ns = NowNs();
    const double t0 = events.front().t_s;
    for (const ReplayEvent& e : events) {
      if (interrupt != nullptr && interrupt->load()) return p.published;
      if (paced) {
        const double offset_ns = (e.t_s - t0) / opt.speed * 1e9;
        SleepUntilNs(start_ns + static_cast<std::int64_t>(std::llround(offset_ns)), interrupt);
        if (interrupt != nullptr && interrupt->load()) return p.published;
      }
      publish(e);
      ++p.published;
      p.t_s = e.t_s;
      if (progress) progress(p);
    }
    ++p.pass;
  } while (opt.loop && !(interrupt != nullptr && interrupt->load()));
  return p.published;
}

}  // namespace mbc::replay
