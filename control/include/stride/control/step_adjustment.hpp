// Step adjustment while walking: the swing-foot target moved by the DCM tracking error.
//
// ESCHER (Hopkins et al., "Design of a Compliant Bipedal Walking Controller for the DARPA Robotics
// Challenge", Humanoids 2015, Sec. IV-D, Eq. 5):
//   r_foot,r = projection(r*_foot,r + deadband(xi - xi_r))
// r*_foot,r the nominal swing-foot position, xi the estimated and xi_r the reference DCM. "The
// deadband function implements a neutral zone in the DCM error signal to maintain precise
// foothold tracking in the event of small disturbances. The vertical DCM error is eliminated";
// "the projection function projects the horizontal swing foot position onto a circular sector
// which excludes the base of support", computed from the current stance foot pose "to prevent
// self-collision and range of motion issues". The paper's push moved the step by 6.8 cm.
//
// Here:
// - deadband: radial, deadband(e) = gain * (|e| - deadband_m) * e / |e| outside the neutral zone,
//   0 inside it (gain 1 is the paper's; no gain appears in Eq. 5); e horizontal only;
// - the sector: centred on the stance sole, symmetric about the stance sole's outward lateral
//   axis (toward the swing foot's side) with half angle half_angle_rad, between min_radius_m
//   (outside the base of support: above half the sole diagonal) and max_radius_m (reach). A point
//   inside the angle has its radius clamped; a point outside it goes to the nearest point of the
//   boundary ray (its projection on the ray, radius clamped);
// - then the stepping limits (stepping_limits.hpp, the one owner of step feasibility: reach,
//   width, turn, foot collision) project the step onto the feasible region; a step they still
//   reject is refused: the nominal target is kept (`infeasible`).
// The yaw of the nominal step is kept.
//
// Pure function, allocation free.
#pragma once

#include <Eigen/Core>

#include "stride/control/footstep.hpp"
#include "stride/control/stepping_limits.hpp"

namespace stride::control {

struct StepAdjustmentParams {
  bool enabled = true;
  double deadband_m = 0.05;     // neutral zone of the horizontal DCM error
  double gain = 1.0;            // offset per metre of DCM error beyond the deadband (ESCHER: 1)
  double min_radius_m = 0.14;   // sector inner radius: excludes the stance sole (0.22 x 0.11 m)
  double max_radius_m = 0.40;   // sector outer radius (reach)
  double half_angle_rad = 1.3;  // about the outward lateral axis of the stance sole
  double retarget_tolerance_m = 0.001;  // the swing is retargeted when the target moves more
};

// Empty string when usable, else what is wrong (a static string).
const char* validate(const StepAdjustmentParams& params);

struct StepAdjustmentResult {
  Footstep target{};        // the adjusted step (the nominal one when not adjusted or refused)
  bool adjusted = false;    // the DCM error left the deadband and the target moved
  bool clamped = false;     // the sector or the stepping limits changed the moved target
  bool infeasible = false;  // no feasible adjusted step: the nominal target is kept
  Eigen::Vector2d offset_m = Eigen::Vector2d::Zero();  // target - nominal, horizontal
};

// dcm_error_m = xi - xi_ref (world; z is ignored). `nominal` is the swing step as planned,
// `stance` the foot standing (the other side).
StepAdjustmentResult adjust_step(const Eigen::Vector3d& dcm_error_m, const Footstep& nominal,
                                 const Footstep& stance, const SteppingLimits& limits,
                                 const StepAdjustmentParams& params);

// The horizontal deadband of Eq. 5: 0 inside deadband_m, gain * the excess along e outside.
Eigen::Vector2d deadband_offset(const Eigen::Vector2d& dcm_error_m,
                                const StepAdjustmentParams& params);

// Projection of a world point onto the sector around `stance` (see the header comment); `side`
// is the swing foot's side.
Eigen::Vector2d project_to_sector(const Eigen::Vector2d& world_p, const Pose2& stance, Side side,
                                  const StepAdjustmentParams& params);

}  // namespace stride::control
