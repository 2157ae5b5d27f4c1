// mbc plot: figures of a run (CoM, CoP in the soles, momentum rates, foot
// forces, tick time) from its log.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include <nlohmann/json.hpp>

#include "cmd_common.h"
#include "mbc/controller/robot_model.h"
#include "mbc/plot/plot.h"
#include "mbc/simulator/scenario.h"

namespace mbc::cli {
namespace {

int Plot(const std::string& run_dir_or_log, std::string out_dir) {
  namespace fs = std::filesystem;
  const std::string log = plot::ResolveLog(run_dir_or_log);
  if (!fs::exists(log)) throw UsageError("mbc plot: no LCM log at " + log);
  if (out_dir.empty()) out_dir = (fs::path(log).parent_path() / "plots").string();
  // The run's robot, as its summary names it (runs before robot files: the biped).
  std::string robot_file;
  std::ifstream summary(fs::path(log).parent_path() / "summary.json");
  if (summary) {
    const nlohmann::json s = nlohmann::json::parse(summary, nullptr, false);
    if (s.is_object() && s.contains("robot_file") && s["robot_file"].is_string()) {
      robot_file = s["robot_file"].get<std::string>();
    }
  }
  const RobotModel model = RobotModel::LoadFile(models::RobotFileOrDefault(robot_file));
  const int status = plot::PlotLog(model, log, out_dir);
  if (status != 0)
    std::fprintf(stderr, "mbc plot: the plotting script failed (status %d)\n", status);
  return status == 0 ? 0 : 1;
}

}  // namespace

int PlotAfterRun(const std::string& scenario_path, const std::string& out_dir) {
  std::string dir = out_dir;
  if (dir.empty())
    dir = (std::filesystem::path("runs") / LoadScenario(scenario_path).name).string();
  return Plot(dir, "");
}

Command AddPlotCommand(CLI::App* parent) {
  struct Options {
    std::string input;
    std::string out_dir;
  };
  auto o = std::make_shared<Options>();
  CLI::App* app = parent->add_subcommand(
      "plot",
      "PNG figures of a run like the paper's Fig. 8: CoM against desired, each foot's CoP in its "
      "sole, desired and admissible momentum rates with the push marked, foot forces, tick time");
  app->add_option("run", o->input, "Run directory (with log.lcm) or an LCM log")
      ->required()
      ->check(CLI::ExistingPath);
  app->add_option("--out", o->out_dir, "Output directory (default: plots/ next to the log)");
  return {app, [o]() { return Plot(o->input, o->out_dir); }};
}

}  // namespace mbc::cli
