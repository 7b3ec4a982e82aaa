// The `control:` section of robot.yaml: the walking controller's parameters (CoM height, gait
// timing, stabilizer and admittance gains, stepping limits, fall thresholds, per-phase joint
// impedance) and the adapter's own (start-up blend, damping). The schema, key by key, with units
// and defaults, is written in the shipped firmware/robots/stride_biped/robot.yaml.
#pragma once

#include <vector>

#include "stride/control/com_offset_estimator.hpp"
#include "stride/control/footstep_queue.hpp"
#include "stride/control/walking_controller.hpp"
#include "stride/control/weight_support.hpp"
#include "stride/firmware/yaml_reader.hpp"

namespace stride::firmware {

struct JointConfig;

struct ControlConfig {
  control::WalkingControllerParams walking{};
  double startup_blend_s = 1.0;          // posture hold -> walking controller
  double damping_kd_Nm_s_per_rad = 2.0;  // Damp / EStop / fall
  // The model CoM's error learnt while standing, for the supervisor's weight support.
  control::ComOffsetParams com_offset;
  // The supervisor's weight support while it lets the robot down (its sole size comes from the
  // estimator's foot_length_m / foot_width_m).
  control::WeightSupportParams weight_support;
  control::GoalPath goal_path = control::GoalPath::kTurnWalkTurn;
  // Steps planned ahead for an open-ended velocity command (duration 0), renewed by each command.
  double open_velocity_horizon_s = 2.0;
};

// Parses the section at `r`. Gains are checked against the drive ranges of the joints they apply
// to (`joints`: the already parsed joints; a role such as knee applies to l_knee and r_knee).
// Throws ConfigError naming the key.
ControlConfig parse_control_config(const YamlReader& r, const std::vector<JointConfig>& joints);

}  // namespace stride::firmware
