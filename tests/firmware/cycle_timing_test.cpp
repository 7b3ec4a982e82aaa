// Timing statistics: histogram resolution, percentiles, deadline-miss streaks.
#include "stride/firmware/cycle_timing.hpp"

#include <gtest/gtest.h>

namespace stride::firmware {
namespace {

TEST(LogHistogram, BucketsCoverEveryValueWithinThreePercent) {
  for (std::int64_t v : {0LL, 1LL, 63LL, 64LL, 65LL, 127LL, 128LL, 1000LL, 123'456LL, 2'000'000LL,
                         987'654'321LL, 1LL << 40, (1LL << 62) + 12345}) {
    const std::size_t b = LogHistogram::bucket_of(v);
    ASSERT_LT(b, LogHistogram::kBuckets) << v;
    const std::int64_t upper = LogHistogram::bucket_upper(b);
    EXPECT_GE(upper, v) << v;
    EXPECT_LE(static_cast<double>(upper - v), 1.0 / 32.0 * static_cast<double>(v) + 1.0) << v;
    if (b > 0) {
      EXPECT_LT(LogHistogram::bucket_upper(b - 1), v) << v;  // v is not in the bucket below
    }
  }
  EXPECT_EQ(LogHistogram::bucket_of(std::numeric_limits<std::int64_t>::max()),
            LogHistogram::kBuckets - 1);
  // Buckets are contiguous and increasing.
  for (std::size_t b = 1; b < LogHistogram::kBuckets; ++b) {
    ASSERT_EQ(LogHistogram::bucket_of(LogHistogram::bucket_upper(b - 1) + 1), b) << b;
  }
}

TEST(LogHistogram, Percentiles) {
  LogHistogram h;
  EXPECT_EQ(h.percentile(0.5), 0);
  for (std::int64_t us = 1; us <= 1000; ++us) h.record(us * 1000);  // 1 us .. 1 ms
  EXPECT_EQ(h.count(), 1000u);
  EXPECT_EQ(h.min(), 1000);
  EXPECT_EQ(h.max(), 1'000'000);
  EXPECT_DOUBLE_EQ(h.mean(), 500'500.0);
  // Upper bucket edges: at most 1/32 above the true percentile, never below.
  EXPECT_GE(h.percentile(0.5), 500'000);
  EXPECT_LE(h.percentile(0.5), 500'000 * 33 / 32);
  EXPECT_GE(h.percentile(0.99), 990'000);
  EXPECT_LE(h.percentile(0.99), 1'000'000);  // clamped to the maximum
  EXPECT_EQ(h.percentile(1.0), 1'000'000);
  h.record(-5);  // recorded as 0
  EXPECT_EQ(h.min(), 0);
  h.reset();
  EXPECT_EQ(h.count(), 0u);
}

TEST(CycleTiming, CountsMissesAndStreaks) {
  CycleTiming t;
  const bool pattern[] = {false, true, true, false, true, true, true, false};
  for (bool missed : pattern) t.record({10'000, 5'000, missed});
  EXPECT_EQ(t.cycles(), 8u);
  EXPECT_EQ(t.deadline_misses(), 5u);
  EXPECT_EQ(t.max_consecutive_misses(), 3u);
  EXPECT_EQ(t.consecutive_misses(), 0u);
  EXPECT_EQ(t.first_miss_cycle(), 1u);
  EXPECT_EQ(t.last_miss_cycle(), 6u);
  t.record({10'000, -1, true});  // wake latency not measured
  EXPECT_EQ(t.consecutive_misses(), 1u);
  EXPECT_EQ(t.last_miss_cycle(), 8u);
  EXPECT_EQ(t.wake_latency().count(), 8u);
  EXPECT_EQ(t.compute().count(), 9u);
  const TimingStats c = t.compute_stats();
  EXPECT_EQ(c.max_ns, 10'000);
  EXPECT_DOUBLE_EQ(c.mean_ns, 10'000.0);
  const std::string s = t.summary();
  EXPECT_NE(s.find("cycles 9, deadline misses 6 (longest streak 3, current 1)"), std::string::npos)
      << s;
  EXPECT_NE(s.find("compute:"), std::string::npos) << s;
  EXPECT_NE(s.find("wake latency:"), std::string::npos) << s;
  t.reset();
  EXPECT_EQ(t.cycles(), 0u);
}

TEST(CycleTiming, KeepsTheFirstMissesWithTheirTimes) {
  CycleTiming t;
  const std::int64_t period = 4'000'000;
  for (std::int64_t c = 0; c < 1000; ++c) {
    const bool missed = c % 10 == 3;  // 100 misses, more than the log keeps
    t.record({missed ? 4'500'000 : 300'000, missed ? 700'000 + c : 50'000, missed,
              1'000'000'000 + c * period});
  }
  EXPECT_EQ(t.deadline_misses(), 100u);
  ASSERT_EQ(t.logged_misses(), CycleTiming::kMissLog);
  for (std::size_t k = 0; k < t.logged_misses(); ++k) {
    const DeadlineMiss& m = t.logged_miss(k);
    const auto c = static_cast<std::int64_t>(10 * k + 3);
    EXPECT_EQ(m.cycle, static_cast<std::uint64_t>(c));
    EXPECT_EQ(m.scheduled_ns, 1'000'000'000 + c * period);
    EXPECT_EQ(m.wake_latency_ns, 700'000 + c);
    EXPECT_EQ(m.compute_ns, 4'500'000);
  }
  t.reset();
  EXPECT_EQ(t.logged_misses(), 0u);
}

}  // namespace
}  // namespace stride::firmware
