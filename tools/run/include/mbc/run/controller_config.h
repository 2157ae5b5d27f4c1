#pragma once

#include <array>
#include <string>
#include <vector>

#include "mbc/simulator/scenario.h"

namespace mbc::run {

/// One term of a plate's known translation, as the estimator takes it
/// (mbc-controller --support-motion, docs/estimation.md "Moving supports"):
/// amplitude_m * sin(2 pi t / period_s + phase_deg) along axis_W, world axes.
struct SupportTerm {
  int foot = 0;  ///< 0 left, 1 right
  std::array<double, 3> axis_W{1.0, 0.0, 0.0};
  double amplitude_m = 0.0;
  double period_s = 1.0;
  double phase_deg = 0.0;
};

/// What mbc-controller is told about a scenario (`mbc run` starts it so, and
/// `mbc replay --through-controller --scenario` rebuilds the same controller).
struct ControllerConfig {
  std::string params_path;  ///< the parameters file, resolved (ScenarioRelativePath)
  std::string strategy;     ///< the scenario's controller.strategy (a name or a number)
  ControllerMode mode = ControllerMode::kBalance;
  std::array<double, 2> friction{0.8, 0.8};  ///< friction under the left and right foot [-]
  std::string state = "true";                ///< the scenario's controller.state
  std::string robot_path;  ///< the scenario's `robot`, resolved; "" = the default robot
  /// The translation terms of each plate that moves without turning (a
  /// turning plate is not described to the estimator); used with `state`
  /// estimated only.
  std::vector<SupportTerm> support;
  /// Each plate's surface normal, world axes, and whether it is described to
  /// the estimator: a plate that does not turn (still, or translating), as
  /// the friction is a fact of the scenario the controller is told.
  std::array<std::array<double, 3>, 2> support_normal{};
  std::array<bool, 2> support_described{false, false};
};

/// The controller's configuration for scenario `sc`, read from `scenario_path`.
ControllerConfig ControllerConfigOf(const Scenario& sc, const std::string& scenario_path);

/// mbc-controller's arguments for `c`: --params, --strategy, --friction L,R
/// (each by ExactDouble, so that the controller reads back the very doubles
/// of the scenario), --mode unless it is balance, --state unless it is true,
/// --robot when the scenario names one, --support-motion for each support
/// term and --support-normal for each plate when the state is estimated on
/// moving plates.
std::vector<std::string> ControllerArgs(const ControllerConfig& c);

/// x as text that reads back as x by strtod and by strtold then rounded to
/// double (as CLI11 reads options): the shortest such text, else "%.17g".
std::string ExactDouble(double x);

}  // namespace mbc::run
