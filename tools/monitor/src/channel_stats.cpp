#include "mbc/monitor/channel_stats.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "mbc/bus/channels.h"

namespace mbc::monitor {

ChannelStats::ChannelStats(double window_s, std::size_t capacity)
    : window_us_(static_cast<std::int64_t>(std::llround(window_s * 1e6))),
      ring_(std::max<std::size_t>(capacity, 2)) {}

void ChannelStats::Add(std::int64_t t_us, std::size_t size) {
  if (count_ == 0) first_us_ = t_us;
  last_us_ = t_us;
  ++count_;
  ring_[head_] = {t_us, size};
  head_ = (head_ + 1) % ring_.size();
  held_ = std::min(held_ + 1, ring_.size());
}

void ChannelStats::Reset() {
  head_ = held_ = 0;
  count_ = decode_errors_ = 0;
}

void ChannelStats::Fill(std::int64_t now_us, ChannelSnapshot* out) const {
  out->count = count_;
  out->decode_errors = decode_errors_;
  out->age_s = count_ > 0 ? static_cast<double>(now_us - last_us_) * 1e-6 : -1;
  out->rate_hz = out->jitter_ms = out->bandwidth_Bps = out->mean_size_bytes = 0;
  // Samples in (now - W, now], newest first.
  const std::int64_t start = now_us - window_us_;
  std::size_t n = 0;
  double bytes = 0, sum = 0, sum_sq = 0;
  std::int64_t newest = 0, oldest = 0;
  for (std::size_t i = 0; i < held_; ++i) {
    const Sample& s = ring_[(head_ + ring_.size() - 1 - i) % ring_.size()];
    if (s.t_us <= start || s.t_us > now_us) {
      if (s.t_us <= start) break;
      continue;
    }
    if (n == 0) {
      newest = s.t_us;
    } else {
      const double dt = static_cast<double>(oldest - s.t_us);
      sum += dt;
      sum_sq += dt * dt;
    }
    oldest = s.t_us;
    bytes += static_cast<double>(s.size);
    ++n;
  }
  if (n == 0) return;
  out->mean_size_bytes = bytes / static_cast<double>(n);
  if (n >= 2) {
    const double m = sum / static_cast<double>(n - 1);
    out->jitter_ms = std::sqrt(std::max(0.0, sum_sq / static_cast<double>(n - 1) - m * m)) * 1e-3;
  }
  const bool ring_covers_window = held_ < ring_.size() || n < held_;
  if (first_us_ <= start && ring_covers_window) {
    const double w = static_cast<double>(window_us_) * 1e-6;
    out->rate_hz = static_cast<double>(n) / w;
    out->bandwidth_Bps = bytes / w;
  } else if (n >= 2 && newest > oldest) {
    const double span = static_cast<double>(newest - oldest) * 1e-6;
    out->rate_hz = static_cast<double>(n - 1) / span;
    out->bandwidth_Bps = out->rate_hz * out->mean_size_bytes;
  }
}

void ChannelTable::OnMessage(const std::string& channel, std::int64_t recv_us, const void* data,
                             std::size_t size) {
  if (channel == bus::kLcmSelfTestChannel) return;  // LCM's, not a channel of the run
  auto it = channels_.find(channel);
  if (it == channels_.end()) it = channels_.emplace(channel, Entry(window_s_)).first;
  Entry& e = it->second;
  e.stats.Add(recv_us, size);
  e.fingerprint = msgs::Fingerprint(data, size).value_or(0);
  const msgs::MessageType* type = msgs::FindType(data, size);
  if (type == nullptr || !type->decodes(data, size)) {
    e.stats.AddDecodeError();
    return;
  }
  e.type = type;
  const auto* b = static_cast<const std::uint8_t*>(data);
  e.latest.assign(b, b + size);
}

std::vector<ChannelSnapshot> ChannelTable::Snapshot(std::int64_t now_us) const {
  std::vector<ChannelSnapshot> out;
  out.reserve(channels_.size());
  for (const auto& [name, e] : channels_) {
    ChannelSnapshot s;
    s.channel = name;
    s.type = e.type != nullptr ? e.type->name : "?";
    s.fingerprint = e.fingerprint;
    e.stats.Fill(now_us, &s);
    out.push_back(std::move(s));
  }
  return out;
}

bool ChannelTable::LatestFields(const std::string& channel,
                                std::vector<msgs::Field>* fields) const {
  fields->clear();
  const auto it = channels_.find(channel);
  if (it == channels_.end() || it->second.type == nullptr) return false;
  return it->second.type->flatten(it->second.latest.data(), it->second.latest.size(), fields);
}

void ChannelTable::ResetCounters() {
  for (auto& [name, e] : channels_) e.stats.Reset();
}

nlohmann::json SnapshotJson(const std::vector<ChannelSnapshot>& snapshot) {
  nlohmann::json channels = nlohmann::json::array();
  for (const ChannelSnapshot& s : snapshot) {
    char fp[24];
    std::snprintf(fp, sizeof(fp), "0x%016llx", static_cast<unsigned long long>(s.fingerprint));
    channels.push_back({{"channel", s.channel},
                        {"type", s.type},
                        {"fingerprint", fp},
                        {"count", s.count},
                        {"decode_errors", s.decode_errors},
                        {"rate_hz", s.rate_hz},
                        {"jitter_ms", s.jitter_ms},
                        {"bandwidth_bytes_per_s", s.bandwidth_Bps},
                        {"mean_size_bytes", s.mean_size_bytes},
                        {"age_s", s.age_s}});
  }
  return {{"channels", channels}};
}

}  // namespace mbc::monitor
