// Command scripts: timed commands for `stride --script FILE` (operators without a network, tests,
// the HIL demo). Read and validated completely before the robot is touched; every error names the
// key path, e.g. "walk.yaml:12: commands[3].args.vx_mps: expected a number (got 'fast')".
//
// Format (YAML; examples in firmware/scripts/):
//   commands:                      # in time order (t_s non-decreasing)
//     - t_s: 1.0                   # seconds after the control loop started
//       cmd: arm                   # arm | stand | damp | estop | shutdown (no args)
//     - t_s: 8.0
//       cmd: footsteps
//       args:
//         steps: [{side: left, x_m: 0.1, y_m: 0.1, yaw_rad: 0.0}, ...]   # 1..64, world frame
//         step_duration_s: 0.8     # (optional, 0 = the controller's default)
//         double_support_s: 0.2    # (optional, 0 = the controller's default)
//     - {t_s: 20, cmd: walk_velocity, args: {vx_mps: 0.1, vy_mps: 0, wz_radps: 0, duration_s: 0},
//        repeat_s: 0.1, until_s: 25}   # re-sent every repeat_s up to until_s (feeds the watchdog)
//     - {t_s: 30, cmd: goal, args: {x_m: 1.0, y_m: 0.0, yaw_rad: 0.0}}
//     - {t_s: 31, cmd: localization, args: {x_m: 0.5, y_m: 0, yaw_rad: 0,
//                                           covariance: [9 numbers, row-major x y yaw]}}
//     - {t_s: 40, cmd: shutdown}     # as SIGTERM: damp until still, exit motor mode, exit 0
// walk_velocity args default to 0; goal and localization need x_m, y_m, yaw_rad.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "stride/firmware/commands.hpp"

namespace stride::firmware {

struct ScriptEntry {
  double t_s = 0.0;
  bool shutdown = false;  // `cmd: shutdown`: not a Command, the executable's own stop
  Command command{};
  double repeat_s = 0.0;  // 0: once
  double until_s = 0.0;   // last repetition at or before this time
  std::string name;       // the `cmd` value
  std::string path;       // "commands[3]" for messages
};

struct Script {
  std::string source;
  std::vector<ScriptEntry> entries;
};

// One submission: entry `index` at time t_s (repetitions expanded).
struct ScriptEvent {
  double t_s = 0.0;
  std::size_t index = 0;
};

struct CommandLimits;

// Throw ConfigError naming the key of the first problem. With `limits` (the robot's, from
// command_limits()), every command must also pass check_command(): speeds, distances, durations
// and each footstep plan's feasibility (its first steps are checked in the cycle, against the feet
// the robot has then).
Script load_script(const std::filesystem::path& file, const CommandLimits* limits = nullptr);
Script parse_script(std::string_view text, std::string source_name = "<script>",
                    const CommandLimits* limits = nullptr);

// Every submission in time order (stable: same time keeps file order).
std::vector<ScriptEvent> expand(const Script& script);

}  // namespace stride::firmware
