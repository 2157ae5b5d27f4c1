#pragma once

#include <cstdint>
#include <map>
#include <string>

namespace mbc::exporter {

struct CsvChannel {
  std::string type;                ///< "mbc.lcmt_robot_state"
  std::string path;                ///< DIR/CHANNEL.csv
  std::int64_t rows = 0;           ///< messages written
  std::int64_t decode_errors = 0;  ///< messages of the channel that did not decode as its type
};

struct CsvExportResult {
  std::map<std::string, CsvChannel> channels;  ///< exported channels
  std::map<std::string, std::int64_t>
      unknown;  ///< per channel: messages skipped before one decoded
};

/// Writes DIR/CHANNEL.csv for every channel of the log whose name matches
/// channel_regex (ECMAScript, whole name; empty = all) and whose messages are
/// mbc types. Header: `log_time_s` then the flattened field names (`q_0` ..
/// `q_18`, row-major for 2-D arrays); one row per message; log_time_s is the
/// event's time stamp minus the log's first, in seconds. Reals have 17
/// significant digits (they read back bit for bit), text fields are quoted.
/// The channel's type is that of its first decodable message. Throws
/// std::runtime_error when the log or a file cannot be opened.
CsvExportResult ExportCsv(const std::string& log_path, const std::string& out_dir,
                          const std::string& channel_regex = "");

}  // namespace mbc::exporter
