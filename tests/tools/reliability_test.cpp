// Behaviour under faults, end to end: `mbc run` (its own private bus) with
// the fault injector between the simulator and the controller, realtime
// clocks, and the protections switched off to show what they guard against.
// Realtime runs take SCHED_FIFO (--rt-priority) where allowed, so that they
// test the system rather than the machine's load.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include "mbc/bus/channels.h"
#include "mbc/bus/inbox.h"
#include "mbc/controller_service/events.h"
#include "mbc/estimator/estimator.h"
#include "mbc/lcmt_controller_status.hpp"
#include "mbc/lcmt_estimate.hpp"
#include "mbc/lcmt_joint_command.hpp"
#include "mbc/lcmt_text_status.hpp"
#include "run_fixture.h"
#include "subprocess.h"

namespace mbc {
namespace {

namespace fs = std::filesystem;
using testing::RemoveOnExit;
using testing::Subprocess;

constexpr double kPeriod = 0.001;

/// forward-push.yaml cut to 3 s (the push at 1.0 s for 0.1 s, 120 N).
std::string ShortForwardPush(const fs::path& dir) {
  const std::string path = (dir / "forward-push-3s.yaml").string();
  std::ifstream in(std::string(MBC_CONFIG_DIR) + "/scenarios/forward-push.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::size_t at = text.find("duration_s: 6.0");
  if (at != std::string::npos) text.replace(at, 15, "duration_s: 3.0");
  std::ofstream(path) << text;
  return path;
}

struct RunResult {
  int status = -1;
  std::string output;
  nlohmann::json summary;
  fs::path dir;
};

std::vector<std::string> RunArgs(const std::string& scenario, const fs::path& out,
                                 const std::vector<std::string>& extra) {
  std::vector<std::string> argv = {MBC_CLI, "run", scenario, "--out", out.string(), "--quiet"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return argv;
}

RunResult Finish(Subprocess* p, const fs::path& out) {
  RunResult r;
  r.dir = out;
  r.status = p->Wait(120);
  r.output = p->output();
  std::ifstream in(out / "summary.json");
  if (in) r.summary = nlohmann::json::parse(in, nullptr, false);
  return r;
}

RunResult MbcRun(const std::string& scenario, const fs::path& out,
                 const std::vector<std::string>& extra) {
  Subprocess p(RunArgs(scenario, out, extra));
  return Finish(&p, out);
}

std::vector<std::string> Realtime(std::vector<std::string> extra) {
  extra.insert(extra.begin(), {"--realtime", "--rt-priority", "20"});
  return extra;
}

/// What the log holds of the controller's output.
struct Command {
  std::int64_t seq;
  std::int8_t mode;
  double log_time_s;
  double tau[12];
};
struct Logged {
  std::vector<Command> commands;
  std::vector<lcmt_controller_status> statuses;
  std::vector<std::pair<double, std::string>> controller_events;     // (log time, text)
  std::vector<std::pair<double, std::string>> controller_events_at;  // (time stamp [s], text)
  int controller_starts = 0;  ///< kEventStarted events: one per controller process
};

Logged ReadLog(const fs::path& dir) {
  Logged out;
  lcm::LogFile log((dir / "log.lcm").string(), "r");
  EXPECT_TRUE(log.good());
  if (!log.good()) return out;
  std::int64_t first = -1;
  for (const lcm::LogEvent* ev = log.readNextEvent(); ev != nullptr; ev = log.readNextEvent()) {
    if (first < 0) first = ev->timestamp;
    const double t = static_cast<double>(ev->timestamp - first) * 1e-6;
    const auto size = static_cast<std::size_t>(ev->datalen);
    if (ev->channel == bus::kCommandChannel) {
      lcmt_joint_command c;
      if (!bus::DecodeExact(ev->data, size, &c)) continue;
      Command k{c.seq, c.mode, t, {}};
      std::copy(c.tau, c.tau + 12, k.tau);
      out.commands.push_back(k);
    } else if (ev->channel == bus::kControllerStatusChannel) {
      lcmt_controller_status s;
      if (bus::DecodeExact(ev->data, size, &s)) out.statuses.push_back(s);
    } else if (ev->channel == bus::kControllerEventsChannel) {
      lcmt_text_status e;
      if (!bus::DecodeExact(ev->data, size, &e)) continue;
      out.controller_events.emplace_back(t, e.text);
      out.controller_starts += e.code == kEventStarted;
      out.controller_events_at.emplace_back(static_cast<double>(e.utime) * 1e-6, e.text);
    }
  }
  return out;
}

double MaxJointChange(const Command& a, const Command& b) {
  double m = 0;
  for (int i = 0; i < 12; ++i) m = std::max(m, std::abs(a.tau[i] - b.tau[i]));
  return m;
}

/// Around a state blackout of [start, start + length): the controller's last
/// balance command before it, its first after it, and the first damping one.
struct Resumption {
  const Command* last_before = nullptr;
  const Command* first_after = nullptr;
  const Command* first_damping = nullptr;
  double torque_jump =
      0;  ///< largest change of one joint's torque, first_after - last_before [N m]
};

Resumption AroundBlackout(const Logged& log, double start_s, double length_s) {
  Resumption r;
  const auto s0 = static_cast<std::int64_t>(std::llround(start_s / kPeriod));
  const auto s1 = static_cast<std::int64_t>(std::llround((start_s + length_s) / kPeriod));
  for (const Command& c : log.commands) {
    if (c.mode == lcmt_joint_command::MODE_BALANCE && c.seq < s0) r.last_before = &c;
    if (c.mode == lcmt_joint_command::MODE_BALANCE && c.seq >= s1 && r.first_after == nullptr) {
      r.first_after = &c;
    }
    // Damping answers the last state it had, the one before the blackout.
    if (c.mode == lcmt_joint_command::MODE_DAMPING && c.seq >= s0 - 1 && c.seq < s1 &&
        r.first_damping == nullptr) {
      r.first_damping = &c;
    }
  }
  if (r.last_before != nullptr && r.first_after != nullptr) {
    r.torque_jump = MaxJointChange(*r.first_after, *r.last_before);
  }
  return r;
}

/// Whether a realtime run kept up with the wall clock: summary.json's
/// real_time_factor (simulated time over the run's wall time, start-up
/// included) at least 0.75; a 3 s run here gives 0.89. (mbc-sim's
/// realtime_overruns do not tell: it counts one in nearly every period of a
/// run that keeps up.) What a test of a realtime run grades is timing (a
/// stale period, a torque at resumption); on a machine too loaded for the
/// run to keep 1 kHz (a real-time factor of 0.5 was seen at a load average of
/// 16 on 2 cores, SCHED_FIFO 20 or not) there is nothing to grade, and the
/// test says so instead of failing or passing.
bool KeptRealTime(const RunResult& r, std::string* why) {
  if (!r.summary.is_object() || !r.summary.contains("real_time_factor")) {
    *why = "no summary.json in " + r.dir.string();
    return false;
  }
  const double factor = r.summary["real_time_factor"].get<double>();
  *why = r.dir.filename().string() + ": real-time factor " + std::to_string(factor);
  return factor >= 0.75;
}

#define MBC_SKIP_UNLESS_REAL_TIME(run)                                                        \
  do {                                                                                        \
    std::string why_;                                                                         \
    if (!KeptRealTime(run, &why_)) {                                                          \
      GTEST_SKIP() << "the machine is too loaded for a realtime run to keep 1 kHz: " << why_; \
    }                                                                                         \
  } while (false)

bool HasEvent(const Logged& log, const std::string& part) {
  for (const auto& [t, text] : log.controller_events) {
    if (text.find(part) != std::string::npos) return true;
  }
  return false;
}

class Reliability : public ::testing::Test {
 protected:
  void SetUp() override {
    tmp_.dir = fs::temp_directory_path() /
               ("mbc_reliability_" +
                std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
                std::to_string(getpid()));
    fs::create_directories(tmp_.dir);
    scenario_ = ShortForwardPush(tmp_.dir);
  }
  fs::path Out(const std::string& name) const { return tmp_.dir / name; }

  RemoveOnExit tmp_;
  std::string scenario_;
};

TEST_F(Reliability, ForwardPushSurvivesTenPercentCommandLossAndJitter) {
  const std::string spec = "command.drop=0.1,command.jitter=0-5ms,seed=7";
  const RunResult r = MbcRun(scenario_, Out("loss"), Realtime({"--faults", spec}));
  MBC_SKIP_UNLESS_REAL_TIME(r);
  ASSERT_EQ(r.status, 0) << r.output;
  ASSERT_TRUE(r.summary["survived"].get<bool>()) << r.summary.dump(2);
  const nlohmann::json& f = r.summary["faults"]["command"];
  const double dropped = f["dropped"].get<double>() / f["received"].get<double>();
  EXPECT_GT(dropped, 0.08);
  EXPECT_LT(dropped, 0.12);
  EXPECT_LE(f["max_latency_s"].get<double>(), 0.005);
  EXPECT_GT(f["max_latency_s"].get<double>(), 0.0045);
  // Overtaken commands are refused by the simulator, not applied late.
  EXPECT_GT(r.summary["commands_rejected_by"]["out_of_order"].get<int>(), 0);
  EXPECT_EQ(r.summary["faults"]["state"]["dropped"].get<int>(), 0);
  std::printf(
      "10%% command loss + 0-5 ms jitter: survived, max CoM error %.4f m, %d of %d commands "
      "dropped, %d refused out of order, %d late, hold expired %d steps\n",
      r.summary["max_com_error_m"].get<double>(), f["dropped"].get<int>(), f["received"].get<int>(),
      r.summary["commands_rejected_by"]["out_of_order"].get<int>(),
      r.summary["commands_late"].get<int>(), r.summary["hold_expired_steps"].get<int>());

  // Without holding a command past its own period (hold time 0) nearly every
  // jittered command is too old on arrival: joint damping only, and it falls.
  const RunResult bare = MbcRun(scenario_, Out("loss_nohold"),
                                Realtime({"--faults", spec, "--sim-arg=--hold-time=0"}));
  MBC_SKIP_UNLESS_REAL_TIME(bare);
  EXPECT_EQ(bare.status, 1) << bare.output;
  EXPECT_FALSE(bare.summary["survived"].get<bool>());
  EXPECT_GT(bare.summary["hold_expired_steps"].get<int>(), 500);
}

TEST_F(Reliability, StateBlackoutEntersSafeModeAndResumesWithoutATorqueJump) {
  const double start = 2.0, length = 0.05;
  const std::string spec = "state.blackout=2.0+0.05";
  const RunResult r = MbcRun(scenario_, Out("blackout"), Realtime({"--faults", spec}));
  MBC_SKIP_UNLESS_REAL_TIME(r);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(r.summary["survived"].get<bool>());
  EXPECT_EQ(r.summary["faults"]["state"]["blacked_out"].get<int>(), 50);
  const Logged log = ReadLog(r.dir);
  // Entered for the blackout, stamped with the last state it had (and once
  // more at the end, when the simulator stops before the controller does;
  // more often only when the machine stalled the simulator for 20 ms).
  int entries = 0;
  for (const auto& [t, text] : log.controller_events_at) {
    if (text.find("damping safe mode") != std::string::npos && std::abs(t - start) < 0.0015) {
      ++entries;
    }
  }
  EXPECT_EQ(entries, 1);
  EXPECT_TRUE(HasEvent(log, "no fresh state for longer than the stale period: damping safe mode"));
  EXPECT_TRUE(HasEvent(log, "fresh state again: balancing"));
  const Resumption res = AroundBlackout(log, start, length);
  ASSERT_NE(res.last_before, nullptr);
  ASSERT_NE(res.first_after, nullptr);
  ASSERT_NE(res.first_damping, nullptr);
  // Said on the status channel too: mode and fault flag, on every tick of
  // the safe mode (stamped with the last state before the blackout). How
  // many ticks the safe mode has is the machine's: the simulator catches up
  // after a stall, which shortens the blackout in wall time, and a loaded
  // machine spaces the ticks. The properties: every safe-mode tick sends
  // damping and says so, and the ticks go on until the state is back.
  int stale_statuses = 0;
  for (const lcmt_controller_status& s : log.statuses) {
    if ((s.fault_flags & lcmt_controller_status::FAULT_STALE_STATE) == 0) continue;
    EXPECT_EQ(s.mode, lcmt_joint_command::MODE_DAMPING);
    stale_statuses += std::abs(static_cast<double>(s.utime) * 1e-6 - start) < 0.0015;
  }
  const auto s0 = static_cast<std::int64_t>(std::llround(start / kPeriod));
  const auto s1 = static_cast<std::int64_t>(std::llround((start + length) / kPeriod));
  int damping_commands = 0;
  double last_tick = res.first_damping->log_time_s, longest_gap = 0;
  for (const Command& c : log.commands) {
    if (c.mode != lcmt_joint_command::MODE_DAMPING || c.seq < s0 - 1 || c.seq >= s1) continue;
    ++damping_commands;
    longest_gap = std::max(longest_gap, c.log_time_s - last_tick);
    last_tick = c.log_time_s;
  }
  longest_gap = std::max(longest_gap, res.first_after->log_time_s - last_tick);
  EXPECT_GE(stale_statuses, 1);
  EXPECT_NEAR(stale_statuses, damping_commands, 1);
  EXPECT_LT(longest_gap, 0.010) << "the safe mode stopped ticking";
  // The damping safe mode begins one stale period (20 ms) after the last state.
  const double to_safe = res.first_damping->log_time_s - res.last_before->log_time_s;
  EXPECT_GE(to_safe, 0.019);
  EXPECT_LT(to_safe, 0.030);
  // Eq. (17)'s integrator restarts from the measured state: no jump beyond
  // what 30 ms of joint damping only made necessary.
  EXPECT_LT(res.torque_jump, 40.0);
  std::printf(
      "50 ms state blackout: safe mode after %.1f ms, %d damping ticks in %.1f ms said stale, "
      "torque jump at resumption %.1f N m\n",
      to_safe * 1e3, stale_statuses,
      (res.first_after->log_time_s - res.first_damping->log_time_s) * 1e3, res.torque_jump);

  // Without the stale guard the controller goes on integrating on the last
  // state while the robot sags, and resumes with a jump of several times that.
  const RunResult off = MbcRun(scenario_, Out("blackout_noguard"),
                               Realtime({"--faults", spec, "--controller-arg=--no-stale-guard"}));
  MBC_SKIP_UNLESS_REAL_TIME(off);
  ASSERT_EQ(off.summary.is_object(), true) << off.output;
  EXPECT_LE(off.summary["safe_mode_entries"].get<int>(), 1);  // only at the end
  const Resumption bad = AroundBlackout(ReadLog(off.dir), start, length);
  ASSERT_NE(bad.first_after, nullptr) << off.output << off.summary.dump(2);
  EXPECT_EQ(bad.first_damping, nullptr);
  EXPECT_GT(bad.torque_jump, 50.0);
  std::printf("without the stale guard: torque jump at resumption %.1f N m\n", bad.torque_jump);
}

/// The PID of the mbc-controller started by the launcher `parent`, or -1.
pid_t ControllerOf(pid_t parent) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(e.path() / "stat");
    std::string line;
    std::getline(stat, line);
    const std::size_t close = line.rfind(')');
    if (close == std::string::npos ||
        line.substr(1 + line.find('('), close - line.find('(') - 1) != "mbc-controller")
      continue;
    std::istringstream rest(line.substr(close + 2));
    char state = 0;
    pid_t ppid = -1;
    rest >> state >> ppid;
    if (ppid == parent) return std::stoi(name);
  }
  return -1;
}

/// Starts a realtime run, kill -9s its controller 1.8 s after it appeared
/// (about 1.7 s of simulation: after the push, the robot still recovering),
/// and returns the finished run.
RunResult RunAndKillController(const std::string& scenario, const fs::path& out,
                               const std::vector<std::string>& extra) {
  Subprocess p(RunArgs(scenario, out, Realtime(extra)));
  pid_t controller = -1;
  for (int i = 0; i < 400 && controller < 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    controller = ControllerOf(p.pid());
  }
  EXPECT_GT(controller, 0) << "no mbc-controller under the launcher";
  std::this_thread::sleep_for(std::chrono::milliseconds(1800));
  if (controller > 0) kill(controller, SIGKILL);
  return Finish(&p, out);
}

TEST_F(Reliability, KilledControllerRestartedAtOnceResumesAndTheRunSurvives) {
  const RunResult r = RunAndKillController(scenario_, Out("restart"), {"--restart-controller"});
  MBC_SKIP_UNLESS_REAL_TIME(r);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(r.summary["survived"].get<bool>());
  ASSERT_EQ(r.summary["controller_restarts"].size(), 1u) << r.summary.dump(2);
  EXPECT_NE(
      r.summary["controller_restarts"][0]["reason"].get<std::string>().find("killed by signal 9"),
      std::string::npos);
  // Usually 7 to 9 ms from the kill to the new controller's first command;
  // a start-up delayed by the machine stays well below what the robot
  // survives (about 160 ms, ARestartAfter50ms...).
  const double gap = r.summary["max_command_gap_s"].get<double>();
  EXPECT_LE(gap, 0.15);
  // The new controller takes the robot as it finds it: its first command
  // answers a state of the moment, not of the start.
  const Logged log = ReadLog(r.dir);
  EXPECT_EQ(log.controller_starts, 2);
  std::printf("kill -9 and restart: command gap %.1f ms, survived, max CoM error %.4f m\n",
              gap * 1e3, r.summary["max_com_error_m"].get<double>());
}

TEST_F(Reliability, ARestartAfter50msStillSurvivesOneAfter300msFalls) {
  const RunResult slow = RunAndKillController(scenario_, Out("restart50"),
                                              {"--restart-controller", "--restart-delay", "0.045"});
  MBC_SKIP_UNLESS_REAL_TIME(slow);
  ASSERT_EQ(slow.status, 0) << slow.output;
  EXPECT_TRUE(slow.summary["survived"].get<bool>());
  const double gap = slow.summary["max_command_gap_s"].get<double>();
  EXPECT_GE(gap, 0.045);  // 53 to 76 ms here
  const RunResult late = RunAndKillController(scenario_, Out("restart300"),
                                              {"--restart-controller", "--restart-delay", "0.3"});
  MBC_SKIP_UNLESS_REAL_TIME(late);
  EXPECT_EQ(late.status, 1) << late.output;
  EXPECT_FALSE(late.summary["survived"].get<bool>());
  std::printf("restart gap %.1f ms: survived; %.1f ms: fell (%s)\n", gap * 1e3,
              late.summary["max_command_gap_s"].get<double>() * 1e3,
              late.summary["fall_reason"].dump().c_str());
}

TEST_F(Reliability, KilledControllerWithoutRestartStopsTheRunAndSaysWhich) {
  // Not a question of timing (and the run stops at the kill, so its
  // real-time factor says nothing): graded however loaded the machine is.
  const RunResult r = RunAndKillController(scenario_, Out("killed"), {});
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("stopped: mbc-controller was killed by signal 9 (Killed) during the run"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(r.summary["survived"].get<bool>());
  EXPECT_NE(
      r.summary["fall_reason"].get<std::string>().find("mbc-controller was killed by signal 9"),
      std::string::npos);
  // The simulator was stopped by the launcher, not left running.
  const nlohmann::json sim =
      nlohmann::json::parse(std::ifstream(r.dir / "sim_summary.json"), nullptr, false);
  EXPECT_EQ(sim["exit_reason"], "signal");
}

TEST_F(Reliability, CorruptedMessagesAreRefusedAndCounted) {
  const RunResult r =
      MbcRun(scenario_, Out("corrupt"),
             Realtime({"--faults", "state.corrupt=0.02,command.corrupt=0.02,seed=3"}));
  MBC_SKIP_UNLESS_REAL_TIME(r);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(r.summary["survived"].get<bool>());
  const nlohmann::json& f = r.summary["faults"];
  const int states_corrupted = f["state"]["corrupted"].get<int>();
  const int commands_corrupted = f["command"]["corrupted"].get<int>();
  EXPECT_GT(states_corrupted, 20);
  EXPECT_GT(commands_corrupted, 20);
  // Every one is refused: by its crc32, or as undecodable when the change hit the fingerprint.
  // (A few may never be seen: the controller's LCM queue keeps 30 messages,
  // which a stall of its I/O thread overflows, and its last commands, after
  // the simulator ended, reach nobody.)
  const nlohmann::json& s = r.summary["states_rejected_by"];
  const int states_refused = s["corrupted"].get<int>() + s["undecodable"].get<int>();
  EXPECT_LE(states_refused, states_corrupted);
  EXPECT_GE(states_refused, states_corrupted - 5);
  const nlohmann::json& c = r.summary["commands_rejected_by"];
  const int commands_refused = c["corrupted"].get<int>() + c["undecodable"].get<int>();
  EXPECT_LE(commands_refused, commands_corrupted);
  EXPECT_GE(commands_refused, commands_corrupted - 5);
  std::printf("corruption: %d states and %d commands changed, %d and %d refused\n",
              states_corrupted, commands_corrupted, states_refused, commands_refused);
}

TEST_F(Reliability, DuplicatesAndDelayInLockstepChangeNothing) {
  const RunResult clean = MbcRun(scenario_, Out("clean"), {});
  const RunResult dup =
      MbcRun(scenario_, Out("dup"),
             {"--faults", "state.duplicate=0.2,command.duplicate=0.2,command.delay=200us"});
  ASSERT_EQ(clean.status, 0) << clean.output;
  ASSERT_EQ(dup.status, 0) << dup.output;
  EXPECT_GT(dup.summary["faults"]["state"]["duplicated"].get<int>(), 400);
  // A duplicated state, when the controller sees both copies (the hand-over
  // keeps only the newest), is the state it answered last: answered again
  // with the same bytes, which the simulator refuses as a second answer, as
  // it does duplicated commands: the robot's motion is the same bit for bit.
  const int repeated = dup.summary["states_repeated"].get<int>();
  EXPECT_GT(repeated, 0);
  EXPECT_LE(repeated, dup.summary["faults"]["state"]["duplicated"].get<int>());
  EXPECT_EQ(dup.summary["command_stream_hash"], clean.summary["command_stream_hash"]);
  EXPECT_GE(dup.summary["commands_rejected_by"]["copy"].get<int>(),
            dup.summary["faults"]["command"]["duplicated"].get<int>());
  for (const char* key :
       {"max_com_error_m", "final_com_error_m", "min_cop_margin_m", "max_foot_slip_m"}) {
    EXPECT_EQ(dup.summary[key], clean.summary[key]) << key;
  }
}

TEST_F(Reliability, FrozenGyroIsCaughtByTheEstimatorAndItsSafeModeIsCounted) {
  // Lockstep: a sensor fault changes readings by their time stamp and loses
  // nothing. The gyro repeats its reading of 1.499 s from 1.5 s for 0.2 s;
  // the estimator (config/estimator.yaml: frozen_samples 10, max_rejected_s
  // 0.02) refuses it from its tenth identical reading and, 21 samples of
  // rejections later, calls the estimate lost: the controller damps.
  const RunResult r = MbcRun(scenario_, Out("gyro_freeze"),
                             {"--state", "estimated", "--faults", "sensors.gyro.freeze=1.5+0.2"});
  ASSERT_TRUE(r.summary.is_object()) << r.output;
  const nlohmann::json& f = r.summary["faults"]["sensors"];
  EXPECT_EQ(f["gyro"]["frozen"].get<int>(), 200);
  EXPECT_EQ(f["accel"]["frozen"].get<int>(), 0);
  const nlohmann::json& e = r.summary["estimation"];
  EXPECT_EQ(e["sensor_faults"]["gyro"]["frozen"].get<int>(), 200 - 8);
  EXPECT_EQ(e["sensor_faults"]["gyro"]["invalid"].get<int>(), 0);
  EXPECT_EQ(e["sensor_faults"]["accelerometer"]["frozen"].get<int>(), 0);
  const std::vector<std::string> seen = e["faults_seen"].get<std::vector<std::string>>();
  EXPECT_NE(std::find(seen.begin(), seen.end(), "input_lost"), seen.end()) << e.dump();
  // Unusable from the 21st rejection, 1.5 + 0.008 + 0.020 s, to the end (3 s).
  EXPECT_GE(e["estimate_unusable"].get<int>(), 1000);
  EXPECT_GE(r.summary["safe_mode_entries"].get<int>(), 1);
  // When, from the estimates in the log (seq = ms of simulation time): the
  // gyro refused from sample 1508, the tenth identical reading; the input
  // lost at 1528; every command from there on damps.
  lcm::LogFile file((r.dir / "log.lcm").string(), "r");
  ASSERT_TRUE(file.good());
  std::int64_t refused = -1, lost = -1;
  for (const lcm::LogEvent* ev = file.readNextEvent(); ev != nullptr; ev = file.readNextEvent()) {
    lcmt_estimate est;
    if (ev->channel != bus::kEstimateChannel ||
        !bus::DecodeExact(ev->data, static_cast<std::size_t>(ev->datalen), &est)) {
      continue;
    }
    if (refused < 0 && est.seq >= 1500 && (est.faults & kEstimatorSensorFault) != 0) {
      refused = est.seq;
    }
    if (lost < 0 && (est.faults & kEstimatorInputLost) != 0) lost = est.seq;
  }
  EXPECT_EQ(refused, 1500 + 8);
  EXPECT_EQ(lost, 1500 + 8 + 20);
  int damping = 0, after_lost = 0;
  for (const Command& c : ReadLog(r.dir).commands) {
    if (c.seq < lost || c.seq >= lost + 100) continue;
    ++after_lost;
    damping += c.mode == lcmt_joint_command::MODE_DAMPING;
  }
  EXPECT_EQ(after_lost, 100);
  EXPECT_EQ(damping, 100);
}

TEST_F(Reliability, SensorFaultsWithoutTheEstimatorChangeNothingAndNaNIsRefusedPerSensor) {
  // With the true state the controller does not read the sensors: the run is
  // the clean one; with the estimate a NaN ankle sensor takes its foot out
  // of the update, counted, and the other foot carries the estimate.
  const RunResult clean = MbcRun(scenario_, Out("clean"), {});
  const RunResult ignored =
      MbcRun(scenario_, Out("ignored"), {"--faults", "sensors.ft_left.nan=1.2+0.1"});
  ASSERT_TRUE(ignored.summary.is_object()) << ignored.output;
  EXPECT_EQ(ignored.summary["command_stream_hash"], clean.summary["command_stream_hash"]);
  EXPECT_EQ(ignored.summary["faults"]["sensors"]["ft_left"]["nan"].get<int>(), 100);
  const RunResult r = MbcRun(scenario_, Out("ft_nan"),
                             {"--state", "estimated", "--faults", "sensors.ft_left.nan=1.2+0.1"});
  ASSERT_TRUE(r.summary.is_object()) << r.output;
  const nlohmann::json& e = r.summary["estimation"];
  EXPECT_EQ(e["sensor_faults"]["ft_left"]["invalid"].get<int>(), 100);
  EXPECT_EQ(e["sensor_faults"]["ft_right"]["invalid"].get<int>(), 0);
  EXPECT_TRUE(r.summary["survived"].get<bool>());
}

TEST_F(Reliability, LossInLockstepIsAUsageError) {
  const RunResult r = MbcRun(scenario_, Out("lockstep_loss"), {"--faults", "command.drop=0.1"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("need the realtime clock"), std::string::npos) << r.output;
  const RunResult bad = MbcRun(scenario_, Out("bad_spec"), {"--faults", "command.drop=2"});
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.output.find("mbc run: --faults: command.drop: 2: expected a probability in [0, 1]"),
            std::string::npos)
      << bad.output;
  const RunResult sensor =
      MbcRun(scenario_, Out("bad_sensor"), {"--faults", "sensors.gyro.freeze=1.5"});
  EXPECT_EQ(sensor.status, 2);
  EXPECT_NE(
      sensor.output.find("mbc run: --faults: sensors.gyro.freeze: 1.5: expected START+LENGTH"),
      std::string::npos)
      << sensor.output;
}

}  // namespace
}  // namespace mbc
