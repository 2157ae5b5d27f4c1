#pragma once

#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "mbc/run/controller_config.h"
#include "mbc/simulator/scenario.h"

namespace mbc::run {

struct LaunchOptions {
  std::string scenario_path;
  std::string robot;                 ///< robot file; "" = the scenario's `robot` or the default
  std::string out_dir;               ///< where summary.json and log.lcm go
  std::string bus = "private";       ///< private (a new namespace) or host
  bool realtime = false;             ///< force the realtime clock
  std::string lcm_url;               ///< empty: the mbc default
  bool quiet = false;                ///< no progress line
  bool print_commands_only = false;  ///< print the command lines and exit
  std::string sim_exe;               ///< paths of the processes to start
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
  /// Realtime runs: the simulator's and the controller's loops at SCHED_FIFO
  /// (bus::kLoopPriority; the simulator's stepping loop bus::kSimLoopPriority)
  /// with memory locked, pinned to bus::LoopCpu(), when
  /// this process may (root or CAP_SYS_NICE); otherwise said once.
  bool rt_scheduling = true;
  /// Extra arguments for the controller and the simulator (tests of their
  /// protections, e.g. --no-stale-guard or --hold-time).
  std::vector<std::string> controller_args;
  std::vector<std::string> sim_args;
  /// The simulator, the controller and the logger in this one process on
  /// memq:// (in_process.h): lockstep only, no fault injector, snapshots,
  /// restarts or processes' options but the simulator's --integrator,
  /// --accuracy, --sensors, --sensor-preset and --sensor-seed.
  bool in_process = false;
  /// "true" or "estimated": overrides the scenario's controller.state; empty
  /// keeps it.
  std::string state;
};

/// Exit statuses of `mbc run` (DESIGN.md): survived, fell, usage or configuration error.
constexpr int kRunSurvived = 0;
constexpr int kRunFell = 1;
constexpr int kRunConfigError = 2;

/// One process of a run: what it is called in messages, its command line,
/// the file its stdout and stderr go to.
struct ProcessPlan {
  std::string name;
  std::vector<std::string> argv;  ///< empty: the process is not part of the run
  std::string log_file;
};

/// A run resolved before anything starts: the scenario, the robot, the
/// controller's configuration and every process's command line.
struct RunPlan {
  Scenario scenario;
  std::string scenario_path;
  std::string robot_file;              ///< the robot (its file), also the summary's
  ControllerConfig controller_config;  ///< what mbc-controller is told (ControllerArgs)
  bool realtime = false;               ///< the realtime clock (scenario or --realtime)
  /// Realtime: what the loops run at ("SCHED_FIFO 80, ..." or why not); empty in lockstep.
  std::string scheduling;
  std::int64_t run_id = 0;
  std::string run_id_hex;  ///< run_id in hexadecimal, as printed
  std::string bus_name;    ///< the named namespace of a private bus, mbc-<run id>
  std::string url;         ///< the LCM URL of every process
  std::string out_dir;
  std::string log_path, sim_summary_path, controller_summary_path, faults_summary_path;
  ProcessPlan logger, faults, controller, sim;  ///< started in this order; faults may be empty
};

/// A scenario, its parameters or a --faults specification that cannot be
/// used; what() is the message (file, key and value where they apply).
class PlanError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What happened while a plan ran, for ReportRun.
struct RunOutcome {
  std::string failure;  ///< empty: the simulator ran to its end and every process lived
  std::vector<std::pair<std::string, double>> restarts;  ///< (why, sim time) per controller restart
  double wall_time_s = 0;
  std::string snapshots;  ///< the strip of --snapshots; empty: none taken
  bool took_snapshots = false;
};

/// Writes DIR/summary.json (SummarizeLog of the plan's log with the
/// processes' summary files) and prints its lines on stdout. Returns
/// kRunSurvived or kRunFell.
int ReportRun(const RunPlan& plan, const RunOutcome& outcome);

/// Resolves `options` into a plan for run `run_id` (nothing is created or
/// started). `self` is the mbc executable (the built-in logger and the fault
/// injector are its subcommands). Throws PlanError.
RunPlan PlanRun(const LaunchOptions& options, std::int64_t run_id, const std::string& self);

/// Runs one scenario end to end: a private bus, mbc-sim, mbc-controller and
/// the logger, progress on stderr, everything stopped at the end (or when
/// *interrupt becomes true, or when a process dies), then DIR/summary.json
/// from DIR/log.lcm; or, with options.in_process, RunInProcess and the same
/// summary. Returns one of the statuses above.
int RunScenario(const LaunchOptions& options, const std::atomic<bool>* interrupt);

}  // namespace mbc::run
