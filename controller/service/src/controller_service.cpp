#include "mbc/controller_service/controller_service.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "mbc/bus/channels.h"
#include "mbc/bus/inbox.h"
#include "mbc/controller_service/state_check.h"
#include "mbc/lcmt_text_status.hpp"

namespace mbc {
namespace {

std::int64_t NowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

timespec ToTimespec(std::int64_t ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1000000000);
  ts.tv_nsec = static_cast<long>(ns % 1000000000);
  return ts;
}

const std::string kStateChannel = bus::kStateChannel;
const std::string kCommandChannel = bus::kCommandChannel;
const std::string kStatusChannel = bus::kControllerStatusChannel;
const std::string kEventsChannel = bus::kControllerEventsChannel;

enum EventCode : std::int32_t {
  kEventStarted = 1,
  kEventStateRejected = 2,
  kEventSafeModeEnter = 3,
  kEventSafeModeLeave = 4,    // the integrated trajectory restarts from the measured one
  kEventResumedLockstep = 6,  // lockstep: no reset
  kEventTimeout = 5,
};

}  // namespace

std::string RequestRealtime(int cpu) {
  std::ostringstream os;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    os << "mlockall: granted";
  } else {
    os << "mlockall: refused (" << std::strerror(errno) << "; needs CAP_IPC_LOCK or a higher memlock limit)";
  }
  sched_param sp{};
  sp.sched_priority = 80;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  if (rc == 0) {
    os << "; SCHED_FIFO 80: granted";
  } else {
    os << "; SCHED_FIFO 80: refused (" << std::strerror(rc)
       << "; needs CAP_SYS_NICE or an rtprio limit), running SCHED_OTHER";
  }
  if (cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    const int prc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    os << "; CPU " << cpu << ": " << (prc == 0 ? "pinned" : std::string("refused (") + std::strerror(prc) + ")");
  }
  return os.str();
}

ControllerService::ControllerService(const RobotModel& model, const BalanceParams& params,
                                     const ControllerServiceOptions& options, lcm::LCM* lcm)
    : model_(model), params_(params), options_(options), lcm_(lcm), ws_(model, params) {
  sem_init(&state_ready_, 0, 0);
  run_id_ = options.run_id;
  input_.friction = options.friction;
  // Large enough for any of our messages; publishing encodes into it.
  buffer_.resize(std::max(command_.getEncodedSize(), status_.getEncodedSize()) + 64);
  lcm_->subscribe(kStateChannel, &ControllerService::HandleState, this);
  io_thread_ = std::thread([this] { IoLoop(); });
}

ControllerService::~ControllerService() {
  io_stop_ = true;
  if (io_thread_.joinable()) io_thread_.join();
  sem_destroy(&state_ready_);
}

void ControllerService::IoLoop() {
  while (!io_stop_) lcm_->handleTimeout(20);
}

void ControllerService::HandleState(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  if (!bus::DecodeExact(rbuf->data, rbuf->data_size, &scratch_.msg)) {
    counters_.decode_errors.fetch_add(1, std::memory_order_relaxed);
    counters_.states_rejected.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  counters_.states_received.fetch_add(1, std::memory_order_relaxed);
  // Another run's state on a shared bus must not displace ours from the
  // one-slot hand-over: drop it here (counted).
  if (options_.run_id != 0 && scratch_.msg.run_id != options_.run_id) {
    counters_.states_rejected.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  scratch_.received_ns = NowNs();
  latest_.Publish(scratch_);
  sem_post(&state_ready_);
}

bool ControllerService::Accept(const lcmt_robot_state& s) {
  const char* why = CheckState(s, run_id_, last_seq_, last_utime_, &input_);
  if (why != nullptr) {
    const std::int64_t n = counters_.states_rejected.fetch_add(1) + 1;
    last_fault_flags_ |= lcmt_controller_status::FAULT_INVALID_STATE;
    if (n == 1 || n % 1000 == 0) Event(lcmt_text_status::LEVEL_WARNING, kEventStateRejected, why);
    return false;
  }
  if (run_id_ == 0) run_id_ = s.run_id;
  last_seq_ = s.seq;
  last_utime_ = s.utime;
  last_state_ = s;
  have_state_ = true;
  return true;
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
  const double tick_us = static_cast<double>(NowNs() - tick_start_ns) / 1000.0;
  stats_.Record(tick_us);
  PublishCommand(s, mode);
  PublishStatus(s, tick_us);
}

void ControllerService::SendDamping(const lcmt_robot_state& s) {
  for (int i = 0; i < kNumJoints; ++i) {
    const double rate = s.v[6 + i];
    tau_(i) = std::isfinite(rate) ? -params_.safe_damping * rate : 0.0;
    const double lim = model_.joint(i).effort_limit;
    tau_(i) = std::max(-lim, std::min(lim, tau_(i)));
  }
  PublishCommand(s, lcmt_joint_command::MODE_DAMPING);
}

void ControllerService::PublishCommand(const lcmt_robot_state& s, std::int8_t mode) {
  command_.utime = s.utime;
  command_.run_id = s.run_id;
  command_.seq = s.seq;
  command_.mode = mode;
  for (int i = 0; i < kNumJoints; ++i) command_.tau[i] = tau_(i);
  const int n = command_.encode(buffer_.data(), 0, static_cast<int>(buffer_.size()));
  if (n > 0 && lcm_->publish(kCommandChannel, buffer_.data(), static_cast<unsigned>(n)) == 0) {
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
  st.mode = counters_.in_safe_mode ? lcmt_joint_command::MODE_DAMPING
            : options_.zero_torque ? lcmt_joint_command::MODE_ZERO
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
  const int n = st.encode(buffer_.data(), 0, static_cast<int>(buffer_.size()));
  if (n > 0) lcm_->publish(kStatusChannel, buffer_.data(), static_cast<unsigned>(n));
}

void ControllerService::Event(std::int8_t level, std::int32_t code, const char* text) {
  // Events are rare (mode changes, the first rejections): allocating here is fine.
  lcmt_text_status ev;
  ev.utime = last_utime_ == INT64_MIN ? 0 : last_utime_;
  ev.run_id = run_id_;
  ev.source = "mbc-controller";
  ev.level = level;
  ev.code = code;
  ev.text = text;
  lcm_->publish(kEventsChannel, &ev);
  if (!options_.quiet) std::fprintf(stderr, "mbc-controller: %s\n", text);
}

int ControllerService::Run(const std::atomic<bool>* stop) {
  Event(lcmt_text_status::LEVEL_INFO, kEventStarted,
        options_.clock == ControllerClock::kSim ? "started, sim clock (one command per state)"
                                                : "started, wall clock");
  return options_.clock == ControllerClock::kSim ? RunSimClock(stop) : RunWallClock(stop);
}

int ControllerService::RunSimClock(const std::atomic<bool>* stop) {
  const std::int64_t start = NowNs();
  std::int64_t last_arrival = start;
  const std::int64_t stale_ns = static_cast<std::int64_t>(params_.stale_period_s * 1e9);
  const std::int64_t timeout_ns = static_cast<std::int64_t>(options_.state_timeout_s * 1e9);
  StampedState st{};
  while (!stop->load(std::memory_order_relaxed)) {
    const std::int64_t now = NowNs();
    if (options_.duration_s > 0 && now - start > static_cast<std::int64_t>(options_.duration_s * 1e9)) break;
    const timespec until = [&] {
      timespec ts{};
      clock_gettime(CLOCK_REALTIME, &ts);
      ts.tv_nsec += 20000000;
      if (ts.tv_nsec >= 1000000000) {
        ts.tv_nsec -= 1000000000;
        ++ts.tv_sec;
      }
      return ts;
    }();
    if (sem_timedwait(&state_ready_, &until) != 0) {
      const std::int64_t silent = NowNs() - last_arrival;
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
    if (run_id_ == 0 || st.msg.run_id == run_id_) last_arrival = st.received_ns;
    if (!Accept(st.msg)) {
      // Lockstep waits for an answer to every state of this run: answer a
      // bad one with damping. A state of another run on the same bus is not
      // ours to answer (its own controller does).
      if (run_id_ == 0 || st.msg.run_id == run_id_) SendDamping(st.msg);
      continue;
    }
    if (counters_.in_safe_mode) {
      // In lockstep a silence is the simulator being slow or gone, not a gap
      // in simulated time: the control state is kept, so that a run stays
      // bit for bit the same however loaded the machine is.
      counters_.in_safe_mode = false;
      Event(lcmt_text_status::LEVEL_INFO, kEventResumedLockstep,
            "fresh state again: balancing (lockstep: control state kept)");
    }
    Control(st.msg, NowNs());
  }
  return 0;
}

int ControllerService::RunWallClock(const std::atomic<bool>* stop) {
  const std::int64_t period = static_cast<std::int64_t>(1e9 / options_.rate_hz);
  const std::int64_t stale_ns = static_cast<std::int64_t>(params_.stale_period_s * 1e9);
  const std::int64_t timeout_ns = static_cast<std::int64_t>(options_.state_timeout_s * 1e9);
  const std::int64_t start = NowNs();
  std::int64_t deadline = start;
  StampedState st{};
  while (!stop->load(std::memory_order_relaxed)) {
    deadline += period;
    const timespec wake = ToTimespec(deadline);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, nullptr) == EINTR) {
    }
    const std::int64_t tick_start = NowNs();
    if (options_.duration_s > 0 && tick_start - start > static_cast<std::int64_t>(options_.duration_s * 1e9)) break;
    // Woke more than a period late: those ticks were missed.
    if (tick_start - deadline > period) {
      const std::int64_t missed = (tick_start - deadline) / period;
      counters_.deadline_misses.fetch_add(missed);
      deadline += missed * period;
    }
    const bool fresh = latest_.TakeLatest(&st);
    if (fresh) {
      if (Accept(st.msg)) {
        last_state_ns_ = st.received_ns;
        if (counters_.in_safe_mode) {
          counters_.in_safe_mode = false;
          ws_.integrator_valid = false;
          Event(lcmt_text_status::LEVEL_INFO, kEventSafeModeLeave, "fresh state again: balancing");
        }
        Control(st.msg, tick_start);
      }
    } else if (have_state_) {
      const std::int64_t age = tick_start - last_state_ns_;
      if (age > stale_ns) {
        if (!counters_.in_safe_mode) {
          counters_.in_safe_mode = true;
          counters_.safe_mode_entries.fetch_add(1);
          Event(lcmt_text_status::LEVEL_WARNING, kEventSafeModeEnter,
                "no fresh state for longer than the stale period: damping safe mode");
        }
        SendDamping(last_state_);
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
    if (NowNs() > deadline + period) counters_.deadline_misses.fetch_add(1);
  }
  return 0;
}

std::string ControllerService::SummaryJson() const {
  char hash[20];
  std::snprintf(hash, sizeof(hash), "%016llx", static_cast<unsigned long long>(command_hash_));
  std::ostringstream os;
  os << "{\"states_received\": " << counters_.states_received
     << ", \"states_rejected\": " << counters_.states_rejected
     << ", \"decode_errors\": " << counters_.decode_errors
     << ", \"commands_sent\": " << counters_.commands_sent
     << ", \"deadline_misses\": " << counters_.deadline_misses
     << ", \"safe_mode_entries\": " << counters_.safe_mode_entries
     << ", \"solver_fallbacks\": " << ws_.solver_fallbacks
     << ", \"ticks\": " << stats_.count()
     << ", \"tick_us\": {\"p50\": " << stats_.Quantile(0.5) << ", \"p99\": " << stats_.Quantile(0.99)
     << ", \"max\": " << stats_.max_us() << "}"
     << ", \"command_stream_hash\": \"" << hash << "\"}";
  return os.str();
}

std::string ControllerService::SummaryLine() const {
  std::ostringstream os;
  os << "states " << counters_.states_received << " (rejected " << counters_.states_rejected
     << ", undecodable " << counters_.decode_errors << "), commands " << counters_.commands_sent
     << ", deadline misses " << counters_.deadline_misses << ", safe-mode entries "
     << counters_.safe_mode_entries << ", solver fallbacks " << ws_.solver_fallbacks
     << ", tick p50 " << stats_.Quantile(0.5) << " us, p99 " << stats_.Quantile(0.99)
     << " us, max " << stats_.max_us() << " us";
  return os.str();
}

}  // namespace mbc
