#pragma once

#include <string>
#include <vector>

namespace mbc::run {

/// Runs a program (no shell, looked up on PATH) and waits for it; returns its
/// exit status, -1 when it did not exit normally. Its output passes through,
/// or goes to `log_file` when one is given.
int RunProgram(const std::vector<std::string>& argv, const std::string& log_file = "");

}  // namespace mbc::run
