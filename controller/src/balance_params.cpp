#include "mbc/controller/balance_params.h"

#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <sstream>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace mbc {
namespace {

/// Reads one YAML mapping strictly: every key must be known.
class Reader {
 public:
  Reader(std::string file, const YAML::Node& node, std::string prefix)
      : file_(std::move(file)), node_(node), prefix_(std::move(prefix)) {}

  [[noreturn]] void Fail(const YAML::Node& at, const std::string& key, const std::string& problem,
                         bool show_value = true) const {
    std::ostringstream os;
    os << file_;
    if (at.Mark().line >= 0) os << ":" << at.Mark().line + 1;
    os << ": " << prefix_ << key;
    if (show_value && at.IsScalar()) os << ": " << at.Scalar();
    os << ": " << problem;
    throw ParamsError(os.str());
  }

  /// Calls each handler for its key; unknown keys are errors.
  void Visit(const std::map<std::string, std::function<void(const YAML::Node&)>>& handlers) {
    if (!node_.IsMap()) Fail(node_, "", "expected a mapping");
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>();
      auto it = handlers.find(key);
      if (it == handlers.end()) Fail(kv.first, key, "unknown key", false);
      current_key_ = key;
      it->second(kv.second);
    }
  }

  double Number(const YAML::Node& n, double lo, double hi) const {
    double x = 0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, x) || !std::isfinite(x)) {
      Fail(n, current_key_, "expected a finite number");
    }
    if (x < lo || x > hi) {
      std::ostringstream os;
      os << "must be in [" << lo << ", " << hi << "]";
      Fail(n, current_key_, os.str());
    }
    return x;
  }

  Eigen::Vector3d Vector3(const YAML::Node& n, double lo, double hi) const {
    if (!n.IsSequence() || n.size() != 3) Fail(n, current_key_, "expected a list of 3 numbers");
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v(i) = Number(n[i], lo, hi);
    return v;
  }

  /// The value named by a scalar that is one of `names`; otherwise an error
  /// "expected A or B".
  template <class E>
  E Choice(const YAML::Node& n, const std::vector<std::pair<std::string, E>>& names) const {
    const std::string s = n.IsScalar() ? n.Scalar() : "";
    std::string expected;
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (s == names[i].first) return names[i].second;
      if (i > 0) expected += i + 1 == names.size() ? " or " : ", ";
      expected += names[i].first;
    }
    Fail(n, current_key_, "expected " + expected);
  }

  Reader Sub(const YAML::Node& n) const { return Reader(file_, n, prefix_ + current_key_ + "."); }

 private:
  std::string file_;
  YAML::Node node_;
  std::string prefix_;
  std::string current_key_;
};

constexpr double kInf = 1e12;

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
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ParamsError(path + ": cannot open parameter file");
  } catch (const YAML::ParserException& e) {
    throw ParamsError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML error: " + e.msg);
  }
  BalanceParams p;
  if (root.IsNull()) return p;
  Reader top(path, root, "");
  top.Visit({
      {"control_period_s", [&](const YAML::Node& n) { p.control_period_s = top.Number(n, 1e-5, 0.1); }},
      {"default_friction", [&](const YAML::Node& n) { p.default_friction = top.Number(n, 0, 10); }},
      {"strategy", [&](const YAML::Node& n) { p.strategy = top.Number(n, 0, 1); }},
      {"momentum",
       [&](const YAML::Node& n) {
         Reader r = top.Sub(n);
         r.Visit({
             {"gamma11", [&](const YAML::Node& m) { p.gamma11 = r.Vector3(m, 0, kInf); }},
             {"gamma12", [&](const YAML::Node& m) { p.gamma12 = r.Vector3(m, 0, kInf); }},
             {"gamma21", [&](const YAML::Node& m) { p.gamma21 = r.Vector3(m, 0, kInf); }},
             {"support_velocity_cutoff_hz",
              [&](const YAML::Node& m) { p.support_velocity_cutoff_hz = r.Number(m, 0.01, 1000); }},
             {"com_height_m",
              [&](const YAML::Node& m) {
                if (m.IsNull()) {
                  p.com_height_m.reset();
                } else {
                  p.com_height_m = r.Number(m, 0.1, 3.0);
                }
              }},
         });
       }},
      {"forces",
       [&](const YAML::Node& n) {
         Reader r = top.Sub(n);
         r.Visit({
             {"w", [&](const YAML::Node& m) { p.force_w = r.Number(m, 0, kInf); }},
             {"w_yaw",
              [&](const YAML::Node& m) {
                if (m.IsNull()) {
                  p.force_w_yaw.reset();
                } else {
                  p.force_w_yaw = r.Number(m, 0, kInf);
                }
              }},
             {"epsilon", [&](const YAML::Node& m) { p.force_epsilon = r.Number(m, 0, kInf); }},
             {"nnls_max_iterations",
              [&](const YAML::Node& m) { p.nnls_max_iterations = static_cast<int>(r.Number(m, 1, 10000)); }},
             {"regularize",
              [&](const YAML::Node& m) {
                p.force_regularization = r.Choice<ForceRegularization>(
                    m, {{"rho", ForceRegularization::kRho}, {"force", ForceRegularization::kForce}});
              }},
         });
       }},
      {"cop",
       [&](const YAML::Node& n) {
         Reader r = top.Sub(n);
         r.Visit({
             {"epsilon", [&](const YAML::Node& m) { p.cop_epsilon = r.Number(m, 0, kInf); }},
             {"margin_m", [&](const YAML::Node& m) { p.cop_margin_m = r.Number(m, 0, 0.05); }},
             {"torsion_radius_m",
              [&](const YAML::Node& m) { p.torsion_radius_m = r.Number(m, 1e-4, 1.0); }},
             {"solver",
              [&](const YAML::Node& m) {
                p.cop_solver = r.Choice<CopSolver>(
                    m, {{"ceres", CopSolver::kCeres}, {"active_set", CopSolver::kActiveSet}});
              }},
         });
       }},
      {"joint_accelerations",
       [&](const YAML::Node& n) {
         Reader r = top.Sub(n);
         r.Visit({
             {"w", [&](const YAML::Node& m) { p.accel_w = r.Number(m, 0, 1); }},
             {"foot_kp", [&](const YAML::Node& m) { p.foot_kp = r.Number(m, 0, kInf); }},
             {"foot_kd", [&](const YAML::Node& m) { p.foot_kd = r.Number(m, 0, kInf); }},
             {"posture_kp", [&](const YAML::Node& m) { p.posture_kp = r.Number(m, 0, kInf); }},
             {"posture_kd", [&](const YAML::Node& m) { p.posture_kd = r.Number(m, 0, kInf); }},
         });
       }},
      {"torques",
       [&](const YAML::Node& n) {
         Reader r = top.Sub(n);
         r.Visit({
             {"gamma_p", [&](const YAML::Node& m) { p.gamma_p = r.Number(m, 0, kInf); }},
             {"gamma_d", [&](const YAML::Node& m) { p.gamma_d = r.Number(m, 0, kInf); }},
             {"tracking_limit_rad",
              [&](const YAML::Node& m) { p.tracking_limit_rad = r.Number(m, 0, 3.2); }},
         });
       }},
      {"safety",
       [&](const YAML::Node& n) {
         Reader r = top.Sub(n);
         r.Visit({
             {"stale_period_s", [&](const YAML::Node& m) { p.stale_period_s = r.Number(m, 1e-4, 10); }},
             {"damping_nms_per_rad", [&](const YAML::Node& m) { p.safe_damping = r.Number(m, 0, 1000); }},
         });
       }},
  });
  return p;
}

}  // namespace mbc
