#pragma once

// A fresh `mbc run` of a short copy of config/scenarios/forward-push.yaml
// (1 s, push at 0.5 s), in a temporary directory, for the tests of the tools
// that read a run's log. mbc run creates its own private bus.
#include <unistd.h>

#include <cstdio>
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
  int attempts = 0;       ///< runs made until the log was complete
  bool complete = false;  ///< the log has every message of the run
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

/// Writes the scenario into a new temporary directory and runs it. A run
/// whose log misses messages (lcm-logger drops bursts when it is descheduled
/// on a loaded machine while a lockstep run publishes several times faster
/// than real time) is made again, up to five times: these tests are about
/// the tools that read a complete log, the loss is reported on stderr.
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
  for (r.attempts = 1; r.attempts <= 5; ++r.attempts) {
    Subprocess run(argv);
    r.status = run.Wait(120);
    r.output = run.output();
    if (r.status != 0) return r;
    try {
      const mbc::record::LogGapReport gaps = mbc::record::CheckLogGaps(r.log);
      r.complete = gaps.complete();
      if (r.complete) return r;
      std::fprintf(stderr, "run %d: the log misses messages, running again:\n%s", r.attempts,
                   mbc::record::FormatGapReport(gaps).c_str());
    } catch (const std::exception& e) {
      r.output += e.what();
      return r;
    }
  }
  r.attempts = 5;
  return r;
}

}  // namespace mbc::testing
