#include "mbc/push/push_script.h"

#include <cmath>

#include "mbc/simulator/scenario.h"
#include "mbc/yaml/reader.h"

namespace mbc::push {
namespace {

// The same keys as a scenario's pushes; only force_n is required here.
PushSpec ReadPush(const yaml::Value& value) {
  const yaml::Map m = value.Mapping({"start_s", "duration_s", "force_n", "point_m", "body"});
  PushSpec p;
  if (m.Has("start_s")) p.start_s = m.Required("start_s").Number();
  if (m.Has("duration_s")) p.duration_s = m.Required("duration_s").Number(yaml::Range::Above(0));
  p.force_n = m.Required("force_n").Vector<3>();
  if (m.Has("body")) p.body = m.Required("body").String();
  if (const yaml::Value point = m.Optional("point_m"); point.present()) {
    if (p.body == kPushBodyCom) {
      point.Fail(std::string("must be omitted with body: ") + kPushBodyCom +
                 " (the push acts at the robot's centre of mass)");
    }
    p.point_m = point.Vector<3>();
  }
  return p;
}

std::vector<PushSpec> ReadScript(const yaml::Value& root) {
  const yaml::Map m = root.Mapping({"pushes"});
  std::vector<PushSpec> out;
  if (const yaml::Value pushes = m.Optional("pushes"); pushes.present()) {
    for (const yaml::Value& push : pushes.List()) out.push_back(ReadPush(push));
  }
  return out;
}

}  // namespace

std::string CheckPush(const PushSpec& p) {
  for (double f : p.force_n) {
    if (!std::isfinite(f)) return "force is not finite";
  }
  for (double x : p.point_m) {
    if (!std::isfinite(x)) return "point is not finite";
  }
  if (!std::isfinite(p.duration_s) || p.duration_s <= 0) return "duration must be positive";
  if (!std::isfinite(p.start_s)) return "start time is not finite";
  if (p.body == kPushBodyCom && (p.point_m[0] != 0 || p.point_m[1] != 0 || p.point_m[2] != 0)) {
    return std::string("a point with body ") + kPushBodyCom + " (the push acts at the robot's CoM)";
  }
  return "";
}

std::vector<PushSpec> LoadPushScript(const std::string& path) {
  try {
    return yaml::Guard(
        path, [&] { return ReadScript(yaml::Document::Load(path, "push script").root()); });
  } catch (const yaml::Error& e) {
    throw PushScriptError(e.what());
  }
}

std::vector<PushSpec> ParsePushScript(const std::string& yaml_text, const std::string& path) {
  try {
    return yaml::Guard(path,
                       [&] { return ReadScript(yaml::Document::Parse(yaml_text, path).root()); });
  } catch (const yaml::Error& e) {
    throw PushScriptError(e.what());
  }
}

}  // namespace mbc::push
