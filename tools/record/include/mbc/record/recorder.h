#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include <lcm/lcm-cpp.hpp>

namespace mbc::record {

struct RecordOptions {
  std::string lcm_url;    ///< the bus to record (udpm with the large receive buffer)
  std::string out_path;   ///< the LCM log to write
  double duration_s = 0;  ///< stop after this long; 0 = until interrupted
  std::string logger_exe = "lcm-logger";
  bool quiet = false;  ///< no progress line
  /// Record in this process instead of lcm-logger, with an unbounded LCM
  /// subscription queue. lcm-logger keeps LCM's default of 30 queued
  /// messages per subscription: when it is descheduled for longer than 30
  /// messages last, the messages that piled up in the socket buffer are
  /// dropped on arrival (200 ms stopped at 1 kHz lost 156 of 200).
  bool builtin = false;
};

/// Writes every message of an LCM to a log as it is handled, in that order,
/// each stamped with its receive time: `mbc record --builtin`'s log, and the
/// in-process run's.
class LogWriter {
 public:
  /// Subscribes every channel of *lcm with an unbounded queue (a stall is
  /// absorbed, not dropped); both must outlive the writer.
  LogWriter(lcm::LCM* lcm, lcm::LogFile* file);
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  std::int64_t messages() const { return n_; }

 private:
  void Handle(const lcm::ReceiveBuffer* rbuf, const std::string& channel);

  lcm::LCM* lcm_;
  lcm::LogFile* file_;
  lcm::Subscription* subscription_ = nullptr;
  std::int64_t n_ = 0;
};

/// Records the bus with lcm-logger (a child process in the caller's network
/// namespace) until the duration ends or *interrupt becomes true, stops it
/// with SIGINT so it closes the file, then prints the sequence check of the
/// log (CheckLogGaps) on stdout. Returns 0 when the log is complete, 1 when
/// messages are missing or nothing was recorded, 2 when lcm-logger could not run.
/// With options.builtin, records in this process (it must already be in the
/// bus's network namespace) with the same stop rules and report.
int RecordBus(const RecordOptions& options, const std::atomic<bool>* interrupt);

}  // namespace mbc::record
