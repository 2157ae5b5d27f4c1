// mbc envelope: the largest survivable push in each direction, by bisection.
#include "cmd_envelope.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "mbc/controller/dynamics.h"
#include "mbc/controller/robot_model.h"
#include "mbc/models/robot_file.h"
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
  cmd_->add_option("--robot", opt_.robot,
                   "Robot file (docs/model.md; default: the scenario's `robot`, else "
                   "config/robots/biped.yaml)")
      ->check(CLI::ExistingFile);
  cmd_->add_option("--body", opt_.body,
                   "Link pushed (at its CoM), or com (the robot's CoM) (default: the robot file's "
                   "push_body; torso on the biped)");
  cmd_->add_option("--max-impulse", opt_.max_impulse_ns, "Upper end of the search [N s]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd_->add_option("--tolerance", opt_.tolerance_ns, "Width of the final bracket [N s]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  for (double f : envelope::kProbeFractions) {
    std::ostringstream os;
    os << f;
    probes_ += (probes_.empty() ? "" : ",") + os.str();
  }
  cmd_->add_option("--probes", probes_,
                   "Fractions of the answer tried once the bracket has closed, comma-separated, "
                   "each in (0, 1), or none; a probe that falls resumes the bisection below it")
      ->capture_default_str()
      ->check([](const std::string& text) {
        std::vector<double> fractions;
        return envelope::ParseProbeFractions(text, &fractions)
                   ? std::string()
                   : std::string("expected fractions in (0, 1) separated by commas, or none");
      });
  cmd_->add_option("--jobs", opt_.jobs, "Trials at once")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd_->add_option("--mode", opt_.mode,
                   "Override the scenario's controller.mode (balance, net_wrench, joint_pd, "
                   "zero_torque)")
      ->check([](const std::string& text) {
        ControllerMode mode;
        return ParseControllerMode(text, &mode) ? std::string()
                                                : std::string("must be ") + kControllerModeNames;
      });
  cmd_->add_option("--strategy", opt_.strategy,
                   "Override the scenario's controller.strategy (linear_priority, "
                   "angular_priority or a number in [0, 1])");
  cmd_->add_option("--params", opt_.params, "Override the scenario's controller.params (YAML)")
      ->check(CLI::ExistingFile);
  cmd_->add_flag("--no-plot", no_plot_, "Do not draw DIR/envelope.png");
  cmd_->add_flag(
      "--lcm", lcm_,
      "Run each trial as `mbc run`'s processes on a private LCM bus instead of in-process "
      "(`mbc run --in-process`, the default: the same results, faster)");
  cmd_->add_flag("--quiet", quiet_, "No progress lines");
  cmd_->add_option("--shard", shard_,
                   "Compute only directions k with k % N == K (K/N, 0 <= K < N); join the shards' "
                   "envelope.json files with --merge")
      ->check([](const std::string& text) {
        envelope::EnvelopeOptions o;
        return envelope::ParseShard(text, &o) ? std::string() : "expected K/N with 0 <= K < N";
      });
  cmd_->add_option("--print-jobs", print_jobs_,
                   "Print the commands of N shards of this envelope, one a line (outputs in "
                   "DIR/shard-K), for GNU parallel or a job array, and exit")
      ->check(CLI::Range(1, 72));
  cmd_->add_option("--merge", merge_,
                   "Join the envelope.json files of an envelope's shards into DIR/envelope.json "
                   "(no simulation)")
      ->check(CLI::ExistingFile);
}

namespace {

void PrintTable(const nlohmann::json& report, const std::string& path) {
  std::printf("%8s %12s %12s %12s %14s %12s\n", "dir[deg]", "impulse[Ns]", "falls[Ns]", "force[N]",
              "capture[Ns]", "ankle[Ns]");
  for (const nlohmann::json& d : report["directions"]) {
    std::printf("%8.1f %12.2f %12.2f %12.1f %14.2f %12.2f%s\n", d["angle_deg"].get<double>(),
                d["impulse_ns"].get<double>(), d["falls_at_ns"].get<double>(),
                d["force_n"].get<double>(), d["capture_bound_ns"].get<double>(),
                d["ankle_bound_ns"].get<double>(),
                d["monotonic"].get<bool>() ? "" : "  (survived above a fall)");
  }
  std::printf("envelope: %s\n", path.c_str());
}

/// A word for a POSIX shell: as it is when it is safe, else single-quoted.
std::string ShellWord(const std::string& w) {
  if (!w.empty() && w.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                        "0123456789_-+=./,:@%") == std::string::npos) {
    return w;
  }
  std::string out = "'";
  for (char c : w) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

void EnvelopeCommand::Write(const nlohmann::json& report) const {
  const std::string path = (std::filesystem::path(opt_.out_dir) / "envelope.json").string();
  std::ofstream(path) << report.dump(2) << "\n";
  PrintTable(report, path);
  if (no_plot_) return;
  const std::string png = (std::filesystem::path(opt_.out_dir) / "envelope.png").string();
  if (plot::PlotEnvelopes({path}, png) == 0) {
    std::printf("polar plot: %s\n", png.c_str());
  } else {
    std::fprintf(stderr, "mbc envelope: the polar plot failed (envelope.json is written)\n");
  }
}

int EnvelopeCommand::Merge() {
  nlohmann::json report;
  try {
    report = envelope::MergeReportFiles(merge_);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbc envelope: --merge: %s\n", e.what());
    return 2;
  }
  std::filesystem::create_directories(opt_.out_dir);
  Write(report);
  return 0;
}

int EnvelopeCommand::PrintJobs() const {
  for (int k = 0; k < print_jobs_; ++k) {
    std::vector<std::string> words = {opt_.mbc_exe, "envelope", opt_.scenario_path};
    auto add = [&](const char* flag, const std::string& value) {
      words.push_back(flag);
      words.push_back(value);
    };
    auto number = [](double x) {  // the shortest text that reads back as x
      std::ostringstream os;
      for (int digits = 15; digits <= 17; ++digits) {
        os.str("");
        os.precision(digits);
        os << x;
        if (std::stod(os.str()) == x) break;
      }
      return os.str();
    };
    add("--directions", std::to_string(opt_.directions));
    add("--push-duration", number(opt_.push_duration_s));
    add("--push-start", number(opt_.push_start_s));
    if (!opt_.robot.empty()) add("--robot", std::filesystem::absolute(opt_.robot).string());
    if (!opt_.body.empty()) add("--body", opt_.body);
    add("--max-impulse", number(opt_.max_impulse_ns));
    add("--tolerance", number(opt_.tolerance_ns));
    add("--probes", probes_);
    add("--jobs", std::to_string(opt_.jobs));
    if (!opt_.mode.empty()) add("--mode", opt_.mode);
    if (!opt_.strategy.empty()) add("--strategy", opt_.strategy);
    if (!opt_.params.empty()) add("--params", std::filesystem::absolute(opt_.params).string());
    add("--shard", std::to_string(k) + "/" + std::to_string(print_jobs_));
    words.push_back("--no-plot");
    add("--out", (std::filesystem::path(opt_.out_dir) / ("shard-" + std::to_string(k))).string());
    if (quiet_) words.push_back("--quiet");
    if (lcm_) words.push_back("--lcm");
    std::string line;
    for (const std::string& w : words) line += (line.empty() ? "" : " ") + ShellWord(w);
    std::printf("%s\n", line.c_str());
  }
  return 0;
}

int EnvelopeCommand::Execute() {
  std::error_code ec;
  opt_.mbc_exe = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  if (!merge_.empty()) return Merge();
  if (!shard_.empty()) envelope::ParseShard(shard_, &opt_);
  envelope::ParseProbeFractions(probes_, &opt_.probe_fractions);
  opt_.in_process = !lcm_;
  if (print_jobs_ > 0) {
    if (!shard_.empty()) {
      std::fprintf(stderr, "mbc envelope: --print-jobs makes the shards; give no --shard\n");
      return 2;
    }
    opt_.scenario_path = std::filesystem::absolute(opt_.scenario_path).string();
    opt_.out_dir = std::filesystem::absolute(opt_.out_dir).string();
    return PrintJobs();
  }
  Scenario base;
  try {
    base = LoadScenario(opt_.scenario_path);
    if (!opt_.robot.empty()) base.robot = std::filesystem::absolute(opt_.robot).string();
    if (opt_.body.empty()) {
      opt_.body = models::LoadRobotFile(models::RobotFileOrDefault(base.robot)).push_body;
    }
  } catch (const std::exception& e) {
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
  const RobotModel model = RobotModel::LoadFile(models::RobotFileOrDefault(base.robot));
  DynamicsWorkspace dyn(model);
  ConfigVector q = ConfigVector::Zero();
  q(3) = 1;
  UpdateKinematics(model, q, VelocityVector::Zero(), &dyn);
  const double sole_l = model.foot(Foot::kLeft).sole_length,
               sole_w = model.foot(Foot::kLeft).sole_width;
  const double spacing =
      std::abs(dyn.feet[0].X_WS.translation().y() - dyn.feet[1].X_WS.translation().y());
  const double half_x = sole_l / 2;
  const double half_y = base.stance == Stance::kDouble ? (spacing + sole_w) / 2 : sole_w / 2;
  double com_height = 0.9;
  const std::string first_dir =
      "direction_" + std::to_string(results.empty() ? 0 : results[0].index);
  std::ifstream first(std::filesystem::path(opt_.out_dir) / first_dir / "run" / "summary.json");
  if (first) {
    const nlohmann::json s = nlohmann::json::parse(first, nullptr, false);
    if (s.contains("initial_com_m")) com_height = s["initial_com_m"][2].get<double>();
  }
  const nlohmann::json report =
      envelope::EnvelopeReport(opt_, results, model.mass(), com_height, half_x, half_y);
  Write(report);
  return 0;
}

}  // namespace mbc::cli
