#pragma once

#include <string>
#include <vector>

#include "mbc/controller/robot_model.h"

namespace mbc::plot {

/// Writes CSV with the sole frame of each foot for every MBC_STATE of the
/// log: `utime`, then per foot (l, r) the sole-frame origin p (3, world) and
/// its rotation R (9, row-major, sole axes to world), from the model's
/// forward kinematics. Returns the number of rows. Throws std::runtime_error.
long ExportSoleFrames(const RobotModel& model, const std::string& log_path,
                      const std::string& csv_path);

/// The log of a run directory (DIR/log.lcm) or the log itself.
std::string ResolveLog(const std::string& run_dir_or_log);

/// `mbc plot`: exports the channels the figures need into out_dir/csv,
/// the sole frames, and runs mbc_plot.py, which writes out_dir/*.png.
/// Returns the script's exit status (0 = figures written).
int PlotLog(const RobotModel& model, const std::string& log_path, const std::string& out_dir);

/// Polar plot of one or more envelope.json files (`mbc envelope`), each
/// given as PATH or PATH=LABEL, with the first one's capture bound, by
/// mbc_envelope_plot.py. Returns the script's exit status.
int PlotEnvelopes(const std::vector<std::string>& envelope_jsons, const std::string& out_png);

/// Largest ridden amplitude against period of one or more
/// ground-envelope.json files (`mbc ground-envelope`), each PATH or
/// PATH=LABEL, beside each file's LIPM bound, by
/// mbc_ground_envelope_plot.py. Returns the script's exit status.
int PlotGroundEnvelopes(const std::vector<std::string>& ground_jsons, const std::string& out_png);

/// Runs a plotting script (argv[0] the interpreter) and waits for it: its
/// exit status, 1 when it was killed, 127 (with a message) when it cannot start.
int RunPlotScript(const std::vector<std::string>& argv);

}  // namespace mbc::plot
