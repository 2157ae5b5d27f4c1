#include "mbc/export/csv_export.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <stdexcept>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "mbc/msgs/message_types.h"

namespace mbc::exporter {
namespace {

std::string CsvText(const std::string& s) {
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

/// Keeps channel names usable as file names.
std::string FileName(const std::string& channel) {
  std::string out;
  for (char c : channel) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    out += ok ? c : '_';
  }
  return out.empty() || out[0] == '.' ? "_" + out : out;
}

struct OpenChannel {
  const msgs::MessageType* type = nullptr;
  std::unique_ptr<std::ofstream> file;
};

}  // namespace

CsvExportResult ExportCsv(const std::string& log_path, const std::string& out_dir,
                          const std::string& channel_regex) {
  lcm::LogFile log(log_path, "r");
  if (!log.good()) throw std::runtime_error("cannot open LCM log " + log_path);
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw std::runtime_error("cannot create " + out_dir + ": " + ec.message());
  const std::regex pattern(channel_regex.empty() ? ".*" : channel_regex);

  CsvExportResult result;
  std::map<std::string, OpenChannel> open;
  std::vector<msgs::Field> fields;
  std::int64_t first_us = 0;
  bool first = true;
  char time_buf[32];
  for (const lcm::LogEvent* ev = log.readNextEvent(); ev != nullptr; ev = log.readNextEvent()) {
    if (first) {
      first_us = ev->timestamp;
      first = false;
    }
    if (!std::regex_match(ev->channel, pattern)) continue;
    const std::size_t size = static_cast<std::size_t>(ev->datalen);
    auto it = open.find(ev->channel);
    if (it == open.end()) {
      const msgs::MessageType* type = msgs::FindType(ev->data, size);
      if (type == nullptr || !type->flatten(ev->data, size, &fields)) {
        ++result.unknown[ev->channel];
        continue;
      }
      OpenChannel oc;
      oc.type = type;
      CsvChannel& info = result.channels[ev->channel];
      info.type = type->name;
      info.path = (std::filesystem::path(out_dir) / (FileName(ev->channel) + ".csv")).string();
      oc.file = std::make_unique<std::ofstream>(info.path);
      if (!*oc.file) throw std::runtime_error("cannot write " + info.path);
      *oc.file << "log_time_s";
      for (const msgs::Field& f : fields) *oc.file << ',' << f.name;
      *oc.file << '\n';
      it = open.emplace(ev->channel, std::move(oc)).first;
    }
    CsvChannel& info = result.channels[ev->channel];
    if (!it->second.type->flatten(ev->data, size, &fields)) {
      ++info.decode_errors;
      continue;
    }
    std::ofstream& out = *it->second.file;
    std::snprintf(time_buf, sizeof(time_buf), "%.6f",
                  static_cast<double>(ev->timestamp - first_us) * 1e-6);
    out << time_buf;
    for (const msgs::Field& f : fields) {
      out << ',' << (f.kind == msgs::Field::Kind::kText ? CsvText(f.text) : msgs::FormatValue(f));
    }
    out << '\n';
    ++info.rows;
  }
  for (auto& [name, oc] : open) {
    oc.file->flush();
    if (!*oc.file) throw std::runtime_error("cannot write " + result.channels[name].path);
  }
  return result;
}

}  // namespace mbc::exporter
