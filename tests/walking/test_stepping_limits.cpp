#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <string>

#include "stride/control/stepping_limits.hpp"

namespace stride::control {
namespace {

// Stance: the right foot somewhere turned in the world (the limits are relative to it).
const Footstep kStance{Side::kRight, {0.3, -0.2, 0.4}, {}};

// A left step at (forward, width, outward turn) in the stance sole frame.
Footstep left_step(double forward, double width, double turn_out) {
  return {Side::kLeft, compose(kStance.world_T_sole, {forward, width, turn_out}), {}};
}

TEST(SteppingLimits, DefaultsAreValidAndANominalStepIsFeasible) {
  EXPECT_STREQ(validate(SteppingLimitsParams{}), "");
  const SteppingLimits lim;
  const Feasibility f = lim.check(kStance, left_step(0.15, 0.2, 0.0));
  EXPECT_TRUE(f.ok);
  EXPECT_EQ(f.reason, StepRejection::kNone);
  const StepGeometry g = lim.geometry(kStance, left_step(0.15, 0.2, 0.1));
  EXPECT_NEAR(g.forward_m, 0.15, 1e-12);
  EXPECT_NEAR(g.width_m, 0.2, 1e-12);
  EXPECT_NEAR(g.turn_outward_rad, 0.1, 1e-12);
}

TEST(SteppingLimits, BadParametersAreRefused) {
  SteppingLimitsParams p;
  p.min_width_m = 0.10;  // narrower than a foot plus margin: parallel feet would collide
  EXPECT_STRNE(validate(p), "");
  p = {};
  p.max_width_m = p.min_width_m;
  EXPECT_STRNE(validate(p), "");
  p = {};
  p.max_forward_m = std::nan("");
  EXPECT_STRNE(validate(p), "");
  const SteppingLimits refuses(p);
  EXPECT_FALSE(refuses.check(kStance, left_step(0.1, 0.2, 0.0)).ok);
}

struct Case {
  const char* name;
  Footstep step;
  StepRejection reason;
  double value;
  double limit;
};

TEST(SteppingLimits, EachReasonTriggersWithTheViolatedQuantity) {
  const SteppingLimitsParams p;
  Footstep fast = left_step(0.1, 0.2, 0.0);
  fast.timing = StepTiming{0.1, 0.2};
  Footstep nan_step = left_step(0.1, 0.2, 0.0);
  nan_step.world_T_sole.x_m = std::nan("");
  Footstep same = left_step(0.1, 0.2, 0.0);
  same.side = Side::kRight;
  const std::array<Case, 9> cases = {{
      {"forward", left_step(0.30, 0.2, 0.0), StepRejection::kTooFarForward, 0.30, p.max_forward_m},
      {"backward", left_step(-0.20, 0.2, 0.0), StepRejection::kTooFarBackward, 0.20,
       p.max_backward_m},
      {"wide", left_step(0.0, 0.40, 0.0), StepRejection::kTooWide, 0.40, p.max_width_m},
      {"narrow", left_step(0.0, 0.12, 0.0), StepRejection::kTooNarrow, 0.12, p.min_width_m},
      {"outward", left_step(0.0, 0.25, 0.6), StepRejection::kTurnOutward, 0.6,
       p.max_turn_outward_rad},
      {"inward", left_step(0.0, 0.25, -0.3), StepRejection::kTurnInward, 0.3,
       p.max_turn_inward_rad},
      {"timing", fast, StepRejection::kBadTiming, 0.2, p.min_single_support_s},
      {"nan", nan_step, StepRejection::kNotFinite, 0.0, 0.0},
      {"same side", same, StepRejection::kSameSide, 0.0, 0.0},
  }};
  const SteppingLimits lim(p);
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const Feasibility f = lim.check(kStance, c.step);
    EXPECT_FALSE(f.ok);
    EXPECT_EQ(f.reason, c.reason);
    EXPECT_NEAR(f.value, c.value, 1e-9);
    EXPECT_NEAR(f.limit, c.limit, 1e-12);
  }
}

TEST(SteppingLimits, CrossingFeetAreRejected) {
  const SteppingLimits lim;
  // The left foot placed to the right of the right foot: negative width.
  const Feasibility f = lim.check(kStance, left_step(0.05, -0.2, 0.0));
  EXPECT_FALSE(f.ok);
  EXPECT_EQ(f.reason, StepRejection::kTooNarrow);
  EXPECT_NEAR(f.value, -0.2, 1e-9);
  // Mirror: a right step to the left of a left stance.
  const Footstep left_stance{Side::kLeft, {0.0, 0.1, 0.0}, {}};
  const Footstep right_crossing{Side::kRight, {0.1, 0.2, 0.0}, {}};
  EXPECT_EQ(lim.check(left_stance, right_crossing).reason, StepRejection::kTooNarrow);
}

TEST(SteppingLimits, TurningStepNearCollisionIsCheckedOnTheRotatedRectangles) {
  const SteppingLimits lim;
  // Width 0.15 passes the width limit (0.14) and an inward turn of 0.25 rad is allowed on its
  // own, but the turned toe comes within the 2 cm margin of the stance foot.
  const Footstep turned = left_step(0.0, 0.15, -0.25);
  const Feasibility f = lim.check(kStance, turned);
  EXPECT_FALSE(f.ok);
  EXPECT_EQ(f.reason, StepRejection::kFootCollision);
  EXPECT_LT(f.value, lim.params().collision_margin_m);
  EXPECT_NEAR(f.limit, lim.params().collision_margin_m, 1e-12);
  // The same place without the turn is clear, and so is the turn a little further out.
  EXPECT_TRUE(lim.check(kStance, left_step(0.0, 0.15, 0.0)).ok);
  EXPECT_TRUE(lim.check(kStance, left_step(0.0, 0.20, -0.25)).ok);
}

TEST(SteppingLimits, MessagesAreReadable) {
  const SteppingLimits lim;
  std::array<char, 128> buf{};
  lim.check(kStance, left_step(0.312, 0.2, 0.0)).format(buf);
  EXPECT_EQ(std::string(buf.data()), "too far forward: 0.312 m, limit 0.250 m");
  const std::array<Footstep, 2> plan = {
      left_step(0.1, 0.2, 0.0),
      Footstep{Side::kRight, compose(left_step(0.1, 0.2, 0.0).world_T_sole, {0.0, -0.1, 0.0}), {}}};
  const StanceFeet start{compose(kStance.world_T_sole, {0.0, 0.2, 0.0}), kStance.world_T_sole};
  const PlanFeasibility pf = lim.check_plan(start, plan);
  ASSERT_FALSE(pf.ok);
  pf.format(buf);
  EXPECT_EQ(std::string(buf.data()), "step 1: too narrow (feet cross): 0.100 m, limit 0.140 m");
  // Truncation is safe.
  std::array<char, 8> tiny{};
  pf.format(tiny);
  EXPECT_EQ(std::string(tiny.data()).size(), 7u);
}

TEST(SteppingLimits, PlanCheckNamesTheFirstBadStepAndUsesTheLatestStance) {
  const SteppingLimits lim;
  const StanceFeet start{{0.0, 0.1, 0.0}, {0.0, -0.1, 0.0}};
  std::array<Footstep, 4> plan = {
      Footstep{Side::kLeft, {0.2, 0.1, 0.0}, {}}, Footstep{Side::kRight, {0.4, -0.1, 0.0}, {}},
      Footstep{Side::kLeft, {0.6, 0.1, 0.0}, {}}, Footstep{Side::kRight, {0.8, -0.1, 0.0}, {}}};
  EXPECT_TRUE(lim.check_plan(start, plan).ok);
  plan[2].world_T_sole.x_m = 0.7;  // 0.3 ahead of the right foot at 0.4
  PlanFeasibility pf = lim.check_plan(start, plan);
  EXPECT_FALSE(pf.ok);
  EXPECT_EQ(pf.index, 2u);
  EXPECT_EQ(pf.step.reason, StepRejection::kTooFarForward);
  EXPECT_NEAR(pf.step.value, 0.3, 1e-12);
  // Two steps of the same foot in a row are checked against the other foot both times.
  const std::array<Footstep, 2> shuffle = {Footstep{Side::kLeft, {0.1, 0.12, 0.0}, {}},
                                           Footstep{Side::kLeft, {0.2, 0.1, 0.0}, {}}};
  pf = lim.check_plan(start, shuffle);
  EXPECT_TRUE(pf.ok);
}

TEST(SteppingLimits, ProjectionReturnsFeasibleStepsAndLeavesFeasibleOnesAlone) {
  const SteppingLimits lim;
  const Footstep ok = left_step(0.1, 0.2, 0.1);
  const Footstep same = lim.project_to_feasible(kStance, ok);
  EXPECT_EQ(pose_distance(same.world_T_sole, ok.world_T_sole), 0.0);

  // Too far forward: clamped onto the limit, nothing else moves.
  const Footstep far = lim.project_to_feasible(kStance, left_step(0.5, 0.2, 0.0));
  const StepGeometry g = lim.geometry(kStance, far);
  EXPECT_NEAR(g.forward_m, lim.params().max_forward_m, 1e-12);
  EXPECT_NEAR(g.width_m, 0.2, 1e-12);
  EXPECT_TRUE(lim.check(kStance, far).ok);

  // The turned toe near collision: pushed outward just enough, the turn kept.
  const Footstep turned = lim.project_to_feasible(kStance, left_step(0.0, 0.15, -0.25));
  const StepGeometry gt = lim.geometry(kStance, turned);
  EXPECT_TRUE(lim.check(kStance, turned).ok);
  EXPECT_NEAR(gt.turn_outward_rad, -0.25, 1e-12);
  EXPECT_GT(gt.width_m, 0.15);
  EXPECT_NEAR(lim.foot_gap_m(kStance.world_T_sole, turned.world_T_sole),
              lim.params().collision_margin_m, 1e-6);

  // Random targets around the stance foot, both sides, with too short timings.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    const Side side = i % 2 == 0 ? Side::kLeft : Side::kRight;
    const Footstep stance{opposite(side), {u(rng), u(rng), 3.0 * u(rng)}, {}};
    Footstep target{side, compose(stance.world_T_sole, {0.5 * u(rng), 0.5 * u(rng), 1.5 * u(rng)}),
                    StepTiming{0.0, 0.5 * std::abs(u(rng))}};
    const Footstep p = lim.project_to_feasible(stance, target);
    const Feasibility f = lim.check(stance, p);
    std::array<char, 128> buf{};
    f.format(buf);
    const StepGeometry g = lim.geometry(stance, target);
    EXPECT_TRUE(f.ok) << "sample " << i << ": " << buf.data() << " from " << g.forward_m << " "
                      << g.width_m << " " << g.turn_outward_rad;
  }
}

}  // namespace
}  // namespace stride::control
