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
#include "mbc/sim_service/sim_service.h"
#include "mbc/simulator/scenario.h"
#include "mbc/simulator/simulator.h"

namespace {

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

struct Options {
  std::string scenario;
  std::string clock;
  std::string lcm_url;
  std::string command_channel = mbc::bus::kCommandChannel;
  std::int64_t run_id = 0;
  double duration = -1.0;
  double command_timeout = 5.0;
  double hold_time = 0.02;
  bool visualize = false;
  std::string summary;
  std::string integrator = "rk3";
  double accuracy = 1e-3;
  bool realtime = false;
  int cpu = -1;
  std::string sensors;
  std::string sensor_preset;
  std::uint64_t sensor_seed = 0;
  bool sensor_seed_given = false;
};

std::int64_t RandomRunId() {
  std::random_device rd;
  const std::int64_t id =
      static_cast<std::int64_t>((static_cast<std::uint64_t>(rd()) << 20) ^ rd()) & 0x7fffffffffffLL;
  return id == 0 ? 1 : id;
}

int Main(int argc, char** argv) {
  Options opt;
  CLI::App app{
      "mbc-sim: Simbody simulator of the mbc biped (publishes MBC_STATE, "
      "MBC_SIM_TRUTH, MBC_SENSORS; applies MBC_COMMAND; takes MBC_PUSH)"};
  app.add_option("scenario", opt.scenario, "scenario YAML file")->required();
  app.add_option("--clock", opt.clock, "override the scenario clock")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--lcm-url", opt.lcm_url, "LCM URL (default: $LCM_DEFAULT_URL, else the mbc bus)");
  app.add_option("--command-channel", opt.command_channel,
                 "channel to take commands from (MBC_COMMAND_FAULTED behind `mbc faults`)")
      ->capture_default_str();
  app.add_option("--run-id", opt.run_id, "run id stamped on every message (default: random)");
  app.add_option("--duration", opt.duration, "override the scenario duration [s]");
  app.add_option("--command-timeout", opt.command_timeout,
                 "stop when the controller is silent this long [s]")
      ->default_val(5.0)
      ->check(CLI::PositiveNumber);
  app.add_option("--hold-time", opt.hold_time,
                 "realtime: longest a command is held (by the age of the state it answers) "
                 "before zero torque, i.e. joint damping only [s]")
      ->default_val(0.02)
      ->check(CLI::NonNegativeNumber);
  app.add_option("--summary", opt.summary, "write the final JSON summary here instead of stdout");
  app.add_option("--integrator", opt.integrator, "rk3 | rk-merson | semi-explicit-euler2 | cpodes")
      ->default_val("rk3");
  app.add_option("--accuracy", opt.accuracy, "integrator accuracy")->default_val(1e-3);
  app.add_flag("--visualize", opt.visualize, "open Simbody's visualizer");
  app.add_flag("--realtime", opt.realtime,
               "ask for SCHED_FIFO 80 and mlockall for the simulation and receive threads "
               "(says what was granted)");
  app.add_option("--cpu", opt.cpu, "pin the simulation and receive threads to this CPU")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--sensors", opt.sensors,
                 "sensors file: IMU placement, seed and noise presets (default: "
                 "config/sensors.yaml)");
  app.add_option("--sensor-preset", opt.sensor_preset,
                 "preset of the sensors file to use (default: the file's `preset`), e.g. ideal, "
                 "realistic, noisy3x");
  CLI::Option* seed_option = app.add_option("--sensor-seed", opt.sensor_seed,
                                            "seed of the sensor noise (default: the "
                                            "file's `seed`)");
  CLI11_PARSE(app, argc, argv);
  opt.sensor_seed_given = seed_option->count() > 0;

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
  try {
    config.sensors = mbc::sim::LoadSensorConfig(
        opt.sensors.empty() ? mbc::sim::DefaultSensorConfigPath() : opt.sensors, opt.sensor_preset);
  } catch (const std::exception& e) {
    std::cerr << "mbc-sim: " << e.what() << "\n";
    return 2;
  }
  if (opt.sensor_seed_given) config.sensors.seed = opt.sensor_seed;
  config.visualize = opt.visualize;
  config.accuracy = opt.accuracy;
  if (!mbc::sim::ParseIntegratorKind(opt.integrator, &config.integrator)) {
    std::cerr << "mbc-sim: --integrator: " << opt.integrator << ": unknown integrator\n";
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
  // service's: both inherit the policy and the CPU.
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
  service_opt.command_channel = opt.command_channel;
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
