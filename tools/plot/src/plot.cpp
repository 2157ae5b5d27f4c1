#include "mbc/plot/plot.h"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "mbc/bus/channels.h"
#include "mbc/bus/inbox.h"
#include "mbc/controller/dynamics.h"
#include "mbc/export/csv_export.h"
#include "mbc/lcmt_robot_state.hpp"
#include "mbc/process/spawn.h"

namespace mbc::plot {

long ExportSoleFrames(const RobotModel& model, const std::string& log_path,
                      const std::string& csv_path) {
  lcm::LogFile log(log_path, "r");
  if (!log.good()) throw std::runtime_error("cannot open LCM log " + log_path);
  std::ofstream out(csv_path);
  if (!out) throw std::runtime_error("cannot write " + csv_path);
  out << "utime";
  for (const char* f : {"l", "r"}) {
    for (int i = 0; i < 3; ++i) out << ',' << f << "_p_" << i;
    for (int i = 0; i < 9; ++i) out << ',' << f << "_R_" << i;
  }
  out << '\n';
  auto ws = std::make_unique<DynamicsWorkspace>(model);
  ConfigVector q;
  VelocityVector v;
  lcmt_robot_state s{};
  long rows = 0;
  char buf[40];
  for (const lcm::LogEvent* ev = log.readNextEvent(); ev != nullptr; ev = log.readNextEvent()) {
    if (ev->channel != bus::kStateChannel) continue;
    if (!bus::DecodeExact(ev->data, static_cast<std::size_t>(ev->datalen), &s)) continue;
    for (int i = 0; i < kNq; ++i) q(i) = s.q[i];
    for (int i = 0; i < kNv; ++i) v(i) = s.v[i];
    if (!q.allFinite() || !v.allFinite() || q.segment<4>(3).norm() < 0.5) continue;
    q.segment<4>(3).normalize();
    UpdateKinematics(model, q, v, ws.get());
    out << s.utime;
    for (int f = 0; f < kNumFeet; ++f) {
      const Eigen::Isometry3d& X = ws->feet[f].X_WS;
      for (int i = 0; i < 3; ++i) {
        std::snprintf(buf, sizeof(buf), ",%.17g", X.translation()(i));
        out << buf;
      }
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
          std::snprintf(buf, sizeof(buf), ",%.17g", X.linear()(r, c));
          out << buf;
        }
      }
    }
    out << '\n';
    ++rows;
  }
  return rows;
}

std::string ResolveLog(const std::string& path) {
  namespace fs = std::filesystem;
  if (fs::is_directory(path)) return (fs::path(path) / "log.lcm").string();
  return path;
}

int PlotLog(const RobotModel& model, const std::string& log_path, const std::string& out_dir) {
  namespace fs = std::filesystem;
  const fs::path csv = fs::path(out_dir) / "csv";
  exporter::ExportCsv(log_path, csv.string(), "MBC_CONTROLLER_STATUS|MBC_SIM_TRUTH|MBC_PUSH");
  const long rows = ExportSoleFrames(model, log_path, (csv / "sole_frames.csv").string());
  if (rows == 0) throw std::runtime_error("no MBC_STATE in " + log_path);
  std::vector<std::string> argv = {MBC_PYTHON3,
                                   MBC_PLOT_SCRIPT,
                                   csv.string(),
                                   out_dir,
                                   "--sole-size",
                                   std::to_string(model.foot(Foot::kLeft).sole_length),
                                   std::to_string(model.foot(Foot::kLeft).sole_width)};
  return RunPlotScript(argv);
}

int PlotEnvelopes(const std::vector<std::string>& envelope_jsons, const std::string& out_png) {
  std::vector<std::string> argv = {MBC_PYTHON3, MBC_ENVELOPE_PLOT_SCRIPT, out_png};
  argv.insert(argv.end(), envelope_jsons.begin(), envelope_jsons.end());
  return RunPlotScript(argv);
}

int PlotGroundEnvelopes(const std::vector<std::string>& ground_jsons, const std::string& out_png) {
  std::vector<std::string> argv = {MBC_PYTHON3, MBC_GROUND_ENVELOPE_PLOT_SCRIPT, out_png};
  argv.insert(argv.end(), ground_jsons.begin(), ground_jsons.end());
  return RunPlotScript(argv);
}

int RunPlotScript(const std::vector<std::string>& argv) {
  try {
    const int rc = process::Run(argv);
    return rc < 0 ? 1 : rc;  // killed by a signal: a failure
  } catch (const process::SpawnError& e) {
    std::fprintf(stderr, "mbc plot: %s\n", e.what());
    return 127;
  }
}

}  // namespace mbc::plot
