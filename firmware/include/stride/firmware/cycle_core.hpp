// One control cycle: hal.read -> controller.step -> hal.write, with its timing accounted. The
// same object runs the robot (the `stride` executable's real-time loop) and the simulator's
// lockstep mode; only who calls run_once() and with which clock differs:
//
//   Real time (TimeSource::kMonotonic): the loop sleeps until the absolute wake time and passes
//   that scheduled time in. The wake latency (actual start - scheduled) is the period jitter;
//   a deadline is missed when write() ends later than scheduled + deadline_ns.
//       std::int64_t wake = monotonic_now_ns();
//       for (;;) { wake += period; sleep_until_ns(wake); core.run_once(wake); }
//
//   Lockstep (TimeSource::kSimulated): the simulator passes simulated time, steps physics, and
//   calls run_once() again. Wake latency is not measured (there is no schedule); compute time
//   still is, and a deadline is missed when compute time alone exceeds deadline_ns (so a
//   controller too slow for the robot fails in simulation too).
//       core.run_once(t_sim_ns); sim.step(period); t_sim_ns += period;
//
// now_ns is what read() stamps the state with and what the controller sees. The core owns the
// RobotState and RobotCommand it passes around; before each step() every joint request is reset
// to kNone, so a controller that forgets a joint sends nothing rather than a stale setpoint.
// run_once() allocates nothing.
#pragma once

#include <cstdint>

#include "stride/firmware/controller.hpp"
#include "stride/firmware/cycle_timing.hpp"
#include "stride/hal/robot_hal.hpp"

namespace stride::firmware {

enum class TimeSource : std::uint8_t { kMonotonic, kSimulated };

struct CycleCoreOptions {
  std::int64_t period_ns = 2'000'000;  // 500 Hz
  std::int64_t deadline_ns = 0;        // 0 = one period; measured from the scheduled wake time
  TimeSource time_source = TimeSource::kMonotonic;
};

struct CycleReport {
  hal::HalIoStats read{};
  hal::HalIoStats write{};
  CycleSample timing{};
};

class CycleCore {
 public:
  CycleCore(hal::RobotHal& hal, Controller& controller, CycleCoreOptions options = {});

  CycleReport run_once(std::int64_t now_ns);

  const hal::RobotState& state() const { return state_; }
  const hal::RobotCommand& command() const { return command_; }
  const CycleTiming& timing() const { return timing_; }
  CycleTiming& timing() { return timing_; }
  const CycleCoreOptions& options() const { return options_; }

 private:
  hal::RobotHal& hal_;
  Controller& controller_;
  CycleCoreOptions options_;
  hal::RobotState state_{};
  hal::RobotCommand command_{};
  CycleTiming timing_{};
};

// CLOCK_MONOTONIC in nanoseconds.
std::int64_t monotonic_now_ns() noexcept;
// Sleeps until the absolute CLOCK_MONOTONIC time `t_ns` (clock_nanosleep TIMER_ABSTIME, resumed
// after signals). Returns at once when t_ns is in the past.
void sleep_until_ns(std::int64_t t_ns) noexcept;

}  // namespace stride::firmware
