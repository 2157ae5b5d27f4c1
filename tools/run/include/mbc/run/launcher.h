#pragma once

#include <atomic>
#include <string>
#include <vector>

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
  /// A fault specification for `mbc faults` (tools/faults): when set, the
  /// injector relays MBC_STATE and MBC_COMMAND, and the controller and the
  /// simulator listen to MBC_STATE_FAULTED and MBC_COMMAND_FAULTED.
  std::string faults;
  /// Start mbc-controller again at once when it dies (a watchdog); without
  /// it, either process dying stops the run.
  bool restart_controller = false;
  /// Wait this long before each restart [s] (tests: how long a gap the robot survives).
  double restart_delay_s = 0;
  /// SCHED_FIFO priority for every process of the run (simulator,
  /// controller, fault injector, logger) and the launcher's own supervision
  /// loop; 0 = none. On a busy machine a realtime run is otherwise a test of
  /// the machine's load.
  int rt_priority = 0;
  /// Extra arguments for the controller and the simulator (tests of their
  /// protections, e.g. --no-stale-guard or --hold-time).
  std::vector<std::string> controller_args;
  std::vector<std::string> sim_args;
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
