// An external localization system (motion capture, a camera SLAM...) as the controller sees it:
// pose estimates (x, y, yaw) of a reference frame on the robot, taken from ground truth at
// `rate_hz`, with Gaussian noise, occasional outliers (large uniform errors), a delivery latency
// (an estimate arrives `latency_s` after the instant it describes and is stamped with that
// instant) and dropout windows in which nothing is delivered. Deterministic for a given seed.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "stride/firmware/commands.hpp"
#include "stride/sim/rng.hpp"
#include "stride/sim/scenario.hpp"

namespace stride::sim {

class LocalizationSource {
 public:
  LocalizationSource(const LocalizationSpec& spec, Rng rng);

  // Offers the true ground pose of the reference frame at `now_ns`; takes a measurement when one
  // is due (and not in a dropout).
  void observe(std::int64_t now_ns, const firmware::Pose2d& truth);
  // The next estimate whose delivery time has come, oldest first.
  std::optional<firmware::LocalizationPoseCommand> poll(std::int64_t now_ns);

  std::uint64_t produced() const { return produced_; }
  std::uint64_t outliers() const { return outliers_; }
  std::uint64_t dropped() const { return dropped_; }

 private:
  struct InFlight {
    std::int64_t deliver_ns = 0;
    firmware::LocalizationPoseCommand cmd{};
  };
  static constexpr std::size_t kRing = 256;

  bool in_dropout(double t_s) const;

  LocalizationSpec spec_;
  Rng rng_;
  std::int64_t period_ns_;
  std::int64_t latency_ns_;
  std::int64_t next_ns_ = 0;
  std::array<InFlight, kRing> ring_{};
  std::size_t head_ = 0, count_ = 0;
  std::uint64_t produced_ = 0, outliers_ = 0, dropped_ = 0;
};

}  // namespace stride::sim
