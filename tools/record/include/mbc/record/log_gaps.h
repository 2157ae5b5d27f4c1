#pragma once

#include <cstdint>
#include <map>
#include <string>

namespace mbc::record {

/// Sequence numbers seen on one channel of a log (types with a `seq` field).
struct ChannelSequence {
  std::string type;                ///< "mbc.lcmt_robot_state", or "" when no message decoded
  std::int64_t count = 0;          ///< messages that decoded
  std::int64_t decode_errors = 0;  ///< messages that did not decode as the channel's type
  std::int64_t first_seq = -1;     ///< seq of the first message (-1: none)
  std::int64_t last_seq = -1;      ///< seq of the last message
  std::int64_t missing = 0;        ///< seq values skipped (sum over the gaps)
  std::int64_t gaps = 0;           ///< places where seq jumped by more than one
  std::int64_t out_of_order = 0;   ///< messages whose seq went back
  /// Messages with the seq of the one before them: in lockstep a state
  /// mbc-sim published again for want of an answer, or the controller's
  /// answer to it again (docs/running.md). Not a loss: complete() allows them.
  std::int64_t copies = 0;
  std::int64_t runs = 0;  ///< distinct run ids in a row (each starts its own count)
};

/// Per channel of the log whose messages carry a sequence number.
struct LogGapReport {
  std::map<std::string, ChannelSequence> channels;
  std::int64_t events = 0;  ///< all events of the log
  /// True when no channel has missing or out-of-order messages (the fault
  /// injector's *_FAULTED channels, which lose messages on purpose, aside).
  bool complete() const;
};

/// True for the fault injector's output channels (MBC_STATE_FAULTED, ...).
bool IsFaultedChannel(const std::string& channel);

/// Reads an LCM log and checks the sequence numbers of every channel whose
/// messages are mbc types with a `seq` field (MBC_STATE, MBC_COMMAND,
/// MBC_CONTROLLER_STATUS, MBC_SIM_TRUTH). A change of run_id starts a new
/// count. Throws std::runtime_error when the log cannot be opened.
LogGapReport CheckLogGaps(const std::string& path);

/// A few lines for people: per channel count, first/last seq, gaps, missing.
std::string FormatGapReport(const LogGapReport& report);

}  // namespace mbc::record
