#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "mbc/faults/fault_spec.h"
#include "mbc/lcmt_sensors.hpp"

namespace mbc::faults {

/// What the sensor faults did to the samples of MBC_SENSORS.
struct SensorCounters {
  std::int64_t received = 0;         ///< samples offered
  std::int64_t changed = 0;          ///< samples with at least one sensor changed (re-sealed)
  std::int64_t passed_unsealed = 0;  ///< not decodable or their seal broken: handed on as they came
  /// Per sensor (index(SensorId)): samples frozen, saturated, made NaN.
  std::array<std::int64_t, kNumSensorIds> frozen{}, saturated{}, nan{};
};

/// Applies a FaultSpec's sensor faults to lcmt_sensors samples: decode,
/// change the readings of each sensor whose window holds the sample's utime
/// (whole microseconds, as a blackout), re-seal with bus::EncodeSealed (the
/// simulator's) and re-encode. In a freeze window the sensor repeats the
/// last reading handed on before the window; saturate sets every value of
/// the sensor to +-level with its sign (0 counts as positive); nan sets
/// them to a quiet NaN. When windows of one sensor overlap, freeze wins
/// over nan over saturate. A sample that does not decode or whose seal is
/// broken is handed on unchanged (a relay must not re-seal corruption).
class SensorFaulter {
 public:
  explicit SensorFaulter(const FaultSpec& spec);

  /// The bytes to hand on for one encoded sample in *out.
  void Apply(const std::uint8_t* data, std::size_t size, std::vector<std::uint8_t>* out);
  /// The same on a decoded sample; true when it changed (the seal is then stale).
  bool ApplyTo(lcmt_sensors* m);

  const SensorCounters& counters() const { return counters_; }

 private:
  FaultSpec spec_;
  SensorCounters counters_;
  lcmt_sensors msg_{};
  /// Per sensor: its last reading handed on outside a freeze window.
  std::array<std::array<double, 24>, kNumSensorIds> held_{};
  std::array<bool, kNumSensorIds> have_held_{};
};

/// The values of one sensor in a sample: pointers to them and how many (at most 24).
int SensorValues(lcmt_sensors* m, SensorId s, double** values);

}  // namespace mbc::faults
