// Seconds to the simulator's integer nanoseconds.
#pragma once

#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "stride/firmware/time_ns.hpp"

namespace stride::sim {

// The firmware's saturating conversion (firmware/time_ns.hpp), except that NaN has no meaning as
// a time here: the scenario parser refuses it, and anything else that produces one is a bug worth
// stopping for.
inline std::int64_t seconds_to_ns(double s) {
  if (std::isnan(s)) throw std::invalid_argument("seconds_to_ns: NaN is not a time");
  return firmware::seconds_to_ns(s);
}

}  // namespace stride::sim
