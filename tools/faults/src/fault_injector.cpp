#include "mbc/faults/fault_injector.h"

#include <poll.h>
#include <time.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>

#include <lcm/lcm-cpp.hpp>

#include "mbc/bus/channels.h"
#include "mbc/lcmt_text_status.hpp"

namespace mbc::faults {
namespace {

double Now() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// The LCM handler of one link: hands each message to the relay on arrival.
struct Intake {
  FaultRelay* relay = nullptr;
  Link link = Link::kState;
  void Handle(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    relay->Offer(link, static_cast<const std::uint8_t*>(rbuf->data), rbuf->data_size, Now());
  }
};

/// The LCM handler of the sensor samples: changed and handed on at once.
struct SensorIntake {
  SensorFaulter* faulter = nullptr;
  lcm::LCM* lcm = nullptr;
  const std::string* out_channel = nullptr;
  std::vector<std::uint8_t> bytes;
  void Handle(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    faulter->Apply(static_cast<const std::uint8_t*>(rbuf->data), rbuf->data_size, &bytes);
    lcm->publish(*out_channel, bytes.data(), static_cast<unsigned>(bytes.size()));
  }
};

void Announce(lcm::LCM* lcm, std::int8_t level, std::int32_t code, const std::string& text) {
  lcmt_text_status ev;
  ev.utime = 0;
  ev.run_id = 0;
  ev.source = "mbc faults";
  ev.level = level;
  ev.code = code;
  ev.text = text;
  lcm->publish(bus::kFaultsEventsChannel, &ev);
}

std::string CountersLine(const FaultRelay& relay) {
  std::string out;
  for (Link l : kLinks) {
    const LinkCounters& c = relay.counters(l);
    char buf[256];
    std::snprintf(buf, sizeof(buf),
                  "%s%s: %lld in, %lld out, %lld dropped, %lld blacked out, %lld corrupted, "
                  "%lld duplicated, %lld reordered",
                  out.empty() ? "" : "; ", LinkName(l), static_cast<long long>(c.received),
                  static_cast<long long>(c.delivered), static_cast<long long>(c.dropped),
                  static_cast<long long>(c.blacked_out), static_cast<long long>(c.corrupted),
                  static_cast<long long>(c.duplicated), static_cast<long long>(c.reordered));
    out += buf;
  }
  return out;
}

}  // namespace

InjectorOptions DefaultInjectorOptions() {
  InjectorOptions o;
  o.in_channel = {bus::kStateChannel, bus::kCommandChannel};
  o.out_channel = {bus::kFaultedStateChannel, bus::kFaultedCommandChannel};
  o.sensors_in_channel = bus::kSensorsChannel;
  o.sensors_out_channel = bus::kFaultedSensorsChannel;
  return o;
}

nlohmann::json CountersJson(const FaultRelay& relay, const SensorFaulter* sensors) {
  nlohmann::json j = {{"spec", FormatFaultSpec(relay.spec())}, {"seed", relay.spec().seed}};
  for (Link l : kLinks) {
    const LinkCounters& c = relay.counters(l);
    j[LinkName(l)] = {{"received", c.received},   {"delivered", c.delivered},
                      {"dropped", c.dropped},     {"blacked_out", c.blacked_out},
                      {"corrupted", c.corrupted}, {"duplicated", c.duplicated},
                      {"reordered", c.reordered}, {"max_latency_s", c.max_latency_s}};
  }
  if (sensors != nullptr) {
    const SensorCounters& c = sensors->counters();
    nlohmann::json s = {
        {"received", c.received}, {"changed", c.changed}, {"passed_unsealed", c.passed_unsealed}};
    for (SensorId id : kSensorIds) {
      const int k = index(id);
      s[SensorIdName(id)] = {
          {"frozen", c.frozen[k]}, {"saturated", c.saturated[k]}, {"nan", c.nan[k]}};
    }
    j["sensors"] = s;
  }
  return j;
}

int RunFaultInjector(const InjectorOptions& opt, const std::atomic<bool>* stop) {
  lcm::LCM lcm(opt.lcm_url);
  if (!lcm.good()) {
    std::fprintf(stderr, "mbc faults: cannot open LCM at %s\n", opt.lcm_url.c_str());
    return 2;
  }
  FaultRelay relay(opt.spec);
  std::array<Intake, kNumLinks> intake;
  for (Link l : kLinks) {
    intake[index(l)] = Intake{&relay, l};
    // Unbounded: the loop below handles promptly, and a stall must not drop
    // messages the spec did not ask to drop.
    lcm.subscribe(opt.in_channel[index(l)], &Intake::Handle, &intake[index(l)])
        ->setQueueCapacity(0);
  }
  std::unique_ptr<SensorFaulter> faulter;
  SensorIntake sensor_intake;
  if (opt.spec.any_sensor()) {
    faulter = std::make_unique<SensorFaulter>(opt.spec);
    sensor_intake = SensorIntake{faulter.get(), &lcm, &opt.sensors_out_channel, {}};
    lcm.subscribe(opt.sensors_in_channel, &SensorIntake::Handle, &sensor_intake)
        ->setQueueCapacity(0);
  }
  const std::string spec = FormatFaultSpec(opt.spec);
  Announce(&lcm, lcmt_text_status::LEVEL_INFO, kFaultsEventStarted, "started: " + spec);
  if (!opt.quiet) {
    std::fprintf(stderr, "mbc faults: %s -> %s, %s -> %s: %s\n", opt.in_channel[0].c_str(),
                 opt.out_channel[0].c_str(), opt.in_channel[1].c_str(), opt.out_channel[1].c_str(),
                 spec.c_str());
  }
  const double start = Now();
  pollfd pfd{lcm.getFileno(), POLLIN, 0};
  Delivery d;
  while (!stop->load(std::memory_order_relaxed)) {
    double now = Now();
    if (opt.duration_s > 0 && now - start > opt.duration_s) break;
    while (relay.PopDue(now, &d)) {
      lcm.publish(opt.out_channel[index(d.link)], d.bytes.data(),
                  static_cast<unsigned>(d.bytes.size()));
    }
    const double wait = std::max(0.0, std::min(relay.NextDue() - Now(), 0.02));
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(wait);
    ts.tv_nsec = static_cast<long>((wait - static_cast<double>(ts.tv_sec)) * 1e9);
    const int r = ppoll(&pfd, 1, &ts, nullptr);
    if (r > 0 && (pfd.revents & POLLIN) != 0) lcm.handle();
    if (r < 0 && errno != EINTR) break;
  }
  std::string line = CountersLine(relay);
  if (faulter) {
    line += "; sensors: " + std::to_string(faulter->counters().received) + " in, " +
            std::to_string(faulter->counters().changed) + " changed";
  }
  Announce(&lcm, lcmt_text_status::LEVEL_INFO, kFaultsEventStopped, "stopped: " + line);
  if (!opt.quiet) std::fprintf(stderr, "mbc faults: %s\n", line.c_str());
  if (!opt.summary_path.empty()) {
    std::ofstream out(opt.summary_path);
    out << CountersJson(relay, faulter.get()).dump() << "\n";
    if (!out) std::fprintf(stderr, "mbc faults: cannot write %s\n", opt.summary_path.c_str());
  }
  return 0;
}

}  // namespace mbc::faults
