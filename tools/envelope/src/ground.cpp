#include "mbc/envelope/ground.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace mbc::envelope {
namespace {

namespace fs = std::filesystem;

constexpr double kGravity = 9.81;

struct KindName {
  GroundKind kind;
  const char* name;
};
constexpr KindName kKinds[] = {{GroundKind::kFlat, "flat"},
                               {GroundKind::kPitched, "pitched"},
                               {GroundKind::kRolled, "rolled"},
                               {GroundKind::kOpposed, "opposed"},
                               {GroundKind::kTwoPeriod, "two-period"}};

}  // namespace

const char* const kGroundFamilyNames =
    "flat-x, flat-y, pitched-x, pitched-y, rolled-x, rolled-y, opposed-x, opposed-y, "
    "two-period-x or two-period-y";

bool ParseGroundFamily(const std::string& text, GroundFamily* family) {
  const std::size_t dash = text.rfind('-');
  if (dash == std::string::npos || dash + 2 != text.size()) return false;
  const char axis = text[dash + 1];
  if (axis != 'x' && axis != 'y') return false;
  const std::string kind = text.substr(0, dash);
  for (const KindName& k : kKinds) {
    if (kind == k.name) {
      family->kind = k.kind;
      family->axis = axis == 'x' ? 0 : 1;
      return true;
    }
  }
  return false;
}

std::string ToString(const GroundFamily& family) {
  std::string kind;
  for (const KindName& k : kKinds) {
    if (family.kind == k.kind) kind = k.name;
  }
  return kind + (family.axis == 0 ? "-x" : "-y");
}

std::string RiddenVerdict(const nlohmann::json& summary) {
  if (!summary.value("survived", false)) return "fell";
  if (summary.value("max_foot_slip_m", 1e9) >= kRiddenMaxSlip_m) return "slip";
  if (summary.value("max_com_error_m", 1e9) >= kRiddenMaxComError_m) return "com_error";
  return "";
}

Scenario GroundScenario(const Scenario& base, const GroundOptions& opt, double amplitude_m,
                        double period_s) {
  Scenario s = base;
  s.pushes.clear();
  s.clock = ClockMode::kLockstep;
  s.initial = InitialState::kAtRest;
  double slowest = period_s;
  for (int i = 0; i < 2; ++i) {
    PlateSpec& p = s.plates[i];
    p.roll_deg = opt.family.kind == GroundKind::kRolled ? opt.incline_deg : 0;
    p.pitch_deg = opt.family.kind == GroundKind::kPitched ? opt.incline_deg : 0;
    PlateMotion m;
    m.translates = true;
    m.axis = {opt.family.axis == 0 ? 1.0 : 0.0, opt.family.axis == 1 ? 1.0 : 0.0, 0.0};
    m.amplitude_m = amplitude_m;
    m.period_s = period_s;
    // sin(2 pi t / T + 90 deg) = cos: at t = 0 each plate is at its turning
    // point and at rest, as the robot is (initial: at_rest). Opposed plates
    // would start the feet 2 A apart that way, so they start at their mean,
    // moving apart at full speed, the robot with them (initial: with_supports).
    m.phase_deg = 90;
    if (opt.family.kind == GroundKind::kOpposed) {
      m.phase_deg = i == 0 ? 0 : 180;
      s.initial = InitialState::kWithSupports;
    }
    if (i == 1 && opt.family.kind == GroundKind::kTwoPeriod) m.period_s *= kTwoPeriodRatio;
    slowest = std::max(slowest, m.period_s);
    p.motion = {m};
  }
  s.duration_s = opt.run_periods * slowest + opt.run_extra_s;
  return s;
}

std::vector<PeriodResult> ComputeGroundEnvelope(
    const GroundOptions& opt, const std::function<void(const std::string&)>& progress) {
  Scenario base = LoadScenario(opt.scenario_path);
  if (!opt.params.empty()) base.controller.params = fs::absolute(opt.params).string();
  if (!opt.robot.empty()) base.robot = fs::absolute(opt.robot).string();
  if (opt.shard_count < 1 || opt.shard_index < 0 || opt.shard_index >= opt.shard_count) {
    throw std::runtime_error("shard " + std::to_string(opt.shard_index) + "/" +
                             std::to_string(opt.shard_count) + ": need 0 <= K < N");
  }
  fs::create_directories(opt.out_dir);
  std::vector<PeriodResult> results;
  for (int k = opt.shard_index; k < static_cast<int>(opt.periods_s.size()); k += opt.shard_count) {
    PeriodResult r;
    r.index = k;
    r.period_s = opt.periods_s[k];
    results.push_back(r);
  }
  std::mutex mutex;
  std::string error;
  ForEachParallel(static_cast<int>(results.size()), opt.jobs, [&](int n) {
    PeriodResult& r = results[n];
    const std::string dir =
        (fs::path(opt.out_dir) / ("period_" + std::to_string(r.index))).string();
    std::map<double, std::string> verdicts;  // amplitude -> RiddenVerdict
    auto trial = [&](double amplitude) {
      std::string why;
      const int outcome =
          RunTrial(opt.mbc_exe, opt.in_process, dir,
                   ScenarioYaml(GroundScenario(base, opt, amplitude, r.period_s)), &why);
      if (outcome < 0) {
        std::lock_guard<std::mutex> lock(mutex);
        error = "period " + std::to_string(r.index) + ": " + why;
        return -1;
      }
      std::ifstream in(fs::path(dir) / "run" / "summary.json");
      const nlohmann::json summary = nlohmann::json::parse(in, nullptr, false);
      if (summary.is_discarded()) {
        std::lock_guard<std::mutex> lock(mutex);
        error = "period " + std::to_string(r.index) + ": no summary.json in " + dir + "/run";
        return -1;
      }
      const std::string verdict = RiddenVerdict(summary);
      verdicts[amplitude] = verdict;
      return verdict.empty() ? 1 : 0;
    };
    auto report = [&](const SearchResult& s) {
      std::ostringstream os;
      os << "period " << r.period_s << " s: rides " << s.impulse_ns << " m, fails " << s.falls_at_ns
         << " m";
      if (!s.monotonic) os << " (rode " << s.largest_survived_ns << " m above a failure)";
      std::lock_guard<std::mutex> lock(mutex);
      if (progress) progress(os.str());
    };
    const bool ok = SearchLargestSurvived(opt.max_amplitude_m, opt.tolerance_m, trial, report, &r);
    const auto it = verdicts.find(r.falls_at_ns);
    if (it != verdicts.end()) r.fails_because = it->second;
    return ok;
  });
  if (!error.empty()) throw std::runtime_error(error);
  return results;
}

double GroundBoundM(double com_height, double d, double period_s) {
  const double w = 2 * M_PI / period_s;
  const double k = w * w * com_height / kGravity;
  return d * (1 + k) / k;
}

nlohmann::json GroundReport(const GroundOptions& opt, const std::vector<PeriodResult>& results,
                            double com_height, double d) {
  nlohmann::json periods = nlohmann::json::array();
  for (const PeriodResult& r : results) {
    periods.push_back({{"index", r.index},
                       {"period_s", r.period_s},
                       {"amplitude_m", r.impulse_ns},
                       {"fails_at_m", r.falls_at_ns},
                       {"fails_because", r.fails_because.empty() ? nlohmann::json(nullptr)
                                                                 : nlohmann::json(r.fails_because)},
                       {"largest_ridden_m", r.largest_survived_ns},
                       {"monotonic", r.monotonic},
                       {"bound_m", GroundBoundM(com_height, d, r.period_s)},
                       {"trials", r.trials}});
  }
  nlohmann::json report = {
      {"scenario", opt.scenario_path},
      {"family", ToString(opt.family)},
      {"incline_deg",
       opt.family.kind == GroundKind::kPitched || opt.family.kind == GroundKind::kRolled
           ? opt.incline_deg
           : 0.0},
      {"tolerance_m", opt.tolerance_m},
      {"max_amplitude_m", opt.max_amplitude_m},
      {"run_periods", opt.run_periods},
      {"run_extra_s", opt.run_extra_s},
      {"ridden",
       {{"max_foot_slip_m", kRiddenMaxSlip_m}, {"max_com_error_m", kRiddenMaxComError_m}}},
      {"periods_total", static_cast<int>(opt.periods_s.size())},
      {"periods_s", opt.periods_s},
      {"com_height_m", com_height},
      {"edge_distance_m", d},
      {"periods", periods}};
  if (opt.shard_count > 1) {
    report["shard"] = std::to_string(opt.shard_index) + "/" + std::to_string(opt.shard_count);
  }
  return report;
}

}  // namespace mbc::envelope
