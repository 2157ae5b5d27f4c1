#include "mbc/replay/replay.h"

#include <time.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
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

/// Sleeps until the absolute CLOCK_MONOTONIC time. Returns false early when
/// interrupted or paused (both checked at least every 20 ms, so Ctrl-C and
/// the pause key work during long gaps of a log).
bool SleepUntilNs(std::int64_t deadline_ns, const std::atomic<bool>* interrupt,
                  const ReplayControl* control) {
  constexpr std::int64_t kSlice = 20'000'000;
  for (;;) {
    if (interrupt != nullptr && interrupt->load()) return false;
    if (control != nullptr && control->paused.load()) return false;
    const std::int64_t now = NowNs();
    if (now >= deadline_ns) return true;
    const std::int64_t until = deadline_ns - now > kSlice ? now + kSlice : deadline_ns;
    timespec t{};
    t.tv_sec = static_cast<time_t>(until / 1'000'000'000);
    t.tv_nsec = static_cast<long>(until % 1'000'000'000);
    const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr);
    if (rc != 0 && rc != EINTR) return true;
  }
}

}  // namespace

void CheckLcmLog(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw LogError(path + ": cannot open: " + std::strerror(errno));
  unsigned char head[4] = {};
  in.read(reinterpret_cast<char*>(head), sizeof(head));
  const std::streamsize n = in.gcount();
  if (n == 0) return;
  constexpr unsigned char kSync[4] = {0xED, 0xA1, 0xDA, 0x01};
  if (n < 4 || std::memcmp(head, kSync, sizeof(kSync)) != 0) {
    throw LogError(path +
                   ": not an LCM log (it does not start with LCM's event sync word EDA1DA01)");
  }
}

std::vector<ReplayEvent> LoadReplayEvents(const std::string& path, const ReplaySelection& sel) {
  CheckLcmLog(path);
  lcm::LogFile log(path, "r");
  if (!log.good()) throw LogError(path + ": cannot open as an LCM log");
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
                          const std::atomic<bool>* interrupt, ReplayControl* control) {
  ReplayProgress p;
  auto interrupted = [&] { return interrupt != nullptr && interrupt->load(); };
  if (events.empty()) return 0;
  const bool paced = opt.speed > 0 && std::isfinite(opt.speed);
  do {
    std::int64_t start_ns = NowNs();
    const double t0 = events.front().t_s;
    for (const ReplayEvent& e : events) {
      if (interrupted()) return p.published;
      const std::int64_t offset_ns =
          paced ? static_cast<std::int64_t>(std::llround((e.t_s - t0) / opt.speed * 1e9)) : 0;
      for (;;) {
        if (control != nullptr && control->paused.load()) {
          while (control->paused.load() && control->steps.load() <= 0 && !interrupted()) {
            SleepUntilNs(NowNs() + 5'000'000, interrupt, nullptr);
          }
          if (interrupted()) return p.published;
          if (control->paused.load()) control->steps.fetch_sub(1);
          start_ns = NowNs() - offset_ns;  // the schedule restarts from this event
          break;
        }
        if (!paced || SleepUntilNs(start_ns + offset_ns, interrupt, control)) break;
        if (interrupted()) return p.published;
      }
      if (interrupted()) return p.published;
      publish(e);
      ++p.published;
      p.t_s = e.t_s;
      if (progress) progress(p);
    }
    ++p.pass;
  } while (opt.loop && !interrupted());
  return p.published;
}

}  // namespace mbc::replay
