// mbc run --plot on a fresh short run: every figure exists and has content;
// the sole frames written for the CoP figure agree with the simulator's
// contact points (Simbody) on the sole plane.
#include "mbc/plot/plot.h"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>

#include "mbc/export/csv_export.h"
#include "run_fixture.h"

namespace mbc::plot {
namespace {

std::vector<std::map<std::string, double>> ReadNumericCsv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) header.push_back(h);
  std::vector<std::map<std::string, double>> rows;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::map<std::string, double> row;
    std::size_t i = 0;
    for (std::string c; std::getline(ls, c, ',') && i < header.size(); ++i)
      row[header[i]] = std::strtod(c.c_str(), nullptr);
    rows.push_back(row);
  }
  return rows;
}

TEST(Plot, RunWithPlotWritesEveryFigure) {
  const mbc::testing::ShortRun run = mbc::testing::RunShortScenario("plot", 1.0, {"--plot"});
  const mbc::testing::RemoveOnExit cleanup{run.dir};
  ASSERT_EQ(run.status, 0) << run.output;
  ASSERT_TRUE(run.complete) << "mbc run's log misses messages:\n" << run.gaps;
  const std::filesystem::path plots = run.dir / "run" / "plots";
  for (const char* png : {"com.png", "cop.png", "momentum.png", "forces.png", "tick.png"}) {
    SCOPED_TRACE(png);
    ASSERT_TRUE(std::filesystem::exists(plots / png)) << run.output;
    EXPECT_GT(std::filesystem::file_size(plots / png), 10'000u);
    std::ifstream f(plots / png, std::ios::binary);
    char magic[8] = {};
    f.read(magic, 8);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  }

  // Sole frames: one row per state; a loaded sole's plane holds the
  // simulator's CoP (Simbody's contact against our kinematics), and the
  // CoP lies inside the 0.22 x 0.12 m sole.
  const auto frames = ReadNumericCsv((plots / "csv" / "sole_frames.csv").string());
  const auto truth = ReadNumericCsv((plots / "csv" / "MBC_SIM_TRUTH.csv").string());
  ASSERT_EQ(frames.size(), 1001u);
  ASSERT_EQ(truth.size(), frames.size());
  int checked = 0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    ASSERT_EQ(frames[k].at("utime"), truth[k].at("utime"));
    for (int f = 0; f < 2; ++f) {
      if (truth[k].at("foot_loaded_" + std::to_string(f)) == 0) continue;
      const std::string p = f == 0 ? "l_" : "r_";
      double d[3];
      for (int i = 0; i < 3; ++i) {
        d[i] = truth[k].at("foot_cop_" + std::to_string(f) + "_" + std::to_string(i)) -
               frames[k].at(p + "p_" + std::to_string(i));
      }
      double local[3];  // R^T d
      for (int c = 0; c < 3; ++c) {
        local[c] = 0;
        for (int r = 0; r < 3; ++r)
          local[c] += frames[k].at(p + "R_" + std::to_string(3 * r + c)) * d[r];
      }
      EXPECT_NEAR(local[2], 0.0, 2e-3) << "seq " << k << " foot " << f;
      EXPECT_LE(std::abs(local[0]), 0.11 + 1e-3);
      EXPECT_LE(std::abs(local[1]), 0.06 + 1e-3);
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST(Plot, ResolveLogAndMissingLog) {
  EXPECT_EQ(ResolveLog("/tmp"), "/tmp/log.lcm");
  EXPECT_EQ(ResolveLog("/tmp/x.lcm"), "/tmp/x.lcm");
  const RobotModel model = RobotModel::Default();
  EXPECT_THROW(ExportSoleFrames(model, "/nonexistent.lcm", "/tmp/never.csv"), std::runtime_error);
}

}  // namespace
}  // namespace mbc::plot
