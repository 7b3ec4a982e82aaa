// Seconds as the integer nanoseconds the firmware's clocks count in (CLOCK_MONOTONIC, and the
// simulator's clock that stands in for it).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

namespace stride::firmware {

// Saturating: llround() of a value outside int64's range is undefined (in practice INT64_MIN, so a
// time-out of 1e10 s had always expired and a push "lasting 1e10 s" ended before it began). A time
// beyond the range becomes the farthest representable one; NaN, which no caller may pass on
// purpose, becomes 0. No allocation, no exception: the real-time cycle calls it.
inline std::int64_t seconds_to_ns(double s) noexcept {
  constexpr double kTwoTo63 = 9223372036854775808.0;  // exact in a double; INT64_MAX is not
  const double ns = s * 1e9;
  if (std::isnan(ns)) return 0;
  if (ns >= kTwoTo63) return std::numeric_limits<std::int64_t>::max();
  if (ns <= -kTwoTo63) return std::numeric_limits<std::int64_t>::min();
  return static_cast<std::int64_t>(std::llround(ns));
}

}  // namespace stride::firmware
