#pragma once

// Writes LCM logs event by event for the tools' tests.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

namespace mbc::testing {

class LogWriter {
 public:
  explicit LogWriter(const std::string& path) : log_(path, "w") {
    if (!log_.good()) throw std::runtime_error("cannot write " + path);
  }
  void Raw(const std::string& channel, std::int64_t timestamp_us, const void* data,
           std::size_t size) {
    lcm::LogEvent ev{};
    ev.eventnum = n_++;
    ev.timestamp = timestamp_us;
    ev.channel = channel;
    ev.datalen = static_cast<int32_t>(size);
    ev.data = const_cast<void*>(data);
    log_.writeEvent(&ev);
  }
  template <class Msg>
  void Write(const std::string& channel, std::int64_t timestamp_us, const Msg& msg) {
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(msg.getEncodedSize()));
    msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
    Raw(channel, timestamp_us, bytes.data(), bytes.size());
  }

 private:
  lcm::LogFile log_;
  std::int64_t n_ = 0;
};

}  // namespace mbc::testing
