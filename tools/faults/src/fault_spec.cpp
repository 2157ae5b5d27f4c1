#include "mbc/faults/fault_spec.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace mbc::faults {
namespace {

constexpr const char* kFaultNames = "drop, duplicate, reorder, corrupt, delay, jitter, blackout";

/// Where an item came from, for error messages: "--faults: " or "FILE:LINE: ".
struct Origin {
  std::string prefix;
  [[noreturn]] void Fail(const std::string& key, const std::string& value,
                         const std::string& problem) const {
    throw FaultSpecError(prefix + key + (value.empty() ? "" : ": " + value) + ": " + problem);
  }
};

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

double Probability(const Origin& o, const std::string& key, const std::string& value) {
  double x = 0, unit = 0;
  if (!NumberWithUnit(value, &x, &unit) || unit != 0 || !(x >= 0 && x <= 1)) {
    o.Fail(key, value, "expected a probability in [0, 1]");
  }
  return x;
}

double Duration(const Origin& o, const std::string& key, const std::string& value) {
  double x = 0, unit = 0;
  if (!NumberWithUnit(value, &x, &unit) || !(x >= 0)) {
    o.Fail(key, value, "expected a duration >= 0 (seconds, or with s, ms or us)");
  }
  return x * (unit == 0 ? 1 : unit);
}

void SetItem(const Origin& o, const std::string& key, const std::string& value, FaultSpec* spec) {
  if (key == "seed") {
    if (value.empty() || value.find_first_not_of("0123456789") != std::string::npos) {
      o.Fail(key, value, "expected an unsigned integer");
    }
    errno = 0;
    const unsigned long long s = std::strtoull(value.c_str(), nullptr, 10);
    if (errno == ERANGE) o.Fail(key, value, "expected an unsigned 64-bit integer");
    spec->seed = s;
    return;
  }
  const std::size_t dot = key.find('.');
  const std::string link_name = key.substr(0, dot);
  Link link;
  if (link_name == "state") {
    link = Link::kState;
  } else if (link_name == "command") {
    link = Link::kCommand;
  } else {
    o.Fail(key, "", "unknown item (expected seed, state.FAULT or command.FAULT)");
  }
  if (dot == std::string::npos) o.Fail(key, "", std::string("expected ") + link_name + ".FAULT");
  const std::string fault = key.substr(dot + 1);
  LinkFaults& f = spec->link[index(link)];
  if (fault == "drop") {
    f.drop = Probability(o, key, value);
  } else if (fault == "duplicate") {
    f.duplicate = Probability(o, key, value);
  } else if (fault == "reorder") {
    f.reorder = Probability(o, key, value);
  } else if (fault == "corrupt") {
    f.corrupt = Probability(o, key, value);
  } else if (fault == "delay") {
    f.delay_s = Duration(o, key, value);
  } else if (fault == "jitter") {
    double lo = 0, hi = 0;
    if (value.find('-', 1) == std::string::npos) {
      hi = Duration(o, key, value);
    } else if (!DurationPair(value, '-', true, &lo, &hi) || !(lo >= 0) || !(hi >= lo)) {
      o.Fail(key, value, "expected MIN-MAX with 0 <= MIN <= MAX (e.g. 0-5ms), or MAX");
    }
    f.jitter_min_s = lo;
    f.jitter_max_s = hi;
  } else if (fault == "blackout") {
    TimeWindow w;
    if (!DurationPair(value, '+', false, &w.start_s, &w.duration_s) || !(w.start_s >= 0) ||
        !(w.duration_s > 0)) {
      o.Fail(key, value,
             "expected START+LENGTH of simulation time with LENGTH > 0 (e.g. 2.0+50ms)");
    }
    f.blackouts.push_back(w);
  } else {
    o.Fail(key, "", "unknown fault '" + fault + "' (one of " + kFaultNames + ")");
  }
}

std::string Trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const std::size_t b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

FaultSpec ParseList(const std::string& text) {
  FaultSpec spec;
  const Origin o{""};
  if (Trim(text).empty()) o.Fail("(empty)", "", "no faults given (e.g. state.drop=0.1,seed=7)");
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    item = Trim(item);
    const std::size_t eq = item.find('=');
    if (item.empty()) o.Fail("(empty item)", "", "two commas in a row or a trailing comma");
    if (eq == std::string::npos) o.Fail(item, "", "expected ITEM=VALUE");
    SetItem(o, Trim(item.substr(0, eq)), Trim(item.substr(eq + 1)), &spec);
  }
  return spec;
}

std::string Location(const std::string& path, const YAML::Node& n) {
  return path + (n.Mark().line >= 0 ? ":" + std::to_string(n.Mark().line + 1) : "") + ": ";
}

FaultSpec ParseYaml(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw FaultSpecError(path + ": cannot open the fault file");
  } catch (const YAML::ParserException& e) {
    throw FaultSpecError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML error: " + e.msg);
  }
  if (!root.IsMap()) throw FaultSpecError(path + ": expected a mapping of seed, state and command");
  FaultSpec spec;
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    const YAML::Node& value = kv.second;
    if (key == "seed") {
      if (!value.IsScalar()) {
        Origin{Location(path, value)}.Fail(key, "", "expected an unsigned integer");
      }
      SetItem(Origin{Location(path, value)}, key, value.Scalar(), &spec);
      continue;
    }
    if (key != "state" && key != "command") {
      Origin{Location(path, kv.first)}.Fail(key, "",
                                            "unknown key (expected seed, state or command)");
    }
    if (!value.IsMap()) Origin{Location(path, value)}.Fail(key, "", "expected a mapping of faults");
    for (const auto& f : value) {
      const std::string name = key + "." + f.first.as<std::string>();
      const YAML::Node& v = f.second;
      if (v.IsSequence() && name == key + ".blackout") {
        for (const YAML::Node& w : v) {
          if (!w.IsScalar()) Origin{Location(path, w)}.Fail(name, "", "expected START+LENGTH");
          SetItem(Origin{Location(path, w)}, name, w.Scalar(), &spec);
        }
        continue;
      }
      if (!v.IsScalar()) Origin{Location(path, v)}.Fail(name, "", "expected a value");
      SetItem(Origin{Location(path, v)}, name, v.Scalar(), &spec);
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
    return ParseYaml(t);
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
  return out;
}

}  // namespace mbc::faults
