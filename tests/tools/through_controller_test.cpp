// mbc replay --through-controller on a fresh lockstep run: the replay
// reproduces every logged command bit for bit with the run's parameters and
// finds a divergent seq with a changed gain.
#include "mbc/replay/through_controller.h"

#include <signal.h>

#include <fstream>
#include <regex>
#include <thread>

#include <gtest/gtest.h>

#include "log_test_util.h"
#include "mbc/lcmt_robot_state.hpp"
#include "mbc/record/log_gaps.h"
#include "run_fixture.h"

namespace mbc::replay {
namespace {

class ThroughController : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    run_ = new mbc::testing::ShortRun(mbc::testing::RunShortScenario("through"));
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(run_->dir);
    delete run_;
  }
  static mbc::testing::ShortRun* run_;
};
mbc::testing::ShortRun* ThroughController::run_ = nullptr;

TEST_F(ThroughController, LibraryReproducesTheRunBitForBit) {
  ASSERT_EQ(run_->status, 0) << run_->output;
  ASSERT_TRUE(run_->complete) << "mbc run's log misses messages:\n" << run_->gaps;
  const RobotModel model = RobotModel::Default();
  const BalanceParams params = LoadBalanceParams(DefaultBalanceParamsPath());
  const ControllerReplayResult r = ReplayThroughController(model, params, {0.8, 0.8}, run_->log);
  EXPECT_TRUE(r.identical());
  EXPECT_FALSE(r.diverged) << "seq " << r.divergent_seq;
  // 1 s at 1 kHz: states 0..1000, every one answered in balance mode.
  EXPECT_EQ(r.compared, 1001);
  EXPECT_EQ(r.states, r.compared);
  EXPECT_EQ(r.not_balance, 0);
  EXPECT_EQ(r.rejected, 0);
}

TEST_F(ThroughController, CliSaysIdenticalAndExitsZero) {
  ASSERT_EQ(run_->status, 0) << run_->output;
  ASSERT_TRUE(run_->complete) << "mbc run's log misses messages:\n" << run_->gaps;
  mbc::testing::Subprocess replay({MBC_CLI, "replay", run_->log, "--through-controller"});
  EXPECT_EQ(replay.Wait(60), 0) << replay.output();
  EXPECT_NE(replay.output().find("identical (1001 commands)"), std::string::npos)
      << replay.output();
}

TEST_F(ThroughController, ScenarioGivesTheRunsParameters) {
  ASSERT_EQ(run_->status, 0) << run_->output;
  ASSERT_TRUE(run_->complete) << "mbc run's log misses messages:\n" << run_->gaps;
  mbc::testing::Subprocess replay({MBC_CLI, "replay", run_->log, "--through-controller",
                                   "--scenario", (run_->dir / "scenario.yaml").string()});
  EXPECT_EQ(replay.Wait(60), 0) << replay.output();
  EXPECT_NE(replay.output().find("identical (1001 commands)"), std::string::npos)
      << replay.output();
  // Another friction than the run's: the force distribution differs.
  mbc::testing::Subprocess other({MBC_CLI, "replay", run_->log, "--through-controller",
                                  "--scenario", (run_->dir / "scenario.yaml").string(),
                                  "--friction", "0.3,0.3"});
  EXPECT_EQ(other.Wait(60), 1) << other.output();
}

TEST_F(ThroughController, ChangedGainDiverges) {
  ASSERT_EQ(run_->status, 0) << run_->output;
  ASSERT_TRUE(run_->complete) << "mbc run's log misses messages:\n" << run_->gaps;
  std::ifstream in(DefaultBalanceParamsPath());
  std::string yaml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::regex gamma12(R"(gamma12: \[40, 30, 3\])");
  ASSERT_TRUE(std::regex_search(yaml, gamma12))
      << "config/controller.yaml changed its gamma12 line";
  const std::string changed = (run_->dir / "changed.yaml").string();
  std::ofstream(changed) << std::regex_replace(yaml, gamma12, "gamma12: [40, 30, 3.5]");

  const RobotModel model = RobotModel::Default();
  const ControllerReplayResult r =
      ReplayThroughController(model, LoadBalanceParams(changed), {0.8, 0.8}, run_->log);
  ASSERT_TRUE(r.diverged);
  EXPECT_GE(r.divergent_seq, 0);
  EXPECT_EQ(r.compared, r.divergent_seq + 1) << "every earlier command matched";
  EXPECT_GT((r.computed - r.logged).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(r.report["seq"], r.divergent_seq);
  EXPECT_EQ(r.report["tau"].size(), 12u);
  EXPECT_TRUE(r.report.contains("ldot_desired"));

  mbc::testing::Subprocess replay(
      {MBC_CLI, "replay", run_->log, "--through-controller", "--params", changed});
  EXPECT_EQ(replay.Wait(60), 1) << replay.output();
  EXPECT_NE(replay.output().find("diverged at seq " + std::to_string(r.divergent_seq)),
            std::string::npos)
      << replay.output();
  EXPECT_NE(replay.output().find("\"ldot_desired\""), std::string::npos);
}

TEST_F(ThroughController, HoleInTheStatesIsInconclusive) {
  ASSERT_EQ(run_->status, 0) << run_->output;
  ASSERT_TRUE(run_->complete) << "mbc run's log misses messages:\n" << run_->gaps;
  // The run's log without MBC_STATE seq 300..309 (as if the logger lost them).
  const std::string holed = (run_->dir / "holed.lcm").string();
  {
    lcm::LogFile in(run_->log, "r");
    mbc::testing::LogWriter out(holed);
    lcmt_robot_state s{};
    for (const lcm::LogEvent* ev = in.readNextEvent(); ev != nullptr; ev = in.readNextEvent()) {
      if (ev->channel == "MBC_STATE" && s.decode(ev->data, 0, ev->datalen) > 0 && s.seq >= 300 &&
          s.seq < 310)
        continue;
      out.Raw(ev->channel, ev->timestamp, ev->data, static_cast<std::size_t>(ev->datalen));
    }
  }
  const RobotModel model = RobotModel::Default();
  const ControllerReplayResult r = ReplayThroughController(
      model, LoadBalanceParams(DefaultBalanceParamsPath()), {0.8, 0.8}, holed);
  EXPECT_TRUE(r.incomplete);
  EXPECT_FALSE(r.diverged);
  EXPECT_FALSE(r.identical());
  EXPECT_EQ(r.last_complete_seq, 299);
  EXPECT_EQ(r.missing_states, 10);
  EXPECT_EQ(r.compared, 300);
  mbc::testing::Subprocess replay({MBC_CLI, "replay", holed, "--through-controller"});
  EXPECT_EQ(replay.Wait(60), 3) << replay.output();
  EXPECT_NE(replay.output().find("inconclusive"), std::string::npos) << replay.output();
}

// A lockstep simulator stopped for 100 ms makes mbc-controller announce its
// damping safe mode and leave it on the next state without touching its
// control state: the command stream is the one of a run that was never
// stopped, and the replay stays identical.
TEST(ThroughControllerSafeMode, ResumeAfterAStalledSimulator) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("mbc_through_stall_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const mbc::testing::RemoveOnExit cleanup{dir};
  std::ofstream(dir / "scenario.yaml") << mbc::testing::ShortScenarioYaml(4.0, "lockstep");
  const std::string log = (dir / "run" / "log.lcm").string();
  ControllerReplayResult r;
  const RobotModel model = RobotModel::Default();
  // The same scenario, never stopped: its command-stream hash.
  std::string unstalled_hash;
  {
    mbc::testing::Subprocess plain({MBC_CLI, "run", (dir / "scenario.yaml").string(), "--out",
                                    (dir / "plain").string(), "--quiet"});
    ASSERT_EQ(plain.Wait(120), 0) << plain.output();
    std::ifstream in(dir / "plain" / "summary.json");
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    const size_t at = text.find("\"command_stream_hash\": \"");
    ASSERT_NE(at, std::string::npos);
    unstalled_hash = text.substr(at + 24, 16);
  }
  std::string stalled_hash, controller_log;
  {
    mbc::testing::Subprocess run({MBC_CLI, "run", (dir / "scenario.yaml").string(), "--out",
                                  (dir / "run").string(), "--quiet"});
    ASSERT_TRUE(run.WaitForOutput("mbc-sim", 30)) << run.output();
    // mbc-sim is a child of mbc run: stop it by its PID once it runs.
    pid_t sim = -1;
    for (int i = 0; i < 400 && sim < 0; ++i) {
      std::ifstream children("/proc/" + std::to_string(run.pid()) + "/task/" +
                             std::to_string(run.pid()) + "/children");
      for (pid_t c; children >> c;) {
        std::ifstream cmd("/proc/" + std::to_string(c) + "/cmdline");
        std::string argv0;
        std::getline(cmd, argv0, '\0');
        if (argv0.find("mbc-sim") != std::string::npos) sim = c;
      }
      if (sim < 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ASSERT_GT(sim, 0);
    // Stopped once it is stepping with the controller answering (the run's
    // log holds 64 kB of their messages, a hundred or so steps of 4000),
    // for at least 100 ms: five stale periods of the controller.
    std::error_code ec;
    for (int i = 0; i < 6000 && !(fs::file_size(log, ec) > 65536 && !ec); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ASSERT_GT(fs::file_size(log, ec), 65536u) << "the run did not start stepping";
    kill(sim, SIGSTOP);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    kill(sim, SIGCONT);
    ASSERT_EQ(run.Wait(120), 0) << run.output();
    const mbc::record::LogGapReport gaps = mbc::record::CheckLogGaps(log);
    ASSERT_TRUE(gaps.complete()) << "mbc run's log misses messages:\n"
                                 << mbc::record::FormatGapReport(gaps);
    r = ReplayThroughController(model, LoadBalanceParams(DefaultBalanceParamsPath()), {0.8, 0.8},
                                log);
    std::ifstream in(dir / "run" / "summary.json");
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    const size_t at = text.find("\"command_stream_hash\": \"");
    if (at != std::string::npos) stalled_hash = text.substr(at + 24, 16);
    std::ifstream clog(dir / "run" / "mbc-controller.log");
    controller_log.assign((std::istreambuf_iterator<char>(clog)), {});
  }
  EXPECT_NE(controller_log.find("damping safe mode"), std::string::npos) << controller_log;
  EXPECT_NE(controller_log.find("control state kept"), std::string::npos) << controller_log;
  EXPECT_EQ(stalled_hash, unstalled_hash);
  EXPECT_EQ(r.safe_mode_resumes, 0);
  EXPECT_TRUE(r.identical()) << "diverged at " << r.divergent_seq;
  EXPECT_EQ(r.compared, 4001);
}

TEST(ThroughControllerLog, MissingLogThrows) {
  const RobotModel model = RobotModel::Default();
  EXPECT_THROW(ReplayThroughController(model, BalanceParams{}, {0.8, 0.8}, "/nonexistent.lcm"),
               std::runtime_error);
}

}  // namespace
}  // namespace mbc::replay
