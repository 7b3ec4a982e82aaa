// The hand-off ring: capacity, drop on full (counted, never overwriting), order, zero-copy
// claim/commit, and a producer and a consumer thread hammering it.
#include "stride/comms/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <thread>

namespace stride::comms {
namespace {

struct Item {
  std::uint64_t seq = 0;
  std::uint64_t check = 0;  // seq * 3 + 1: a torn copy shows up as a mismatch
};

TEST(SpscRing, CapacityIsRoundedUpToAPowerOfTwo) {
  EXPECT_EQ(SpscRing<int>(1).capacity(), 2u);
  EXPECT_EQ(SpscRing<int>(5).capacity(), 8u);
  EXPECT_EQ(SpscRing<int>(1024).capacity(), 1024u);
}

TEST(SpscRing, FullRingDropsTheNewValueAndCountsIt) {
  SpscRing<int> r(4);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(r.try_push(i));
  EXPECT_FALSE(r.try_push(99));
  EXPECT_FALSE(r.try_push(100));
  EXPECT_EQ(r.dropped(), 2u);
  EXPECT_EQ(r.pushed(), 4u);
  // The oldest values survive: a full ring never overwrites what the consumer has not read.
  for (int i = 0; i < 4; ++i) {
    int v = -1;
    ASSERT_TRUE(r.try_pop(v));
    EXPECT_EQ(v, i);
  }
  int v = -1;
  EXPECT_FALSE(r.try_pop(v));
  EXPECT_EQ(r.high_water(), 4u);
}

TEST(SpscRing, WrapsAroundManyTimesInOrder) {
  SpscRing<int> r(8);
  int next_out = 0;
  for (int i = 0; i < 1000; ++i) {
    ASSERT_TRUE(r.try_push(i));
    if (i % 3 == 2) {
      for (int k = 0; k < 3; ++k) {
        int v = -1;
        ASSERT_TRUE(r.try_pop(v));
        EXPECT_EQ(v, next_out++);
      }
    }
  }
  EXPECT_EQ(r.dropped(), 0u);
  // Never more than 3 waiting at once, however often the ring wrapped.
  EXPECT_EQ(r.high_water(), 3u);
}

TEST(SpscRing, ClaimCommitFillsInPlaceAndFrontPopReadsInPlace) {
  SpscRing<Item> r(2);
  Item* a = r.claim();
  ASSERT_NE(a, nullptr);
  a->seq = 7;
  EXPECT_EQ(r.front(), nullptr);  // not visible before commit
  r.commit();
  const Item* f = r.front();
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->seq, 7u);
  r.pop();
  EXPECT_EQ(r.front(), nullptr);
  ASSERT_NE(r.claim(), nullptr);
  r.commit();
  ASSERT_NE(r.claim(), nullptr);
  r.commit();
  EXPECT_EQ(r.claim(), nullptr);  // full
  EXPECT_EQ(r.dropped(), 1u);
}

TEST(SpscRing, TwoThreadsLoseNothingWhenTheConsumerKeepsUpAndCountEveryDropWhenNot) {
  constexpr std::uint64_t kN = 2'000'000;
  SpscRing<Item> r(256);
  std::atomic<bool> done{false};
  std::uint64_t received = 0, last = 0, torn = 0, out_of_order = 0;
  std::thread consumer([&] {
    Item it;
    for (;;) {
      if (r.try_pop(it)) {
        ++received;
        if (it.check != it.seq * 3 + 1) ++torn;
        if (received > 1 && it.seq <= last) ++out_of_order;
        last = it.seq;
      } else if (done.load(std::memory_order_acquire)) {
        if (!r.try_pop(it)) break;
        ++received;
        if (it.seq <= last) ++out_of_order;
        last = it.seq;
      }
    }
  });
  std::uint64_t refused = 0;
  for (std::uint64_t i = 1; i <= kN; ++i) {
    if (!r.try_push({i, i * 3 + 1})) ++refused;
  }
  done.store(true, std::memory_order_release);
  consumer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(out_of_order, 0u);
  EXPECT_EQ(refused, r.dropped());
  EXPECT_EQ(received + r.dropped(), kN);  // every value is either delivered or counted
}

}  // namespace
}  // namespace stride::comms
