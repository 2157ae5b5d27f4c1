#include "mbc/run/controller_config.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <Eigen/Geometry>

namespace mbc::run {

ControllerConfig ControllerConfigOf(const Scenario& sc, const std::string& scenario_path) {
  ControllerConfig c;
  c.params_path = ScenarioRelativePath(sc.controller.params, scenario_path);
  c.strategy = sc.controller.strategy;
  c.mode = sc.controller.mode;
  c.state = sc.controller.state;
  c.robot_path = sc.robot;
  c.friction = {sc.plates[0].friction, sc.plates[1].friction};
  for (int foot = 0; foot < 2; ++foot) {
    const PlateSpec& plate = sc.plates[foot];
    // The plate's mean orientation Ry(pitch) Rx(roll) (URDF rpy order), as
    // the simulator builds it, turns the term's plate-frame axis to world.
    constexpr double kDeg = M_PI / 180.0;
    const Eigen::Matrix3d R_WP =
        (Eigen::AngleAxisd(plate.pitch_deg * kDeg, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(plate.roll_deg * kDeg, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    c.support_normal[foot] = {R_WP(0, 2), R_WP(1, 2), R_WP(2, 2)};
    c.support_described[foot] = !plate.rotates();
    if (!plate.moving() || plate.rotates()) continue;
    for (const PlateMotion& m : plate.motion) {
      if (!m.translates) continue;
      const Eigen::Vector3d axis =
          (R_WP * Eigen::Vector3d(m.axis[0], m.axis[1], m.axis[2])).normalized();
      c.support.push_back(
          {foot, {axis.x(), axis.y(), axis.z()}, m.amplitude_m, m.period_s, m.phase_deg});
    }
  }
  return c;
}

std::string ExactDouble(double x) {
  // The shortest text that reads back as x (0.8 stays "0.8") when both
  // strtod and CLI11's strtold-then-double read it back; a shortest text may
  // lie within 2^-11 ulp of a midpoint between doubles, where the long
  // double detour rounds to the neighbour. Else 17 digits, which lie less
  // than 0.45 ulp from x and so never that close.
  char buf[32];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof(buf) - 1, x);
  *r.ptr = '\0';
  if (std::strtod(buf, nullptr) == x && static_cast<double>(std::strtold(buf, nullptr)) == x) {
    return buf;
  }
  std::snprintf(buf, sizeof(buf), "%.17g", x);
  return buf;
}

std::vector<std::string> ControllerArgs(const ControllerConfig& c) {
  std::vector<std::string> args = {
      "--params", c.params_path, "--strategy",
      c.strategy, "--friction",  ExactDouble(c.friction[0]) + "," + ExactDouble(c.friction[1])};
  if (c.mode != ControllerMode::kBalance) args.insert(args.end(), {"--mode", ToString(c.mode)});
  if (c.state != "true") args.insert(args.end(), {"--state", c.state});
  if (!c.robot_path.empty()) args.insert(args.end(), {"--robot", c.robot_path});
  if (c.state == "estimated") {
    for (int foot = 0; foot < 2; ++foot) {
      if (!c.support_described[foot]) continue;
      const std::array<double, 3>& n = c.support_normal[foot];
      args.insert(args.end(), {"--support-normal", std::string(foot == 0 ? "left:" : "right:") +
                                                       ExactDouble(n[0]) + "," + ExactDouble(n[1]) +
                                                       "," + ExactDouble(n[2])});
    }
    for (const SupportTerm& t : c.support) {
      args.insert(args.end(), {"--support-motion",
                               std::string(t.foot == 0 ? "left:" : "right:") +
                                   ExactDouble(t.axis_W[0]) + "," + ExactDouble(t.axis_W[1]) + "," +
                                   ExactDouble(t.axis_W[2]) + "," + ExactDouble(t.amplitude_m) +
                                   "," + ExactDouble(t.period_s) + "," + ExactDouble(t.phase_deg)});
    }
  }
  return args;
}

}  // namespace mbc::run
