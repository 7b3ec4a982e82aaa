// COMAN's balance recovery by stepping (Moro et al., Sec. III and IV): the disturbance vector and
// the S1/S2 state machine (A1), and the choice among one or two steps (A2) with the paper's
// numbers: the topology change at delta = l_max - l_min for a lateral push, a single step for a
// frontal push, the four regions of the decision map (Fig. 3); and, with this robot's stepping
// limits, no proposed step outside the feasible region.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "stride/control/disturbance_monitor.hpp"
#include "stride/control/stepping_strategy.hpp"

namespace stride::control {
namespace {

// COMAN's numbers (Sec. IV).
SteppingStrategyParams coman(double delta_m) {
  SteppingStrategyParams p;
  p.delta_m = delta_m;
  return p;
}

// Feet side by side, width_m apart, about the origin.
StanceFeet stance(double width_m) { return feet_side_by_side({0.0, 0.0, 0.0}, width_m); }

// ---- A1: disturbance vector and the state machine ----

TEST(DisturbanceMonitor, VectorIsOffsetPlusKTimesRate) {
  const Eigen::Vector2d d = disturbance_vector({0.004, -0.002}, {0.05, 0.01}, 0.13);
  EXPECT_NEAR(d.x(), 0.004 + 0.13 * 0.05, 1e-15);
  EXPECT_NEAR(d.y(), -0.002 + 0.13 * 0.01, 1e-15);
}

TEST(DisturbanceMonitor, TriggersAboveDmaxOnlyInS1AndWaitsTwaitAfterTheSteps) {
  DisturbanceParams p;
  p.enabled = true;  // K 0.13 s, d_max 0.01 m, t_wait 0.15 s
  DisturbanceMonitor m(p);
  DisturbanceInput in;
  // |d| = 0.006 + 0.13 * 0.03 = 0.0099: below d_max.
  in.delta_com_m = {0.006, 0.0};
  in.delta_com_rate_mps = {0.03, 0.0};
  EXPECT_FALSE(m.update(in).trigger);
  // The rate alone takes it over: 0.006 + 0.13 * 0.032 = 0.01016.
  in.delta_com_rate_mps = {0.032, 0.0};
  in.t_s = 1.0;
  DisturbanceOutput o = m.update(in);
  EXPECT_TRUE(o.trigger);
  EXPECT_NEAR(o.d_m.x(), 0.01016, 1e-12);
  m.begin_stepping(1.0, 0.7);
  // S2: no trigger while the steps go on, however large d is.
  in.delta_com_m = {0.05, 0.0};
  in.steps_done = false;
  for (double t = 1.002; t < 1.9; t += 0.002) {
    in.t_s = t;
    o = m.update(in);
    EXPECT_FALSE(o.trigger) << t;
    EXPECT_EQ(o.state, BalanceState::kStepping);
  }
  // Done at 1.9 s (later than planned: t_end = 1.9), then t_wait = 0.15 s.
  in.steps_done = true;
  in.t_s = 1.9;
  EXPECT_EQ(m.update(in).state, BalanceState::kWaiting);
  in.t_s = 2.04;
  EXPECT_FALSE(m.update(in).trigger);
  in.t_s = 2.051;
  o = m.update(in);
  EXPECT_EQ(o.state, BalanceState::kStanding);
  EXPECT_TRUE(o.trigger);
  EXPECT_EQ(m.triggers(), 1u);
}

TEST(DisturbanceMonitor, S2LastsThePlannedDurationEvenIfTheStepsEndEarlier) {
  DisturbanceParams p;
  p.enabled = true;
  DisturbanceMonitor m(p);
  m.begin_stepping(0.0, 1.0);
  DisturbanceInput in;
  in.delta_com_m = {0.05, 0.0};
  in.steps_done = true;
  in.t_s = 0.5;
  EXPECT_EQ(m.update(in).state, BalanceState::kStepping);
  in.t_s = 1.0;
  EXPECT_EQ(m.update(in).state, BalanceState::kWaiting);
  in.t_s = 1.149;
  EXPECT_FALSE(m.update(in).trigger);
  in.t_s = 1.151;
  EXPECT_TRUE(m.update(in).trigger);
}

TEST(DisturbanceMonitor, DisabledOrWalkingNeverTriggers) {
  DisturbanceMonitor off{DisturbanceParams{}};
  DisturbanceInput in;
  in.delta_com_m = {0.05, 0.05};
  EXPECT_FALSE(off.update(in).trigger);
  DisturbanceParams p;
  p.enabled = true;
  DisturbanceMonitor on(p);
  in.standing = false;
  EXPECT_FALSE(on.update(in).trigger);
}

// ---- A2: the stepping strategy with COMAN's numbers ----

// Sec. IV, Fig. 2 right: feet l_max apart, a lateral push to the left (toward the outside of the
// left foot, which cannot step further out). Two steps (right foot in first) are chosen exactly
// when delta < l_max - l_min = 0.105 m.
TEST(SteppingStrategy,
     LateralPushWithFeetLmaxApartTakesTwoStepsExactlyWhenDeltaBelowLmaxMinusLmin) {
  const SteppingStrategyParams base = coman(0.10);
  const double gap = base.l_max_m - base.l_min_m;
  const StanceFeet feet = stance(base.l_max_m);
  int two = 0, one = 0;
  for (double dy : {0.011, 0.02, 0.05}) {  // lambda d >= l_max - l_min in every case
    for (double delta = 0.0; delta <= 0.2001; delta += 0.0025) {
      if (std::abs(delta - gap) < 1e-6) continue;
      const SteppingDecision d = decide_steps(feet, {0.0, dy}, nullptr, coman(delta));
      if (delta < gap) {
        EXPECT_EQ(d.action, SteppingAction::kRightLeft) << "delta " << delta << " dy " << dy;
        ++two;
      } else {
        EXPECT_EQ(step_count(d.action), 1) << "delta " << delta << " dy " << dy;
        ++one;
      }
      // The paper's distances: one step lambda d, two steps lambda d - (l_max - l_min).
      const double ld = base.lambda * dy;
      EXPECT_NEAR(d.candidates[static_cast<int>(SteppingAction::kLeft)].distance_m, ld, 1e-9);
      EXPECT_NEAR(d.candidates[static_cast<int>(SteppingAction::kRightLeft)].distance_m, ld - gap,
                  1e-6);
    }
  }
  EXPECT_GT(two, 0);
  EXPECT_GT(one, 0);
  // Both sides: a push to the right, left foot first.
  EXPECT_EQ(decide_steps(feet, {0.0, -0.02}, nullptr, coman(0.10)).action,
            SteppingAction::kLeftRight);
}

// The paper's single step geometry: after it the feet are l_max apart; in a pair, l_min then
// l_max; the durations are 0.7 s and 1.0 s.
TEST(SteppingStrategy, StepDistancesAndDurations) {
  const SteppingStrategyParams p = coman(0.10);
  const StanceFeet feet = stance(0.2);
  for (double a = 0.0; a < 6.28; a += 0.3) {
    const SteppingDecision d =
        decide_steps(feet, {0.02 * std::cos(a), 0.02 * std::sin(a)}, nullptr, p);
    const SteppingCandidate& c1 = d.candidates[0];
    EXPECT_NEAR((translation(c1.steps[0].world_T_sole) - translation(feet.right)).norm(), p.l_max_m,
                1e-12);
    const SteppingCandidate& c4 = d.candidates[3];
    EXPECT_NEAR((translation(c4.steps[0].world_T_sole) - translation(feet.left)).norm(), p.l_min_m,
                1e-12);
    EXPECT_NEAR(
        (translation(c4.steps[1].world_T_sole) - translation(c4.steps[0].world_T_sole)).norm(),
        p.l_max_m, 1e-12);
    const SteppingCandidate& ch = d.chosen();
    double total = 0.0;
    for (int k = 0; k < d.count(); ++k) {
      total += ch.steps[k].timing->double_support_s + ch.steps[k].timing->single_support_s;
    }
    EXPECT_NEAR(total, d.count() == 1 ? 0.7 : 1.0, 1e-12);
    EXPECT_NEAR(d.duration_s, total, 1e-12);
  }
}

// Sec. VI, Fig. 7 right: a frontal push gives a single step (forward pushes forward, backward
// pushes backward), from the paper's stance after a step (l_max) and from a narrower one.
TEST(SteppingStrategy, FrontalPushTakesASingleStep) {
  for (double width : {0.245, 0.2, 0.16}) {
    for (double dx : {0.011, 0.03, -0.011, -0.03}) {
      const SteppingDecision d = decide_steps(stance(width), {dx, 0.0}, nullptr, coman(0.10));
      EXPECT_EQ(d.count(), 1) << "width " << width << " dx " << dx;
      const Footstep& s = d.chosen().steps[0];
      EXPECT_GT(s.world_T_sole.x_m * dx, 0.0) << "steps the way it is pushed";
    }
  }
}

// The decision map of Fig. 3 over P for one stance.
struct Map {
  int n = 0;
  std::vector<SteppingAction> cell;
  SteppingAction at(int i, int j) const { return cell[i * n + j]; }
};

Map decision_map(const StanceFeet& feet, const SteppingStrategyParams& p, double half_m, int n) {
  Map m;
  m.n = n;
  m.cell.resize(n * n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      // Cell centres: no sample on the axes themselves, where the lateral step is stationary
      // (a line of its own, see stepping_strategy.hpp).
      const Eigen::Vector2d P(-half_m + 2.0 * half_m * (i + 0.5) / n,
                              -half_m + 2.0 * half_m * (j + 0.5) / n);
      m.cell[i * n + j] = decide_steps_toward(feet, P, nullptr, p).action;
    }
  }
  return m;
}

// Connected regions (4-neighbourhood) of each action.
std::array<int, 4> regions(const Map& m) {
  std::array<int, 4> count{};
  std::vector<char> seen(m.cell.size(), 0);
  std::vector<int> stack;
  for (int s = 0; s < m.n * m.n; ++s) {
    if (seen[s]) continue;
    const SteppingAction a = m.cell[s];
    ++count[static_cast<int>(a)];
    stack.assign(1, s);
    seen[s] = 1;
    while (!stack.empty()) {
      const int k = stack.back();
      stack.pop_back();
      const int i = k / m.n, j = k % m.n;
      const int nb[4][2] = {{i + 1, j}, {i - 1, j}, {i, j + 1}, {i, j - 1}};
      for (const auto& q : nb) {
        if (q[0] < 0 || q[0] >= m.n || q[1] < 0 || q[1] >= m.n) continue;
        const int kk = q[0] * m.n + q[1];
        if (!seen[kk] && m.cell[kk] == a) {
          seen[kk] = 1;
          stack.push_back(kk);
        }
      }
    }
  }
  return count;
}

// Fig. 3, rows delta = 0.05 and 0.10 m: the plane divides into four regions, one per action, and
// the map is mirror symmetric (c1 <-> c2, c3 <-> c4). Row delta = 0.108 m > l_max - l_min: no
// two-step sequence anywhere on the lateral axis.
TEST(SteppingStrategy, DecisionMapHasTheFourRegionsOfFigure3) {
  constexpr int kN = 80;
  constexpr double kHalf = 1.0;
  for (double width : {0.245, 0.2}) {
    for (double delta : {0.05, 0.10}) {
      const Map m = decision_map(stance(width), coman(delta), kHalf, kN);
      const std::array<int, 4> r = regions(m);
      for (int a = 0; a < 4; ++a) {
        // Every action has its region; from the paper's stance (l_max) exactly one each. From a
        // narrower stance the single steps also win in small pockets next to the soles.
        EXPECT_GE(r[a], 1);
        if (width == 0.245) {
          EXPECT_EQ(r[a], 1) << "width " << width << " delta " << delta << ": action "
                             << to_string(static_cast<SteppingAction>(a)) << " has " << r[a]
                             << " regions";
        }
      }
      int asym = 0;
      for (int i = 0; i < kN; ++i) {
        for (int j = 0; j < kN; ++j) {
          const int mirrored = static_cast<int>(m.at(i, kN - 1 - j));
          const int expect = mirrored ^ 1;  // kLeft <-> kRight, kLeftRight <-> kRightLeft
          if (static_cast<int>(m.at(i, j)) != expect) ++asym;
        }
      }
      EXPECT_EQ(asym, 0) << "width " << width << " delta " << delta;
    }
  }
  const SteppingStrategyParams wide = coman(0.108);
  for (double y = -1.0; y <= 1.0; y += 0.01) {
    const SteppingDecision d = decide_steps_toward(stance(0.245), {0.0, y}, nullptr, wide);
    EXPECT_EQ(d.count(), 1) << "y " << y;
  }
  // ... whereas at delta = 0.10 the far lateral axis is two steps.
  EXPECT_EQ(decide_steps_toward(stance(0.245), {0.0, 1.0}, nullptr, coman(0.10)).count(), 2);
}

TEST(SteppingStrategy, SingleStepsOnlyWhenTwoAreDisabled) {
  SteppingStrategyParams p = coman(0.0);
  p.two_steps_enabled = false;
  for (double a = 0.0; a < 6.28; a += 0.1) {
    EXPECT_EQ(
        decide_steps(stance(0.245), {0.02 * std::cos(a), 0.02 * std::sin(a)}, nullptr, p).count(),
        1);
  }
}

// Safety (issue 7 line 6): with the robot's stepping limits every proposed step is feasible,
// whatever the direction and size of the disturbance and the stance.
TEST(SteppingStrategy, StepsNeverLeaveTheFeasibleRegion) {
  const SteppingLimits limits{SteppingLimitsParams{}};
  SteppingStrategyParams p;  // this robot's scaled sector (robot.yaml)
  p.l_min_m = 0.19;
  p.l_max_m = 0.30;
  int projected = 0;
  for (double width : {0.15, 0.2, 0.3}) {
    for (double a = 0.0; a < 6.28; a += 0.05) {
      for (double mag : {0.011, 0.05, 1.0}) {
        const StanceFeet feet = stance(width);
        const SteppingDecision d =
            decide_steps(feet, {mag * std::cos(a), mag * std::sin(a)}, &limits, p);
        for (int c = 0; c < 4; ++c) {
          const SteppingCandidate& k = d.candidates[c];
          const int n = step_count(static_cast<SteppingAction>(c));
          const PlanFeasibility f =
              limits.check_plan(feet, std::span<const Footstep>(k.steps.data(), n));
          EXPECT_TRUE(f.ok) << "candidate " << c << " angle " << a << " width " << width;
          projected += k.projected;
        }
      }
    }
  }
  EXPECT_GT(projected, 0) << "the limits were never tested";
}

}  // namespace
}  // namespace stride::control
