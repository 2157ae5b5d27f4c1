// mbc envelope: the largest survivable push in each direction, by bisection.
#include "cmd_envelope.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include "mbc/controller/dynamics.h"
#include "mbc/controller/robot_model.h"
#include "mbc/plot/plot.h"

namespace mbc::cli {

EnvelopeCommand::EnvelopeCommand(CLI::App* app) {
  cmd_ = app->add_subcommand(
      "envelope",
      "Find, by bisection over lockstep runs, the largest push impulse the robot survives in each "
      "of N horizontal directions; writes DIR/envelope.json");
  opt_.scenario_path = std::string(MBC_CONFIG_DIR) + "/scenarios/forward-push.yaml";
  opt_.out_dir = "runs/envelope";
  opt_.jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  cmd_->add_option("scenario", opt_.scenario_path, "Base scenario (stance, plates, controller)")
      ->capture_default_str()
      ->check(CLI::ExistingFile);
  cmd_->add_option("--out", opt_.out_dir, "Output directory")->capture_default_str();
  cmd_->add_option("--directions", opt_.directions, "Number of directions")
      ->check(CLI::Range(1, 72))
      ->capture_default_str();
  cmd_->add_option("--push-duration", opt_.push_duration_s, "Push duration [s]")
      ->check(CLI::Range(0.001, 1.0))
      ->capture_default_str();
  cmd_->add_option("--push-start", opt_.push_start_s, "Push start [s]")
      ->check(CLI::Range(0.1, 100.0))
      ->capture_default_str();
  cmd_->add_option("--body", opt_.body, "Link pushed (at its CoM)")->capture_default_str();
  cmd_->add_option("--max-impulse", opt_.max_impulse_ns, "Upper end of the search [N s]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd_->add_option("--tolerance", opt_.tolerance_ns, "Width of the final bracket [N s]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd_->add_option("--jobs", opt_.jobs, "Trials at once")->check(CLI::Range(1, 64))->capture_default_str();
  cmd_->add_option("--mode", opt_.mode,
                   "Override the scenario's controller.mode (balance, net_wrench, joint_pd, "
                   "zero_torque)")
      ->check(CLI::IsMember({"balance", "net_wrench", "joint_pd", "zero_torque"}));
  cmd_->add_option("--strategy", opt_.strategy,
                   "Override the scenario's controller.strategy (linear_priority, "
                   "angular_priority or a number in [0, 1])");
  cmd_->add_option("--params", opt_.params, "Override the scenario's controller.params (YAML)")
      ->check(CLI::ExistingFile);
  cmd_->add_flag("--no-plot", no_plot_, "Do not draw DIR/envelope.png");
  cmd_->add_flag("--quiet", quiet_, "No progress lines");
}

int EnvelopeCommand::Execute() {
  std::error_code ec;
  opt_.mbc_exe = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  Scenario base;
  try {
    base = LoadScenario(opt_.scenario_path);
  } catch (const ScenarioError& e) {
    std::fprintf(stderr, "mbc envelope: %s\n", e.what());
    return 2;
  }
  std::vector<envelope::DirectionResult> results;
  try {
    results = envelope::ComputeEnvelope(opt_, [this](const std::string& line) {
      if (!quiet_) std::fprintf(stderr, "mbc envelope: %s\n", line.c_str());
    });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbc envelope: %s\n", e.what());
    return 1;
  }
  // The support rectangle around the CoM, from the model's soles in its zero
  // posture, and the CoM height the first trial's controller saw.
  const RobotModel model = RobotModel::Load(RobotModel::DefaultUrdfPath());
  DynamicsWorkspace dyn(model);
  ConfigVector q = ConfigVector::Zero();
  q(3) = 1;
  UpdateKinematics(model, q, VelocityVector::Zero(), &dyn);
  const double sole_l = model.foot(Foot::kLeft).sole_length, sole_w = model.foot(Foot::kLeft).sole_width;
  const double spacing = std::abs(dyn.feet[0].X_WS.translation().y() - dyn.feet[1].X_WS.translation().y());
  const double half_x = sole_l / 2;
  const double half_y = base.stance == Stance::kDouble ? (spacing + sole_w) / 2 : sole_w / 2;
  double com_height = 0.9;
  std::ifstream first(std::filesystem::path(opt_.out_dir) / "direction_0" / "run" / "summary.json");
  if (first) {
    const nlohmann::json s = nlohmann::json::parse(first, nullptr, false);
    if (s.contains("initial_com_m")) com_height = s["initial_com_m"][2].get<double>();
  }
  const nlohmann::json report =
      envelope::EnvelopeReport(opt_, results, model.mass(), com_height, half_x, half_y);
  const std::string path = (std::filesystem::path(opt_.out_dir) / "envelope.json").string();
  std::ofstream(path) << report.dump(2) << "\n";
  std::printf("%8s %12s %12s %14s\n", "dir[deg]", "impulse[Ns]", "force[N]", "capture[Ns]");
  for (const nlohmann::json& d : report["directions"]) {
    std::printf("%8.1f %12.2f %12.1f %14.2f\n", d["angle_deg"].get<double>(), d["impulse_ns"].get<double>(),
                d["force_n"].get<double>(), d["capture_bound_ns"].get<double>());
  }
  std::printf("envelope: %s\n", path.c_str());
  if (!no_plot_) {
    const std::string png = (std::filesystem::path(opt_.out_dir) / "envelope.png").string();
    if (plot::PlotEnvelopes({path}, png) == 0) {
      std::printf("polar plot: %s\n", png.c_str());
    } else {
      std::fprintf(stderr, "mbc envelope: the polar plot failed (envelope.json is written)\n");
    }
  }
  return 0;
}

}  // namespace mbc::cli
