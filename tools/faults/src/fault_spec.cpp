#include "mbc/faults/fault_spec.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "mbc/yaml/reader.h"

namespace mbc::faults {
namespace {

constexpr const char* kFaultNames = "drop, duplicate, reorder, corrupt, delay, jitter, blackout";

/// The faults of one link, in the order of their messages.
const std::vector<std::string> kFaults = {"drop",  "duplicate", "reorder", "corrupt",
                                          "delay", "jitter",    "blackout"};

constexpr const char* kSensorFaultNames = "freeze, saturate, nan";
const std::vector<std::string> kSensorFaults = {"freeze", "saturate", "nan"};
const std::vector<std::string> kSensorNames = {"gyro", "accel", "encoders", "ft_left", "ft_right"};

/// A number with an optional unit suffix (s, ms, us); *unit is the suffix's
/// factor, 0 when there is none.
bool NumberWithUnit(const std::string& text, double* value, double* unit) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || errno == ERANGE || !std::isfinite(x)) return false;
  const std::string suffix(end);
  if (suffix.empty()) {
    *unit = 0;
  } else if (suffix == "s") {
    *unit = 1;
  } else if (suffix == "ms") {
    *unit = 1e-3;
  } else if (suffix == "us") {
    *unit = 1e-6;
  } else {
    return false;
  }
  *value = x;
  return true;
}

/// Two durations "A<sep>B", seconds by default; with share_unit a bare A
/// takes B's unit ("0-5ms").
bool DurationPair(const std::string& text, char sep, bool share_unit, double* a, double* b) {
  const std::size_t at = text.find(sep, 1);
  if (at == std::string::npos) return false;
  double x = 0, ux = 0, y = 0, uy = 0;
  if (!NumberWithUnit(text.substr(0, at), &x, &ux) ||
      !NumberWithUnit(text.substr(at + 1), &y, &uy)) {
    return false;
  }
  if (uy == 0) uy = 1;
  if (ux == 0) ux = share_unit ? uy : 1;
  *a = x * ux;
  *b = y * uy;
  return true;
}

// Each setter reads one item's value; it returns "" or why the value is bad.

std::string SetWindow(const std::string& value, TimeWindow* w) {
  if (!DurationPair(value, '+', false, &w->start_s, &w->duration_s) || !(w->start_s >= 0) ||
      !(w->duration_s > 0)) {
    return "expected START+LENGTH of simulation time with LENGTH > 0 (e.g. 2.0+50ms)";
  }
  return "";
}

std::string SetProbability(const std::string& value, double* p) {
  double x = 0, unit = 0;
  if (!NumberWithUnit(value, &x, &unit) || unit != 0 || !(x >= 0 && x <= 1)) {
    return "expected a probability in [0, 1]";
  }
  *p = x;
  return "";
}

std::string SetDuration(const std::string& value, double* d) {
  double x = 0, unit = 0;
  if (!NumberWithUnit(value, &x, &unit) || !(x >= 0)) {
    return "expected a duration >= 0 (seconds, or with s, ms or us)";
  }
  *d = x * (unit == 0 ? 1 : unit);
  return "";
}

std::string SetSeed(const std::string& value, std::uint64_t* seed) {
  if (value.empty() || value.find_first_not_of("0123456789") != std::string::npos) {
    return "expected an unsigned integer";
  }
  errno = 0;
  const unsigned long long s = std::strtoull(value.c_str(), nullptr, 10);
  if (errno == ERANGE) return "expected an unsigned 64-bit integer";
  *seed = s;
  return "";
}

/// `fault` is one of kFaults.
std::string SetFault(const std::string& fault, const std::string& value, LinkFaults* f) {
  if (fault == "drop") return SetProbability(value, &f->drop);
  if (fault == "duplicate") return SetProbability(value, &f->duplicate);
  if (fault == "reorder") return SetProbability(value, &f->reorder);
  if (fault == "corrupt") return SetProbability(value, &f->corrupt);
  if (fault == "delay") return SetDuration(value, &f->delay_s);
  if (fault == "jitter") {
    double lo = 0, hi = 0;
    if (value.find('-', 1) == std::string::npos) {
      std::string why = SetDuration(value, &hi);
      if (!why.empty()) return why;
    } else if (!DurationPair(value, '-', true, &lo, &hi) || !(lo >= 0) || !(hi >= lo)) {
      return "expected MIN-MAX with 0 <= MIN <= MAX (e.g. 0-5ms), or MAX";
    }
    f->jitter_min_s = lo;
    f->jitter_max_s = hi;
    return "";
  }
  TimeWindow w;
  const std::string why = SetWindow(value, &w);
  if (!why.empty()) return why;
  f->blackouts.push_back(w);
  return "";
}

/// `fault` is one of kSensorFaults.
std::string SetSensorFault(const std::string& fault, const std::string& value, SensorFaults* f) {
  TimeWindow w;
  if (fault == "saturate") {
    SaturateWindow sw;
    const std::size_t at = value.find('@');
    std::string why = SetWindow(value.substr(0, at), &sw.window);
    if (!why.empty()) return why + ", then optionally @LEVEL";
    if (at != std::string::npos) {
      double unit = 0;
      if (!NumberWithUnit(value.substr(at + 1), &sw.level, &unit) || unit != 0 || !(sw.level > 0)) {
        return "expected START+LENGTH@LEVEL with LEVEL > 0 in the sensor's unit (e.g. 2.0+0.5@10)";
      }
    }
    f->saturate.push_back(sw);
    return "";
  }
  const std::string why = SetWindow(value, &w);
  if (!why.empty()) return why;
  (fault == "freeze" ? f->freeze : f->nan).push_back(w);
  return "";
}

int SensorIndex(const std::string& name) {
  const auto it = std::find(kSensorNames.begin(), kSensorNames.end(), name);
  return it == kSensorNames.end() ? -1 : static_cast<int>(it - kSensorNames.begin());
}

[[noreturn]] void ListFail(const std::string& key, const std::string& value,
                           const std::string& problem) {
  throw FaultSpecError(key + (value.empty() ? "" : ": " + value) + ": " + problem);
}

// sensors.SENSOR.FAULT=VALUE.
void SetSensorItem(const std::string& key, const std::string& value, FaultSpec* spec) {
  const std::size_t dot1 = key.find('.');
  const std::size_t dot2 = key.find('.', dot1 + 1);
  if (dot2 == std::string::npos) ListFail(key, "", "expected sensors.SENSOR.FAULT");
  const std::string sensor = key.substr(dot1 + 1, dot2 - dot1 - 1);
  const int s = SensorIndex(sensor);
  if (s < 0) {
    ListFail(key, "",
             "unknown sensor '" + sensor + "' (one of gyro, accel, encoders, ft_left, ft_right)");
  }
  const std::string fault = key.substr(dot2 + 1);
  if (std::find(kSensorFaults.begin(), kSensorFaults.end(), fault) == kSensorFaults.end()) {
    ListFail(key, "", "unknown sensor fault '" + fault + "' (one of " + kSensorFaultNames + ")");
  }
  const std::string why = SetSensorFault(fault, value, &spec->sensor[s]);
  if (!why.empty()) ListFail(key, value, why);
}

// One KEY=VALUE item of the list form.
void SetItem(const std::string& key, const std::string& value, FaultSpec* spec) {
  if (key == "seed") {
    const std::string why = SetSeed(value, &spec->seed);
    if (!why.empty()) ListFail(key, value, why);
    return;
  }
  const std::size_t dot = key.find('.');
  const std::string link_name = key.substr(0, dot);
  if (link_name == "sensors") {
    SetSensorItem(key, value, spec);
    return;
  }
  if (link_name != "state" && link_name != "command") {
    ListFail(key, "",
             "unknown item (expected seed, state.FAULT, command.FAULT or sensors.SENSOR.FAULT)");
  }
  if (dot == std::string::npos) ListFail(key, "", std::string("expected ") + link_name + ".FAULT");
  const Link link = link_name == "state" ? Link::kState : Link::kCommand;
  const std::string fault = key.substr(dot + 1);
  if (std::find(kFaults.begin(), kFaults.end(), fault) == kFaults.end()) {
    ListFail(key, "", "unknown fault '" + fault + "' (one of " + kFaultNames + ")");
  }
  const std::string why = SetFault(fault, value, &spec->link[index(link)]);
  if (!why.empty()) ListFail(key, value, why);
}

std::string Trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const std::size_t b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

FaultSpec ParseList(const std::string& text) {
  FaultSpec spec;
  if (Trim(text).empty()) ListFail("(empty)", "", "no faults given (e.g. state.drop=0.1,seed=7)");
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    item = Trim(item);
    const std::size_t eq = item.find('=');
    if (item.empty()) ListFail("(empty item)", "", "two commas in a row or a trailing comma");
    if (eq == std::string::npos) ListFail(item, "", "expected ITEM=VALUE");
    SetItem(Trim(item.substr(0, eq)), Trim(item.substr(eq + 1)), &spec);
  }
  return spec;
}

// The YAML form: the same items as a mapping of seed, state and command.
FaultSpec ReadYaml(const yaml::Value& root) {
  const yaml::Map m = root.Mapping({"seed", "state", "command", "sensors"});
  FaultSpec spec;
  if (const yaml::Value seed = m.Optional("seed"); seed.present()) {
    const std::string why = SetSeed(seed.Scalar(), &spec.seed);
    if (!why.empty()) seed.Fail(why);
  }
  for (Link l : kLinks) {
    const yaml::Value link = m.Optional(LinkName(l));
    if (!link.present()) continue;
    const yaml::Map faults = link.Mapping(kFaults);
    for (const std::string& fault : kFaults) {
      const yaml::Value v = faults.Optional(fault);
      if (!v.present()) continue;
      // Blackouts may be listed: [2.0+0.05, 4+10ms].
      const std::vector<yaml::Value> values =
          fault == "blackout" && v.is_list() ? v.List() : std::vector<yaml::Value>{v};
      for (const yaml::Value& one : values) {
        const std::string why = SetFault(fault, one.Scalar(), &spec.link[index(l)]);
        if (!why.empty()) one.Fail(why);
      }
    }
  }
  if (const yaml::Value sensors = m.Optional("sensors"); sensors.present()) {
    const yaml::Map by_sensor = sensors.Mapping(kSensorNames);
    for (std::size_t s = 0; s < kSensorNames.size(); ++s) {
      const yaml::Value sensor = by_sensor.Optional(kSensorNames[s]);
      if (!sensor.present()) continue;
      const yaml::Map faults = sensor.Mapping(kSensorFaults);
      for (const std::string& fault : kSensorFaults) {
        const yaml::Value v = faults.Optional(fault);
        if (!v.present()) continue;
        const std::vector<yaml::Value> values =
            v.is_list() ? v.List() : std::vector<yaml::Value>{v};
        for (const yaml::Value& one : values) {
          const std::string why = SetSensorFault(fault, one.Scalar(), &spec.sensor[s]);
          if (!why.empty()) one.Fail(why);
        }
      }
    }
  }
  return spec;
}

std::string Number(double x) {
  std::ostringstream os;
  os.precision(9);
  os << x;
  return os.str();
}

}  // namespace

const char* LinkName(Link l) { return l == Link::kState ? "state" : "command"; }

const char* SensorIdName(SensorId s) { return kSensorNames[index(s)].c_str(); }

double DefaultFullScale(SensorId s, int i) {
  switch (s) {
    case SensorId::kGyro:
      return 34.9;
    case SensorId::kAccel:
      return 156.9;
    case SensorId::kEncoders:
      return i < 12 ? 3.14159 : 50.0;
    case SensorId::kFtLeft:
    case SensorId::kFtRight:
      return i < 3 ? 120.0 : 2800.0;
  }
  return 0;
}

bool FaultSpec::any_sensor() const {
  for (const SensorFaults& f : sensor) {
    if (f.any()) return true;
  }
  return false;
}

bool LinkFaults::any() const {
  return drop > 0 || duplicate > 0 || reorder > 0 || corrupt > 0 || delay_s > 0 ||
         jitter_max_s > 0 || !blackouts.empty();
}

FaultSpec ParseFaultSpec(const std::string& text) {
  namespace fs = std::filesystem;
  const std::string t = Trim(text);
  const bool yaml_name = t.size() > 5 && (t.compare(t.size() - 5, 5, ".yaml") == 0 ||
                                          t.compare(t.size() - 4, 4, ".yml") == 0);
  std::error_code ec;
  if (yaml_name || (t.find('=') == std::string::npos && fs::is_regular_file(t, ec))) {
    try {
      return yaml::Guard(t, [&] { return ReadYaml(yaml::Document::Load(t, "fault file").root()); });
    } catch (const yaml::Error& e) {
      throw FaultSpecError(e.what());
    }
  }
  return ParseList(t);
}

std::string FormatFaultSpec(const FaultSpec& spec) {
  std::string out = "seed=" + std::to_string(spec.seed);
  for (Link l : kLinks) {
    const LinkFaults& f = spec.of(l);
    const std::string p = std::string(",") + LinkName(l) + ".";
    if (f.drop > 0) out += p + "drop=" + Number(f.drop);
    if (f.duplicate > 0) out += p + "duplicate=" + Number(f.duplicate);
    if (f.reorder > 0) out += p + "reorder=" + Number(f.reorder);
    if (f.corrupt > 0) out += p + "corrupt=" + Number(f.corrupt);
    if (f.delay_s > 0) out += p + "delay=" + Number(f.delay_s);
    if (f.jitter_max_s > 0) {
      out += p + "jitter=" + Number(f.jitter_min_s) + "-" + Number(f.jitter_max_s);
    }
    for (const TimeWindow& w : f.blackouts) {
      out += p + "blackout=" + Number(w.start_s) + "+" + Number(w.duration_s);
    }
  }
  for (SensorId s : kSensorIds) {
    const SensorFaults& f = spec.of(s);
    const std::string p = std::string(",sensors.") + SensorIdName(s) + ".";
    for (const TimeWindow& w : f.freeze) {
      out += p + "freeze=" + Number(w.start_s) + "+" + Number(w.duration_s);
    }
    for (const SaturateWindow& w : f.saturate) {
      out += p + "saturate=" + Number(w.window.start_s) + "+" + Number(w.window.duration_s);
      if (w.level > 0) out += "@" + Number(w.level);
    }
    for (const TimeWindow& w : f.nan) {
      out += p + "nan=" + Number(w.start_s) + "+" + Number(w.duration_s);
    }
  }
  return out;
}

}  // namespace mbc::faults
