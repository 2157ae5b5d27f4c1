#pragma once

// A fresh `mbc run` of a short copy of config/scenarios/forward-push.yaml
// (1 s, push at 0.5 s), in a temporary directory, for the tests of the tools
// that read a run's log. mbc run creates its own private bus.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "mbc/record/log_gaps.h"
#include "subprocess.h"

namespace mbc::testing {

/// Removes a directory when the test leaves the scope, also after a failed ASSERT.
struct RemoveOnExit {
  std::filesystem::path dir;
  ~RemoveOnExit() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
};

struct ShortRun {
  std::filesystem::path dir;
  std::string log;
  std::string output;
  int status = -1;
  bool complete = false;  ///< the log has every message of the run
  std::string gaps;       ///< the log's sequence check (mbc record --check's report)
};

inline std::string ShortScenarioYaml(double duration_s, const std::string& clock) {
  return "name: short-forward-push\n"
         "duration_s: " +
         std::to_string(duration_s) +
         "\n"
         "clock: " +
         clock +
         "\n"
         "stance: double\n"
         "control_period_s: 0.001\n"
         "pushes:\n"
         "  - {start_s: 0.5, duration_s: 0.1, force_n: [120, 0, 0], body: torso}\n"
         "controller: {params: config/controller.yaml, strategy: linear_priority}\n";
}

/// Writes the scenario into a new temporary directory and runs it once.
/// mbc run's logger (`mbc record --builtin`) queues without limit behind a
/// 4 MiB socket buffer, so its log is complete also on a loaded machine; a
/// test that needs the complete log asserts `complete` (and prints `gaps`).
inline ShortRun RunShortScenario(const std::string& tag, double duration_s = 1.0,
                                 const std::vector<std::string>& extra_args = {}) {
  ShortRun r;
  r.dir = std::filesystem::temp_directory_path() / ("mbc_" + tag + "_" + std::to_string(getpid()));
  std::filesystem::create_directories(r.dir);
  const std::string scenario = (r.dir / "scenario.yaml").string();
  std::ofstream(scenario) << ShortScenarioYaml(duration_s, "lockstep");
  std::vector<std::string> argv = {MBC_CLI,  "run", scenario, "--out", (r.dir / "run").string(),
                                   "--quiet"};
  argv.insert(argv.end(), extra_args.begin(), extra_args.end());
  r.log = (r.dir / "run" / "log.lcm").string();
  Subprocess run(argv);
  r.status = run.Wait(120);
  r.output = run.output();
  if (r.status != 0) return r;
  try {
    const mbc::record::LogGapReport gaps = mbc::record::CheckLogGaps(r.log);
    r.complete = gaps.complete();
    r.gaps = mbc::record::FormatGapReport(gaps);
  } catch (const std::exception& e) {
    r.output += e.what();
  }
  return r;
}

}  // namespace mbc::testing
