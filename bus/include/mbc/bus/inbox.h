#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>

#include <lcm/lcm-cpp.hpp>

#include "mbc/bus/latest.h"

namespace mbc::bus {

/// Message counters of one subscription; safe to read from any thread.
struct InboxCounters {
  std::atomic<std::int64_t> received{0};       ///< messages that decoded
  std::atomic<std::int64_t> decode_errors{0};  ///< wrong type (fingerprint) or truncated
};

/// Decodes one LCM message of type Msg. Returns false for a message of
/// another type (fingerprint mismatch), a truncated one, or trailing bytes
/// (and for a string length field <= 0: lcmtypes/guard_string_lengths.cmake).
template <class Msg>
bool DecodeExact(const void* data, std::size_t size, Msg* out) {
  if (size > static_cast<std::size_t>(INT32_MAX)) return false;
  const int n = out->decode(data, 0, static_cast<int>(size));
  return n >= 0 && static_cast<std::size_t>(n) == size;
}

/// Subscribes a channel and keeps the newest message of type Msg for a
/// consumer thread. The LCM handler only decodes and copies (STYLE.md §6);
/// messages that do not decode as Msg are counted and dropped. "No message
/// yet" is explicit: TakeLatest returns false until one has arrived.
/// Msg must be trivially copyable (fixed-size arrays only): the hand-over
/// then takes no lock.
template <class Msg>
class Inbox {
 public:
  Inbox(lcm::LCM* lcm, const std::string& channel) {
    subscription_ = lcm->subscribe(channel, &Inbox::Handle, this);
  }
  Inbox(const Inbox&) = delete;
  Inbox& operator=(const Inbox&) = delete;

  bool TakeLatest(Msg* out) { return latest_.TakeLatest(out); }
  const InboxCounters& counters() const { return counters_; }

 private:
  void Handle(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    if (!DecodeExact(rbuf->data, rbuf->data_size, &scratch_)) {
      counters_.decode_errors.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    counters_.received.fetch_add(1, std::memory_order_relaxed);
    latest_.Publish(scratch_);
  }

  Msg scratch_{};
  LatestValue<Msg> latest_;
  InboxCounters counters_;
  lcm::Subscription* subscription_ = nullptr;
};

/// Like Inbox for low-rate messages that hold strings: the newest one is kept
/// behind a mutex. Not for the control tick.
template <class Msg>
class TextInbox {
 public:
  TextInbox(lcm::LCM* lcm, const std::string& channel) {
    lcm->subscribe(channel, &TextInbox::Handle, this);
  }
  TextInbox(const TextInbox&) = delete;
  TextInbox& operator=(const TextInbox&) = delete;

  /// The newest message not yet taken, if any.
  std::optional<Msg> Take() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::optional<Msg> out = std::move(latest_);
    latest_.reset();
    return out;
  }
  const InboxCounters& counters() const { return counters_; }

 private:
  void Handle(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    Msg msg;
    if (!DecodeExact(rbuf->data, rbuf->data_size, &msg)) {
      counters_.decode_errors.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    counters_.received.fetch_add(1, std::memory_order_relaxed);
    std::lock_guard<std::mutex> lock(mutex_);
    latest_ = std::move(msg);
  }

  std::mutex mutex_;
  std::optional<Msg> latest_;
  InboxCounters counters_;
};

}  // namespace mbc::bus
