// Sensors YAML text through ParseSensorConfig. Contract: it returns a
// configuration whose figures are finite and non-negative, whose preset is
// one of the file's, or throws SensorConfigError (one line naming the file);
// any other exception, a crash or a sanitizer report is a bug.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "fuzz_check.h"
#include "mbc/simulator/sensors.h"

namespace {

bool Figure(double x) { return std::isfinite(x) && x >= 0; }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  mbc::sim::SensorConfig c;
  try {
    c = mbc::sim::ParseSensorConfig(text, "fuzz.yaml");
  } catch (const mbc::sim::SensorConfigError& e) {
    const std::string what = e.what();
    MBC_FUZZ_CHECK(what.rfind("fuzz.yaml:", 0) == 0);
    return 0;
  }
  MBC_FUZZ_CHECK(!c.imu_link.empty());
  for (double x : c.imu_xyz) MBC_FUZZ_CHECK(std::isfinite(x));
  for (double x : c.imu_rpy) MBC_FUZZ_CHECK(std::isfinite(x));
  MBC_FUZZ_CHECK(std::find(c.preset_names.begin(), c.preset_names.end(), c.preset) !=
                 c.preset_names.end());
  const mbc::sim::SensorNoise& n = c.noise;
  for (const mbc::sim::InertialNoise* i : {&n.gyro, &n.accelerometer}) {
    MBC_FUZZ_CHECK(Figure(i->noise_density) && Figure(i->bias) && Figure(i->bias_random_walk));
  }
  MBC_FUZZ_CHECK(n.encoder_counts_per_rev >= 0);
  MBC_FUZZ_CHECK(Figure(n.encoder_noise) && Figure(n.joint_rate_noise));
  MBC_FUZZ_CHECK(Figure(n.force_noise) && Figure(n.torque_noise) && Figure(n.force_bias) &&
                 Figure(n.torque_bias));
  return 0;
}
