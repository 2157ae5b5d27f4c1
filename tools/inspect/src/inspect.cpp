#include "mbc/inspect/inspect.h"

namespace mbc::inspect {

nlohmann::json ModelReport(const RobotModel& model) {
  nlohmann::json joints = nlohmann::json::array();
  nlohmann::json limits = nlohmann::json::array();
  for (const ModelJoint& j : model.joints()) {
    joints.push_back(j.name);
    limits.push_back({{"name", j.name},
                      {"lower", j.lower},
                      {"upper", j.upper},
                      {"velocity", j.velocity_limit},
                      {"effort", j.effort_limit}});
  }
  nlohmann::json feet = nlohmann::json::object();
  for (Foot f : kFeet) {
    const ModelFoot& foot = model.foot(f);
    feet[name(f)] = {{"ankle_frame", foot.ankle_frame},
                     {"sole_frame", foot.sole_frame},
                     {"sole_size", {foot.sole_length, foot.sole_width}}};
  }
  return {{"urdf", model.urdf_path()},
          {"robot", model.robot_name()},
          {"mass", model.mass()},
          {"nq", kNq},
          {"nv", kNv},
          {"joint_names", joints},
          {"joint_limits", limits},
          {"feet", feet}};
}

}  // namespace mbc::inspect
