// mbc record on a private bus: a 1 kHz publisher of MBC_STATE and
// MBC_COMMAND, recorded by `mbc record`, then the log's sequence check.
// MBC_RECORD_TEST_S sets the publishing time (default 5 s; the 60 s run is
// scripts/record-soak.sh).
#include <signal.h>
#include <time.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "fifo_priority.h"
#include "mbc/bus/lcm_url.h"
#include "mbc/lcmt_joint_command.hpp"
#include "mbc/lcmt_robot_state.hpp"
#include "mbc/process/spawn.h"
#include "mbc/record/log_gaps.h"
#include "subprocess.h"

namespace {

void SleepUntil(const timespec& t) {
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr) == EINTR) {
  }
}

/// Publishes n states and n commands (seq 0..n-1) at rate_hz, absolute deadlines.
void Publish(int n, double rate_hz) {
  lcm::LCM lcm(mbc::bus::kDefaultLcmUrl);
  ASSERT_TRUE(lcm.good());
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  const long period_ns = static_cast<long>(1e9 / rate_hz);
  mbc::lcmt_robot_state s{};
  mbc::lcmt_joint_command c{};
  s.run_id = c.run_id = 99;
  for (int k = 0; k < n; ++k) {
    t.tv_nsec += period_ns;
    if (t.tv_nsec >= 1'000'000'000) {
      t.tv_nsec -= 1'000'000'000;
      ++t.tv_sec;
    }
    SleepUntil(t);
    s.seq = c.seq = k;
    s.utime = c.utime = 1000 * static_cast<std::int64_t>(k);
    s.q[3] = 1.0;
    lcm.publish("MBC_STATE", &s);
    lcm.publish("MBC_COMMAND", &c);
  }
}

TEST(Record, OneKilohertzWithoutLoss) {
  const char* env = std::getenv("MBC_RECORD_TEST_S");
  const double seconds = env != nullptr ? std::atof(env) : 5.0;
  const int n = static_cast<int>(seconds * 1000);
  const std::string log =
      (std::filesystem::temp_directory_path() / ("mbc_record_" + std::to_string(getpid()) + ".lcm"))
          .string();
  // lcm-logger keeps LCM's queue of 30 messages per subscription: it loses
  // messages whenever it is descheduled for 15 ms, as it is on a loaded
  // machine (docs/tools.md). What this measures is its throughput when it is
  // not starved: this process takes a real-time priority, which mbc record,
  // lcm-logger and the publisher inherit, and gives it back at the end.
  const mbc::testing::ScopedFifoPriority fifo(10);
  if (!fifo.granted()) GTEST_SKIP() << fifo.refusal();
  mbc::testing::Subprocess rec(
      {MBC_CLI, "record", log, "--duration", std::to_string(seconds + 2.0), "--quiet"});
  ASSERT_TRUE(rec.WaitForOutput("recording", 10)) << rec.output();
  Publish(n, 1000.0);
  ASSERT_EQ(rec.Wait(seconds + 20), 0) << rec.output();
  std::printf("%s", rec.output().c_str());

  const mbc::record::LogGapReport r = mbc::record::CheckLogGaps(log);
  for (const char* ch : {"MBC_STATE", "MBC_COMMAND"}) {
    SCOPED_TRACE(ch);
    ASSERT_EQ(r.channels.count(ch), 1u);
    const mbc::record::ChannelSequence& c = r.channels.at(ch);
    std::printf("%s: %lld of %d recorded, %lld missing\n", ch, static_cast<long long>(c.count), n,
                static_cast<long long>(c.missing));
    EXPECT_EQ(c.count, n);
    EXPECT_EQ(c.first_seq, 0);
    EXPECT_EQ(c.last_seq, n - 1);
    EXPECT_EQ(c.missing, 0);
  }
  std::filesystem::remove(log);
}

// The in-process recorder stopped (SIGSTOP) for 300 ms in the middle of a
// 1 kHz stream: the backlog waits in the socket buffer and nothing is lost.
// (lcm-logger in the same situation drops most of the backlog: its LCM
// subscription queue holds 30 messages.)
TEST(Record, BuiltinRecorderSurvivesAStall) {
  const std::string log = (std::filesystem::temp_directory_path() /
                           ("mbc_record_builtin_" + std::to_string(getpid()) + ".lcm"))
                              .string();
  mbc::testing::Subprocess rec({MBC_CLI, "record", log, "--builtin", "--duration", "4", "--quiet"});
  ASSERT_TRUE(rec.WaitForOutput("recording", 10)) << rec.output();
  std::thread stall([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));
    kill(rec.pid(), SIGSTOP);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    kill(rec.pid(), SIGCONT);
  });
  Publish(2000, 1000.0);
  stall.join();
  ASSERT_EQ(rec.Wait(20), 0) << rec.output();
  const mbc::record::LogGapReport r = mbc::record::CheckLogGaps(log);
  for (const char* ch : {"MBC_STATE", "MBC_COMMAND"}) {
    SCOPED_TRACE(ch);
    ASSERT_EQ(r.channels.count(ch), 1u);
    EXPECT_EQ(r.channels.at(ch).count, 2000);
    EXPECT_EQ(r.channels.at(ch).missing, 0);
  }
  std::filesystem::remove(log);
}

TEST(Record, SilentBusSaysNothingWasRecorded) {
  const std::string log = (std::filesystem::temp_directory_path() /
                           ("mbc_record_silent_" + std::to_string(getpid()) + ".lcm"))
                              .string();
  mbc::testing::Subprocess rec({MBC_CLI, "record", log, "--duration", "0.5", "--quiet"});
  EXPECT_EQ(rec.Wait(20), 1) << rec.output();
  EXPECT_NE(rec.output().find("nothing recorded"), std::string::npos) << rec.output();
  std::filesystem::remove(log);
}

TEST(Record, RefusesWhenTheLoggerCannotStart) {
  // An LCM URL that lcm-logger cannot open: it fails at once.
  const std::string log = (std::filesystem::temp_directory_path() /
                           ("mbc_record_bad_" + std::to_string(getpid()) + ".lcm"))
                              .string();
  mbc::testing::Subprocess rec(
      {MBC_CLI, "record", log, "--duration", "1", "--lcm-url", "nosuch://x"});
  EXPECT_EQ(rec.Wait(20), 2) << rec.output();
  std::filesystem::remove(log);
}

}  // namespace

// --stop-with: a recorder whose parent is killed (SIGKILL, so the parent
// cannot stop it) stops as on Ctrl-C and still writes its report.
TEST(Record, StopsWhenItsParentIsKilled) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("mbc_record_orphan_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string log = (dir / "log.lcm").string(), pid_file = (dir / "pid").string();
  const std::string out = (dir / "out.txt").string();
  // sh is the parent: it starts the recorder, writes its pid, and waits.
  mbc::process::SpawnOptions o;
  o.stdout_to = mbc::process::Redirect::File(out);
  o.stderr_to = mbc::process::Redirect::Stdout();
  mbc::process::Child parent =
      mbc::process::Spawn({"sh", "-c",
                           std::string(MBC_CLI) + " record --builtin --quiet --stop-with $$ " +
                               log + " & echo $! > " + pid_file + "; wait"},
                          o);
  pid_t recorder = 0;
  for (int i = 0; i < 1000 && recorder == 0; ++i) {
    std::ifstream(pid_file) >> recorder;
    if (recorder == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GT(recorder, 0);
  // Recording: the log file exists once the recorder has opened it.
  for (int i = 0; i < 1000 && !std::filesystem::exists(log); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(std::filesystem::exists(log));
  parent.Signal(SIGKILL);
  parent.Wait();
  // The recorder, now an orphan, ends by itself (gone, or a zombie of init).
  bool ended = false;
  for (int i = 0; i < 1000 && !ended; ++i) {
    std::ifstream stat("/proc/" + std::to_string(recorder) + "/stat");
    std::string line;
    ended = !stat || (std::getline(stat, line), line.find(") Z ") != std::string::npos);
    if (!ended) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(ended) << "the recorder outlived its parent";
  std::ifstream in(out);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(text.find("nothing recorded"), std::string::npos) << text;
  std::filesystem::remove_all(dir);
}
