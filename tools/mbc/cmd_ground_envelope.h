#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "mbc/envelope/ground.h"

namespace mbc::cli {

/// `mbc ground-envelope`: registers its options on construction; Execute() runs it.
class GroundEnvelopeCommand {
 public:
  explicit GroundEnvelopeCommand(CLI::App* app);
  bool parsed() const { return cmd_->parsed(); }
  int Execute();

 private:
  /// Writes DIR/ground-envelope.json, prints its table, and draws
  /// DIR/ground-envelope.png unless --no-plot.
  void Write(const nlohmann::json& report) const;
  int Merge();

  CLI::App* cmd_ = nullptr;
  envelope::GroundOptions opt_;
  std::string family_ = "flat-x";
  bool quiet_ = false;
  bool no_plot_ = false;
  bool lcm_ = false;
  std::string shard_;
  std::vector<std::string> merge_;
};

}  // namespace mbc::cli
