// LoadReplayEvents' selection and ReplayEvents' order, looping and stop,
// on logs written here (no network, no timing assertions).
#include "mbc/replay/replay.h"

#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "log_test_util.h"
#include "subprocess.h"

namespace mbc::replay {
namespace {

struct RemoveOnExit {
  std::string path;
  ~RemoveOnExit() {
    std::error_code ec;
    std::filesystem::remove(path, ec);
  }
};

class Replay : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (std::filesystem::temp_directory_path() /
             ("mbc_replay_" + std::to_string(getpid()) + ".lcm"))
                .string();
    mbc::testing::LogWriter w(path_);
    const std::int64_t t0 = 5'000'000;
    for (int k = 0; k < 100; ++k) {
      const std::uint8_t b[2] = {static_cast<std::uint8_t>(k), 0};
      w.Raw(k % 2 == 0 ? "A" : "B_1", t0 + 10'000 * k, b, sizeof(b));  // every 10 ms
    }
  }
  void TearDown() override { std::filesystem::remove(path_); }
  std::string path_;
};

TEST_F(Replay, SelectionByTimeAndChannel) {
  const std::vector<ReplayEvent> all = LoadReplayEvents(path_, {});
  ASSERT_EQ(all.size(), 100u);
  EXPECT_DOUBLE_EQ(all.front().t_s, 0.0);
  EXPECT_NEAR(all.back().t_s, 0.99, 1e-12);
  EXPECT_EQ(all[3].channel, "B_1");
  EXPECT_EQ(all[3].data[0], 3);

  ReplaySelection sel;
  sel.from_s = 0.2;
  sel.to_s = 0.5;
  const std::vector<ReplayEvent> window = LoadReplayEvents(path_, sel);
  ASSERT_EQ(window.size(), 31u);  // 0.20 .. 0.50 inclusive
  EXPECT_EQ(window.front().data[0], 20);
  EXPECT_EQ(window.back().data[0], 50);

  sel = {};
  sel.channels_regex = "B_.*";
  const std::vector<ReplayEvent> b = LoadReplayEvents(path_, sel);
  ASSERT_EQ(b.size(), 50u);
  for (const ReplayEvent& e : b) EXPECT_EQ(e.channel, "B_1");
  sel.channels_regex = "B";  // whole-name match
  EXPECT_TRUE(LoadReplayEvents(path_, sel).empty());
  EXPECT_THROW(LoadReplayEvents("/nonexistent.lcm", {}), std::runtime_error);
}

TEST_F(Replay, PublishesInOrderLoopsAndStops) {
  const std::vector<ReplayEvent> events = LoadReplayEvents(path_, {});
  std::vector<int> seen;
  ReplayOptions fast;
  fast.speed = 0;
  std::int64_t progress_calls = 0;
  const std::int64_t n = ReplayEvents(
      events, fast, [&](const ReplayEvent& e) { seen.push_back(e.data[0]); },
      [&](const ReplayProgress& p) {
        ++progress_calls;
        EXPECT_EQ(p.published, progress_calls);
      },
      nullptr);
  EXPECT_EQ(n, 100);
  ASSERT_EQ(seen.size(), 100u);
  for (int k = 0; k < 100; ++k) EXPECT_EQ(seen[k], k);

  // Looping until interrupted: the flag is raised in the middle of pass 3.
  std::atomic<bool> stop{false};
  ReplayOptions loop = fast;
  loop.loop = true;
  seen.clear();
  int last_pass = -1;
  const std::int64_t m = ReplayEvents(
      events, loop,
      [&](const ReplayEvent& e) {
        seen.push_back(e.data[0]);
        if (seen.size() == 250) stop = true;
      },
      [&](const ReplayProgress& p) { last_pass = p.pass; }, &stop);
  EXPECT_EQ(m, 250);
  EXPECT_EQ(last_pass, 2);
  EXPECT_EQ(seen[100], 0);
  EXPECT_EQ(seen[249], 49);
}

TEST_F(Replay, PacedReplayKeepsTheOrderAndStopsOnInterrupt) {
  ReplaySelection sel;
  sel.to_s = 0.05;
  const std::vector<ReplayEvent> events = LoadReplayEvents(path_, sel);
  ASSERT_EQ(events.size(), 6u);
  ReplayOptions opt;
  opt.speed = 10;  // 50 ms of log in about 5 ms
  std::vector<int> seen;
  EXPECT_EQ(ReplayEvents(
                events, opt, [&](const ReplayEvent& e) { seen.push_back(e.data[0]); }, {}, nullptr),
            6);
  EXPECT_EQ(seen, (std::vector<int>{0, 1, 2, 3, 4, 5}));
  std::atomic<bool> stop{true};
  EXPECT_EQ(ReplayEvents(
                events, opt, [&](const ReplayEvent&) {}, {}, &stop),
            0);
}

}  // namespace
}  // namespace mbc::replay

namespace mbc::replay {
namespace {

TEST_F(Replay, PauseAndSingleSteps) {
  const std::vector<ReplayEvent> events = LoadReplayEvents(path_, {});
  ReplayControl control;
  control.paused = true;
  control.steps = 3;
  std::atomic<int> published{0};
  std::atomic<bool> stop{false};
  ReplayOptions opt;
  opt.speed = 100;  // 1 s of log in 10 ms once running
  std::thread t([&] {
    ReplayEvents(
        events, opt, [&](const ReplayEvent&) { ++published; }, {}, &stop, &control);
  });
  // Three steps go out, then the replay waits while paused.
  for (int i = 0; i < 400 && published.load() < 3; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(published.load(), 3);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(published.load(), 3) << "paused: no event without a step";
  EXPECT_EQ(control.steps.load(), 0);
  control.steps = 1;
  for (int i = 0; i < 400 && published.load() < 4; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(published.load(), 4);
  control.paused = false;  // resume: the rest follows
  t.join();
  EXPECT_EQ(published.load(), 100);
}

TEST_F(Replay, AFileThatIsNotAnLcmLogIsRefusedByName) {
  EXPECT_NO_THROW(CheckLcmLog(path_));
  const std::string text = path_ + ".yaml";
  const RemoveOnExit cleanup{text};
  std::ofstream(text) << "name: forward-push\nduration: 3.0\n";
  try {
    CheckLcmLog(text);
    ADD_FAILURE() << "no error for a YAML file";
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find(text + ": not an LCM log"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LoadReplayEvents(text, {}), LogError);
  // Three bytes of the sync word are not a log either; nothing at all is an empty log.
  std::ofstream(text, std::ios::binary | std::ios::trunc) << "\xED\xA1\xDA";
  EXPECT_THROW(CheckLcmLog(text), LogError);
  std::ofstream(text, std::ios::trunc).close();
  EXPECT_NO_THROW(CheckLcmLog(text));
  EXPECT_TRUE(LoadReplayEvents(text, {}).empty());
  EXPECT_THROW(CheckLcmLog(text + ".missing"), LogError);
}

TEST_F(Replay, TheCommandSaysSoAndFails) {
  const std::string text = path_ + ".txt";
  const RemoveOnExit cleanup{text};
  std::ofstream(text) << "not a log\n";
  for (const bool through : {false, true}) {
    std::vector<std::string> argv = {MBC_CLI, "replay", text, "--speed", "0"};
    if (through) argv.push_back("--through-controller");
    mbc::testing::Subprocess replay(argv);
    EXPECT_EQ(replay.Wait(60), 2) << replay.output();
    EXPECT_NE(replay.output().find("mbc replay: " + text + ": not an LCM log"), std::string::npos)
        << replay.output();
  }
}

}  // namespace
}  // namespace mbc::replay
