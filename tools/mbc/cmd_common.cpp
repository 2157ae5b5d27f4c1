#include "cmd_common.h"

#include <sys/prctl.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>
#include <utility>

#include "mbc/bus/lcm_url.h"
#include "mbc/bus/netns.h"
#include "mbc/bus/realtime.h"
#include "mbc/run/private_bus.h"

namespace mbc::cli {
namespace {
std::atomic<bool> g_interrupt{false};
void OnInterrupt(int) { g_interrupt = true; }
}  // namespace

const std::atomic<bool>* InterruptFlag() { return &g_interrupt; }

void RequestInterrupt() { g_interrupt = true; }

void CatchInterrupts() {
  std::signal(SIGINT, OnInterrupt);
  std::signal(SIGTERM, OnInterrupt);
}

void AddStopWithOption(CLI::App* app, int* parent_pid) {
  app->add_option("--stop-with", *parent_pid,
                  "Stop as on Ctrl-C when this process (the parent) ends (mbc run passes its own)");
}

void StopWithParent(int parent_pid) {
  if (parent_pid <= 0) return;
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  // A parent that died before the prctl: this process was already re-parented.
  if (getppid() != parent_pid) raise(SIGTERM);
}

void AddBusOptions(CLI::App* app, BusOptions* options) {
  app->add_option(
      "--bus", options->bus,
      "Bus to attach to: NAME of a private bus (printed by `mbc run`), pid:PID, or host "
      "(the machine's network; only on a network of your own)");
  app->add_option(
      "--lcm-url", options->lcm_url,
      "LCM URL (default: $LCM_DEFAULT_URL or " + std::string(bus::kDefaultLcmUrl) + ")");
}

std::string AttachBus(const BusOptions& options, const std::string& tool) {
  if (!options.bus.empty()) {
    try {
      run::AttachToBus(options.bus);
    } catch (const std::exception& e) {
      throw UsageError(tool + ": --bus " + options.bus + ": " + e.what());
    }
  }
  std::string url = options.lcm_url.empty() ? bus::DefaultLcmUrl() : options.lcm_url;
  if (bus::IsMulticastUrl(url) && options.bus != "host" && !bus::IsLoopbackOnlyNetwork()) {
    throw UsageError(
        tool +
        ": refusing to open LCM multicast in a network namespace with non-loopback "
        "interfaces (IGMP reports would leave the host). Attach to a private bus with "
        "--bus NAME (`mbc run` prints it), or pass --bus host on a network of your own.");
  }
  return url;
}

void AddNiceOption(Command* command, const std::string& tool) {
  auto nice = std::make_shared<int>(10);
  command->app
      ->add_option("--nice", *nice,
                   "Lower this tool's CPU priority by N (nice) so that it cannot take the "
                   "simulator's and the controller's CPU; 0 keeps it")
      ->check(CLI::Range(0, 19))
      ->capture_default_str();
  command->run = [nice, tool, run = std::move(command->run)]() {
    if (!bus::LowerOwnPriority(*nice)) {
      std::fprintf(stderr, "%s: --nice %d refused: %s\n", tool.c_str(), *nice,
                   std::strerror(errno));
    }
    return run();
  };
}

}  // namespace mbc::cli
