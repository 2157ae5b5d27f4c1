#pragma once
// Real-time scheduling for the processes of a run (docs/running.md, "What
// runs where"): the simulator's and the controller's loops at SCHED_FIFO with
// their memory locked, pinned to one CPU; the tools that watch them below
// the normal priority.

#include <string>

namespace mbc::bus {

/// The SCHED_FIFO priority of the controller's threads and of the threads
/// that carry messages (LCM's receive threads, the simulator's receive thread).
constexpr int kLoopPriority = 80;

/// The SCHED_FIFO priority of the simulator's stepping loop: below
/// kLoopPriority. A simulator behind its schedule steps back to back without
/// sleeping; at one priority on one CPU, SCHED_FIFO would give neither the
/// controller nor the simulator's own receive thread the CPU until it caught
/// up, and no command would reach the robot meanwhile.
constexpr int kSimLoopPriority = kLoopPriority - 1;

/// When priority > 0, asks for mlockall and SCHED_FIFO `priority` for the
/// calling thread; when cpu >= 0, pins it to that CPU (threads it starts
/// afterwards inherit both the policy and the CPU set). Returns one line saying what was granted
/// and what was refused, and why.
std::string RequestRealtime(int priority, int cpu);

/// When the calling thread runs SCHED_FIFO, sets its priority to `priority`
/// (threads it started keep theirs) and returns the one it had; otherwise
/// changes nothing and returns 0.
int SetOwnFifoPriority(int priority);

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
