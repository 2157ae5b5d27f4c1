// mbc-sim: the Simbody simulator process. Publishes MBC_STATE and
// MBC_SIM_TRUTH every control period, applies MBC_COMMAND, takes pushes from
// the scenario and MBC_PUSH, reports on MBC_SIM_STATUS (docs/simulator.md).

#include <time.h>
#include <lcm/lcm-cpp.hpp>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>

#include "mbc/bus/channels.h"
#include "mbc/bus/inbox.h"
#include "mbc/bus/lcm_url.h"
#include "mbc/bus/netns.h"
#include "mbc/bus/seal.h"
#include "mbc/lcmt_joint_command.hpp"
#include "mbc/lcmt_robot_state.hpp"
#include "mbc/lcmt_sim_truth.hpp"
#include "mbc/lcmt_text_status.hpp"
#include "mbc/simulator/command_check.h"
#include "mbc/simulator/command_check.h"
#include "mbc/simulator/scenario.h"
#include "mbc/simulator/simulator.h"

namespace {

using mbc::sim::kNumJoints;

constexpr int kMaxQueuedPushes = 16;

using mbc::sim::CommandRejection;
using mbc::sim::kNumCommandRejections;

enum StatusCode : int32_t {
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

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

// A decoded command, copied out of the LCM handler.
struct CommandMail {
  bool valid = false;  // "no message yet" is explicit
  int64_t run_id = 0;
  int64_t seq = -1;
  int64_t utime = 0;
  int8_t mode = 0;
  double tau[kNumJoints] = {};
  bool finite = true;
};

using mbc::sim::PushMail;

// Mailbox between the LCM receive thread and the simulation thread. The
// handler checks every field of a command against what it can know (the run
// id, the torque limits, the states published so far) and counts what it
// refuses; a refused command never replaces the last good one.
class Mailbox {
 public:
  /// Commands of other runs are counted and dropped on receipt.
  void set_run_id(int64_t run_id) { checker_.set_run_id(run_id); }
  void set_effort_limits(const std::array<double, kNumJoints>& limits) {
    checker_.set_effort_limits(limits);
  }
  /// Called before state seq is published, so that its answer can be checked.
  void NotePublished(int64_t seq, int64_t utime) {
    std::lock_guard<std::mutex> lock(mutex_);
    checker_.NotePublished(seq, utime);
  }
  int64_t commands_other_run() {
    std::lock_guard<std::mutex> lock(mutex_);
    return rejected_by_[static_cast<int>(CommandRejection::kOtherRun)];
  }
  void OnCommand(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++commands_received_;
    CommandRejection why{};
    if (!checker_.Check(rbuf->data, rbuf->data_size, &msg_, &why)) {
      ++rejected_by_[static_cast<int>(why)];
      last_rejected_seq_[static_cast<int>(why)] = msg_.seq;
      cv_.notify_all();
      return;
    }
    CommandMail& c = command_;
    c.valid = true;
    c.run_id = msg_.run_id;
    c.seq = msg_.seq;
    c.utime = msg_.utime;
    c.mode = msg_.mode;
    c.finite = true;
    for (int i = 0; i < kNumJoints; ++i) c.tau[i] = msg_.tau[i];
    ++command_version_;
    cv_.notify_all();
  }

  void OnPush(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    PushMail mail;
    const bool decoded = mbc::sim::DecodePush(rbuf->data, rbuf->data_size, &mail);
    std::lock_guard<std::mutex> lock(mutex_);
    if (!decoded) {
      ++pushes_undecodable_;
      return;
    }
    if (num_pushes_ >= kMaxQueuedPushes) {
      ++pushes_overflowed_;
      return;
    }
    pushes_[num_pushes_++] = mail;
  }

  // Waits until a command newer than `version` arrives or the timeout passes.
  bool WaitNewer(int64_t version, double timeout_s, CommandMail* out, int64_t* out_version) {
    std::unique_lock<std::mutex> lock(mutex_);
    const bool got = cv_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                                  [&] { return command_version_ > version || g_stop; });
    *out = command_;
    *out_version = command_version_;
    return got && command_version_ > version;
  }

  void Latest(CommandMail* out, int64_t* out_version) {
    std::lock_guard<std::mutex> lock(mutex_);
    *out = command_;
    *out_version = command_version_;
  }

  int TakePushes(PushMail* out, int capacity) {
    std::lock_guard<std::mutex> lock(mutex_);
    const int n = std::min(num_pushes_, capacity);
    for (int i = 0; i < n; ++i) out[i] = pushes_[i];
    num_pushes_ = 0;
    return n;
  }

  // Commands refused in the handler, by CommandRejection, and the seq of the
  // last one of each kind; pushes that did not decode or found the queue full.
  void Rejections(std::array<int64_t, kNumCommandRejections>* counts,
                  std::array<int64_t, kNumCommandRejections>* last_seq, int64_t* pushes_undecodable,
                  int64_t* pushes_overflowed) {
    std::lock_guard<std::mutex> lock(mutex_);
    *counts = rejected_by_;
    *last_seq = last_rejected_seq_;
    *pushes_undecodable = pushes_undecodable_;
    *pushes_overflowed = pushes_overflowed_;
  }
  int64_t received() {
    std::lock_guard<std::mutex> lock(mutex_);
    return commands_received_;
  }
  void Wake() { cv_.notify_all(); }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  CommandMail command_;
  mbc::sim::CommandChecker checker_;
  mbc::lcmt_joint_command msg_;
  int64_t command_version_ = 0;
  int64_t commands_received_ = 0;
  std::array<int64_t, kNumCommandRejections> rejected_by_{};
  std::array<int64_t, kNumCommandRejections> last_rejected_seq_{};
  int64_t pushes_undecodable_ = 0;
  int64_t pushes_overflowed_ = 0;
  PushMail pushes_[kMaxQueuedPushes];
  int num_pushes_ = 0;
};

struct Options {
  std::string scenario;
  std::string clock;
  std::string lcm_url;
  std::string command_channel = mbc::bus::kCommandChannel;
  int64_t run_id = 0;
  double duration = -1.0;
  double command_timeout = 5.0;
  double hold_time = 0.02;
  bool visualize = false;
  std::string summary;
  std::string integrator = "rk3";
  double accuracy = 1e-3;
};

class SimProcess {
 public:
  SimProcess(const Options& opt, const mbc::Scenario& scenario, mbc::sim::Simulator* sim,
             lcm::LCM* lcm)
      : opt_(opt), scenario_(scenario), sim_(*sim), lcm_(*lcm) {}

  void Status(int8_t level, int32_t code, const std::string& text) {
    std::cerr << "mbc-sim: " << text << "\n";
    mbc::lcmt_text_status msg;
    msg.utime = Utime();
    msg.run_id = opt_.run_id;
    msg.source = "mbc-sim";
    msg.level = level;
    msg.code = code;
    msg.text = text;
    lcm_.publish(mbc::bus::kSimStatusChannel, &msg);
  }

  int64_t Utime() const { return static_cast<int64_t>(std::llround(sim_.time() * 1e6)); }

  void Publish(int64_t seq) {
    sim_.GetRobotState(&state_);
    sim_.GetTruth(&truth_);
    state_msg_.utime = Utime();
    state_msg_.run_id = opt_.run_id;
    state_msg_.seq = seq;
    for (int i = 0; i < mbc::sim::kNq; ++i) state_msg_.q[i] = state_.q[i];
    for (int i = 0; i < mbc::sim::kNv; ++i) state_msg_.v[i] = state_.v[i];
    for (int f = 0; f < 2; ++f) state_msg_.foot_contact[f] = state_.foot_contact[f];
    mailbox_.NotePublished(seq, state_msg_.utime);
    const int n = mbc::bus::EncodeSealed(&state_msg_, state_buffer_, sizeof(state_buffer_));
    if (n > 0) lcm_.publish(mbc::bus::kStateChannel, state_buffer_, static_cast<unsigned>(n));

    truth_msg_.utime = state_msg_.utime;
    truth_msg_.run_id = opt_.run_id;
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
    truth_msg_.other_contact_link = static_cast<int16_t>(truth_.other_contact_link);
    truth_msg_.energy = truth_.energy;
    lcm_.publish(mbc::bus::kSimTruthChannel, &truth_msg_);

    // Facts for the summary.
    const double ratio = truth_.trunk_height / sim_.initial_trunk_height();
    if (ratio < min_trunk_ratio_) min_trunk_ratio_ = ratio;
    if (truth_.other_contact && !other_contact_seen_) {
      other_contact_seen_ = true;
      other_contact_time_ = sim_.time();
      other_contact_link_ = sim_.link_names().at(truth_.other_contact_link);
    }
  }

  void HandlePushes() {
    PushMail mail[kMaxQueuedPushes];
    const int n = mailbox_.TakePushes(mail, kMaxQueuedPushes);
    for (int i = 0; i < n; ++i) {
      const PushMail& p = mail[i];
      if (p.run_id != 0 && p.run_id != opt_.run_id) continue;
      const std::string id = "push " + std::to_string(p.push_id);
      mbc::sim::LinkPush push;
      push.link = p.body;
      for (int k = 0; k < 3; ++k) {
        push.point_L[k] = p.point[k];
        push.force_W[k] = p.force[k];
      }
      push.start_s = p.start_time < 0.0 ? sim_.time() : p.start_time;
      push.duration_s = p.duration;
      std::string why;
      if (p.body_too_long) {
        why = "body name too long";
      } else if (sim_.SchedulePushOnLink(push, &why)) {
        ++pushes_accepted_;
        Status(mbc::lcmt_text_status::LEVEL_INFO, kCodePushAccepted,
               id + " accepted: body " + p.body + " at t=" + std::to_string(push.start_s) +
                   " s for " + std::to_string(push.duration_s) + " s");
        continue;
      }
      ++pushes_rejected_;
      Status(mbc::lcmt_text_status::LEVEL_ERROR, kCodePushRejected, id + " rejected: " + why);
    }
  }

  // Says why commands were refused in the handler (the first of each kind
  // and every 1000th), and counts them.
  void ReportRejections() {
    std::array<int64_t, kNumCommandRejections> counts{}, seqs{};
    int64_t pushes_undecodable = 0, pushes_overflowed = 0;
    mailbox_.Rejections(&counts, &seqs, &pushes_undecodable, &pushes_overflowed);
    for (int i = 0; i < kNumCommandRejections; ++i) {
      const int64_t seen = rejections_seen_[i];
      if (counts[i] == seen) continue;
      rejections_seen_[i] = counts[i];
      if (i == static_cast<int>(CommandRejection::kOtherRun)) continue;  // not ours: counted only
      commands_rejected_ += counts[i] - seen;
      if (seen != 0 && counts[i] / 1000 == seen / 1000) continue;
      const std::string which = seqs[i] >= 0
                                    ? "command seq " + std::to_string(seqs[i]) + " rejected: "
                                    : "command rejected: ";
      const auto why = static_cast<CommandRejection>(i);
      Status(mbc::lcmt_text_status::LEVEL_ERROR, kCodeCommandRejected,
             which + mbc::sim::describe(why) + " (" + std::to_string(counts[i]) + " " +
                 mbc::sim::name(why) + " so far)");
    }
    if (pushes_undecodable != pushes_undecodable_) {
      pushes_undecodable_ = pushes_undecodable;
      Status(mbc::lcmt_text_status::LEVEL_ERROR, kCodePushRejected,
             "push rejected: could not decode (wrong type or size; " +
                 std::to_string(pushes_undecodable) + " so far)");
    }
    if (pushes_overflowed != pushes_overflowed_) {
      pushes_overflowed_ = pushes_overflowed;
      Status(mbc::lcmt_text_status::LEVEL_ERROR, kCodePushRejected,
             "push rejected: more than " + std::to_string(kMaxQueuedPushes) +
                 " pushes queued in one control period (" + std::to_string(pushes_overflowed) +
                 " so far)");
    }
  }

  bool Apply(const CommandMail& c) {
    if (!c.finite || !sim_.SetJointTorques(c.tau, kNumJoints)) {
      ++commands_rejected_;
      if (commands_rejected_ <= 5) {
        Status(mbc::lcmt_text_status::LEVEL_ERROR, kCodeCommandRejected,
               "command seq " + std::to_string(c.seq) + " rejected: non-finite torque");
      }
      return false;
    }
    return true;
  }

  void SetZeroTorque() {
    const double zero[kNumJoints] = {};
    sim_.SetJointTorques(zero, kNumJoints);
  }

  // Publish state k, wait for the command answering it, integrate one period.
  int RunLockstep(double duration) {
    int64_t version = 0;
    for (int64_t k = 0; !g_stop; ++k) {
      Publish(k);
      if (sim_.time() >= duration - 1e-9) return 0;
      HandlePushes();
      const auto wait_start = std::chrono::steady_clock::now();
      bool answered = false;
      while (!g_stop && !answered) {
        const double waited =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - wait_start).count();
        if (waited >= opt_.command_timeout) break;
        CommandMail c;
        // Short slices so that a signal ends the wait promptly.
        const double slice = std::min(opt_.command_timeout - waited, 0.05);
        if (!mailbox_.WaitNewer(version, slice, &c, &version)) continue;
        ReportRejections();
        if (!c.valid || c.run_id != opt_.run_id) continue;
        if (c.seq < k) {
          ++commands_late_;
          continue;
        }
        if (Apply(c)) answered = true;  // the mailbox refuses seq > k
      }
      if (g_stop) return 0;
      if (!answered) {
        exit_reason_ = "command_timeout";
        Status(mbc::lcmt_text_status::LEVEL_ERROR, kCodeCommandTimeout,
               "no valid command answering state seq " + std::to_string(k) + " (run_id " +
                   std::to_string(opt_.run_id) + ") within " +
                   std::to_string(opt_.command_timeout) + " s on MBC_COMMAND; stopping");
        return 3;
      }
      if (!Step()) return 4;
    }
    return 0;
  }

  bool Step() {
    if (sim_.Step()) return true;
    exit_reason_ = "integration_failed";
    Status(mbc::lcmt_text_status::LEVEL_ERROR, kCodeIntegrationFailed,
           "integration failed at t=" + std::to_string(sim_.time()) +
               " s (step size below its minimum: diverging state?); stopping");
    return false;
  }

  // Step against the wall clock; hold the last command for at most hold_time.
  int RunRealtime(double duration) {
    const double period = sim_.control_period();
    timespec next;
    clock_gettime(CLOCK_MONOTONIC, &next);
    int64_t version = 0;
    double last_command_wall = -1.0;
    double last_command_state_time = -1.0;
    bool said_silent = false, said_expired = false;
    const auto start = std::chrono::steady_clock::now();
    auto wall = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    for (int64_t k = 0; !g_stop; ++k) {
      Publish(k);
      if (sim_.time() >= duration - 1e-9) return 0;
      HandlePushes();
      // Sleep to this period's deadline, then take the newest command.
      next.tv_nsec += static_cast<long>(std::llround(period * 1e9));
      while (next.tv_nsec >= 1000000000L) {
        next.tv_nsec -= 1000000000L;
        ++next.tv_sec;
      }
      timespec now;
      clock_gettime(CLOCK_MONOTONIC, &now);
      if (now.tv_sec > next.tv_sec || (now.tv_sec == next.tv_sec && now.tv_nsec > next.tv_nsec)) {
        ++overruns_;  // this period's work took longer than the period
      }
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR && !g_stop) {
      }
      CommandMail c;
      int64_t v = 0;
      mailbox_.Latest(&c, &v);
      ReportRejections();
      if (v > version && c.valid && c.run_id == opt_.run_id) {
        version = v;
        if (c.seq < k) ++commands_late_;
        if (Apply(c)) {
          last_command_wall = wall();
          last_command_state_time = static_cast<double>(c.seq) * period;
          said_expired = false;
        }
      }
      if (last_command_wall < 0.0) {
        SetZeroTorque();
        if (!said_silent) {
          said_silent = true;
          Status(mbc::lcmt_text_status::LEVEL_WARNING, kCodeNoCommand,
                 "no command yet on MBC_COMMAND: holding zero torque (joint damping only)");
        }
        if (wall() > opt_.command_timeout) {
          exit_reason_ = "command_timeout";
          Status(mbc::lcmt_text_status::LEVEL_ERROR, kCodeCommandTimeout,
                 "controller silent for " + std::to_string(opt_.command_timeout) + " s; stopping");
          return 3;
        }
      } else {
        // The age of the applied command is that of the state it answers.
        const double age = sim_.time() - last_command_state_time;
        if (age > opt_.hold_time + 1e-12) {
          SetZeroTorque();
          ++hold_expired_steps_;
          if (!said_expired) {
            said_expired = true;
            Status(mbc::lcmt_text_status::LEVEL_WARNING, kCodeHoldExpired,
                   "last command older than the hold time: zero torque (joint damping only)");
          }
        } else {
          max_command_age_ = std::max(max_command_age_, age);
        }
        if (wall() - last_command_wall > opt_.command_timeout) {
          exit_reason_ = "command_timeout";
          Status(mbc::lcmt_text_status::LEVEL_ERROR, kCodeCommandTimeout,
                 "controller silent for " + std::to_string(opt_.command_timeout) + " s; stopping");
          return 3;
        }
      }
      if (!Step()) return 4;
    }
    return 0;
  }

  int Run() {
    if (!lcm_.good()) {
      std::cerr << "mbc-sim: cannot open LCM with URL '" << opt_.lcm_url << "'\n";
      return 2;
    }
    mailbox_.set_run_id(opt_.run_id);
    mailbox_.set_effort_limits(sim_.effort_limits());
    lcm_.subscribe(opt_.command_channel, &Mailbox::OnCommand, &mailbox_);
    lcm_.subscribe(mbc::bus::kPushChannel, &Mailbox::OnPush, &mailbox_);
    std::atomic<bool> receiving{true};
    std::thread receiver([&] {
      while (receiving) lcm_.handleTimeout(20);
    });
    const double duration = opt_.duration > 0.0 ? opt_.duration : scenario_.duration_s;
    const bool lockstep = opt_.clock.empty() ? scenario_.clock == mbc::ClockMode::kLockstep
                                             : opt_.clock == "lockstep";
    Status(mbc::lcmt_text_status::LEVEL_INFO, kCodeStarted,
           "scenario " + scenario_.name + ", run_id " + std::to_string(opt_.run_id) + ", " +
               (lockstep ? "lockstep" : "realtime") + ", period " +
               std::to_string(sim_.control_period()) + " s, duration " + std::to_string(duration) +
               " s, integrator " + sim_.integrator_name());
    const auto t0 = std::chrono::steady_clock::now();
    int rc = lockstep ? RunLockstep(duration) : RunRealtime(duration);
    wall_time_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (g_stop) exit_reason_ = "signal";
    receiving = false;
    mailbox_.Wake();
    receiver.join();
    ReportRejections();
    Finish();
    return rc;
  }

  void Finish() {
    nlohmann::json j;
    j["scenario"] = scenario_.name;
    j["run_id"] = opt_.run_id;
    j["exit_reason"] = exit_reason_;
    j["sim_time_s"] = sim_.time();
    j["wall_time_s"] = wall_time_;
    j["realtime_factor"] = wall_time_ > 0 ? sim_.time() / wall_time_ : 0.0;
    j["steps"] = sim_.steps();
    j["other_contact"] = other_contact_seen_;
    j["other_contact_link"] = other_contact_seen_ ? nlohmann::json(other_contact_link_) : nullptr;
    j["other_contact_time_s"] = other_contact_seen_ ? nlohmann::json(other_contact_time_) : nullptr;
    j["min_trunk_height_ratio"] = min_trunk_ratio_;
    j["initial_trunk_height_m"] = sim_.initial_trunk_height();
    j["commands_received"] = mailbox_.received();
    j["commands_rejected"] = commands_rejected_;
    nlohmann::json by = nlohmann::json::object();
    for (int i = 0; i < kNumCommandRejections; ++i) {
      by[mbc::sim::name(static_cast<CommandRejection>(i))] = rejections_seen_[i];
    }
    j["commands_rejected_by"] = by;
    j["pushes_undecodable"] = pushes_undecodable_;
    j["pushes_overflowed"] = pushes_overflowed_;
    j["commands_other_run"] = mailbox_.commands_other_run();
    j["commands_late"] = commands_late_;
    j["hold_expired_steps"] = hold_expired_steps_;
    j["max_command_age_s"] = max_command_age_;
    j["realtime_overruns"] = overruns_;
    j["scenario_pushes"] = scenario_.pushes.size();
    j["pushes_accepted"] = pushes_accepted_;
    j["pushes_rejected"] = pushes_rejected_;
    j["integrator"] = sim_.integrator_name();
    const std::string text = j.dump();
    if (opt_.summary.empty()) {
      std::cout << text << std::endl;
    } else {
      std::ofstream out(opt_.summary);
      out << text << "\n";
    }
    char line[256];
    std::snprintf(line, sizeof(line),
                  "%s after %.3f s sim (%ld steps, %.1fx real time), other contact %s, min trunk "
                  "height %.2f, commands rejected %ld late %ld",
                  exit_reason_.c_str(), sim_.time(), sim_.steps(),
                  wall_time_ > 0 ? sim_.time() / wall_time_ : 0.0,
                  other_contact_seen_ ? other_contact_link_.c_str() : "none", min_trunk_ratio_,
                  static_cast<long>(commands_rejected_), static_cast<long>(commands_late_));
    Status(mbc::lcmt_text_status::LEVEL_INFO, kCodeFinished, line);
  }

  Mailbox mailbox_;

 private:
  const Options& opt_;
  const mbc::Scenario& scenario_;
  mbc::sim::Simulator& sim_;
  lcm::LCM& lcm_;
  mbc::sim::RobotState state_;
  mbc::sim::SimTruth truth_;
  mbc::lcmt_robot_state state_msg_;
  mbc::lcmt_sim_truth truth_msg_;
  std::string exit_reason_ = "completed";
  double wall_time_ = 0.0;
  double min_trunk_ratio_ = 1e9;
  bool other_contact_seen_ = false;
  double other_contact_time_ = 0.0;
  std::string other_contact_link_;
  int64_t commands_rejected_ = 0;
  std::array<int64_t, kNumCommandRejections> rejections_seen_{};
  int64_t pushes_undecodable_ = 0;
  int64_t pushes_overflowed_ = 0;
  uint8_t state_buffer_[1024] = {};
  int64_t commands_late_ = 0;
  int64_t hold_expired_steps_ = 0;
  double max_command_age_ = 0.0;  // realtime: oldest command applied, by the age of its state [s]
  int64_t overruns_ = 0;
  int64_t pushes_accepted_ = 0;
  int64_t pushes_rejected_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  CLI::App app{
      "mbc-sim: Simbody simulator of the mbc biped (publishes MBC_STATE, "
      "MBC_SIM_TRUTH; applies MBC_COMMAND; takes MBC_PUSH)"};
  app.add_option("scenario", opt.scenario, "scenario YAML file")->required();
  app.add_option("--clock", opt.clock, "override the scenario clock")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--lcm-url", opt.lcm_url, "LCM URL (default: $LCM_DEFAULT_URL, else the mbc bus)");
  app.add_option("--command-channel", opt.command_channel,
                 "channel to take commands from (MBC_COMMAND_FAULTED behind `mbc faults`)")
      ->capture_default_str();
  app.add_option("--run-id", opt.run_id, "run id stamped on every message (default: random)");
  app.add_option("--duration", opt.duration, "override the scenario duration [s]");
  app.add_option("--command-timeout", opt.command_timeout,
                 "stop when the controller is silent this long [s]")
      ->default_val(5.0)
      ->check(CLI::PositiveNumber);
  app.add_option("--hold-time", opt.hold_time,
                 "realtime: longest a command is held (by the age of the state it answers) "
                 "before zero torque, i.e. joint damping only [s]")
      ->default_val(0.02)
      ->check(CLI::NonNegativeNumber);
  app.add_option("--summary", opt.summary, "write the final JSON summary here instead of stdout");
  app.add_option("--integrator", opt.integrator, "rk3 | rk-merson | semi-explicit-euler2 | cpodes")
      ->default_val("rk3");
  app.add_option("--accuracy", opt.accuracy, "integrator accuracy")->default_val(1e-3);
  app.add_flag("--visualize", opt.visualize, "open Simbody's visualizer");
  CLI11_PARSE(app, argc, argv);

  mbc::Scenario scenario;
  try {
    scenario = mbc::LoadScenario(opt.scenario);
  } catch (const std::exception& e) {
    std::cerr << "mbc-sim: " << e.what() << "\n";
    return 2;
  }
  if (opt.run_id == 0) {
    std::random_device rd;
    opt.run_id =
        static_cast<int64_t>((static_cast<uint64_t>(rd()) << 20) ^ rd()) & 0x7fffffffffffLL;
    if (opt.run_id == 0) opt.run_id = 1;
  }
  if (opt.lcm_url.empty()) opt.lcm_url = mbc::bus::DefaultLcmUrl();
  if (mbc::bus::IsMulticastUrl(opt.lcm_url) && !mbc::bus::IsLoopbackOnlyNetwork() &&
      std::getenv("MBC_ALLOW_HOST_NETWORK") == nullptr) {
    std::cerr << "mbc-sim: refusing to open multicast sockets in a network namespace with "
                 "non-loopback interfaces (IGMP reports would leave the host). Run it through "
                 "`mbc run`, inside `unshare -rn`, or set MBC_ALLOW_HOST_NETWORK=1 on a network of "
                 "your own.\n";
    return 2;
  }
  mbc::sim::SimConfig config = mbc::sim::ConfigFromScenario(scenario);
  config.visualize = opt.visualize;
  config.accuracy = opt.accuracy;
  if (!mbc::sim::ParseIntegratorKind(opt.integrator, &config.integrator)) {
    std::cerr << "mbc-sim: --integrator: " << opt.integrator << ": unknown integrator\n";
    return 2;
  }
  std::unique_ptr<mbc::sim::Simulator> sim;
  try {
    sim = std::make_unique<mbc::sim::Simulator>(config);
    for (std::size_t i = 0; i < scenario.pushes.size(); ++i) {
      const mbc::PushSpec& ps = scenario.pushes[i];
      std::string why;
      if (!sim->SchedulePushOnLink(mbc::sim::LinkPushFromSpec(ps), &why)) {
        throw std::runtime_error(opt.scenario + ": pushes[" + std::to_string(i) +
                                 "].body: " + ps.body + ": " + why);
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "mbc-sim: " << e.what() << "\n";
    return 2;
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  lcm::LCM lcm(opt.lcm_url);
  SimProcess process(opt, scenario, sim.get(), &lcm);
  return process.Run();
}
