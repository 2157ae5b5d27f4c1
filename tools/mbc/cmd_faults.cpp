// mbc faults: the seeded fault injector between mbc-sim and mbc-controller.
#include <memory>

#include "cmd_common.h"
#include "mbc/faults/fault_injector.h"

namespace mbc::cli {

Command AddFaultsCommand(CLI::App* parent) {
  struct Options {
    BusOptions bus;
    std::string spec;
    faults::InjectorOptions injector = faults::DefaultInjectorOptions();
    int parent_pid = 0;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* app = parent->add_subcommand(
      "faults",
      "Relay MBC_STATE to MBC_STATE_FAULTED and MBC_COMMAND to MBC_COMMAND_FAULTED, dropping, "
      "delaying, duplicating, reordering, corrupting and blacking out messages as SPEC says "
      "(seeded), and with sensor faults MBC_SENSORS to MBC_SENSORS_FAULTED, freezing, "
      "saturating or NaN-ing a sensor in a window; `mbc run --faults SPEC` starts it between "
      "the simulator and the controller");
  app->add_option(
         "spec", opt->spec,
         "Faults, e.g. state.drop=0.1,command.jitter=0-5ms,state.blackout=2.0+0.05,seed=7 "
         "(LINK.drop|duplicate|reorder|corrupt=P, LINK.delay=D, LINK.jitter=MIN-MAX, "
         "LINK.blackout=START+LENGTH of simulation time; LINK is state or command; "
         "sensors.SENSOR.freeze|nan=START+LENGTH, sensors.SENSOR.saturate=START+LENGTH[@LEVEL]; "
         "SENSOR is gyro, accel, encoders, ft_left or ft_right), or a YAML file with the "
         "same items")
      ->required();
  app->add_option("--state-in", opt->injector.in_channel[0], "Channel the states come on")
      ->capture_default_str();
  app->add_option("--state-out", opt->injector.out_channel[0], "Channel to hand the states on to")
      ->capture_default_str();
  app->add_option("--command-in", opt->injector.in_channel[1], "Channel the commands come on")
      ->capture_default_str();
  app->add_option("--command-out", opt->injector.out_channel[1],
                  "Channel to hand the commands on to")
      ->capture_default_str();
  app->add_option("--sensors-in", opt->injector.sensors_in_channel,
                  "Channel the sensor samples come on (with sensor faults)")
      ->capture_default_str();
  app->add_option("--sensors-out", opt->injector.sensors_out_channel,
                  "Channel to hand the sensor samples on to (with sensor faults)")
      ->capture_default_str();
  app->add_option("--duration", opt->injector.duration_s,
                  "Stop after this long; 0 = until Ctrl-C [s]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app->add_option("--summary", opt->injector.summary_path,
                  "At exit, write the counters here (JSON)");
  app->add_flag("--quiet", opt->injector.quiet, "Only the counters at the end");
  AddBusOptions(app, &opt->bus);
  AddStopWithOption(app, &opt->parent_pid);
  return {app, [opt]() {
            try {
              opt->injector.spec = faults::ParseFaultSpec(opt->spec);
            } catch (const faults::FaultSpecError& e) {
              throw UsageError(std::string("mbc faults: ") + e.what());
            }
            for (int i = 0; i < faults::kNumLinks; ++i) {
              for (int j = 0; j < faults::kNumLinks; ++j) {
                if (opt->injector.in_channel[i] == opt->injector.out_channel[j]) {
                  throw UsageError("mbc faults: channel " + opt->injector.in_channel[i] +
                                   " is both read and written (it would relay its own output)");
                }
              }
            }
            if (opt->injector.spec.any_sensor() &&
                opt->injector.sensors_in_channel == opt->injector.sensors_out_channel) {
              throw UsageError("mbc faults: channel " + opt->injector.sensors_in_channel +
                               " is both read and written (it would relay its own output)");
            }
            opt->injector.lcm_url = AttachBus(opt->bus, "mbc faults");
            CatchInterrupts();
            StopWithParent(opt->parent_pid);
            return faults::RunFaultInjector(opt->injector, InterruptFlag());
          }};
}

}  // namespace mbc::cli
