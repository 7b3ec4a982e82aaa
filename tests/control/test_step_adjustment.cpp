// Step adjustment (ESCHER Eq. 5): the deadband, the horizontal-only offset along the DCM error,
// the sector around the stance foot and the stepping limits.
#include <gtest/gtest.h>

#include <cmath>

#include "stride/control/step_adjustment.hpp"
#include "stride/control/stepping_limits.hpp"

namespace stride::control {
namespace {

constexpr double kTol = 1e-9;

const Footstep kStanceRight{Side::kRight, {0.0, -0.1, 0.0}, {}};
const Footstep kNominalLeft{Side::kLeft, {0.2, 0.1, 0.0}, {}};

Eigen::Vector2d xy(const Footstep& f) { return translation(f.world_T_sole); }

TEST(StepAdjustment, InsideTheDeadbandTheTargetDoesNotMove) {
  const SteppingLimits limits;
  StepAdjustmentParams p;
  p.deadband_m = 0.05;
  for (int k = 0; k < 16; ++k) {
    const double a = 2.0 * 3.14159265358979 * k / 16.0;
    const Eigen::Vector3d e(0.0499 * std::cos(a), 0.0499 * std::sin(a), 0.3);  // z: ignored
    const StepAdjustmentResult r = adjust_step(e, kNominalLeft, kStanceRight, limits, p);
    EXPECT_FALSE(r.adjusted);
    EXPECT_FALSE(r.clamped);
    EXPECT_FALSE(r.infeasible);
    EXPECT_EQ(pose_distance(r.target.world_T_sole, kNominalLeft.world_T_sole), 0.0);
    EXPECT_TRUE(r.offset_m.isZero());
  }
}

TEST(StepAdjustment, OutsideTheDeadbandTheTargetMovesByTheExcessAlongTheError) {
  const SteppingLimits limits;
  StepAdjustmentParams p;
  p.deadband_m = 0.05;
  const Eigen::Vector2d eh(0.06, 0.03);
  const double excess = eh.norm() - p.deadband_m;
  for (const double ez : {0.0, 0.4, -0.7}) {  // the vertical error is dropped
    const StepAdjustmentResult r =
        adjust_step(Eigen::Vector3d(eh.x(), eh.y(), ez), kNominalLeft, kStanceRight, limits, p);
    ASSERT_TRUE(r.adjusted);
    EXPECT_FALSE(r.clamped);
    EXPECT_FALSE(r.infeasible);
    const Eigen::Vector2d expected = xy(kNominalLeft) + excess * eh.normalized();
    EXPECT_NEAR((xy(r.target) - expected).norm(), 0.0, kTol);
    EXPECT_NEAR(r.offset_m.norm(), excess, kTol);
    EXPECT_NEAR(r.target.world_T_sole.yaw_rad, kNominalLeft.world_T_sole.yaw_rad, kTol);
    EXPECT_EQ(r.target.side, Side::kLeft);
  }
  // The gain scales the excess.
  p.gain = 2.0;
  const StepAdjustmentResult r2 =
      adjust_step(Eigen::Vector3d(eh.x(), eh.y(), 0.0), kNominalLeft, kStanceRight, limits, p);
  EXPECT_NEAR((xy(r2.target) - xy(kNominalLeft) - 2.0 * excess * eh.normalized()).norm(), 0.0,
              kTol);
}

TEST(StepAdjustment, RightSwingMovesOutwardWithALateralError) {
  const SteppingLimits limits;
  StepAdjustmentParams p;
  const Footstep stance{Side::kLeft, {0.0, 0.1, 0.0}, {}};
  const Footstep nominal{Side::kRight, {0.2, -0.1, 0.0}, {}};
  const StepAdjustmentResult r =
      adjust_step(Eigen::Vector3d(0.0, -0.12, 0.0), nominal, stance, limits, p);
  ASSERT_TRUE(r.adjusted);
  EXPECT_NEAR(r.target.world_T_sole.y_m, -0.1 - (0.12 - p.deadband_m), kTol);
  EXPECT_NEAR(r.target.world_T_sole.x_m, 0.2, kTol);
}

TEST(StepAdjustment, SectorProjectionKeepsTheTargetOutsideTheBaseOfSupportAndInReach) {
  const StepAdjustmentParams p;
  const Pose2 stance{0.3, -0.2, 0.4};
  // Points all around the stance foot, near and far: the projection lies in the sector.
  for (int k = 0; k < 36; ++k) {
    for (const double rho : {0.0, 0.03, 0.1, 0.2, 0.35, 0.6, 1.5}) {
      const double a = 2.0 * 3.14159265358979 * k / 36.0;
      const Eigen::Vector2d q =
          transform_point(stance, Eigen::Vector2d(rho * std::cos(a), rho * std::sin(a)));
      const Eigen::Vector2d out = project_to_sector(q, stance, Side::kLeft, p);
      const Eigen::Vector2d rel = inverse_transform_point(stance, out);
      const double r = rel.norm();
      EXPECT_GE(r, p.min_radius_m - kTol);
      EXPECT_LE(r, p.max_radius_m + kTol);
      // Angle from the outward (+y for a left swing) axis.
      EXPECT_LE(std::abs(std::atan2(rel.x(), rel.y())), p.half_angle_rad + kTol);
    }
  }
  // Inside the sector: unchanged.
  const Eigen::Vector2d inside = transform_point(stance, Eigen::Vector2d(0.05, 0.2));
  EXPECT_NEAR((project_to_sector(inside, stance, Side::kLeft, p) - inside).norm(), 0.0, kTol);
  // Beyond the reach, along a ray in the sector: clamped to max_radius_m on the same ray.
  const Eigen::Vector2d far = transform_point(stance, Eigen::Vector2d(0.0, 0.9));
  const Eigen::Vector2d far_out = project_to_sector(far, stance, Side::kLeft, p);
  EXPECT_NEAR(
      (inverse_transform_point(stance, far_out) - Eigen::Vector2d(0.0, p.max_radius_m)).norm(), 0.0,
      kTol);
}

TEST(StepAdjustment, AnErrorTowardTheStanceFootNeverPutsTheStepOnIt) {
  const SteppingLimits limits;
  const StepAdjustmentParams p;
  const Footstep nominal{Side::kLeft, {0.0, 0.1, 0.0}, {}};
  for (const double ey : {-0.2, -0.3, -0.5, -0.8}) {
    const StepAdjustmentResult r =
        adjust_step(Eigen::Vector3d(0.0, ey, 0.0), nominal, kStanceRight, limits, p);
    ASSERT_TRUE(r.adjusted) << ey;
    EXPECT_TRUE(r.clamped) << ey;
    EXPECT_FALSE(r.infeasible);
    EXPECT_TRUE(limits.check(kStanceRight, r.target).ok) << ey;
    EXPECT_GE(limits.foot_gap_m(kStanceRight.world_T_sole, r.target.world_T_sole),
              limits.params().collision_margin_m - 1e-6);
    EXPECT_GE((xy(r.target) - xy(kStanceRight)).norm(), p.min_radius_m - kTol);
    // The sole rectangles do not overlap: the target is outside the base of support.
    EXPECT_FALSE(limits.foot_polygon(kStanceRight.world_T_sole).contains(xy(r.target)));
  }
}

TEST(StepAdjustment, AnAdjustmentBeyondTheReachIsClampedByTheSteppingLimits) {
  const SteppingLimits limits;
  const StepAdjustmentParams p;
  const StepAdjustmentResult r =
      adjust_step(Eigen::Vector3d(1.0, 0.0, 0.0), kNominalLeft, kStanceRight, limits, p);
  ASSERT_TRUE(r.adjusted);
  EXPECT_TRUE(r.clamped);
  EXPECT_FALSE(r.infeasible);
  EXPECT_TRUE(limits.check(kStanceRight, r.target).ok);
  const StepGeometry g = limits.geometry(kStanceRight, r.target);
  EXPECT_LE(g.forward_m, limits.params().max_forward_m + 1e-9);
  EXPECT_GT(g.forward_m, kNominalLeft.world_T_sole.x_m);  // moved forward, as far as allowed
  // Lateral outward, far beyond the width limit.
  const StepAdjustmentResult w =
      adjust_step(Eigen::Vector3d(0.0, 0.8, 0.0), kNominalLeft, kStanceRight, limits, p);
  ASSERT_TRUE(w.adjusted);
  EXPECT_TRUE(w.clamped);
  EXPECT_TRUE(limits.check(kStanceRight, w.target).ok);
  EXPECT_LE(limits.geometry(kStanceRight, w.target).width_m, limits.params().max_width_m + 1e-9);
}

TEST(StepAdjustment, AStepTheLimitsRejectIsRefusedAndTheNominalKept) {
  // Limits that reject every step (invalid parameters): no adjusted step is feasible.
  SteppingLimitsParams bad;
  bad.min_width_m = 0.5;  // above max_width_m
  ASSERT_NE(validate(bad)[0], '\0');
  const SteppingLimits reject_all(bad);
  const StepAdjustmentParams p;
  const StepAdjustmentResult r =
      adjust_step(Eigen::Vector3d(0.0, 0.2, 0.0), kNominalLeft, kStanceRight, reject_all, p);
  EXPECT_TRUE(r.infeasible);
  EXPECT_FALSE(r.adjusted);
  EXPECT_EQ(pose_distance(r.target.world_T_sole, kNominalLeft.world_T_sole), 0.0);
  // A non-finite error is refused too.
  const SteppingLimits limits;
  const StepAdjustmentResult n =
      adjust_step(Eigen::Vector3d(std::nan(""), 0.0, 0.0), kNominalLeft, kStanceRight, limits, p);
  EXPECT_TRUE(n.infeasible);
  EXPECT_EQ(pose_distance(n.target.world_T_sole, kNominalLeft.world_T_sole), 0.0);
}

TEST(StepAdjustment, ParametersAreValidated) {
  StepAdjustmentParams p;
  EXPECT_STREQ(validate(p), "");
  p.deadband_m = -0.01;
  EXPECT_STRNE(validate(p), "");
  p = {};
  p.max_radius_m = p.min_radius_m;
  EXPECT_STRNE(validate(p), "");
  p = {};
  p.half_angle_rad = 0.0;
  EXPECT_STRNE(validate(p), "");
}

}  // namespace
}  // namespace stride::control
