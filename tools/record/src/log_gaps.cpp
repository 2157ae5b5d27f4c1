#include "mbc/record/log_gaps.h"

#include <cstdio>
#include <stdexcept>

#include <lcm/lcm-cpp.hpp>

#include "mbc/msgs/message_types.h"

namespace mbc::record {

bool IsFaultedChannel(const std::string& channel) {
  const std::string suffix = "_FAULTED";
  return channel.size() > suffix.size() &&
         channel.compare(channel.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool LogGapReport::complete() const {
  for (const auto& [name, c] : channels) {
    if (IsFaultedChannel(name)) continue;
    if (c.missing != 0 || c.out_of_order != 0 || c.decode_errors != 0) return false;
  }
  return true;
}

LogGapReport CheckLogGaps(const std::string& path) {
  lcm::LogFile log(path, "r");
  if (!log.good()) throw std::runtime_error("cannot open LCM log " + path);
  LogGapReport report;
  std::map<std::string, std::int64_t> last_run;
  for (const lcm::LogEvent* ev = log.readNextEvent(); ev != nullptr; ev = log.readNextEvent()) {
    ++report.events;
    const std::size_t size = static_cast<std::size_t>(ev->datalen);
    const msgs::MessageType* type = msgs::FindType(ev->data, size);
    auto it = report.channels.find(ev->channel);
    std::int64_t run_id = 0;
    std::int64_t seq = 0;
    const bool decoded = type != nullptr && type->sequence(ev->data, size, &run_id, &seq);
    if (it == report.channels.end()) {
      if (!decoded) continue;  // a channel without sequence numbers
      it = report.channels.emplace(ev->channel, ChannelSequence{}).first;
      it->second.type = type->name;
    }
    ChannelSequence& c = it->second;
    if (!decoded || type->name != c.type) {
      ++c.decode_errors;
      continue;
    }
    auto run = last_run.find(ev->channel);
    if (run == last_run.end() || run->second != run_id) {
      last_run[ev->channel] = run_id;
      ++c.runs;
      if (c.count == 0) c.first_seq = seq;
      c.last_seq = seq;
    } else if (seq > c.last_seq) {
      if (seq > c.last_seq + 1) {
        ++c.gaps;
        c.missing += seq - c.last_seq - 1;
      }
      c.last_seq = seq;
    } else if (seq == c.last_seq) {
      ++c.copies;
    } else {
      ++c.out_of_order;
    }
    ++c.count;
  }
  return report;
}

std::string FormatGapReport(const LogGapReport& report) {
  std::string out;
  char line[256];
  for (const auto& [name, c] : report.channels) {
    std::snprintf(
        line, sizeof(line),
        "%-22s %8lld messages, seq %lld..%lld, %lld gaps, %lld missing, %lld out of order, "
        "%lld copies, %lld undecodable%s%s\n",
        name.c_str(), static_cast<long long>(c.count), static_cast<long long>(c.first_seq),
        static_cast<long long>(c.last_seq), static_cast<long long>(c.gaps),
        static_cast<long long>(c.missing), static_cast<long long>(c.out_of_order),
        static_cast<long long>(c.copies), static_cast<long long>(c.decode_errors),
        c.runs > 1 ? (" (" + std::to_string(c.runs) + " runs)").c_str() : "",
        IsFaultedChannel(name) ? " (the fault injector's output: not counted)" : "");
    out += line;
  }
  if (report.channels.empty()) out += "no messages with sequence numbers in the log\n";
  return out;
}

}  // namespace mbc::record
