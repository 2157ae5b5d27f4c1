// Robot file text through models::ParseRobotFile and, when it parses, the
// model loader (RobotModel::Load), as if the file were in config/robots/
// (so that the shipped URDF resolves). Contract: a model with 12 joints and
// both soles of positive size, or yaml::Error naming the file, or
// ModelError naming the URDF; any other exception, a crash or a sanitizer
// report is a bug.
#include <cmath>
#include <cstdint>
#include <string>

#include "fuzz_check.h"
#include "mbc/controller/robot_model.h"
#include "mbc/yaml/reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string label = std::string(MBC_CONFIG_DIR) + "/robots/fuzz.yaml";
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::string urdf;
  try {
    const mbc::models::RobotFile robot = mbc::models::ParseRobotFile(text, label);
    urdf = robot.urdf_path;
    MBC_FUZZ_CHECK(!robot.name.empty() && !robot.push_body.empty());
    for (const mbc::models::LegSpec& leg : robot.legs) {
      MBC_FUZZ_CHECK(leg.sole.length > 0 && leg.sole.width > 0);
      MBC_FUZZ_CHECK(leg.sole.X_LS.matrix().allFinite());
    }
    const mbc::RobotModel model = mbc::RobotModel::Load(robot);
    MBC_FUZZ_CHECK(std::isfinite(model.mass()) && model.mass() > 0);
    for (mbc::Foot f : mbc::kFeet) {
      const mbc::ModelFoot& foot = model.foot(f);
      MBC_FUZZ_CHECK(foot.body > 0 && foot.X_BS.matrix().allFinite());
    }
  } catch (const mbc::yaml::Error& e) {
    MBC_FUZZ_CHECK(e.file() == label);
  } catch (const mbc::ModelError& e) {
    const std::string what = e.what();
    MBC_FUZZ_CHECK(!urdf.empty() && what.rfind(urdf, 0) == 0);
  }
  return 0;
}
