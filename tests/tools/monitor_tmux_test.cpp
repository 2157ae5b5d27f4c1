// mbc monitor in a real terminal (tmux), in this test's private network
// namespace, graded against what the test itself publishes: MBC_STATE at a
// known schedule shows its exact message count and the rate of the test's own
// time stamps, Enter shows its decoded fields (with the values published),
// Space a sparkline, and garbage bytes on MBC_STATE raise its decode-error
// count by exactly their number. Every step waits for the screen to show its
// result (with a generous timeout) instead of sleeping, so a loaded machine
// only makes it slower. The tmux server (own socket) is stopped at the end.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <functional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "mbc/bus/lcm_url.h"
#include "mbc/lcmt_robot_state.hpp"
#include "run_command.h"

namespace {

using Clock = std::chrono::steady_clock;

std::string Sh(const std::string& cmd) { return mbc::testing::RunCommand(cmd).output; }

std::int64_t WallNowUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

struct TableRow {
  bool selected = false;
  std::string channel, type;
  double rate = 0;
  long long count = -1;
  long long errors = -1;
};

/// Channel rows of the table view, in screen order.
std::vector<TableRow> ParseTable(const std::string& screen) {
  std::vector<TableRow> rows;
  std::istringstream in(screen);
  std::string line;
  const std::regex row(
      R"(^([> ]) (\S+)\s+(\S+(?: 0x[0-9a-f]+)?)\s+([0-9.]+)\s+([0-9.]+)\s+([0-9.]+)\s+([0-9.]+)\s+(\d+)\s+(\d+)\s*$)");
  while (std::getline(in, line)) {
    std::smatch m;
    if (!std::regex_match(line, m, row)) continue;
    TableRow r;
    r.selected = m[1] == ">";
    r.channel = m[2];
    r.type = m[3];
    r.rate = std::stod(m[4]);
    r.count = std::stoll(m[8]);
    r.errors = std::stoll(m[9]);
    rows.push_back(r);
  }
  return rows;
}

const TableRow* Find(const std::vector<TableRow>& rows, const std::string& channel) {
  for (const TableRow& r : rows) {
    if (r.channel == channel) return &r;
  }
  return nullptr;
}

class MonitorTmux : public ::testing::Test {
 protected:
  void SetUp() override { socket_ = "mbc-monitor-test-" + std::to_string(getpid()); }
  void TearDown() override { Sh("tmux -L " + socket_ + " kill-server 2>/dev/null"); }
  std::string Capture() { return Sh("tmux -L " + socket_ + " capture-pane -p -t mon"); }
  void Keys(const std::string& keys) { Sh("tmux -L " + socket_ + " send-keys -t mon " + keys); }

  /// Captures the screen until done(screen) or timeout_s; the last capture
  /// is in *screen. The monitor redraws at 10 Hz.
  bool WaitForScreen(const std::function<bool(const std::string&)>& done, double timeout_s,
                     std::string* screen) {
    const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      *screen = Capture();
      if (done(*screen)) return true;
      if (Clock::now() > end) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  bool WaitForText(const std::string& text, double timeout_s, std::string* screen) {
    return WaitForScreen([&](const std::string& s) { return s.find(text) != std::string::npos; },
                         timeout_s, screen);
  }

  std::string socket_;
};

TEST_F(MonitorTmux, RatesFieldsSparklinesAndDecodeErrors) {
  // A window longer than the test: MBC_STATE stays younger than it, so its
  // rate is (n - 1) / span of the arrivals (docs/tools.md), which the test
  // knows from its own clock.
  const mbc::testing::CommandResult tmux =
      mbc::testing::RunCommand("tmux -L " + socket_ + " new-session -d -s mon -x 160 -y 50 '" +
                               std::string(MBC_CLI) + " monitor --window 600'");
  ASSERT_EQ(tmux.status, 0) << tmux.output;
  std::string screen;
  // The title is drawn once the monitor has subscribed (and LCM's set-up of
  // its receive socket is over): from then on it counts every message.
  ASSERT_TRUE(WaitForText("mbc monitor  " + std::string(mbc::bus::kDefaultLcmUrl), 60, &screen))
      << screen;

  lcm::LCM lcm(mbc::bus::kDefaultLcmUrl);
  ASSERT_TRUE(lcm.good());
  // 200 states at 200 Hz, on an absolute schedule; the rate to expect is
  // that of the time stamps taken here at each publish (a late wake-up on a
  // loaded machine moves the schedule, and the stamps with it).
  const int n = 200;
  mbc::lcmt_robot_state s{};
  s.q[2] = 0.85;
  s.q[3] = 1;
  s.foot_contact[1] = 1;
  std::int64_t first_us = 0, last_us = 0;
  auto next = Clock::now();
  for (int k = 0; k < n; ++k) {
    std::this_thread::sleep_until(next);
    next += std::chrono::milliseconds(5);
    s.seq = k;
    last_us = WallNowUs();
    if (k == 0) first_us = last_us;
    ASSERT_EQ(lcm.publish("MBC_STATE", &s), 0);
  }
  const double want_hz = (n - 1) / (static_cast<double>(last_us - first_us) * 1e-6);

  std::vector<TableRow> rows;
  const bool all_counted = WaitForScreen(
      [&](const std::string& sc) {
        rows = ParseTable(sc);
        const TableRow* r = Find(rows, "MBC_STATE");
        return r != nullptr && r->count >= n;
      },
      60, &screen);
  ASSERT_TRUE(all_counted) << screen;
  const TableRow* state = Find(rows, "MBC_STATE");
  ASSERT_NE(state, nullptr) << screen;
  std::printf("published MBC_STATE at %.2f Hz; the monitor shows %.1f Hz\n%s", want_hz, state->rate,
              screen.c_str());
  EXPECT_EQ(state->count, n) << screen;
  EXPECT_EQ(state->type, "mbc.lcmt_robot_state");
  EXPECT_EQ(state->errors, 0);
  // Its arrival stamps are the kernel's, within scheduling noise of the
  // test's own over a span of about a second.
  EXPECT_NEAR(state->rate, want_hz, 0.02 * want_hz) << screen;

  // Select MBC_STATE (selection follows the channel name) and open it.
  for (int i = 0; i < 20; ++i) {
    rows = ParseTable(Capture());
    int sel = -1, target = -1;
    for (std::size_t k = 0; k < rows.size(); ++k) {
      if (rows[k].selected) sel = static_cast<int>(k);
      if (rows[k].channel == "MBC_STATE") target = static_cast<int>(k);
    }
    ASSERT_GE(target, 0);
    if (sel == target) break;
    Keys(sel < target ? "Down" : "Up");
    WaitForScreen(
        [&](const std::string& sc) {
          const std::vector<TableRow> now = ParseTable(sc);
          for (std::size_t k = 0; k < now.size(); ++k) {
            if (now[k].selected) return static_cast<int>(k) != sel;
          }
          return false;
        },
        10, &screen);
  }
  Keys("Enter");
  ASSERT_TRUE(WaitForText("MBC_STATE  mbc.lcmt_robot_state", 30, &screen)) << screen;
  EXPECT_TRUE(WaitForText("foot_contact_1", 30, &screen)) << screen;
  // The published values, as the monitor decoded them.
  EXPECT_TRUE(std::regex_search(screen, std::regex(R"(q_3\s+1\b)"))) << screen;
  EXPECT_TRUE(std::regex_search(screen, std::regex(R"(seq\s+199\b)"))) << screen;
  EXPECT_NE(screen.find(std::to_string(n) + " msgs  0 decode errors"), std::string::npos) << screen;

  // utime, run_id, seq, q_0, q_1, q_2: five down, Space plots q_2 (the base height).
  Keys("Down Down Down Down Down Space");
  EXPECT_TRUE(WaitForText("q_2  last 0.85", 30, &screen)) << screen;
  EXPECT_TRUE(std::regex_search(screen, std::regex(R"(\[\*\] q_2 )"))) << screen;

  Keys("Escape");
  ASSERT_TRUE(WaitForText("CHANNEL", 30, &screen)) << screen;
  // Garbage bytes on MBC_STATE: each one counted, as a message and as a decode error.
  const unsigned char garbage[16] = {0xde, 0xad, 0xbe, 0xef, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
  for (int i = 0; i < 3; ++i) ASSERT_EQ(lcm.publish("MBC_STATE", garbage, sizeof(garbage)), 0);
  const bool garbage_counted = WaitForScreen(
      [&](const std::string& sc) {
        rows = ParseTable(sc);
        const TableRow* r = Find(rows, "MBC_STATE");
        return r != nullptr && r->count >= n + 3;
      },
      60, &screen);
  ASSERT_TRUE(garbage_counted) << screen;
  state = Find(rows, "MBC_STATE");
  ASSERT_NE(state, nullptr) << screen;
  EXPECT_EQ(state->count, n + 3) << screen;
  EXPECT_EQ(state->errors, 3) << screen;
  EXPECT_EQ(state->type, "mbc.lcmt_robot_state");

  Keys("?");
  EXPECT_TRUE(WaitForText("mbc monitor: keys", 30, &screen)) << screen;
}

}  // namespace
