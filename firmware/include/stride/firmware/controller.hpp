// What the cycle core calls between the robot HAL's read() and write(). The posture-hold controller
// implements it now; the walking controller and the supervisor wrap it later.
#pragma once

#include <cstdint>

#include "stride/hal/robot_hal.hpp"

namespace stride::firmware {

class Controller {
 public:
  virtual ~Controller() = default;
  // One control step at time `now_ns`. Real-time: must not allocate, lock, block or throw.
  virtual void step(std::int64_t now_ns, const hal::RobotState& state,
                    hal::RobotCommand& command) = 0;
};

}  // namespace stride::firmware
