#include "mbc/controller_service/controller_service.h"

#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "mbc/bus/channels.h"
#include "mbc/bus/inbox.h"
#include "mbc/bus/monotonic_clock.h"
#include "mbc/bus/seal.h"
#include "mbc/controller_service/events.h"
#include "mbc/lcmt_text_status.hpp"

namespace mbc {
namespace {

using bus::MonotonicNs;

const std::string kCommandChannel = bus::kCommandChannel;
const std::string kStatusChannel = bus::kControllerStatusChannel;
const std::string kEventsChannel = bus::kControllerEventsChannel;

}  // namespace

const char* ToString(StateSource source) {
  return source == StateSource::kEstimated ? "estimated" : "true";
}

bool ParseStateSource(const std::string& name, StateSource* source) {
  if (name == "true") {
    *source = StateSource::kTrue;
  } else if (name == "estimated") {
    *source = StateSource::kEstimated;
  } else {
    return false;
  }
  return true;
}

bool ApplyModeAndStrategy(const std::string& mode, const std::string& strategy,
                          BalanceParams* params, ControllerServiceOptions* options,
                          std::string* error) {
  if (mode != "balance" && mode != "net_wrench" && mode != "joint_pd" && mode != "zero_torque") {
    *error = "--mode " + mode + ": expected balance, net_wrench, joint_pd or zero_torque";
    return false;
  }
  if (!strategy.empty()) {
    const std::optional<double> s = ParseStrategy(strategy);
    if (!s) {
      *error = "--strategy " + strategy +
               ": expected linear_priority, angular_priority or a number in [0, 1]";
      return false;
    }
    params->strategy = *s;
  }
  options->zero_torque = mode == "zero_torque";
  if (mode == "net_wrench") params->method = BalanceMethod::kNetWrench;
  if (mode == "joint_pd") params->method = BalanceMethod::kJointPd;
  return true;
}

ControllerService::ControllerService(const RobotModel& model, const BalanceParams& params,
                                     const ControllerServiceOptions& options, lcm::LCM* lcm)
    : model_(model),
      params_(params),
      options_(options),
      lcm_(lcm),
      ws_(model, params),
      acceptor_(model, options.run_id) {
  if (!options.io_thread && options.clock != ControllerClock::kSim) {
    throw std::invalid_argument("ControllerService: without the I/O thread only the sim clock");
  }
  sem_init(&state_ready_, 0, 0);
  input_.friction = options.friction;
  // Large enough for any of our messages; publishing encodes into it.
  buffer_.resize(std::max({command_.getEncodedSize(), status_.getEncodedSize(),
                           estimate_msg_.getEncodedSize()}) +
                 64);
  command_buffer_.resize(command_.getEncodedSize() + 64);
  if (options.state_source == StateSource::kEstimated) {
    estimator_ = std::make_unique<StateEstimator>(model, options.estimator, options.support_motion);
    lcm_->subscribe(options.sensors_channel, &ControllerService::HandleSensors, this);
  } else {
    lcm_->subscribe(options.state_channel, &ControllerService::HandleState, this);
  }
  if (options.io_thread) io_thread_ = std::thread([this] { IoLoop(); });
}

ControllerService::~ControllerService() {
  io_stop_ = true;
  if (io_thread_.joinable()) io_thread_.join();
  sem_destroy(&state_ready_);
}

void ControllerService::IoLoop() {
  while (!io_stop_) lcm_->handleTimeout(20);
}

void ControllerService::Reject(StateRejection why) {
  counters_.rejected_by[index(why)].fetch_add(1, std::memory_order_relaxed);
  counters_.states_rejected.fetch_add(1, std::memory_order_relaxed);
}

template <class Msg>
bool ControllerService::Admit(const lcm::ReceiveBuffer* rbuf, Msg* msg,
                              std::atomic<std::int64_t>* received) {
  if (!bus::DecodeExact(rbuf->data, rbuf->data_size, msg)) {
    counters_.decode_errors.fetch_add(1, std::memory_order_relaxed);
    Reject(StateRejection::kUndecodable);
    return false;
  }
  received->fetch_add(1, std::memory_order_relaxed);
  if (!bus::SealIntact(rbuf->data, rbuf->data_size)) {
    Reject(StateRejection::kCorrupted);
    return false;
  }
  // Another run's message on a shared bus must not displace ours from the
  // one-slot hand-over: drop it here (counted).
  if (options_.run_id != 0 && msg->run_id != options_.run_id) {
    Reject(StateRejection::kOtherRun);
    return false;
  }
  return true;
}

void ControllerService::HandOver() {
  scratch_.received_ns = MonotonicNs();
  if (!options_.io_thread) {  // the sim clock only (the constructor says so)
    AnswerState(scratch_);
    return;
  }
  latest_.Publish(scratch_);
  sem_post(&state_ready_);
}

void ControllerService::HandleState(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  if (!Admit(rbuf, &scratch_.msg, &counters_.states_received)) return;
  HandOver();
}

void ControllerService::HandleSensors(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  // The same checks as a state's: the sample is this period's state as the
  // robot measures it.
  if (!Admit(rbuf, &scratch_.sensors, &counters_.sensors_received)) return;
  // What AnswerState looks at before the state is made from the sample.
  scratch_.msg.run_id = scratch_.sensors.run_id;
  scratch_.msg.seq = scratch_.sensors.seq;
  scratch_.msg.utime = scratch_.sensors.utime;
  HandOver();
}

bool ControllerService::Estimate(const lcmt_sensors& m) {
  EstimatorInput& in = estimator_input_;
  // The first sample has no interval: the estimator rejects it (dt 0) and
  // starts with the next.
  in.dt_s = last_sensor_utime_ >= 0 ? static_cast<double>(m.utime - last_sensor_utime_) * 1e-6 : 0;
  last_sensor_utime_ = m.utime;
  in.time_s = static_cast<double>(m.utime) * 1e-6;
  for (int i = 0; i < 3; ++i) {
    in.gyro_I(i) = m.gyro[i];
    in.accel_I(i) = m.accelerometer[i];
  }
  for (int j = 0; j < kNumJoints; ++j) {
    in.joint_position(j) = m.joint_position[j];
    in.joint_velocity(j) = m.joint_velocity[j];
  }
  for (Foot f : kFeet) {
    for (int i = 0; i < 6; ++i) in.ankle_wrench[index(f)](i) = m.ankle_wrench[index(f)][i];
  }
  const EstimatorOutput& out = estimator_->Tick(in);
  const bool was_holding = holding_;
  holding_ = (out.faults & (kEstimatorNotInitialized | kEstimatorSettling)) != 0;
  if (was_holding && !holding_) {
    Event(lcmt_text_status::LEVEL_INFO, kEventEstimateStarted,
          "state estimate started (a foot in contact, the IMU quiet): balancing");
  }
  counters_.estimator_rejected_inputs.store(out.rejected_inputs, std::memory_order_relaxed);
  counters_.estimator_gated_updates.store(out.gated_updates, std::memory_order_relaxed);
  for (int i = 0; i < kNumSensors; ++i) {
    const SensorFaultCounts& c = out.sensor_faults[i];
    counters_.estimator_sensor_faults[i][0].store(c.invalid, std::memory_order_relaxed);
    counters_.estimator_sensor_faults[i][1].store(c.saturated, std::memory_order_relaxed);
    counters_.estimator_sensor_faults[i][2].store(c.frozen, std::memory_order_relaxed);
  }
  counters_.estimator_faults_seen.fetch_or(out.faults, std::memory_order_relaxed);

  lcmt_robot_state& s = estimated_state_;
  s.utime = m.utime;
  s.run_id = m.run_id;
  s.seq = m.seq;
  for (int i = 0; i < 7; ++i) s.q[i] = out.base_q(i);
  for (int i = 0; i < 6; ++i) s.v[i] = out.base_v(i);
  for (int j = 0; j < kNumJoints; ++j) {
    s.q[7 + j] = m.joint_position[j];
    s.v[6 + j] = m.joint_velocity[j];
  }
  for (Foot f : kFeet) s.foot_contact[index(f)] = out.contact[index(f)] ? 1 : 0;
  s.crc32 = 0;

  lcmt_estimate& e = estimate_msg_;
  e.utime = m.utime;
  e.run_id = m.run_id;
  e.seq = m.seq;
  for (int i = 0; i < 7; ++i) e.base_q[i] = out.base_q(i);
  for (int i = 0; i < 6; ++i) e.base_v[i] = out.base_v(i);
  for (Foot f : kFeet) {
    e.contact[index(f)] = out.contact[index(f)] ? 1 : 0;
    e.nis[index(f)] = out.nis[index(f)];
  }
  e.healthy = out.healthy ? 1 : 0;
  e.faults = static_cast<std::int32_t>(out.faults);
  for (int i = 0; i < kEstimatorDim; ++i) e.variance[i] = out.covariance_diagonal(i);
  e.rejected_inputs = out.rejected_inputs;
  e.gated_updates = out.gated_updates;
  const int n = e.encode(buffer_.data(), 0, static_cast<int>(buffer_.size()));
  if (n > 0) lcm_->publish(bus::kEstimateChannel, buffer_.data(), static_cast<unsigned>(n));

  // A rejected sample keeps the previous estimate and a gated update leaves
  // the base alone: both still give a state to control on. Not started, still
  // settling, no contact for too long, a broken covariance, samples lost for
  // too long, a too uncertain tilt or velocity, or kinematics that keep
  // disagreeing with the IMU do not.
  constexpr std::uint32_t kUnusable = kEstimatorNotInitialized | kEstimatorSettling |
                                      kEstimatorNoContact | kEstimatorCovarianceInvalid |
                                      kEstimatorInputLost | kEstimatorUncertain |
                                      kEstimatorInconsistent;
  return (out.faults & kUnusable) == 0;
}

const lcmt_robot_state* ControllerService::StateOf(const StampedState& st) {
  if (options_.state_source == StateSource::kTrue) return &st.msg;
  if (Estimate(st.sensors)) return &estimated_state_;
  counters_.estimate_unusable.fetch_add(1, std::memory_order_relaxed);
  return nullptr;
}

bool ControllerService::Accept(const lcmt_robot_state& s) {
  StateRejection why{};
  const char* reason = nullptr;
  if (!acceptor_.Accept(s, &input_, &why, &reason)) {
    Reject(why);
    last_rejection_reason_[index(why)] = reason;
    last_fault_flags_ |= lcmt_controller_status::FAULT_INVALID_STATE;
    return false;
  }
  last_state_ = s;
  have_state_ = true;
  return true;
}

void ControllerService::ReportRejections() {
  for (int i = 0; i < kNumStateRejections; ++i) {
    const std::int64_t n = counters_.rejected_by[i].load(std::memory_order_relaxed);
    const std::int64_t seen = rejections_reported_[i];
    if (n == seen) continue;
    rejections_reported_[i] = n;
    if (seen != 0 && n / 1000 == seen / 1000) continue;
    const auto r = static_cast<StateRejection>(i);
    const char* text =
        last_rejection_reason_[i] != nullptr ? last_rejection_reason_[i] : describe(r);
    char line[160];
    std::snprintf(line, sizeof(line), "state rejected: %s (%lld %s so far)", text,
                  static_cast<long long>(n), name(r));
    Event(lcmt_text_status::LEVEL_WARNING, kEventStateRejected, line);
  }
}

void ControllerService::Control(const lcmt_robot_state& s, std::int64_t tick_start_ns) {
  std::int8_t mode = lcmt_joint_command::MODE_BALANCE;
  if (options_.zero_torque) {
    tau_.setZero();
    mode = lcmt_joint_command::MODE_ZERO;
    ws_.status = TickStatus::kOk;
  } else {
    ComputeBalanceTorques(model_, params_, input_, &ws_, &tau_);
  }
  const double tick_us = static_cast<double>(MonotonicNs() - tick_start_ns) / 1000.0;
  stats_.Record(tick_us);
  PublishCommand(s, mode);
  PublishStatus(s, tick_us);
}

double ControllerService::RatesAge(const lcmt_robot_state& s) const {
  return have_state_ ? static_cast<double>(s.utime - last_state_.utime) * 1e-6 : 0.0;
}

void ControllerService::SendDamping(const lcmt_robot_state& s, double rates_age_s) {
  // The rates of the last accepted state: s may be the state that was just
  // refused (lockstep answers it), and its rates are not to be trusted.
  const bool rates_usable = have_state_ && rates_age_s <= kDampingRatesMaxAge_s;
  for (int i = 0; i < kNumJoints; ++i) {
    const double rate = rates_usable ? last_state_.v[6 + i] : 0.0;
    tau_(i) = std::isfinite(rate) ? -params_.safe_damping * rate : 0.0;
    const double lim = model_.joint(i).effort_limit;
    tau_(i) = std::max(-lim, std::min(lim, tau_(i)));
  }
  PublishCommand(s, lcmt_joint_command::MODE_DAMPING);
}

void ControllerService::SendHold(const lcmt_robot_state& s, const lcmt_sensors& m) {
  if (!hold_posture_set_) {
    for (int i = 0; i < kNumJoints; ++i) hold_posture_(i) = m.joint_position[i];
    hold_posture_set_ = true;
    Event(lcmt_text_status::LEVEL_INFO, kEventPostureHold,
          "state estimate not started: holding the first measured posture (joint PD)");
  }
  for (int i = 0; i < kNumJoints; ++i) {
    // Each leg's joints run hip to ankle (DESIGN.md): its last two are the ankle's.
    const bool ankle = i % (kNumJoints / 2) >= kNumJoints / 2 - 2;
    const double kd = ankle ? params_.hold_ankle_kd : params_.hold_kd;
    tau_(i) = params_.hold_kp * (hold_posture_(i) - m.joint_position[i]) - kd * m.joint_velocity[i];
    if (!std::isfinite(tau_(i))) tau_(i) = 0.0;
    const double lim = model_.joint(i).effort_limit;
    tau_(i) = std::max(-lim, std::min(lim, tau_(i)));
  }
  PublishCommand(s, lcmt_joint_command::MODE_HOLD);
}

void ControllerService::PublishCommand(const lcmt_robot_state& s, std::int8_t mode) {
  command_.utime = s.utime;
  command_.run_id = s.run_id;
  command_.seq = s.seq;
  command_.mode = mode;
  // The last line before the bus: finite and within the URDF limits whatever
  // happened above (the balance tick and SendDamping clamp already).
  std::int64_t sanitized = 0;
  for (int i = 0; i < kNumJoints; ++i) {
    const double lim = model_.joint(i).effort_limit;
    double t = tau_(i);
    if (!std::isfinite(t)) {
      t = 0;
      ++sanitized;
    } else if (t > lim || t < -lim) {
      t = t > 0 ? lim : -lim;
      ++sanitized;
    }
    command_.tau[i] = t;
  }
  if (sanitized != 0) counters_.torques_sanitized.fetch_add(sanitized, std::memory_order_relaxed);
  const int n = bus::EncodeSealed(&command_, command_buffer_.data(),
                                  static_cast<int>(command_buffer_.size()));
  command_bytes_ = n > 0 ? n : 0;
  ++commands_published_;
  if (n > 0 &&
      lcm_->publish(kCommandChannel, command_buffer_.data(), static_cast<unsigned>(n)) == 0) {
    counters_.commands_sent.fetch_add(1, std::memory_order_relaxed);
  }
  // FNV-1a over seq, mode and the torque bytes.
  auto mix = [this](const void* p, std::size_t size) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < size; ++i) {
      command_hash_ ^= b[i];
      command_hash_ *= 1099511628211ull;
    }
  };
  mix(&command_.seq, sizeof(command_.seq));
  mix(&command_.mode, sizeof(command_.mode));
  mix(command_.tau, sizeof(command_.tau));
}

void ControllerService::PublishStatus(const lcmt_robot_state& s, double tick_us) {
  lcmt_controller_status& st = status_;
  st.utime = s.utime;
  st.run_id = s.run_id;
  st.seq = s.seq;
  st.tick = ws_.ticks;
  st.mode = holding_                 ? lcmt_joint_command::MODE_HOLD
            : counters_.in_safe_mode ? lcmt_joint_command::MODE_DAMPING
            : options_.zero_torque   ? lcmt_joint_command::MODE_ZERO
                                     : lcmt_joint_command::MODE_BALANCE;
  st.support = static_cast<std::int8_t>(ws_.support);
  st.solver_status = static_cast<std::int8_t>(ws_.status);
  st.fault_flags = ws_.fault_flags | last_fault_flags_ |
                   (counters_.in_safe_mode ? lcmt_controller_status::FAULT_STALE_STATE : 0);
  last_fault_flags_ = 0;
  for (int i = 0; i < 3; ++i) {
    st.com[i] = ws_.dynamics.p_WCom(i);
    st.com_velocity[i] = ws_.dynamics.v_WCom(i);
    st.com_desired[i] = ws_.p_WCom_desired(i);
    st.ldot_desired[i] = ws_.ldot_desired(i);
    st.kdot_desired[i] = ws_.kdot_desired(i);
    st.ldot_admissible[i] = ws_.ldot_admissible(i);
    st.kdot_admissible[i] = ws_.kdot_admissible(i);
    for (Foot f : kFeet) {
      st.foot_force[index(f)][i] = ws_.feet[index(f)].force_W(i);
      st.foot_cop[index(f)][i] = ws_.feet[index(f)].cop_W(i);
    }
  }
  for (Foot f : kFeet) st.foot_normal_moment[index(f)] = ws_.feet[index(f)].normal_moment;
  st.tick_compute_us = static_cast<float>(tick_us);
  st.deadline_misses = counters_.deadline_misses.load(std::memory_order_relaxed);
  st.states_rejected = counters_.states_rejected.load(std::memory_order_relaxed);
  st.solver_fallbacks = ws_.solver_fallbacks;
  for (int i = 0; i < kNumStateRejections; ++i) {
    st.states_rejected_by[i] = counters_.rejected_by[i].load(std::memory_order_relaxed);
  }
  const int n = st.encode(buffer_.data(), 0, static_cast<int>(buffer_.size()));
  if (n > 0) lcm_->publish(kStatusChannel, buffer_.data(), static_cast<unsigned>(n));
}

void ControllerService::Event(std::int8_t level, std::int32_t code, const char* text) {
  // Events are rare (mode changes, the first rejections): allocating here is fine.
  lcmt_text_status ev;
  ev.utime = std::max<std::int64_t>(acceptor_.last_utime(), 0);
  ev.run_id = acceptor_.run_id();
  ev.source = "mbc-controller";
  ev.level = level;
  ev.code = code;
  ev.text = text;
  lcm_->publish(kEventsChannel, &ev);
  if (!options_.quiet) std::fprintf(stderr, "mbc-controller: %s\n", text);
}

void ControllerService::Start() {
  Event(lcmt_text_status::LEVEL_INFO, kEventStarted,
        options_.clock == ControllerClock::kSim ? "started, sim clock (one command per state)"
                                                : "started, wall clock");
}

int ControllerService::Run(const std::atomic<bool>* stop) {
  Start();
  return options_.clock == ControllerClock::kSim ? RunSimClock(stop) : RunWallClock(stop);
}

int ControllerService::RunSimClock(const std::atomic<bool>* stop) {
  const std::int64_t start = MonotonicNs();
  last_arrival_ns_ = start;
  const std::int64_t stale_ns = static_cast<std::int64_t>(params_.stale_period_s * 1e9);
  const std::int64_t timeout_ns = static_cast<std::int64_t>(options_.state_timeout_s * 1e9);
  StampedState st{};
  while (!stop->load(std::memory_order_relaxed)) {
    const std::int64_t now = MonotonicNs();
    if (options_.duration_s > 0 &&
        now - start > static_cast<std::int64_t>(options_.duration_s * 1e9))
      break;
    // A 20 ms slice, so that the stop flag, the stale guard and the timeout are looked at.
    if (!WaitForState(now + 20'000'000)) {
      ReportRejections();
      const std::int64_t silent = MonotonicNs() - last_arrival_ns_;
      if (have_state_ && silent > stale_ns && !counters_.in_safe_mode) {
        counters_.in_safe_mode = true;
        counters_.safe_mode_entries.fetch_add(1);
        Event(lcmt_text_status::LEVEL_WARNING, kEventSafeModeEnter,
              "no fresh state for longer than the stale period: damping safe mode");
      }
      if (silent > timeout_ns) {
        Event(lcmt_text_status::LEVEL_ERROR, kEventTimeout,
              "no state from the simulator: timed out (is mbc-sim running on this bus?)");
        return 3;
      }
      continue;
    }
    if (!latest_.TakeLatest(&st)) continue;  // already taken with an earlier post
    AnswerState(st);
  }
  return 0;
}

bool ControllerService::WaitForState(std::int64_t until_ns) {
  // sem_timedwait takes CLOCK_REALTIME: the monotonic deadline as an offset
  // from now (a step of the realtime clock meanwhile only moves one wake-up).
  const std::int64_t wait_ns = std::max<std::int64_t>(until_ns - MonotonicNs(), 0);
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  const std::int64_t abs_ns =
      static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec + wait_ns;
  ts.tv_sec = static_cast<time_t>(abs_ns / 1000000000);
  ts.tv_nsec = static_cast<long>(abs_ns % 1000000000);
  while (sem_timedwait(&state_ready_, &ts) != 0) {
    if (errno != EINTR) return false;
  }
  return true;
}

ControllerService::StateKey ControllerService::KeyOf(const StampedState& st) const {
  // The crc32 of the message the state came in (the state or the sample)
  // tells the same state apart from another with its seq: a refused one,
  // answered with damping.
  const std::int32_t crc =
      options_.state_source == StateSource::kTrue ? st.msg.crc32 : st.sensors.crc32;
  return {st.msg.run_id, st.msg.seq, st.msg.utime, crc};
}

void ControllerService::AnswerState(const StampedState& st) {
  const std::int64_t run_id = acceptor_.run_id();
  if (run_id == 0 || st.msg.run_id == run_id) last_arrival_ns_ = st.received_ns;
  const StateKey key = KeyOf(st);
  // A command published means its state's key is in answered_ (the sim
  // clock publishes only here).
  if (command_bytes_ > 0 && key == answered_) {
    // The simulator publishes a state again when no answer came (lockstep
    // over UDP: the state or its answer was lost). It is the state answered
    // last: the same answer goes again, byte for byte, with no tick, no
    // estimator sample and no mix into the command stream hash, so that a
    // loss changes nothing in the run.
    counters_.states_repeated.fetch_add(1, std::memory_order_relaxed);
    if (lcm_->publish(kCommandChannel, command_buffer_.data(),
                      static_cast<unsigned>(command_bytes_)) == 0) {
      counters_.commands_repeated.fetch_add(1, std::memory_order_relaxed);
    }
    return;
  }
  // Whichever answer goes out below answers this state.
  const std::int64_t published = commands_published_;
  AnswerFresh(st);
  if (commands_published_ != published) answered_ = key;
}

void ControllerService::AnswerFresh(const StampedState& st) {
  const std::int64_t run_id = acceptor_.run_id();
  const lcmt_robot_state* s = StateOf(st);
  if (s == nullptr && holding_) {
    // kEstimated, the estimate not started yet: hold the posture, answering
    // the sample's seq as lockstep expects.
    SendHold(st.msg, st.sensors);
    PublishStatus(st.msg, 0.0);
    return;
  }
  if (s == nullptr) {
    // kEstimated, no usable estimate: the damping safe mode, answering the
    // sample's seq as lockstep expects.
    if (!counters_.in_safe_mode) {
      counters_.in_safe_mode = true;
      counters_.safe_mode_entries.fetch_add(1);
      Event(lcmt_text_status::LEVEL_WARNING, kEventSafeModeEnter,
            "no usable state estimate: damping safe mode");
    }
    SendDamping(st.msg, RatesAge(st.msg));
    PublishStatus(st.msg, 0.0);
    return;
  }
  const bool accepted = Accept(*s);
  ReportRejections();
  if (!accepted) {
    // Lockstep waits for an answer to every state of this run: answer a
    // bad one with damping. A state of another run on the same bus is not
    // ours to answer (its own controller does).
    if (run_id == 0 || st.msg.run_id == run_id) SendDamping(*s, RatesAge(*s));
    return;
  }
  if (counters_.in_safe_mode) {
    // In lockstep a silence is the simulator being slow or gone, not a gap
    // in simulated time: the control state is kept, so that a run stays
    // bit for bit the same however loaded the machine is.
    counters_.in_safe_mode = false;
    Event(lcmt_text_status::LEVEL_INFO, kEventResumedLockstep,
          "fresh state again: balancing (lockstep: control state kept)");
  }
  Control(*s, MonotonicNs());
}

int ControllerService::RunWallClock(const std::atomic<bool>* stop) {
  // The servo cycle: a state is answered as soon as it arrives (sense,
  // compute, actuate within the simulator's period, which applies an answer
  // that arrives before it integrates; docs/running.md). Without a fresh
  // state the loop still ticks once a period after the last tick: the stale
  // guard, the damping safe mode and the timeout run on those ticks.
  const std::int64_t period = static_cast<std::int64_t>(1e9 / options_.rate_hz);
  const std::int64_t stale_ns = static_cast<std::int64_t>(params_.stale_period_s * 1e9);
  const std::int64_t timeout_ns = static_cast<std::int64_t>(options_.state_timeout_s * 1e9);
  const std::int64_t start = MonotonicNs();
  std::int64_t deadline = start + period;  // the next tick when no state comes
  StampedState st{};
  while (!stop->load(std::memory_order_relaxed)) {
    const bool posted = WaitForState(deadline);
    const std::int64_t tick_start = MonotonicNs();
    if (options_.duration_s > 0 &&
        tick_start - start > static_cast<std::int64_t>(options_.duration_s * 1e9))
      break;
    const bool fresh = posted && latest_.TakeLatest(&st);
    // A post for a state already taken with an earlier one: wait on.
    if (posted && !fresh && tick_start < deadline) continue;
    // Woke more than a period after the tick due (the process was not
    // scheduled): those periods were missed.
    if (tick_start - deadline > period) {
      const std::int64_t missed = (tick_start - deadline) / period;
      counters_.deadline_misses.fetch_add(missed);
      last_fault_flags_ |= lcmt_controller_status::FAULT_DEADLINE_MISS;
    }
    deadline = tick_start + period;
    const lcmt_robot_state* s = fresh ? StateOf(st) : nullptr;
    if (fresh && s == nullptr && holding_) {
      // kEstimated, the estimate not started yet: hold the posture.
      last_state_ns_ = st.received_ns;
      SendHold(st.msg, st.sensors);
      PublishStatus(st.msg, 0.0);
      continue;
    }
    const bool accepted = s != nullptr && Accept(*s);
    ReportRejections();
    if (accepted) {
      last_state_ns_ = st.received_ns;
      if (counters_.in_safe_mode) {
        counters_.in_safe_mode = false;
        ws_.integrator_valid = false;
        Event(lcmt_text_status::LEVEL_INFO, kEventSafeModeLeave, "fresh state again: balancing");
      }
      Control(*s, tick_start);
    } else if (have_state_) {
      const std::int64_t age = tick_start - last_state_ns_;
      if (!options_.stale_guard) {
        Control(last_state_, tick_start);
      } else if (age > stale_ns) {
        if (!counters_.in_safe_mode) {
          counters_.in_safe_mode = true;
          counters_.safe_mode_entries.fetch_add(1);
          Event(lcmt_text_status::LEVEL_WARNING, kEventSafeModeEnter,
                "no fresh state for longer than the stale period: damping safe mode");
        }
        SendDamping(last_state_, static_cast<double>(age) * 1e-9);
        PublishStatus(last_state_, 0.0);
      }
      if (age > timeout_ns) {
        Event(lcmt_text_status::LEVEL_ERROR, kEventTimeout,
              "no state from the simulator: timed out (is mbc-sim running on this bus?)");
        return 3;
      }
    } else if (tick_start - start > timeout_ns) {
      Event(lcmt_text_status::LEVEL_ERROR, kEventTimeout,
            "no state from the simulator: timed out (is mbc-sim running on this bus?)");
      return 3;
    }
    // This tick took longer than a period: the next status says so.
    if (MonotonicNs() - tick_start > period) {
      counters_.deadline_misses.fetch_add(1);
      last_fault_flags_ |= lcmt_controller_status::FAULT_DEADLINE_MISS;
    }
  }
  return 0;
}

std::string ControllerService::SummaryJson() const {
  char hash[20];
  std::snprintf(hash, sizeof(hash), "%016llx", static_cast<unsigned long long>(command_hash_));
  nlohmann::ordered_json by = nlohmann::ordered_json::object();
  for (int i = 0; i < kNumStateRejections; ++i) {
    by[name(static_cast<StateRejection>(i))] = counters_.rejected_by[i].load();
  }
  const nlohmann::ordered_json j = {
      {"states_received", counters_.states_received.load()},
      {"states_rejected", counters_.states_rejected.load()},
      {"states_rejected_by", by},
      {"decode_errors", counters_.decode_errors.load()},
      {"commands_sent", counters_.commands_sent.load()},
      {"states_repeated", counters_.states_repeated.load()},
      {"commands_repeated", counters_.commands_repeated.load()},
      {"deadline_misses", counters_.deadline_misses.load()},
      {"safe_mode_entries", counters_.safe_mode_entries.load()},
      {"torques_sanitized", counters_.torques_sanitized.load()},
      {"solver_fallbacks", ws_.solver_fallbacks},
      {"ticks", stats_.count()},
      {"tick_us",
       {{"p50", stats_.Quantile(0.5)}, {"p99", stats_.Quantile(0.99)}, {"max", stats_.max_us()}}},
      {"command_stream_hash", hash},
  };
  if (options_.state_source == StateSource::kEstimated) {
    nlohmann::ordered_json with = j;
    with["state"] = ToString(options_.state_source);
    with["estimator"] = {
        {"sensors_received", counters_.sensors_received.load()},
        {"estimate_unusable", counters_.estimate_unusable.load()},
        {"rejected_inputs", counters_.estimator_rejected_inputs.load()},
        {"gated_updates", counters_.estimator_gated_updates.load()},
    };
    nlohmann::ordered_json sensors = nlohmann::ordered_json::object();
    for (int i = 0; i < kNumSensors; ++i) {
      const auto& c = counters_.estimator_sensor_faults[i];
      sensors[SensorName(static_cast<Sensor>(i))] = {
          {"invalid", c[0].load()}, {"saturated", c[1].load()}, {"frozen", c[2].load()}};
    }
    with["estimator"]["sensor_faults"] = sensors;
    with["estimator"]["faults_seen"] = counters_.estimator_faults_seen.load();
    with["estimator"]["faults_seen_names"] = EstimatorFaultNames(counters_.estimator_faults_seen);
    return with.dump();
  }
  return j.dump();
}

std::string ControllerService::SummaryLine() const {
  std::ostringstream os;
  if (options_.state_source == StateSource::kEstimated) {
    // The states are made from the sensor samples by the estimator.
    os << "sensor samples " << counters_.sensors_received << " (estimate not usable "
       << counters_.estimate_unusable << "), ";
  }
  os << "states " << counters_.states_received << " (rejected " << counters_.states_rejected
     << ", undecodable " << counters_.decode_errors << "), commands " << counters_.commands_sent
     << ", deadline misses " << counters_.deadline_misses << ", safe-mode entries "
     << counters_.safe_mode_entries << ", solver fallbacks " << ws_.solver_fallbacks
     << ", tick p50 " << stats_.Quantile(0.5) << " us, p99 " << stats_.Quantile(0.99) << " us, max "
     << stats_.max_us() << " us";
  return os.str();
}

}  // namespace mbc
