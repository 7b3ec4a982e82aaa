// What the cycle core calls between the robot HAL's read() and write(). The posture-hold controller
// implements it now; the walking controller and the supervisor wrap it later.
#pragma once

#include <cstdint>
#include <optional>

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
