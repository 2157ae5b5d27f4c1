#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mbc/simulator/scenario.h"

namespace mbc::envelope {

/// The fractions of the bracket's lower end that SearchLargestSurvived tries
/// by default once the bisection has closed, so that a fall below the
/// bisection's answer is found (survival is not monotonic near the limit).
inline constexpr std::array<double, 4> kProbeFractions = {0.97, 0.94, 0.9, 0.8};

struct EnvelopeOptions {
  std::string scenario_path;     ///< the base scenario (stance, plates, controller)
  std::string robot;             ///< robot file; empty = the base scenario's `robot`
  std::string out_dir;           ///< runs and envelope.json go here
  std::string mbc_exe;           ///< the mbc executable that runs each trial
  int directions = 16;           ///< evenly spaced horizontal push directions
  double push_duration_s = 0.1;  ///< [s]
  double push_start_s = 1.0;     ///< [s]
  std::string body;  ///< link pushed, or "com"; the caller sets it (the robot file's push_body)
  double max_impulse_ns = 60;  ///< upper end of the search [N s]
  double tolerance_ns = 0.5;   ///< bisection stops when the bracket is this narrow [N s]
  /// Fractions of the answer tried once the bracket has closed (SearchLargestSurvived).
  std::vector<double> probe_fractions{kProbeFractions.begin(), kProbeFractions.end()};
  int jobs = 2;          ///< trials run at once (one direction each)
  std::string mode;      ///< controller.mode of the trials; empty = the base scenario's
  std::string strategy;  ///< controller.strategy of the trials; empty = the base scenario's
  std::string params;    ///< controller.params of the trials; empty = the base scenario's
  /// This run computes only the directions k with k % shard_count == shard_index,
  /// so that shards of one envelope run anywhere and MergeReports joins them.
  int shard_index = 0;
  int shard_count = 1;
  /// Each trial is `mbc run --in-process` (simulator, controller and logger
  /// in one process); false: `mbc run`'s processes on a private LCM bus.
  /// Both give the same command stream, so the same envelope.
  bool in_process = true;
};

/// What a search for the largest survivable impulse found, from the trials it made.
struct SearchResult {
  double impulse_ns = 0;  ///< largest impulse survived with every smaller trial survived [N s]
  double falls_at_ns =
      0;  ///< smallest impulse that fell (the search's upper end if none did) [N s]
  double largest_survived_ns = 0;  ///< largest impulse survived by any trial [N s]
  bool monotonic = true;           ///< false when a trial survived above one that fell
  int trials = 0;
};

struct DirectionResult : SearchResult {
  int index = 0;         ///< k of angle 2 pi k / directions
  double angle_rad = 0;  ///< push direction, 0 = forward (+x), pi/2 = left (+y)
};

/// The largest impulse in [0, max_impulse_ns] that survives, by bisection
/// until the bracket is `tolerance_ns` wide, then trials at
/// `probe_fractions` (each in (0, 1); empty: none) of its lower end, in
/// their order; a probe that falls becomes the new upper end and the bisection
/// resumes below it (at most `max_restarts` times). `survives(impulse)` runs
/// one trial; it returns 1 survived, 0 fell, anything else stops the search
/// (returned as false). `progress` (may be empty) sees the bracket after
/// every trial. No impulse is tried twice.
bool SearchLargestSurvived(
    double max_impulse_ns, double tolerance_ns, const std::function<int(double)>& survives,
    const std::function<void(const SearchResult&)>& progress, SearchResult* result,
    const std::vector<double>& probe_fractions = std::vector<double>(kProbeFractions.begin(),
                                                                     kProbeFractions.end()),
    int max_restarts = 8);

/// Parses --probes: "none" (no probes) or fractions separated by commas, each
/// in (0, 1), into *fractions sorted from the largest down. Returns false,
/// leaving *fractions unchanged, when text is not of that form.
bool ParseProbeFractions(const std::string& text, std::vector<double>* fractions);

/// The scenario as YAML text that LoadScenario reads back to the same
/// Scenario (lockstep; doubles to 17 digits).
std::string ScenarioYaml(const Scenario& scenario);

/// Runs one trial: writes `yaml_text` to dir/trial.yaml and runs `mbc_exe
/// run` on it into dir/run (in-process unless `in_process` is false), its
/// output in dir/trial.log. Returns 1 survived, 0 fell; otherwise -1 with
/// *error saying why.
int RunTrial(const std::string& mbc_exe, bool in_process, const std::string& dir,
             const std::string& yaml_text, std::string* error);

/// Calls work(n) for n in [0, count) on `jobs` threads, each taking the next
/// n; a work(n) that returns false stops its thread.
void ForEachParallel(int count, int jobs, const std::function<bool(int)>& work);

/// The scenario with its pushes replaced by one push of `force_n` (world) on
/// `body` at its CoM from `start_s` for `duration_s`, as YAML text.
std::string ScenarioWithPush(const Scenario& base, const std::array<double, 3>& force_n,
                             const std::string& body, double start_s, double duration_s);

/// For each direction of the shard (all directions when shard_count is 1),
/// in order of index, the largest survivable push impulse by bisection on
/// [0, max_impulse], each trial a lockstep `mbc run` (in-process unless
/// options.in_process is false; deterministic, so the
/// same options give the same numbers, whichever shard or machine runs
/// them). `progress` is called after each trial. Throws std::runtime_error
/// when the base scenario cannot be read or a trial cannot run.
std::vector<DirectionResult> ComputeEnvelope(
    const EnvelopeOptions& options, const std::function<void(const std::string&)>& progress);

/// The instantaneous capture bound (LIPM, Hof's capture point) for an
/// impulse in direction angle: the CoM may gain at most dv = d sqrt(g / z),
/// d the distance from the CoM's ground point to the edge of the support
/// rectangle (half extents half_x, half_y around it) in that direction, so
/// the impulse is m dv [N s].
double CaptureBoundNs(double mass, double com_height, double angle_rad, double half_x,
                      double half_y);

/// The ankle-strategy bound for a push of constant force lasting
/// `duration_s`: with the CoP held at the support's edge d from the start of
/// the push, the LIPM's divergent component of motion ξ = x + ẋ/ω obeys
/// ξ̇ = ω(ξ − d) + F/(m ω) and must end the push at most at d, which bounds
/// the impulse F T by m ω d · ωT / (1 − e^(−ωT)), ω = √(g/z) [N s]
/// (docs/results.md derives it). It tends to CaptureBoundNs as the duration
/// goes to zero (1.17× it at 0.1 s on the biped, z = 0.92 m).
double AnkleBoundNs(double mass, double com_height, double angle_rad, double half_x, double half_y,
                    double duration_s);

/// envelope.json: the options (probe_fractions among them), and per direction what the search found
/// (impulse_ns, falls_at_ns, largest_survived_ns, monotonic), the
/// instantaneous capture bound and the ankle-strategy bound for the push's
/// duration. A shard's report says which shard it is ("shard": "K/N")
/// and holds only its directions.
nlohmann::json EnvelopeReport(const EnvelopeOptions& options,
                              const std::vector<DirectionResult>& results, double mass,
                              double com_height, double half_x, double half_y);

/// Parses "K/N" (0 <= K < N) into options->shard_index and shard_count.
/// Returns false, leaving options unchanged, when text is not of that form.
bool ParseShard(const std::string& text, EnvelopeOptions* options);

/// The report of the whole envelope from the reports of its shards
/// (`names` label them in errors): every field but "shard" and `list_key`
/// ("directions") must agree, and the shards' entries of `list_key` must
/// cover every index in [0, report[total_key]) once. The result equals the
/// report of a single run with the same options. Throws std::runtime_error
/// naming the shard and the mismatch.
nlohmann::json MergeReports(const std::vector<nlohmann::json>& shards,
                            const std::vector<std::string>& names,
                            const std::string& list_key = "directions",
                            const std::string& total_key = "directions_total");

/// MergeReports of the report files `paths` (labelled by their paths).
/// Throws std::runtime_error naming a file that is not JSON, or the mismatch.
nlohmann::json MergeReportFiles(const std::vector<std::string>& paths,
                                const std::string& list_key = "directions",
                                const std::string& total_key = "directions_total");

}  // namespace mbc::envelope
