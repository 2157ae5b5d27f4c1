#include "mbc/run/launcher.h"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include "mbc/bus/channels.h"
#include "mbc/bus/inbox.h"
#include "mbc/bus/lcm_url.h"
#include "mbc/controller/balance_params.h"
#include "mbc/controller/robot_model.h"
#include "mbc/faults/fault_spec.h"
#include "mbc/lcmt_sim_truth.hpp"
#include "mbc/lcmt_text_status.hpp"
#include "mbc/run/private_bus.h"
#include "mbc/run/snapshots.h"
#include "mbc/run/summary.h"
#include "mbc/simulator/scenario.h"

namespace mbc::run {
namespace {

using Clock = std::chrono::steady_clock;

std::string Quote(const std::string& s) {
  if (s.find_first_of(" \t'\"$&;|<>*?()") == std::string::npos && !s.empty()) return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string CommandLine(const std::vector<std::string>& argv) {
  std::string out;
  for (const std::string& a : argv) out += (out.empty() ? "" : " ") + Quote(a);
  return out;
}

/// One child process: its own process group (Ctrl-C reaches only the
/// launcher, which stops the children in order), killed if the launcher dies,
/// output to a log file.
struct Child {
  std::string name;
  pid_t pid = -1;
  bool exited = false;
  int status = 0;

  int rt_priority = 0;  ///< SCHED_FIFO priority of the child; 0 = SCHED_OTHER

  bool Start(const std::vector<std::string>& argv, const std::string& log_file,
             const std::vector<std::string>& env = {}, bool append = false) {
    const pid_t parent = getpid();
    pid = fork();
    if (pid < 0) return false;
    if (pid == 0) {
      setpgid(0, 0);
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (getppid() != parent) _exit(1);
      const int fd = open(log_file.c_str(),
                          O_WRONLY | O_CREAT | O_CLOEXEC | (append ? O_APPEND : O_TRUNC), 0644);
      if (fd >= 0) {
        dup2(fd, STDOUT_FILENO);
        dup2(fd, STDERR_FILENO);
      }
      for (const std::string& kv : env) putenv(const_cast<char*>(kv.c_str()));
      // The launcher said whether it may (and gave up its own SCHED_FIFO
      // when it may not).
      sched_param sp{};
      sp.sched_priority = rt_priority;
      sched_setscheduler(0, rt_priority > 0 ? SCHED_FIFO : SCHED_OTHER, &sp);
      const int devnull = open("/dev/null", O_RDONLY);
      if (devnull >= 0) dup2(devnull, STDIN_FILENO);
      std::vector<char*> args;
      for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      execvp(args[0], args.data());
      std::fprintf(stderr, "cannot start %s: %s\n", args[0], std::strerror(errno));
      _exit(127);
    }
    return true;
  }
  /// True once the process has exited (reaps it).
  bool Poll() {
    if (pid <= 0 || exited) return exited;
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) exited = true;
    return exited;
  }
  /// Sends sig, waits up to timeout, then SIGKILL.
  void Stop(int sig, double timeout_s) {
    if (pid <= 0 || Poll()) return;
    kill(pid, sig);
    const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (!Poll() && Clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    if (!Poll()) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      exited = true;
    }
  }
  std::string Describe() const {
    if (WIFSIGNALED(status)) return name + " was killed by signal " + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
    const int code = WEXITSTATUS(status);
    std::string out = name + " exited with status " + std::to_string(code);
    // What the exit statuses of our processes mean (docs/running.md).
    const char* why = nullptr;
    if (code == 2) why = "configuration or start-up error";
    if (code == 3) {
      why = name == "mbc-sim" ? "the controller was silent past --command-timeout"
                              : "no state past its --timeout";
    }
    if (code == 4 && name == "mbc-sim") why = "the integration failed";
    return why == nullptr ? out : out + ": " + why;
  }
  bool Succeeded() const { return exited && WIFEXITED(status) && WEXITSTATUS(status) == 0; }
};

/// What the launcher hears on the bus.
struct Listener {
  double sim_time = 0;
  bool controller_started = false;
  bool faults_started = false;
  bool collecting = true;  ///< false once the run has ended (the shutdown is not news)
  double end_time = 1e300;  ///< the scenario's end [s]
  std::vector<std::string> sim_messages;
  void OnTruth(const lcm::ReceiveBuffer* r, const std::string&) {
    lcmt_sim_truth t{};
    if (bus::DecodeExact(r->data, r->data_size, &t)) sim_time = static_cast<double>(t.utime) * 1e-6;
  }
  void OnEvent(const lcm::ReceiveBuffer* r, const std::string&) {
    lcmt_text_status e;
    if (!bus::DecodeExact(r->data, r->data_size, &e)) return;
    if (e.source == "mbc-controller" && e.text.rfind("started", 0) == 0) controller_started = true;
    if (e.source == "mbc faults" && e.text.rfind("started", 0) == 0) faults_started = true;
    const bool finished = sim_time >= end_time;
    if (collecting && !finished && e.level >= lcmt_text_status::LEVEL_WARNING) {
      sim_messages.push_back(e.source + ": " + e.text);
    }
  }
};

std::string ResolveParams(const std::string& path, const std::string& scenario_path) {
  namespace fs = std::filesystem;
  if (fs::path(path).is_absolute()) return path;
  const fs::path in_tree = fs::path(MBC_SOURCE_DIR) / path;
  if (fs::exists(in_tree)) return in_tree.string();
  return (fs::path(scenario_path).parent_path() / path).string();
}

}  // namespace

int RunScenario(const LaunchOptions& opt, const std::atomic<bool>* interrupt) {
  Scenario sc;
  BalanceParams params;
  std::string params_path;
  try {
    sc = LoadScenario(opt.scenario_path);
    params_path = ResolveParams(sc.controller.params, opt.scenario_path);
    params = LoadBalanceParams(params_path);
  } catch (const ScenarioError& e) {
    std::fprintf(stderr, "mbc run: %s\n", e.what());
    return kRunConfigError;
  } catch (const ParamsError& e) {
    std::fprintf(stderr, "mbc run: %s\n", e.what());
    return kRunConfigError;
  }
  const RobotModel model = RobotModel::Load(RobotModel::DefaultUrdfPath());
  const bool realtime = opt.realtime || sc.clock == ClockMode::kRealtime;
  std::string faults_spec;
  if (!opt.faults.empty()) {
    try {
      const faults::FaultSpec spec = faults::ParseFaultSpec(opt.faults);
      faults_spec = faults::FormatFaultSpec(spec);
      const bool reorders =
          spec.of(faults::Link::kState).reorder > 0 || spec.of(faults::Link::kCommand).reorder > 0;
      if ((spec.loses() || reorders) && !realtime) {
        std::fprintf(stderr,
                     "mbc run: --faults %s: drop, corrupt, blackout and reorder need the realtime "
                     "clock (add --realtime): in lockstep the simulator waits for the answer to "
                     "every state, so one lost message stops the run and a held-back one has "
                     "nothing to be reordered with\n",
                     opt.faults.c_str());
        return kRunConfigError;
      }
    } catch (const faults::FaultSpecError& e) {
      std::fprintf(stderr, "mbc run: --faults: %s\n", e.what());
      return kRunConfigError;
    }
  }
  std::random_device rd;
  const std::int64_t run_id =
      static_cast<std::int64_t>((static_cast<std::uint64_t>(rd()) << 31) ^ rd()) & 0x7fffffffffffLL;
  char id_hex[32];
  std::snprintf(id_hex, sizeof(id_hex), "%llx", static_cast<unsigned long long>(run_id));

  namespace fs = std::filesystem;
  const fs::path out = opt.out_dir.empty() ? fs::path("runs") / sc.name : fs::path(opt.out_dir);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    std::fprintf(stderr, "mbc run: cannot create %s: %s\n", out.c_str(), ec.message().c_str());
    return kRunConfigError;
  }
  const std::string url = opt.lcm_url.empty() ? bus::kDefaultLcmUrl : opt.lcm_url;
  const std::string log_path = (out / "log.lcm").string();
  const std::string sim_summary_path = (out / "sim_summary.json").string();
  const std::string controller_summary_path = (out / "controller_summary.json").string();
  const std::string faults_summary_path = (out / "faults_summary.json").string();

  std::error_code self_ec;
  std::string self = std::filesystem::read_symlink("/proc/self/exe", self_ec).string();
  if (self.empty()) self = "mbc";
  std::vector<std::string> logger_cmd = {opt.logger_exe, "-q", "-f", "--lcm-url=" + url, log_path};
  if (!opt.use_lcm_logger) {
    logger_cmd = {self, "record", "--builtin", "--quiet", "--lcm-url", url, log_path};
    if (opt.bus == "host") logger_cmd.insert(logger_cmd.begin() + 2, {"--bus", "host"});
  }
  std::vector<std::string> faults_cmd;
  if (!faults_spec.empty()) {
    faults_cmd = {self,        "faults", faults_spec, "--quiet",
                  "--lcm-url", url,      "--summary", faults_summary_path};
    if (opt.bus == "host") faults_cmd.insert(faults_cmd.begin() + 2, {"--bus", "host"});
  }
  std::vector<std::string> controller_cmd = {
      opt.controller_exe, "--clock", realtime ? "wall" : "sim", "--lcm-url", url, "--params",
      params_path, "--strategy", sc.controller.strategy, "--friction",
      std::to_string(sc.plates[0].friction) + "," + std::to_string(sc.plates[1].friction),
      "--run-id", std::to_string(run_id), "--timeout", "10", "--summary", controller_summary_path};
  if (sc.controller.mode != ControllerMode::kBalance) {
    controller_cmd.insert(controller_cmd.end(), {"--mode", ToString(sc.controller.mode)});
  }
  std::vector<std::string> sim_cmd = {opt.sim_exe, opt.scenario_path, "--clock",
                                      realtime ? "realtime" : "lockstep", "--lcm-url", url,
                                      "--run-id", std::to_string(run_id), "--summary",
                                      sim_summary_path};
  if (!faults_cmd.empty()) {
    controller_cmd.insert(controller_cmd.end(), {"--state-channel", bus::kFaultedStateChannel});
    sim_cmd.insert(sim_cmd.end(), {"--command-channel", bus::kFaultedCommandChannel});
  }
  controller_cmd.insert(controller_cmd.end(), opt.controller_args.begin(),
                        opt.controller_args.end());
  sim_cmd.insert(sim_cmd.end(), opt.sim_args.begin(), opt.sim_args.end());

  const std::string bus_name = std::string("mbc-") + id_hex;
  if (opt.print_commands_only) {
    const std::string prefix = opt.bus == "host" ? "" : "ip netns exec " + bus_name + " ";
    std::printf("# a private bus: ip netns add %s && ip -n %s link set lo up && "
                "ip -n %s route add 224.0.0.0/4 dev lo\n",
                bus_name.c_str(), bus_name.c_str(), bus_name.c_str());
    std::printf("%s%s\n", prefix.c_str(), CommandLine(logger_cmd).c_str());
    if (!faults_cmd.empty()) std::printf("%s%s\n", prefix.c_str(), CommandLine(faults_cmd).c_str());
    std::printf("%s%s\n%s%s\n", prefix.c_str(), CommandLine(controller_cmd).c_str(), prefix.c_str(),
                CommandLine(sim_cmd).c_str());
    return 0;
  }

  std::unique_ptr<PrivateBus> bus;
  if (opt.bus == "host") {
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
      bus = std::make_unique<PrivateBus>(bus_name);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "mbc run: %s\n", e.what());
      return kRunConfigError;
    }
  }
  std::fprintf(stderr, "mbc run: scenario %s, %s clock, run id %s, output in %s\n", sc.name.c_str(),
               realtime ? "realtime" : "lockstep", id_hex, out.c_str());
  if (bus) std::fprintf(stderr, "mbc run: private bus %s; %s\n", bus->id().c_str(), bus->AttachHint().c_str());
  std::fprintf(stderr, "mbc run: processes (output in %s/*.log):\n  %s\n", out.c_str(),
               CommandLine(logger_cmd).c_str());
  if (!faults_cmd.empty()) std::fprintf(stderr, "  %s\n", CommandLine(faults_cmd).c_str());
  std::fprintf(stderr, "  %s\n  %s\n", CommandLine(controller_cmd).c_str(),
               CommandLine(sim_cmd).c_str());

  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::fprintf(stderr, "mbc run: cannot open LCM at %s\n", url.c_str());
    return kRunConfigError;
  }
  Listener heard;
  heard.end_time = sc.duration_s - 1.5 * sc.control_period_s;
  lcm.subscribe(bus::kSimTruthChannel, &Listener::OnTruth, &heard);
  lcm.subscribe(bus::kControllerEventsChannel, &Listener::OnEvent, &heard);
  lcm.subscribe(bus::kSimStatusChannel, &Listener::OnEvent, &heard);
  lcm.subscribe(bus::kFaultsEventsChannel, &Listener::OnEvent, &heard);

  Child logger{opt.use_lcm_logger ? "lcm-logger" : "mbc record"}, controller{"mbc-controller"},
      sim{"mbc-sim"}, injector{"mbc faults"};
  if (opt.rt_priority > 0) {
    // The launcher takes the priority first, which tells whether its
    // children may have it.
    sched_param sp{};
    sp.sched_priority = opt.rt_priority;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0) {
      controller.rt_priority = sim.rt_priority = injector.rt_priority = logger.rt_priority =
          opt.rt_priority;
      std::fprintf(stderr, "mbc run: SCHED_FIFO %d for every process of the run\n",
                   opt.rt_priority);
    } else {
      std::fprintf(stderr,
                   "mbc run: --rt-priority %d refused (%s; needs root or an rtprio limit): running "
                   "SCHED_OTHER\n",
                   opt.rt_priority, std::strerror(errno));
    }
  }
  std::vector<std::pair<std::string, double>> restarts;
  std::string failure;
  const auto t_start = Clock::now();
  auto pump = [&](double seconds) {
    const auto end = Clock::now() + std::chrono::duration<double>(seconds);
    while (Clock::now() < end) lcm.handleTimeout(10);
  };
  if (!logger.Start(logger_cmd, (out / "logger.log").string())) failure = "cannot start the logger";
  pump(0.3);
  if (failure.empty() && logger.Poll()) failure = logger.Describe() + " at start (see logger.log)";
  if (failure.empty() && !faults_cmd.empty()) {
    if (!injector.Start(faults_cmd, (out / "faults.log").string())) {
      failure = "cannot start mbc faults";
    }
    const auto faults_end = Clock::now() + std::chrono::seconds(10);
    while (failure.empty() && !heard.faults_started && Clock::now() < faults_end) {
      lcm.handleTimeout(10);
      if (injector.Poll()) failure = injector.Describe() + " at start (see faults.log)";
    }
    if (failure.empty() && !heard.faults_started) failure = "mbc faults did not start within 10 s";
  }
  if (failure.empty() && !controller.Start(controller_cmd, (out / "mbc-controller.log").string())) {
    failure = "cannot start mbc-controller";
  }
  const auto wait_end = Clock::now() + std::chrono::seconds(10);
  while (failure.empty() && !heard.controller_started && Clock::now() < wait_end) {
    lcm.handleTimeout(10);
    if (controller.Poll()) failure = controller.Describe() + " at start (see mbc-controller.log)";
  }
  if (failure.empty() && !heard.controller_started) failure = "mbc-controller did not start within 10 s";
  std::unique_ptr<SnapshotCamera> camera;
  std::vector<double> snapshot_times;
  std::vector<std::string> sim_env;
  if (failure.empty() && opt.snapshots > 0) {
    try {
      camera = std::make_unique<SnapshotCamera>(out.string());
      std::vector<double> starts;
      for (const PushSpec& p : sc.pushes) starts.push_back(p.start_s);
      snapshot_times = SnapshotTimes(sc.duration_s, starts, opt.snapshots);
      sim_cmd.push_back("--visualize");
      sim_env.push_back("DISPLAY=" + camera->display());
    } catch (const std::exception& e) {
      failure = e.what();
    }
  }
  if (failure.empty() && !sim.Start(sim_cmd, (out / "mbc-sim.log").string(), sim_env)) {
    failure = "cannot start mbc-sim";
  }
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
      if (!sim.Succeeded()) failure = sim.Describe() + " (see mbc-sim.log)";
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
      restarts.emplace_back(why, heard.sim_time);
      if (opt.restart_delay_s > 0) pump(opt.restart_delay_s);
      const int rt_priority = controller.rt_priority;
      controller = Child{"mbc-controller"};
      controller.rt_priority = rt_priority;
      if (!controller.Start(controller_cmd, (out / "mbc-controller.log").string(), {}, true)) {
        failure = "cannot restart mbc-controller";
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
                   heard.sim_time, sc.duration_s, wall > 0 ? heard.sim_time / wall : 0.0,
                   tty ? "   " : "\n");
    }
  }
  if (!opt.quiet && tty) std::fprintf(stderr, "\n");
  const double wall_time = std::chrono::duration<double>(Clock::now() - t_start).count();
  if (failure.empty()) heard.collecting = false;

  // Stop in order: the simulator, then the controller, then the logger
  // (SIGINT makes lcm-logger flush and close the file).
  sim.Stop(SIGTERM, 3.0);
  // A controller that lost its simulator says so (safe mode) before it stops.
  if (!failure.empty()) pump(0.2);
  controller.Stop(SIGTERM, 3.0);
  injector.Stop(SIGTERM, 3.0);
  pump(0.2);
  logger.Stop(SIGINT, 5.0);
  if (opt.rt_priority > 0) {
    sched_param sp{};
    sched_setscheduler(0, SCHED_OTHER, &sp);  // the summary is no real-time work
  }
  if (!failure.empty()) std::fprintf(stderr, "mbc run: stopped: %s\n", failure.c_str());
  for (const std::string& m : heard.sim_messages) std::fprintf(stderr, "mbc run: heard %s\n", m.c_str());

  RunFacts facts;
  facts.scenario = sc.name;
  facts.run_id = run_id;
  facts.duration_s = sc.duration_s;
  facts.control_period_s = sc.control_period_s;
  facts.wall_time_s = wall_time;
  facts.process_failure = failure;
  facts.controller_restarts = restarts;
  for (const PushSpec& p : sc.pushes) facts.pushes.emplace_back(p.start_s, p.start_s + p.duration_s);
  std::ifstream sim_summary(sim_summary_path);
  if (sim_summary) {
    try {
      facts.sim_summary = nlohmann::json::parse(sim_summary);
    } catch (const nlohmann::json::exception&) {
      std::fprintf(stderr, "mbc run: %s is not valid JSON\n", sim_summary_path.c_str());
    }
  }
  std::ifstream controller_summary(controller_summary_path);
  if (controller_summary) {
    try {
      facts.controller_summary = nlohmann::json::parse(controller_summary);
    } catch (const nlohmann::json::exception&) {
      std::fprintf(stderr, "mbc run: %s is not valid JSON\n", controller_summary_path.c_str());
    }
  }
  if (!faults_cmd.empty()) {
    std::ifstream faults_summary(faults_summary_path);
    try {
      if (faults_summary) facts.faults_summary = nlohmann::json::parse(faults_summary);
    } catch (const nlohmann::json::exception&) {
      std::fprintf(stderr, "mbc run: %s is not valid JSON\n", faults_summary_path.c_str());
    }
  }
  nlohmann::json summary;
  try {
    summary = SummarizeLog(model, log_path, facts);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbc run: %s\n", e.what());
    return kRunFell;
  }
  std::ofstream((out / "summary.json").string()) << summary.dump(2) << "\n";
  std::printf("%s: %s%s\n", sc.name.c_str(), summary["survived"].get<bool>() ? "survived" : "FELL",
              summary["fall_reason"].is_null() ? "" : (" (" + summary["fall_reason"].get<std::string>() + ")").c_str());
  std::printf("  sim %.2f s in %.2f s wall (real-time factor %.1f), %lld ticks\n",
              summary["sim_time_s"].get<double>(), wall_time,
              summary["real_time_factor"].get<double>(), static_cast<long long>(summary["ticks"].get<std::int64_t>()));
  std::printf("  CoM error max %.4f m, final %.4f m; min CoP margin %.4f m; max foot slip %.4f m\n",
              summary["max_com_error_m"].get<double>(), summary["final_com_error_m"].get<double>(),
              summary["min_cop_margin_m"].get<double>(), summary["max_foot_slip_m"].get<double>());
  std::printf("  tick p50 %.1f us, p99 %.1f us, max %.1f us; deadline misses %lld, late commands %lld\n",
              summary["tick_us"]["p50"].get<double>(), summary["tick_us"]["p99"].get<double>(),
              summary["tick_us"]["max"].get<double>(),
              static_cast<long long>(summary["deadline_misses"].get<std::int64_t>()),
              static_cast<long long>(summary["commands_late"].get<std::int64_t>()));
  std::printf("  summary: %s\n", (out / "summary.json").c_str());
  if (camera) {
    const std::string strip = camera->Finish();
    std::printf("  snapshots: %s\n", strip.empty() ? "none taken" : strip.c_str());
  }
  return summary["survived"].get<bool>() ? kRunSurvived : kRunFell;
}

}  // namespace mbc::run
