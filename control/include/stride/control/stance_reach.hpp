// How much knee bend the walking CoM height leaves when the feet stand as far apart as the
// stepping limits allow: a start-up check of the gait's configuration, not a control-cycle step.
//
// The closed-form leg IK is singular at the straight knee (S. Kajita et al., "Introduction to
// Humanoid Robotics", Springer 2014, sec. 2.5): the hip-ankle distance sqrt(A^2 + B^2 +
// 2AB cos(knee)) has zero slope at knee = 0, so near it each millimetre of reach costs a large
// knee rotation. The walking controller keeps the CoM at com_height_m over the feet; the higher
// it is, the straighter the legs of a long step. A swing foot reaches further than its double
// support (the pelvis trails it while the CoM leaves the stance foot), so a gait whose widest
// stance already leaves the knee nearly straight drives the swing knee into the straight-knee
// clamp at full speed, and the knee overruns its speed limit.
//
// Here: the stances with the step at each corner of the stepping limits' box (forward
// max_forward_m or back max_backward_m, width min_width_m or max_width_m, soles flat and
// parallel), the CoM at com_height_m above the ground over the midpoint of the soles; the pelvis
// from the whole-body reference's CoM iteration, both legs by the IK. Reported: the smallest knee
// bend of both legs over the corners (0 where a sole is out of reach), and at which corner.
#pragma once

#include <optional>

#include "stride/control/robot_model.hpp"
#include "stride/control/stepping_limits.hpp"

namespace stride::control {

struct StanceReach {
  double min_knee_rad = 0.0;  // the least bent knee over the corners (0: out of reach)
  double forward_m = 0.0;     // the step of that corner, in the stance sole frame
  double width_m = 0.0;
};

// Allocates (model copies and IK set-up): for configuration checks at start-up only.
StanceReach stance_reach(const RobotModel& model, const SteppingLimitsParams& limits,
                         double com_height_m);

// The highest CoM (within [low_m, high_m], to 0.01 mm) whose stance_reach() keeps every knee bent
// at least min_knee_rad; none when even low_m does not.
std::optional<double> highest_com_for_knee(const RobotModel& model,
                                           const SteppingLimitsParams& limits, double min_knee_rad,
                                           double low_m, double high_m);

}  // namespace stride::control
