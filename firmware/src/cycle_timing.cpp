#include "stride/firmware/cycle_timing.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>

namespace stride::firmware {

std::size_t LogHistogram::bucket_of(std::int64_t value) noexcept {
  if (value < kLinearLimit) return static_cast<std::size_t>(std::max<std::int64_t>(value, 0));
  const auto v = static_cast<std::uint64_t>(value);
  const int e = std::bit_width(v) - 1;  // position of the leading one, >= 6
  const auto sub = static_cast<std::size_t>((v >> (e - kSubBits)) & ((1u << kSubBits) - 1));
  return static_cast<std::size_t>(kLinearLimit) + static_cast<std::size_t>(e - 6) * 32 + sub;
}

std::int64_t LogHistogram::bucket_upper(std::size_t bucket) noexcept {
  if (bucket < static_cast<std::size_t>(kLinearLimit)) return static_cast<std::int64_t>(bucket);
  const std::size_t k = bucket - static_cast<std::size_t>(kLinearLimit);
  const int e = 6 + static_cast<int>(k / 32);
  const std::uint64_t sub = k % 32;
  const std::uint64_t width = std::uint64_t{1} << (e - kSubBits);
  const std::uint64_t lower = (32 + sub) * width;
  return static_cast<std::int64_t>(lower + width - 1);
}

void LogHistogram::record(std::int64_t value) noexcept {
  value = std::max<std::int64_t>(value, 0);
  ++counts_[bucket_of(value)];
  ++count_;
  sum_ += static_cast<double>(value);
  min_ = std::min(min_, value);
  max_ = std::max(max_, value);
}

void LogHistogram::reset() noexcept { *this = LogHistogram{}; }

std::int64_t LogHistogram::percentile(double p) const noexcept {
  if (count_ == 0) return 0;
  p = std::clamp(p, 0.0, 1.0);
  const auto rank = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::ceil(p * static_cast<double>(count_))));
  std::uint64_t seen = 0;
  for (std::size_t b = 0; b < kBuckets; ++b) {
    seen += counts_[b];
    if (seen >= rank) return std::clamp(bucket_upper(b), min_, max_);
  }
  return max_;
}

void CycleTiming::record(const CycleSample& s) noexcept {
  ++cycles_;
  compute_.record(s.compute_ns);
  if (s.wake_latency_ns >= 0) wake_latency_.record(s.wake_latency_ns);
  if (s.deadline_missed) {
    if (misses_ == 0) first_miss_ = cycles_ - 1;
    last_miss_ = cycles_ - 1;
    if (logged_ < kMissLog) {
      miss_log_[logged_++] = {cycles_ - 1, s.scheduled_ns, s.wake_latency_ns, s.compute_ns};
    }
    ++misses_;
    ++consecutive_;
    max_consecutive_ = std::max(max_consecutive_, consecutive_);
  } else {
    consecutive_ = 0;
  }
}

void CycleTiming::reset() noexcept { *this = CycleTiming{}; }

TimingStats CycleTiming::stats_of(const LogHistogram& h) {
  return {h.count(), h.mean(), h.percentile(0.50), h.percentile(0.99), h.max()};
}

std::string CycleTiming::summary() const {
  char buf[512];
  auto line = [&buf](const char* what, const TimingStats& t) {
    std::snprintf(buf, sizeof buf,
                  "%-13s n=%llu mean %.1f us, p50 %.1f us, p99 %.1f us, max %.1f us\n", what,
                  static_cast<unsigned long long>(t.count), t.mean_ns * 1e-3, t.p50_ns * 1e-3,
                  t.p99_ns * 1e-3, t.max_ns * 1e-3);
    return std::string(buf);
  };
  std::snprintf(buf, sizeof buf,
                "cycles %llu, deadline misses %llu (longest streak %u, current %u)\n",
                static_cast<unsigned long long>(cycles_), static_cast<unsigned long long>(misses_),
                max_consecutive_, consecutive_);
  std::string out = buf;
  out += line("compute:", compute_stats());
  if (wake_latency_.count() > 0) out += line("wake latency:", wake_latency_stats());
  return out;
}

}  // namespace stride::firmware
