#include "mbc/push/push_script.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace mbc::push {
namespace {

[[noreturn]] void Fail(const std::string& file, const YAML::Node& at, const std::string& key,
                       const std::string& problem, bool show_value = true) {
  std::ostringstream os;
  os << file;
  if (at.Mark().line >= 0) os << ":" << at.Mark().line + 1;
  os << ": " << key;
  if (show_value && at.IsScalar()) os << ": " << at.Scalar();
  os << ": " << problem;
  throw PushScriptError(os.str());
}

double Number(const std::string& file, const YAML::Node& n, const std::string& key) {
  double x = 0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, x) || !std::isfinite(x)) {
    Fail(file, n, key, "expected a finite number");
  }
  return x;
}

std::array<double, 3> Vector3(const std::string& file, const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence() || n.size() != 3) Fail(file, n, key, "expected a list of 3 numbers");
  return {Number(file, n[0], key), Number(file, n[1], key), Number(file, n[2], key)};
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
  if (p.body.empty()) return "no body";
  return "";
}

std::vector<PushSpec> LoadPushScript(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw PushScriptError(path + ": cannot open push script");
  std::ostringstream text;
  text << in.rdbuf();
  return ParsePushScript(text.str(), path);
}

std::vector<PushSpec> ParsePushScript(const std::string& yaml_text, const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw PushScriptError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML error: " + e.msg);
  }
  if (!root.IsMap()) throw PushScriptError(path + ": expected a mapping with a 'pushes' list");
  std::vector<PushSpec> out;
  for (const auto& kv : root) {
    // A list or a mapping as a key ("? [a]: 1") has no name to check.
    if (!kv.first.IsScalar()) Fail(path, kv.first, "(key)", "a key must be a plain name");
    const std::string key = kv.first.Scalar();
    if (key != "pushes") Fail(path, kv.first, key, "unknown key (expected 'pushes')", false);
    const YAML::Node& list = kv.second;
    if (!list.IsSequence()) Fail(path, list, "pushes", "expected a list");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const YAML::Node& item = list[i];
      const std::string where = "pushes[" + std::to_string(i) + "]";
      if (!item.IsMap()) Fail(path, item, where, "expected a mapping");
      PushSpec p;
      bool have_force = false;
      for (const auto& f : item) {
        if (!f.first.IsScalar()) Fail(path, f.first, where + ".(key)", "a key must be a plain name");
        const std::string k = f.first.Scalar();
        const std::string name = where + "." + k;
        if (k == "start_s") {
          p.start_s = Number(path, f.second, name);
        } else if (k == "duration_s") {
          p.duration_s = Number(path, f.second, name);
          if (p.duration_s <= 0) Fail(path, f.second, name, "must be positive");
        } else if (k == "force_n") {
          p.force_n = Vector3(path, f.second, name);
          have_force = true;
        } else if (k == "point_m") {
          p.point_m = Vector3(path, f.second, name);
        } else if (k == "body") {
          if (!f.second.IsScalar() || f.second.Scalar().empty()) Fail(path, f.second, name, "expected a link name");
          p.body = f.second.Scalar();
        } else {
          Fail(path, f.first, name, "unknown key", false);
        }
      }
      if (!have_force) Fail(path, item, where, "missing force_n");
      out.push_back(p);
    }
  }
  return out;
}

}  // namespace mbc::push
