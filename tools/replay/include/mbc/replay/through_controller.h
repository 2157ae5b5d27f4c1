#pragma once

#include <array>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "mbc/controller/balance_params.h"
#include "mbc/controller/dynamics.h"
#include "mbc/controller/robot_model.h"

namespace mbc::replay {

/// Outcome of feeding a log's states through the controller library.
struct ControllerReplayResult {
  /// MBC_STATE messages fed to the controller.
  std::int64_t states = 0;
  /// Commands compared bit for bit (all identical until a divergence).
  std::int64_t compared = 0;
  /// States answered in another mode (damping, zero torque): not fed.
  std::int64_t not_balance = 0;
  /// States fed without a logged command of the same seq.
  std::int64_t unanswered = 0;
  /// States the controller would reject (other run, order, invalid).
  std::int64_t rejected = 0;
  /// States on which the controller left its safe mode (integrator reset).
  std::int64_t safe_mode_resumes = 0;
  /// The log misses states: the replay stopped before them.
  bool incomplete = false;
  /// With incomplete: the last state before the hole, and how many are missing.
  std::int64_t last_complete_seq = -1;
  std::int64_t missing_states = 0;
  bool diverged = false;
  std::int64_t divergent_seq = -1;
  double log_time_s = 0;                       ///< the diverging state's log time [s]
  JointVector computed = JointVector::Zero();  ///< our torques at the divergence [N m]
  JointVector logged = JointVector::Zero();    ///< the logged command's torques [N m]
  nlohmann::json report;                       ///< WorkspaceReport of the tick at the divergence

  bool identical() const { return !diverged && !incomplete && compared > 0; }
};

/// Feeds every MBC_STATE of the log, in order, through one fresh
/// BalanceWorkspace, exactly as mbc-controller does in the sim clock
/// (lockstep): the same acceptance rules (first run id, increasing seq and
/// time, valid input), the contact flags of the state, the given friction.
/// Compares each computed torque vector with the logged MBC_COMMAND of the
/// same seq bit for bit and stops at the first difference. A hole in the
/// states' seq (the logger lost messages) also stops it, as incomplete: the
/// controller ticked on states the replay does not have. States answered
/// in a mode other than balance are skipped (the controller did not tick the
/// balance workspace on them). Where the log's MBC_CONTROLLER_EVENTS say the
/// controller left its damping safe mode (a lockstep simulator silent for
/// longer than the stale period, e.g. on a loaded machine), the replay
/// resets the integrator of Eq. (17) before that state's tick, as the
/// controller did. Throws LogError (replay.h) when the log cannot be read
/// or is not an LCM log.
ControllerReplayResult ReplayThroughController(const RobotModel& model, const BalanceParams& params,
                                               const std::array<double, kNumFeet>& friction,
                                               const std::string& log_path);

}  // namespace mbc::replay
