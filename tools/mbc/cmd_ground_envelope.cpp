// mbc ground-envelope: the largest support motion ridden at each period, by bisection.
#include "cmd_ground_envelope.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "mbc/controller/robot_model.h"
#include "mbc/plot/plot.h"
#include "mbc/simulator/scenario.h"

namespace mbc::cli {

GroundEnvelopeCommand::GroundEnvelopeCommand(CLI::App* app) {
  cmd_ = app->add_subcommand(
      "ground-envelope",
      "Find, by bisection over lockstep runs, the largest amplitude of a family of support "
      "motions the robot rides at each period; writes DIR/ground-envelope.json");
  opt_.scenario_path = std::string(MBC_CONFIG_DIR) + "/scenarios/forward-push.yaml";
  opt_.out_dir = "runs/ground-envelope";
  cmd_->add_option("scenario", opt_.scenario_path,
                   "Base scenario (stance, friction, controller; its plates and pushes are "
                   "replaced)")
      ->capture_default_str()
      ->check(CLI::ExistingFile);
  cmd_->add_option("--out", opt_.out_dir, "Output directory")->capture_default_str();
  cmd_->add_option("--family", family_,
                   std::string("Support motion: ") + envelope::kGroundFamilyNames)
      ->capture_default_str()
      ->check([](const std::string& text) {
        envelope::GroundFamily f;
        return envelope::ParseGroundFamily(text, &f)
                   ? std::string()
                   : std::string("must be ") + envelope::kGroundFamilyNames;
      });
  cmd_->add_option("--robot", opt_.robot,
                   "Robot file (docs/model.md; default: the scenario's `robot`, else "
                   "config/robots/biped.yaml)")
      ->check(CLI::ExistingFile);
  cmd_->add_option("--params", opt_.params, "Override the scenario's controller.params (YAML)")
      ->check(CLI::ExistingFile);
  cmd_->add_option("--incline-deg", opt_.incline_deg,
                   "Plate inclination of the pitched and rolled families (negative: the other "
                   "way) [deg]")
      ->check(CLI::Range(-20.0, 20.0))
      ->capture_default_str();
  cmd_->add_option("--periods", opt_.periods_s, "Periods of the motion [s]")
      ->delimiter(',')
      ->check(CLI::Range(0.2, 60.0))
      ->capture_default_str();
  cmd_->add_option("--max-amplitude", opt_.max_amplitude_m, "Upper end of the search [m]")
      ->check(CLI::Range(0.001, 2.0))
      ->capture_default_str();
  cmd_->add_option("--tolerance", opt_.tolerance_m, "Width of the final bracket [m]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd_->add_option("--run-periods", opt_.run_periods,
                   "Each trial lasts this many periods (of the slower plate) ...")
      ->check(CLI::Range(0.5, 20.0))
      ->capture_default_str();
  cmd_->add_option("--run-extra", opt_.run_extra_s, "... plus this long [s]")
      ->check(CLI::Range(0.0, 60.0))
      ->capture_default_str();
  cmd_->add_option("--jobs", opt_.jobs, "Trials at once (one period each)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd_->add_flag("--no-plot", no_plot_, "Do not draw DIR/ground-envelope.png");
  cmd_->add_flag("--lcm", lcm_,
                 "Run each trial as `mbc run`'s processes on a private LCM bus instead of "
                 "in-process (the default: the same results, faster)");
  cmd_->add_flag("--quiet", quiet_, "No progress lines");
  cmd_->add_option("--shard", shard_,
                   "Compute only periods k with k % N == K (K/N, 0 <= K < N); join the shards' "
                   "ground-envelope.json files with --merge")
      ->check([](const std::string& text) {
        envelope::EnvelopeOptions o;
        return envelope::ParseShard(text, &o) ? std::string() : "expected K/N with 0 <= K < N";
      });
  cmd_->add_option("--merge", merge_,
                   "Join the ground-envelope.json files of an envelope's shards into "
                   "DIR/ground-envelope.json (no simulation)")
      ->check(CLI::ExistingFile);
}

namespace {

void PrintTable(const nlohmann::json& report, const std::string& path) {
  std::printf("%s (z %.3f m, d %.3f m)\n", report["family"].get<std::string>().c_str(),
              report["com_height_m"].get<double>(), report["edge_distance_m"].get<double>());
  std::printf("%9s %12s %10s %10s %10s %7s\n", "period[s]", "ridden[m]", "fails[m]", "because",
              "bound[m]", "trials");
  for (const nlohmann::json& p : report["periods"]) {
    std::printf("%9.2f %12.3f %10.3f %10s %10.3f %7d%s\n", p["period_s"].get<double>(),
                p["amplitude_m"].get<double>(), p["fails_at_m"].get<double>(),
                p["fails_because"].is_null() ? "-" : p["fails_because"].get<std::string>().c_str(),
                p["bound_m"].get<double>(), p["trials"].get<int>(),
                p["monotonic"].get<bool>() ? "" : "  (rode above a failure)");
  }
  std::printf("ground envelope: %s\n", path.c_str());
}

}  // namespace

void GroundEnvelopeCommand::Write(const nlohmann::json& report) const {
  const std::string path = (std::filesystem::path(opt_.out_dir) / "ground-envelope.json").string();
  std::ofstream(path) << report.dump(2) << "\n";
  PrintTable(report, path);
  if (no_plot_) return;
  const std::string png = (std::filesystem::path(opt_.out_dir) / "ground-envelope.png").string();
  if (plot::PlotGroundEnvelopes({path}, png) == 0) {
    std::printf("plot: %s\n", png.c_str());
  } else {
    std::fprintf(stderr,
                 "mbc ground-envelope: the plot failed (ground-envelope.json is written)\n");
  }
}

int GroundEnvelopeCommand::Merge() {
  nlohmann::json report;
  try {
    report = envelope::MergeReportFiles(merge_, "periods", "periods_total");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbc ground-envelope: --merge: %s\n", e.what());
    return 2;
  }
  std::filesystem::create_directories(opt_.out_dir);
  Write(report);
  return 0;
}

int GroundEnvelopeCommand::Execute() {
  std::error_code ec;
  opt_.mbc_exe = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  if (!merge_.empty()) return Merge();
  envelope::ParseGroundFamily(family_, &opt_.family);
  if (!shard_.empty()) {
    envelope::EnvelopeOptions o;
    envelope::ParseShard(shard_, &o);
    opt_.shard_index = o.shard_index;
    opt_.shard_count = o.shard_count;
  }
  opt_.in_process = !lcm_;
  std::vector<envelope::PeriodResult> results;
  try {
    results = envelope::ComputeGroundEnvelope(opt_, [this](const std::string& line) {
      if (!quiet_) std::fprintf(stderr, "mbc ground-envelope: %s\n", line.c_str());
    });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbc ground-envelope: %s\n", e.what());
    return 1;
  }
  // d: from the sole's centre to its toe or heel (motion along x) or to its
  // side (along y), from the model; z: the CoM height the first trial's
  // controller saw, as `mbc envelope` takes it.
  const std::string robot =
      !opt_.robot.empty() ? opt_.robot : LoadScenario(opt_.scenario_path).robot;
  const RobotModel model = RobotModel::LoadFile(models::RobotFileOrDefault(robot));
  const double d = opt_.family.axis == 0 ? model.foot(Foot::kLeft).sole_length / 2
                                         : model.foot(Foot::kLeft).sole_width / 2;
  double com_height = 0.9;
  const std::string first_dir = "period_" + std::to_string(results.empty() ? 0 : results[0].index);
  std::ifstream first(std::filesystem::path(opt_.out_dir) / first_dir / "run" / "summary.json");
  if (first) {
    const nlohmann::json s = nlohmann::json::parse(first, nullptr, false);
    if (s.contains("initial_com_m")) com_height = s["initial_com_m"][2].get<double>();
  }
  // To the micrometre: trials of other amplitudes (another shard's) start
  // at the same height but differ in the last digits, and shards must agree.
  com_height = std::round(com_height * 1e6) / 1e6;
  Write(envelope::GroundReport(opt_, results, com_height, d));
  return 0;
}

}  // namespace mbc::cli
