#pragma once
// mbc-sim's command-line options, declared in one place: mbc-sim parses its
// argv with them, and an in-process run (`mbc run --in-process`) parses its
// --sim-arg list with the same parser, so that the two read every option
// alike (docs/simulator.md, The process).

#include <cstdint>
#include <string>
#include <vector>

#include "mbc/bus/channels.h"
#include "mbc/simulator/simulator.h"

namespace CLI {
class App;
}

namespace mbc {
namespace sim {

struct SimOptions {
  std::string scenario;
  std::string robot;  ///< robot file; "" = the scenario's `robot` (or the default)
  std::string clock;
  std::string lcm_url;
  std::string command_channel = bus::kCommandChannel;
  std::int64_t run_id = 0;
  double duration = -1.0;
  double command_timeout = 5.0;
  double hold_time = 0.02;
  double stop_after_fall = -1.0;  ///< < 0: run to the end
  bool visualize = false;
  std::string summary;
  std::string integrator = "rk3";
  double accuracy = 1e-3;
  bool realtime = false;
  int cpu = -1;
  std::string sensors;        ///< "" = config/sensors.yaml
  std::string sensor_preset;  ///< "" = the file's
  std::uint64_t sensor_seed = 0;
  bool sensor_seed_given = false;  ///< --sensor-seed was given
};

/// Declares every option of mbc-sim (and the scenario argument) on *app,
/// to be stored into *opt.
void AddSimOptions(CLI::App* app, SimOptions* opt);

/// Parses `args`, mbc-sim's options without the scenario, with the parser of
/// AddSimOptions into *opt; *given receives the long names of the options
/// present ("--integrator", ...). False, with CLI11's message in *error,
/// when an option is unknown or a value refused.
bool ParseSimOptions(const std::vector<std::string>& args, SimOptions* opt,
                     std::vector<std::string>* given, std::string* error);

/// Sets what the options choose of *config: the integrator, its accuracy,
/// the visualizer and the sensors (the file read, the preset chosen, the
/// seed). False, with *error (the sensors file's file:line message), when
/// one cannot be used.
bool ApplySimOptions(const SimOptions& opt, SimConfig* config, std::string* error);

}  // namespace sim
}  // namespace mbc
