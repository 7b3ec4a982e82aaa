// The checks a command must pass before it may reach the real-time cycle, beyond the value checks
// of validate_command() (command_buffer.hpp: finite numbers, sizes, signs), which run first:
//   - ranges: speeds, turn rate, durations, distances, angles within what the robot can mean;
//   - stamps: a command stamped too long ago (or in the future) is stale, whatever it says;
//   - feasibility: every step of a footstep plan through the control core's stepping limits
//     (control/stepping_limits.hpp), each against the last pose of the other foot in the plan
//     and, when the robot stands, the first steps against where its feet are.
// For every command path that does not come from the cycle itself: Fast DDS (comms'
// CommandListener), scripts, tests. The walking controller checks the plan once more in the cycle,
// against the feet it has then (the robot may have moved since).
//
// Real-time safe (no allocation, no lock), though it is meant for the producers' threads.
#pragma once

#include <cstdint>
#include <span>

#include "stride/control/footstep.hpp"
#include "stride/control/stepping_limits.hpp"
#include "stride/firmware/commands.hpp"

namespace stride::firmware {

struct RobotConfig;

struct CommandLimits {
  // Ranges. The walking controller adapter refuses the same (walking_controller_adapter.cpp).
  double max_speed_mps = 1.0;  // |vx|, |vy|
  double max_turn_rate_radps = 2.0;
  double max_walk_duration_s = 600.0;
  double max_goal_distance_m = 50.0;  // from the world origin
  double max_step_duration_s = 10.0;
  double max_localization_distance_m = 1000.0;
  // Stamps (see check_stamp).
  double max_age_s = 0.5;
  double max_future_s = 0.05;
  double localization_max_age_s = 1.0;  // estimates describe the past: allow their latency
  // Feasibility.
  control::SteppingLimitsParams stepping{};
  control::StepTiming default_timing{};  // a plan's timing when it gives 0
};

// The limits of a robot: its control section's stepping limits and gait timing, its dds section's
// stamp tolerances.
CommandLimits command_limits(const RobotConfig& config);

// nullptr when `command` may go to the cycle, else why not. Short reasons are static strings;
// those with numbers ("footstep plan: step 3: too narrow: 0.100 m, limit 0.140 m") are written
// into `buf` and point into it. `feet`: where the soles are now when the robot stands (the first
// steps of a plan are checked against them), nullptr when unknown or walking.
const char* check_command(const Command& command, const CommandLimits& limits,
                          const control::StanceFeet* feet, std::span<char> buf) noexcept;

// nullptr when a command stamped `stamp_ns` is current at `now_ns` (both on the robot's clock:
// the stamp of its telemetry), else why not, written into `buf`.
const char* check_stamp(std::int64_t now_ns, std::int64_t stamp_ns, double max_age_s,
                        double max_future_s, std::span<char> buf) noexcept;

}  // namespace stride::firmware
