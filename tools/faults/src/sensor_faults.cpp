#include "mbc/faults/sensor_faults.h"

#include <cmath>
#include <limits>

#include "mbc/bus/inbox.h"
#include "mbc/bus/seal.h"

namespace mbc::faults {
namespace {

bool Inside(const TimeWindow& w, std::int64_t t_us) {
  const auto start_us = std::llround(w.start_s * 1e6);
  return t_us >= start_us && t_us < start_us + std::llround(w.duration_s * 1e6);
}

}  // namespace

int SensorValues(lcmt_sensors* m, SensorId s, double** v) {
  switch (s) {
    case SensorId::kGyro:
      for (int i = 0; i < 3; ++i) v[i] = &m->gyro[i];
      return 3;
    case SensorId::kAccel:
      for (int i = 0; i < 3; ++i) v[i] = &m->accelerometer[i];
      return 3;
    case SensorId::kEncoders:
      for (int i = 0; i < 12; ++i) {
        v[i] = &m->joint_position[i];
        v[12 + i] = &m->joint_velocity[i];
      }
      return 24;
    case SensorId::kFtLeft:
    case SensorId::kFtRight: {
      const int foot = s == SensorId::kFtLeft ? 0 : 1;
      for (int i = 0; i < 6; ++i) v[i] = &m->ankle_wrench[foot][i];
      return 6;
    }
  }
  return 0;
}

SensorFaulter::SensorFaulter(const FaultSpec& spec) : spec_(spec) {}

bool SensorFaulter::ApplyTo(lcmt_sensors* m) {
  bool changed = false;
  for (SensorId s : kSensorIds) {
    const SensorFaults& f = spec_.of(s);
    double* v[24];
    const int n = SensorValues(m, s, v);
    const int k = index(s);
    bool frozen = false, nan = false;
    double level = -1;
    for (const TimeWindow& w : f.freeze) frozen = frozen || Inside(w, m->utime);
    for (const TimeWindow& w : f.nan) nan = nan || Inside(w, m->utime);
    for (const SaturateWindow& w : f.saturate) {
      if (Inside(w.window, m->utime)) level = w.level;
    }
    if (frozen && have_held_[k]) {
      for (int i = 0; i < n; ++i) *v[i] = held_[k][i];
      ++counters_.frozen[k];
      changed = true;
      continue;
    }
    if (nan) {
      for (int i = 0; i < n; ++i) *v[i] = std::numeric_limits<double>::quiet_NaN();
      ++counters_.nan[k];
      changed = true;
    } else if (level >= 0) {
      for (int i = 0; i < n; ++i) {
        const double fs = level > 0 ? level : DefaultFullScale(s, i);
        *v[i] = std::signbit(*v[i]) ? -fs : fs;
      }
      ++counters_.saturated[k];
      changed = true;
    }
    if (!frozen) {
      for (int i = 0; i < n; ++i) held_[k][i] = *v[i];
      have_held_[k] = true;
    }
  }
  return changed;
}

void SensorFaulter::Apply(const std::uint8_t* data, std::size_t size,
                          std::vector<std::uint8_t>* out) {
  ++counters_.received;
  if (!bus::DecodeExact(data, size, &msg_) || !bus::SealIntact(data, size)) {
    ++counters_.passed_unsealed;
    out->assign(data, data + size);
    return;
  }
  if (!ApplyTo(&msg_)) {
    out->assign(data, data + size);
    return;
  }
  ++counters_.changed;
  out->resize(static_cast<std::size_t>(msg_.getEncodedSize()));
  bus::EncodeSealed(&msg_, out->data(), static_cast<int>(out->size()));
}

}  // namespace mbc::faults
