#include "mbc/faults/fault_relay.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mbc::faults {
namespace {

enum Decision : int {
  kDrop = 1,
  kCorrupt,
  kCorruptAt,
  kCorruptBits,
  kJitter,
  kDuplicate,
  kReorder
};

std::uint64_t Mix(std::uint64_t x) {
  // SplitMix64's finalizer.
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace

bool MessageTime(const std::uint8_t* data, std::size_t size, double* t_s) {
  if (size < 16) return false;
  std::uint64_t u = 0;
  for (int i = 8; i < 16; ++i) u = (u << 8) | data[i];
  *t_s = static_cast<double>(static_cast<std::int64_t>(u)) * 1e-6;
  return true;
}

FaultRelay::FaultRelay(const FaultSpec& spec) : spec_(spec) {}

double FaultRelay::Uniform(Link l, std::int64_t k, int decision) const {
  std::uint64_t h = Mix(spec_.seed);
  h = Mix(h ^ static_cast<std::uint64_t>(index(l) + 1));
  h = Mix(h ^ static_cast<std::uint64_t>(k));
  h = Mix(h ^ static_cast<std::uint64_t>(decision));
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

void FaultRelay::Schedule(Pending p) {
  p.order = next_order_++;
  queue_.push(std::move(p));
}

void FaultRelay::ReleaseHeld(Link l, double due) {
  std::optional<Held>& h = held_[index(l)];
  if (!h) return;
  Pending p = std::move(h->message);
  h.reset();
  p.due = std::max(p.due, due);
  Schedule(std::move(p));
}

void FaultRelay::Offer(Link l, const std::uint8_t* data, std::size_t size, double now_s) {
  LinkCounters& c = counters_[index(l)];
  const LinkFaults& f = spec_.of(l);
  const std::int64_t k = c.received++;
  double t = 0;
  if (MessageTime(data, size, &t)) {
    // In whole microseconds, as the time stamps are: 1.2 + 0.01 s ends at 1210000 us exactly.
    const auto t_us = std::llround(t * 1e6);
    for (const TimeWindow& w : f.blackouts) {
      const auto start_us = std::llround(w.start_s * 1e6);
      if (t_us >= start_us && t_us < start_us + std::llround(w.duration_s * 1e6)) {
        ++c.blacked_out;
        return;
      }
    }
  }
  if (f.drop > 0 && Uniform(l, k, kDrop) < f.drop) {
    ++c.dropped;
    return;
  }
  Pending p;
  p.link = l;
  p.bytes.assign(data, data + size);
  if (f.corrupt > 0 && size > 0 && Uniform(l, k, kCorrupt) < f.corrupt) {
    const auto at = std::min(
        size - 1, static_cast<std::size_t>(Uniform(l, k, kCorruptAt) * static_cast<double>(size)));
    // A non-zero XOR mask, so the byte really changes.
    p.bytes[at] ^=
        static_cast<std::uint8_t>(1 + static_cast<int>(Uniform(l, k, kCorruptBits) * 255));
    ++c.corrupted;
  }
  const double latency =
      f.delay_s + f.jitter_min_s + Uniform(l, k, kJitter) * (f.jitter_max_s - f.jitter_min_s);
  c.max_latency_s = std::max(c.max_latency_s, latency);
  p.due = now_s + latency;
  const bool duplicate = f.duplicate > 0 && Uniform(l, k, kDuplicate) < f.duplicate;
  const bool hold = f.reorder > 0 && Uniform(l, k, kReorder) < f.reorder;
  // A message held back earlier goes out right after this one.
  const double due = p.due;
  if (hold) {
    ReleaseHeld(l, due);
    ++c.reordered;
    if (duplicate) {
      Pending copy = p;
      Schedule(std::move(copy));
      ++c.duplicated;
    }
    held_[index(l)] = Held{std::move(p), now_s + kMaxHold_s};
    return;
  }
  if (duplicate) {
    Pending copy = p;
    Schedule(std::move(p));
    Schedule(std::move(copy));
    ++c.duplicated;
  } else {
    Schedule(std::move(p));
  }
  ReleaseHeld(l, due);
}

double FaultRelay::NextDue() const {
  double next = queue_.empty() ? std::numeric_limits<double>::infinity() : queue_.top().due;
  for (const std::optional<Held>& h : held_) {
    if (h) next = std::min(next, std::max(h->release_by, h->message.due));
  }
  return next;
}

bool FaultRelay::PopDue(double now_s, Delivery* out) {
  for (Link l : kLinks) {
    const std::optional<Held>& h = held_[index(l)];
    if (h && h->release_by <= now_s) ReleaseHeld(l, h->release_by);
  }
  if (queue_.empty() || queue_.top().due > now_s) return false;
  // priority_queue::top is const; the copy is the price of std::priority_queue.
  Pending p = queue_.top();
  queue_.pop();
  out->link = p.link;
  out->bytes = std::move(p.bytes);
  ++counters_[index(p.link)].delivered;
  return true;
}

std::size_t FaultRelay::pending() const {
  std::size_t n = queue_.size();
  for (const std::optional<Held>& h : held_) n += h ? 1 : 0;
  return n;
}

}  // namespace mbc::faults
