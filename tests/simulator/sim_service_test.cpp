// The simulator's LCM service over memq:// (in process, no socket): the
// mailbox takes the command answering the state and refuses the rest, one
// lockstep exchange applies exactly that answer and integrates one period
// (checked against a second simulator driven directly), and the summary
// carries the run's facts.
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include "mbc/bus/channels.h"
#include "mbc/bus/inbox.h"
#include "mbc/bus/realtime.h"
#include "mbc/bus/seal.h"
#include "mbc/lcmt_joint_command.hpp"
#include "mbc/lcmt_push_request.hpp"
#include "mbc/lcmt_robot_state.hpp"
#include "mbc/lcmt_sim_truth.hpp"
#include "mbc/sim_service/sim_service.h"

namespace mbc {
namespace sim {
namespace {

const std::string kScenario = std::string(MBC_CONFIG_DIR) + "/scenarios/forward-push.yaml";
constexpr std::int64_t kRunId = 77;

/// Hands every message queued on a memq:// LCM to its subscribers, including
/// those that handlers publish on the way.
void Drain(lcm::LCM* lcm) {
  while (lcm->handleTimeout(0) > 0) {
  }
}

/// Joint PD torques about q_ref from a state's joint angles and rates, clamped
/// to the effort limits: the test's controller, on the service's messages and
/// on the reference simulator's state alike.
void PdTorques(const std::array<double, kNumJoints>& q_ref,
               const std::array<double, kNumJoints>& effort, const double* q_joints,
               const double* v_joints, double* tau) {
  for (int i = 0; i < kNumJoints; ++i) {
    const std::size_t j = static_cast<std::size_t>(i);
    const double t = 400.0 * (q_ref[j] - q_joints[i]) - 4.0 * v_joints[i];
    tau[i] = std::max(-effort[j], std::min(effort[j], t));
  }
}

lcmt_joint_command Command(std::int64_t seq, std::int64_t utime, double tau0 = 0.0) {
  lcmt_joint_command c{};
  c.utime = utime;
  c.run_id = kRunId;
  c.seq = seq;
  c.mode = lcmt_joint_command::MODE_BALANCE;
  c.tau[0] = tau0;
  return c;
}

/// Publishes a command sealed, or its first `cut` bytes fewer.
void Send(lcm::LCM* lcm, lcmt_joint_command c, int cut = 0) {
  std::uint8_t buf[512];
  const int n = bus::EncodeSealed(&c, buf, sizeof(buf));
  ASSERT_GT(n, cut);
  lcm->publish(bus::kCommandChannel, buf, static_cast<unsigned>(n - cut));
}

/// Records the states and truths the service publishes; with `answer`, answers
/// each state with PdTorques on the same LCM (a controller in process).
class Responder {
 public:
  Responder(lcm::LCM* lcm, const std::array<double, kNumJoints>& q_ref,
            const std::array<double, kNumJoints>& effort, bool answer)
      : lcm_(lcm), q_ref_(q_ref), effort_(effort), answer_(answer) {
    lcm->subscribe(bus::kStateChannel, &Responder::OnState, this);
    lcm->subscribe(bus::kSimTruthChannel, &Responder::OnTruth, this);
  }

  std::vector<lcmt_robot_state> states;
  /// The bytes of each state as it came.
  std::vector<std::vector<std::uint8_t>> state_bytes;
  std::vector<lcmt_sim_truth> truths;
  int unsealed = 0;
  /// States whose first copy goes unanswered, as if it or its answer had
  /// been lost on the way.
  std::set<std::int64_t> lose_first;

 private:
  void OnState(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    lcmt_robot_state s;
    ASSERT_TRUE(bus::DecodeExact(rbuf->data, rbuf->data_size, &s));
    if (!bus::SealIntact(rbuf->data, rbuf->data_size)) ++unsealed;
    states.push_back(s);
    const auto* b = static_cast<const std::uint8_t*>(rbuf->data);
    state_bytes.emplace_back(b, b + rbuf->data_size);
    if (!answer_ || lose_first.erase(s.seq) > 0) return;
    lcmt_joint_command c = Command(s.seq, s.utime);
    PdTorques(q_ref_, effort_, s.q + 7, s.v + 6, c.tau);
    Send(lcm_, c);
  }
  void OnTruth(const lcm::ReceiveBuffer*, const std::string&, const lcmt_sim_truth* t) {
    truths.push_back(*t);
  }

  lcm::LCM* lcm_;
  std::array<double, kNumJoints> q_ref_;
  std::array<double, kNumJoints> effort_;
  bool answer_;
};

class SimServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(lcm_.good());
    scenario_ = LoadScenario(kScenario);
    config_ = ConfigFromScenario(scenario_);
    sim_ = std::make_unique<Simulator>(config_);
    RobotState s;
    sim_->GetRobotState(&s);
    std::copy(s.q.begin() + 7, s.q.end(), q_ref_.begin());
    options_.run_id = kRunId;
    options_.duration_s = 10.0;
  }

  std::unique_ptr<SimService> MakeService() {
    return std::make_unique<SimService>(scenario_, options_, sim_.get(), &lcm_);
  }
  nlohmann::json Summary(const SimService& service) {
    return nlohmann::json::parse(service.SummaryJson());
  }

  lcm::LCM lcm_{"memq://"};
  Scenario scenario_;
  SimConfig config_;
  std::unique_ptr<Simulator> sim_;
  std::array<double, kNumJoints> q_ref_{};
  SimServiceOptions options_;
};

TEST_F(SimServiceTest, LockstepExchangeAppliesTheAnswerAndIntegratesOnePeriod) {
  auto service = MakeService();
  Responder responder(&lcm_, q_ref_, sim_->effort_limits(), /*answer=*/true);
  constexpr int kSteps = 25;
  for (int k = 0; k < kSteps; ++k) {
    ASSERT_TRUE(service->PublishLockstepState(k));
    // Nothing delivered yet: no answer, no step.
    ASSERT_EQ(service->TakeCommandAndStep(k), LockstepStep::kWaiting);
    ASSERT_EQ(sim_->steps(), k);
    Drain(&lcm_);
    ASSERT_EQ(service->TakeCommandAndStep(k), LockstepStep::kStepped) << "k = " << k;
    ASSERT_EQ(sim_->steps(), k + 1);
  }

  // The same PD loop on a second simulator, with no bus in between.
  Simulator reference(config_);
  for (int k = 0; k < kSteps; ++k) {
    RobotState s;
    reference.GetRobotState(&s);
    double tau[kNumJoints];
    PdTorques(q_ref_, reference.effort_limits(), s.q.data() + 7, s.v.data() + 6, tau);
    ASSERT_TRUE(reference.SetJointTorques(tau, kNumJoints));
    ASSERT_TRUE(reference.Step());
  }
  RobotState got, want;
  sim_->GetRobotState(&got);
  reference.GetRobotState(&want);
  for (int i = 0; i < kNq; ++i) EXPECT_EQ(got.q[i], want.q[i]) << "q[" << i << "]";
  for (int i = 0; i < kNv; ++i) EXPECT_EQ(got.v[i], want.v[i]) << "v[" << i << "]";
  // The torques acted: the robot is not where zero torque would take it.
  Simulator limp(config_);
  for (int k = 0; k < kSteps; ++k) ASSERT_TRUE(limp.Step());
  RobotState limp_state;
  limp.GetRobotState(&limp_state);
  double diff = 0;
  for (int i = 7; i < kNq; ++i) diff = std::max(diff, std::abs(limp_state.q[i] - got.q[i]));
  EXPECT_GT(diff, 1e-6);

  // States 0..kSteps-1, sealed, stamped with the run id and the simulated time;
  // a truth with each.
  ASSERT_EQ(responder.states.size(), static_cast<std::size_t>(kSteps));
  ASSERT_EQ(responder.truths.size(), static_cast<std::size_t>(kSteps));
  EXPECT_EQ(responder.unsealed, 0);
  for (int k = 0; k < kSteps; ++k) {
    const lcmt_robot_state& s = responder.states[static_cast<std::size_t>(k)];
    EXPECT_EQ(s.seq, k);
    EXPECT_EQ(s.run_id, kRunId);
    EXPECT_EQ(s.utime, std::llround(k * config_.control_period_s * 1e6));
    EXPECT_EQ(responder.truths[static_cast<std::size_t>(k)].seq, k);
    EXPECT_EQ(responder.truths[static_cast<std::size_t>(k)].utime, s.utime);
  }
  const nlohmann::json j = Summary(*service);
  EXPECT_EQ(j["commands_received"], kSteps);
  EXPECT_EQ(j["commands_rejected"], 0);
  EXPECT_EQ(j["commands_late"], 0);
}

TEST_F(SimServiceTest, MailboxTakesTheAnswerAndRefusesTheRest) {
  auto service = MakeService();
  Responder recorder(&lcm_, q_ref_, sim_->effort_limits(), /*answer=*/false);
  const auto utime = [&](std::int64_t k) {
    return std::llround(static_cast<double>(k) * config_.control_period_s * 1e6);
  };
  CommandMail mail;
  std::int64_t version = 0;

  // State 0: a truncated copy and a NaN one are refused, the good one taken.
  ASSERT_TRUE(service->PublishLockstepState(0));
  Send(&lcm_, Command(0, utime(0), 1.0), /*cut=*/1);
  lcmt_joint_command nan = Command(0, utime(0));
  nan.tau[4] = std::numeric_limits<double>::quiet_NaN();
  Send(&lcm_, nan);
  Drain(&lcm_);
  EXPECT_EQ(service->TakeCommandAndStep(0), LockstepStep::kWaiting);
  Send(&lcm_, Command(0, utime(0), 2.0));
  Drain(&lcm_);
  service->mailbox().Latest(&mail, &version);
  EXPECT_TRUE(mail.valid);
  EXPECT_EQ(mail.seq, 0);
  EXPECT_EQ(mail.tau[0], 2.0);
  EXPECT_EQ(version, 1);
  ASSERT_EQ(service->TakeCommandAndStep(0), LockstepStep::kStepped);

  // State 1: its answer taken, a second answer refused as repeated.
  ASSERT_TRUE(service->PublishLockstepState(1));
  Send(&lcm_, Command(1, utime(1), 3.0));
  Send(&lcm_, Command(1, utime(1), 4.0));
  Drain(&lcm_);
  ASSERT_EQ(service->TakeCommandAndStep(1), LockstepStep::kStepped);

  // State 2: a stale answer (state 0), a wrong time stamp, a state not yet
  // published, another run's, one over the effort limit: none is taken, and
  // the newest command is still state 1's.
  ASSERT_TRUE(service->PublishLockstepState(2));
  Send(&lcm_, Command(0, utime(0), 5.0));
  Send(&lcm_, Command(2, utime(2) + 1, 5.0));
  Send(&lcm_, Command(3, utime(3), 5.0));
  lcmt_joint_command other = Command(2, utime(2), 5.0);
  other.run_id = kRunId + 1;
  Send(&lcm_, other);
  Send(&lcm_, Command(2, utime(2), 2.0 * sim_->effort_limits()[0]));
  Drain(&lcm_);
  EXPECT_EQ(service->TakeCommandAndStep(2), LockstepStep::kWaiting);
  EXPECT_EQ(sim_->steps(), 2);
  service->mailbox().Latest(&mail, &version);
  EXPECT_EQ(mail.seq, 1);
  EXPECT_EQ(mail.tau[0], 3.0);
  EXPECT_EQ(version, 2);
  Send(&lcm_, Command(2, utime(2), 6.0));
  Drain(&lcm_);
  ASSERT_EQ(service->TakeCommandAndStep(2), LockstepStep::kStepped);

  MailboxRejections r;
  service->mailbox().Rejections(&r);
  const auto count = [&](CommandRejection why) { return r.commands[static_cast<int>(why)]; };
  const auto last = [&](CommandRejection why) { return r.last_seq[static_cast<int>(why)]; };
  EXPECT_EQ(count(CommandRejection::kUndecodable), 1);
  EXPECT_EQ(count(CommandRejection::kNonFinite), 1);
  EXPECT_EQ(count(CommandRejection::kRepeated), 1);
  EXPECT_EQ(last(CommandRejection::kRepeated), 1);
  EXPECT_EQ(count(CommandRejection::kOutOfOrder), 1);
  EXPECT_EQ(last(CommandRejection::kOutOfOrder), 0);
  EXPECT_EQ(count(CommandRejection::kBadTime), 1);
  EXPECT_EQ(count(CommandRejection::kFutureSeq), 1);
  EXPECT_EQ(last(CommandRejection::kFutureSeq), 3);
  EXPECT_EQ(count(CommandRejection::kOtherRun), 1);
  EXPECT_EQ(count(CommandRejection::kOverLimit), 1);
  EXPECT_EQ(count(CommandRejection::kCorrupted), 0);
  EXPECT_EQ(count(CommandRejection::kInvalidMode), 0);

  const nlohmann::json j = Summary(*service);
  EXPECT_EQ(j["commands_received"], 11);
  EXPECT_EQ(j["commands_rejected"], 7);  // other runs' commands apart
  EXPECT_EQ(j["commands_other_run"], 1);
  for (int i = 0; i < kNumCommandRejections; ++i) {
    const auto why = static_cast<CommandRejection>(i);
    EXPECT_EQ(j["commands_rejected_by"][name(why)], count(why)) << name(why);
  }
  EXPECT_EQ(j["steps"], 3);
}

TEST_F(SimServiceTest, SummaryCarriesTheRunsFacts) {
  options_.duration_s = 0.006;
  auto service = MakeService();
  Responder responder(&lcm_, q_ref_, sim_->effort_limits(), /*answer=*/true);
  // Over MBC_PUSH: one push accepted, one for an unknown body, one that is no push.
  lcmt_push_request push{};
  push.run_id = kRunId;
  push.push_id = 3;
  push.body = "torso";
  push.force[0] = 20.0;
  push.start_time = -1.0;
  push.duration = 0.002;
  lcm_.publish(bus::kPushChannel, &push);
  push.push_id = 4;
  push.body = "tail";
  lcm_.publish(bus::kPushChannel, &push);
  lcmt_robot_state not_a_push{};
  lcm_.publish(bus::kPushChannel, &not_a_push);
  Drain(&lcm_);

  int k = 0;
  while (service->PublishLockstepState(k)) {
    Drain(&lcm_);
    ASSERT_EQ(service->TakeCommandAndStep(k), LockstepStep::kStepped);
    ++k;
  }
  Drain(&lcm_);
  EXPECT_EQ(k, 6);

  const nlohmann::json j = Summary(*service);
  const std::set<std::string> keys = {"scenario",
                                      "run_id",
                                      "exit_reason",
                                      "sim_time_s",
                                      "wall_time_s",
                                      "realtime_factor",
                                      "steps",
                                      "other_contact",
                                      "other_contact_link",
                                      "other_contact_time_s",
                                      "min_trunk_height_ratio",
                                      "initial_trunk_height_m",
                                      "commands_received",
                                      "commands_rejected",
                                      "commands_rejected_by",
                                      "pushes_undecodable",
                                      "pushes_overflowed",
                                      "commands_other_run",
                                      "commands_late",
                                      "states_resent",
                                      "commands_on_time",
                                      "step_us",
                                      "hold_expired_steps",
                                      "max_command_age_s",
                                      "realtime_overruns",
                                      "command_latency_us",
                                      "scenario_pushes",
                                      "pushes_accepted",
                                      "pushes_rejected",
                                      "integrator"};
  std::set<std::string> got;
  for (auto it = j.begin(); it != j.end(); ++it) got.insert(it.key());
  EXPECT_EQ(got, keys);

  EXPECT_EQ(j["scenario"], scenario_.name);
  EXPECT_EQ(j["run_id"], kRunId);
  EXPECT_EQ(j["exit_reason"], "completed");
  EXPECT_EQ(j["steps"], 6);
  EXPECT_NEAR(j["sim_time_s"].get<double>(), 6 * config_.control_period_s, 1e-12);
  EXPECT_EQ(j["integrator"], sim_->integrator_name());
  EXPECT_EQ(j["scenario_pushes"], scenario_.pushes.size());
  EXPECT_EQ(j["pushes_accepted"], 1);
  EXPECT_EQ(j["pushes_rejected"], 1);
  EXPECT_EQ(j["pushes_undecodable"], 1);
  EXPECT_EQ(j["pushes_overflowed"], 0);
  // The seventh state (t = duration) is answered too, but ends the run: 6 steps.
  EXPECT_EQ(j["commands_received"], 7);
  EXPECT_EQ(j["commands_rejected"], 0);
  // A latency for each command applied (the seventh answers the last state
  // and is not applied), each a non-negative wall time below the test's.
  EXPECT_EQ(j["command_latency_us"]["count"], 6);
  EXPECT_EQ(j["commands_on_time"], 6);
  EXPECT_GE(j["command_latency_us"]["max"].get<double>(), 0.0);
  EXPECT_LE(j["command_latency_us"]["max"].get<double>(),
            j["wall_time_s"].get<double>() * 1e6 + 60e6);
  EXPECT_LE(j["command_latency_us"]["p50"].get<double>(),
            j["command_latency_us"]["p99"].get<double>());
  EXPECT_EQ(j["other_contact"], false);
  EXPECT_TRUE(j["other_contact_link"].is_null());
  EXPECT_TRUE(j["other_contact_time_s"].is_null());
  EXPECT_EQ(j["initial_trunk_height_m"].get<double>(), sim_->initial_trunk_height());
  // The lowest trunk height of the truths published, over the initial one.
  ASSERT_EQ(responder.truths.size(), 7u);
  double lowest = 1e9;
  for (const lcmt_sim_truth& t : responder.truths) lowest = std::min(lowest, t.trunk_height);
  EXPECT_EQ(j["min_trunk_height_ratio"].get<double>(), lowest / sim_->initial_trunk_height());
  // The accepted push acted on the truth of the states after it.
  EXPECT_EQ(responder.truths[0].push_force[0], 0.0);
  EXPECT_DOUBLE_EQ(responder.truths[1].push_force[0], 20.0);
}

TEST_F(SimServiceTest, RunOverMemqCompletesWithAnInProcessController) {
  options_.duration_s = 0.02;
  auto service = MakeService();
  Responder responder(&lcm_, q_ref_, sim_->effort_limits(), /*answer=*/true);
  std::atomic<bool> stop{false};
  EXPECT_EQ(service->Run(&stop), 0);
  EXPECT_EQ(service->exit_reason(), "completed");
  EXPECT_EQ(sim_->steps(), 20);
  // The last state (seq 20, which needs no answer) is published just before
  // Run stops its receive thread; on memq:// it reaches the responder only
  // when someone handles the queue, which after Run is the caller.
  Drain(&lcm_);
  ASSERT_EQ(responder.states.size(), 21u);
  for (std::size_t k = 0; k < responder.states.size(); ++k) {
    EXPECT_EQ(responder.states[k].seq, static_cast<std::int64_t>(k));
  }
}

/// The SCHED_FIFO priority of thread `tid` of this process (-1 when it is not SCHED_FIFO).
int FifoPriorityOf(pid_t tid) {
  if (sched_getscheduler(tid) != SCHED_FIFO) return -1;
  sched_param p{};
  return sched_getparam(tid, &p) == 0 ? p.sched_priority : -1;
}

/// On each state it is handed (on the thread that handles the LCM): the
/// priority of that thread and of thread `loop_tid`.
struct PriorityProbe {
  pid_t loop_tid = 0;
  std::vector<std::pair<int, int>> seen;  ///< (handling thread, loop thread)
  void OnState(const lcm::ReceiveBuffer*, const std::string&) {
    seen.emplace_back(FifoPriorityOf(gettid()), FifoPriorityOf(loop_tid));
  }
};

TEST_F(SimServiceTest, RealtimeLoopStepsBelowItsReceiveThread) {
  // What mbc-sim --realtime does: the process at kLoopPriority, the loop at
  // kSimLoopPriority. At one priority on one CPU a loop behind its schedule
  // (stepping without a sleep) would keep the receive thread, and the
  // controller, from the CPU until it caught up.
  sched_param fifo{};
  fifo.sched_priority = bus::kLoopPriority;
  if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &fifo) != 0) {
    GTEST_SKIP() << "SCHED_FIFO refused (needs root or an rtprio limit)";
  }
  options_.lockstep = false;
  options_.duration_s = 0.02;
  options_.loop_priority = bus::kSimLoopPriority;
  auto service = MakeService();
  Responder responder(&lcm_, q_ref_, sim_->effort_limits(), /*answer=*/true);
  PriorityProbe probe;
  probe.loop_tid = gettid();
  lcm_.subscribe(bus::kStateChannel, &PriorityProbe::OnState, &probe);
  std::atomic<bool> stop{false};
  const int rc = service->Run(&stop);
  const int after = FifoPriorityOf(gettid());
  sched_param other{};
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &other);
  EXPECT_EQ(rc, 0);
  ASSERT_GT(probe.seen.size(), 10u);
  for (const auto& [handler, loop] : probe.seen) {
    EXPECT_EQ(handler, bus::kLoopPriority);
    EXPECT_EQ(loop, bus::kSimLoopPriority);
  }
  EXPECT_EQ(after, bus::kLoopPriority);  // given back when the loop ends
}

TEST_F(SimServiceTest, AnUnansweredStateIsPublishedAgainAsItWasAndTheRunIsUnchanged) {
  options_.duration_s = 0.01;
  // The same run twice, on a bus of its own each: once losing states 3 and 7
  // (or their answers) the first time, once losing nothing.
  struct Run {
    lcm::LCM lcm{"memq://"};
    std::unique_ptr<Simulator> sim;
    std::unique_ptr<SimService> service;
    std::unique_ptr<Responder> responder;
    int rc = -1;
    nlohmann::json summary;
  };
  auto run = [&](Run* r, std::set<std::int64_t> lose) {
    r->sim = std::make_unique<Simulator>(config_);
    r->service = std::make_unique<SimService>(scenario_, options_, r->sim.get(), &r->lcm);
    r->responder =
        std::make_unique<Responder>(&r->lcm, q_ref_, r->sim->effort_limits(), /*answer=*/true);
    r->responder->lose_first = std::move(lose);
    std::atomic<bool> stop{false};
    r->service->Start();
    r->rc = r->service->RunLockstep(&stop, [&r](std::int64_t ns) {
      Drain(&r->lcm);
      usleep(static_cast<useconds_t>(std::min<std::int64_t>(ns / 1000, 1000)));
    });
    Drain(&r->lcm);
    r->service->Stop(false);
    r->summary = nlohmann::json::parse(r->service->SummaryJson());
  };
  Run lossy, clean;
  run(&lossy, {3, 7});
  run(&clean, {});
  ASSERT_EQ(lossy.rc, 0);
  ASSERT_EQ(clean.rc, 0);
  EXPECT_EQ(lossy.summary["exit_reason"], "completed");
  EXPECT_EQ(lossy.summary["steps"], 10);
  EXPECT_EQ(lossy.summary["states_resent"], 2);
  EXPECT_EQ(clean.summary["states_resent"], 0);
  EXPECT_EQ(lossy.summary["commands_rejected"], 0);
  // Each copy came only after the resend interval (100 ms) of silence.
  EXPECT_GE(lossy.summary["wall_time_s"].get<double>(), 0.2);

  // States 0..10, and 3 and 7 twice: each copy the same bytes as its first,
  // and every state the bytes of the run that lost nothing.
  const std::vector<std::vector<std::uint8_t>>& got = lossy.responder->state_bytes;
  const std::vector<std::vector<std::uint8_t>>& want = clean.responder->state_bytes;
  ASSERT_EQ(want.size(), 11u);
  ASSERT_EQ(got.size(), 13u);
  std::vector<std::vector<std::uint8_t>> unique;
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (i > 0 && got[i] == got[i - 1]) continue;  // the copy, right after its first
    unique.push_back(got[i]);
  }
  EXPECT_EQ(unique, want);
  EXPECT_EQ(got[3], got[4]);
  EXPECT_EQ(got[8], got[9]);
  EXPECT_EQ(lossy.responder->states[4].seq, 3);
  EXPECT_EQ(lossy.responder->states[9].seq, 7);
}

TEST_F(SimServiceTest, RunStopsWhenNoCommandAnswers) {
  options_.command_timeout_s = 0.05;
  auto service = MakeService();
  std::atomic<bool> stop{false};
  EXPECT_EQ(service->Run(&stop), 3);
  EXPECT_EQ(service->exit_reason(), "command_timeout");
  EXPECT_EQ(sim_->steps(), 0);
  EXPECT_EQ(Summary(*service)["exit_reason"], "command_timeout");
}

}  // namespace
}  // namespace sim
}  // namespace mbc
