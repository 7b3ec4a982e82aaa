#include <gtest/gtest.h>

#include <cmath>

#include "stride/control/minimum_jerk.hpp"
#include "stride/control/swing_trajectory.hpp"

namespace stride::control {
namespace {

TEST(Quintic, MeetsGeneralBoundaryConditions) {
  const ScalarState a{0.3, -0.2, 1.5}, b{1.1, 0.7, -2.0};
  const Quintic q(a, b, 0.8);
  const ScalarState s0 = q.at(0.0), s1 = q.at(0.8);
  EXPECT_NEAR(s0.position, a.position, 1e-12);
  EXPECT_NEAR(s0.velocity, a.velocity, 1e-12);
  EXPECT_NEAR(s0.acceleration, a.acceleration, 1e-12);
  EXPECT_NEAR(s1.position, b.position, 1e-12);
  EXPECT_NEAR(s1.velocity, b.velocity, 1e-11);
  EXPECT_NEAR(s1.acceleration, b.acceleration, 1e-10);
  // Rest to rest is the classic minimum-jerk profile: halfway at half time.
  EXPECT_NEAR(Quintic::rest_to_rest(2.0, 4.0, 1.0).at(0.5).position, 3.0, 1e-12);
  // Derivatives are consistent.
  constexpr double h = 1e-6;
  for (int k = 0;; ++k) {
    const double t = 0.05 + k * 0.05;
    if (!(t < 0.8)) break;
    EXPECT_NEAR((q.at(t + h).position - q.at(t - h).position) / (2 * h), q.at(t).velocity, 1e-6);
    EXPECT_NEAR((q.at(t + h).velocity - q.at(t - h).velocity) / (2 * h), q.at(t).acceleration,
                1e-5);
  }
}

const Pose2 kLiftoff{0.0, -0.1, 0.0};
const Pose2 kTouchdown{0.3, -0.12, 0.2};

TEST(SwingTrajectory, BoundaryConditionsAtLiftoffAndTouchdown) {
  SwingTrajectory s;
  ASSERT_TRUE(s.reset(kLiftoff, 0.0, kTouchdown, 0.0, 0.6));
  EXPECT_NEAR(s.motion_duration_s(), 0.6, 1e-12);  // no lowering by default
  const SwingSample a = s.at(0.0);
  EXPECT_LT((a.position_m - Eigen::Vector3d(0.0, -0.1, 0.0)).norm(), 1e-12);
  EXPECT_LT(a.velocity_mps.norm(), 1e-12);
  EXPECT_LT(a.acceleration_mps2.norm(), 1e-12);
  EXPECT_NEAR(a.yaw_rad, 0.0, 1e-12);
  const SwingSample b = s.at(0.6);
  EXPECT_LT((b.position_m - Eigen::Vector3d(0.3, -0.12, 0.0)).norm(), 1e-12);
  EXPECT_LT(b.velocity_mps.norm(), 1e-10);
  EXPECT_LT(b.acceleration_mps2.norm(), 1e-9);
  EXPECT_NEAR(b.yaw_rad, 0.2, 1e-12);
  EXPECT_NEAR(b.yaw_rate_radps, 0.0, 1e-10);
  // Holds after the end.
  EXPECT_LT((s.at(0.9).position_m - b.position_m).norm(), 1e-12);
}

TEST(SwingTrajectory, ReachesTheApexHeightAtTheApexTime) {
  SwingParams p;
  p.step_height_m = 0.06;
  SwingTrajectory s(p);
  ASSERT_TRUE(s.reset(kLiftoff, 0.0, kTouchdown, 0.04, 0.6));  // stepping up 4 cm
  EXPECT_NEAR(s.apex_height_m(), 0.10, 1e-12);
  EXPECT_NEAR(s.at(s.apex_time_s()).position_m.z(), 0.10, 1e-12);
  EXPECT_NEAR(s.at(s.apex_time_s()).velocity_mps.z(), 0.0, 1e-12);
  double highest = 0.0;
  for (int k = 0;; ++k) {
    const double t = 0.0 + k * 0.001;
    if (!(t <= 0.6)) break;
    highest = std::max(highest, s.at(t).position_m.z());
    EXPECT_GE(s.at(t).position_m.z(), -1e-12);  // never below the ground
  }
  EXPECT_NEAR(highest, 0.10, 1e-9);
  EXPECT_NEAR(s.at(0.6).position_m.z(), 0.04, 1e-12);
}

TEST(SwingTrajectory, YawTakesTheShortWayRound) {
  SwingTrajectory s;
  ASSERT_TRUE(s.reset({0.0, 0.0, 3.0}, 0.0, {0.1, 0.0, -3.0}, 0.0, 0.6));
  for (int k = 0;; ++k) {
    const double t = 0.0 + k * 0.01;
    if (!(t <= 0.6)) break;
    EXPECT_GT(std::abs(s.at(t).yaw_rad), 2.9);  // stays near +-pi, never sweeps through 0
  }
  EXPECT_NEAR(wrap_angle(s.at(0.6).yaw_rad + 3.0), 0.0, 1e-12);
}

TEST(SwingTrajectory, HeelStrikeLowersAtConstantVelocityUntilLoaded) {
  SwingParams p;
  p.lowering_height_m = 0.02;
  p.lowering_speed_mps = 0.1;
  p.max_overtravel_m = 0.015;
  SwingTrajectory s(p);
  ASSERT_TRUE(s.reset(kLiftoff, 0.0, kTouchdown, 0.0, 0.6));
  EXPECT_NEAR(s.motion_duration_s(), 0.4, 1e-12);
  // End of the motion: above the target, moving down at the lowering speed, no acceleration.
  const SwingSample e = s.at(0.4);
  EXPECT_NEAR(e.position_m.z(), 0.02, 1e-12);
  EXPECT_NEAR(e.velocity_mps.z(), -0.1, 1e-10);
  EXPECT_NEAR(e.acceleration_mps2.z(), 0.0, 1e-9);
  EXPECT_NEAR(e.position_m.x(), 0.3, 1e-12);
  // Constant velocity down to the nominal touchdown at the end of single support...
  EXPECT_TRUE(s.at(0.5).lowering);
  EXPECT_NEAR(s.at(0.5).position_m.z(), 0.01, 1e-12);
  EXPECT_NEAR(s.at(0.5).velocity_mps.z(), -0.1, 1e-12);
  EXPECT_NEAR(s.at(0.6).position_m.z(), 0.0, 1e-12);
  // ...and beyond it while the foot is not loaded, down to the overtravel limit.
  EXPECT_NEAR(s.at(0.7).position_m.z(), -0.01, 1e-12);
  EXPECT_NEAR(s.at(1.0).position_m.z(), -0.015, 1e-12);
  EXPECT_NEAR(s.at(1.0).velocity_mps.z(), 0.0, 1e-12);
  // A single support shorter than the lowering cannot be planned.
  EXPECT_FALSE(s.reset(kLiftoff, 0.0, kTouchdown, 0.0, 0.15));
}

TEST(SwingTrajectory, RetargetMidSwingIsSmoothAndEndsAtTheNewTarget) {
  SwingTrajectory s;
  ASSERT_TRUE(s.reset(kLiftoff, 0.0, kTouchdown, 0.0, 0.6));
  const double t = 0.25;
  const SwingSample before = s.at(t);
  const Pose2 moved{0.33, -0.19, 0.1};  // step adjustment: 7 cm outward
  ASSERT_TRUE(s.retarget(moved, t));
  const SwingSample after = s.at(t);
  EXPECT_LT((after.position_m - before.position_m).norm(), 1e-12);
  EXPECT_LT((after.velocity_mps - before.velocity_mps).norm(), 1e-12);
  EXPECT_LT((after.acceleration_mps2 - before.acceleration_mps2).norm(), 1e-12);
  EXPECT_NEAR(after.yaw_rate_radps, before.yaw_rate_radps, 1e-12);
  const SwingSample end = s.at(0.6);
  EXPECT_LT((end.position_m - Eigen::Vector3d(0.33, -0.19, 0.0)).norm(), 1e-12);
  EXPECT_LT(end.velocity_mps.norm(), 1e-9);
  EXPECT_NEAR(end.yaw_rad, 0.1, 1e-12);
  // Too late to move the target smoothly.
  EXPECT_FALSE(s.retarget(kTouchdown, 0.58));
}

}  // namespace
}  // namespace stride::control
