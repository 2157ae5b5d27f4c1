#pragma once

#include <cstdint>

namespace mbc::testing {

/// Counts calls of the global operator new (all forms) made by this thread
/// while at least one AllocationCounter is alive (Drake's LimitMalloc idea).
/// Linking mbc_test_support replaces the global operator new and delete.
class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;

  /// Allocations since construction.
  std::int64_t count() const;

 private:
  std::int64_t start_;
};

}  // namespace mbc::testing
