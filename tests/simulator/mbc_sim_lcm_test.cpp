// mbc-sim as a process, talking LCM to a PD responder. Every run happens in
// a private network namespace (unshare -rn, loopback only) so no multicast
// leaves this machine.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "mbc/process/spawn.h"

namespace {

using ::testing::HasSubstr;

const std::string kSim = std::string(MBC_BINARY_DIR) + "/simulator/mbc-sim";
const std::string kResponder = std::string(MBC_BINARY_DIR) + "/tests/simulator/lcm_responder";
const std::string kScenario = std::string(MBC_CONFIG_DIR) + "/scenarios/forward-push.yaml";

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class MbcSimProcess : public ::testing::Test {
 protected:
  void SetUp() override {
    mbc::process::SpawnOptions quiet;
    quiet.stderr_to = mbc::process::Redirect::Null();
    if (mbc::process::Run({"unshare", "-rn", "true"}, quiet) != 0)
      GTEST_SKIP() << "unshare -rn unavailable";
    char tmpl[] = "/tmp/mbc_sim_lcm_test.XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }

  // Runs `inner` in a fresh loopback-only network namespace; returns the
  // exit code of mbc-sim (written by `inner` to dir/rc).
  // A realtime run (`--clock realtime` in inner) runs at SCHED_FIFO 10 when
  // that is allowed (chrt outside the user namespace, which cannot grant
  // it; the processes inside inherit it), so that a loaded machine does not
  // stretch its 1 ms periods.
  int RunInNetns(const std::string& inner) {
    const bool realtime = inner.find("--clock realtime") != std::string::npos;
    static const bool fifo = mbc::process::Run({"sh", "-c", "chrt -f 10 true 2>/dev/null"}) == 0;
    const std::string cmd = "ip link set lo up && ip route add 224.0.0.0/4 dev lo && " + inner;
    std::vector<std::string> argv = {"unshare", "-rn", "sh", "-c", cmd};
    if (realtime && fifo) argv.insert(argv.begin(), {"chrt", "-f", "10"});
    EXPECT_GE(mbc::process::Run(argv), 0) << cmd;
    return std::atoi(Read(dir_ + "/rc").c_str());
  }

  // mbc-sim with the responder answering; responder output in dir/resp.json.
  // mbc-sim starts once the responder has subscribed (its ready file; at
  // most 60 s), so no state goes unanswered because the responder was slow
  // to start.
  int RunWithResponder(const std::string& sim_args, const std::string& responder_args = "") {
    const std::string ready = dir_ + "/responder_ready";
    return RunInNetns(kResponder + " --idle-exit 1 --ready-file " + ready + " " + responder_args +
                      " > " + dir_ + "/resp.json & i=0; while [ ! -e " + ready +
                      " ] && [ $i -lt 6000 ]; do sleep 0.01; i=$((i+1)); done; " + kSim + " " +
                      sim_args + " --summary " + dir_ + "/summary.json 2> " + dir_ +
                      "/stderr.txt; echo $? > " + dir_ + "/rc; wait");
  }

  nlohmann::json Summary() { return nlohmann::json::parse(Read(dir_ + "/summary.json")); }
  nlohmann::json Responder() { return nlohmann::json::parse(Read(dir_ + "/resp.json")); }
  std::string Stderr() { return Read(dir_ + "/stderr.txt"); }

  std::string dir_;
};

TEST_F(MbcSimProcess, LockstepStatesArriveInSequence) {
  ASSERT_EQ(RunWithResponder(kScenario + " --duration 0.3 --run-id 42"), 0) << Stderr();
  const nlohmann::json s = Summary();
  EXPECT_EQ(s["exit_reason"], "completed");
  EXPECT_EQ(s["steps"], 300);
  EXPECT_NEAR(s["sim_time_s"].get<double>(), 0.3, 1e-9);
  EXPECT_EQ(s["run_id"], 42);
  EXPECT_EQ(s["commands_rejected"], 0);
  EXPECT_EQ(s["commands_late"], 0);
  EXPECT_EQ(s["other_contact"], false);
  EXPECT_EQ(s["scenario_pushes"], 1);
  EXPECT_GT(s["min_trunk_height_ratio"].get<double>(), 0.95);
  const nlohmann::json r = Responder();
  EXPECT_EQ(r["states"], 301);  // states 0..300, the last one unanswered
  EXPECT_EQ(r["consecutive"], true);
  EXPECT_EQ(r["first_seq"], 0);
  EXPECT_EQ(r["last_seq"], 300);
  EXPECT_THAT(Stderr(), HasSubstr("completed after 0.300 s"));
}

TEST_F(MbcSimProcess, ZeroTorqueRunReportsTheFall) {
  const std::string falls = std::string(MBC_CONFIG_DIR) + "/scenarios/no-control-falls.yaml";
  ASSERT_EQ(RunWithResponder(falls + " --duration 2", "--kp 0 --kd 0"), 0) << Stderr();
  const nlohmann::json s = Summary();
  EXPECT_EQ(s["exit_reason"], "completed");
  EXPECT_EQ(s["other_contact"], true);
  EXPECT_TRUE(s["other_contact_link"].is_string());
  EXPECT_LT(s["other_contact_time_s"].get<double>(), 2.0);
  EXPECT_LT(s["min_trunk_height_ratio"].get<double>(), 0.7);
}

TEST_F(MbcSimProcess, NanCommandRejectedAndCountedAndPushesChecked) {
  ASSERT_EQ(RunWithResponder(kScenario + " --duration 0.1 --run-id 5",
                             "--nan-at 7 --push-at 3 --push-body tail"),
            0)
      << Stderr();
  const nlohmann::json s = Summary();
  EXPECT_EQ(s["exit_reason"], "completed");
  EXPECT_EQ(s["steps"], 100);
  EXPECT_EQ(s["commands_rejected"], 1);
  EXPECT_EQ(s["pushes_rejected"], 1);
  EXPECT_THAT(Stderr(), HasSubstr("command seq 7 rejected: non-finite torque"));
  EXPECT_THAT(Stderr(), HasSubstr("push 7 rejected: unknown body 'tail'"));
}

TEST_F(MbcSimProcess, CommandOfTheWrongTypeRejected) {
  ASSERT_EQ(RunWithResponder(kScenario + " --duration 0.05", "--garbage-at 4"), 0) << Stderr();
  const nlohmann::json s = Summary();
  EXPECT_EQ(s["exit_reason"], "completed");
  EXPECT_EQ(s["steps"], 50);
  EXPECT_EQ(s["commands_rejected"], 1);
  EXPECT_THAT(Stderr(), HasSubstr("could not decode (wrong type or size)"));
}

TEST_F(MbcSimProcess, RealtimeCountsLateCommands) {
  // Answers arrive 1.5 ms after their state, after the next state was sent.
  ASSERT_EQ(RunWithResponder(kScenario + " --clock realtime --duration 0.3", "--delay-us 1500"), 0)
      << Stderr();
  const nlohmann::json s = Summary();
  EXPECT_EQ(s["exit_reason"], "completed");
  EXPECT_GT(s["commands_late"].get<int>(), 100);
}

TEST_F(MbcSimProcess, PushOverLcmAccepted) {
  ASSERT_EQ(RunWithResponder(kScenario + " --duration 0.1", "--push-at 3 --push-body head"), 0)
      << Stderr();
  EXPECT_EQ(Summary()["pushes_accepted"], 1);
  EXPECT_THAT(Stderr(), HasSubstr("push 7 accepted: body head"));
}

TEST_F(MbcSimProcess, SilentControllerTimesOut) {
  const int rc = RunInNetns(kSim + " " + kScenario + " --command-timeout 0.3 --summary " + dir_ +
                            "/summary.json 2> " + dir_ + "/stderr.txt; echo $? > " + dir_ + "/rc");
  EXPECT_EQ(rc, 3);
  EXPECT_EQ(Summary()["exit_reason"], "command_timeout");
  EXPECT_THAT(Stderr(), HasSubstr("no valid command answering state seq 0"));
}

TEST_F(MbcSimProcess, RealtimeRunCompletes) {
  ASSERT_EQ(RunWithResponder(kScenario + " --clock realtime --duration 0.3"), 0) << Stderr();
  const nlohmann::json s = Summary();
  EXPECT_EQ(s["exit_reason"], "completed");
  EXPECT_EQ(s["steps"], 300);
  EXPECT_EQ(s["commands_rejected"], 0);
  EXPECT_GT(s["commands_received"].get<int>(), 200);
}

TEST_F(MbcSimProcess, RealtimeHoldsACommandAtMostTheHoldTime) {
  // The responder answers states 0..99 only; from then on the last command
  // is held for 20 ms of state age, then the robot gets zero torque.
  ASSERT_EQ(RunWithResponder(kScenario + " --clock realtime --duration 0.3 --hold-time 0.02",
                             "--stop-after 99"),
            0)
      << Stderr();
  const nlohmann::json s = Summary();
  EXPECT_EQ(s["exit_reason"], "completed");
  EXPECT_EQ(s["steps"], 300);
  // The age is counted in steps (the state's time), not on the wall clock:
  // whenever the answer to state 99 arrived, it is too old from step 120 on,
  // so at least the steps 120..299 ran without it (more when answers came
  // late on a loaded machine, but never all 300).
  std::printf("hold expired in %d of 300 steps\n", s["hold_expired_steps"].get<int>());
  EXPECT_GE(s["hold_expired_steps"].get<int>(), 180);
  EXPECT_LT(s["hold_expired_steps"].get<int>(), 300);
  // No command answering a state older than the hold time was applied.
  EXPECT_LE(s["max_command_age_s"].get<double>(), 0.02 + 1e-9);
  EXPECT_THAT(Stderr(), HasSubstr("older than the hold time: zero torque"));
}

TEST_F(MbcSimProcess, WithoutTheHoldLimitAStaleCommandGoesOnActing) {
  // The same silent controller with the hold time out of reach: the last
  // command, computed for a state long gone, drives the robot to the end.
  ASSERT_EQ(RunWithResponder(kScenario + " --clock realtime --duration 0.3 --hold-time 10",
                             "--stop-after 99"),
            0)
      << Stderr();
  const nlohmann::json s = Summary();
  EXPECT_EQ(s["hold_expired_steps"].get<int>(), 0);
  EXPECT_GT(s["max_command_age_s"].get<double>(), 0.15);
}

TEST_F(MbcSimProcess, EveryBadCommandIsRejectedWithItsReason) {
  // Each bad command comes with the good answer to the same state; the run
  // goes on with the good ones.
  ASSERT_EQ(RunWithResponder(kScenario + " --duration 0.05",
                             "--bad nan@3 --bad old@5 --bad repeat@6 --bad future@7 --bad time@8 "
                             "--bad corrupt@9 --bad unsealed@10 --bad over_limit@11 --bad mode@12 "
                             "--garbage-at 13 --bad push_garbage@14 --bad copy@15"),
            0)
      << Stderr();
  const nlohmann::json s = Summary();
  EXPECT_EQ(s["exit_reason"], "completed");
  EXPECT_EQ(s["steps"], 50);
  const nlohmann::json& by = s["commands_rejected_by"];
  EXPECT_EQ(by["non_finite"], 1);
  EXPECT_EQ(by["out_of_order"], 1);
  EXPECT_EQ(by["repeated"], 1);
  EXPECT_EQ(by["future_seq"], 1);
  EXPECT_EQ(by["bad_time"], 1);
  EXPECT_EQ(by["corrupted"], 2);
  EXPECT_EQ(by["over_limit"], 1);
  EXPECT_EQ(by["invalid_mode"], 1);
  EXPECT_EQ(by["undecodable"], 1);
  EXPECT_EQ(by["other_run"], 0);
  // A copy of the command taken is counted, but is no rejection.
  EXPECT_EQ(by["copy"], 1);
  EXPECT_EQ(s["commands_rejected"], 10);
  EXPECT_EQ(s["commands_late"], 0);
  EXPECT_EQ(s["pushes_undecodable"], 1);
  EXPECT_THAT(Stderr(), HasSubstr("push rejected: could not decode"));
  for (const char* text :
       {"non-finite torque", "older than the newest command taken", "a second answer to a state",
        "answers a state not yet published", "time stamp is not that of the state",
        "crc32 does not match", "beyond the URDF effort limit", "mode is not one of",
        "could not decode"}) {
    EXPECT_THAT(Stderr(), HasSubstr(text));
  }
}

TEST_F(MbcSimProcess, BadScenarioIsAClearError) {
  const std::string bad = dir_ + "/bad.yaml";
  std::ofstream(bad) << "name: bad\nduration_s: 1\nplates:\n  left: {friction: -0.2}\n";
  const int rc =
      RunInNetns(kSim + " " + bad + " 2> " + dir_ + "/stderr.txt; echo $? > " + dir_ + "/rc");
  EXPECT_EQ(rc, 2);
  EXPECT_THAT(Stderr(), HasSubstr(bad + ":4: plates.left.friction: -0.2: must be >= 0"));
  const std::string body = dir_ + "/body.yaml";
  std::ofstream(body) << "name: b\nduration_s: 1\npushes:\n"
                         "  - {start_s: 0.5, duration_s: 0.1, force_n: [1, 0, 0], body: tail}\n";
  EXPECT_EQ(
      RunInNetns(kSim + " " + body + " 2> " + dir_ + "/stderr.txt; echo $? > " + dir_ + "/rc"), 2);
  EXPECT_THAT(Stderr(), HasSubstr("pushes[0].body: tail: unknown body 'tail'"));
}

}  // namespace
