#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "mbc/envelope/envelope.h"

namespace mbc::cli {

/// `mbc envelope`: registers its options on construction; Execute() runs it.
class EnvelopeCommand {
 public:
  explicit EnvelopeCommand(CLI::App* app);
  bool parsed() const { return cmd_->parsed(); }
  int Execute();

 private:
  /// Writes DIR/envelope.json, prints its table, and draws DIR/envelope.png
  /// unless --no-plot.
  void Write(const nlohmann::json& report) const;
  int Merge();
  int PrintJobs() const;

  CLI::App* cmd_ = nullptr;
  envelope::EnvelopeOptions opt_;
  bool quiet_ = false;
  bool no_plot_ = false;
  bool lcm_ = false;  ///< --lcm: trials as processes on a private bus
  std::string shard_;
  std::string probes_;  ///< --probes as given (ParseProbeFractions reads it)
  std::vector<std::string> merge_;
  int print_jobs_ = 0;
};

}  // namespace mbc::cli
