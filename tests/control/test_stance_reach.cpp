// stance_reach (control/stance_reach.hpp): the knee bend at the stepping limits' corners falls as
// the walking CoM rises, reaches 0 once a sole is out of reach, and highest_com_for_knee finds
// the height where it crosses a bound. The firmware refuses a robot config below the bound
// (tests/firmware/config_test.cpp).
#include <gtest/gtest.h>

#include <optional>

#include "stride/control/robot_model.hpp"
#include "stride/control/stance_reach.hpp"

namespace stride::control {
namespace {

RobotModel load() { return RobotModel::from_urdf_file(STRIDE_BIPED_URDF); }

TEST(StanceReach, TheKneeStraightensAsTheWalkingHeightRises) {
  const RobotModel model = load();
  const SteppingLimitsParams limits;  // stride_biped's
  double last = 1e9;
  for (const double z : {0.44, 0.47, 0.50, 0.52, 0.53}) {
    const StanceReach r = stance_reach(model, limits, z);
    EXPECT_GT(r.min_knee_rad, 0.0) << z;
    EXPECT_LT(r.min_knee_rad, last) << z;
    last = r.min_knee_rad;
    // The farthest corner is the long step at the widest stance.
    EXPECT_DOUBLE_EQ(r.forward_m, limits.max_forward_m) << z;
    EXPECT_DOUBLE_EQ(r.width_m, limits.max_width_m) << z;
  }
  // Legs are 0.46 m: a CoM 0.6 m up leaves no sole within reach.
  EXPECT_EQ(stance_reach(model, limits, 0.60).min_knee_rad, 0.0);
  // Shorter steps leave more bend at the same height.
  SteppingLimitsParams short_steps = limits;
  short_steps.max_forward_m = 0.10;
  short_steps.max_width_m = 0.22;
  EXPECT_GT(stance_reach(model, short_steps, 0.52).min_knee_rad,
            stance_reach(model, limits, 0.52).min_knee_rad + 0.1);
}

TEST(StanceReach, HighestComForAKneeBend) {
  const RobotModel model = load();
  const SteppingLimitsParams limits;
  const std::optional<double> found = highest_com_for_knee(model, limits, 0.6, 0.2, 0.6);
  ASSERT_TRUE(found.has_value());
  const double z = *found;
  EXPECT_GT(z, 0.45);
  EXPECT_LT(z, 0.55);
  EXPECT_GE(stance_reach(model, limits, z).min_knee_rad, 0.6);
  EXPECT_LT(stance_reach(model, limits, z + 0.002).min_knee_rad, 0.6);
  // Bounds: already bent enough at the top, not even at the bottom.
  EXPECT_EQ(highest_com_for_knee(model, limits, 0.6, 0.2, 0.4), 0.4);
  EXPECT_FALSE(highest_com_for_knee(model, limits, 3.0, 0.3, 0.5).has_value());
}

}  // namespace
}  // namespace stride::control
