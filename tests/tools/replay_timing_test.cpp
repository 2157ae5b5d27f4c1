// mbc replay at speed 1 onto a private bus: every message arrives, in order,
// and a subscriber measures the inter-message intervals against the log's;
// the 99th percentile of the error is at most 1 ms (the task's acceptance
// bound for the absolute-deadline schedule). A timing test (label `timing`):
// the arrival stamps are the kernel's, taken as the replay sends, and the
// replay runs at a real-time priority (SCHED_FIFO, as `mbc run --rt-priority`
// gives its processes), without which no schedule keeps 1 ms on a loaded
// machine (p99 of 1.5 to 4 ms and a stall of 0.97 s were seen at a load
// average of 12 on 2 cores; with it, p99 0.05 to 0.11 ms). The whole process
// lives in a private namespace.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <random>
#include <thread>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "fifo_priority.h"
#include "log_test_util.h"
#include "mbc/bus/lcm_url.h"
#include "subprocess.h"

namespace {

struct Receiver {
  std::mutex mutex;
  std::vector<std::int64_t> recv_us;
  std::vector<int> index;
  void Handle(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    int k = 0;
    std::memcpy(&k, rbuf->data, sizeof(k));
    std::lock_guard<std::mutex> lock(mutex);
    recv_us.push_back(rbuf->recv_utime);
    index.push_back(k);
  }
};

TEST(ReplayTiming, IntervalsFollowTheLog) {
  namespace fs = std::filesystem;
  const std::string log =
      (fs::temp_directory_path() / ("mbc_replay_timing_" + std::to_string(getpid()) + ".lcm"))
          .string();
  // 3000 messages over about 3.5 s: intervals of 0.2 to 2 ms and a few
  // pauses of 20 ms, seeded.
  const int n = 3000;
  std::vector<std::int64_t> log_us(n);
  {
    mbc::testing::LogWriter w(log);
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> gap(200, 2000);
    std::int64_t t = 1'000'000;
    std::vector<std::uint8_t> payload(200, 0x5a);
    for (int k = 0; k < n; ++k) {
      t += k % 500 == 499 ? 20'000 : gap(rng);
      log_us[k] = t;
      std::memcpy(payload.data(), &k, sizeof(k));
      w.Raw(k % 3 == 0 ? "TIMING_A" : "TIMING_B", t, payload.data(), payload.size());
    }
  }
  // This process takes the priority, which the replay inherits; given back
  // at the end (also after a failed assertion).
  const mbc::testing::ScopedFifoPriority fifo(10);
  if (!fifo.granted()) {
    fs::remove(log);
    GTEST_SKIP() << fifo.refusal();
  }
  lcm::LCM lcm(mbc::bus::kDefaultLcmUrl);
  ASSERT_TRUE(lcm.good());
  Receiver rx;
  lcm.subscribe("TIMING_.*", &Receiver::Handle, &rx)->setQueueCapacity(0);
  std::atomic<bool> stop{false};
  std::thread io([&] {
    while (!stop) lcm.handleTimeout(20);
  });
  mbc::testing::Subprocess replay({MBC_CLI, "replay", log, "--speed", "1", "--quiet"});
  EXPECT_EQ(replay.Wait(60), 0) << replay.output();
  // Every datagram is in this process's socket buffer once the replay has
  // exited; wait until the receive thread has handled them all.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(rx.mutex);
      if (rx.index.size() >= static_cast<std::size_t>(n)) break;
    }
    if (std::chrono::steady_clock::now() > deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  stop = true;
  io.join();

  std::lock_guard<std::mutex> lock(rx.mutex);
  ASSERT_EQ(rx.index.size(), static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) ASSERT_EQ(rx.index[k], k) << "order";
  std::vector<double> err_ms;
  for (int k = 1; k < n; ++k) {
    const double want = static_cast<double>(log_us[k] - log_us[k - 1]);
    const double got = static_cast<double>(rx.recv_us[k] - rx.recv_us[k - 1]);
    err_ms.push_back(std::abs(got - want) * 1e-3);
  }
  std::sort(err_ms.begin(), err_ms.end());
  const double p50 = err_ms[err_ms.size() / 2];
  const double p99 = err_ms[static_cast<std::size_t>(0.99 * static_cast<double>(err_ms.size()))];
  const double total_err_ms =
      std::abs(static_cast<double>((rx.recv_us.back() - rx.recv_us.front()) -
                                   (log_us.back() - log_us.front()))) *
      1e-3;
  std::printf(
      "replay interval error: p50 %.3f ms, p99 %.3f ms, max %.3f ms; total duration error %.3f "
      "ms\n",
      p50, p99, err_ms.back(), total_err_ms);
  EXPECT_LE(p99, 1.0);
  fs::remove(log);
}

}  // namespace
