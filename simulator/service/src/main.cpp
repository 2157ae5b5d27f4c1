// mbc-sim: the Simbody simulator as an LCM service (docs/simulator.md):
// parses the options, builds the simulator and the service, runs it.

#include <atomic>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>

#include "mbc/bus/channels.h"
#include "mbc/bus/lcm_url.h"
#include "mbc/bus/netns.h"
#include "mbc/bus/realtime.h"
#include "mbc/sim_service/sim_options.h"
#include "mbc/sim_service/sim_service.h"
#include "mbc/simulator/scenario.h"
#include "mbc/simulator/simulator.h"

namespace {

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

std::int64_t RandomRunId() {
  std::random_device rd;
  const std::int64_t id =
      static_cast<std::int64_t>((static_cast<std::uint64_t>(rd()) << 20) ^ rd()) & 0x7fffffffffffLL;
  return id == 0 ? 1 : id;
}

int Main(int argc, char** argv) {
  mbc::sim::SimOptions opt;
  CLI::App app{
      "mbc-sim: Simbody simulator of the mbc biped (publishes MBC_STATE, "
      "MBC_SIM_TRUTH, MBC_SENSORS; applies MBC_COMMAND; takes MBC_PUSH)"};
  mbc::sim::AddSimOptions(&app, &opt);
  CLI11_PARSE(app, argc, argv);

  mbc::Scenario scenario;
  try {
    scenario = mbc::LoadScenario(opt.scenario);
  } catch (const std::exception& e) {
    std::cerr << "mbc-sim: " << e.what() << "\n";
    return 2;
  }
  if (opt.run_id == 0) opt.run_id = RandomRunId();
  if (opt.lcm_url.empty()) opt.lcm_url = mbc::bus::DefaultLcmUrl();
  if (mbc::bus::IsMulticastUrl(opt.lcm_url) && !mbc::bus::IsLoopbackOnlyNetwork() &&
      std::getenv("MBC_ALLOW_HOST_NETWORK") == nullptr) {
    std::cerr << "mbc-sim: refusing to open multicast sockets in a network namespace with "
                 "non-loopback interfaces (IGMP reports would leave the host). Run it through "
                 "`mbc run`, inside `unshare -rn`, or set MBC_ALLOW_HOST_NETWORK=1 on a network of "
                 "your own.\n";
    return 2;
  }
  mbc::sim::SimConfig config = mbc::sim::ConfigFromScenario(scenario);
  std::string error;
  if (!mbc::sim::ApplySimOptions(opt, &config, &error)) {
    std::cerr << "mbc-sim: " << error << "\n";
    return 2;
  }
  std::unique_ptr<mbc::sim::Simulator> sim;
  try {
    sim = mbc::sim::MakeScenarioSimulator(scenario, opt.scenario, config);
  } catch (const std::exception& e) {
    std::cerr << "mbc-sim: " << e.what() << "\n";
    return 2;
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  // Before LCM starts its receive thread and before Run starts the
  // service's: both inherit the policy and the CPU. The loop itself then
  // steps at kSimLoopPriority, below them.
  if (opt.realtime || opt.cpu >= 0) {
    std::cerr << "mbc-sim: "
              << mbc::bus::RequestRealtime(opt.realtime ? mbc::bus::kLoopPriority : 0, opt.cpu)
              << "\n";
  }
  lcm::LCM lcm(opt.lcm_url);
  if (!lcm.good()) {
    std::cerr << "mbc-sim: cannot open LCM with URL '" << opt.lcm_url << "'\n";
    return 2;
  }

  mbc::sim::SimServiceOptions service_opt;
  service_opt.run_id = opt.run_id;
  service_opt.lockstep =
      opt.clock.empty() ? scenario.clock == mbc::ClockMode::kLockstep : opt.clock == "lockstep";
  service_opt.duration_s = opt.duration > 0.0 ? opt.duration : scenario.duration_s;
  service_opt.command_timeout_s = opt.command_timeout;
  service_opt.hold_time_s = opt.hold_time;
  service_opt.stop_after_fall_s = opt.stop_after_fall;
  service_opt.command_channel = opt.command_channel;
  if (opt.realtime) service_opt.loop_priority = mbc::bus::kSimLoopPriority;
  mbc::sim::SimService service(scenario, service_opt, sim.get(), &lcm);
  const int rc = service.Run(&g_stop);
  const std::string summary = service.SummaryJson();
  if (opt.summary.empty()) {
    std::cout << summary << std::endl;
  } else {
    std::ofstream out(opt.summary);
    out << summary << "\n";
  }
  service.Finish();
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  // Anything the start-up or the run did not expect (out of memory, an LCM
  // or filesystem error) ends the process with a message and status 2,
  // never with std::terminate.
  try {
    return Main(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "mbc-sim: " << e.what() << "\n";
  } catch (...) {
    std::cerr << "mbc-sim: unknown exception\n";
  }
  return 2;
}
