#include "alloc_counter.h"

#include <memory>
#include <vector>

#include <gtest/gtest.h>

namespace mbc::testing {
namespace {

// The counter itself must see allocations, or every zero-allocation test
// elsewhere would pass vacuously.
TEST(AllocationCounterTest, SeesAllocations) {
  AllocationCounter counter;
  auto p = std::make_unique<double>(1.0);
  std::vector<int> v(10);
  EXPECT_EQ(counter.count(), 2);
}

TEST(AllocationCounterTest, ZeroWithoutAllocations) {
  double x = 0;
  AllocationCounter counter;
  for (int i = 0; i < 10; ++i) x += i;
  EXPECT_EQ(counter.count(), 0);
  EXPECT_EQ(x, 45);
}

}  // namespace
}  // namespace mbc::testing
