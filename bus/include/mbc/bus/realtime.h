#pragma once
// Real-time scheduling for the processes of a run (docs/running.md, "What
// runs where"): the simulator's and the controller's loops at SCHED_FIFO with
// their memory locked, pinned to one CPU; the tools that watch them below
// the normal priority.

#include <string>

namespace mbc::bus {

/// The SCHED_FIFO priority of the simulator's and the controller's threads.
constexpr int kLoopPriority = 80;

/// When priority > 0, asks for mlockall and SCHED_FIFO `priority` for the
/// calling thread; when cpu >= 0, pins it to that CPU (threads it starts
/// afterwards inherit both the policy and the CPU set). Returns one line saying what was granted
/// and what was refused, and why.
std::string RequestRealtime(int priority, int cpu);

/// True when this process may take SCHED_FIFO (root, CAP_SYS_NICE or an
/// rtprio limit): tried on the calling thread and given back at once.
/// Otherwise *why_not says why (the errno text and what is needed).
bool MayScheduleRealtime(std::string* why_not);

/// The CPU the loops of a run are pinned to: the last one when the machine
/// has at least two (the tools then have the others to themselves), else -1.
int LoopCpu();

/// Lowers this process's CPU priority by `nice` (setpriority) unless it runs
/// SCHED_FIFO or SCHED_RR (started by a real-time run, which chose for it).
/// Returns false when the kernel refused.
bool LowerOwnPriority(int nice);

}  // namespace mbc::bus
