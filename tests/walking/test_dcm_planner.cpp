#include <gtest/gtest.h>

#include <cmath>
#include <span>
#include <vector>

#include "stride/control/dcm_planner.hpp"

namespace stride::control {
namespace {

constexpr double kT0 = 1.0;
const StanceFeet kStart = feet_side_by_side({0.0, 0.0, 0.0}, 0.2);

// Four forward steps of 0.15 m and a closing step: the feet end side by side at x = 0.6.
std::vector<Footstep> walk() {
  return {{Side::kLeft, {0.15, 0.1, 0.0}, {}},
          {Side::kRight, {0.30, -0.1, 0.0}, {}},
          {Side::kLeft, {0.45, 0.1, 0.0}, {}},
          {Side::kRight, {0.60, -0.1, 0.0}, {}},
          {Side::kLeft, {0.60, 0.1, 0.0}, {}}};
}

DcmPlanStart standing_start() {
  DcmPlanStart s;
  s.t_s = kT0;
  s.phase = PlanPhase::kStanding;
  s.xi_m = Eigen::Vector2d::Zero();
  s.com_m = Eigen::Vector2d::Zero();
  s.feet = kStart;
  return s;
}

DcmPlanner planned(const DcmPlannerParams& p = {}) {
  DcmPlanner planner(p);
  const std::vector<Footstep> steps = walk();
  EXPECT_EQ(planner.plan(standing_start(), steps), PlanStatus::kOk);
  return planner;
}

void expect_near(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double tol) {
  EXPECT_LT((a - b).norm(), tol) << "(" << a.transpose() << ") vs (" << b.transpose() << ")";
}

TEST(DcmPlanner, OmegaFromTheComHeight) {
  DcmPlannerParams p;
  p.com_height_m = 0.5;
  p.gravity_mps2 = 9.81;
  EXPECT_NEAR(DcmPlanner(p).omega(), std::sqrt(9.81 / 0.5), 1e-12);
}

TEST(DcmPlanner, TimelineFollowsTheStepTiming) {
  const DcmPlanner planner = planned();
  const DcmPlannerParams& p = planner.params();
  ASSERT_EQ(planner.step_count(), 5u);
  const double ds = p.default_timing.double_support_s, ss = p.default_timing.single_support_s;
  EXPECT_NEAR(planner.step_window(0).liftoff_s, kT0 + p.initial_transfer_s, 1e-12);
  EXPECT_NEAR(planner.step_window(0).touchdown_s, kT0 + p.initial_transfer_s + ss, 1e-12);
  EXPECT_NEAR(planner.step_window(1).liftoff_s, planner.step_window(0).touchdown_s + ds, 1e-12);
  EXPECT_NEAR(planner.end_time_s(),
              kT0 + p.initial_transfer_s + 5 * ss + 4 * ds + p.final_transfer_s, 1e-12);
  // DS, SS for each step, then the final transfer.
  EXPECT_EQ(planner.segment_count(), 11u);
  EXPECT_EQ(planner.segment(10).kind, SegmentKind::kFinalTransfer);
  EXPECT_EQ(planner.segment(1).kind, SegmentKind::kSingleSupport);
  EXPECT_EQ(planner.segment(1).support, Side::kRight);
}

TEST(DcmPlanner, ReferenceSatisfiesTheDcmDynamics) {
  const DcmPlanner planner = planned();
  const double w = planner.omega();
  constexpr double h = 1e-5;
  for (int k = 0;; ++k) {
    const double t = kT0 + h + k * 0.0037;
    if (!(t < planner.end_time_s() + 1.0)) break;
    const DcmReference r = planner.at(t);
    // The reported derivative is the model's, exactly.
    expect_near(r.xi_dot_mps, w * (r.xi_m - r.cop_m), 1e-9);
    // And the trajectory has that derivative (central difference).
    const Eigen::Vector2d fd = (planner.at(t + h).xi_m - planner.at(t - h).xi_m) / (2 * h);
    expect_near(fd, w * (r.xi_m - r.cop_m), 1e-4);
    // CoM: x_dot = w (xi - x).
    const Eigen::Vector2d fdc = (planner.at(t + h).com_m - planner.at(t - h).com_m) / (2 * h);
    expect_near(fdc, w * (r.xi_m - r.com_m), 1e-4);
    expect_near(r.com_vel_mps, w * (r.xi_m - r.com_m), 1e-9);
  }
}

TEST(DcmPlanner, DcmAndComAreContinuousAcrossSegments) {
  const DcmPlanner planner = planned();
  for (std::size_t k = 0; k + 1 < planner.segment_count(); ++k) {
    const double t = planner.segment(k).t1_s;
    expect_near(planner.at(t - 1e-9).xi_m, planner.at(t + 1e-9).xi_m, 1e-7);
    expect_near(planner.at(t - 1e-9).com_m, planner.at(t + 1e-9).com_m, 1e-7);
    expect_near(planner.at(t - 1e-9).cop_m, planner.at(t + 1e-9).cop_m, 1e-7);
  }
}

TEST(DcmPlanner, EndsAtRestOverTheFinalCop) {
  const DcmPlanner planner = planned();
  const Eigen::Vector2d final_cop(0.6, 0.0);  // between the final feet (no inward shift)
  expect_near(planner.final_cop_m(), final_cop, 1e-12);
  const DcmReference end = planner.at(planner.end_time_s());
  expect_near(end.xi_m, final_cop, 1e-12);
  expect_near(end.cop_m, final_cop, 1e-12);
  EXPECT_LT(end.xi_dot_mps.norm(), 1e-9);
  // The CoM converges to it.
  const DcmReference later = planner.at(planner.end_time_s() + 5.0);
  expect_near(later.com_m, final_cop, 1e-6);
  EXPECT_LT(later.com_vel_mps.norm(), 1e-5);
}

TEST(DcmPlanner, ComConvergesFromAnOffsetStart) {
  DcmPlanner planner;
  DcmPlanStart s = standing_start();
  s.com_m = {0.03, -0.02};  // CoM away from the DCM: it must still settle
  const std::vector<Footstep> steps = walk();
  ASSERT_EQ(planner.plan(s, steps), PlanStatus::kOk);
  expect_near(planner.at(kT0).com_m, s.com_m, 1e-12);
  expect_near(planner.at(planner.end_time_s() + 5.0).com_m, planner.final_cop_m(), 1e-6);
}

TEST(DcmPlanner, LipmZmpOfThePlannedComIsThePlannedCop) {
  const DcmPlanner planner = planned();
  const double w2 = planner.omega() * planner.omega();
  constexpr double h = 1e-4;
  for (int k = 0;; ++k) {
    const double t = kT0 + h + k * 0.0041;
    if (!(t < planner.end_time_s() + 0.5)) break;
    const DcmReference r = planner.at(t);
    // HRP-2 papers Eq. 3: z = c - c_ddot / omega^2, with c_ddot by finite differences.
    const Eigen::Vector2d acc =
        (planner.at(t + h).com_m - 2.0 * r.com_m + planner.at(t - h).com_m) / (h * h);
    expect_near(r.com_m - acc / w2, r.cop_m, 1e-5);
    expect_near(r.com_m - r.com_acc_mps2 / w2, r.cop_m, 1e-9);
  }
}

TEST(DcmPlanner, CopIsShiftedTwoCentimetresInsideEachSupportFoot) {
  const DcmPlanner planner = planned();
  // Step 0 swings the left foot: support on the right sole at (0, -0.1): inside is +y.
  const double mid0 = 0.5 * (planner.step_window(0).liftoff_s + planner.step_window(0).touchdown_s);
  expect_near(planner.at(mid0).cop_m, {0.0, -0.08}, 1e-12);
  // Step 1 swings the right foot: support on the left sole at (0.15, 0.1): inside is -y.
  const double mid1 = 0.5 * (planner.step_window(1).liftoff_s + planner.step_window(1).touchdown_s);
  expect_near(planner.at(mid1).cop_m, {0.15, 0.08}, 1e-12);
  // Without the shift the CoP passes through the sole centres.
  DcmPlannerParams p;
  p.cop_inward_shift_m = 0.0;
  const DcmPlanner centred = planned(p);
  expect_near(centred.at(mid0).cop_m, {0.0, -0.1}, 1e-12);
  expect_near(centred.at(mid1).cop_m, {0.15, 0.1}, 1e-12);
  // The shift follows the foot's yaw: a right sole turned by 90 degrees has its inside at -x.
  expect_near(planner.cop_waypoint(Side::kRight, {1.0, 1.0, 1.5707963267948966}), {0.98, 1.0},
              1e-12);
}

TEST(DcmPlanner, HeelToToeRollsTheCopAlongTheSole) {
  DcmPlannerParams p;
  p.heel_to_toe = true;
  const DcmPlanner planner = planned(p);
  const StepWindow w1 = planner.step_window(1);
  EXPECT_NEAR(planner.at(w1.liftoff_s).cop_m.x(), 0.15 + p.heel_offset_m, 1e-9);
  EXPECT_NEAR(planner.at(w1.touchdown_s - 1e-9).cop_m.x(), 0.15 + p.toe_offset_m, 1e-6);
}

TEST(DcmPlanner, ReplanFromTheReferenceIsSeamless) {
  const DcmPlanner a = planned();
  const std::vector<Footstep> steps = walk();
  const StepWindow w1 = a.step_window(1);
  const double t_r = w1.liftoff_s + 0.3;  // mid swing of step 1
  const DcmReference ref = a.at(t_r);
  DcmPlanStart s;
  s.t_s = t_r;
  s.phase = PlanPhase::kSingleSupport;
  s.remaining_s = w1.touchdown_s - t_r;
  s.xi_m = ref.xi_m;
  s.com_m = ref.com_m;
  s.feet = {steps[0].world_T_sole, kStart.right};  // the right foot lifted off from its start
  const std::span<const Footstep> rest(steps.data() + 1, steps.size() - 1);

  DcmPlanner b;
  ASSERT_EQ(b.plan(s, rest), PlanStatus::kOk);
  EXPECT_LT(b.first_cop_offset_m(), 1e-6);  // same future: the same CoP, not even a CoP jump
  for (int k = 0;; ++k) {
    const double t = t_r + k * 0.01;
    if (!(t < a.end_time_s() + 1.0)) break;
    expect_near(b.at(t).xi_m, a.at(t).xi_m, 1e-9);
    expect_near(b.at(t).com_m, a.at(t).com_m, 1e-9);
    expect_near(b.at(t).cop_m, a.at(t).cop_m, 1e-8);
  }

  // The queue changes (a future step moves): DCM and CoM stay continuous at the replan time.
  std::vector<Footstep> changed(rest.begin(), rest.end());
  changed[2].world_T_sole.x_m += 0.05;
  changed[2].world_T_sole.y_m -= 0.02;
  changed[3].world_T_sole.x_m += 0.05;
  DcmPlanner c;
  ASSERT_EQ(c.plan(s, changed), PlanStatus::kOk);
  expect_near(c.at(t_r).xi_m, ref.xi_m, 1e-12);
  expect_near(c.at(t_r).com_m, ref.com_m, 1e-12);
  expect_near(c.at(t_r).com_vel_mps, ref.com_vel_mps, 1e-12);
  expect_near(c.at(t_r + 1e-4).xi_m, ref.xi_m, 1e-4 * 1.0);  // |xi_dot| < 1 m/s: no jump
  expect_near(c.at(t_r + 1e-4).com_m, ref.com_m, 1e-4 * 1.0);
  expect_near(c.at(c.end_time_s()).xi_m, c.final_cop_m(), 1e-12);
  EXPECT_NEAR(c.final_cop_m().x(), 0.65, 1e-12);
}

TEST(DcmPlanner, ReplanFromAPerturbedStateIsContinuousAndStillComesToRest) {
  const DcmPlanner a = planned();
  const std::vector<Footstep> steps = walk();
  const StepWindow w1 = a.step_window(1);
  const double t_r = w1.liftoff_s + 0.2;
  const DcmReference ref = a.at(t_r);
  DcmPlanStart s;
  s.t_s = t_r;
  s.phase = PlanPhase::kSingleSupport;
  s.remaining_s = w1.touchdown_s - t_r;
  s.xi_m = ref.xi_m + Eigen::Vector2d(0.01, -0.015);  // pushed
  s.com_m = ref.com_m + Eigen::Vector2d(0.004, -0.003);
  s.feet = {steps[0].world_T_sole, kStart.right};
  const std::span<const Footstep> rest(steps.data() + 1, steps.size() - 1);
  DcmPlanner b;
  ASSERT_EQ(b.plan(s, rest), PlanStatus::kOk);
  // No jump at the replan time: the new reference starts where the robot is.
  expect_near(b.at(t_r).xi_m, s.xi_m, 1e-12);
  expect_near(b.at(t_r).com_m, s.com_m, 1e-12);
  const double w = b.omega();
  constexpr double h = 1e-5;
  for (int k = 0;; ++k) {
    const double t = t_r + h + k * 0.0029;
    if (!(t < b.end_time_s() + 1.0)) break;
    const DcmReference r = b.at(t);
    const Eigen::Vector2d fd = (b.at(t + h).xi_m - b.at(t - h).xi_m) / (2 * h);
    expect_near(fd, w * (r.xi_m - r.cop_m), 1e-4);
  }
  expect_near(b.at(t_r + 1e-4).xi_m, s.xi_m, 2e-4);
  // The correction is a CoP offset in the rest of this swing: reported, and in the push direction.
  EXPECT_GT(b.first_cop_offset_m(), 0.01);
  EXPECT_GT(b.at(t_r).cop_m.x(), a.at(t_r).cop_m.x());
  EXPECT_LT(b.at(t_r).cop_m.y(), a.at(t_r).cop_m.y());
  // From the next double support on, the nominal plan again.
  expect_near(b.at(w1.touchdown_s + 0.05).cop_m, a.at(w1.touchdown_s + 0.05).cop_m, 1e-9);
  expect_near(b.at(b.end_time_s()).xi_m, a.final_cop_m(), 1e-12);
}

TEST(DcmPlanner, ReplanAtTouchdownContinuesThePlan) {
  const DcmPlanner a = planned();
  const std::vector<Footstep> steps = walk();
  const double t_td = a.step_window(1).touchdown_s;
  const DcmReference ref = a.at(t_td);
  DcmPlanStart s;
  s.t_s = t_td;
  s.phase = PlanPhase::kDoubleSupport;  // remaining < 0: the next step's double support
  s.xi_m = ref.xi_m;
  s.com_m = ref.com_m;
  s.feet = {steps[0].world_T_sole, steps[1].world_T_sole};
  DcmPlanner b;
  ASSERT_EQ(b.plan(s, std::span<const Footstep>(steps.data() + 2, 3)), PlanStatus::kOk);
  EXPECT_LT(b.first_cop_offset_m(), 1e-9);
  EXPECT_NEAR(b.step_window(0).liftoff_s, a.step_window(2).liftoff_s, 1e-12);
  for (int k = 0;; ++k) {
    const double t = t_td + k * 0.01;
    if (!(t < a.end_time_s() + 1.0)) break;
    expect_near(b.at(t).xi_m, a.at(t).xi_m, 1e-9);
    expect_near(b.at(t).cop_m, a.at(t).cop_m, 1e-8);
  }
}

TEST(DcmPlanner, StandingWithoutStepsSettlesBetweenTheFeet) {
  DcmPlanner planner;
  DcmPlanStart s = standing_start();
  s.xi_m = {0.02, 0.01};
  s.com_m = {0.01, 0.0};
  ASSERT_EQ(planner.plan(s, {}), PlanStatus::kOk);
  EXPECT_EQ(planner.segment_count(), 1u);
  expect_near(planner.at(kT0).xi_m, s.xi_m, 1e-12);
  expect_near(planner.at(planner.end_time_s()).xi_m, Eigen::Vector2d::Zero(), 1e-12);
  expect_near(planner.at(planner.end_time_s() + 5.0).com_m, Eigen::Vector2d::Zero(), 1e-6);
}

TEST(DcmPlanner, BadInputKeepsThePreviousPlan) {
  DcmPlanner planner = planned();
  const DcmReference before = planner.at(2.0);
  std::vector<Footstep> many(DcmPlanner::kMaxSteps + 1, Footstep{});
  EXPECT_EQ(planner.plan(standing_start(), many), PlanStatus::kTooManySteps);
  DcmPlanStart s = standing_start();
  s.xi_m.x() = std::nan("");
  EXPECT_EQ(planner.plan(s, walk()), PlanStatus::kBadInput);
  s = standing_start();
  s.phase = PlanPhase::kSingleSupport;
  EXPECT_EQ(planner.plan(s, {}), PlanStatus::kBadInput);
  expect_near(planner.at(2.0).xi_m, before.xi_m, 1e-15);
}

}  // namespace
}  // namespace stride::control
