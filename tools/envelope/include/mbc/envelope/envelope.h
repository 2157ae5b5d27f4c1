#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mbc/simulator/scenario.h"

namespace mbc::envelope {

struct EnvelopeOptions {
  std::string scenario_path;     ///< the base scenario (stance, plates, controller)
  std::string out_dir;           ///< runs and envelope.json go here
  std::string mbc_exe;           ///< the mbc executable that runs each trial
  int directions = 16;           ///< evenly spaced horizontal push directions
  double push_duration_s = 0.1;  ///< [s]
  double push_start_s = 1.0;     ///< [s]
  std::string body = "torso";
  double max_impulse_ns = 60;    ///< upper end of the search [N s]
  double tolerance_ns = 0.5;     ///< bisection stops when the bracket is this narrow [N s]
  int jobs = 2;                  ///< trials run at once (one direction each)
  std::string mode;              ///< controller.mode of the trials; empty = the base scenario's
  std::string strategy;          ///< controller.strategy of the trials; empty = the base scenario's
  std::string params;            ///< controller.params of the trials; empty = the base scenario's
};

struct DirectionResult {
  double angle_rad = 0;      ///< push direction, 0 = forward (+x), pi/2 = left (+y)
  double impulse_ns = 0;     ///< largest impulse that survived [N s]
  double falls_at_ns = 0;    ///< smallest impulse that fell [N s]
  int trials = 0;
};

/// The scenario with its pushes replaced by one push of `force_n` (world) on
/// `body` at its CoM from `start_s` for `duration_s`, as YAML text.
std::string ScenarioWithPush(const Scenario& base, const std::array<double, 3>& force_n,
                             const std::string& body, double start_s, double duration_s);

/// For each direction, the largest survivable push impulse by bisection on
/// [0, max_impulse], each trial a lockstep `mbc run` (deterministic, so the
/// same options give the same numbers). `progress` is called after each
/// trial. Throws std::runtime_error when the base scenario cannot be read or
/// a trial cannot run.
std::vector<DirectionResult> ComputeEnvelope(const EnvelopeOptions& options,
                                             const std::function<void(const std::string&)>& progress);

/// The ankle-strategy capture bound (LIPM, Hof's capture point) for an
/// impulse in direction angle: the CoM may gain at most dv = d sqrt(g / z),
/// d the distance from the CoM's ground point to the edge of the support
/// rectangle (half extents half_x, half_y around it) in that direction, so
/// the impulse is m dv [N s].
double CaptureBoundNs(double mass, double com_height, double angle_rad, double half_x,
                      double half_y);

/// envelope.json: the options, and per direction the bound found and the
/// capture bound.
nlohmann::json EnvelopeReport(const EnvelopeOptions& options,
                              const std::vector<DirectionResult>& results, double mass,
                              double com_height, double half_x, double half_y);

}  // namespace mbc::envelope
