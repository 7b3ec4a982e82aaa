#include "stride/sim/walking_controller_factory.hpp"

#include <memory>

#include "stride/firmware/posture_hold.hpp"
#include "stride/firmware/walking_controller_adapter.hpp"

namespace stride::sim {

ControllerBundle make_walking_controller(const firmware::RobotConfig& robot,
                                         const Scenario& scenario) {
  firmware::PostureHoldConfig startup = firmware::posture_hold_config(robot);
  if (scenario.start == StartMode::kStanding) startup.ramp_time_s = 0.0;
  auto adapter = std::make_unique<firmware::WalkingControllerAdapter>(
      robot, robot.control.value_or(firmware::ControlConfig{}), startup);
  ControllerBundle b;
  b.sink = adapter.get();
  b.controller = std::move(adapter);
  return b;
}

}  // namespace stride::sim
