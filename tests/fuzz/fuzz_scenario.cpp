// Scenario YAML text through ParseScenario. Contract: it returns a scenario
// whose values are in range, or throws ScenarioError (one line naming the
// file); any other exception, a crash or a sanitizer report is a bug.
#include <cmath>
#include <cstdint>
#include <string>

#include "fuzz_check.h"
#include "mbc/simulator/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  mbc::Scenario s;
  try {
    s = mbc::ParseScenario(text, "fuzz.yaml");
  } catch (const mbc::ScenarioError& e) {
    const std::string what = e.what();
    MBC_FUZZ_CHECK(what.rfind("fuzz.yaml:", 0) == 0);
    return 0;
  }
  MBC_FUZZ_CHECK(std::isfinite(s.duration_s) && s.duration_s > 0);
  MBC_FUZZ_CHECK(std::isfinite(s.control_period_s) && s.control_period_s > 0);
  for (const mbc::PlateSpec& p : s.plates) {
    MBC_FUZZ_CHECK(std::isfinite(p.friction) && p.friction >= 0);
    MBC_FUZZ_CHECK(std::isfinite(p.roll_deg) && std::isfinite(p.pitch_deg));
    for (const mbc::PlateMotion& m : p.motion) {
      const auto& a = m.axis;
      MBC_FUZZ_CHECK(std::abs(std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) - 1.0) < 1e-9);
      MBC_FUZZ_CHECK(std::isfinite(m.period_s) && m.period_s > 0);
      MBC_FUZZ_CHECK(m.roll_amplitude_deg >= 0 && m.roll_amplitude_deg <= 45);
      MBC_FUZZ_CHECK(m.pitch_amplitude_deg >= 0 && m.pitch_amplitude_deg <= 45);
    }
  }
  for (const mbc::PushSpec& p : s.pushes) {
    MBC_FUZZ_CHECK(std::isfinite(p.start_s) && std::isfinite(p.duration_s) && p.duration_s > 0);
    for (double f : p.force_n) MBC_FUZZ_CHECK(std::isfinite(f));
    for (double x : p.point_m) MBC_FUZZ_CHECK(std::isfinite(x));
  }
  return 0;
}
