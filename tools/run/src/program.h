#pragma once

#include <string>
#include <vector>

namespace mbc::run {

/// Runs a program (no shell, looked up on PATH) and waits for it; returns its
/// exit status, -1 when it did not exit normally. Its output passes through.
int RunProgram(const std::vector<std::string>& argv);

}  // namespace mbc::run
