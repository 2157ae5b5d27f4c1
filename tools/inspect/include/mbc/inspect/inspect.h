#pragma once

#include <array>
#include <optional>
#include <stdexcept>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "mbc/controller/balance_controller.h"
#include "mbc/controller/balance_params.h"
#include "mbc/controller/robot_model.h"

namespace mbc::inspect {

/// A bad state file; what() names the file, the key and the value.
class StateFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The state file of `mbc inspect dynamics|tick` (DESIGN.md contract).
struct InspectState {
  Eigen::Matrix<double, kNq, 1> q;
  Eigen::Matrix<double, kNv, 1> v;
  std::string stance = "double";  ///< double | left | right
  std::array<double, kNumFeet> friction{0.8, 0.8};
  std::optional<Eigen::Matrix<double, kNv, 1>> qdd;
  std::array<Eigen::Matrix<double, 6, 1>, kNumFeet>
      wrenches;  ///< (torque about ankle, force), world
};

/// Parses and checks a state file: sizes, finiteness, a unit-norm-able
/// quaternion, known keys only. Throws StateFileError.
InspectState LoadInspectState(const std::string& path);

/// `mbc inspect model` (DESIGN.md contract): mass, nq, nv, joint names in
/// model order, and per foot its ankle frame, sole frame and sole size.
nlohmann::json ModelReport(const RobotModel& model);

/// `mbc inspect dynamics` (DESIGN.md contract): mass, CoM and its velocity,
/// h, A, Adot_v, per foot the ankle pose, J and Jdot_v, and tau when the
/// state has qdd.
nlohmann::json DynamicsReport(const RobotModel& model, const InspectState& state);

/// `mbc inspect tick` (DESIGN.md contract): every intermediate of one
/// controller tick on the state, with the state itself as the reference.
nlohmann::json TickReport(const RobotModel& model, const BalanceParams& params,
                          const InspectState& state);

/// The intermediates of the last tick held in a workspace (the fields of
/// TickReport), with tau the tick's output. For a workspace that has run
/// many ticks, e.g. in `mbc replay --through-controller`.
nlohmann::json WorkspaceReport(const BalanceWorkspace& ws, const JointVector& tau);

}  // namespace mbc::inspect
