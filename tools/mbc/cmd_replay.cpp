// mbc replay: a log onto a bus with its timing, or through the controller
// library against the logged commands.
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <regex>
#include <thread>

#include <lcm/lcm-cpp.hpp>

#include "cmd_common.h"
#include "mbc/controller/balance_params.h"
#include "mbc/controller/robot_model.h"
#include "mbc/replay/replay.h"
#include "mbc/replay/through_controller.h"
#include "mbc/run/controller_config.h"
#include "mbc/simulator/scenario.h"

namespace mbc::cli {
namespace {

/// Exit status of --through-controller when the log misses states.
constexpr int kIncompleteLog = 3;

struct ReplayCli {
  std::string log;
  BusOptions bus;
  replay::ReplaySelection selection;
  replay::ReplayOptions replay;
  bool quiet = false;
  bool through_controller = false;
  std::string params;
  std::string scenario;
  std::string robot;
  std::vector<double> friction;
  std::string strategy;
};

/// The strategy option of mbc-controller (mbc::ParseStrategy).
double StrategyOption(const std::string& s) {
  const std::optional<double> v = ParseStrategy(s);
  if (!v) {
    throw UsageError("mbc replay: --strategy " + s +
                     ": expected linear_priority, angular_priority or a number in [0, 1]");
  }
  return *v;
}

int ThroughController(const ReplayCli& o) {
  // What mbc run gave mbc-controller: the scenario's params, strategy and
  // plate friction; explicit options override them.
  std::string params_path = DefaultBalanceParamsPath();
  std::string strategy = o.strategy;
  std::vector<double> friction_opt = o.friction;
  std::string robot = o.robot;
  if (!o.scenario.empty()) {
    run::ControllerConfig config;
    try {
      config = run::ControllerConfigOf(LoadScenario(o.scenario), o.scenario);
    } catch (const ScenarioError& e) {
      throw UsageError(std::string("mbc replay: ") + e.what());
    }
    params_path = config.params_path;
    if (robot.empty()) robot = config.robot_path;
    if (strategy.empty()) strategy = config.strategy;
    if (friction_opt.empty()) friction_opt = {config.friction[0], config.friction[1]};
  }
  if (!o.params.empty()) params_path = o.params;
  BalanceParams params = LoadBalanceParams(params_path);
  if (!strategy.empty()) params.strategy = StrategyOption(strategy);
  std::array<double, kNumFeet> friction{params.default_friction, params.default_friction};
  if (friction_opt.size() == 2) friction = {friction_opt[0], friction_opt[1]};
  const RobotModel model = RobotModel::LoadFile(models::RobotFileOrDefault(robot));
  const replay::ControllerReplayResult r =
      replay::ReplayThroughController(model, params, friction, o.log);
  if (r.diverged) {
    const double max_diff = (r.computed - r.logged).cwiseAbs().maxCoeff();
    std::printf(
        "diverged at seq %lld (log time %.3f s) after %lld identical commands: max |tau - "
        "tau_logged| = %.3g N m\n",
        static_cast<long long>(r.divergent_seq), r.log_time_s,
        static_cast<long long>(r.compared - 1), max_diff);
    std::printf("%s\n", r.report.dump(2).c_str());
    return 1;
  }
  if (r.incomplete) {
    std::printf(
        "inconclusive: the log misses %lld states after seq %lld (lost by the logger); the %lld "
        "commands before were identical\n",
        static_cast<long long>(r.missing_states), static_cast<long long>(r.last_complete_seq),
        static_cast<long long>(r.compared));
    return kIncompleteLog;
  }
  if (r.compared == 0) {
    std::fprintf(stderr,
                 "mbc replay: no MBC_STATE with a balance-mode MBC_COMMAND of the same seq in %s\n",
                 o.log.c_str());
    return kUsageError;
  }
  std::printf("identical (%lld commands)\n", static_cast<long long>(r.compared));
  if (r.safe_mode_resumes > 0) {
    std::printf(
        "  the controller left its damping safe mode %lld times (integrator reset, as logged)\n",
        static_cast<long long>(r.safe_mode_resumes));
  }
  if (r.not_balance + r.unanswered + r.rejected > 0) {
    std::printf(
        "  not compared: %lld states answered in damping or zero-torque mode, %lld states "
        "without a logged command, %lld states the controller rejects\n",
        static_cast<long long>(r.not_balance), static_cast<long long>(r.unanswered),
        static_cast<long long>(r.rejected));
  }
  return 0;
}

/// Space pauses and resumes, s steps one message (pausing first), q quits;
/// the terminal is in non-canonical mode while this lives.
class ReplayKeys {
 public:
  explicit ReplayKeys(replay::ReplayControl* control) : control_(control) {
    if (tcgetattr(STDIN_FILENO, &saved_) != 0) return;
    termios raw = saved_;
    raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    if (tcsetattr(STDIN_FILENO, TCSANOW, &raw) != 0) return;
    active_ = true;
    thread_ = std::thread([this] { Loop(); });
  }
  ~ReplayKeys() {
    done_ = true;
    if (thread_.joinable()) thread_.join();
    if (active_) tcsetattr(STDIN_FILENO, TCSANOW, &saved_);
  }
  ReplayKeys(const ReplayKeys&) = delete;
  ReplayKeys& operator=(const ReplayKeys&) = delete;

 private:
  void Loop() {
    while (!done_) {
      pollfd p{STDIN_FILENO, POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) continue;
      char c = 0;
      if (read(STDIN_FILENO, &c, 1) != 1) continue;
      if (c == ' ') {
        control_->paused = !control_->paused.load();
      } else if (c == 's' || c == '.') {
        if (control_->paused.load()) {
          control_->steps.fetch_add(1);
        } else {
          control_->paused = true;
        }
      } else if (c == 'q') {
        RequestInterrupt();
      }
    }
  }

  replay::ReplayControl* control_;
  termios saved_{};
  bool active_ = false;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

int OntoBus(const ReplayCli& o) {
  std::vector<replay::ReplayEvent> events;
  try {
    events = replay::LoadReplayEvents(o.log, o.selection);
  } catch (const std::regex_error& e) {
    throw UsageError("mbc replay: --channels " + o.selection.channels_regex + ": " + e.what());
  }
  if (events.empty()) {
    std::fprintf(stderr, "mbc replay: nothing to replay in %s with this selection\n",
                 o.log.c_str());
    return 1;
  }
  const std::string url = AttachBus(o.bus, "mbc replay");
  lcm::LCM lcm(url);
  if (!lcm.good()) throw UsageError("mbc replay: cannot open LCM at " + url);
  CatchInterrupts();
  const double first = events.front().t_s;
  const double last = events.back().t_s;
  char speed[32];
  std::snprintf(speed, sizeof(speed), "%g", o.replay.speed);
  std::fprintf(stderr, "mbc replay: %zu messages, log time %.3f..%.3f s, speed %s%s, onto %s\n",
               events.size(), first, last, o.replay.speed > 0 ? speed : "as fast as possible",
               o.replay.loop ? ", looping" : "", url.c_str());
  const bool tty = isatty(STDERR_FILENO) != 0 && !o.quiet;
  replay::ReplayControl control;
  std::unique_ptr<ReplayKeys> keys;
  if (tty && isatty(STDIN_FILENO) != 0) {
    std::fprintf(stderr, "mbc replay: Space pause/resume, s step one message, q quit\n");
    keys = std::make_unique<ReplayKeys>(&control);
  }
  auto next_progress = std::chrono::steady_clock::now();
  const std::int64_t n = replay::ReplayEvents(
      events, o.replay,
      [&](const replay::ReplayEvent& e) {
        lcm.publish(e.channel, e.data.data(), static_cast<unsigned int>(e.data.size()));
      },
      [&](const replay::ReplayProgress& p) {
        if (!tty) return;
        const auto now = std::chrono::steady_clock::now();
        const bool paused = control.paused.load();
        if (now < next_progress && !paused) return;
        next_progress = now + std::chrono::milliseconds(250);
        std::fprintf(stderr, "\rmbc replay: log time %8.3f / %.3f s, %lld messages, pass %d%s   ",
                     p.t_s, last, static_cast<long long>(p.published), p.pass + 1,
                     paused ? "  [PAUSED]" : "");
      },
      InterruptFlag(), &control);
  keys.reset();
  if (tty) std::fprintf(stderr, "\n");
  std::fprintf(stderr, "mbc replay: published %lld messages%s\n", static_cast<long long>(n),
               InterruptFlag()->load() ? " (interrupted)" : "");
  return 0;
}

}  // namespace

Command AddReplayCommand(CLI::App* parent) {
  auto o = std::make_shared<ReplayCli>();
  CLI::App* app = parent->add_subcommand(
      "replay",
      "Replay an LCM log onto a bus with the log's timing, or (--through-controller) feed its "
      "states through the controller library and compare with the logged commands bit for bit");
  app->add_option("log", o->log, "LCM log")->required()->check(CLI::ExistingFile);
  app->add_option("--speed", o->replay.speed, "Replay speed; 0 = as fast as possible")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app->add_option("--from", o->selection.from_s, "Start at this log time [s]")
      ->check(CLI::NonNegativeNumber);
  app->add_option("--to", o->selection.to_s, "End at this log time [s]")
      ->check(CLI::NonNegativeNumber);
  app->add_option("--channels", o->selection.channels_regex,
                  "Only channels matching this regex (whole name)");
  app->add_flag("--loop", o->replay.loop, "Start again at the end, until Ctrl-C");
  app->add_flag("--quiet", o->quiet, "No progress line");
  AddBusOptions(app, &o->bus);
  app->add_flag(
      "--through-controller", o->through_controller,
      "Feed every MBC_STATE through the controller library and compare each torque vector "
      "with the logged MBC_COMMAND of the same seq; exit 0 identical, 1 diverged, 3 the log "
      "misses states (inconclusive)");
  app->add_option("--scenario", o->scenario,
                  "With --through-controller: the run's scenario, for the params, strategy and "
                  "friction mbc run gave the controller")
      ->check(CLI::ExistingFile);
  app->add_option("--robot", o->robot,
                  "Robot file for --through-controller (docs/model.md; default: the scenario's "
                  "`robot`, else config/robots/biped.yaml)")
      ->check(CLI::ExistingFile);
  app->add_option("--params", o->params,
                  "Controller parameters for --through-controller (YAML; default: the scenario's, "
                  "else config/controller.yaml)")
      ->check(CLI::ExistingFile);
  app->add_option("--friction", o->friction,
                  "Friction coefficients left,right given to the controller (as mbc-controller "
                  "--friction; default: the params' default_friction)")
      ->delimiter(',')
      ->expected(2);
  app->add_option("--strategy", o->strategy,
                  "Fig. 4 strategy as mbc-controller --strategy (default: the params' value)");
  return {app, [o]() {
            try {
              return o->through_controller ? ThroughController(*o) : OntoBus(*o);
            } catch (const replay::LogError& e) {
              throw UsageError(std::string("mbc replay: ") + e.what());
            }
          }};
}

}  // namespace mbc::cli
