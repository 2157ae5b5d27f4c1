#include "mbc/bus/latest.h"

#include <atomic>
#include <thread>

#include <gtest/gtest.h>

namespace mbc::bus {
namespace {

struct Block {
  std::int64_t words[16];
};

TEST(LatestValueTest, NothingBeforeFirstPublish) {
  LatestValue<Block> latest;
  Block b{};
  EXPECT_FALSE(latest.TakeLatest(&b));
}

TEST(LatestValueTest, TakesNewestOnceOnly) {
  LatestValue<int> latest;
  latest.Publish(1);
  latest.Publish(2);
  int x = 0;
  ASSERT_TRUE(latest.TakeLatest(&x));
  EXPECT_EQ(x, 2);
  EXPECT_FALSE(latest.TakeLatest(&x));
  latest.Publish(3);
  ASSERT_TRUE(latest.TakeLatest(&x));
  EXPECT_EQ(x, 3);
}

// A producer and a consumer thread: the consumer never sees a torn block and
// never goes back in time.
TEST(LatestValueTest, ConcurrentHandOverIsConsistentAndMonotonic) {
  LatestValue<Block> latest;
  constexpr std::int64_t kCount = 200000;
  std::thread producer([&] {
    for (std::int64_t i = 1; i <= kCount; ++i) {
      Block b;
      for (auto& w : b.words) w = i;
      latest.Publish(b);
    }
  });
  std::int64_t last = 0, torn = 0, backwards = 0, taken = 0;
  while (last < kCount) {
    Block b;
    if (!latest.TakeLatest(&b)) continue;
    ++taken;
    for (auto w : b.words) torn += (w != b.words[0]);
    backwards += (b.words[0] <= last);
    last = b.words[0];
  }
  producer.join();
  EXPECT_EQ(torn, 0);
  EXPECT_EQ(backwards, 0);
  EXPECT_GT(taken, 0);
}

}  // namespace
}  // namespace mbc::bus
