// `mbc run --in-process` against `mbc run` (processes on a private LCM bus)
// for every shipped lockstep scenario: the same command stream (hash), the
// same states and sensor readings in the log, the same outcome and graded numbers, and a
// summary.json with the same keys. Options that need the processes or a bus
// are refused with exit status 2.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include "mbc/bus/channels.h"
#include "mbc/bus/inbox.h"
#include "mbc/lcmt_robot_state.hpp"
#include "mbc/lcmt_sensors.hpp"
#include "mbc/simulator/scenario.h"
#include "run_command.h"

namespace {

namespace fs = std::filesystem;

/// `mbc run SCENARIO --out OUT --quiet EXTRA` (OUT emptied first).
mbc::testing::CommandResult RunMbc(const std::string& scenario, const std::string& out,
                                   const std::string& extra) {
  fs::remove_all(out);
  return mbc::testing::RunCommand(std::string(MBC_CLI) + " run " + scenario + " --out " + out +
                                  " --quiet " + extra);
}

/// OUT/summary.json; a discarded value when it is absent or not JSON.
nlohmann::json Summary(const std::string& out) {
  std::ifstream in(out + "/summary.json");
  return in ? nlohmann::json::parse(in, nullptr, false)
            : nlohmann::json(nlohmann::json::value_t::discarded);
}

/// The (seq, q, v, contact) of every MBC_STATE in a log, in order.
struct LoggedState {
  std::int64_t seq;
  std::vector<double> q, v;
  std::int8_t contact[2];
  bool operator==(const LoggedState& o) const {
    return seq == o.seq && q == o.q && v == o.v && contact[0] == o.contact[0] &&
           contact[1] == o.contact[1];
  }
};
std::vector<LoggedState> States(const std::string& log_path) {
  std::vector<LoggedState> out;
  lcm::LogFile log(log_path, "r");
  EXPECT_TRUE(log.good()) << log_path;
  if (!log.good()) return out;
  for (const lcm::LogEvent* ev = log.readNextEvent(); ev != nullptr; ev = log.readNextEvent()) {
    if (ev->channel != mbc::bus::kStateChannel) continue;
    mbc::lcmt_robot_state s;
    EXPECT_TRUE(mbc::bus::DecodeExact(ev->data, static_cast<size_t>(ev->datalen), &s));
    if (!out.empty() && out.back().seq == s.seq) continue;  // the simulator's copy (a loss)
    out.push_back({s.seq,
                   std::vector<double>(s.q, s.q + 19),
                   std::vector<double>(s.v, s.v + 18),
                   {s.foot_contact[0], s.foot_contact[1]}});
  }
  return out;
}

/// The encoded MBC_SENSORS messages of a log with run_id and crc32 (which
/// covers it) zeroed: what depends on the seed and the simulation only.
std::vector<std::vector<std::uint8_t>> SensorBytes(const std::string& log_path) {
  std::vector<std::vector<std::uint8_t>> out;
  std::int64_t last_seq = -1;
  lcm::LogFile log(log_path, "r");
  EXPECT_TRUE(log.good()) << log_path;
  if (!log.good()) return out;
  for (const lcm::LogEvent* ev = log.readNextEvent(); ev != nullptr; ev = log.readNextEvent()) {
    if (ev->channel != mbc::bus::kSensorsChannel) continue;
    mbc::lcmt_sensors m;
    EXPECT_TRUE(mbc::bus::DecodeExact(ev->data, static_cast<size_t>(ev->datalen), &m));
    if (m.seq == last_seq) continue;  // the simulator's copy (a loss)
    last_seq = m.seq;
    m.run_id = 0;
    m.crc32 = 0;
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
    m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
    out.push_back(std::move(bytes));
  }
  return out;
}

std::set<std::string> Keys(const nlohmann::json& j) {
  std::set<std::string> k;
  for (auto it = j.begin(); it != j.end(); ++it) k.insert(it.key());
  return k;
}

std::vector<std::string> LockstepScenarios() {
  std::vector<std::string> paths;
  for (const auto& e : fs::directory_iterator(std::string(MBC_CONFIG_DIR) + "/scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    if (mbc::LoadScenario(e.path().string()).clock == mbc::ClockMode::kLockstep) {
      paths.push_back(e.path().string());
    }
  }
  std::sort(paths.begin(), paths.end());
  return paths;
}

TEST(InProcessTest, EveryShippedLockstepScenarioRunsAsItsProcessesDo) {
  const std::vector<std::string> scenarios = LockstepScenarios();
  ASSERT_GE(scenarios.size(), 4u);
  for (const std::string& scenario : scenarios) {
    SCOPED_TRACE(scenario);
    const std::string name = fs::path(scenario).stem().string();
    const std::string dir = ::testing::TempDir() + "mbc_in_process_" + name;
    const mbc::testing::CommandResult lcm_run = RunMbc(scenario, dir + "_lcm", "");
    const mbc::testing::CommandResult mem_run = RunMbc(scenario, dir + "_memq", "--in-process");
    const nlohmann::json lcm = Summary(dir + "_lcm");
    const nlohmann::json mem = Summary(dir + "_memq");
    ASSERT_TRUE(lcm.is_object()) << lcm_run.output;
    ASSERT_TRUE(mem.is_object()) << mem_run.output;
    EXPECT_EQ(mem_run.status, lcm_run.status) << mem_run.output << lcm_run.output;
    // The same commands, bit for bit, in the same order.
    const std::string hash = lcm["command_stream_hash"].get<std::string>();
    EXPECT_EQ(hash.size(), 16u);
    EXPECT_EQ(mem["command_stream_hash"].get<std::string>(), hash);
    // The same summary contract, outcome and graded numbers. (Not
    // safe_mode_entries: the process run's controller enters its safe mode
    // when the simulator has stopped, before it is stopped itself.)
    EXPECT_EQ(Keys(mem), Keys(lcm));
    for (const char* key :
         {"survived", "fall_reason", "sim_time_s", "ticks", "max_com_error_m", "final_com_error_m",
          "initial_com_m", "min_cop_margin_m", "max_foot_slip_m", "min_trunk_height_ratio",
          "pushes", "commands_late", "commands_rejected", "states_rejected", "solver_fallbacks",
          "deadline_misses"}) {
      EXPECT_EQ(mem[key], lcm[key]) << key;
    }
    // Its log is readable, complete and holds the very states of the process
    // run: the same messages, but for the copies a loss on the process run's
    // bus made (the simulator's states again, the controller's answers again).
    EXPECT_EQ(mem["states_resent"], 0);
    EXPECT_EQ(mem["states_repeated"], 0);
    const std::int64_t resent = lcm["states_resent"].get<std::int64_t>();
    const std::map<std::string, std::int64_t> copies = {
        {mbc::bus::kStateChannel, resent},
        {mbc::bus::kSensorsChannel, resent},
        {mbc::bus::kCommandChannel, lcm["log"]["command_copies"].get<std::int64_t>()}};
    for (const char* channel :
         {mbc::bus::kStateChannel, mbc::bus::kCommandChannel, mbc::bus::kSimTruthChannel,
          mbc::bus::kSensorsChannel, mbc::bus::kControllerStatusChannel}) {
      const auto c = copies.find(channel);
      EXPECT_EQ(
          mem["log"]["messages"][channel].get<std::int64_t>(),
          lcm["log"]["messages"][channel].get<std::int64_t>() - (c == copies.end() ? 0 : c->second))
          << channel;
    }
    EXPECT_EQ(mem["log"]["state_seq_gaps"].get<int>(), 0);
    const std::vector<LoggedState> a = States(dir + "_lcm/log.lcm");
    const std::vector<LoggedState> b = States(dir + "_memq/log.lcm");
    EXPECT_FALSE(b.empty());
    EXPECT_TRUE(a == b) << a.size() << " states against " << b.size();
    // The sensors' noise is seeded by the sensors file, not by the run.
    const auto sensors_lcm = SensorBytes(dir + "_lcm/log.lcm");
    EXPECT_EQ(sensors_lcm.size(), a.size());
    EXPECT_TRUE(sensors_lcm == SensorBytes(dir + "_memq/log.lcm"));
    for (const char* file : {"sim_summary.json", "controller_summary.json"}) {
      EXPECT_TRUE(fs::exists(dir + "_memq/" + file)) << file;
    }
  }
}

// Another robot, by its scenario's `robot` key and by `--robot`: both
// processes (which get it on their command lines) and the in-process run
// build it from its robot file and agree bit for bit; TALOS (90 kg) and G1
// (33 kg) from example-robot-data ride the forward push scaled to them (64 %
// of their own capture bound, config/scenarios/robots/ROBOT/) on the
// simulator's truth, with their arms and upper bodies locked. (The biped's
// 120 N is 112 % of G1's bound: since the simulator has joint stops, G1's
// knees reach their straight limit 0.14 s after it, and it falls.)
TEST(InProcessTest, PublicRobotsRideTheForwardPushAsTheirProcessesDo) {
  for (const char* robot : {"talos", "g1"}) {
    SCOPED_TRACE(robot);
    const std::string scenario =
        std::string(MBC_CONFIG_DIR) + "/scenarios/robots/" + robot + "/forward-push.yaml";
    const std::string file = std::string(MBC_CONFIG_DIR) + "/robots/" + robot + ".yaml";
    const std::string dir = ::testing::TempDir() + "mbc_in_process_" + robot;
    const mbc::testing::CommandResult lcm_run = RunMbc(scenario, dir + "_lcm", "--robot " + file);
    const mbc::testing::CommandResult mem_run = RunMbc(scenario, dir + "_memq", "--in-process");
    const nlohmann::json lcm = Summary(dir + "_lcm");
    const nlohmann::json mem = Summary(dir + "_memq");
    ASSERT_TRUE(lcm.is_object()) << lcm_run.output;
    ASSERT_TRUE(mem.is_object()) << mem_run.output;
    EXPECT_EQ(mem["command_stream_hash"], lcm["command_stream_hash"]);
    EXPECT_EQ(mem["robot"], robot);
    EXPECT_TRUE(mem["survived"].get<bool>()) << mem_run.output;
    EXPECT_EQ(mem["pushes"].size(), 1u);
    EXPECT_LT(mem["max_foot_slip_m"].get<double>(), 0.01);
  }
}

// On the estimate too (realistic sensors): G1 with the softer posture hold
// of its robot file's `params` (config/controller-g1.yaml), which mbc run
// gives the controller since the scenario names the default parameters.
TEST(InProcessTest, G1RidesTheForwardPushOnTheEstimateWithItsOwnParameters) {
  const std::string scenario =
      std::string(MBC_CONFIG_DIR) + "/scenarios/robots/g1/forward-push.yaml";
  const std::string dir = ::testing::TempDir() + "mbc_in_process_g1_estimated";
  const mbc::testing::CommandResult run = RunMbc(scenario, dir, "--in-process --state estimated");
  const nlohmann::json s = Summary(dir);
  ASSERT_TRUE(s.is_object()) << run.output;
  EXPECT_TRUE(s["survived"].get<bool>()) << run.output;
  EXPECT_GT(s["estimation"]["samples"].get<int>(), 5000);
  EXPECT_EQ(s["estimation"]["sensor_faults"]["encoders"]["saturated"].get<int>(), 0);
  EXPECT_LT(s["estimation"]["base_velocity_rmse_m_s"].get<double>(), 0.05);
}

// `--sim-arg=--stop-after-fall=0.2` (what `mbc envelope` gives its trials):
// a push that fells the robot ends the run 0.2 s after the first touch of a
// link other than the soles, in-process as with the processes, and what
// happened up to the fall is what a run to the end shows.
TEST(InProcessTest, AFallenRunStopsSoonAfterTheFallWhenAsked) {
  const std::string dir = ::testing::TempDir() + "mbc_in_process_stop_after_fall";
  fs::create_directories(dir);
  const std::string scenario = dir + "/hard-push.yaml";
  std::ofstream(scenario)
      << "name: hard-push\nduration_s: 3.0\nclock: lockstep\nstance: double\n"
         "control_period_s: 0.001\npushes:\n"
         "  - {start_s: 0.5, duration_s: 0.1, force_n: [400, 0, 0], body: com}\n"
         "controller: {params: "
      << MBC_CONFIG_DIR << "/controller.yaml, strategy: linear_priority}\n";
  const mbc::testing::CommandResult full = RunMbc(scenario, dir + "/full", "--in-process");
  const mbc::testing::CommandResult lcm_run =
      RunMbc(scenario, dir + "/lcm", "--sim-arg=--stop-after-fall=0.2");
  const mbc::testing::CommandResult mem_run =
      RunMbc(scenario, dir + "/memq", "--in-process --sim-arg=--stop-after-fall=0.2");
  const nlohmann::json f = Summary(dir + "/full");
  const nlohmann::json lcm = Summary(dir + "/lcm");
  const nlohmann::json mem = Summary(dir + "/memq");
  ASSERT_TRUE(f.is_object()) << full.output;
  ASSERT_TRUE(lcm.is_object()) << lcm_run.output;
  ASSERT_TRUE(mem.is_object()) << mem_run.output;
  const nlohmann::json f_sim = nlohmann::json::parse(std::ifstream(dir + "/full/sim_summary.json"));
  ASSERT_TRUE(f_sim["other_contact"].get<bool>()) << full.output;
  const double fall_s = f_sim["other_contact_time_s"].get<double>();
  EXPECT_EQ(f_sim["exit_reason"], "completed");
  EXPECT_NEAR(f["sim_time_s"].get<double>(), 3.0, 0.002);
  for (const auto* run : {&lcm_run, &mem_run}) {
    const std::string out = dir + (run == &lcm_run ? "/lcm" : "/memq");
    SCOPED_TRACE(out);
    const nlohmann::json s = Summary(out);
    const nlohmann::json sim = nlohmann::json::parse(std::ifstream(out + "/sim_summary.json"));
    EXPECT_EQ(run->status, full.status) << run->output;
    EXPECT_FALSE(s["survived"].get<bool>());
    EXPECT_EQ(s["fall_reason"], f["fall_reason"]);
    EXPECT_EQ(sim["exit_reason"], "fell");
    EXPECT_EQ(sim["other_contact_time_s"].get<double>(), fall_s);
    // The state after 0.2 s of falling is the last, and the run ends as
    // one that ran to its end does: every state answered as there.
    EXPECT_GE(s["sim_time_s"].get<double>(), fall_s + 0.2 - 1e-9);
    EXPECT_LE(s["sim_time_s"].get<double>(), fall_s + 0.2 + 0.001 + 1e-9);
    const auto unanswered = [](const nlohmann::json& j) {
      return j["log"]["states"].get<std::int64_t>() - j["log"]["commands"].get<std::int64_t>();
    };
    EXPECT_EQ(unanswered(s), unanswered(f));
  }
  EXPECT_EQ(mem["command_stream_hash"], lcm["command_stream_hash"]);
  EXPECT_EQ(mem["sim_time_s"], lcm["sim_time_s"]);
  // Up to the stop, the states are those of the run to the end.
  const std::vector<LoggedState> a = States(dir + "/full/log.lcm");
  const std::vector<LoggedState> b = States(dir + "/memq/log.lcm");
  ASSERT_LT(b.size(), a.size());
  EXPECT_TRUE(std::equal(b.begin(), b.end(), a.begin()));
}

TEST(InProcessTest, WhatNeedsTheProcessesIsRefused) {
  const std::string scenario = std::string(MBC_CONFIG_DIR) + "/scenarios/forward-push.yaml";
  const std::string out = ::testing::TempDir() + "mbc_in_process_refused";
  for (const std::string& extra :
       {std::string("--realtime"), std::string("--faults command.jitter=0-1ms"),
        std::string("--restart-controller"), std::string("--snapshots 2"),
        std::string("--controller-arg=--no-stale-guard"), std::string("--sim-arg=--hold-time=1"),
        std::string("--lcm-logger")}) {
    const mbc::testing::CommandResult r = RunMbc(scenario, out, "--in-process " + extra);
    EXPECT_EQ(r.status, 2) << extra << ": " << r.output;
    EXPECT_NE(r.output.find("--in-process"), std::string::npos) << extra << ": " << r.output;
    EXPECT_FALSE(fs::exists(out + "/summary.json")) << extra;
  }
}

}  // namespace
