#pragma once

#include <atomic>
#include <string>

#include "mbc/run/launcher.h"

namespace mbc::run {

/// Why `options` cannot run in-process, or an empty string: in-process runs
/// are lockstep, with neither a fault injector, snapshots, controller
/// restarts, a SCHED_FIFO priority, another logger or bus, nor options for
/// the processes but the simulator's --integrator, --accuracy and sensor
/// options (--sensors, --sensor-preset, --sensor-seed).
std::string InProcessRefusal(const LaunchOptions& options, const RunPlan& plan);

/// Runs `plan` in this process: one lcm::LCM on memq:// carries the
/// simulator (sim::SimService), the controller (ControllerService without its
/// I/O thread) and a record::LogWriter onto plan.log_path, the same encoded
/// messages on the same channels as a run of processes, driven in lockstep
/// (state k published, the queue handled until the controller's command
/// answers it, one period integrated). Writes plan.sim_summary_path and
/// plan.controller_summary_path as the processes would. The outcome is for
/// ReportRun; *interrupt (may be null) stops the run.
RunOutcome RunInProcess(const RunPlan& plan, const LaunchOptions& options,
                        const std::atomic<bool>* interrupt);

}  // namespace mbc::run
