// The robot's stepping limits and step feasibility: the one place that decides whether a footstep
// can be taken from a stance foot, says why not, and finds the nearest step that can.
//
// Where the limits come from:
// - COMAN defines its stepping capability as a region around the stance foot, relative to it
//   ("Compliant attitude control and stepping strategy for balance recovery with the humanoid
//   COMAN", Sec. IV, Fig. 2: l_min = 0.14 m, l_max = 0.245 m).
// - ESCHER's step adjustment projects the swing target onto a region "computed as a function of
//   the current stance foot pose to prevent self-collision and range of motion issues" (Hopkins
//   et al., Humanoids 2015, Sec. IV-D, Eq. 5).
// Here that region is a box in the stance sole frame (forward/backward reach, lateral width
// between min and max, turn inward/outward) minus the poses where the two foot rectangles, with a
// margin, come too close (tested on the rotated rectangles: a turned foot can hit the other
// even when the centres are far enough apart).
//
// Conventions: the quantities are those of the step's sole relative to the stance sole, in the
// stance sole frame: forward = x, width = outward_sign(step side) * y (positive: on its own side),
// turn outward = outward_sign(step side) * yaw (toes turning away from the stance foot).
//
// Real-time contract: check, check_plan and project_to_feasible are allocation free (they run in
// step adjustment and balance recovery).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "stride/control/convex_polygon.hpp"
#include "stride/control/footstep.hpp"

namespace stride::control {

// Filled from the robot's config. Defaults: stride_biped (legs 0.46 m, hips 0.20 m apart, feet
// 0.22 x 0.11 m; hip yaw range -0.5..0.8 rad, hip roll -0.4..0.8 rad).
struct SteppingLimitsParams {
  double max_forward_m = 0.25;
  double max_backward_m = 0.15;
  double max_width_m = 0.35;  // sole centre to sole centre, across the stance frame
  double min_width_m = 0.14;  // below this the legs cross or the shanks touch
  double max_turn_outward_rad = 0.45;
  double max_turn_inward_rad = 0.25;
  double foot_length_m = 0.22;
  double foot_width_m = 0.11;
  double collision_margin_m = 0.02;  // required gap between the two sole rectangles
  double min_double_support_s = 0.0;
  double min_single_support_s = 0.3;  // a swing faster than this is not trackable
};

// Empty string when the parameters are usable, else what is wrong (a static string).
const char* validate(const SteppingLimitsParams& params);

enum class StepRejection : std::uint8_t {
  kNone = 0,
  kNotFinite,  // NaN or infinite pose or timing
  kSameSide,   // the step moves the stance foot
  kBadTiming,  // double or single support shorter than the minimum
  kTooFarForward,
  kTooFarBackward,
  kTooWide,
  kTooNarrow,  // includes crossing the feet (width below zero)
  kTurnOutward,
  kTurnInward,
  kFootCollision,  // the sole rectangles are closer than the margin
};

const char* to_string(StepRejection reason);
const char* unit_of(StepRejection reason);  // "m", "rad", "s" or ""

struct Feasibility {
  bool ok = true;
  StepRejection reason = StepRejection::kNone;
  double value = 0.0;  // the violated quantity, in unit_of(reason)
  double limit = 0.0;  // the limit it violates

  const char* text() const { return to_string(reason); }
  // "too far forward: 0.312 m, limit 0.250 m" into out (NUL terminated, truncated to fit).
  // Returns the number of characters written.
  std::size_t format(std::span<char> out) const;
};

struct PlanFeasibility {
  bool ok = true;
  std::size_t index = 0;  // the first step that fails (meaningful when !ok)
  Feasibility step{};

  // "step 3: too narrow: 0.100 m, limit 0.140 m".
  std::size_t format(std::span<char> out) const;
};

// Relative step quantities in the stance sole frame (see the header comment).
struct StepGeometry {
  double forward_m = 0.0;
  double width_m = 0.0;
  double turn_outward_rad = 0.0;
};

class SteppingLimits {
 public:
  // Parameters must pass validate(); otherwise the limits reject every step (kNotFinite).
  explicit SteppingLimits(const SteppingLimitsParams& params = {});

  const SteppingLimitsParams& params() const { return params_; }

  // Can `step` be taken while standing on `stance`? The stance side must be the other foot.
  Feasibility check(const Footstep& stance, const Footstep& step) const;

  // Checks a sequence from the current feet: each step is checked against the latest pose of the
  // other foot (the start feet, or an earlier step of the plan).
  PlanFeasibility check_plan(const StanceFeet& start, std::span<const Footstep> steps) const;

  // The nearest feasible step: each relative quantity is clamped into its range in the stance
  // frame (the step's own yaw kept when within range), then, if the rectangles still collide,
  // the step is moved outward by the least amount that clears them; if even the widest step
  // collides, the turn is removed. Timing is raised to the minimums. A feasible step comes back
  // unchanged. The stance side is forced to be the other foot.
  Footstep project_to_feasible(const Footstep& stance, const Footstep& step) const;

  StepGeometry geometry(const Footstep& stance, const Footstep& step) const;

  // The sole rectangle of a foot at world_T_sole.
  ConvexPolygon foot_polygon(const Pose2& world_T_sole) const;

  // Separating-axis gap between two sole rectangles (see ConvexPolygon::separation).
  double foot_gap_m(const Pose2& a, const Pose2& b) const;

 private:
  Footstep from_geometry(const Footstep& stance, const Footstep& step, double forward_m,
                         double width_m, double turn_outward_rad) const;

  SteppingLimitsParams params_;
  bool valid_;
};

}  // namespace stride::control
