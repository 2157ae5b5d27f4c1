#include "mbc/run/in_process.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "mbc/controller/balance_params.h"
#include "mbc/controller/robot_model.h"
#include "mbc/controller_service/controller_service.h"
#include "mbc/record/recorder.h"
#include "mbc/sim_service/sim_options.h"
#include "mbc/sim_service/sim_service.h"
#include "mbc/simulator/simulator.h"

namespace mbc::run {
namespace {

using Clock = std::chrono::steady_clock;

/// The options of mbc-sim an in-process run takes (the others need its process).
constexpr const char* kInProcessSimOptions[] = {"--integrator",  "--accuracy",
                                                "--sensors",     "--sensor-preset",
                                                "--sensor-seed", "--stop-after-fall"};

/// `args` (as --sim-arg passes them to mbc-sim) read by mbc-sim's own parser
/// (sim_options.h) into *config and *service; false, with *error, when
/// mbc-sim would refuse them or one is not among kInProcessSimOptions.
bool ApplySimArgs(const std::vector<std::string>& args, sim::SimConfig* config,
                  sim::SimServiceOptions* service, std::string* error) {
  sim::SimOptions opt;
  std::vector<std::string> given;
  if (!sim::ParseSimOptions(args, &opt, &given, error)) {
    *error = "--sim-arg: " + *error;
    return false;
  }
  for (const std::string& name : given) {
    if (std::find(std::begin(kInProcessSimOptions), std::end(kInProcessSimOptions), name) ==
        std::end(kInProcessSimOptions)) {
      *error = "--sim-arg " + name +
               ": an in-process run takes only the simulator's --integrator, --accuracy, "
               "--sensors, --sensor-preset, --sensor-seed and --stop-after-fall";
      return false;
    }
  }
  if (!sim::ApplySimOptions(opt, config, error)) {
    *error = "--sim-arg " + *error;
    return false;
  }
  service->stop_after_fall_s = opt.stop_after_fall;
  return true;
}

/// Handles every message queued on the memq:// LCM (and those their
/// handlers publish), waiting up to wait_ns for the first when none is.
void HandleQueue(lcm::LCM* lcm, std::int64_t wait_ns) {
  if (lcm->handleTimeout(0) <= 0) {
    const int ms = static_cast<int>(std::max<std::int64_t>(1, wait_ns / 1000000));
    if (lcm->handleTimeout(ms) <= 0) return;
  }
  while (lcm->handleTimeout(0) > 0) {
  }
}

std::string DescribeSimStatus(int rc) {
  if (rc == 3) return "the simulator stopped: no command answered a state (command timeout)";
  if (rc == 4) return "the simulator stopped: the integration failed";
  return "";
}

}  // namespace

std::string InProcessRefusal(const LaunchOptions& opt, const RunPlan& plan) {
  const char* const why = "--in-process: ";
  if (plan.realtime) {
    return std::string(why) +
           "the scenario runs on the realtime clock (an in-process run is lockstep only)";
  }
  if (!opt.faults.empty()) return std::string(why) + "--faults needs the processes and a bus";
  if (opt.snapshots > 0) return std::string(why) + "--snapshots needs the simulator's process";
  if (opt.restart_controller) {
    return std::string(why) + "--restart-controller needs the controller's process";
  }
  if (opt.rt_priority > 0) return std::string(why) + "--rt-priority is for realtime runs";
  if (opt.use_lcm_logger) return std::string(why) + "--lcm-logger needs a bus";
  if (opt.bus != "private" || !opt.lcm_url.empty()) {
    return std::string(why) + "--bus and --lcm-url name a bus; an in-process run has none";
  }
  if (opt.print_commands_only) return std::string(why) + "--print-commands: there are none";
  if (!opt.controller_args.empty()) {
    return std::string(why) + "--controller-arg needs the controller's process";
  }
  sim::SimConfig config;
  sim::SimServiceOptions service;
  std::string error;
  if (!ApplySimArgs(opt.sim_args, &config, &service, &error)) return why + error;
  return "";
}

RunOutcome RunInProcess(const RunPlan& plan, const LaunchOptions& opt,
                        const std::atomic<bool>* interrupt) {
  RunOutcome out;
  lcm::LogFile file(plan.log_path, "w");
  if (!file.good()) {
    out.failure = "cannot write " + plan.log_path;
    return out;
  }
  lcm::LCM lcm("memq://");
  if (!lcm.good()) {
    out.failure = "cannot open LCM on memq://";
    return out;
  }
  // What mbc-controller and mbc-sim build from their command lines (PlanRun's).
  const ControllerConfig& cc = plan.controller_config;
  ControllerServiceOptions copt;
  copt.clock = ControllerClock::kSim;
  copt.io_thread = false;
  copt.run_id = plan.run_id;
  copt.friction = cc.friction;
  copt.quiet = opt.quiet;
  sim::SimConfig config = sim::ConfigFromScenario(plan.scenario);
  sim::SimServiceOptions sopt;
  sopt.run_id = plan.run_id;
  sopt.lockstep = true;
  sopt.duration_s = plan.scenario.duration_s;
  std::unique_ptr<RobotModel> model;
  BalanceParams params;
  std::unique_ptr<sim::Simulator> simulator;
  try {
    model = std::make_unique<RobotModel>(RobotModel::LoadFile(plan.robot_file));
    params = LoadBalanceParams(cc.params_path);
    std::string error;
    if (!ParseStateSource(cc.state, &copt.state_source)) {
      out.failure = "controller.state " + cc.state + ": must be true or estimated";
      return out;
    }
    if (copt.state_source == StateSource::kEstimated) {
      for (int foot = 0; foot < 2; ++foot) {
        if (!cc.support_described[foot]) continue;
        const std::array<double, 3>& n = cc.support_normal[foot];
        copt.support_motion.described[foot] = true;
        copt.support_motion.normal_W[foot] = Eigen::Vector3d(n[0], n[1], n[2]);
      }
    }
    if (copt.state_source == StateSource::kEstimated) {
      for (const SupportTerm& t : cc.support) {
        SupportTranslation term;
        term.axis_W = Eigen::Vector3d(t.axis_W[0], t.axis_W[1], t.axis_W[2]);
        term.amplitude_m = t.amplitude_m;
        term.period_s = t.period_s;
        term.phase_deg = t.phase_deg;
        copt.support_motion.terms[t.foot].push_back(term);
      }
      copt.estimator = LoadEstimatorParams(DefaultEstimatorParamsPath());
    }
    if (!ApplyModeAndStrategy(ToString(cc.mode), cc.strategy, &params, &copt, &error) ||
        !ApplySimArgs(opt.sim_args, &config, &sopt, &error)) {
      out.failure = error;
      return out;
    }
    simulator = sim::MakeScenarioSimulator(plan.scenario, plan.scenario_path, config);
  } catch (const std::exception& e) {
    out.failure = e.what();
    return out;
  }

  std::atomic<bool> never{false};
  const std::atomic<bool>* stop = interrupt != nullptr ? interrupt : &never;
  // The logger subscribes first: it logs each message before the others handle it.
  record::LogWriter writer(&lcm, &file);
  ControllerService controller(*model, params, copt, &lcm);
  sim::SimService service(plan.scenario, sopt, simulator.get(), &lcm);
  controller.Start();
  HandleQueue(&lcm, 0);
  const auto t_start = Clock::now();
  service.Start();
  const int rc =
      service.RunLockstep(stop, [&lcm](std::int64_t wait_ns) { HandleQueue(&lcm, wait_ns); });
  service.Stop(stop->load());
  HandleQueue(&lcm, 0);
  out.wall_time_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  std::ofstream(plan.sim_summary_path) << service.SummaryJson() << "\n";
  std::ofstream(plan.controller_summary_path) << controller.SummaryJson() << "\n";
  service.Finish();
  HandleQueue(&lcm, 0);
  if (!opt.quiet) std::fprintf(stderr, "mbc-controller: %s\n", controller.SummaryLine().c_str());
  out.failure = stop->load() ? "interrupted" : DescribeSimStatus(rc);
  return out;
}

}  // namespace mbc::run
