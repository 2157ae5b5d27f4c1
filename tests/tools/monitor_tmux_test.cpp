// mbc monitor in a real terminal (tmux) during a realtime `mbc run`: the
// table shows MBC_STATE at 1 kHz (within 5 %), Enter shows its decoded
// fields, Space a sparkline, and garbage bytes published on MBC_STATE
// raise its decode-error count. The tmux server (own socket) and the run
// are stopped by this test at the end.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "mbc/bus/lcm_url.h"
#include "mbc/run/private_bus.h"
#include "run_fixture.h"
#include "subprocess.h"

namespace {

std::string Sh(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return out;
  char buf[4096];
  std::size_t n = 0;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
  pclose(p);
  return out;
}

struct TableRow {
  bool selected = false;
  std::string channel, type;
  double rate = 0;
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
    r.errors = std::stoll(m[9]);
    rows.push_back(r);
  }
  return rows;
}

class MonitorTmux : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("mbc_monitor_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_);
    const std::string scenario = (dir_ / "scenario.yaml").string();
    std::ofstream(scenario) << mbc::testing::ShortScenarioYaml(20.0, "realtime");
    run_ = std::make_unique<mbc::testing::Subprocess>(std::vector<std::string>{
        MBC_CLI, "run", scenario, "--realtime", "--out", (dir_ / "run").string(), "--quiet"});
    socket_ = "mbc-monitor-test-" + std::to_string(getpid());
  }
  void TearDown() override {
    Sh("tmux -L " + socket_ + " kill-server 2>/dev/null");
    run_->Signal(SIGINT);
    run_->Wait(30);
    std::filesystem::remove_all(dir_);
  }
  std::string Capture() { return Sh("tmux -L " + socket_ + " capture-pane -p -t mon"); }
  void Keys(const std::string& keys) { Sh("tmux -L " + socket_ + " send-keys -t mon " + keys); }

  std::filesystem::path dir_;
  std::unique_ptr<mbc::testing::Subprocess> run_;
  std::string socket_;
};

TEST_F(MonitorTmux, RatesFieldsSparklinesAndDecodeErrors) {
  ASSERT_TRUE(run_->WaitForOutput("attach other tools", 30)) << run_->output();
  std::smatch m;
  const std::string out = run_->output();
  ASSERT_TRUE(std::regex_search(out, m, std::regex("private bus ([^;]+);"))) << out;
  const std::string bus = m[1];

  ASSERT_EQ(std::system(("tmux -L " + socket_ + " new-session -d -s mon -x 160 -y 50 '" +
                         std::string(MBC_CLI) + " monitor --window 2 --bus " + bus + "'")
                            .c_str()),
            0);
  // The rate over a 2 s window, the median of three looks 1 s apart.
  std::this_thread::sleep_for(std::chrono::seconds(3));
  std::string screen;
  std::vector<TableRow> rows;
  auto find = [&](const std::string& ch) -> const TableRow* {
    for (const TableRow& r : rows) {
      if (r.channel == ch) return &r;
    }
    return nullptr;
  };
  std::vector<double> rates;
  const TableRow* state = nullptr;
  for (int i = 0; i < 3; ++i) {
    std::this_thread::sleep_for(std::chrono::seconds(1));
    screen = Capture();
    rows = ParseTable(screen);
    state = find("MBC_STATE");
    ASSERT_NE(state, nullptr) << screen;
    rates.push_back(state->rate);
  }
  std::sort(rates.begin(), rates.end());
  std::printf("monitor shows MBC_STATE at %.1f, %.1f, %.1f Hz\n%s", rates[0], rates[1], rates[2],
              screen.c_str());
  EXPECT_EQ(state->type, "mbc.lcmt_robot_state");
  EXPECT_NEAR(rates[1], 1000.0, 50.0);
  EXPECT_EQ(state->errors, 0);

  // Select MBC_STATE (selection follows the channel name) and open it.
  for (int i = 0; i < 20; ++i) {
    rows = ParseTable(Capture());
    int sel = -1, target = -1;
    for (std::size_t k = 0; k < rows.size(); ++k) {
      if (rows[k].selected) sel = static_cast<int>(k);
      if (rows[k].channel == "MBC_STATE") target = static_cast<int>(k);
    }
    if (sel == target && sel >= 0) break;
    Keys(sel < target ? "Down" : "Up");
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  Keys("Enter");
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  screen = Capture();
  EXPECT_NE(screen.find("MBC_STATE  mbc.lcmt_robot_state"), std::string::npos) << screen;
  EXPECT_TRUE(std::regex_search(screen, std::regex(R"(q_3\s+-?[0-9.]+)"))) << screen;
  EXPECT_NE(screen.find("foot_contact_1"), std::string::npos) << screen;

  // utime, run_id, seq, q_0: three down, Space plots q_0... take q_2 (the base height).
  Keys("Down Down Down Down Down Space");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  screen = Capture();
  EXPECT_TRUE(std::regex_search(screen, std::regex(R"(\[\*\] q_2 )"))) << screen;
  EXPECT_NE(screen.find("q_2  last "), std::string::npos) << screen;

  Keys("Escape");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  // Garbage bytes on MBC_STATE from a process attached to the bus.
  const pid_t child = fork();
  if (child == 0) {
    try {
      mbc::run::AttachToBus(bus);
      lcm::LCM lcm(mbc::bus::kDefaultLcmUrl);
      const unsigned char garbage[16] = {0xde, 0xad, 0xbe, 0xef, 0, 1, 2,  3,
                                         4,    5,    6,    7,    8, 9, 10, 11};
      for (int i = 0; i < 3; ++i) lcm.publish("MBC_STATE", garbage, sizeof(garbage));
      _exit(0);
    } catch (...) {
      _exit(1);
    }
  }
  int st = 0;
  ASSERT_EQ(waitpid(child, &st, 0), child);
  ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  screen = Capture();
  rows = ParseTable(screen);
  state = find("MBC_STATE");
  ASSERT_NE(state, nullptr) << screen;
  EXPECT_EQ(state->errors, 3) << screen;

  Keys("?");
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  EXPECT_NE(Capture().find("mbc monitor: keys"), std::string::npos);
}

}  // namespace
