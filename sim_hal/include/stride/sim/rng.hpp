// Deterministic random numbers for the simulator. std::mt19937_64 is specified bit for bit by the
// standard; the distributions of <random> are not (they differ between standard libraries), so the
// uniform and Gaussian transforms are written out here. Every consumer (each drive, the IMU, the
// localization source...) gets its own stream derived from the scenario seed and a fixed stream id,
// so that enabling noise in one place does not change the numbers drawn anywhere else.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace stride::sim {

class Rng {
 public:
  Rng(std::uint64_t seed, std::uint64_t stream) : engine_(mix(seed, stream)) {}

  // Uniform in [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  // Standard normal by the Box–Muller transform (both values of each pair are used).
  double gaussian() {
    if (have_spare_) {
      have_spare_ = false;
      return spare_;
    }
    double u1 = uniform();
    while (u1 <= 0.0) u1 = uniform();
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 2.0 * M_PI * u2;
    spare_ = r * std::sin(a);
    have_spare_ = true;
    return r * std::cos(a);
  }
  double gaussian(double stddev) { return stddev > 0.0 ? stddev * gaussian() : 0.0; }

 private:
  // SplitMix64 finaliser over (seed, stream): nearby seeds give unrelated streams.
  static std::uint64_t mix(std::uint64_t seed, std::uint64_t stream) {
    std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

  std::mt19937_64 engine_;
  bool have_spare_ = false;
  double spare_ = 0.0;
};

// Stream ids, fixed so that a report stays reproducible when consumers are added.
namespace rng_stream {
inline constexpr std::uint64_t kImu = 1;
inline constexpr std::uint64_t kFtBase = 10;  // + sensor index
inline constexpr std::uint64_t kLocalization = 20;
inline constexpr std::uint64_t kDriveBase = 100;  // + joint index
}  // namespace rng_stream

}  // namespace stride::sim
