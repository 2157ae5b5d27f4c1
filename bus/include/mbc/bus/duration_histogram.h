#pragma once

#include <array>
#include <cstdint>

namespace mbc::bus {

/// Durations in a fixed histogram (1 us bins up to 20 ms, the rest in the
/// last bin), so recording allocates nothing: the controller's tick times,
/// the simulator's state-to-command latencies.
class DurationHistogram {
 public:
  void Record(double us) {
    const int bin = us < 0 ? 0 : (us >= kBins - 1 ? kBins - 1 : static_cast<int>(us));
    ++bins_[bin];
    ++count_;
    if (us > max_us_) max_us_ = us;
  }
  std::int64_t count() const { return count_; }
  double max_us() const { return max_us_; }
  /// Upper edge of the bin holding the q-quantile, q in [0, 1] [us].
  double Quantile(double q) const {
    if (count_ == 0) return 0;
    const std::int64_t target = static_cast<std::int64_t>(q * static_cast<double>(count_ - 1)) + 1;
    std::int64_t seen = 0;
    for (int b = 0; b < kBins; ++b) {
      seen += bins_[b];
      if (seen >= target) return b + 1.0;
    }
    return max_us_;
  }

 private:
  static constexpr int kBins = 20000;
  std::array<std::int64_t, kBins> bins_{};
  std::int64_t count_ = 0;
  double max_us_ = 0;
};

}  // namespace mbc::bus
