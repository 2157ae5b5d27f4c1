// mbc-controller: the balance controller as a real-time LCM service.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>

#include "mbc/bus/lcm_url.h"
#include "mbc/bus/netns.h"
#include "mbc/bus/realtime.h"
#include "mbc/controller_service/controller_service.h"

namespace {
std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

int Main(int argc, char** argv) {
  CLI::App app{
      "mbc-controller: momentum-based balance controller (Lee & Goswami) as an LCM service.\n"
      "Subscribes MBC_STATE (or MBC_SENSORS with --state estimated), publishes MBC_COMMAND, "
      "MBC_CONTROLLER_STATUS and MBC_CONTROLLER_EVENTS (and MBC_ESTIMATE)."};
  std::string url = mbc::bus::DefaultLcmUrl();
  std::string robot = mbc::models::DefaultRobotFilePath();
  std::string params_file = mbc::DefaultBalanceParamsPath();
  std::string clock = "sim";
  std::string mode = "balance";
  std::vector<double> friction;
  mbc::ControllerServiceOptions opt;
  app.add_option("--lcm-url", url, "LCM URL (default $LCM_DEFAULT_URL or the mbc default)")
      ->capture_default_str();
  app.add_option("--clock", clock,
                 "sim: one tick per state (lockstep); wall: each state answered as it arrives, and "
                 "a tick every period without one (realtime)")
      ->check(CLI::IsMember({"sim", "wall"}))
      ->capture_default_str();
  app.add_option("--rate", opt.rate_hz,
                 "Wall clock: tick rate without a fresh state (stale guard, safe mode) [Hz]")
      ->check(CLI::Range(1.0, 20000.0))
      ->capture_default_str();
  CLI::Option* params_option =
      app.add_option("--params", params_file,
                     "Controller parameters (YAML); default: the robot file's `params`, else this")
          ->check(CLI::ExistingFile)
          ->capture_default_str();
  app.add_option("--robot", robot, "Robot file (docs/model.md)")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  app.add_option("--friction", friction,
                 "Friction coefficient under the left and right foot, e.g. 0.8,0.6 "
                 "(default: default_friction of the parameters)")
      ->delimiter(',')
      ->expected(2);
  std::string strategy;
  app.add_option("--strategy", strategy,
                 "Fig. 4 strategy: linear_priority (0), angular_priority (1) or a number in "
                 "[0, 1]; overrides the parameter file");
  app.add_option("--mode", mode,
                 "balance (the paper's method); net_wrench or joint_pd (baselines for "
                 "comparison); zero_torque (no control, for fall tests)")
      ->check(CLI::IsMember({"balance", "net_wrench", "joint_pd", "zero_torque"}))
      ->capture_default_str();
  app.add_option("--run-id", opt.run_id, "Accept states of this run only (0: the first seen)")
      ->capture_default_str();
  app.add_option("--timeout", opt.state_timeout_s, "Exit when no state arrives for this long [s]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--duration", opt.duration_s, "Stop after this long, 0 = until stopped [s]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--realtime", opt.realtime,
               "Ask for SCHED_FIFO and mlockall (says what was granted)");
  app.add_option("--cpu", opt.cpu, "Pin the control thread to this CPU")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--quiet", opt.quiet, "No event lines on stderr");
  app.add_option("--state-channel", opt.state_channel,
                 "Channel to take states from (MBC_STATE_FAULTED behind `mbc faults`)")
      ->capture_default_str();
  app.add_option("--sensors-channel", opt.sensors_channel,
                 "With --state estimated: channel to take sensor samples from "
                 "(MBC_SENSORS_FAULTED behind `mbc faults` with sensor faults)")
      ->capture_default_str();
  bool no_stale_guard = false;
  app.add_flag("--no-stale-guard", no_stale_guard,
               "Wall clock, for tests of the guard: never enter the damping safe mode; tick the "
               "balance controller on the newest state however old it is");
  std::string state = "true";
  app.add_option("--state", state,
                 "true: control on MBC_STATE, the simulator's exact state; estimated: on "
                 "MBC_SENSORS through the state estimator (docs/estimation.md), MBC_STATE unread")
      ->check(CLI::IsMember({"true", "estimated"}))
      ->capture_default_str();
  std::string estimator_file = mbc::DefaultEstimatorParamsPath();
  app.add_option("--estimator-params", estimator_file,
                 "State estimator parameters (YAML), with --state estimated")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  std::vector<std::string> support_terms;
  app.add_option("--support-motion", support_terms,
                 "With --state estimated: a known translation of the ground under one foot, "
                 "FOOT:AX,AY,AZ,AMPLITUDE_M,PERIOD_S,PHASE_DEG (displacement AMPLITUDE * "
                 "sin(2 pi t / PERIOD + PHASE) along the world axis AX,AY,AZ); repeat for more "
                 "terms or the other foot. `mbc run` passes the scenario's moving plates");
  std::vector<std::string> support_normals;
  app.add_option("--support-normal", support_normals,
                 "With --state estimated: the surface normal of the ground under one foot, "
                 "FOOT:NX,NY,NZ, world axes (needed for a foot with --support-motion; the "
                 "estimate then starts from that sole lying flat on it)");
  std::string summary_file;
  app.add_option("--summary", summary_file,
                 "At exit, write counters, tick times and the command-stream hash here (JSON)");
  CLI11_PARSE(app, argc, argv);

  try {
    const mbc::models::RobotFile robot_file = mbc::models::LoadRobotFile(robot);
    const mbc::RobotModel model = mbc::RobotModel::Load(robot_file);
    if (params_option->count() == 0 && !robot_file.params_path.empty()) {
      params_file = robot_file.params_path;
    }
    mbc::BalanceParams params = mbc::LoadBalanceParams(params_file);
    std::string error;
    if (!mbc::ApplyModeAndStrategy(mode, strategy, &params, &opt, &error)) {
      std::fprintf(stderr, "mbc-controller: %s\n", error.c_str());
      return 2;
    }
    mbc::ParseStateSource(state, &opt.state_source);
    if (opt.state_source == mbc::StateSource::kEstimated) {
      opt.estimator = mbc::LoadEstimatorParams(estimator_file);
    }
    for (const std::string& text : support_normals) {
      mbc::Foot foot{};
      Eigen::Vector3d normal;
      if (!mbc::ParseSupportNormal(text, &foot, &normal, &error)) {
        std::fprintf(stderr, "mbc-controller: --support-normal %s\n", error.c_str());
        return 2;
      }
      opt.support_motion.described[mbc::index(foot)] = true;
      opt.support_motion.normal_W[mbc::index(foot)] = normal;
    }
    for (const std::string& text : support_terms) {
      mbc::Foot foot{};
      mbc::SupportTranslation term;
      if (!mbc::ParseSupportTranslation(text, &foot, &term, &error)) {
        std::fprintf(stderr, "mbc-controller: --support-motion %s\n", error.c_str());
        return 2;
      }
      opt.support_motion.terms[mbc::index(foot)].push_back(term);
    }
    opt.clock = clock == "sim" ? mbc::ControllerClock::kSim : mbc::ControllerClock::kWall;
    opt.stale_guard = !no_stale_guard;
    opt.friction = {params.default_friction, params.default_friction};
    if (friction.size() == 2) {
      for (double mu : friction) {
        if (!(mu >= 0 && mu < 10)) {
          std::fprintf(stderr, "mbc-controller: --friction %g: must be in [0, 10)\n", mu);
          return 2;
        }
      }
      opt.friction = {friction[0], friction[1]};
    }
    if (mbc::bus::IsMulticastUrl(url) && !mbc::bus::IsLoopbackOnlyNetwork() &&
        std::getenv("MBC_ALLOW_HOST_NETWORK") == nullptr) {
      std::fprintf(
          stderr,
          "mbc-controller: refusing to open multicast sockets in a network namespace with "
          "non-loopback interfaces (IGMP reports would leave the host). Run it through "
          "`mbc run`, inside `unshare -rn`, or set MBC_ALLOW_HOST_NETWORK=1 on a network of "
          "your own.\n");
      return 2;
    }
    // Before LCM starts its receive thread and before the service starts its
    // I/O thread: both inherit the policy and the CPU.
    if (opt.realtime || opt.cpu >= 0) {
      std::fprintf(
          stderr, "mbc-controller: %s\n",
          mbc::bus::RequestRealtime(opt.realtime ? mbc::bus::kLoopPriority : 0, opt.cpu).c_str());
    }
    lcm::LCM lcm(url);
    if (!lcm.good()) {
      std::fprintf(stderr, "mbc-controller: cannot open LCM at %s\n", url.c_str());
      return 2;
    }
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    mbc::ControllerService service(model, params, opt, &lcm);
    const int rc = service.Run(&g_stop);
    std::fprintf(stderr, "mbc-controller: %s\n", service.SummaryLine().c_str());
    if (!summary_file.empty()) {
      std::ofstream out(summary_file);
      out << service.SummaryJson() << "\n";
      if (!out) std::fprintf(stderr, "mbc-controller: cannot write %s\n", summary_file.c_str());
    }
    return rc;
  } catch (const mbc::ModelError& e) {
    std::fprintf(stderr, "mbc-controller: %s\n", e.what());
  } catch (const mbc::ParamsError& e) {
    std::fprintf(stderr, "mbc-controller: %s\n", e.what());
  } catch (const mbc::EstimatorParamsError& e) {
    std::fprintf(stderr, "mbc-controller: %s\n", e.what());
  }
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  // Anything the start-up did not expect (out of memory, an LCM or
  // filesystem error) ends the process with a message and status 2, never
  // with std::terminate.
  try {
    return Main(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbc-controller: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "mbc-controller: unknown exception\n");
  }
  return 2;
}
