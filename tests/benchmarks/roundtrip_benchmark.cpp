// State -> command round trip over LCM UDP multicast, on a private bus: this
// process moves itself into a loopback-only network namespace, starts the
// real mbc-controller (sim clock: one command per state) in it, publishes
// MBC_STATE at a fixed rate with absolute deadlines and times each
// MBC_COMMAND that answers a state, from just before the publish to the
// receipt in a second thread. The states are those of a recorded run
// (--roundtrip_states=LOG, the MBC_STATE stream of an `mbc run` log.lcm,
// replayed in a loop with new sequence numbers and times), else the
// forward-push scenario's initial state, so every tick runs the full
// balance controller on states it meets in practice.
//   build/tests/benchmarks/roundtrip_benchmark [--roundtrip_seconds=60]
//       [--roundtrip_rate_hz=1000] [--roundtrip_realtime] [--roundtrip_states=LOG]
// --roundtrip_realtime runs the publisher and the receiver SCHED_FIFO and
// mbc-controller with --realtime (SCHED_FIFO, mlockall), as on a robot.
// Counters: p50_us, p99_us, p999_us, max_us of the round trip; answered and
// lost states; publisher_skipped (deadlines the publisher itself missed by
// more than a period, skipped rather than sent in a burst); controller tick
// p50/p99 from mbc-controller's own summary, the compute part of the trip.
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include "mbc/bus/channels.h"
#include "mbc/bus/inbox.h"
#include "mbc/bus/lcm_url.h"
#include "mbc/bus/monotonic_clock.h"
#include "mbc/bus/netns.h"
#include "mbc/bus/seal.h"
#include "mbc/lcmt_joint_command.hpp"
#include "mbc/lcmt_robot_state.hpp"
#include "mbc/process/spawn.h"
#include "mbc/simulator/scenario.h"
#include "mbc/simulator/simulator.h"

namespace {

double g_seconds = 60;
double g_rate_hz = 1000;
bool g_realtime = false;
std::string g_states_log;

/// The MBC_STATE messages of an LCM log, in order; empty when it has none.
std::vector<mbc::lcmt_robot_state> StatesOfLog(const std::string& path) {
  std::vector<mbc::lcmt_robot_state> states;
  lcm::LogFile log(path, "r");
  if (!log.good()) return states;
  mbc::lcmt_robot_state s{};
  for (const lcm::LogEvent* ev = log.readNextEvent(); ev != nullptr; ev = log.readNextEvent()) {
    if (ev->channel == mbc::bus::kStateChannel &&
        mbc::bus::DecodeExact(ev->data, static_cast<std::size_t>(ev->datalen), &s)) {
      states.push_back(s);
    }
  }
  return states;
}

/// SCHED_FIFO at this priority for the calling thread; false when refused.
bool MakeRealtime(int priority) {
  sched_param sp{};
  sp.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
}

using mbc::bus::MonotonicNs;
using mbc::bus::SleepUntilNs;

/// Receipt times of MBC_COMMAND by state sequence number, written by the
/// LCM thread. Slots are preallocated; a sequence number out of range is
/// counted, not stored.
class CommandClock {
 public:
  explicit CommandClock(std::size_t n) : received_ns_(n) {
    for (auto& t : received_ns_) t.store(0, std::memory_order_relaxed);
  }
  void Handle(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    const std::int64_t now = MonotonicNs();
    if (!mbc::bus::DecodeExact(rbuf->data, rbuf->data_size, &msg_)) return;
    if (msg_.run_id != run_id || msg_.seq < 0 ||
        static_cast<std::size_t>(msg_.seq) >= received_ns_.size()) {
      ++foreign;
      return;
    }
    received_ns_[msg_.seq].store(now, std::memory_order_release);
  }
  std::int64_t received_ns(std::int64_t seq) const {
    return received_ns_[seq].load(std::memory_order_acquire);
  }

  std::int64_t run_id = 0;
  std::atomic<std::int64_t> foreign{0};

 private:
  mbc::lcmt_joint_command msg_{};
  std::vector<std::atomic<std::int64_t>> received_ns_;
};

/// mbc-controller on `url`; a Child that has not started when it cannot be.
mbc::process::Child SpawnController(const std::string& url, std::int64_t run_id,
                                    const std::string& summary) {
  const std::string exe = std::string(MBC_BINARY_DIR) + "/controller/mbc-controller";
  const std::string rid = std::to_string(run_id);
  std::vector<std::string> args = {exe, "--clock",   "sim", "--lcm-url", url,         "--run-id",
                                   rid, "--timeout", "5",   "--quiet",   "--summary", summary};
  if (g_realtime) args.push_back("--realtime");
  try {
    return mbc::process::Spawn(args);
  } catch (const mbc::process::SpawnError&) {
    return {};
  }
}

void StateCommandRoundTrip(benchmark::State& bm) {
  std::vector<mbc::lcmt_robot_state> states;
  if (!g_states_log.empty()) {
    states = StatesOfLog(g_states_log);
    if (states.empty()) {
      bm.SkipWithError("no MBC_STATE in the --roundtrip_states log");
      return;
    }
  } else {
    const mbc::Scenario scenario =
        mbc::LoadScenario(std::string(MBC_CONFIG_DIR) + "/scenarios/forward-push.yaml");
    mbc::sim::Simulator sim(mbc::sim::ConfigFromScenario(scenario));
    mbc::sim::RobotState initial;
    sim.GetRobotState(&initial);
    mbc::lcmt_robot_state s{};
    for (int i = 0; i < mbc::sim::kNq; ++i) s.q[i] = initial.q[i];
    for (int i = 0; i < mbc::sim::kNv; ++i) s.v[i] = initial.v[i];
    // Standing on both feet (the simulator reports contact from contact
    // forces, which its first state does not have yet).
    for (int i = 0; i < 2; ++i) s.foot_contact[i] = true;
    states.push_back(s);
  }

  const std::string url = mbc::bus::kDefaultLcmUrl;
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    bm.SkipWithError("cannot open LCM");
    return;
  }
  const std::int64_t period_ns = static_cast<std::int64_t>(1e9 / g_rate_hz);
  const std::int64_t warmup = static_cast<std::int64_t>(g_rate_hz);  // 1 s, not timed
  const std::int64_t measured = static_cast<std::int64_t>(g_seconds * g_rate_hz);
  CommandClock clock(static_cast<std::size_t>(warmup + measured));
  clock.run_id = 0x6d6263 + getpid();
  lcm.subscribe(mbc::bus::kCommandChannel, &CommandClock::Handle, &clock);
  std::atomic<bool> stop{false};
  std::thread io([&] {
    while (!stop.load(std::memory_order_relaxed)) lcm.handleTimeout(20);
  });

  const std::string summary = "/tmp/mbc_roundtrip_controller_" + std::to_string(getpid()) + ".json";
  mbc::process::Child controller = SpawnController(url, clock.run_id, summary);
  if (!controller.started()) {
    stop = true;
    io.join();
    bm.SkipWithError("cannot start mbc-controller");
    return;
  }

  mbc::lcmt_robot_state msg{};
  std::vector<std::uint8_t> buffer(static_cast<std::size_t>(msg.getEncodedSize()) + 64);
  // Sealed (crc32) as mbc-sim sends it: the controller rejects a state whose seal does not match.
  auto publish = [&](std::int64_t seq) {
    msg = states[static_cast<std::size_t>(seq) % states.size()];
    msg.run_id = clock.run_id;
    msg.seq = seq;
    msg.utime = seq * period_ns / 1000;
    const int n = mbc::bus::EncodeSealed(&msg, buffer.data(), static_cast<int>(buffer.size()));
    if (n > 0) lcm.publish(mbc::bus::kStateChannel, buffer.data(), static_cast<unsigned>(n));
  };

  // Until the controller answers (it may not have subscribed yet), one state
  // per 10 ms; the sequence numbers of the unanswered ones are simply skipped.
  std::int64_t seq = 0;
  const std::int64_t give_up = MonotonicNs() + 10000000000LL;
  while (MonotonicNs() < give_up && seq < warmup && clock.received_ns(seq > 0 ? seq - 1 : 0) == 0) {
    publish(seq++);
    SleepUntilNs(MonotonicNs() + 10000000);
  }
  if (seq > 0 && clock.received_ns(seq - 1) == 0) {
    controller.Signal(SIGINT);
    controller.Wait();
    stop = true;
    io.join();
    bm.SkipWithError("mbc-controller did not answer within 10 s");
    return;
  }
  const std::int64_t first = warmup;  // warm-up states at full rate up to here
  std::vector<std::int64_t> sent_ns(static_cast<std::size_t>(warmup + measured), 0);
  std::int64_t skipped = 0;
  for (auto _ : bm) {
    const std::int64_t t0 = MonotonicNs();
    for (std::int64_t k = 0; seq < warmup + measured; ++k, ++seq) {
      const std::int64_t deadline = t0 + k * period_ns;
      SleepUntilNs(deadline);
      const std::int64_t now = MonotonicNs();
      if (now - deadline > period_ns) {  // woken too late: no burst, this state is not sent
        if (seq >= first) ++skipped;
        continue;
      }
      sent_ns[seq] = now;
      publish(seq);
    }
    SleepUntilNs(MonotonicNs() + 200000000);  // answers still on their way
    bm.SetIterationTime(static_cast<double>(MonotonicNs() - t0) * 1e-9);
  }
  controller.Signal(SIGINT);
  controller.Wait();
  stop = true;
  io.join();

  std::vector<double> us;
  us.reserve(static_cast<std::size_t>(measured));
  for (std::int64_t s = first; s < warmup + measured; ++s) {
    const std::int64_t r = clock.received_ns(s);
    if (r != 0 && sent_ns[s] != 0) us.push_back(static_cast<double>(r - sent_ns[s]) * 1e-3);
  }
  if (us.empty()) {
    bm.SkipWithError("no command answered a timed state");
    return;
  }
  std::sort(us.begin(), us.end());
  auto at = [&](double p) {
    return us[std::min(us.size() - 1, static_cast<std::size_t>(p * us.size()))];
  };
  bm.counters["p50_us"] = at(0.50);
  bm.counters["p99_us"] = at(0.99);
  bm.counters["p999_us"] = at(0.999);
  bm.counters["max_us"] = us.back();
  bm.counters["answered"] = static_cast<double>(us.size());
  bm.counters["lost"] = static_cast<double>(measured - skipped) - static_cast<double>(us.size());
  bm.counters["publisher_skipped"] = static_cast<double>(skipped);
  bm.counters["realtime"] = g_realtime ? 1 : 0;
  bm.counters["seconds"] = g_seconds;
  bm.counters["rate_hz"] = g_rate_hz;
  bm.counters["replayed_states"] = static_cast<double>(states.size());
  std::ifstream in(summary);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_object() && j.contains("tick_us")) {
    bm.counters["controller_tick_p50_us"] = j["tick_us"].value("p50", 0.0);
    bm.counters["controller_tick_p99_us"] = j["tick_us"].value("p99", 0.0);
  }
  std::remove(summary.c_str());
}

/// Takes --roundtrip_seconds=S and --roundtrip_rate_hz=R out of argv.
void ParseOwnFlags(int* argc, char** argv) {
  int out = 1;
  for (int i = 1; i < *argc; ++i) {
    const char* a = argv[i];
    if (std::strncmp(a, "--roundtrip_seconds=", 20) == 0) {
      g_seconds = std::atof(a + 20);
    } else if (std::strncmp(a, "--roundtrip_rate_hz=", 20) == 0) {
      g_rate_hz = std::atof(a + 20);
    } else if (std::strcmp(a, "--roundtrip_realtime") == 0) {
      g_realtime = true;
    } else if (std::strncmp(a, "--roundtrip_states=", 19) == 0) {
      g_states_log = a + 19;
    } else {
      argv[out++] = argv[i];
    }
  }
  *argc = out;
}

}  // namespace

int main(int argc, char** argv) {
  ParseOwnFlags(&argc, argv);
  if (!(g_seconds > 0 && g_seconds <= 3600) || !(g_rate_hz >= 1 && g_rate_hz <= 20000)) {
    std::fprintf(stderr,
                 "roundtrip_benchmark: --roundtrip_seconds in (0, 3600], --roundtrip_rate_hz in "
                 "[1, 20000]\n");
    return 2;
  }
  // Before any thread exists: the bus and the controller live in a private
  // loopback-only network namespace, never in the machine's own.
  std::string error;
  if (!mbc::bus::EnterPrivateNetwork(&error)) {
    std::fprintf(stderr, "roundtrip_benchmark: cannot enter a private network namespace: %s\n",
                 error.c_str());
    return 1;
  }
  if (!mbc::bus::IsLoopbackOnlyNetwork()) {
    std::fprintf(stderr, "roundtrip_benchmark: the namespace has non-loopback interfaces\n");
    return 1;
  }
  // Every thread made from here on (LCM's own included) inherits SCHED_FIFO.
  if (g_realtime && !MakeRealtime(70)) {
    std::fprintf(stderr, "roundtrip_benchmark: SCHED_FIFO refused (needs CAP_SYS_NICE)\n");
    return 1;
  }
  benchmark::RegisterBenchmark("BM_StateCommandRoundTrip", StateCommandRoundTrip)
      ->Iterations(1)
      ->UseManualTime()
      ->Unit(benchmark::kMillisecond);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
