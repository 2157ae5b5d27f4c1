#pragma once

#include <array>
#include <string>
#include <vector>

#include "mbc/simulator/scenario.h"

namespace mbc::run {

/// What mbc-controller is told about a scenario (`mbc run` starts it so, and
/// `mbc replay --through-controller --scenario` rebuilds the same controller).
struct ControllerConfig {
  std::string params_path;  ///< the parameters file, resolved (ScenarioRelativePath)
  std::string strategy;     ///< the scenario's controller.strategy (a name or a number)
  ControllerMode mode = ControllerMode::kBalance;
  std::array<double, 2> friction{0.8, 0.8};  ///< friction under the left and right foot [-]
  std::string state = "true";                ///< the scenario's controller.state
  std::string robot_path;  ///< the scenario's `robot`, resolved; "" = the default robot
};

/// The controller's configuration for scenario `sc`, read from `scenario_path`.
ControllerConfig ControllerConfigOf(const Scenario& sc, const std::string& scenario_path);

/// mbc-controller's arguments for `c`: --params, --strategy, --friction L,R
/// (each by ExactDouble, so that the controller reads back the very doubles
/// of the scenario), --mode unless it is balance, --state unless it is true,
/// --robot when the scenario names one.
std::vector<std::string> ControllerArgs(const ControllerConfig& c);

/// x as text that reads back as x by strtod and by strtold then rounded to
/// double (as CLI11 reads options): the shortest such text, else "%.17g".
std::string ExactDouble(double x);

}  // namespace mbc::run
