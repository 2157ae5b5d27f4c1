#include "mbc/sim_service/sim_options.h"

#include <algorithm>
#include <exception>

#include <CLI/CLI.hpp>

#include "mbc/simulator/sensors.h"

namespace mbc {
namespace sim {

void AddSimOptions(CLI::App* app, SimOptions* opt) {
  app->add_option("scenario", opt->scenario, "scenario YAML file")->required();
  app->add_option("--robot", opt->robot,
                  "robot file (docs/model.md); overrides the scenario's `robot` (default: "
                  "config/robots/biped.yaml)")
      ->check(CLI::ExistingFile);
  app->add_option("--clock", opt->clock, "override the scenario clock")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app->add_option("--lcm-url", opt->lcm_url,
                  "LCM URL (default: $LCM_DEFAULT_URL, else the mbc bus)");
  app->add_option("--command-channel", opt->command_channel,
                  "channel to take commands from (MBC_COMMAND_FAULTED behind `mbc faults`)")
      ->capture_default_str();
  app->add_option("--run-id", opt->run_id, "run id stamped on every message (default: random)");
  app->add_option("--duration", opt->duration, "override the scenario duration [s]");
  app->add_option("--command-timeout", opt->command_timeout,
                  "stop when the controller is silent this long [s]")
      ->default_val(5.0)
      ->check(CLI::PositiveNumber);
  app->add_option("--stop-after-fall", opt->stop_after_fall,
                  "End the run this long after a link other than the soles first touches "
                  "anything (the robot has fallen; the run has failed either way); default: run "
                  "to the end [s]")
      ->check(CLI::NonNegativeNumber);
  app->add_option("--hold-time", opt->hold_time,
                  "realtime: longest a command is held (by the age of the state it answers) "
                  "before zero torque, i.e. joint damping only [s]")
      ->default_val(0.02)
      ->check(CLI::NonNegativeNumber);
  app->add_option("--summary", opt->summary, "write the final JSON summary here instead of stdout");
  app->add_option("--integrator", opt->integrator,
                  "rk3 | rk-merson | semi-explicit-euler2 | cpodes")
      ->default_val("rk3");
  app->add_option("--accuracy", opt->accuracy, "integrator accuracy")->default_val(1e-3);
  app->add_flag("--visualize", opt->visualize, "open Simbody's visualizer");
  app->add_flag("--realtime", opt->realtime,
                "ask for SCHED_FIFO 80 and mlockall for the simulation and receive threads "
                "(says what was granted)");
  app->add_option("--cpu", opt->cpu, "pin the simulation and receive threads to this CPU")
      ->check(CLI::NonNegativeNumber);
  app->add_option("--sensors", opt->sensors,
                  "sensors file: IMU placement, seed and noise presets (default: "
                  "config/sensors.yaml)");
  app->add_option("--sensor-preset", opt->sensor_preset,
                  "preset of the sensors file to use (default: the file's `preset`), e.g. "
                  "ideal, realistic, noisy3x");
  app->add_option("--sensor-seed", opt->sensor_seed,
                  "seed of the sensor noise (default: the file's `seed`)")
      ->check(CLI::NonNegativeNumber)
      ->each([opt](const std::string&) { opt->sensor_seed_given = true; });
}

bool ParseSimOptions(const std::vector<std::string>& args, SimOptions* opt,
                     std::vector<std::string>* given, std::string* error) {
  CLI::App app;
  AddSimOptions(&app, opt);
  // CLI11 takes the arguments last first; the scenario is not among them.
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  reversed.push_back("(scenario)");
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    *error = e.what();
    return false;
  }
  given->clear();
  for (const CLI::Option* o : app.get_options()) {
    if (o->count() > 0 && !o->get_lnames().empty()) given->push_back("--" + o->get_lnames()[0]);
  }
  return true;
}

bool ApplySimOptions(const SimOptions& opt, SimConfig* config, std::string* error) {
  if (!ParseIntegratorKind(opt.integrator, &config->integrator)) {
    *error = "--integrator: " + opt.integrator + ": unknown integrator";
    return false;
  }
  config->accuracy = opt.accuracy;
  config->visualize = opt.visualize;
  if (!opt.robot.empty()) config->robot_file = opt.robot;
  try {
    config->sensors = LoadSensorConfig(
        opt.sensors.empty() ? DefaultSensorConfigPath() : opt.sensors, opt.sensor_preset);
  } catch (const std::exception& e) {
    *error = e.what();
    return false;
  }
  if (opt.sensor_seed_given) config->sensors.seed = opt.sensor_seed;
  return true;
}

}  // namespace sim
}  // namespace mbc
