// The walking controller as the simulator's controller: the firmware's WalkingControllerAdapter
// built from the robot config's `control:` section (defaults when absent) and the scenario's start.
#pragma once

#include "stride/firmware/config.hpp"
#include "stride/sim/lockstep_runner.hpp"
#include "stride/sim/scenario.hpp"

namespace stride::sim {

// In a `standing` start the robot already holds its posture at t = 0, so the posture hold's ramp
// is skipped; in a `gantry` start the configured start-up runs, and the walking controller takes
// over once both feet carry load. The adapter is also the command sink.
ControllerBundle make_walking_controller(const firmware::RobotConfig& robot,
                                         const Scenario& scenario);

}  // namespace stride::sim
