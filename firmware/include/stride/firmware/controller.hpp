// What the cycle core calls between the robot HAL's read() and write(). The posture-hold controller
// implements it now; the walking controller and the supervisor wrap it later.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "stride/firmware/commands.hpp"
#include "stride/hal/robot_hal.hpp"

namespace stride::firmware {

// What a controller says about its run, for the scenario report. Fields stay empty (null in the
// JSON) until a controller fills them.
struct ControllerReport {
  std::optional<std::uint64_t> steps_taken;
  std::optional<Pose2d> planned_final_base;  // the original plan, before any correction
  std::optional<double> dcm_error_rms_m;
  std::optional<std::uint64_t> fsm_transitions;
  std::optional<std::uint64_t> step_adjustments;
  std::optional<std::uint64_t> corrections;
  std::optional<std::uint64_t> faults;
  // Trajectory following from localization (issue 8): corrections by outcome, estimates by
  // verdict, the last applied correction.
  struct TrajectoryFollowing {
    std::uint64_t corrections_applied = 0;
    std::uint64_t corrections_bounded = 0;  // applied with the bound cutting the error
    std::uint64_t rejected_no_estimate = 0;
    std::uint64_t rejected_infeasible = 0;
    std::uint64_t rejected_inward = 0;
    std::uint64_t rejected_zmp = 0;
    std::uint64_t within_deadband = 0;
    std::uint64_t estimates_accepted = 0;
    std::uint64_t estimates_slip_accepted = 0;
    std::uint64_t estimates_outlier = 0;
    std::uint64_t estimates_stale = 0;
    std::uint64_t estimates_not_finite = 0;
    std::uint64_t estimates_bad_covariance = 0;
    std::optional<double> last_t_s;
    Pose2d last_error{};    // robot frame: x_hat^-1 . x_planned (mean of the window)
    Pose2d last_applied{};  // the bounded error that was applied
    bool last_bounded = false;
    std::string last_outcome;  // of the last decision, applied or not
  };
  std::optional<TrajectoryFollowing> trajectory_following;
};

class Controller {
 public:
  virtual ~Controller() = default;
  // One control step at time `now_ns`. Real-time: must not allocate, lock, block or throw.
  virtual void step(std::int64_t now_ns, const hal::RobotState& state,
                    hal::RobotCommand& command) = 0;
  // Off the real-time path (end of a run).
  virtual void fill_report(ControllerReport& /*report*/) const {}
};

}  // namespace stride::firmware
