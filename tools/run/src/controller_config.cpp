#include "mbc/run/controller_config.h"

#include <charconv>
#include <cstdio>
#include <cstdlib>

namespace mbc::run {

ControllerConfig ControllerConfigOf(const Scenario& sc, const std::string& scenario_path) {
  ControllerConfig c;
  c.params_path = ScenarioRelativePath(sc.controller.params, scenario_path);
  c.strategy = sc.controller.strategy;
  c.mode = sc.controller.mode;
  c.state = sc.controller.state;
  c.robot_path = sc.robot;
  c.friction = {sc.plates[0].friction, sc.plates[1].friction};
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
  return args;
}

}  // namespace mbc::run
