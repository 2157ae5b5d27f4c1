#pragma once
// mbc ground-envelope: per period of a family of support motions, the
// largest amplitude the robot rides, by the push envelope's search.

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mbc/envelope/envelope.h"
#include "mbc/simulator/scenario.h"

namespace mbc::envelope {

/// How the two plates move (docs/tools.md, mbc ground-envelope). Each plate
/// translates A cos(2 pi t / T) along the family's axis (x or y of the
/// plate's mean frame), starting at rest at its turning point.
enum class GroundKind {
  kFlat,       ///< level plates, in phase
  kPitched,    ///< both plates pitched by the incline, in phase
  kRolled,     ///< both plates rolled by the incline, in phase
  kOpposed,    ///< level plates, 180 deg apart, starting at their mean (with_supports)
  kTwoPeriod,  ///< level plates, the right one at kTwoPeriodRatio times the period
};

/// The right plate's period over the left's in the two-period family.
inline constexpr double kTwoPeriodRatio = 1.5;

struct GroundFamily {
  GroundKind kind = GroundKind::kFlat;
  int axis = 0;  ///< 0 = x (forward), 1 = y (left)
};

/// "flat-x, flat-y, pitched-x, pitched-y, rolled-x, rolled-y, opposed-x,
/// opposed-y, two-period-x or two-period-y", for messages.
extern const char* const kGroundFamilyNames;
/// Parses KIND-AXIS (KIND flat, pitched, rolled, opposed or two-period; AXIS
/// x or y). False, *family untouched, for anything else.
bool ParseGroundFamily(const std::string& text, GroundFamily* family);
std::string ToString(const GroundFamily& family);

/// A trial is ridden when the robot did not fall, no foot slipped by
/// kRiddenMaxSlip_m or more, and the CoM's error stayed below kRiddenMaxComError_m.
inline constexpr double kRiddenMaxSlip_m = 0.02;
inline constexpr double kRiddenMaxComError_m = 0.15;

struct GroundOptions {
  std::string scenario_path;  ///< the base scenario (stance, friction, controller)
  std::string params;         ///< controller.params of the trials; empty = the base scenario's
  std::string robot;          ///< robot file of the trials; empty = the base scenario's `robot`
  std::string out_dir;
  std::string mbc_exe;
  GroundFamily family;
  double incline_deg = 5;  ///< the pitched and rolled families' plate inclination [deg]
  std::vector<double> periods_s = {2, 3, 4, 5, 6, 8};
  double max_amplitude_m = 1.0;  ///< upper end of the search [m]
  double tolerance_m = 0.02;     ///< width of the final bracket [m]
  /// A trial lasts run_periods periods (of the slowest plate) plus run_extra_s.
  double run_periods = 2.5;
  double run_extra_s = 1.0;
  int jobs = 2;
  int shard_index = 0;  ///< this run computes periods k with k % shard_count == shard_index
  int shard_count = 1;
  bool in_process = true;
};

/// What one trial's summary.json says against the ridden criteria: "" when
/// ridden, else "fell", "slip" or "com_error" (the first that applies).
std::string RiddenVerdict(const nlohmann::json& summary);

struct PeriodResult : SearchResult {  ///< SearchResult's values are amplitudes [m]
  int index = 0;
  double period_s = 0;
  std::string fails_because;  ///< verdict of the trial at falls_at ("" if none failed)
};

/// The base scenario with its pushes removed, its plates moved as `family`
/// at `amplitude_m` and `period_s` (phase 90 deg: at rest at the turning
/// point, so that initial: at_rest is the robot's true state; the opposed
/// family: phases 0 and 180 deg, the plates at their mean and the feet at
/// the nominal stance, initial: with_supports), lasting
/// run_periods periods of the slowest plate plus run_extra_s.
Scenario GroundScenario(const Scenario& base, const GroundOptions& options, double amplitude_m,
                        double period_s);

/// For each period of the shard, in order, the largest ridden amplitude by
/// SearchLargestSurvived over lockstep runs (deterministic). Throws
/// std::runtime_error when the base scenario cannot be read or a trial
/// cannot run.
std::vector<PeriodResult> ComputeGroundEnvelope(
    const GroundOptions& options, const std::function<void(const std::string&)>& progress);

/// The LIPM's bound on the amplitude of a support motion A cos(w t) that the
/// robot rides with its ZMP within d of its feet's centre, starting at rest
/// at the turning point: A_max = d (1 + k) / k, k = w^2 z / g (docs/results.md,
/// Moving ground).
double GroundBoundM(double com_height, double d, double period_s);

/// ground-envelope.json: the options, the ridden criteria, z and d, and per
/// period what the search found and the bound.
nlohmann::json GroundReport(const GroundOptions& options, const std::vector<PeriodResult>& results,
                            double com_height, double d);

}  // namespace mbc::envelope
