#pragma once

#include <atomic>
#include <string>

namespace mbc::record {

struct RecordOptions {
  std::string lcm_url;    ///< the bus to record (udpm with the large receive buffer)
  std::string out_path;   ///< the LCM log to write
  double duration_s = 0;  ///< stop after this long; 0 = until interrupted
  std::string logger_exe = "lcm-logger";
  bool quiet = false;  ///< no progress line
};

/// Records the bus with lcm-logger (a child process in the caller's network
/// namespace) until the duration ends or *interrupt becomes true, stops it
/// with SIGINT so it closes the file, then prints the sequence check of the
/// log (CheckLogGaps) on stdout. Returns 0 when the log is complete, 1 when
/// messages are missing, 2 when lcm-logger could not run.
int RecordBus(const RecordOptions& options, const std::atomic<bool>* interrupt);

}  // namespace mbc::record
