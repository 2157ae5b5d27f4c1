#pragma once

#include <atomic>
#include <cstdint>
#include <type_traits>

namespace mbc::bus {

/// Single-producer single-consumer "latest value" hand-over without locks
/// (a triple buffer): the I/O thread Publish()es, the control thread
/// TakeLatest()s. Neither ever blocks or allocates.
template <class T>
class LatestValue {
  static_assert(std::is_trivially_copyable_v<T>, "LatestValue needs a trivially copyable type");

 public:
  /// Producer side: makes value the newest one.
  void Publish(const T& value) {
    buffers_[back_] = value;
    const std::uint8_t old = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel);
    back_ = old & kIndexMask;
  }

  /// Consumer side: copies the newest value into *out if one arrived since
  /// the last call; returns whether it did.
  bool TakeLatest(T* out) {
    if ((middle_.load(std::memory_order_acquire) & kFresh) == 0) return false;
    const std::uint8_t old = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = old & kIndexMask;
    *out = buffers_[front_];
    return true;
  }

 private:
  static constexpr std::uint8_t kFresh = 0x4;
  static constexpr std::uint8_t kIndexMask = 0x3;
  T buffers_[3]{};
  std::uint8_t back_ = 0;                // producer-owned
  std::atomic<std::uint8_t> middle_{1};  // shared
  std::uint8_t front_ = 2;               // consumer-owned
};

}  // namespace mbc::bus
