#include "mbc/run/snapshots.h"

#include "mbc/process/spawn.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

namespace mbc::run {
namespace {

namespace fs = std::filesystem;

/// Runs a tool of the camera (xwd, convert); its exit status, 127 when it cannot start.
int Tool(const std::vector<std::string>& argv) {
  try {
    return process::Run(argv);
  } catch (const process::SpawnError& e) {
    std::fprintf(stderr, "mbc run: %s\n", e.what());
    return 127;
  }
}

/// A frame smaller than this is a black screen (the window not up yet).
constexpr std::uintmax_t kMinFrameBytes = 5000;

}  // namespace

bool OnPath(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (!dir.empty() && access((fs::path(dir) / program).c_str(), X_OK) == 0) return true;
  }
  return false;
}

std::vector<double> SnapshotTimes(double duration_s, const std::vector<double>& push_starts,
                                  int n) {
  std::vector<double> t;
  if (n <= 0) return t;
  double a = 0.0, b = duration_s;
  if (!push_starts.empty()) {
    a = std::max(0.0, push_starts.front() - 0.2);
    b = std::min(duration_s, push_starts.front() + 1.4);
  }
  for (int k = 0; k < n; ++k) t.push_back(n == 1 ? a : a + (b - a) * k / (n - 1));
  return t;
}

SnapshotCamera::SnapshotCamera(const std::string& dir) : dir_(dir) {
  std::string missing;
  for (const char* p : {"Xvfb", "xwd", "convert"}) {
    if (!OnPath(p)) missing += std::string(missing.empty() ? "" : ", ") + p;
  }
  if (!missing.empty()) {
    throw std::runtime_error("--snapshots needs " + missing +
                             " (apt-get install --no-install-recommends xvfb x11-apps imagemagick "
                             "libgl1-mesa-dri)");
  }
  int n = 90;
  while (n < 200 && (fs::exists("/tmp/.X11-unix/X" + std::to_string(n)) ||
                     fs::exists("/tmp/.X" + std::to_string(n) + "-lock"))) {
    ++n;
  }
  display_ = ":" + std::to_string(n);
  process::SpawnOptions xvfb;
  xvfb.new_process_group = true;
  xvfb.stdout_to = process::Redirect::File((fs::path(dir_) / "xvfb.log").string());
  xvfb.stderr_to = process::Redirect::Stdout();
  xvfb_ = process::Spawn(
      {"Xvfb", display_, "-screen", "0", "1280x800x24", "+extension", "GLX", "-nolisten", "tcp"},
      xvfb);  // a SpawnError is the std::runtime_error the header promises
  for (int i = 0; i < 100 && !fs::exists("/tmp/.X11-unix/X" + std::to_string(n)); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

SnapshotCamera::~SnapshotCamera() { xvfb_.Stop(SIGTERM, 5.0); }

bool SnapshotCamera::Take(int k, double t) {
  const std::string base = (fs::path(dir_) / ("snapshot_" + std::to_string(k))).string();
  const std::string xwd = base + ".xwd", png = base + ".png";
  if (Tool({"xwd", "-root", "-silent", "-display", display_, "-out", xwd}) != 0) return false;
  // The visualizer's window on the black root: trimmed and scaled. Before the
  // window is up the screen is black and trims to almost nothing.
  const int rc = Tool({"convert", "xwd:" + xwd, "-trim", "+repage", "-resize", "320x", png});
  std::error_code ec;
  fs::remove(xwd, ec);
  if (rc != 0 || !fs::exists(png) || fs::file_size(png) < kMinFrameBytes) {
    fs::remove(png, ec);
    return false;
  }
  frames_.emplace_back(png, t);
  return true;
}

std::string SnapshotCamera::Finish() {
  if (frames_.empty()) return "";
  std::vector<std::string> strip = {"convert"};
  for (const auto& frame : frames_) strip.push_back(frame.first);
  // The frames' simulation times, in order, beside the strip.
  nlohmann::json times_s = nlohmann::json::array();
  for (const auto& frame : frames_) times_s.push_back(frame.second);
  std::ofstream((fs::path(dir_) / "snapshots.json").string())
      << nlohmann::json{{"times_s", times_s}}.dump() << "\n";
  const std::string out = (fs::path(dir_) / "snapshots.png").string();
  strip.push_back("+append");
  strip.push_back(out);
  return Tool(strip) == 0 ? out : "";
}

}  // namespace mbc::run
