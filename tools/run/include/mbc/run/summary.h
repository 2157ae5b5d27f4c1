#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mbc/controller/robot_model.h"

namespace mbc::run {

/// What the launcher knows about a run besides its log.
struct RunFacts {
  std::string scenario;                           ///< scenario name
  std::int64_t run_id = 0;                        ///< only messages of this run count; 0 = all
  double duration_s = 0;                          ///< scenario duration [s]
  double control_period_s = 0.001;                ///< [s]
  double wall_time_s = 0;                         ///< [s]
  std::vector<std::pair<double, double>> pushes;  ///< (start, end) of each push [s]
  nlohmann::json sim_summary = nlohmann::json::object();  ///< mbc-sim's --summary file
  nlohmann::json controller_summary =
      nlohmann::json::object();                              ///< mbc-controller's --summary file
  nlohmann::json faults_summary = nlohmann::json::object();  ///< mbc faults' --summary file
  std::string process_failure;  ///< set when a process died: the reason
  /// Each restart of the controller: why it died and the simulation time then.
  std::vector<std::pair<std::string, double>> controller_restarts;
};

/// The summary.json contract (DESIGN.md) computed from an LCM log of a run:
/// survival (no link but the soles touched anything, trunk above 70 % of its
/// initial height, ran to the end), CoM error, CoP margin, foot slip, tick
/// times, deadline misses, late commands, and per push the time the CoM error
/// took to return below 1 cm for good. The CoM error is graded on the
/// simulator's truth: the horizontal distance of MBC_SIM_TRUTH's CoM from the
/// controller's desired CoM (its status's com_desired) for the same state.
/// Throws std::runtime_error when the log cannot be read.
nlohmann::json SummarizeLog(const RobotModel& model, const std::string& log_path,
                            const RunFacts& facts);

}  // namespace mbc::run
