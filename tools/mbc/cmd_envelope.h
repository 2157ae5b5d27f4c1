#pragma once

#include <string>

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
  CLI::App* cmd_ = nullptr;
  envelope::EnvelopeOptions opt_;
  bool quiet_ = false;
  bool no_plot_ = false;
};

}  // namespace mbc::cli
