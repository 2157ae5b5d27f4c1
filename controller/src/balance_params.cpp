#include "mbc/controller/balance_params.h"

#include <array>
#include <cstdlib>
#include <filesystem>
#include <system_error>
#include <utility>
#include <vector>

#include "mbc/yaml/reader.h"

namespace mbc {
namespace {

using yaml::Range;

constexpr double kInf = 1e12;

Eigen::Vector3d Vector3(const yaml::Value& v, const Range& range) {
  const std::array<double, 3> a = v.Vector<3>(range);
  return Eigen::Vector3d(a[0], a[1], a[2]);
}

// Each Read* sets the fields whose keys its mapping gives; `null` clears an
// optional field.
void ReadMomentum(const yaml::Map& m, BalanceParams* p) {
  if (m.Has("gamma11")) p->gamma11 = Vector3(m.Required("gamma11"), Range::Closed(0, kInf));
  if (m.Has("gamma12")) p->gamma12 = Vector3(m.Required("gamma12"), Range::Closed(0, kInf));
  if (m.Has("gamma21")) p->gamma21 = Vector3(m.Required("gamma21"), Range::Closed(0, kInf));
  if (m.Has("support_velocity_cutoff_hz")) {
    p->support_velocity_cutoff_hz =
        m.Required("support_velocity_cutoff_hz").Number(Range::Closed(0.01, 1000));
  }
  if (m.Has("reference")) {
    p->com_reference = m.Required("reference")
                           .Choice<ComReference>({{"sole_midpoint", ComReference::kSoleMidpoint},
                                                  {"lipm", ComReference::kSupportLipm}});
  }
  if (m.Has("support_acceleration_cutoff_hz")) {
    p->support_acceleration_cutoff_hz =
        m.Required("support_acceleration_cutoff_hz").Number(Range::Closed(0.01, 1000));
  }
  if (const yaml::Value v = m.Optional("com_height_m"); v.present()) {
    p->com_height_m.reset();
    if (!v.null()) p->com_height_m = v.Number(Range::Closed(0.1, 3.0));
  }
}

void ReadForces(const yaml::Map& m, BalanceParams* p) {
  if (m.Has("w")) p->force_w = m.Required("w").Number(Range::Closed(0, kInf));
  if (const yaml::Value v = m.Optional("w_yaw"); v.present()) {
    p->force_w_yaw.reset();
    if (!v.null()) p->force_w_yaw = v.Number(Range::Closed(0, kInf));
  }
  if (m.Has("epsilon")) p->force_epsilon = m.Required("epsilon").Number(Range::Closed(0, kInf));
  if (m.Has("nnls_max_iterations")) {
    p->nnls_max_iterations =
        static_cast<int>(m.Required("nnls_max_iterations").Integer(Range::Closed(1, 10000)));
  }
  if (m.Has("regularize")) {
    p->force_regularization =
        m.Required("regularize")
            .Choice<ForceRegularization>(
                {{"rho", ForceRegularization::kRho}, {"force", ForceRegularization::kForce}});
  }
}

void ReadCop(const yaml::Map& m, BalanceParams* p) {
  if (m.Has("epsilon")) p->cop_epsilon = m.Required("epsilon").Number(Range::Closed(0, kInf));
  if (m.Has("margin_m")) p->cop_margin_m = m.Required("margin_m").Number(Range::Closed(0, 0.05));
  if (m.Has("torsion_radius_m")) {
    p->torsion_radius_m = m.Required("torsion_radius_m").Number(Range::Closed(1e-4, 1.0));
  }
  if (m.Has("solver")) {
    p->cop_solver = m.Required("solver").Choice<CopSolver>(
        {{"ceres", CopSolver::kCeres}, {"active_set", CopSolver::kActiveSet}});
  }
}

void ReadJointAccelerations(const yaml::Map& m, BalanceParams* p) {
  if (m.Has("w")) p->accel_w = m.Required("w").Number(Range::Closed(0, 1));
  if (m.Has("foot_kp")) p->foot_kp = m.Required("foot_kp").Number(Range::Closed(0, kInf));
  if (m.Has("foot_kd")) p->foot_kd = m.Required("foot_kd").Number(Range::Closed(0, kInf));
  if (m.Has("foot_reference")) {
    p->foot_reference =
        m.Required("foot_reference")
            .Choice<FootReference>({{"fixed", FootReference::kFixed},
                                    {"follow_support", FootReference::kFollowSupport}});
  }
  if (m.Has("posture_kp")) p->posture_kp = m.Required("posture_kp").Number(Range::Closed(0, kInf));
  if (m.Has("posture_kd")) p->posture_kd = m.Required("posture_kd").Number(Range::Closed(0, kInf));
}

void ReadTorques(const yaml::Map& m, BalanceParams* p) {
  if (m.Has("gamma_p")) p->gamma_p = m.Required("gamma_p").Number(Range::Closed(0, kInf));
  if (m.Has("gamma_d")) p->gamma_d = m.Required("gamma_d").Number(Range::Closed(0, kInf));
  if (m.Has("tracking_limit_rad")) {
    p->tracking_limit_rad = m.Required("tracking_limit_rad").Number(Range::Closed(0, 3.2));
  }
}

void ReadContact(const yaml::Map& m, BalanceParams* p) {
  if (m.Has("debounce_s")) {
    p->contact_debounce_s = m.Required("debounce_s").Number(Range::Closed(0, 0.5));
  }
}

void ReadSafety(const yaml::Map& m, BalanceParams* p) {
  if (m.Has("stale_period_s")) {
    p->stale_period_s = m.Required("stale_period_s").Number(Range::Closed(1e-4, 10));
  }
  if (m.Has("damping_nms_per_rad")) {
    p->safe_damping = m.Required("damping_nms_per_rad").Number(Range::Closed(0, 1000));
  }
  if (m.Has("hold_stiffness_nm_per_rad")) {
    p->hold_kp = m.Required("hold_stiffness_nm_per_rad").Number(Range::Closed(0, 1e5));
  }
  if (m.Has("hold_damping_nms_per_rad")) {
    p->hold_kd = m.Required("hold_damping_nms_per_rad").Number(Range::Closed(0, 1000));
  }
  if (m.Has("hold_ankle_damping_nms_per_rad")) {
    p->hold_ankle_kd = m.Required("hold_ankle_damping_nms_per_rad").Number(Range::Closed(0, 1000));
  }
}

BalanceParams Load(const std::string& path, int depth);

/// `extends: FILE` (relative to this file's directory) starts from that
/// file's parameters instead of the built-in defaults, so that a variant
/// names only the keys it changes.
BalanceParams Read(const std::string& path, const yaml::Value& root, int depth) {
  if (root.null()) return BalanceParams{};
  const yaml::Map top =
      root.Mapping({"extends", "control_period_s", "default_friction", "strategy", "momentum",
                    "forces", "cop", "joint_accelerations", "torques", "contact", "safety"});
  BalanceParams p;
  if (const yaml::Value v = top.Optional("extends"); v.present()) {
    if (depth >= 4) v.Fail("extends nests more than 4 files deep");
    const std::string name = v.String();
    const std::string::size_type slash = path.find_last_of('/');
    const std::string base =
        !name.empty() && name[0] == '/'
            ? name
            : (slash == std::string::npos ? name : path.substr(0, slash + 1) + name);
    // A device or a pipe (/dev/zero, /dev/stdin) would be read without end.
    std::error_code ec;
    if (!std::filesystem::is_regular_file(base, ec)) v.Fail("not a readable regular file");
    p = Load(base, depth + 1);
  }
  if (top.Has("control_period_s")) {
    p.control_period_s = top.Required("control_period_s").Number(Range::Closed(1e-5, 0.1));
  }
  if (top.Has("default_friction")) {
    p.default_friction = top.Required("default_friction").Number(Range::Closed(0, 10));
  }
  if (top.Has("strategy")) p.strategy = top.Required("strategy").Number(Range::Closed(0, 1));
  if (const yaml::Value v = top.Optional("momentum"); v.present()) {
    ReadMomentum(v.Mapping({"gamma11", "gamma12", "gamma21", "support_velocity_cutoff_hz",
                            "reference", "support_acceleration_cutoff_hz", "com_height_m"}),
                 &p);
  }
  if (const yaml::Value v = top.Optional("forces"); v.present()) {
    ReadForces(v.Mapping({"w", "w_yaw", "epsilon", "nnls_max_iterations", "regularize"}), &p);
  }
  if (const yaml::Value v = top.Optional("cop"); v.present()) {
    ReadCop(v.Mapping({"epsilon", "margin_m", "torsion_radius_m", "solver"}), &p);
  }
  if (const yaml::Value v = top.Optional("joint_accelerations"); v.present()) {
    ReadJointAccelerations(
        v.Mapping({"w", "foot_kp", "foot_kd", "foot_reference", "posture_kp", "posture_kd"}), &p);
  }
  if (const yaml::Value v = top.Optional("torques"); v.present()) {
    ReadTorques(v.Mapping({"gamma_p", "gamma_d", "tracking_limit_rad"}), &p);
  }
  if (const yaml::Value v = top.Optional("contact"); v.present()) {
    ReadContact(v.Mapping({"debounce_s"}), &p);
  }
  if (const yaml::Value v = top.Optional("safety"); v.present()) {
    ReadSafety(v.Mapping({"stale_period_s", "damping_nms_per_rad", "hold_stiffness_nm_per_rad",
                          "hold_damping_nms_per_rad", "hold_ankle_damping_nms_per_rad"}),
               &p);
  }
  return p;
}

BalanceParams Load(const std::string& path, int depth) {
  return yaml::Guard(
      path, [&] { return Read(path, yaml::Document::Load(path, "parameter file").root(), depth); });
}

}  // namespace

std::string DefaultBalanceParamsPath() { return std::string(MBC_CONFIG_DIR) + "/controller.yaml"; }

std::optional<double> ParseStrategy(const std::string& text) {
  if (text == "linear_priority") return 0.0;
  if (text == "angular_priority") return 1.0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !(v >= 0 && v <= 1)) return std::nullopt;
  return v;
}

BalanceParams LoadBalanceParams(const std::string& path) {
  try {
    return Load(path, 0);
  } catch (const yaml::Error& e) {
    throw ParamsError(e.what());
  }
}

}  // namespace mbc
