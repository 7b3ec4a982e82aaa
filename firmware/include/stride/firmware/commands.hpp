// Operator and planner commands as plain structs. They reach the real-time cycle through a
// validated latest-value buffer: from a script (`stride --script`), from the simulator in lockstep
// (localization poses), or from Fast DDS. Validation happens before the buffer, never in the cycle.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <variant>

namespace stride::firmware {

inline constexpr std::size_t kMaxPlanSteps = 64;

enum class Side : std::uint8_t { kLeft, kRight };

struct Pose2d {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

struct ArmCommand {};
struct StandCommand {};
struct DampCommand {};
struct EStopCommand {};

struct WalkVelocityCommand {
  double vx_mps = 0.0;
  double vy_mps = 0.0;
  double wz_radps = 0.0;
  double duration_s = 0.0;  // 0: until the next command (subject to the command watchdog)
};

struct GoalCommand {
  Pose2d world_goal;  // pelvis ground pose to reach, world frame
};

struct Footstep {
  Side side = Side::kLeft;
  Pose2d world_sole;  // sole centre on the ground, world frame
};

struct FootstepPlanCommand {
  std::size_t num_steps = 0;
  std::array<Footstep, kMaxPlanSteps> steps{};
  double step_duration_s = 0.0;   // 0: the configured default
  double double_support_s = 0.0;  // 0: the configured default
};

// A localization estimate of a frame on the robot, stamped with the time it describes (not the
// time it arrived). Only x, y, yaw are used; covariance is row-major over (x, y, yaw).
struct LocalizationPoseCommand {
  std::int64_t stamp_ns = 0;
  Pose2d world_frame_pose;
  std::array<double, 9> covariance{};
};

using Command =
    std::variant<ArmCommand, StandCommand, DampCommand, EStopCommand, WalkVelocityCommand,
                 GoalCommand, FootstepPlanCommand, LocalizationPoseCommand>;

// Where commands go in. `submit` validates and either accepts (true) or rejects with a reason that
// names what was wrong; a rejected command changes nothing.
class CommandSink {
 public:
  virtual ~CommandSink() = default;
  virtual bool submit(std::int64_t now_ns, const Command& command, const char** reason) = 0;
};

}  // namespace stride::firmware
