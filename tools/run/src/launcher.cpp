#include "mbc/run/launcher.h"

#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <vector>

#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include "mbc/bus/channels.h"
#include "mbc/bus/inbox.h"
#include "mbc/bus/lcm_url.h"
#include "mbc/bus/realtime.h"
#include "mbc/controller/balance_params.h"
#include "mbc/controller/robot_model.h"
#include "mbc/controller_service/events.h"
#include "mbc/faults/fault_injector.h"
#include "mbc/faults/fault_spec.h"
#include "mbc/lcmt_sim_truth.hpp"
#include "mbc/lcmt_text_status.hpp"
#include "mbc/models/robot_file.h"
#include "mbc/process/spawn.h"
#include "mbc/run/in_process.h"
#include "mbc/run/private_bus.h"
#include "mbc/run/snapshots.h"
#include "mbc/run/summary.h"
#include "mbc/yaml/reader.h"

namespace mbc::run {
namespace {

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

/// A started process of the run and what it is called.
struct Running {
  std::string name;
  process::Child child;

  bool Poll() { return child.started() && child.Poll(); }
  /// Why it ended, with what our processes' exit statuses mean (docs/running.md).
  std::string Describe() const {
    if (child.term_signal() != 0) {
      return name + " was killed by signal " + std::to_string(child.term_signal()) + " (" +
             strsignal(child.term_signal()) + ")";
    }
    const int code = child.exit_code();
    std::string out = name + " exited with status " + std::to_string(code);
    const char* why = nullptr;
    if (code == 2) why = "configuration or start-up error";
    if (code == 3) {
      why = name == "mbc-sim" ? "the controller was silent past --command-timeout"
                              : "no state past its --timeout";
    }
    if (code == 4 && name == "mbc-sim") why = "the integration failed";
    return why == nullptr ? out : out + ": " + why;
  }
};

/// Starts p in a process group of its own (Ctrl-C reaches only the launcher,
/// which stops the children in order), stdin from /dev/null, stdout and
/// stderr to its log file. Returns an empty string, or why it did not start.
std::string Start(const ProcessPlan& p, int rt_priority, bool append,
                  const std::vector<std::string>& env, Running* out) {
  process::SpawnOptions o;
  o.new_process_group = true;
  o.stdin_from = process::Redirect::Null();
  o.stdout_to =
      append ? process::Redirect::Append(p.log_file) : process::Redirect::File(p.log_file);
  o.stderr_to = process::Redirect::Stdout();
  o.rt_priority = rt_priority;
  o.env = env;
  out->name = p.name;
  try {
    out->child = process::Spawn(p.argv, o);
  } catch (const process::SpawnError& e) {
    return e.what();
  }
  return "";
}

/// What the launcher hears on the bus.
struct Listener {
  double sim_time = 0;
  bool controller_started = false;
  bool faults_started = false;
  bool collecting = true;   ///< false once the run has ended (the shutdown is not news)
  double end_time = 1e300;  ///< the scenario's end [s]
  std::vector<std::string> sim_messages;
  void OnTruth(const lcm::ReceiveBuffer* r, const std::string&) {
    lcmt_sim_truth t{};
    if (bus::DecodeExact(r->data, r->data_size, &t)) sim_time = static_cast<double>(t.utime) * 1e-6;
  }
  void OnEvent(const lcm::ReceiveBuffer* r, const std::string&) {
    lcmt_text_status e;
    if (!bus::DecodeExact(r->data, r->data_size, &e)) return;
    if (e.source == "mbc-controller" && e.code == kEventStarted) controller_started = true;
    if (e.source == "mbc faults" && e.code == faults::kFaultsEventStarted) faults_started = true;
    const bool finished = sim_time >= end_time;
    if (collecting && !finished && e.level >= lcmt_text_status::LEVEL_WARNING) {
      sim_messages.push_back(e.source + ": " + e.text);
    }
  }
};

/// The faults specification in its canonical form, checked against the clock.
std::string PlanFaults(const std::string& text, bool realtime) {
  if (text.empty()) return "";
  faults::FaultSpec spec;
  try {
    spec = faults::ParseFaultSpec(text);
  } catch (const faults::FaultSpecError& e) {
    throw PlanError(std::string("--faults: ") + e.what());
  }
  const bool reorders =
      spec.of(faults::Link::kState).reorder > 0 || spec.of(faults::Link::kCommand).reorder > 0;
  if ((spec.loses() || reorders) && !realtime) {
    throw PlanError("--faults " + text +
                    ": drop, corrupt, blackout and reorder need the realtime clock (add "
                    "--realtime): in lockstep the simulator waits for the answer to every state, "
                    "so one lost message stops the run and a held-back one has nothing to be "
                    "reordered with");
  }
  return faults::FormatFaultSpec(spec);
}

/// SCHED_FIFO at `priority` for the launcher first, which tells whether its
/// children may have it: their priority, 0 when refused or not asked for.
int TakeRtPriority(int priority) {
  if (priority <= 0) return 0;
  sched_param sp{};
  sp.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
    std::fprintf(stderr,
                 "mbc run: --rt-priority %d refused (%s; needs root or an rtprio limit): running "
                 "SCHED_OTHER\n",
                 priority, std::strerror(errno));
    return 0;
  }
  std::fprintf(stderr, "mbc run: SCHED_FIFO %d for every process of the run\n", priority);
  return priority;
}

/// Realtime: SCHED_FIFO, locked memory and one CPU for the simulator's and
/// the controller's loops when this process may give them (docs/running.md,
/// "What runs where"); plan->scheduling says what they get.
void PlanScheduling(const LaunchOptions& opt, RunPlan* plan) {
  if (!opt.rt_scheduling) {
    plan->scheduling = "SCHED_OTHER (--no-rt-scheduling)";
    return;
  }
  std::string why_not;
  if (!bus::MayScheduleRealtime(&why_not)) {
    plan->scheduling = "SCHED_OTHER: real-time scheduling is not permitted here (" + why_not +
                       "); on a busy machine commands will come late";
    return;
  }
  std::vector<std::string> args = {"--realtime"};
  const int cpu = bus::LoopCpu();
  if (cpu >= 0) args.insert(args.end(), {"--cpu", std::to_string(cpu)});
  for (ProcessPlan* p : {&plan->controller, &plan->sim}) {
    p->argv.insert(p->argv.end(), args.begin(), args.end());
  }
  plan->scheduling = "SCHED_FIFO " + std::to_string(bus::kLoopPriority) +
                     " (the simulator's stepping loop " + std::to_string(bus::kSimLoopPriority) +
                     "), memory locked";
  if (cpu >= 0) {
    plan->scheduling += ", both on CPU " + std::to_string(cpu) + " (the tools keep the others)";
  }
}

/// Starts the processes of `plan` in order on the current network
/// namespace, follows the run through `lcm` (open on plan.url), stops them in order.
RunOutcome Supervise(const RunPlan& plan, const LaunchOptions& opt, lcm::LCM* lcm_bus,
                     const std::atomic<bool>* interrupt) {
  RunOutcome s;
  lcm::LCM& lcm = *lcm_bus;
  Listener heard;
  heard.end_time = plan.scenario.duration_s - 1.5 * plan.scenario.control_period_s;
  lcm.subscribe(bus::kSimTruthChannel, &Listener::OnTruth, &heard);
  lcm.subscribe(bus::kControllerEventsChannel, &Listener::OnEvent, &heard);
  lcm.subscribe(bus::kSimStatusChannel, &Listener::OnEvent, &heard);
  lcm.subscribe(bus::kFaultsEventsChannel, &Listener::OnEvent, &heard);

  const int rt = TakeRtPriority(opt.rt_priority);  // the children's SCHED_FIFO priority
  Running logger, controller, sim, injector;
  std::string& failure = s.failure;
  const auto t_start = Clock::now();
  auto pump = [&](double seconds) {
    const auto end = Clock::now() + std::chrono::duration<double>(seconds);
    while (Clock::now() < end) lcm.handleTimeout(10);
  };
  // Waits for *flag (an event heard), or the process's end, for 10 s.
  auto await_start = [&](const bool* flag, Running* r, const ProcessPlan& p) {
    const auto end = Clock::now() + std::chrono::seconds(10);
    while (failure.empty() && !*flag && Clock::now() < end) {
      lcm.handleTimeout(10);
      if (r->Poll())
        failure =
            r->Describe() + " at start (see " + fs::path(p.log_file).filename().string() + ")";
    }
    if (failure.empty() && !*flag) failure = p.name + " did not start within 10 s";
  };

  failure = Start(plan.logger, rt, false, {}, &logger);
  if (failure.empty()) {
    pump(0.3);
    if (logger.Poll()) failure = logger.Describe() + " at start (see logger.log)";
  }
  if (failure.empty() && !plan.faults.argv.empty()) {
    failure = Start(plan.faults, rt, false, {}, &injector);
    await_start(&heard.faults_started, &injector, plan.faults);
  }
  if (failure.empty()) {
    failure = Start(plan.controller, rt, false, {}, &controller);
    await_start(&heard.controller_started, &controller, plan.controller);
  }
  std::unique_ptr<SnapshotCamera> camera;
  std::vector<double> snapshot_times;
  ProcessPlan sim_plan = plan.sim;
  std::vector<std::string> sim_env;
  if (failure.empty() && opt.snapshots > 0) {
    try {
      camera = std::make_unique<SnapshotCamera>(plan.out_dir);
      std::vector<double> starts;
      for (const PushSpec& p : plan.scenario.pushes) starts.push_back(p.start_s);
      snapshot_times = SnapshotTimes(plan.scenario.duration_s, starts, opt.snapshots);
      sim_plan.argv.push_back("--visualize");
      sim_env.push_back("DISPLAY=" + camera->display());
    } catch (const std::exception& e) {
      failure = e.what();
    }
  }
  if (failure.empty()) failure = Start(sim_plan, rt, false, sim_env, &sim);
  std::size_t next_snapshot = 0;

  const bool tty = isatty(STDERR_FILENO) != 0;
  auto last_progress = Clock::now();
  while (failure.empty()) {
    lcm.handleTimeout(20);
    if (interrupt != nullptr && interrupt->load()) {
      failure = "interrupted";
      break;
    }
    if (sim.Poll()) {
      if (!sim.child.succeeded()) failure = sim.Describe() + " (see mbc-sim.log)";
      break;
    }
    if (controller.Poll()) {
      if (!opt.restart_controller) {
        failure = controller.Describe() + " during the run (see mbc-controller.log)";
        break;
      }
      // The watchdog: start it again at once; it takes its reference from
      // the state it finds (the log of each start is appended).
      const std::string why = controller.Describe();
      s.restarts.emplace_back(why, heard.sim_time);
      if (opt.restart_delay_s > 0) pump(opt.restart_delay_s);
      const std::string error = Start(plan.controller, rt, true, {}, &controller);
      if (!error.empty()) {
        failure = "cannot restart mbc-controller: " + error;
        break;
      }
      if (!opt.quiet) {
        std::fprintf(stderr, "%smbc run: %s at t = %.3f s; restarted\n", tty ? "\n" : "",
                     why.c_str(), heard.sim_time);
      }
    }
    if (injector.Poll()) {
      failure = injector.Describe() + " during the run (see faults.log)";
      break;
    }
    if (logger.Poll()) {
      failure = logger.Describe() + " during the run (see logger.log)";
      break;
    }
    if (camera && next_snapshot < snapshot_times.size() &&
        heard.sim_time >= snapshot_times[next_snapshot]) {
      if (camera->Take(static_cast<int>(next_snapshot), heard.sim_time)) ++next_snapshot;
    }
    const auto now = Clock::now();
    if (!opt.quiet && now - last_progress > std::chrono::milliseconds(tty ? 250 : 2000)) {
      last_progress = now;
      const double wall = std::chrono::duration<double>(now - t_start).count();
      std::fprintf(stderr, "%ssim %6.2f / %.2f s   real-time factor %5.2f%s", tty ? "\r" : "",
                   heard.sim_time, plan.scenario.duration_s, wall > 0 ? heard.sim_time / wall : 0.0,
                   tty ? "   " : "\n");
    }
  }
  if (!opt.quiet && tty) std::fprintf(stderr, "\n");
  s.wall_time_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  if (failure.empty()) heard.collecting = false;

  // Stop in order: the simulator, then the controller, then the logger
  // (SIGINT makes lcm-logger flush and close the file).
  sim.child.Stop(SIGTERM, 3.0);
  // A controller that lost its simulator says so (safe mode) before it stops.
  if (!failure.empty()) pump(0.2);
  controller.child.Stop(SIGTERM, 3.0);
  injector.child.Stop(SIGTERM, 3.0);
  pump(0.2);
  logger.child.Stop(SIGINT, 5.0);
  if (opt.rt_priority > 0) {
    sched_param sp{};
    sched_setscheduler(0, SCHED_OTHER, &sp);  // the summary is no real-time work
  }
  if (!failure.empty()) std::fprintf(stderr, "mbc run: stopped: %s\n", failure.c_str());
  for (const std::string& m : heard.sim_messages)
    std::fprintf(stderr, "mbc run: heard %s\n", m.c_str());
  if (camera) {
    s.took_snapshots = true;
    s.snapshots = camera->Finish();
  }
  return s;
}

/// A process's --summary file as JSON; an empty object when it is absent or not JSON.
nlohmann::json ReadSummary(const std::string& path) {
  std::ifstream in(path);
  if (!in) return nlohmann::json::object();
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    std::fprintf(stderr, "mbc run: %s is not valid JSON\n", path.c_str());
    return nlohmann::json::object();
  }
}

void PrintCommands(const RunPlan& plan, bool host_bus) {
  const std::string prefix = host_bus ? "" : "ip netns exec " + plan.bus_name + " ";
  std::printf(
      "# a private bus: ip netns add %s && ip -n %s link set lo up && "
      "ip -n %s route add 224.0.0.0/4 dev lo\n",
      plan.bus_name.c_str(), plan.bus_name.c_str(), plan.bus_name.c_str());
  for (const ProcessPlan* p : {&plan.logger, &plan.faults, &plan.controller, &plan.sim}) {
    if (!p->argv.empty())
      std::printf("%s%s\n", prefix.c_str(), process::CommandLine(p->argv).c_str());
  }
}

}  // namespace

int ReportRun(const RunPlan& plan, const RunOutcome& s) {
  RunFacts facts;
  const Scenario& sc = plan.scenario;
  facts.scenario = sc.name;
  facts.run_id = plan.run_id;
  facts.duration_s = sc.duration_s;
  facts.control_period_s = sc.control_period_s;
  facts.wall_time_s = s.wall_time_s;
  facts.process_failure = s.failure;
  facts.controller_restarts = s.restarts;
  for (const PushSpec& p : sc.pushes)
    facts.pushes.emplace_back(p.start_s, p.start_s + p.duration_s);
  facts.sim_summary = ReadSummary(plan.sim_summary_path);
  facts.controller_summary = ReadSummary(plan.controller_summary_path);
  if (!plan.faults.argv.empty()) facts.faults_summary = ReadSummary(plan.faults_summary_path);
  nlohmann::json summary;
  try {
    const RobotModel model = RobotModel::LoadFile(plan.robot_file);
    summary = SummarizeLog(model, plan.log_path, facts);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbc run: %s\n", e.what());
    return kRunFell;
  }
  const std::string summary_path = (fs::path(plan.out_dir) / "summary.json").string();
  std::ofstream(summary_path) << summary.dump(2) << "\n";
  const bool survived = summary["survived"].get<bool>();
  std::printf("%s: %s%s\n", sc.name.c_str(), survived ? "survived" : "FELL",
              summary["fall_reason"].is_null()
                  ? ""
                  : (" (" + summary["fall_reason"].get<std::string>() + ")").c_str());
  std::printf("  sim %.2f s in %.2f s wall (real-time factor %.1f), %lld ticks\n",
              summary["sim_time_s"].get<double>(), s.wall_time_s,
              summary["real_time_factor"].get<double>(),
              static_cast<long long>(summary["ticks"].get<std::int64_t>()));
  std::printf("  CoM error max %.4f m, final %.4f m; min CoP margin %.4f m; max foot slip %.4f m\n",
              summary["max_com_error_m"].get<double>(), summary["final_com_error_m"].get<double>(),
              summary["min_cop_margin_m"].get<double>(), summary["max_foot_slip_m"].get<double>());
  std::printf(
      "  tick p50 %.1f us, p99 %.1f us, max %.1f us; deadline misses %lld, late commands %lld\n",
      summary["tick_us"]["p50"].get<double>(), summary["tick_us"]["p99"].get<double>(),
      summary["tick_us"]["max"].get<double>(),
      static_cast<long long>(summary["deadline_misses"].get<std::int64_t>()),
      static_cast<long long>(summary["commands_late"].get<std::int64_t>()));
  std::printf("  summary: %s\n", summary_path.c_str());
  if (s.took_snapshots) {
    std::printf("  snapshots: %s\n", s.snapshots.empty() ? "none taken" : s.snapshots.c_str());
  }
  return survived ? kRunSurvived : kRunFell;
}

RunPlan PlanRun(const LaunchOptions& opt, std::int64_t run_id, const std::string& self) {
  RunPlan plan;
  plan.scenario_path = opt.scenario_path;
  try {
    plan.scenario = LoadScenario(opt.scenario_path);
    if (!opt.robot.empty()) plan.scenario.robot = fs::absolute(opt.robot).string();
    if (!opt.state.empty()) plan.scenario.controller.state = opt.state;
    plan.robot_file = models::RobotFileOrDefault(plan.scenario.robot);
    // The robot file's `params` stand in for a scenario that names none.
    const models::RobotFile robot = models::LoadRobotFile(plan.robot_file);
    if (plan.scenario.controller.params == ControllerSpec{}.params && !robot.params_path.empty()) {
      plan.scenario.controller.params = robot.params_path;
    }
    plan.controller_config = ControllerConfigOf(plan.scenario, opt.scenario_path);
    LoadBalanceParams(plan.controller_config.params_path);  // checked here, read by the controller
  } catch (const ScenarioError& e) {
    throw PlanError(e.what());
  } catch (const ParamsError& e) {
    throw PlanError(e.what());
  } catch (const yaml::Error& e) {
    throw PlanError(e.what());
  }
  const Scenario& sc = plan.scenario;
  plan.realtime = opt.realtime || sc.clock == ClockMode::kRealtime;
  const std::string faults_spec = PlanFaults(opt.faults, plan.realtime);

  plan.run_id = run_id;
  char id_hex[32];
  std::snprintf(id_hex, sizeof(id_hex), "%llx", static_cast<unsigned long long>(run_id));
  plan.run_id_hex = id_hex;
  plan.bus_name = std::string("mbc-") + id_hex;
  plan.out_dir =
      (opt.out_dir.empty() ? fs::path("runs") / sc.name : fs::path(opt.out_dir)).string();
  const fs::path out(plan.out_dir);
  plan.url = opt.lcm_url.empty() ? bus::kDefaultLcmUrl : opt.lcm_url;
  plan.log_path = (out / "log.lcm").string();
  plan.sim_summary_path = (out / "sim_summary.json").string();
  plan.controller_summary_path = (out / "controller_summary.json").string();
  plan.faults_summary_path = (out / "faults_summary.json").string();
  const bool host = opt.bus == "host";
  // The logger and the injector end with the launcher, even when it is
  // killed (it cannot give them a parent-death signal through posix_spawn).
  const std::string stop_with = std::to_string(getpid());

  plan.logger.log_file = (out / "logger.log").string();
  if (opt.use_lcm_logger) {
    plan.logger.name = "lcm-logger";
    plan.logger.argv = {opt.logger_exe, "-q", "-f", "--lcm-url=" + plan.url, plan.log_path};
  } else {
    plan.logger.name = "mbc record";
    plan.logger.argv = {self,        "record", "--builtin",   "--quiet", "--nice",     "0",
                        "--lcm-url", plan.url, "--stop-with", stop_with, plan.log_path};
    if (host) plan.logger.argv.insert(plan.logger.argv.begin() + 2, {"--bus", "host"});
  }
  plan.faults.name = "mbc faults";
  plan.faults.log_file = (out / "faults.log").string();
  if (!faults_spec.empty()) {
    plan.faults.argv = {self,          "faults", faults_spec, "--quiet",
                        "--lcm-url",   plan.url, "--summary", plan.faults_summary_path,
                        "--stop-with", stop_with};
    if (host) plan.faults.argv.insert(plan.faults.argv.begin() + 2, {"--bus", "host"});
  }
  const std::string id = std::to_string(run_id);
  plan.controller.name = "mbc-controller";
  plan.controller.log_file = (out / "mbc-controller.log").string();
  plan.controller.argv = {opt.controller_exe, "--clock", plan.realtime ? "wall" : "sim",
                          "--lcm-url", plan.url};
  const std::vector<std::string> config = ControllerArgs(plan.controller_config);
  plan.controller.argv.insert(plan.controller.argv.end(), config.begin(), config.end());
  plan.controller.argv.insert(
      plan.controller.argv.end(),
      {"--run-id", id, "--timeout", "10", "--summary", plan.controller_summary_path});
  plan.sim.name = "mbc-sim";
  plan.sim.log_file = (out / "mbc-sim.log").string();
  plan.sim.argv = {opt.sim_exe, opt.scenario_path,
                   "--clock",   plan.realtime ? "realtime" : "lockstep",
                   "--lcm-url", plan.url,
                   "--run-id",  id,
                   "--summary", plan.sim_summary_path};
  if (!opt.robot.empty()) plan.sim.argv.insert(plan.sim.argv.end(), {"--robot", sc.robot});
  if (!plan.faults.argv.empty()) {
    plan.controller.argv.insert(plan.controller.argv.end(),
                                {"--state-channel", bus::kFaultedStateChannel});
    if (faults::ParseFaultSpec(faults_spec).any_sensor()) {
      plan.controller.argv.insert(plan.controller.argv.end(),
                                  {"--sensors-channel", bus::kFaultedSensorsChannel});
    }
    plan.sim.argv.insert(plan.sim.argv.end(), {"--command-channel", bus::kFaultedCommandChannel});
  }
  if (plan.realtime) PlanScheduling(opt, &plan);
  plan.controller.argv.insert(plan.controller.argv.end(), opt.controller_args.begin(),
                              opt.controller_args.end());
  plan.sim.argv.insert(plan.sim.argv.end(), opt.sim_args.begin(), opt.sim_args.end());
  return plan;
}

int RunScenario(const LaunchOptions& opt, const std::atomic<bool>* interrupt) {
  std::random_device rd;
  const std::int64_t run_id =
      static_cast<std::int64_t>((static_cast<std::uint64_t>(rd()) << 31) ^ rd()) & 0x7fffffffffffLL;
  std::error_code self_ec;
  std::string self = fs::read_symlink("/proc/self/exe", self_ec).string();
  if (self.empty()) self = "mbc";
  RunPlan plan;
  try {
    plan = PlanRun(opt, run_id, self);
  } catch (const PlanError& e) {
    std::fprintf(stderr, "mbc run: %s\n", e.what());
    return kRunConfigError;
  }
  const bool host = opt.bus == "host";
  if (opt.in_process) {
    const std::string refusal = InProcessRefusal(opt, plan);
    if (!refusal.empty()) {
      std::fprintf(stderr, "mbc run: %s\n", refusal.c_str());
      return kRunConfigError;
    }
  }
  if (opt.print_commands_only) {
    PrintCommands(plan, host);
    return 0;
  }
  std::error_code ec;
  fs::create_directories(plan.out_dir, ec);
  if (ec) {
    std::fprintf(stderr, "mbc run: cannot create %s: %s\n", plan.out_dir.c_str(),
                 ec.message().c_str());
    return kRunConfigError;
  }
  if (opt.in_process) {
    std::fprintf(stderr,
                 "mbc run: scenario %s, lockstep clock, in-process on memq://, run id %s, output "
                 "in %s\n",
                 plan.scenario.name.c_str(), plan.run_id_hex.c_str(), plan.out_dir.c_str());
    const RunOutcome outcome = RunInProcess(plan, opt, interrupt);
    if (!outcome.failure.empty())
      std::fprintf(stderr, "mbc run: stopped: %s\n", outcome.failure.c_str());
    return ReportRun(plan, outcome);
  }
  std::unique_ptr<PrivateBus> bus;
  if (host) {
    setenv("MBC_ALLOW_HOST_NETWORK", "1", 1);
  } else {
    try {
      const std::vector<std::string> stale = RemoveStaleBuses();
      if (!stale.empty()) {
        std::string names;
        for (const std::string& n : stale) names += " " + n;
        std::fprintf(stderr, "mbc run: removed %zu stale private bus%s of killed runs:%s\n",
                     stale.size(), stale.size() == 1 ? "" : "es", names.c_str());
      }
      bus = std::make_unique<PrivateBus>(plan.bus_name);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "mbc run: %s\n", e.what());
      return kRunConfigError;
    }
  }
  std::fprintf(stderr, "mbc run: scenario %s, %s clock, run id %s, output in %s\n",
               plan.scenario.name.c_str(), plan.realtime ? "realtime" : "lockstep",
               plan.run_id_hex.c_str(), plan.out_dir.c_str());
  if (bus)
    std::fprintf(stderr, "mbc run: private bus %s; %s\n", bus->id().c_str(),
                 bus->AttachHint().c_str());
  if (!plan.scheduling.empty()) {
    std::fprintf(stderr, "mbc run: simulator and controller loops: %s\n", plan.scheduling.c_str());
  }
  std::fprintf(stderr, "mbc run: processes (output in %s/*.log):\n", plan.out_dir.c_str());
  for (const ProcessPlan* p : {&plan.logger, &plan.faults, &plan.controller, &plan.sim}) {
    if (!p->argv.empty()) std::fprintf(stderr, "  %s\n", process::CommandLine(p->argv).c_str());
  }
  lcm::LCM lcm(plan.url);
  if (!lcm.good()) {
    std::fprintf(stderr, "mbc run: cannot open LCM at %s\n", plan.url.c_str());
    return kRunConfigError;
  }
  return ReportRun(plan, Supervise(plan, opt, &lcm, interrupt));
}

}  // namespace mbc::run
