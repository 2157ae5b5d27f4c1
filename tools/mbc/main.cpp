// mbc: the one front end. Each subcommand parses its arguments and calls a
// library; exit status 0 on success, 2 on a usage or configuration error.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cmd_common.h"
#include "cmd_envelope.h"
#include "cmd_ground_envelope.h"
#include "cmd_push.h"
#include "mbc/controller/robot_model.h"
#include "mbc/inspect/inspect.h"
#include "mbc/run/launcher.h"
#include "mbc/yaml/reader.h"

namespace {

constexpr int kUsageError = 2;
std::atomic<bool> g_interrupt{false};
void OnInterrupt(int) { g_interrupt = true; }

int InspectModel(const std::string& robot) {
  const mbc::RobotModel model = mbc::RobotModel::LoadFile(robot);
  std::cout << mbc::inspect::ModelReport(model).dump(2) << "\n";
  return 0;
}

int InspectTick(const std::string& robot, const std::string& state_file,
                const std::string& params_file) {
  const mbc::RobotModel model = mbc::RobotModel::LoadFile(robot);
  const mbc::BalanceParams params = mbc::LoadBalanceParams(params_file);
  const mbc::inspect::InspectState state = mbc::inspect::LoadInspectState(state_file);
  std::cout << mbc::inspect::TickReport(model, params, state).dump(2) << "\n";
  return 0;
}

int InspectDynamics(const std::string& robot, const std::string& state_file) {
  const mbc::RobotModel model = mbc::RobotModel::LoadFile(robot);
  const mbc::inspect::InspectState state = mbc::inspect::LoadInspectState(state_file);
  std::cout << mbc::inspect::DynamicsReport(model, state).dump(2) << "\n";
  return 0;
}

/// The whole command line; main() only adds the last line of defence.
int Main(int argc, char** argv) {
  CLI::App app{
      "mbc: momentum-based balance control for humanoids with two 6-DoF legs (Lee & Goswami).\n"
      "Run `mbc SUBCOMMAND --help` for each subcommand."};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("mbc 0.1.0"));

  CLI::App* inspect = app.add_subcommand(
      "inspect",
      "Evaluate the model, its dynamics and one controller tick as JSON (DESIGN.md contract)");
  inspect->require_subcommand(1);
  std::string robot = mbc::models::DefaultRobotFilePath();
  CLI::App* inspect_model = inspect->add_subcommand(
      "model",
      "Print mass, nq, nv, joint names in model order, the feet's frames and the locked "
      "joints as JSON");
  inspect_model->add_option("--robot", robot, "Robot file (docs/model.md)")
      ->capture_default_str()
      ->check(CLI::ExistingFile);
  std::string state_file;
  CLI::App* inspect_dynamics = inspect->add_subcommand(
      "dynamics",
      "Print mass, CoM, h, A, Adot_v, the feet's poses, J and Jdot_v (and tau when the state "
      "has qdd) as JSON");
  inspect_dynamics->add_option("--state", state_file, "State file (JSON, DESIGN.md contract)")
      ->required()
      ->check(CLI::ExistingFile);
  inspect_dynamics->add_option("--robot", robot, "Robot file (docs/model.md)")
      ->capture_default_str()
      ->check(CLI::ExistingFile);

  std::string params_file = mbc::DefaultBalanceParamsPath();
  CLI::App* inspect_tick = inspect->add_subcommand(
      "tick", "Run one controller tick on the state and print every intermediate as JSON");
  inspect_tick->add_option("--state", state_file, "State file (JSON, DESIGN.md contract)")
      ->required()
      ->check(CLI::ExistingFile);
  inspect_tick->add_option("--params", params_file, "Controller parameters (YAML)")
      ->capture_default_str()
      ->check(CLI::ExistingFile);
  inspect_tick->add_option("--robot", robot, "Robot file (docs/model.md)")
      ->capture_default_str()
      ->check(CLI::ExistingFile);

  mbc::run::LaunchOptions run_opt;
  run_opt.scenario_path = std::string(MBC_CONFIG_DIR) + "/scenarios/forward-push.yaml";
  run_opt.sim_exe = MBC_SIM_EXE;
  run_opt.controller_exe = MBC_CONTROLLER_EXE;
  CLI::App* run = app.add_subcommand(
      "run",
      "Run a scenario end to end on a private LCM bus and write DIR/summary.json and DIR/log.lcm");
  run->add_option("scenario", run_opt.scenario_path, "Scenario file (YAML)")
      ->capture_default_str()
      ->check(CLI::ExistingFile);
  run->add_option("--out", run_opt.out_dir, "Output directory (default: runs/NAME)");
  run->add_flag("--realtime", run_opt.realtime, "Force the realtime clock");
  run->add_option("--bus", run_opt.bus,
                  "private: a new loopback-only network namespace; host: the machine's network "
                  "(only on a network of your own)")
      ->check(CLI::IsMember({"private", "host"}))
      ->capture_default_str();
  run->add_option("--lcm-url", run_opt.lcm_url, "LCM URL (default: the mbc default)");
  run->add_flag("--quiet", run_opt.quiet, "No progress line");
  run->add_option("--snapshots", run_opt.snapshots,
                  "Take N frames (around the first push) through Simbody's visualizer under Xvfb "
                  "into DIR/snapshots.png; the simulator then runs at real time")
      ->check(CLI::Range(0, 32));
  run->add_flag("--lcm-logger", run_opt.use_lcm_logger,
                "Log with lcm-logger instead of `mbc record --builtin` (which keeps every message "
                "when the machine is busy)");
  bool run_plot = false;
  run->add_flag("--plot", run_plot, "Write the figures of `mbc plot` into DIR/plots at the end");
  run->add_option("--faults", run_opt.faults,
                  "Put the fault injector (`mbc faults SPEC`) between the simulator and the "
                  "controller, e.g. command.drop=0.1,command.jitter=0-5ms,seed=7 or a YAML file; "
                  "faults that lose messages need --realtime");
  run->add_flag("--restart-controller", run_opt.restart_controller,
                "Start mbc-controller again at once when it dies, instead of stopping the run");
  run->add_option("--restart-delay", run_opt.restart_delay_s,
                  "With --restart-controller: wait this long before each restart [s]")
      ->check(CLI::NonNegativeNumber);
  run->add_option("--rt-priority", run_opt.rt_priority,
                  "Run every process of the run SCHED_FIFO at this priority (needs root or an "
                  "rtprio limit; says so when refused)")
      ->check(CLI::Range(0, 99));
  bool no_rt_scheduling = false;
  run->add_flag("--no-rt-scheduling", no_rt_scheduling,
                "Realtime runs: leave the simulator and the controller at SCHED_OTHER (by default "
                "their loops run SCHED_FIFO, memory locked, on one CPU, where permitted)");
  run->add_option(
      "--controller-arg", run_opt.controller_args,
      "Extra argument for mbc-controller (repeatable; --controller-arg=--no-stale-guard)");
  run->add_option("--sim-arg", run_opt.sim_args,
                  "Extra argument for mbc-sim (repeatable; --sim-arg=--hold-time=1)");
  run->add_flag("--in-process", run_opt.in_process,
                "Run the simulator, the controller and the logger in this one process, exchanging "
                "the same messages on memq:// (lockstep only; the same log and summary, faster)");
  run->add_option("--state", run_opt.state,
                  "What the controller controls on, overriding the scenario's controller.state: "
                  "true (MBC_STATE) or estimated (MBC_SENSORS through the state estimator)")
      ->check(CLI::IsMember({"true", "estimated"}));
  run->add_option("--robot", run_opt.robot,
                  "Robot file (docs/model.md), overriding the scenario's `robot` (default: "
                  "config/robots/biped.yaml)")
      ->check(CLI::ExistingFile);
  run->add_flag("--print-commands", run_opt.print_commands_only,
                "Print the command line of each process (to start them by hand) and exit");

  mbc::cli::PushCommand push(&app);
  mbc::cli::EnvelopeCommand envelope(&app);
  mbc::cli::GroundEnvelopeCommand ground_envelope(&app);
  std::vector<mbc::cli::Command> commands = {
      mbc::cli::AddRecordCommand(&app), mbc::cli::AddExportCommand(&app),
      mbc::cli::AddReplayCommand(&app), mbc::cli::AddMonitorCommand(&app),
      mbc::cli::AddSpyCommand(&app),    mbc::cli::AddPlotCommand(&app),
      mbc::cli::AddFaultsCommand(&app)};
  // The tools that watch a run step back from the simulator's and the
  // controller's CPU (docs/running.md, "What runs where").
  for (mbc::cli::Command& c : commands) {
    const std::string name = c.app->get_name();
    if (name == "record" || name == "replay" || name == "monitor" || name == "spy" ||
        name == "plot") {
      mbc::cli::AddNiceOption(&c, "mbc " + name);
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kUsageError;
  }

  try {
    if (push.parsed()) return push.Execute();
    if (envelope.parsed()) return envelope.Execute();
    if (ground_envelope.parsed()) return ground_envelope.Execute();
    if (run->parsed()) {
      std::signal(SIGINT, OnInterrupt);
      std::signal(SIGTERM, OnInterrupt);
      run_opt.rt_scheduling = !no_rt_scheduling;
      const int status = mbc::run::RunScenario(run_opt, &g_interrupt);
      if (run_plot && (status == mbc::run::kRunSurvived || status == mbc::run::kRunFell) &&
          mbc::cli::PlotAfterRun(run_opt.scenario_path, run_opt.out_dir) != 0) {
        return 1;
      }
      return status;
    }
    for (const mbc::cli::Command& c : commands) {
      if (c.app->parsed()) return c.run();
    }
    if (inspect_model->parsed()) return InspectModel(robot);
    if (inspect_dynamics->parsed()) return InspectDynamics(robot, state_file);
    if (inspect_tick->parsed()) return InspectTick(robot, state_file, params_file);
  } catch (const mbc::cli::UsageError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kUsageError;
  } catch (const mbc::ParamsError& e) {
    std::fprintf(stderr, "mbc: %s\n", e.what());
    return kUsageError;
  } catch (const mbc::inspect::StateFileError& e) {
    std::fprintf(stderr, "mbc: %s\n", e.what());
    return kUsageError;
  } catch (const mbc::ModelError& e) {
    std::fprintf(stderr, "mbc: %s\n", e.what());
    return kUsageError;
  } catch (const mbc::yaml::Error& e) {
    std::fprintf(stderr, "mbc: %s\n", e.what());
    return kUsageError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbc: error: %s\n", e.what());
    return 1;
  }
  return kUsageError;
}

}  // namespace

int main(int argc, char** argv) {
  // What escaped Main (out of memory while building the command line, an
  // error in a destructor's clean-up) ends with a message, never with
  // std::terminate.
  try {
    return Main(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbc: error: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "mbc: error: unknown exception\n");
  }
  return 1;
}
