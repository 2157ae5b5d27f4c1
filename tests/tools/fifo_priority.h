#pragma once

#include <sched.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace mbc::testing {

/// Puts the calling process at SCHED_FIFO `priority` for the scope (what it
/// starts afterwards inherits it) and back to SCHED_OTHER at the end, also
/// after a failed assertion. granted() is false when the kernel refused
/// (not root and no rtprio limit); refusal() then says why.
class ScopedFifoPriority {
 public:
  explicit ScopedFifoPriority(int priority) {
    sched_param p{};
    p.sched_priority = priority;
    if (sched_setscheduler(0, SCHED_FIFO, &p) == 0) {
      granted_ = true;
    } else {
      refusal_ = std::string("SCHED_FIFO refused (") + std::strerror(errno) +
                 "): needs root or an rtprio limit";
    }
  }
  ~ScopedFifoPriority() {
    if (!granted_) return;
    sched_param p{};
    sched_setscheduler(0, SCHED_OTHER, &p);
  }
  ScopedFifoPriority(const ScopedFifoPriority&) = delete;
  ScopedFifoPriority& operator=(const ScopedFifoPriority&) = delete;

  bool granted() const { return granted_; }
  const std::string& refusal() const { return refusal_; }

 private:
  bool granted_ = false;
  std::string refusal_;
};

}  // namespace mbc::testing
