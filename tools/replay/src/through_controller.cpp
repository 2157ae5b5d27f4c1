#include "mbc/replay/through_controller.h"

#include <climits>
#include <cstring>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>

#include <lcm/lcm-cpp.hpp>

#include "mbc/bus/channels.h"
#include "mbc/bus/inbox.h"
#include "mbc/bus/seal.h"
#include "mbc/controller/balance_controller.h"
#include "mbc/controller_service/events.h"
#include "mbc/controller_service/state_check.h"
#include "mbc/inspect/inspect.h"
#include "mbc/lcmt_joint_command.hpp"
#include "mbc/lcmt_robot_state.hpp"
#include "mbc/lcmt_text_status.hpp"
#include "mbc/replay/replay.h"

namespace mbc::replay {
namespace {

struct LoggedCommand {
  std::int8_t mode = 0;
  JointVector tau = JointVector::Zero();
};

/// Bit for bit: -0.0 differs from 0.0 and NaNs compare by their payload, as
/// the command-stream hash sees them.
bool BitwiseEqual(const JointVector& a, const JointVector& b) {
  for (int i = 0; i < kNumJoints; ++i) {
    std::uint64_t x = 0, y = 0;
    std::memcpy(&x, &a(i), sizeof(x));
    std::memcpy(&y, &b(i), sizeof(y));
    if (x != y) return false;
  }
  return true;
}

}  // namespace

ControllerReplayResult ReplayThroughController(const RobotModel& model, const BalanceParams& params,
                                               const std::array<double, kNumFeet>& friction,
                                               const std::string& log_path) {
  // Pass 1: the logged commands by (run id, seq), and the states after
  // which the controller left its safe mode, by (run id, utime).
  std::map<std::pair<std::int64_t, std::int64_t>, LoggedCommand> commands;
  std::set<std::pair<std::int64_t, std::int64_t>> safe_mode_leaves;
  CheckLcmLog(log_path);
  {
    lcm::LogFile log(log_path, "r");
    if (!log.good()) throw LogError(log_path + ": cannot open as an LCM log");
    lcmt_joint_command c{};
    lcmt_text_status text;
    for (const lcm::LogEvent* ev = log.readNextEvent(); ev != nullptr; ev = log.readNextEvent()) {
      if (ev->channel == bus::kControllerEventsChannel &&
          bus::DecodeExact(ev->data, static_cast<std::size_t>(ev->datalen), &text) &&
          text.source == "mbc-controller" && text.code == kEventSafeModeLeave) {
        safe_mode_leaves.insert({text.run_id, text.utime});
      }
      if (ev->channel != bus::kCommandChannel) continue;
      if (!bus::DecodeExact(ev->data, static_cast<std::size_t>(ev->datalen), &c)) continue;
      // The first answer to a state counts (a later damping command may repeat its seq).
      const auto [it, inserted] = commands.try_emplace({c.run_id, c.seq});
      if (!inserted) continue;
      LoggedCommand& lc = it->second;
      lc.mode = c.mode;
      for (int i = 0; i < kNumJoints; ++i) lc.tau(i) = c.tau[i];
    }
  }

  // Pass 2: the states through one workspace, in log order.
  ControllerReplayResult r;
  lcm::LogFile log(log_path, "r");
  if (!log.good()) throw LogError(log_path + ": cannot open as an LCM log");
  auto ws = std::make_unique<BalanceWorkspace>(model, params);
  BalanceInput input;
  input.friction = friction;
  JointVector tau = JointVector::Zero();
  StateAcceptor acceptor(model, 0);
  bool first = true;
  std::int64_t first_us = 0;
  lcmt_robot_state s{};
  for (const lcm::LogEvent* ev = log.readNextEvent(); ev != nullptr; ev = log.readNextEvent()) {
    if (first) {
      first_us = ev->timestamp;
      first = false;
    }
    if (ev->channel != bus::kStateChannel) continue;
    if (!bus::DecodeExact(ev->data, static_cast<std::size_t>(ev->datalen), &s)) continue;
    // mbc-controller's acceptance rules (ControllerService::HandleState and Accept).
    const std::int64_t last_seq = acceptor.last_seq();
    StateRejection why{};
    const char* reason = nullptr;
    if (!bus::SealIntact(ev->data, static_cast<std::size_t>(ev->datalen)) ||
        !acceptor.Accept(s, &input, &why, &reason)) {
      ++r.rejected;
      continue;
    }
    if (last_seq >= 0 && s.seq > last_seq + 1) {
      r.incomplete = true;
      r.last_complete_seq = last_seq;
      r.missing_states = s.seq - last_seq - 1;
      return r;
    }

    const auto cmd = commands.find({s.run_id, s.seq});
    if (cmd != commands.end() && cmd->second.mode != lcmt_joint_command::MODE_BALANCE) {
      ++r.not_balance;
      continue;
    }
    if (safe_mode_leaves.count({s.run_id, s.utime}) != 0) {
      ws->integrator_valid = false;  // as mbc-controller does when it leaves the safe mode
      ++r.safe_mode_resumes;
    }
    ComputeBalanceTorques(model, params, input, ws.get(), &tau);
    ++r.states;
    if (cmd == commands.end()) {
      ++r.unanswered;
      continue;
    }
    ++r.compared;
    if (!BitwiseEqual(tau, cmd->second.tau)) {
      r.diverged = true;
      r.divergent_seq = s.seq;
      r.log_time_s = static_cast<double>(ev->timestamp - first_us) * 1e-6;
      r.computed = tau;
      r.logged = cmd->second.tau;
      r.report = inspect::WorkspaceReport(*ws, tau);
      r.report["seq"] = s.seq;
      r.report["state"] = {{"q", std::vector<double>(s.q, s.q + kNq)},
                           {"v", std::vector<double>(s.v, s.v + kNv)},
                           {"foot_contact", {s.foot_contact[0] != 0, s.foot_contact[1] != 0}}};
      r.report["tau_logged"] = std::vector<double>(r.logged.data(), r.logged.data() + kNumJoints);
      return r;
    }
  }
  return r;
}

}  // namespace mbc::replay
