// The paper's experiments end to end: `mbc run` on a private bus (its own
// network namespace), the simulator, the controller and the logger as
// separate processes, then summary.json (DESIGN.md contract).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_command.h"

namespace {

namespace fs = std::filesystem;

struct RunResult {
  int status = -1;
  std::string output;
  nlohmann::json summary;
};

std::string Scenario(const std::string& name) {
  return std::string(MBC_CONFIG_DIR) + "/scenarios/" + name + ".yaml";
}

std::string OutDir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("mbc_run_" + name);
  fs::remove_all(dir);
  return dir.string();
}

RunResult RunMbc(const std::string& scenario, const std::string& out,
                 const std::string& extra = "") {
  RunResult r;
  const std::string cmd =
      std::string(MBC_CLI) + " run " + scenario + " --out " + out + " --quiet " + extra;
  const mbc::testing::CommandResult c = mbc::testing::RunCommand(cmd);
  r.status = c.status;
  r.output = c.output;
  std::ifstream in(out + "/summary.json");
  if (in) r.summary = nlohmann::json::parse(in, nullptr, false);
  return r;
}

void ExpectContract(const nlohmann::json& s) {
  for (const char* key : {"scenario", "survived", "fall_reason", "sim_time_s", "wall_time_s",
                          "ticks", "max_com_error_m", "final_com_error_m", "min_cop_margin_m",
                          "max_foot_slip_m", "tick_us", "deadline_misses", "commands_late"}) {
    EXPECT_TRUE(s.contains(key)) << key;
  }
  for (const char* key : {"p50", "p99", "max"}) EXPECT_TRUE(s["tick_us"].contains(key)) << key;
}

void ExpectSettledWithin3s(const nlohmann::json& s) {
  ASSERT_EQ(s["pushes"].size(), 1u);
  const nlohmann::json& p = s["pushes"][0];
  // The paper's pushes act at the robot's CoM (body: com): they move it by
  // 10 mm (forward, double support) and 6.5 mm (sideways, single support),
  // where at the trunk's CoM they moved it by 17 and 12 mm.
  EXPECT_GT(p["peak_com_error_m"].get<double>(), 0.005) << "the push must move the CoM";
  EXPECT_TRUE(p["settled"].get<bool>());
  EXPECT_LT(p["settle_time_s"].get<double>(), 3.0);
  EXPECT_LT(s["final_com_error_m"].get<double>(), 0.01);
}

TEST(RunScenariosTest, ForwardPushSurvives) {
  const std::string out = OutDir("forward");
  const RunResult r = RunMbc(Scenario("forward-push"), out);
  ASSERT_EQ(r.status, 0) << r.output;
  ExpectContract(r.summary);
  EXPECT_TRUE(r.summary["survived"].get<bool>());
  EXPECT_TRUE(r.summary["fall_reason"].is_null());
  EXPECT_NEAR(r.summary["sim_time_s"].get<double>(), 6.0, 1e-6);
  EXPECT_EQ(r.summary["ticks"].get<int>(), 6001);
  // Double support on still ground: both CoPs inside the soles, feet stay put.
  EXPECT_GE(r.summary["min_cop_margin_m"].get<double>(), 0.0);
  EXPECT_LT(r.summary["max_foot_slip_m"].get<double>(), 0.005);
  EXPECT_EQ(r.summary["commands_late"].get<int>(), 0);
  EXPECT_TRUE(fs::exists(out + "/log.lcm"));
  // The push moved the CoM, and it came back below 1 cm within 3 s of the push.
  ExpectSettledWithin3s(r.summary);
}

TEST(RunScenariosTest, LateralPushInSingleSupportSurvives) {
  const std::string out = OutDir("lateral");
  const RunResult r = RunMbc(Scenario("lateral-push-single-support"), out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(r.summary["survived"].get<bool>());
  EXPECT_LT(r.summary["max_foot_slip_m"].get<double>(), 0.005);
  EXPECT_GE(r.summary["min_cop_margin_m"].get<double>(), 0.0);
  ExpectSettledWithin3s(r.summary);
}

TEST(RunScenariosTest, MovingInclinedPlatesWithDifferentFrictionSurvive) {
  // Fig. 9 bottom: +10 / -10 deg plates, each moving 1 m back and forth along
  // its own surface (the feet's heights part by up to 17 cm), mu 0.8 / 0.6.
  const std::string out = OutDir("moving");
  const RunResult r = RunMbc(Scenario("moving-plates"), out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(r.summary["survived"].get<bool>()) << r.output;
  EXPECT_NEAR(r.summary["sim_time_s"].get<double>(), 10.0, 1e-6);
  // The desired CoM rides with the feet; the feet stay on their plates.
  EXPECT_LT(r.summary["max_com_error_m"].get<double>(), 0.05);
  EXPECT_LT(r.summary["max_foot_slip_m"].get<double>(), 0.03);
}

TEST(RunScenariosTest, RockingAndHeavingPlatesSurvive) {
  // Beyond the paper: each plate pitching +-5 deg at 0.5 Hz about its centre
  // and heaving 3 cm, the robot starting with its plates' motion. Measured:
  // max CoM error 2.6 mm, max slip 0.1 mm, min CoP margin 21 mm.
  const std::string out = OutDir("rotating");
  const RunResult r = RunMbc(Scenario("rotating-plates"), out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(r.summary["survived"].get<bool>()) << r.output;
  EXPECT_NEAR(r.summary["sim_time_s"].get<double>(), 8.0, 1e-6);
  EXPECT_LT(r.summary["max_com_error_m"].get<double>(), 0.02);
  EXPECT_LT(r.summary["max_foot_slip_m"].get<double>(), 0.005);
  EXPECT_GT(r.summary["min_cop_margin_m"].get<double>(), 0.0);
}

TEST(RunScenariosTest, ADeckTurningAndTranslatingAtOnceIsRidden) {
  // The rotating-support target (docs/results.md, "Moving ground"): +-5 deg
  // at 0.5 Hz, mu 0.8, with 0.3 m of translation (5 s period), pitching
  // while surging and rolling while swaying. Measured: max CoM error 17.7 and
  // 20.6 mm, slip 0.1 mm each.
  for (const char* name : {"deck-pitch-surge", "deck-roll-sway"}) {
    SCOPED_TRACE(name);
    const std::string out = OutDir(name);
    const RunResult r = RunMbc(Scenario(std::string("moving-ground/") + name), out, "--in-process");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_TRUE(r.summary["survived"].get<bool>()) << r.output;
    EXPECT_NEAR(r.summary["sim_time_s"].get<double>(), 12.0, 1e-6);
    // The envelope's criteria for "ridden": 15 cm, 2 cm.
    EXPECT_LT(r.summary["max_com_error_m"].get<double>(), 0.04);
    EXPECT_LT(r.summary["max_foot_slip_m"].get<double>(), 0.02);
  }
}

TEST(RunScenariosTest, WithoutControlTheRobotFallsAndSaysWhy) {
  const std::string out = OutDir("nocontrol");
  const RunResult r = RunMbc(Scenario("no-control-falls"), out);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_FALSE(r.summary["survived"].get<bool>());
  ASSERT_TRUE(r.summary["fall_reason"].is_string());
  EXPECT_NE(r.summary["fall_reason"].get<std::string>().find("touched"), std::string::npos);
  EXPECT_NE(r.output.find("FELL"), std::string::npos);
}

TEST(RunScenariosTest, LockstepRunsAreReproducible) {
  const RunResult a = RunMbc(Scenario("forward-push"), OutDir("repro_a"));
  const RunResult b = RunMbc(Scenario("forward-push"), OutDir("repro_b"));
  ASSERT_EQ(a.status, 0);
  ASSERT_EQ(b.status, 0);
  // Every command of both runs, in order, hashed by the controller.
  ASSERT_FALSE(a.summary["command_stream_hash"].get<std::string>().empty());
  EXPECT_EQ(a.summary["command_stream_hash"], b.summary["command_stream_hash"]);
  for (const char* key : {"max_com_error_m", "final_com_error_m", "min_cop_margin_m",
                          "max_foot_slip_m", "ticks", "sim_time_s"}) {
    EXPECT_EQ(a.summary[key], b.summary[key]) << key;
  }
}

TEST(RunScenariosTest, BadScenarioIsAConfigurationError) {
  const std::string path = ::testing::TempDir() + "bad_scenario.yaml";
  std::ofstream(path) << "name: bad\nduration_s: 1.0\nstance: double\nplatez: {}\n";
  const RunResult r = RunMbc(path, OutDir("bad"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("bad_scenario.yaml:4"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("platez"), std::string::npos) << r.output;
}

/// Processes whose command line mentions `needle`, other than this one.
int CountProcesses(const std::string& needle) {
  int n = 0;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string pid = e.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    if (std::stoi(pid) == getpid()) continue;
    std::ifstream in(e.path() / "cmdline");
    std::string cmdline((std::istreambuf_iterator<char>(in)), {});
    if (cmdline.find(needle) != std::string::npos) ++n;
  }
  return n;
}

pid_t FindProcess(const std::string& exe_part, const std::string& needle) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string pid = e.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(e.path() / "cmdline");
    std::string cmdline((std::istreambuf_iterator<char>(in)), {});
    if (cmdline.find(exe_part) != std::string::npos && cmdline.find(needle) != std::string::npos) {
      return std::stoi(pid);
    }
  }
  return -1;
}

TEST(RunScenariosTest, KilledSimulatorStopsTheRunCleanly) {
  // A long copy of the forward push, so that it is still running when killed.
  const std::string scenario = ::testing::TempDir() + "long_forward_push.yaml";
  {
    std::ifstream in(Scenario("forward-push"));
    std::string text((std::istreambuf_iterator<char>(in)), {});
    text = std::regex_replace(text, std::regex("duration_s: 6.0"), "duration_s: 600.0");
    std::ofstream(scenario) << text;
  }
  const std::string out = OutDir("killed");
  mbc::process::SpawnOptions o;
  o.stdout_to = mbc::process::Redirect::File(out + ".out");
  o.stderr_to = mbc::process::Redirect::Stdout();
  mbc::process::Child launcher =
      mbc::process::Spawn({MBC_CLI, "run", scenario, "--out", out, "--quiet"}, o);
  pid_t sim = -1;
  for (int i = 0; i < 200 && sim < 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    sim = FindProcess("mbc-sim", out);
  }
  ASSERT_GT(sim, 0) << "mbc-sim did not start";
  // Killed once it is stepping, with the controller answering: the run's
  // log holds their messages (64 kB: a hundred or so steps).
  std::error_code ec;
  for (int i = 0; i < 1200 && !(fs::file_size(out + "/log.lcm", ec) > 65536 && !ec); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_GT(fs::file_size(out + "/log.lcm", ec), 65536u) << "the run did not start stepping";
  kill(sim, SIGKILL);
  EXPECT_EQ(launcher.Wait(), 1);
  std::ifstream in(out + ".out");
  const std::string output((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(output.find("mbc-sim was killed by signal 9"), std::string::npos) << output;
  // The controller saw the state stream stop and went to its safe mode.
  std::ifstream cin(out + "/mbc-controller.log");
  const std::string clog((std::istreambuf_iterator<char>(cin)), {});
  EXPECT_NE(clog.find("damping safe mode"), std::string::npos) << clog;
  const nlohmann::json summary = nlohmann::json::parse(std::ifstream(out + "/summary.json"));
  EXPECT_FALSE(summary["survived"].get<bool>());
  // No process of the run is left behind.
  EXPECT_EQ(CountProcesses(out), 0);
}

}  // namespace
