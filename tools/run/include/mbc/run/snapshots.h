#pragma once

#include <string>
#include <vector>

#include "mbc/process/spawn.h"

namespace mbc::run {

/// Frames of a run through Simbody's visualizer on a virtual screen (Xvfb),
/// for `mbc run --snapshots`: xwd takes each frame, ImageMagick's convert
/// turns them into PNGs and a strip (the paper's Fig. 7).
class SnapshotCamera {
 public:
  /// Starts Xvfb on a free display. Throws std::runtime_error naming what is
  /// missing when Xvfb, xwd or convert is not installed.
  explicit SnapshotCamera(const std::string& dir);
  ~SnapshotCamera();
  SnapshotCamera(const SnapshotCamera&) = delete;
  SnapshotCamera& operator=(const SnapshotCamera&) = delete;

  /// The DISPLAY value for the simulator, e.g. ":93".
  const std::string& display() const { return display_; }
  /// Captures the screen as frame k at simulation time t (DIR/snapshot_k.png).
  /// Returns false, keeping nothing, while the visualizer's window is not up.
  bool Take(int k, double t);
  /// Converts the frames, writes DIR/snapshots.png (frames side by side, left
  /// to right) and DIR/snapshots.json (their simulation times), and returns
  /// the strip's path, or an empty string when no frame was taken.
  std::string Finish();

 private:
  std::string dir_;
  std::string display_;
  process::Child xvfb_;
  std::vector<std::pair<std::string, double>> frames_;
};

/// n simulation times for the frames: around the first push (from 0.2 s
/// before it to 1.4 s after it starts) when there is one, else spread over
/// the whole duration.
std::vector<double> SnapshotTimes(double duration_s, const std::vector<double>& push_starts, int n);

/// True when `program` is an executable on PATH.
bool OnPath(const std::string& program);

}  // namespace mbc::run
