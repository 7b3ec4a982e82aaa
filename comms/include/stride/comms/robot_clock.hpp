// The robot's clock as another process sees it: the newest stamp of the robot's telemetry
// (cycle_timing, supervisor or estimator, whichever arrives) plus the local time elapsed since it
// arrived. Commands are stamped with it (the firmware refuses stale ones), so a sender needs no
// clock synchronisation with the robot. Good to the telemetry's delivery latency (well under a
// millisecond on one machine), far inside the firmware's staleness limit.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>

namespace stride::comms {

class Participant;

class RobotClock {
 public:
  explicit RobotClock(Participant& participant);
  ~RobotClock();
  RobotClock(const RobotClock&) = delete;
  RobotClock& operator=(const RobotClock&) = delete;

  // True once a stamp has arrived (false after `timeout`).
  bool wait(std::chrono::milliseconds timeout) const;
  // The robot's time now, or nothing before the first stamp.
  std::optional<std::int64_t> now_ns() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stride::comms
