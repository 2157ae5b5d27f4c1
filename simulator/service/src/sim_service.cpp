#include "mbc/sim_service/sim_service.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <thread>

#include <nlohmann/json.hpp>

#include "mbc/bus/channels.h"
#include "mbc/bus/monotonic_clock.h"
#include "mbc/bus/realtime.h"
#include "mbc/bus/seal.h"
#include "mbc/lcmt_text_status.hpp"

namespace mbc {
namespace sim {
namespace {

static_assert(kCommandJoints == kNumJoints, "a command carries one torque per joint");

enum StatusCode : std::int32_t {
  kCodeStarted = 1,
  kCodePushAccepted = 10,
  kCodePushRejected = 11,
  kCodeCommandRejected = 20,
  kCodeHoldExpired = 21,
  kCodeNoCommand = 22,
  kCodeCommandTimeout = 23,
  kCodeIntegrationFailed = 24,
  kCodeFinished = 30,
};

/// Lockstep waits in slices this long, so that *stop ends a wait promptly.
constexpr std::int64_t kWaitSliceNs = 50000000;
/// Lockstep: a state still unanswered after this long (or four times the
/// slowest answer so far, if longer) is published again, byte for byte: UDP
/// may lose the state or its answer, and the controller answers a repeat of
/// the state it last answered with the same command again (docs/running.md,
/// Lockstep).
constexpr std::int64_t kResendAfterNs = 100000000;

std::int64_t Nanoseconds(double seconds) { return std::llround(seconds * 1e9); }
double Seconds(std::int64_t ns) { return static_cast<double>(ns) / 1e9; }

/// {p50, p99, max} of a histogram of durations [us].
nlohmann::json Percentiles(const bus::DurationHistogram& h) {
  return {{"p50", h.Quantile(0.5)}, {"p99", h.Quantile(0.99)}, {"max", h.max_us()}};
}

}  // namespace

SimService::SimService(const Scenario& scenario, const SimServiceOptions& options, Simulator* sim,
                       lcm::LCM* lcm)
    : scenario_(scenario),
      options_(options),
      sim_(*sim),
      lcm_(*lcm),
      sensor_model_(sim->config().sensors.noise, sim->config().sensors.seed,
                    sim->control_period()) {
  mailbox_.set_run_id(options_.run_id);
  mailbox_.set_effort_limits(sim_.effort_limits());
  command_subscription_ =
      lcm_.subscribe(options_.command_channel, &SimService::HandleCommand, this);
  push_subscription_ = lcm_.subscribe(bus::kPushChannel, &SimService::HandlePush, this);
}

SimService::~SimService() {
  if (command_subscription_ != nullptr) lcm_.unsubscribe(command_subscription_);
  if (push_subscription_ != nullptr) lcm_.unsubscribe(push_subscription_);
}

void SimService::HandleCommand(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  mailbox_.OnCommand(rbuf->data, rbuf->data_size);
}

void SimService::HandlePush(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  mailbox_.OnPush(rbuf->data, rbuf->data_size);
}

void SimService::Status(std::int8_t level, std::int32_t code, const std::string& text) {
  std::cerr << "mbc-sim: " << text << "\n";
  lcmt_text_status msg;
  msg.utime = Utime();
  msg.run_id = options_.run_id;
  msg.source = "mbc-sim";
  msg.level = level;
  msg.code = code;
  msg.text = text;
  lcm_.publish(bus::kSimStatusChannel, &msg);
}

std::int64_t SimService::Utime() const {
  return static_cast<std::int64_t>(std::llround(sim_.time() * 1e6));
}

void SimService::Publish(std::int64_t seq) {
  sim_.GetRobotState(&state_);
  sim_.GetTruth(&truth_);
  state_msg_.utime = Utime();
  state_msg_.run_id = options_.run_id;
  state_msg_.seq = seq;
  for (int i = 0; i < kNq; ++i) state_msg_.q[i] = state_.q[i];
  for (int i = 0; i < kNv; ++i) state_msg_.v[i] = state_.v[i];
  for (int f = 0; f < 2; ++f) state_msg_.foot_contact[f] = state_.foot_contact[f];
  mailbox_.NotePublished(seq, state_msg_.utime);
  const int n = bus::EncodeSealed(&state_msg_, state_buffer_, sizeof(state_buffer_));
  state_bytes_ = n > 0 ? n : 0;
  const auto slot = static_cast<std::size_t>(seq % kPublishedRing);
  published_seq_[slot] = seq;
  published_ns_[slot] = bus::MonotonicNs();
  if (n > 0) lcm_.publish(bus::kStateChannel, state_buffer_, static_cast<unsigned>(n));

  truth_msg_.utime = state_msg_.utime;
  truth_msg_.run_id = options_.run_id;
  truth_msg_.seq = seq;
  for (int f = 0; f < 2; ++f) {
    for (int i = 0; i < 6; ++i) truth_msg_.foot_wrench[f][i] = truth_.foot_wrench[f][i];
    for (int i = 0; i < 3; ++i) {
      truth_msg_.foot_cop[f][i] = truth_.foot_cop[f][i];
      truth_msg_.plate_position[f][i] = truth_.plate_position[f][i];
      truth_msg_.plate_velocity[f][i] = truth_.plate_velocity[f][i];
    }
    for (int i = 0; i < 4; ++i) truth_msg_.plate_quaternion[f][i] = truth_.plate_quaternion[f][i];
    truth_msg_.foot_loaded[f] = truth_.foot_loaded[f];
    truth_msg_.foot_slip[f] = truth_.foot_slip[f];
  }
  for (int i = 0; i < 3; ++i) {
    truth_msg_.com[i] = truth_.com[i];
    truth_msg_.com_velocity[i] = truth_.com_velocity[i];
    truth_msg_.push_force[i] = truth_.push_force[i];
    truth_msg_.push_point[i] = truth_.push_point[i];
  }
  truth_msg_.trunk_height = truth_.trunk_height;
  truth_msg_.other_contact = truth_.other_contact;
  truth_msg_.other_contact_link = static_cast<std::int16_t>(truth_.other_contact_link);
  truth_msg_.energy = truth_.energy;
  lcm_.publish(bus::kSimTruthChannel, &truth_msg_);
  PublishSensors(seq);

  // Facts for the summary.
  const double ratio = truth_.trunk_height / sim_.initial_trunk_height();
  if (ratio < min_trunk_ratio_) min_trunk_ratio_ = ratio;
  if (truth_.other_contact && !other_contact_seen_) {
    other_contact_seen_ = true;
    other_contact_time_s_ = sim_.time();
    other_contact_link_ = sim_.link_names().at(static_cast<std::size_t>(truth_.other_contact_link));
  }
}

void SimService::PublishSensors(std::int64_t seq) {
  sim_.GetIdealSensors(&ideal_sensors_);
  sensor_model_.Measure(ideal_sensors_, &sensors_);
  static_assert(sizeof(sensors_msg_.joint_position) / sizeof(double) == kSensorJoints,
                "one encoder per joint");
  sensors_msg_.utime = state_msg_.utime;
  sensors_msg_.run_id = options_.run_id;
  sensors_msg_.seq = seq;
  for (int i = 0; i < 3; ++i) {
    sensors_msg_.gyro[i] = sensors_.gyro[static_cast<std::size_t>(i)];
    sensors_msg_.accelerometer[i] = sensors_.accelerometer[static_cast<std::size_t>(i)];
  }
  for (int j = 0; j < kSensorJoints; ++j) {
    sensors_msg_.joint_position[j] = sensors_.joint_position[static_cast<std::size_t>(j)];
    sensors_msg_.joint_velocity[j] = sensors_.joint_velocity[static_cast<std::size_t>(j)];
  }
  for (int f = 0; f < 2; ++f) {
    for (int i = 0; i < 6; ++i) {
      sensors_msg_.ankle_wrench[f][i] =
          sensors_.ankle_wrench[static_cast<std::size_t>(f)][static_cast<std::size_t>(i)];
    }
  }
  const int n = bus::EncodeSealed(&sensors_msg_, sensors_buffer_, sizeof(sensors_buffer_));
  sensors_bytes_ = n > 0 ? n : 0;
  if (n > 0) lcm_.publish(bus::kSensorsChannel, sensors_buffer_, static_cast<unsigned>(n));
}

void SimService::Resend() {
  // The bytes as first sent: the sensor noise is not drawn again.
  if (state_bytes_ > 0) {
    lcm_.publish(bus::kStateChannel, state_buffer_, static_cast<unsigned>(state_bytes_));
  }
  if (sensors_bytes_ > 0) {
    lcm_.publish(bus::kSensorsChannel, sensors_buffer_, static_cast<unsigned>(sensors_bytes_));
  }
  ++states_resent_;
}

void SimService::HandlePushes() {
  PushMail mail[kMaxQueuedPushes];
  const int n = mailbox_.TakePushes(mail, kMaxQueuedPushes);
  for (int i = 0; i < n; ++i) {
    const PushMail& p = mail[i];
    if (p.run_id != 0 && p.run_id != options_.run_id) continue;
    const std::string id = "push " + std::to_string(p.push_id);
    LinkPush push;
    push.link = p.body;
    for (int k = 0; k < 3; ++k) {
      push.point_L[static_cast<std::size_t>(k)] = p.point[k];
      push.force_W[static_cast<std::size_t>(k)] = p.force[k];
    }
    push.start_s = p.start_time < 0.0 ? sim_.time() : p.start_time;
    push.duration_s = p.duration;
    std::string why;
    if (p.body_too_long) {
      why = "body name too long";
    } else if (sim_.SchedulePushOnLink(push, &why)) {
      ++pushes_accepted_;
      Status(lcmt_text_status::LEVEL_INFO, kCodePushAccepted,
             id + " accepted: body " + (p.body[0] != '\0' ? std::string(p.body) : "(push_body)") +
                 " at t=" + std::to_string(push.start_s) + " s for " +
                 std::to_string(push.duration_s) + " s");
      continue;
    }
    ++pushes_rejected_;
    std::string text = id;
    text += " rejected: ";
    text += why;
    Status(lcmt_text_status::LEVEL_ERROR, kCodePushRejected, text);
  }
}

void SimService::ReportRejections() {
  MailboxRejections now;
  mailbox_.Rejections(&now);
  for (int i = 0; i < kNumCommandRejections; ++i) {
    const auto why = static_cast<CommandRejection>(i);
    const std::int64_t seen = reported_.commands[static_cast<std::size_t>(i)];
    const std::int64_t count = now.commands[static_cast<std::size_t>(i)];
    if (count == seen) continue;
    reported_.commands[static_cast<std::size_t>(i)] = count;
    // Not ours, or harmless: counted only.
    if (why == CommandRejection::kOtherRun || why == CommandRejection::kCopy) continue;
    if (seen != 0 && count / 1000 == seen / 1000) continue;
    const std::int64_t seq = now.last_seq[static_cast<std::size_t>(i)];
    const std::string which =
        seq >= 0 ? "command seq " + std::to_string(seq) + " rejected: " : "command rejected: ";
    Status(lcmt_text_status::LEVEL_ERROR, kCodeCommandRejected,
           which + describe(why) + " (" + std::to_string(count) + " " + name(why) + " so far)");
  }
  if (now.pushes_undecodable != reported_.pushes_undecodable) {
    reported_.pushes_undecodable = now.pushes_undecodable;
    Status(lcmt_text_status::LEVEL_ERROR, kCodePushRejected,
           "push rejected: could not decode (wrong type or size; " +
               std::to_string(now.pushes_undecodable) + " so far)");
  }
  if (now.pushes_overflowed != reported_.pushes_overflowed) {
    reported_.pushes_overflowed = now.pushes_overflowed;
    Status(lcmt_text_status::LEVEL_ERROR, kCodePushRejected,
           "push rejected: more than " + std::to_string(kMaxQueuedPushes) +
               " pushes queued in one control period (" + std::to_string(now.pushes_overflowed) +
               " so far)");
  }
}

bool SimService::Apply(const CommandMail& c) {
  // The mailbox took only finite, sized commands: a refusal here is the
  // simulator's last line.
  if (sim_.SetJointTorques(c.tau.data(), kNumJoints)) {
    const auto slot = static_cast<std::size_t>(c.seq % kPublishedRing);
    if (c.seq >= 0 && published_seq_[slot] == c.seq) {
      command_latency_.Record(static_cast<double>(c.received_ns - published_ns_[slot]) * 1e-3);
    }
    return true;
  }
  ++commands_not_applied_;
  if (commands_not_applied_ <= 5) {
    Status(lcmt_text_status::LEVEL_ERROR, kCodeCommandRejected,
           "command seq " + std::to_string(c.seq) + " rejected: non-finite torque");
  }
  return false;
}

void SimService::SetZeroTorque() {
  const double zero[kNumJoints] = {};
  sim_.SetJointTorques(zero, kNumJoints);
}

bool SimService::Step() {
  const std::int64_t t0 = bus::MonotonicNs();
  const bool ok = sim_.Step();
  step_us_.Record(static_cast<double>(bus::MonotonicNs() - t0) * 1e-3);
  if (ok) return true;
  exit_reason_ = "integration_failed";
  Status(lcmt_text_status::LEVEL_ERROR, kCodeIntegrationFailed,
         "integration failed at t=" + std::to_string(sim_.time()) +
             " s (step size below its minimum: diverging state?); stopping");
  return false;
}

bool SimService::FallenLongEnough() {
  if (options_.stop_after_fall_s < 0 || !other_contact_seen_) return false;
  if (sim_.time() < other_contact_time_s_ + options_.stop_after_fall_s - 1e-9) return false;
  exit_reason_ = "fell";
  Status(lcmt_text_status::LEVEL_INFO, kCodeFinished,
         "a link other than the soles touched at t=" + std::to_string(other_contact_time_s_) +
             " s: stopping (--stop-after-fall)");
  return true;
}

bool SimService::PublishLockstepState(std::int64_t k) {
  Publish(k);
  if (sim_.time() >= options_.duration_s - 1e-9) return false;
  if (FallenLongEnough()) return false;
  HandlePushes();
  return true;
}

LockstepStep SimService::TakeCommandAndStep(std::int64_t k) {
  CommandMail c;
  std::int64_t version = 0;
  mailbox_.Latest(&c, &version);
  if (version <= version_) return LockstepStep::kWaiting;
  version_ = version;
  ReportRejections();
  if (!c.valid || c.run_id != options_.run_id) return LockstepStep::kWaiting;
  if (c.seq < k) {
    ++commands_late_;
    return LockstepStep::kWaiting;
  }
  // The mailbox refuses seq > k (not yet published).
  if (!Apply(c)) return LockstepStep::kWaiting;
  ++commands_on_time_;
  return Step() ? LockstepStep::kStepped : LockstepStep::kFailed;
}

int SimService::RunLockstep(const std::atomic<bool>* stop,
                            const std::function<void(std::int64_t)>& wait) {
  const std::int64_t timeout_ns = Nanoseconds(options_.command_timeout_s);
  for (std::int64_t k = 0; !*stop; ++k) {
    if (!PublishLockstepState(k)) return 0;
    const std::int64_t published_ns = bus::MonotonicNs();
    const std::int64_t deadline_ns = published_ns + timeout_ns;
    const std::int64_t slowest_ns = std::llround(command_latency_.max_us() * 1e3);
    const std::int64_t resend_ns = std::max(kResendAfterNs, 4 * slowest_ns);
    std::int64_t next_resend_ns = published_ns + resend_ns;
    LockstepStep step = TakeCommandAndStep(k);
    while (step == LockstepStep::kWaiting && !*stop) {
      const std::int64_t now_ns = bus::MonotonicNs();
      const std::int64_t left_ns = deadline_ns - now_ns;
      if (left_ns <= 0) break;
      if (now_ns >= next_resend_ns) {
        Resend();
        next_resend_ns = now_ns + resend_ns;
      }
      wait(std::min({left_ns, next_resend_ns - now_ns, kWaitSliceNs}));
      step = TakeCommandAndStep(k);
    }
    if (*stop) return 0;
    if (step == LockstepStep::kFailed) return 4;
    if (step == LockstepStep::kWaiting) {
      exit_reason_ = "command_timeout";
      Status(lcmt_text_status::LEVEL_ERROR, kCodeCommandTimeout,
             "no valid command answering state seq " + std::to_string(k) + " (run_id " +
                 std::to_string(options_.run_id) + ") within " +
                 std::to_string(options_.command_timeout_s) + " s on MBC_COMMAND; stopping");
      return 3;
    }
  }
  return 0;
}

int SimService::RunRealtime(const std::atomic<bool>* stop) {
  const double period = sim_.control_period();
  const std::int64_t period_ns = Nanoseconds(period);
  const std::int64_t timeout_ns = Nanoseconds(options_.command_timeout_s);
  const std::int64_t start_ns = bus::MonotonicNs();
  std::int64_t deadline_ns = start_ns;
  std::int64_t last_command_ns = -1;  // when the newest applied command was taken
  double last_command_state_time = -1.0;
  bool said_silent = false, said_expired = false;
  for (std::int64_t k = 0; !*stop; ++k) {
    Publish(k);
    if (sim_.time() >= options_.duration_s - 1e-9) return 0;
    if (FallenLongEnough()) return 0;
    HandlePushes();
    // Sleep to this period's deadline, then take the newest command.
    deadline_ns += period_ns;
    if (bus::MonotonicNs() > deadline_ns) ++overruns_;  // this period's work overran it
    bus::SleepUntilNs(deadline_ns);
    CommandMail c;
    std::int64_t version = 0;
    mailbox_.Latest(&c, &version);
    ReportRejections();
    if (version > version_ && c.valid && c.run_id == options_.run_id) {
      version_ = version;
      if (c.seq < k) ++commands_late_;
      if (Apply(c)) {
        if (c.seq == k) ++commands_on_time_;
        last_command_ns = bus::MonotonicNs();
        last_command_state_time = static_cast<double>(c.seq) * period;
        said_expired = false;
      }
    }
    const std::int64_t now_ns = bus::MonotonicNs();
    if (last_command_ns < 0) {
      SetZeroTorque();
      if (!said_silent) {
        said_silent = true;
        Status(lcmt_text_status::LEVEL_WARNING, kCodeNoCommand,
               "no command yet on MBC_COMMAND: holding zero torque (joint damping only)");
      }
    } else {
      // The age of the applied command is that of the state it answers.
      const double age = sim_.time() - last_command_state_time;
      if (age > options_.hold_time_s + 1e-12) {
        SetZeroTorque();
        ++hold_expired_steps_;
        if (!said_expired) {
          said_expired = true;
          Status(lcmt_text_status::LEVEL_WARNING, kCodeHoldExpired,
                 "last command older than the hold time: zero torque (joint damping only)");
        }
      } else {
        max_command_age_s_ = std::max(max_command_age_s_, age);
      }
    }
    // Silent since the start, or since the newest command applied.
    if (now_ns - (last_command_ns < 0 ? start_ns : last_command_ns) > timeout_ns) {
      exit_reason_ = "command_timeout";
      Status(
          lcmt_text_status::LEVEL_ERROR, kCodeCommandTimeout,
          "controller silent for " + std::to_string(options_.command_timeout_s) + " s; stopping");
      return 3;
    }
    if (!Step()) return 4;
  }
  return 0;
}

void SimService::Start() {
  Status(lcmt_text_status::LEVEL_INFO, kCodeStarted,
         "scenario " + scenario_.name + ", run_id " + std::to_string(options_.run_id) + ", " +
             (options_.lockstep ? "lockstep" : "realtime") + ", period " +
             std::to_string(sim_.control_period()) + " s, duration " +
             std::to_string(options_.duration_s) + " s, integrator " + sim_.integrator_name());
  start_ns_ = bus::MonotonicNs();
}

void SimService::Stop(bool interrupted) {
  wall_time_s_ = Seconds(bus::MonotonicNs() - start_ns_);
  if (interrupted) exit_reason_ = "signal";
  ReportRejections();
}

int SimService::Run(const std::atomic<bool>* stop) {
  std::atomic<bool> receiving{true};
  std::thread receiver([&] {
    while (receiving) lcm_.handleTimeout(20);
  });
  // Below the receive thread (started above at the caller's priority) and
  // the controller: a loop behind its schedule, stepping without a sleep,
  // is preempted by every command on its way instead of holding it back.
  const int caller_priority =
      options_.loop_priority > 0 ? bus::SetOwnFifoPriority(options_.loop_priority) : 0;
  if (caller_priority > 0) {
    std::cerr << "mbc-sim: simulation loop: SCHED_FIFO " << options_.loop_priority
              << " (the receive threads: " << caller_priority << ")\n";
  }
  Start();
  const int rc =
      options_.lockstep
          ? RunLockstep(stop, [this](std::int64_t ns) { mailbox_.WaitNewer(version_, ns); })
          : RunRealtime(stop);
  if (caller_priority > 0) bus::SetOwnFifoPriority(caller_priority);
  Stop(*stop);
  receiving = false;
  receiver.join();
  ReportRejections();  // what arrived while the receiver stopped
  return rc;
}

std::int64_t SimService::commands_rejected(const MailboxRejections& r) const {
  std::int64_t n = commands_not_applied_;
  for (int i = 0; i < kNumCommandRejections; ++i) {
    const auto why = static_cast<CommandRejection>(i);
    if (why != CommandRejection::kOtherRun && why != CommandRejection::kCopy) {
      n += r.commands[static_cast<std::size_t>(i)];
    }
  }
  return n;
}

std::string SimService::SummaryJson() const {
  MailboxRejections r;
  mailbox_.Rejections(&r);
  nlohmann::json j;
  j["scenario"] = scenario_.name;
  j["run_id"] = options_.run_id;
  j["exit_reason"] = exit_reason_;
  j["sim_time_s"] = sim_.time();
  j["wall_time_s"] = wall_time_s_;
  j["realtime_factor"] = wall_time_s_ > 0 ? sim_.time() / wall_time_s_ : 0.0;
  j["steps"] = sim_.steps();
  j["other_contact"] = other_contact_seen_;
  j["other_contact_link"] = other_contact_seen_ ? nlohmann::json(other_contact_link_) : nullptr;
  j["other_contact_time_s"] = other_contact_seen_ ? nlohmann::json(other_contact_time_s_) : nullptr;
  j["min_trunk_height_ratio"] = min_trunk_ratio_;
  j["initial_trunk_height_m"] = sim_.initial_trunk_height();
  j["commands_received"] = mailbox_.commands_received();
  j["commands_rejected"] = commands_rejected(r);
  nlohmann::json by = nlohmann::json::object();
  for (int i = 0; i < kNumCommandRejections; ++i) {
    by[name(static_cast<CommandRejection>(i))] = r.commands[static_cast<std::size_t>(i)];
  }
  j["commands_rejected_by"] = by;
  j["pushes_undecodable"] = r.pushes_undecodable;
  j["pushes_overflowed"] = r.pushes_overflowed;
  j["commands_other_run"] = r.commands[static_cast<int>(CommandRejection::kOtherRun)];
  j["commands_late"] = commands_late_;
  j["states_resent"] = states_resent_;
  j["commands_on_time"] = commands_on_time_;
  j["step_us"] = Percentiles(step_us_);
  j["hold_expired_steps"] = hold_expired_steps_;
  j["max_command_age_s"] = max_command_age_s_;
  j["realtime_overruns"] = overruns_;
  j["command_latency_us"] = Percentiles(command_latency_);
  j["command_latency_us"]["count"] = command_latency_.count();
  j["scenario_pushes"] = scenario_.pushes.size();
  j["pushes_accepted"] = pushes_accepted_;
  j["pushes_rejected"] = pushes_rejected_;
  j["integrator"] = sim_.integrator_name();
  return j.dump();
}

void SimService::Finish() {
  MailboxRejections r;
  mailbox_.Rejections(&r);
  char line[256];
  std::snprintf(line, sizeof(line),
                "%s after %.3f s sim (%ld steps, %.1fx real time), other contact %s, min trunk "
                "height %.2f, commands rejected %ld late %ld",
                exit_reason_.c_str(), sim_.time(), sim_.steps(),
                wall_time_s_ > 0 ? sim_.time() / wall_time_s_ : 0.0,
                other_contact_seen_ ? other_contact_link_.c_str() : "none", min_trunk_ratio_,
                static_cast<long>(commands_rejected(r)), static_cast<long>(commands_late_));
  Status(lcmt_text_status::LEVEL_INFO, kCodeFinished, line);
}

}  // namespace sim
}  // namespace mbc
