// Allocation-free timing statistics of the control cycle: compute time, wake-up latency (period
// jitter against the absolute schedule) and deadline misses. Recorded from the real-time thread
// every cycle, read (summary()) from anywhere else at any rate.
//
// The histogram is log-linear (the idea of HdrHistogram): values below 64 ns get a bucket each,
// above that each power of two is split into 32 buckets, so every recorded value is known to
// within 1/32 (3 %) from 64 ns up to 2^63 ns, in 1888 fixed buckets. Percentiles report the
// upper edge of the bucket (clamped to the exact maximum): they never understate.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>

namespace stride::firmware {

class LogHistogram {
 public:
  static constexpr int kSubBits = 5;                // 32 buckets per power of two
  static constexpr std::int64_t kLinearLimit = 64;  // exact below this
  static constexpr std::size_t kBuckets = 64 + (63 - 6) * 32;

  // Negative values are recorded as 0 (a wake-up can't be early; clocks can disagree by a tick).
  void record(std::int64_t value) noexcept;
  void reset() noexcept;

  std::uint64_t count() const { return count_; }
  std::int64_t min() const { return count_ ? min_ : 0; }
  std::int64_t max() const { return count_ ? max_ : 0; }
  double mean() const { return count_ ? sum_ / static_cast<double>(count_) : 0.0; }
  // p in [0, 1]; 0 when empty. The smallest bucket edge at or above p of the recorded values.
  std::int64_t percentile(double p) const noexcept;

  static std::size_t bucket_of(std::int64_t value) noexcept;
  static std::int64_t bucket_upper(std::size_t bucket) noexcept;  // largest value in the bucket

 private:
  std::array<std::uint32_t, kBuckets> counts_{};
  std::uint64_t count_ = 0;
  double sum_ = 0.0;
  std::int64_t min_ = std::numeric_limits<std::int64_t>::max();
  std::int64_t max_ = 0;
};

// What one cycle measured. wake_latency_ns < 0 means "not measured" (simulated time).
struct CycleSample {
  std::int64_t compute_ns = 0;        // read() start to write() end, CLOCK_MONOTONIC
  std::int64_t wake_latency_ns = -1;  // read() start minus the scheduled wake time
  bool deadline_missed = false;
  std::int64_t scheduled_ns = 0;  // the scheduled wake time (the cycle's time stamp)
};

// One missed deadline, kept so that it can be laid beside what else ran then (a monitor of the
// platform's own latency on a rig, the black box): when, how late the cycle started, how long it
// computed.
struct DeadlineMiss {
  std::uint64_t cycle = 0;
  std::int64_t scheduled_ns = 0;
  std::int64_t wake_latency_ns = -1;
  std::int64_t compute_ns = 0;
};

struct TimingStats {
  std::uint64_t count = 0;
  double mean_ns = 0.0;
  std::int64_t p50_ns = 0, p99_ns = 0, max_ns = 0;
};

class CycleTiming {
 public:
  void record(const CycleSample& sample) noexcept;
  void reset() noexcept;

  std::uint64_t cycles() const { return cycles_; }
  std::uint64_t deadline_misses() const { return misses_; }
  std::uint32_t consecutive_misses() const { return consecutive_; }  // current streak
  std::uint32_t max_consecutive_misses() const { return max_consecutive_; }
  // Cycle numbers (from 0) of the first and the last missed deadline; meaningless without misses.
  // They say whether misses are a start-up transient or spread over the run.
  std::uint64_t first_miss_cycle() const { return first_miss_; }
  std::uint64_t last_miss_cycle() const { return last_miss_; }
  // The first kMissLog misses, in order (later ones are counted, not kept: no allocation).
  static constexpr std::size_t kMissLog = 64;
  std::size_t logged_misses() const { return logged_; }
  const DeadlineMiss& logged_miss(std::size_t k) const { return miss_log_[k]; }
  const LogHistogram& compute() const { return compute_; }
  const LogHistogram& wake_latency() const { return wake_latency_; }
  TimingStats compute_stats() const { return stats_of(compute_); }
  TimingStats wake_latency_stats() const { return stats_of(wake_latency_); }

  // Multi-line, human-readable; allocates: not for the real-time thread.
  std::string summary() const;

 private:
  static TimingStats stats_of(const LogHistogram& h);

  LogHistogram compute_;
  LogHistogram wake_latency_;
  std::uint64_t cycles_ = 0;
  std::uint64_t misses_ = 0;
  std::uint32_t consecutive_ = 0;
  std::uint32_t max_consecutive_ = 0;
  std::uint64_t first_miss_ = 0;
  std::uint64_t last_miss_ = 0;
  std::array<DeadlineMiss, kMissLog> miss_log_{};
  std::size_t logged_ = 0;
};

}  // namespace stride::firmware
