#pragma once

#include <atomic>
#include <functional>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

namespace mbc::cli {

/// Exit status of a usage or configuration error.
constexpr int kUsageError = 2;

/// A usage or configuration error with a message for the user.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A subcommand: registered before parsing, run() after it when app->parsed().
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

/// One per tools/mbc/cmd_NAME.cpp.
Command AddRecordCommand(CLI::App* parent);
Command AddExportCommand(CLI::App* parent);
Command AddReplayCommand(CLI::App* parent);
Command AddMonitorCommand(CLI::App* parent);
Command AddSpyCommand(CLI::App* parent);
Command AddPlotCommand(CLI::App* parent);
Command AddFaultsCommand(CLI::App* parent);

/// --nice N (default 10) for a tool that watches a run (monitor, spy,
/// record, replay, plot): its run() first lowers the process's CPU priority
/// by N (bus::LowerOwnPriority), so that it cannot take the simulator's and
/// the controller's CPU. mbc run gives its own logger --nice 0.
void AddNiceOption(Command* command, const std::string& tool);

/// `mbc run --plot`: the figures of the run just made (out_dir empty: runs/NAME).
int PlotAfterRun(const std::string& scenario_path, const std::string& out_dir);

/// Set by SIGINT/SIGTERM for the commands that run until interrupted.
const std::atomic<bool>* InterruptFlag();
/// Installs the SIGINT/SIGTERM handlers that set InterruptFlag().
void CatchInterrupts();
/// Sets InterruptFlag() (a quit key).
void RequestInterrupt();
/// --stop-with PID: stop as on Ctrl-C when process PID, the parent, ends.
/// mbc run passes its own pid to the logger and the fault injector, which it
/// starts by posix_spawn and so cannot give a parent-death signal itself.
void AddStopWithOption(CLI::App* app, int* parent_pid);
/// For --stop-with: asks for SIGTERM when the parent dies (after
/// CatchInterrupts), and sends it at once when the parent is no longer `parent_pid`.
void StopWithParent(int parent_pid);

/// --bus and --lcm-url of every tool that opens LCM.
struct BusOptions {
  std::string bus;      ///< NAME (of /run/netns), pid:PID, host, or empty: stay where we are
  std::string lcm_url;  ///< empty: the mbc default (large receive buffer)
};

void AddBusOptions(CLI::App* app, BusOptions* options);

/// Moves this process (before any thread starts) into the bus and returns
/// the LCM URL to open. Without --bus a multicast URL is refused unless the
/// process already is in a loopback-only network namespace. Throws UsageError.
std::string AttachBus(const BusOptions& options, const std::string& tool);

}  // namespace mbc::cli
