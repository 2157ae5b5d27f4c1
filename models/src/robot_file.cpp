#include "mbc/models/robot_file.h"

#include <glob.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "mbc/yaml/reader.h"

namespace mbc::models {
namespace {

using yaml::Range;
using yaml::Value;

constexpr double kPi = 3.14159265358979323846;

bool IsFile(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}
bool IsDirectory(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

std::string Folder(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

/// The robots folder of the installed example-robot-data package, "" if none.
std::string InstalledRobotData() {
  const std::string pattern =
      std::string(MBC_VENV) +
      "/lib/python3*/site-packages/cmeel.prefix/share/example-robot-data/robots";
  glob_t g{};
  std::string found;
  if (::glob(pattern.c_str(), GLOB_ONLYDIR, nullptr, &g) == 0 && g.gl_pathc > 0) {
    found = g.gl_pathv[0];
  }
  ::globfree(&g);
  return found;
}

/// A path from the file: ${VAR} expanded, relative to the file's folder.
std::string ResolvedPath(const Value& v, const std::string& file) {
  std::string p;
  try {
    p = ExpandVariables(v.String());
  } catch (const std::invalid_argument& e) {
    v.Fail(e.what());
  }
  if (p.empty()) v.Fail("must not be empty");
  return p.front() == '/' ? p : Folder(file) + "/" + p;
}

/// xyz [m] and rpy [rad] (URDF convention, R = Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Isometry3d Pose(const Value& xyz, const Value& rpy) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (xyz.present()) {
    const auto p = xyz.Vector<3>(Range::Closed(-10, 10));
    X.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  }
  if (rpy.present()) {
    const auto a = rpy.Vector<3>(Range::Closed(-2 * kPi, 2 * kPi));
    X.linear() = (Eigen::AngleAxisd(a[2], Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(a[1], Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(a[0], Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
  }
  return X;
}

/// A name, remembered with where it was written.
std::string Name(const Value& v, Where* where) {
  where->line = v.line();
  where->key = v.path();
  return v.String();
}

LegSpec ReadLeg(const Value& v) {
  const yaml::Map m = v.Mapping({"joints", "sole"});
  LegSpec leg;
  const Value joints = m.Required("joints");
  if (!joints.is_list()) joints.Fail("must be a list of six joint names, hip to ankle");
  const std::vector<Value> list = joints.List();
  if (list.size() != kLegJoints) {
    joints.Fail("must be a list of six joint names, hip to ankle (has " +
                std::to_string(list.size()) + ")");
  }
  for (int k = 0; k < kLegJoints; ++k) {
    leg.joints[k] = Name(list[k], &leg.where[k]);
    for (int i = 0; i < k; ++i) {
      if (leg.joints[i] == leg.joints[k]) list[k].Fail("is already joint " + std::to_string(i));
    }
  }
  const yaml::Map s = m.Required("sole").Mapping({"link", "xyz", "rpy", "size_m"});
  leg.sole.link = Name(s.Required("link"), &leg.sole.where_link);
  leg.sole.X_LS = Pose(s.Optional("xyz"), s.Optional("rpy"));
  const auto size = s.Required("size_m").Vector<2>(Range::AboveUpTo(0, 1));
  leg.sole.length = size[0];
  leg.sole.width = size[1];
  return leg;
}

}  // namespace

std::string DefaultRobotFilePath() { return std::string(MBC_CONFIG_DIR) + "/robots/biped.yaml"; }

std::string RobotFileOrDefault(const std::string& path) {
  return path.empty() ? DefaultRobotFilePath() : path;
}

std::string ExpandVariables(const std::string& text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '$') {
      out += text[i];
      continue;
    }
    if (i + 1 >= text.size() || text[i + 1] != '{') {
      throw std::invalid_argument("a '$' must start ${VARIABLE}");
    }
    const std::size_t end = text.find('}', i + 2);
    if (end == std::string::npos) throw std::invalid_argument("'${' without its '}'");
    const std::string var = text.substr(i + 2, end - i - 2);
    if (var.empty() || !std::all_of(var.begin(), var.end(), [](char c) {
          return c == '_' || (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') ||
                 (c >= '0' && c <= '9');
        })) {
      throw std::invalid_argument("'${" + var + "}' is not a variable name");
    }
    const char* env = std::getenv(var.c_str());
    std::string value = env != nullptr ? env : "";
    if (env == nullptr && var == "ROBOT_DATA") value = InstalledRobotData();
    if (value.empty()) {
      throw std::invalid_argument(
          "${" + var + "} is not set" +
          (var == "ROBOT_DATA" ? std::string(" and example-robot-data is not installed in ") +
                                     MBC_VENV + " (scripts/install-deps.sh installs it)"
                               : std::string()));
    }
    out += value;
    i = end;
  }
  return out;
}

std::optional<double> RobotFile::LockedAngle(const std::string& joint) const {
  for (const auto& [name, angle] : locked) {
    if (name == joint) return angle;
  }
  return std::nullopt;
}

void RobotFile::Fail(const Where& where, const std::string& value,
                     const std::string& reason) const {
  throw yaml::Error(path, where.line, where.key, value, reason);
}

namespace {

RobotFile ReadRobotFile(const yaml::Document& doc, const std::string& path) {
  const yaml::Map m = doc.root().Mapping({"name", "urdf", "packages", "legs", "locked", "driven",
                                          "push_body", "knee_rad", "imu", "params"});
  RobotFile r;
  r.path = path;
  r.name = m.Required("name").String();

  const Value urdf = m.Required("urdf");
  r.urdf_path = ResolvedPath(urdf, path);
  if (!IsFile(r.urdf_path)) urdf.Fail("no such file: " + r.urdf_path);

  if (m.Has("packages")) {
    for (const auto& [package, folder] : m.Required("packages").Entries()) {
      const std::string dir = ResolvedPath(folder, path);
      if (!IsDirectory(dir)) folder.Fail("no such folder: " + dir);
      r.packages.emplace_back(package, dir);
    }
  }

  const yaml::Map legs = m.Required("legs").Mapping({"left", "right"});
  r.legs[0] = ReadLeg(legs.Required("left"));
  r.legs[1] = ReadLeg(legs.Required("right"));
  for (int k = 0; k < kLegJoints; ++k) {
    for (int i = 0; i < kLegJoints; ++i) {
      if (r.legs[1].joints[k] == r.legs[0].joints[i]) {
        r.Fail(r.legs[1].where[k], r.legs[1].joints[k],
               "is also joint " + std::to_string(i) + " of the left leg");
      }
    }
  }
  auto leg_joint = [&](const std::string& j) {
    for (const LegSpec& leg : r.legs) {
      if (std::find(leg.joints.begin(), leg.joints.end(), j) != leg.joints.end()) return true;
    }
    return false;
  };

  if (m.Has("locked")) {
    for (const auto& [joint, angle] : m.Required("locked").Entries()) {
      const Where where{angle.line(), angle.path()};
      if (leg_joint(joint)) r.Fail(where, joint, "a leg joint cannot be locked");
      r.locked.emplace_back(joint, angle.Number(Range::Closed(-2 * kPi, 2 * kPi)));
      r.where_locked.push_back(where);
    }
  }
  if (m.Has("driven")) {
    const Value driven = m.Required("driven");
    if (!driven.is_list()) driven.Fail("must be a list of joint names");
    for (const Value& d : driven.List()) {
      Where where;
      const std::string joint = Name(d, &where);
      if (leg_joint(joint)) d.Fail("is a leg joint (the legs are driven already)");
      if (r.LockedAngle(joint)) d.Fail("is also locked: a joint is either locked or driven");
      if (std::find(r.driven.begin(), r.driven.end(), joint) != r.driven.end()) {
        d.Fail("is listed twice");
      }
      r.driven.push_back(joint);
      r.where_driven.push_back(where);
    }
  }
  r.push_body = Name(m.Required("push_body"), &r.where_push_body);
  if (m.Has("knee_rad")) r.knee_rad = m.Required("knee_rad").Number(Range::AboveUpTo(0, 1.5));
  if (m.Has("imu")) {
    const yaml::Map imu = m.Required("imu").Mapping({"link", "xyz", "rpy"});
    ImuSpec spec;
    spec.link = Name(imu.Required("link"), &spec.where_link);
    if (imu.Has("xyz")) spec.xyz = imu.Required("xyz").Vector<3>(Range::Closed(-10, 10));
    if (imu.Has("rpy")) spec.rpy = imu.Required("rpy").Vector<3>(Range::Closed(-2 * kPi, 2 * kPi));
    r.imu = spec;
  }
  if (m.Has("params")) {
    const Value params = m.Required("params");
    r.params_path = ResolvedPath(params, path);
    if (!IsFile(r.params_path)) params.Fail("no such file: " + r.params_path);
  }
  return r;
}

}  // namespace

RobotFile ParseRobotFile(const std::string& text, const std::string& path) {
  return yaml::Guard(path, [&] { return ReadRobotFile(yaml::Document::Parse(text, path), path); });
}

RobotFile LoadRobotFile(const std::string& path) {
  return yaml::Guard(path,
                     [&] { return ReadRobotFile(yaml::Document::Load(path, "robot file"), path); });
}

}  // namespace mbc::models
