#pragma once

#include <atomic>
#include <string>

namespace mbc::run {

struct LaunchOptions {
  std::string scenario_path;
  std::string out_dir;            ///< where summary.json and log.lcm go
  std::string bus = "private";    ///< private (a new namespace) or host
  bool realtime = false;          ///< force the realtime clock
  std::string lcm_url;            ///< empty: the mbc default
  bool quiet = false;             ///< no progress line
  bool print_commands_only = false;  ///< print the command lines and exit
  std::string sim_exe;            ///< paths of the processes to start
  std::string controller_exe;
  /// The logger: `mbc record --builtin` (this executable) by default, or
  /// lcm-logger, whose LCM queue of 30 messages per subscription dropped most
  /// of a 200 ms backlog when the machine was busy.
  bool use_lcm_logger = false;
  /// Frames of the run through Simbody's visualizer under Xvfb
  /// (DIR/snapshots.png); 0 = none. The simulator then runs at real time.
  int snapshots = 0;
  std::string logger_exe = "lcm-logger";
};

/// Exit statuses of `mbc run` (DESIGN.md): survived, fell, usage or configuration error.
constexpr int kRunSurvived = 0;
constexpr int kRunFell = 1;
constexpr int kRunConfigError = 2;

/// Runs one scenario end to end: a private bus, mbc-sim, mbc-controller and
/// lcm-logger, progress on stderr, everything stopped at the end (or when
/// *interrupt becomes true, or when a process dies), then DIR/summary.json
/// from DIR/log.lcm. Returns one of the statuses above.
int RunScenario(const LaunchOptions& options, const std::atomic<bool>* interrupt);

}  // namespace mbc::run
