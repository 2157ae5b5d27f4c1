#pragma once

#include <nlohmann/json.hpp>

#include "mbc/controller/robot_model.h"

namespace mbc::inspect {

/// `mbc inspect model` (DESIGN.md contract): mass, nq, nv, joint names in
/// model order, and per foot its ankle frame, sole frame and sole size.
nlohmann::json ModelReport(const RobotModel& model);

}  // namespace mbc::inspect
