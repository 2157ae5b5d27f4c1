// URDF text through the controller's model loader (RobotModel::Parse) with
// the shipped biped's robot file. Contract: it returns a model with 12
// joints, positive finite masses and both feet, every pose finite, or throws
// ModelError (one line naming the URDF) or, for a name of the robot file the
// URDF lacks, yaml::Error (naming the robot file); any other exception, a
// crash or a sanitizer report is a bug.
#include <cmath>
#include <cstdint>
#include <string>

#include "fuzz_check.h"
#include "mbc/controller/robot_model.h"
#include "mbc/yaml/reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const mbc::models::RobotFile robot =
      mbc::models::LoadRobotFile(mbc::models::DefaultRobotFilePath());
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const mbc::RobotModel model = mbc::RobotModel::Parse(text, "fuzz.urdf", robot);
    MBC_FUZZ_CHECK(std::isfinite(model.mass()) && model.mass() > 0);
    MBC_FUZZ_CHECK(model.num_bodies() == mbc::kNumJoints + 1);
    for (const mbc::ModelBody& b : model.bodies()) {
      MBC_FUZZ_CHECK(std::isfinite(b.mass) && b.mass > 0);
      MBC_FUZZ_CHECK(b.I_BBcm.allFinite() && b.p_BBcm.allFinite());
      MBC_FUZZ_CHECK(b.X_PJ.matrix().allFinite() && b.axis_J.allFinite());
    }
    for (const mbc::ModelJoint& j : model.joints()) {
      MBC_FUZZ_CHECK(j.body > 0 && j.body < model.num_bodies());
      MBC_FUZZ_CHECK(std::isfinite(j.effort_limit) && j.effort_limit >= 0);
    }
    for (mbc::Foot f : mbc::kFeet) {
      const mbc::ModelFoot& foot = model.foot(f);
      MBC_FUZZ_CHECK(foot.body >= 0 && foot.body < model.num_bodies());
      MBC_FUZZ_CHECK(foot.X_BA.matrix().allFinite() && foot.X_BS.matrix().allFinite());
      MBC_FUZZ_CHECK(std::isfinite(foot.sole_length) && foot.sole_length > 0);
      MBC_FUZZ_CHECK(std::isfinite(foot.sole_width) && foot.sole_width > 0);
    }
  } catch (const mbc::ModelError& e) {
    const std::string what = e.what();
    MBC_FUZZ_CHECK(what.rfind("fuzz.urdf", 0) == 0);
  } catch (const mbc::yaml::Error& e) {
    MBC_FUZZ_CHECK(e.file() == robot.path && e.line() > 0);
  }
  return 0;
}
