// The plan of `mbc run` (PlanRun) and the one scenario-to-controller
// configuration (ControllerConfigOf, ControllerArgs): what each process is
// told, read back the way mbc-controller reads it (CLI11), with nothing started.
#include "mbc/run/launcher.h"

#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <CLI/CLI.hpp>

#include "mbc/bus/realtime.h"
#include "mbc/run/controller_config.h"

namespace mbc::run {
namespace {

namespace fs = std::filesystem;

/// The value after `flag` in argv; empty when absent.
std::string After(const std::vector<std::string>& argv, const std::string& flag) {
  const auto it = std::find(argv.begin(), argv.end(), flag);
  return it == argv.end() || it + 1 == argv.end() ? "" : *(it + 1);
}

bool Has(const std::vector<std::string>& argv, const std::string& word) {
  return std::find(argv.begin(), argv.end(), word) != argv.end();
}

/// --friction as mbc-controller declares and parses it.
std::vector<double> ParseFriction(const std::string& value) {
  CLI::App app;
  std::vector<double> friction;
  app.add_option("--friction", friction)->delimiter(',')->expected(2);
  app.parse("--friction " + value, false);
  return friction;
}

LaunchOptions Options(const std::string& scenario) {
  LaunchOptions o;
  o.scenario_path = scenario;
  o.out_dir = "/tmp/out";
  o.sim_exe = "/bin/mbc-sim";
  o.controller_exe = "/bin/mbc-controller";
  return o;
}

class Plan : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("mbc_launcher_test_" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  /// A scenario beside a copy of the shipped parameters named mine.yaml.
  std::string Scenario(const std::string& left, const std::string& right) {
    fs::copy_file(fs::path(MBC_CONFIG_DIR) / "controller.yaml", dir_ / "mine.yaml",
                  fs::copy_options::overwrite_existing);
    const fs::path p = dir_ / "s.yaml";
    std::ofstream(p)
        << "name: plan-test\nduration_s: 2.0\nclock: lockstep\nstance: double\n"
           "plates:\n  left: {friction: "
        << left << "}\n  right: {friction: " << right
        << "}\ncontroller: {params: mine.yaml, strategy: angular_priority, mode: zero_torque}\n";
    return p.string();
  }
  fs::path dir_;
};

TEST_F(Plan, AShippedScenarioResolvesIntoEveryProcesssCommandLine) {
  const std::string scenario = std::string(MBC_CONFIG_DIR) + "/scenarios/forward-push.yaml";
  const RunPlan p = PlanRun(Options(scenario), 0x1234, "/bin/mbc");
  EXPECT_EQ(p.scenario.name, "forward-push");
  EXPECT_FALSE(p.realtime);
  EXPECT_EQ(p.run_id_hex, "1234");
  EXPECT_EQ(p.bus_name, "mbc-1234");
  EXPECT_EQ(p.log_path, "/tmp/out/log.lcm");
  EXPECT_EQ(p.controller_config.params_path,
            std::string(MBC_SOURCE_DIR) + "/config/controller.yaml");

  // The run's own logger keeps its priority (--nice 0): the tools' default
  // of 10 is for those that watch a run.
  const std::vector<std::string> logger = {"/bin/mbc",        "record",
                                           "--builtin",       "--quiet",
                                           "--nice",          "0",
                                           "--lcm-url",       p.url,
                                           "--stop-with",     std::to_string(getpid()),
                                           "/tmp/out/log.lcm"};
  EXPECT_EQ(p.logger.argv, logger);
  EXPECT_TRUE(p.faults.argv.empty());

  const std::vector<std::string>& c = p.controller.argv;
  EXPECT_EQ(c.front(), "/bin/mbc-controller");
  EXPECT_EQ(After(c, "--clock"), "sim");
  EXPECT_EQ(After(c, "--run-id"), std::to_string(0x1234));
  EXPECT_EQ(After(c, "--params"), p.controller_config.params_path);
  EXPECT_EQ(After(c, "--strategy"), "linear_priority");
  EXPECT_EQ(After(c, "--friction"), "0.8,0.8");  // flat plates: the default 0.8
  EXPECT_EQ(After(c, "--summary"), "/tmp/out/controller_summary.json");
  EXPECT_FALSE(Has(c, "--mode"));
  EXPECT_FALSE(Has(c, "--state-channel"));
  EXPECT_FALSE(Has(c, "--realtime"));  // lockstep: no real-time scheduling
  EXPECT_TRUE(p.scheduling.empty());
  EXPECT_EQ(p.controller.log_file, "/tmp/out/mbc-controller.log");

  const std::vector<std::string>& s = p.sim.argv;
  EXPECT_EQ(s[0], "/bin/mbc-sim");
  EXPECT_EQ(s[1], scenario);
  EXPECT_EQ(After(s, "--clock"), "lockstep");
  EXPECT_EQ(After(s, "--run-id"), std::to_string(0x1234));
  EXPECT_EQ(After(s, "--lcm-url"), p.url);
}

TEST_F(Plan, RealtimeLoopsGetSchedFifoAndOneCpuWherePermitted) {
  LaunchOptions o = Options(std::string(MBC_CONFIG_DIR) + "/scenarios/forward-push.yaml");
  o.realtime = true;
  std::string why_not;
  const bool permitted = bus::MayScheduleRealtime(&why_not);
  const RunPlan p = PlanRun(o, 7, "/bin/mbc");
  for (const ProcessPlan* proc : {&p.controller, &p.sim}) {
    SCOPED_TRACE(proc->name);
    EXPECT_EQ(Has(proc->argv, "--realtime"), permitted);
    const int cpu = bus::LoopCpu();
    if (permitted && cpu >= 0) {
      EXPECT_EQ(After(proc->argv, "--cpu"), std::to_string(cpu));
    } else {
      EXPECT_FALSE(Has(proc->argv, "--cpu"));
    }
  }
  EXPECT_NE(p.scheduling.find(permitted ? "SCHED_FIFO 80" : "not permitted"), std::string::npos)
      << p.scheduling;
  // --no-rt-scheduling leaves both at SCHED_OTHER, and says so.
  o.rt_scheduling = false;
  const RunPlan q = PlanRun(o, 7, "/bin/mbc");
  EXPECT_FALSE(Has(q.controller.argv, "--realtime"));
  EXPECT_FALSE(Has(q.sim.argv, "--realtime"));
  EXPECT_NE(q.scheduling.find("--no-rt-scheduling"), std::string::npos) << q.scheduling;
}

TEST_F(Plan, FrictionReachesTheControllerAsTheScenariosVeryDoubles) {
  // 0.1 + 0.2 is 0.30000000000000004; six decimals (std::to_string) lost it.
  const std::string scenario = Scenario("0.30000000000000004", "0.123456789012345678");
  const RunPlan p = PlanRun(Options(scenario), 1, "/bin/mbc");
  EXPECT_EQ(p.controller_config.friction[0], 0.1 + 0.2);
  const std::vector<double> told = ParseFriction(After(p.controller.argv, "--friction"));
  ASSERT_EQ(told.size(), 2u);
  EXPECT_EQ(told[0], p.scenario.plates[0].friction);
  EXPECT_EQ(told[1], p.scenario.plates[1].friction);
  // The rest of the scenario's controller block, and params beside the scenario.
  EXPECT_EQ(p.controller_config.params_path, (dir_ / "mine.yaml").string());
  EXPECT_EQ(After(p.controller.argv, "--strategy"), "angular_priority");
  EXPECT_EQ(After(p.controller.argv, "--mode"), "zero_torque");
}

TEST_F(Plan, FaultsPutTheInjectorBetweenControllerAndSimulator) {
  LaunchOptions o = Options(std::string(MBC_CONFIG_DIR) + "/scenarios/forward-push.yaml");
  o.realtime = true;
  o.faults = "state.drop=0.1,seed=3";
  const RunPlan p = PlanRun(o, 5, "/bin/mbc");
  EXPECT_TRUE(p.realtime);
  ASSERT_FALSE(p.faults.argv.empty());
  EXPECT_EQ(p.faults.argv[1], "faults");
  EXPECT_NE(p.faults.argv[2].find("state.drop=0.1"), std::string::npos) << p.faults.argv[2];
  EXPECT_EQ(After(p.faults.argv, "--summary"), "/tmp/out/faults_summary.json");
  EXPECT_EQ(After(p.faults.argv, "--stop-with"), std::to_string(getpid()));
  EXPECT_EQ(After(p.controller.argv, "--clock"), "wall");
  EXPECT_EQ(After(p.controller.argv, "--state-channel"), "MBC_STATE_FAULTED");
  EXPECT_EQ(After(p.sim.argv, "--clock"), "realtime");
  EXPECT_EQ(After(p.sim.argv, "--command-channel"), "MBC_COMMAND_FAULTED");
}

TEST_F(Plan, BadInputIsAPlanErrorThatSaysWhy) {
  const std::string scenario = std::string(MBC_CONFIG_DIR) + "/scenarios/forward-push.yaml";
  LaunchOptions o = Options(scenario);
  o.faults = "state.drop=0.1";
  try {
    PlanRun(o, 1, "/bin/mbc");
    FAIL() << "lockstep with drops was accepted";
  } catch (const PlanError& e) {
    EXPECT_NE(std::string(e.what()).find("realtime"), std::string::npos) << e.what();
  }
  o.faults = "state.nonsense=1";
  EXPECT_THROW(PlanRun(o, 1, "/bin/mbc"), PlanError);
  const std::string missing = (dir_ / "missing.yaml").string();
  try {
    PlanRun(Options(missing), 1, "/bin/mbc");
    FAIL() << "a missing scenario was accepted";
  } catch (const PlanError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
}

TEST(ControllerConfig, ParamsPathsResolveAbsoluteInTreeOrBesideTheScenario) {
  EXPECT_EQ(ScenarioRelativePath("/abs/p.yaml", "/x/s.yaml"), "/abs/p.yaml");
  EXPECT_EQ(ScenarioRelativePath("config/controller.yaml", "/x/s.yaml"),
            std::string(MBC_SOURCE_DIR) + "/config/controller.yaml");
  EXPECT_EQ(ScenarioRelativePath("no-such-file.yaml", "/x/s.yaml"), "/x/no-such-file.yaml");
}

TEST(ControllerConfig, ExactDoubleReadsBackAsTheSameDoubleThroughCli11) {
  EXPECT_EQ(ExactDouble(0.8), "0.8");
  EXPECT_EQ(ExactDouble(0.6), "0.6");
  EXPECT_EQ(ExactDouble(1), "1");
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> friction(0.0, 10.0);
  for (int i = 0; i < 20000; ++i) {
    // Uniform values, and arbitrary bit patterns of positive finite doubles.
    double x = friction(rng);
    if (i % 2 == 1) {
      const std::uint64_t bits = rng() & 0x7fefffffffffffffULL;
      std::memcpy(&x, &bits, sizeof(x));
    }
    const std::string text = ExactDouble(x);
    const std::vector<double> back = ParseFriction(text + "," + text);
    ASSERT_EQ(back.size(), 2u);
    ASSERT_EQ(back[0], x) << text;
    ASSERT_EQ(std::strtod(text.c_str(), nullptr), x) << text;
  }
}

TEST(ControllerConfig, ArgsCarryModeOnlyWhenNotBalance) {
  ControllerConfig c;
  c.params_path = "/p.yaml";
  c.strategy = "0.5";
  c.friction = {0.8, 0.6};
  const std::vector<std::string> balance = {"--params", "/p.yaml",    "--strategy",
                                            "0.5",      "--friction", "0.8,0.6"};
  EXPECT_EQ(ControllerArgs(c), balance);
  c.mode = ControllerMode::kZeroTorque;
  std::vector<std::string> zero = balance;
  zero.insert(zero.end(), {"--mode", ToString(ControllerMode::kZeroTorque)});
  EXPECT_EQ(ControllerArgs(c), zero);
  c.state = "estimated";
  zero.insert(zero.end(), {"--state", "estimated"});
  EXPECT_EQ(ControllerArgs(c), zero);
}

// The estimator is told the plates that translate: every plate's normal and
// each term's axis, turned into world by the plate's mean orientation, as
// exact text; not a turning plate, and nothing on the true state.
TEST(ControllerConfig, EstimatedRunsAreToldThePlatesThatDoNotTurn) {
  const std::string dir = std::string(MBC_SOURCE_DIR) + "/config/scenarios/";
  ControllerConfig c =
      ControllerConfigOf(LoadScenario(dir + "moving-plates.yaml"), dir + "moving-plates.yaml");
  ASSERT_EQ(c.support.size(), 2u);
  const double s10 = std::sin(10 * M_PI / 180), c10 = std::cos(10 * M_PI / 180);
  EXPECT_EQ(c.support[0].foot, 0);
  EXPECT_NEAR(c.support[0].axis_W[0], c10, 1e-15);
  EXPECT_NEAR(c.support[0].axis_W[2], -s10, 1e-15);  // pitched +10 deg about y: x dips
  EXPECT_NEAR(c.support[1].axis_W[2], s10, 1e-15);
  EXPECT_EQ(c.support[1].amplitude_m, 0.5);
  EXPECT_EQ(c.support[1].period_s, 5.0);
  EXPECT_EQ(c.support[1].phase_deg, 90.0);
  EXPECT_NEAR(c.support_normal[0][0], s10, 1e-15);
  EXPECT_NEAR(c.support_normal[1][0], -s10, 1e-15);
  std::vector<std::string> args = ControllerArgs(c);
  EXPECT_EQ(std::count(args.begin(), args.end(), "--support-motion"), 0) << "true state";
  c.state = "estimated";
  args = ControllerArgs(c);
  EXPECT_EQ(std::count(args.begin(), args.end(), "--support-normal"), 2);
  ASSERT_EQ(std::count(args.begin(), args.end(), "--support-motion"), 2);
  const auto it = std::find(args.begin(), args.end(), "--support-motion");
  EXPECT_EQ(*(it + 1), "left:" + ExactDouble(c.support[0].axis_W[0]) + ",0," +
                           ExactDouble(c.support[0].axis_W[2]) + ",0.5,5,90");
  // A shipped scenario's controller, on the estimate.
  const auto estimated = [&dir](const std::string& file) {
    ControllerConfig e = ControllerConfigOf(LoadScenario(dir + file), dir + file);
    e.state = "estimated";
    return e;
  };
  const ControllerConfig turning = estimated("rotating-plates.yaml");
  EXPECT_TRUE(turning.support.empty());
  args = ControllerArgs(turning);
  EXPECT_EQ(std::count(args.begin(), args.end(), "--support-normal"), 0);
  // Still plates are described too (their normals, no motion), so that a
  // sole's tilt on them can be read.
  const ControllerConfig still = estimated("forward-push.yaml");
  EXPECT_TRUE(still.support.empty());
  args = ControllerArgs(still);
  ASSERT_EQ(std::count(args.begin(), args.end(), "--support-normal"), 2);
  EXPECT_EQ(*(std::find(args.begin(), args.end(), "--support-normal") + 1), "left:0,0,1");
  EXPECT_EQ(std::count(args.begin(), args.end(), "--support-motion"), 0);
}

}  // namespace
}  // namespace mbc::run
