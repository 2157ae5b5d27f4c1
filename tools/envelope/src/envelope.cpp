#include "mbc/envelope/envelope.h"

#include "mbc/process/spawn.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace mbc::envelope {
namespace {

namespace fs = std::filesystem;

void EmitVector(YAML::Emitter* out, const std::array<double, 3>& v) {
  *out << YAML::Flow << YAML::BeginSeq << v[0] << v[1] << v[2] << YAML::EndSeq;
}

}  // namespace

std::string ScenarioYaml(const Scenario& base) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << base.name;
  out << YAML::Key << "duration_s" << YAML::Value << base.duration_s;
  if (!base.robot.empty()) out << YAML::Key << "robot" << YAML::Value << base.robot;
  out << YAML::Key << "clock" << YAML::Value << "lockstep";
  out << YAML::Key << "stance" << YAML::Value << ToString(base.stance);
  out << YAML::Key << "initial" << YAML::Value << ToString(base.initial);
  out << YAML::Key << "control_period_s" << YAML::Value << base.control_period_s;
  out << YAML::Key << "plates" << YAML::Value << YAML::BeginMap;
  const char* side[2] = {"left", "right"};
  for (int i = 0; i < 2; ++i) {
    const PlateSpec& p = base.plates[i];
    out << YAML::Key << side[i] << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "roll_deg" << YAML::Value << p.roll_deg;
    out << YAML::Key << "pitch_deg" << YAML::Value << p.pitch_deg;
    out << YAML::Key << "friction" << YAML::Value << p.friction;
    if (p.moving()) {
      out << YAML::Key << "motion" << YAML::Value << YAML::BeginSeq;
      for (const PlateMotion& m : p.motion) {
        out << YAML::BeginMap;
        if (m.translates) {
          out << YAML::Key << "axis" << YAML::Value;
          EmitVector(&out, m.axis);
          out << YAML::Key << "amplitude_m" << YAML::Value << m.amplitude_m;
        }
        if (m.rotates() || !m.translates) {
          out << YAML::Key << "roll_amplitude_deg" << YAML::Value << m.roll_amplitude_deg;
          out << YAML::Key << "pitch_amplitude_deg" << YAML::Value << m.pitch_amplitude_deg;
        }
        out << YAML::Key << "period_s" << YAML::Value << m.period_s;
        out << YAML::Key << "phase_deg" << YAML::Value << m.phase_deg;
        out << YAML::EndMap;
      }
      out << YAML::EndSeq;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  if (!base.pushes.empty()) {
    out << YAML::Key << "pushes" << YAML::Value << YAML::BeginSeq;
    for (const PushSpec& push : base.pushes) {
      out << YAML::BeginMap;
      out << YAML::Key << "start_s" << YAML::Value << push.start_s;
      out << YAML::Key << "duration_s" << YAML::Value << push.duration_s;
      out << YAML::Key << "force_n" << YAML::Value;
      EmitVector(&out, push.force_n);
      out << YAML::Key << "body" << YAML::Value << push.body;
      if (!push.point_is_com) {
        out << YAML::Key << "point_m" << YAML::Value;
        EmitVector(&out, push.point_m);
      }
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  out << YAML::Key << "controller" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "params" << YAML::Value << base.controller.params;
  out << YAML::Key << "strategy" << YAML::Value << base.controller.strategy;
  out << YAML::Key << "mode" << YAML::Value << ToString(base.controller.mode);
  out << YAML::EndMap;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string ScenarioWithPush(const Scenario& base, const std::array<double, 3>& force_n,
                             const std::string& body, double start_s, double duration_s) {
  Scenario s = base;
  s.duration_s = std::min(base.duration_s, start_s + 3.0);
  PushSpec push;
  push.start_s = start_s;
  push.duration_s = duration_s;
  push.force_n = force_n;
  push.body = body;
  s.pushes = {push};
  return ScenarioYaml(s);
}

int RunTrial(const std::string& mbc_exe, bool in_process, const std::string& dir_text,
             const std::string& yaml_text, std::string* error) {
  const fs::path dir(dir_text);
  fs::create_directories(dir);
  const std::string yaml = (dir / "trial.yaml").string();
  std::ofstream(yaml) << yaml_text;
  const std::string run = (dir / "run").string();
  process::SpawnOptions spawn;
  spawn.stdout_to = process::Redirect::File((dir / "trial.log").string());
  spawn.stderr_to = process::Redirect::Stdout();
  int rc = -1;
  try {
    // A trial that fell has failed: it ends 0.2 s after the fall (a fallen
    // robot can take the simulator a hundred times longer per second than a
    // standing one, a light robot's links chattering on the ground).
    std::vector<std::string> argv = {
        mbc_exe, "run", yaml, "--out", run, "--quiet", "--sim-arg=--stop-after-fall=0.2"};
    if (in_process) argv.push_back("--in-process");
    rc = process::Run(argv, spawn);
  } catch (const process::SpawnError& e) {
    *error = e.what();
    return -1;
  }
  if (rc == 0 || rc == 1) return rc == 0 ? 1 : 0;
  *error = "a trial could not run (exit " + std::to_string(rc) + "; see " +
           (dir / "trial.log").string() + ")";
  return -1;
}

void ForEachParallel(int count, int jobs, const std::function<bool(int)>& work) {
  std::atomic<int> next{0};
  auto worker = [&] {
    for (int n = next++; n < count; n = next++) {
      if (!work(n)) return;
    }
  };
  std::vector<std::thread> threads;
  for (int j = 0; j < std::max(1, jobs); ++j) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
}

std::vector<DirectionResult> ComputeEnvelope(
    const EnvelopeOptions& opt, const std::function<void(const std::string&)>& progress) {
  Scenario base = LoadScenario(opt.scenario_path);
  if (!opt.robot.empty()) base.robot = fs::absolute(opt.robot).string();
  if (opt.body.empty()) throw std::runtime_error("no push body given");
  if (opt.shard_count < 1 || opt.shard_index < 0 || opt.shard_index >= opt.shard_count) {
    throw std::runtime_error("shard " + std::to_string(opt.shard_index) + "/" +
                             std::to_string(opt.shard_count) + ": need 0 <= K < N");
  }
  if (!opt.strategy.empty()) base.controller.strategy = opt.strategy;
  if (!opt.params.empty()) base.controller.params = fs::absolute(opt.params).string();
  if (!opt.mode.empty() && !ParseControllerMode(opt.mode, &base.controller.mode)) {
    throw std::runtime_error("unknown controller mode " + opt.mode + ": must be " +
                             kControllerModeNames);
  }
  fs::create_directories(opt.out_dir);
  std::vector<DirectionResult> results;
  for (int k = opt.shard_index; k < opt.directions; k += opt.shard_count) {
    DirectionResult r;
    r.index = k;
    r.angle_rad = 2 * M_PI * k / opt.directions;
    results.push_back(r);
  }
  std::mutex mutex;
  std::string error;
  ForEachParallel(static_cast<int>(results.size()), opt.jobs, [&](int n) {
    DirectionResult& r = results[n];
    const int k = r.index;
    const std::string dir = (fs::path(opt.out_dir) / ("direction_" + std::to_string(k))).string();
    auto trial = [&](double impulse) {
      const double f = impulse / opt.push_duration_s;
      std::string why;
      const int outcome =
          RunTrial(opt.mbc_exe, opt.in_process, dir,
                   ScenarioWithPush(base, {f * std::cos(r.angle_rad), f * std::sin(r.angle_rad), 0},
                                    opt.body, opt.push_start_s, opt.push_duration_s),
                   &why);
      if (outcome < 0) {
        std::lock_guard<std::mutex> lock(mutex);
        error = "direction " + std::to_string(k) + ": " + why;
      }
      return outcome;
    };
    auto report = [&](const SearchResult& s) {
      std::ostringstream os;
      os << "direction " << k << " (" << std::lround(r.angle_rad * 180 / M_PI) << " deg): survives "
         << s.impulse_ns << " N s, falls " << s.falls_at_ns << " N s";
      if (!s.monotonic) os << " (survived " << s.largest_survived_ns << " N s above a fall)";
      std::lock_guard<std::mutex> lock(mutex);
      if (progress) progress(os.str());
    };
    return SearchLargestSurvived(opt.max_impulse_ns, opt.tolerance_ns, trial, report, &r,
                                 opt.probe_fractions);
  });
  if (!error.empty()) throw std::runtime_error(error);
  return results;
}

bool SearchLargestSurvived(double max_impulse_ns, double tolerance_ns,
                           const std::function<int(double)>& survives,
                           const std::function<void(const SearchResult&)>& progress,
                           SearchResult* result, const std::vector<double>& probe_fractions,
                           int max_restarts) {
  SearchResult& r = *result;
  r = SearchResult{};
  r.falls_at_ns = max_impulse_ns;
  std::vector<std::pair<double, bool>> tried;  // (impulse, survived)
  double lo = 0, hi = max_impulse_ns;
  auto run = [&](double impulse) {
    const int outcome = survives(impulse);
    if (outcome != 0 && outcome != 1) return false;
    ++r.trials;
    tried.emplace_back(impulse, outcome == 1);
    if (outcome == 1) {
      r.largest_survived_ns = std::max(r.largest_survived_ns, impulse);
    } else {
      hi = std::min(hi, impulse);
    }
    // lo: the largest survivor below every fall tried so far.
    lo = 0;
    for (const auto& [x, ok] : tried) {
      if (ok && x < hi) lo = std::max(lo, x);
    }
    r.impulse_ns = lo;
    r.falls_at_ns = hi;
    r.monotonic = r.largest_survived_ns < hi;
    if (progress) progress(r);
    return true;
  };
  for (int restart = 0; restart <= max_restarts; ++restart) {
    while (hi - lo > tolerance_ns) {
      if (!run(0.5 * (lo + hi))) return false;
    }
    const double before = hi;
    for (double fraction : probe_fractions) {
      const double x = fraction * lo;
      if (x <= 0 || x >= lo) continue;
      bool seen = false;
      for (const auto& t : tried) seen = seen || t.first == x;
      if (seen) continue;
      if (!run(x)) return false;
      if (hi < before) break;  // a probe fell: bisect again below it
    }
    if (hi == before) break;
  }
  return true;
}

bool ParseProbeFractions(const std::string& text, std::vector<double>* fractions) {
  if (text == "none") {
    fractions->clear();
    return true;
  }
  std::vector<double> parsed;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t comma = std::min(text.find(',', begin), text.size());
    const std::string word = text.substr(begin, comma - begin);
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(word, &used);
    } catch (const std::exception&) {
      return false;
    }
    if (used != word.size() || !(x > 0 && x < 1)) return false;
    parsed.push_back(x);
    begin = comma + 1;
  }
  std::sort(parsed.begin(), parsed.end(), std::greater<double>());
  *fractions = parsed;
  return true;
}

namespace {

/// Distance from the CoM's ground point to the support rectangle's edge in direction angle.
double EdgeDistance(double angle_rad, double half_x, double half_y) {
  const double c = std::abs(std::cos(angle_rad)), s = std::abs(std::sin(angle_rad));
  return std::min(c > 1e-12 ? half_x / c : 1e300, s > 1e-12 ? half_y / s : 1e300);
}

constexpr double kGravity = 9.81;

}  // namespace

double CaptureBoundNs(double mass, double com_height, double angle_rad, double half_x,
                      double half_y) {
  return mass * EdgeDistance(angle_rad, half_x, half_y) * std::sqrt(kGravity / com_height);
}

double AnkleBoundNs(double mass, double com_height, double angle_rad, double half_x, double half_y,
                    double duration_s) {
  const double omega = std::sqrt(kGravity / com_height);
  const double wt = omega * duration_s;
  // ωT / (1 − e^(−ωT)), with its series 1 + ωT/2 + (ωT)²/12 where ωT is tiny.
  const double gain = wt > 1e-6 ? wt / -std::expm1(-wt) : 1 + wt / 2 + wt * wt / 12;
  return mass * omega * EdgeDistance(angle_rad, half_x, half_y) * gain;
}

nlohmann::json EnvelopeReport(const EnvelopeOptions& options,
                              const std::vector<DirectionResult>& results, double mass,
                              double com_height, double half_x, double half_y) {
  nlohmann::json dirs = nlohmann::json::array();
  for (const DirectionResult& r : results) {
    dirs.push_back(
        {{"index", r.index},
         {"angle_deg", r.angle_rad * 180 / M_PI},
         {"impulse_ns", r.impulse_ns},
         {"falls_at_ns", r.falls_at_ns},
         {"largest_survived_ns", r.largest_survived_ns},
         {"monotonic", r.monotonic},
         {"force_n", r.impulse_ns / options.push_duration_s},
         {"capture_bound_ns", CaptureBoundNs(mass, com_height, r.angle_rad, half_x, half_y)},
         {"ankle_bound_ns",
          AnkleBoundNs(mass, com_height, r.angle_rad, half_x, half_y, options.push_duration_s)},
         {"trials", r.trials}});
  }
  nlohmann::json report = {{"scenario", options.scenario_path},
                           {"push_duration_s", options.push_duration_s},
                           {"push_start_s", options.push_start_s},
                           {"body", options.body},
                           {"tolerance_ns", options.tolerance_ns},
                           {"max_impulse_ns", options.max_impulse_ns},
                           {"probe_fractions", options.probe_fractions},
                           {"directions_total", options.directions},
                           {"mass_kg", mass},
                           {"com_height_m", com_height},
                           {"support_half_extents_m", {half_x, half_y}},
                           {"directions", dirs}};
  if (options.shard_count > 1) {
    report["shard"] =
        std::to_string(options.shard_index) + "/" + std::to_string(options.shard_count);
  }
  return report;
}

bool ParseShard(const std::string& text, EnvelopeOptions* options) {
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == text.size()) return false;
  const std::string k_text = text.substr(0, slash), n_text = text.substr(slash + 1);
  for (const std::string* t : {&k_text, &n_text}) {
    if (t->size() > 6 || t->find_first_not_of("0123456789") != std::string::npos) return false;
  }
  const int k = std::stoi(k_text), n = std::stoi(n_text);
  if (n < 1 || k >= n) return false;
  options->shard_index = k;
  options->shard_count = n;
  return true;
}

nlohmann::json MergeReports(const std::vector<nlohmann::json>& shards,
                            const std::vector<std::string>& names, const std::string& list_key,
                            const std::string& total_key) {
  if (shards.empty()) throw std::runtime_error("nothing to merge");
  auto name = [&](std::size_t i) {
    return i < names.size() ? names[i] : "shard " + std::to_string(i);
  };
  auto common = [&](nlohmann::json j) {
    if (!j.is_object()) return nlohmann::json();
    j.erase("shard");
    j.erase(list_key);
    return j;
  };
  const nlohmann::json first = common(shards[0]);
  if (!first.contains(total_key) || !first[total_key].is_number_integer()) {
    throw std::runtime_error(name(0) + ": not an envelope report (no " + total_key + ")");
  }
  const int total = first[total_key].get<int>();
  std::vector<nlohmann::json> by_index(static_cast<std::size_t>(std::max(0, total)));
  std::vector<std::string> owner(by_index.size());
  for (std::size_t i = 0; i < shards.size(); ++i) {
    const nlohmann::json c = common(shards[i]);
    for (auto it = first.begin(); it != first.end(); ++it) {
      if (!c.contains(it.key()) || c[it.key()] != it.value()) {
        throw std::runtime_error(name(i) + ": " + it.key() + " differs from " + name(0) + "'s (" +
                                 (c.contains(it.key()) ? c[it.key()].dump() : "absent") + " vs " +
                                 it.value().dump() + ")");
      }
    }
    if (c.size() != first.size())
      throw std::runtime_error(name(i) + ": other fields than " + name(0) + "'s");
    if (!shards[i].contains(list_key) || !shards[i][list_key].is_array()) {
      throw std::runtime_error(name(i) + ": no " + list_key);
    }
    for (const nlohmann::json& d : shards[i][list_key]) {
      const int k = d.value("index", -1);
      if (k < 0 || k >= total) {
        throw std::runtime_error(name(i) + ": " + list_key + " index " + std::to_string(k) +
                                 " outside 0.." + std::to_string(total - 1));
      }
      if (!owner[k].empty()) {
        throw std::runtime_error(name(i) + ": " + list_key + " index " + std::to_string(k) +
                                 " is also in " + owner[k]);
      }
      owner[k] = name(i);
      by_index[k] = d;
    }
  }
  nlohmann::json merged = first;
  nlohmann::json dirs = nlohmann::json::array();
  for (int k = 0; k < total; ++k) {
    if (owner[k].empty())
      throw std::runtime_error(list_key + " index " + std::to_string(k) + " is in no shard");
    dirs.push_back(by_index[k]);
  }
  merged[list_key] = dirs;
  return merged;
}

nlohmann::json MergeReportFiles(const std::vector<std::string>& paths, const std::string& list_key,
                                const std::string& total_key) {
  std::vector<nlohmann::json> shards;
  for (const std::string& path : paths) {
    std::ifstream in(path);
    nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded()) throw std::runtime_error(path + ": not JSON");
    shards.push_back(std::move(j));
  }
  return MergeReports(shards, paths, list_key, total_key);
}

}  // namespace mbc::envelope
