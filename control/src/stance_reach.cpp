#include "stride/control/stance_reach.hpp"

#include <cmath>

#include "stride/control/whole_body_reference.hpp"

namespace stride::control {

StanceReach stance_reach(const RobotModel& model, const SteppingLimitsParams& limits,
                         double com_height_m) {
  // A cold start each time, so more CoM iterations than the warm-started control cycle needs.
  WholeBodyParams params;
  params.com_iterations = 20;
  params.com_tolerance_m = 1e-6;
  WholeBodyReference whole_body(model, params);
  StanceReach worst;
  worst.min_knee_rad = 1e9;
  for (const double forward : {limits.max_forward_m, -limits.max_backward_m}) {
    for (const double width : {limits.min_width_m, limits.max_width_m}) {
      // Left foot stepping from the right one (the robot is symmetric in the IK's sense: the
      // other side's corner is the mirror image).
      WholeBodyTarget t;
      t.world_T_sole[static_cast<int>(Side::kLeft)].translation() << 0.5 * forward, 0.5 * width,
          0.0;
      t.world_T_sole[static_cast<int>(Side::kRight)].translation() << -0.5 * forward, -0.5 * width,
          0.0;
      t.com_m << 0.0, 0.0, com_height_m;
      whole_body.reset();
      const WholeBodySolution& sol = whole_body.solve(t);
      for (const Side s : {Side::kLeft, Side::kRight}) {
        const LegIk& leg = whole_body.leg(s);
        const int knee = leg.joint_indices()[3];
        // The IK's knee bends positive on stride_biped; a negative URDF axis flips the sign.
        double bend = std::abs(sol.q_rad[knee]);
        if (reach_clamped(sol.ik[static_cast<int>(s)])) bend = 0.0;
        if (bend < worst.min_knee_rad) worst = {bend, forward, width};
      }
    }
  }
  return worst;
}

std::optional<double> highest_com_for_knee(const RobotModel& model,
                                           const SteppingLimitsParams& limits, double min_knee_rad,
                                           double low_m, double high_m) {
  if (stance_reach(model, limits, low_m).min_knee_rad < min_knee_rad) return std::nullopt;
  if (stance_reach(model, limits, high_m).min_knee_rad >= min_knee_rad) return high_m;
  // The knee straightens monotonically as the CoM rises.
  while (high_m - low_m > 1e-5) {
    const double mid = 0.5 * (low_m + high_m);
    (stance_reach(model, limits, mid).min_knee_rad >= min_knee_rad ? low_m : high_m) = mid;
  }
  return low_m;
}

}  // namespace stride::control
