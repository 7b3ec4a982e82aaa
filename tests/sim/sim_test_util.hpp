// Shared helpers of the simulator tests.
#pragma once

#include <string>

#include "stride/firmware/config.hpp"
#include "stride/sim/scenario.hpp"

namespace stride::sim::test {

inline std::string robot_yaml_path() {
  return std::string(STRIDE_ROBOTS_DIR) + "/stride_biped/robot.yaml";
}
inline std::string sim_yaml_path() {
  return std::string(STRIDE_ROBOTS_DIR) + "/stride_biped/sim.yaml";
}
inline std::string urdf_path() {
  return std::string(STRIDE_ROBOTS_DIR) + "/stride_biped/robot.urdf";
}

inline firmware::RobotConfig robot_config() {
  return firmware::load_robot_config(robot_yaml_path());
}

// A scenario from YAML text; relative paths resolve against the robot's directory.
inline Scenario scenario(const std::string& yaml, const std::string& name = "test") {
  return load_scenario_text(yaml, name + ".yaml", std::string(STRIDE_ROBOTS_DIR) + "/stride_biped");
}

}  // namespace stride::sim::test
