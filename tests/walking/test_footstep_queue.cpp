#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "stride/control/footstep_queue.hpp"

namespace stride::control {
namespace {

constexpr double kWidth = 0.20;
const StanceFeet kStart = feet_side_by_side({0.0, 0.0, 0.0}, kWidth);

FootstepQueue make_queue(const StanceFeet& start = kStart) {
  return FootstepQueue(SteppingLimits{}, GaitParams{}, start);
}

std::vector<Footstep> copy(const FootstepQueue& q) { return {q.steps().begin(), q.steps().end()}; }

bool same(const std::vector<Footstep>& a, const FootstepQueue& q) {
  if (a.size() != q.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].side != q[i].side || pose_distance(a[i].world_T_sole, q[i].world_T_sole) != 0.0) {
      return false;
    }
  }
  return true;
}

// The feet after the plan are side by side about the goal within 1 mm, and every step is feasible.
void expect_reaches(const FootstepQueue& q, const Pose2& goal) {
  EXPECT_TRUE(q.limits().check_plan(q.start(), q.steps()).ok);
  const StanceFeet want = feet_side_by_side(goal, kWidth);
  const StanceFeet got = q.final_feet();
  EXPECT_LT(pose_distance(got.left, want.left), 1e-3);
  EXPECT_LT(pose_distance(got.right, want.right), 1e-3);
  EXPECT_LT(pose_distance(midpoint(got), goal), 1e-3);
}

std::vector<Footstep> forward_plan(int n, double stride) {
  std::vector<Footstep> steps;
  for (int i = 1; i <= n; ++i) {
    const Side s = i % 2 == 1 ? Side::kLeft : Side::kRight;
    steps.push_back({s, {stride * i, outward_sign(s) * 0.5 * kWidth, 0.0}, {}});
  }
  return steps;
}

TEST(FootstepQueue, AcceptsAFeasiblePlan) {
  FootstepQueue q = make_queue();
  const std::vector<Footstep> plan = forward_plan(6, 0.15);
  const QueueResult r = q.replace(plan);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.steps, 6u);
  EXPECT_TRUE(same(plan, q));
}

TEST(FootstepQueue, RejectedPlanSaysWhichStepAndWhyAndChangesNothing) {
  FootstepQueue q = make_queue();
  ASSERT_TRUE(q.replace(forward_plan(4, 0.1)).ok());
  const std::vector<Footstep> before = copy(q);
  std::vector<Footstep> bad = forward_plan(6, 0.15);
  bad[3].world_T_sole.y_m = 0.05;  // right foot, crossing under the left one
  const QueueResult r = q.replace(bad);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.status, QueueStatus::kInfeasibleStep);
  EXPECT_EQ(r.index, 3u);
  EXPECT_EQ(r.step.reason, StepRejection::kTooNarrow);
  EXPECT_TRUE(same(before, q));
  std::array<char, 128> buf{};
  r.format(buf);
  EXPECT_EQ(std::string(buf.data()), "step 3: too narrow (feet cross): 0.050 m, limit 0.140 m");

  // Appending: the index is the index in the queue.
  std::vector<Footstep> more = {{Side::kLeft, {0.9, 0.1, 0.0}, {}}};
  const QueueResult a = q.append(more);
  EXPECT_EQ(a.status, QueueStatus::kInfeasibleStep);
  EXPECT_EQ(a.index, 4u);
  EXPECT_TRUE(same(before, q));

  // Over capacity.
  const std::vector<Footstep> many = forward_plan(65, 0.01);
  EXPECT_EQ(q.replace(many).status, QueueStatus::kTooManySteps);
  EXPECT_TRUE(same(before, q));
}

TEST(FootstepQueue, ReplaceKeepsTheStepInProgress) {
  FootstepQueue q = make_queue();
  ASSERT_TRUE(q.replace(forward_plan(4, 0.15)).ok());
  const Footstep front = q.front();
  const std::vector<Footstep> tail = {{Side::kRight, {0.15, -0.1, 0.0}, {}}};
  ASSERT_TRUE(q.replace(tail, 1).ok());
  EXPECT_EQ(q.size(), 2u);
  EXPECT_EQ(pose_distance(q.front().world_T_sole, front.world_T_sole), 0.0);
  EXPECT_EQ(q.replace(tail, 5).status, QueueStatus::kBadCommand);
}

TEST(FootstepQueue, VelocityCommandWalksWithinTheLimitsAndStopsSideBySide) {
  const std::array<VelocityCommand, 6> commands = {
      {{0.3, 0.0, 0.0, 4.0},
       {-0.2, 0.0, 0.0, 2.0},
       {0.0, 0.15, 0.0, 3.0},
       {0.0, -0.15, 0.0, 3.0},
       {0.2, 0.05, 0.4, 5.0},
       {5.0, 5.0, 5.0, 3.0}}};  // far beyond the limits
  for (const VelocityCommand& c : commands) {
    SCOPED_TRACE(testing::Message() << c.vx_mps << " " << c.vy_mps << " " << c.wz_radps);
    FootstepQueue q = make_queue();
    const QueueResult r = q.plan_velocity(c);
    ASSERT_TRUE(r.ok()) << to_string(r.status);
    EXPECT_TRUE(q.limits().check_plan(q.start(), q.steps()).ok);
    const double period = 0.8;
    EXPECT_GE(q.size(), static_cast<std::size_t>(std::ceil(c.duration_s / period)));
    const StanceFeet end = q.final_feet();
    const Pose2 rel = relative(end.right, end.left);
    EXPECT_NEAR(rel.x_m, 0.0, 1e-9);
    EXPECT_NEAR(rel.y_m, kWidth, 1e-9);
    EXPECT_NEAR(rel.yaw_rad, 0.0, 1e-9);
  }
  // Forward at 0.3 m/s for 4 s: 5 steps of 0.24 m planned, clamped to 0.9 * 0.25 = 0.225 m each.
  FootstepQueue q = make_queue();
  ASSERT_TRUE(q.plan_velocity({0.3, 0.0, 0.0, 4.0}).ok());
  EXPECT_NEAR(midpoint(q.final_feet()).x_m, 5 * 0.225, 1e-9);
  // Leading with the foot on the side of the motion.
  ASSERT_TRUE(q.plan_velocity({0.0, -0.1, 0.0, 1.0}).ok());
  EXPECT_EQ(q.front().side, Side::kRight);
  // Nothing to do.
  ASSERT_TRUE(q.plan_velocity({0.0, 0.0, 0.0, 2.0}).ok());
  EXPECT_EQ(q.size(), 0u);
  EXPECT_EQ(q.plan_velocity({0.1, 0.0, 0.0, -1.0}).status, QueueStatus::kBadCommand);
}

TEST(FootstepQueue, GoalTurnWalkTurnReachesTheGoal) {
  const std::array<Pose2, 5> goals = {{{1.0, 0.5, std::numbers::pi / 2},
                                       {2.0, 0.0, 0.0},
                                       {-0.5, 0.3, std::numbers::pi},
                                       {0.0, -1.2, -1.0},
                                       {0.6, 0.6, -2.5}}};
  for (const Pose2& g : goals) {
    SCOPED_TRACE(testing::Message() << g.x_m << " " << g.y_m << " " << g.yaw_rad);
    FootstepQueue q = make_queue();
    const QueueResult r = q.plan_goal(g, GoalPath::kTurnWalkTurn);
    ASSERT_TRUE(r.ok()) << to_string(r.status);
    expect_reaches(q, g);
  }
}

TEST(FootstepQueue, GoalDirectReachesTheGoal) {
  const std::array<Pose2, 4> goals = {
      {{0.2, -0.15, -0.4}, {0.0, 0.0, 1.2}, {-0.3, 0.2, 0.3}, {0.5, 0.4, 0.0}}};
  for (const Pose2& g : goals) {
    SCOPED_TRACE(testing::Message() << g.x_m << " " << g.y_m << " " << g.yaw_rad);
    FootstepQueue q = make_queue();
    const QueueResult r = q.plan_goal(g, GoalPath::kDirect);
    std::array<char, 128> buf{};
    r.format(buf);
    ASSERT_TRUE(r.ok()) << buf.data();
    expect_reaches(q, g);
  }
}

TEST(FootstepQueue, RandomGoalsFromRandomStancesAreReachedFeasibly) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Pose2 mid{u(rng), u(rng), 3.0 * u(rng)};
    // Start from a feasible but not nominal stance (one foot ahead, turned a little).
    StanceFeet start = feet_side_by_side(mid, kWidth);
    start.left = compose(start.left, {0.05 * u(rng), 0.03 * u(rng), 0.1 * u(rng)});
    const Pose2 goal{mid.x_m + 1.5 * u(rng), mid.y_m + 1.5 * u(rng), 3.1 * u(rng)};
    const GoalPath path = i % 2 == 0 ? GoalPath::kTurnWalkTurn : GoalPath::kDirect;
    FootstepQueue q = make_queue(start);
    const QueueResult r = q.plan_goal(goal, path);
    std::array<char, 128> buf{};
    r.format(buf);
    ASSERT_TRUE(r.ok()) << "sample " << i << ": " << buf.data();
    expect_reaches(q, goal);
  }
}

// Sides alternate from `first`, every step is feasible from the queue's start.
void expect_alternates_from(const FootstepQueue& q, Side first) {
  ASSERT_GT(q.size(), 0u);
  EXPECT_TRUE(q.limits().check_plan(q.start(), q.steps()).ok);
  for (std::size_t i = 0; i < q.size(); ++i) {
    EXPECT_EQ(q[i].side, i % 2 == 0 ? first : opposite(first)) << "step " << i;
  }
}

// A lead foot (the one a double support is already shifting the weight for) starts the plan,
// whichever side the motion would lead with; the plan still goes where it was asked.
TEST(FootstepQueue, ALeadFootStartsTheVelocityAndGoalPlans) {
  const std::array<VelocityCommand, 4> commands = {
      {{0.1, 0.0, 0.0, 2.0}, {0.0, 0.1, 0.0, 2.0}, {0.0, -0.1, 0.3, 3.0}, {-0.1, 0.05, -0.4, 2.5}}};
  const std::array<Pose2, 4> goals = {
      {{0.6, 0.0, 0.0}, {0.3, -0.4, -1.0}, {0.0, 0.0, 1.2}, {-0.3, 0.2, 0.3}}};
  for (const Side lead : {Side::kLeft, Side::kRight}) {
    for (const VelocityCommand& c : commands) {
      SCOPED_TRACE(testing::Message() << "lead " << static_cast<int>(lead) << " velocity "
                                      << c.vx_mps << " " << c.vy_mps << " " << c.wz_radps);
      FootstepQueue q = make_queue();
      ASSERT_TRUE(q.plan_velocity(c).ok());
      const Pose2 free_end = midpoint(q.final_feet());
      FootstepQueue led = make_queue();
      ASSERT_TRUE(led.plan_velocity(c, 0, lead).ok());
      expect_alternates_from(led, lead);
      const StanceFeet end = led.final_feet();
      EXPECT_NEAR(relative(end.right, end.left).y_m, kWidth, 1e-9);  // side by side at the end
      // Within one step's worth of the unconstrained plan's end.
      EXPECT_LT(std::hypot(midpoint(end).x_m - free_end.x_m, midpoint(end).y_m - free_end.y_m),
                0.25);
    }
    for (const Pose2& g : goals) {
      for (const GoalPath path : {GoalPath::kTurnWalkTurn, GoalPath::kDirect}) {
        SCOPED_TRACE(testing::Message() << "lead " << static_cast<int>(lead) << " goal " << g.x_m
                                        << " " << g.y_m << " " << g.yaw_rad);
        FootstepQueue q = make_queue();
        ASSERT_TRUE(q.plan_goal(g, path, 0, lead).ok());
        expect_alternates_from(q, lead);
        expect_reaches(q, g);
      }
    }
  }
  // Without one, the foot on the side of the motion leads, as before.
  FootstepQueue q = make_queue();
  ASSERT_TRUE(q.plan_velocity({0.0, -0.1, 0.0, 1.0}).ok());
  EXPECT_EQ(q.front().side, Side::kRight);
}

TEST(FootstepQueue, GoalTooFarForTheQueueIsRefusedWithoutChange) {
  FootstepQueue q = make_queue();
  ASSERT_TRUE(q.replace(forward_plan(2, 0.1)).ok());
  const std::vector<Footstep> before = copy(q);
  EXPECT_EQ(q.plan_goal({20.0, 0.0, 0.0}).status, QueueStatus::kTooManySteps);
  EXPECT_EQ(q.plan_goal({std::nan(""), 0.0, 0.0}).status, QueueStatus::kBadCommand);
  EXPECT_TRUE(same(before, q));
}

TEST(FootstepQueue, PopMovesTheStartAndTakesTheLandedPose) {
  FootstepQueue q = make_queue();
  ASSERT_TRUE(q.replace(forward_plan(3, 0.15)).ok());
  const Footstep first = q.front();
  ASSERT_TRUE(q.pop());
  EXPECT_EQ(q.size(), 2u);
  EXPECT_EQ(pose_distance(q.start().left, first.world_T_sole), 0.0);
  const Pose2 landed{0.31, -0.11, 0.01};
  ASSERT_TRUE(q.pop(&landed));
  EXPECT_EQ(pose_distance(q.start().right, landed), 0.0);
  ASSERT_TRUE(q.pop());
  EXPECT_FALSE(q.pop());
}

TEST(FootstepQueue, TransformPendingAppliesTheCorrectionOrRefusesIt) {
  FootstepQueue q = make_queue();
  ASSERT_TRUE(q.replace(forward_plan(6, 0.15)).ok());
  const std::vector<Footstep> before = copy(q);
  const Pose2 dx{0.02, -0.01, 0.03};
  ASSERT_TRUE(q.transform_pending(dx, 1).ok());
  EXPECT_EQ(pose_distance(q[0].world_T_sole, before[0].world_T_sole), 0.0);
  for (std::size_t i = 1; i < q.size(); ++i) {
    EXPECT_LT(pose_distance(q[i].world_T_sole, compose(dx, before[i].world_T_sole)), 1e-12);
  }
  const std::vector<Footstep> corrected = copy(q);
  // A correction that would cross the feet relative to the start is refused, nothing changes.
  const QueueResult r = q.transform_pending({0.0, -0.3, 0.0}, 0);
  EXPECT_EQ(r.status, QueueStatus::kInfeasibleStep);
  EXPECT_EQ(r.index, 0u);
  EXPECT_TRUE(same(corrected, q));
}

TEST(FootstepQueue, MoveStepChecksItsStanceAndTheStepStandingOnIt) {
  FootstepQueue q = make_queue();
  ASSERT_TRUE(q.replace(forward_plan(4, 0.15)).ok());
  // Step adjustment: the swing target moves outward 5 cm.
  ASSERT_TRUE(q.move_step(0, {0.15, 0.15, 0.0}).ok());
  EXPECT_NEAR(q.front().world_T_sole.y_m, 0.15, 1e-12);
  const std::vector<Footstep> before = copy(q);
  // 0.40 ahead of its stance (the right foot at x = 0): out of reach.
  QueueResult r = q.move_step(0, {0.40, 0.1, 0.0});
  EXPECT_EQ(r.status, QueueStatus::kInfeasibleStep);
  EXPECT_EQ(r.index, 0u);
  EXPECT_EQ(r.step.reason, StepRejection::kTooFarForward);
  // Step 1 moved so far back that step 2 (left, standing on it) is out of reach.
  r = q.move_step(1, {0.05, -0.1, 0.0});
  EXPECT_EQ(r.status, QueueStatus::kInfeasibleStep);
  EXPECT_EQ(r.index, 2u);
  EXPECT_TRUE(same(before, q));
  EXPECT_EQ(q.move_step(9, {0.0, 0.0, 0.0}).status, QueueStatus::kBadCommand);
}

TEST(FootstepQueue, SetStartReportsWhetherThePlanStillFits) {
  FootstepQueue q = make_queue();
  ASSERT_TRUE(q.replace(forward_plan(2, 0.2)).ok());
  StanceFeet slipped = kStart;
  slipped.right.x_m = -0.1;  // the first left step at 0.2 is now 0.3 ahead of the right foot
  const QueueResult r = q.set_start(slipped);
  EXPECT_EQ(r.status, QueueStatus::kInfeasibleStep);
  EXPECT_EQ(r.index, 0u);
  EXPECT_EQ(q.size(), 2u);
  EXPECT_EQ(pose_distance(q.start().right, slipped.right), 0.0);
}

}  // namespace
}  // namespace stride::control
