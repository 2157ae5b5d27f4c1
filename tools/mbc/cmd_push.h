#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "mbc/push/push_script.h"

namespace mbc::cli {

/// `mbc push`: registers its options on construction; Execute() runs it.
/// Exit status: 0 every push accepted, 1 one rejected, 2 usage error, 3 no answer.
class PushCommand {
 public:
  explicit PushCommand(CLI::App* app);
  bool parsed() const { return cmd_->parsed(); }
  int Execute();

 private:
  CLI::App* cmd_ = nullptr;
  std::string bus_;
  std::string url_;
  std::string script_;
  push::PushSpec one_;
  std::vector<double> force_;
  std::vector<double> point_;
  std::int64_t run_id_ = 0;
  double wait_s_ = 2.0;
};

}  // namespace mbc::cli
