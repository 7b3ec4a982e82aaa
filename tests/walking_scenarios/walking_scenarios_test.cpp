// Closed-loop walking scenarios (label `scenario`): the walking controller through the firmware's
// cycle core and CAN HAL, in lockstep with the MuJoCo simulator, judged by the simulator's ground
// truth (the report: fell, final_base against the plan, pelvis height), never by the controller's
// own belief. The estimator is checked against the ground truth while walking with a model
// mismatch.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "walking_scenario_util.hpp"

namespace stride::walking_test {
namespace {

constexpr double kFinalPositionTol_m = 0.03;
constexpr double kFinalYawTol_rad = 0.05;

// The DCM tracking error and step adjustment of a run, from the controller's stats.
void print_step_adjustment(const WalkRun& run) {
  const control::WalkingStats st = run.walking().stats();
  std::printf(
      "[ scenario ] DCM error RMS %.4f m, max %.4f m (step adjustment deadband %.3f m, %s); "
      "step adjustments %llu (refused %llu), largest %.4f m\n",
      st.dcm_error_rms_m, st.dcm_error_max_m, run.walking().params().step_adjustment.deadband_m,
      run.walking().params().step_adjustment.enabled ? "on" : "off",
      static_cast<unsigned long long>(st.step_adjustments),
      static_cast<unsigned long long>(st.step_adjustments_refused), st.step_adjustment_max_m);
}

void expect_walked_to_plan(const WalkRun& run, const sim::ScenarioReport& r,
                           std::uint64_t min_steps) {
  print(r);
  print_step_adjustment(run);
  EXPECT_FALSE(r.fell) << "fell at " << r.fell_at_s.value_or(-1.0) << " s";
  EXPECT_TRUE(r.walk_command_delivered) << r.walk_command_rejected.value_or("");
  ASSERT_TRUE(r.controller.steps_taken.has_value());
  EXPECT_GE(*r.controller.steps_taken, min_steps);
  ASSERT_TRUE(r.final_error_m.has_value()) << "no planned_final_base in the report";
  EXPECT_LT(*r.final_error_m, kFinalPositionTol_m);
  ASSERT_TRUE(r.final_yaw_error_rad.has_value());
  EXPECT_LT(std::abs(*r.final_yaw_error_rad), kFinalYawTol_rad);
  ASSERT_TRUE(r.controller.dcm_error_rms_m.has_value());
  EXPECT_LT(*r.controller.dcm_error_rms_m, 0.05);
  EXPECT_EQ(r.controller.faults.value_or(0), 0u);
  // The state machine really stepped (standing -> double support -> single support ...).
  ASSERT_TRUE(r.controller.fsm_transitions.has_value());
  EXPECT_GT(*r.controller.fsm_transitions, 0u);
  // The undisturbed walks stay inside the step adjustment's deadband (no step is moved); no
  // localization correction exists yet: both counters report 0.
  EXPECT_EQ(r.controller.step_adjustments.value_or(1), 0u);
  EXPECT_EQ(r.controller.corrections.value_or(1), 0u);
  EXPECT_GT(r.min_pelvis_height_m, 0.45);
}

TEST(WalkingScenario, StandsThirtySecondsWithoutComDrift) {
  WalkRun run(load("stand_30s"));
  // The first seconds are the start-up: the blend from the posture hold (which sags without
  // gravity feed-forward) and the CoM moving over the feet centre. Drift is measured after it.
  std::array<double, 3> com_at_3s{};
  double drift = 0.0, drift_from_0 = 0.0, t_end = 0.0;
  std::array<double, 3> com_at_0{};
  bool first = true;
  const sim::ScenarioReport r = run.run([&](WalkRun& w) {
    const sim::GroundTruthSample& g = w.truth();
    if (first) com_at_0 = g.com_m;
    first = false;
    t_end = g.t_s;
    drift_from_0 =
        std::max(drift_from_0, std::hypot(g.com_m[0] - com_at_0[0], g.com_m[1] - com_at_0[1]));
    if (g.t_s < 3.0) {
      com_at_3s = g.com_m;
      return;
    }
    drift = std::max(drift, std::hypot(g.com_m[0] - com_at_3s[0], g.com_m[1] - com_at_3s[1]));
  });
  print(r);
  std::printf(
      "[ scenario ] stand: CoM drift over the %.1f s after start-up %.5f m; from t = 0 %.5f m\n",
      t_end - 3.0, drift, drift_from_0);
  // From t = 0 the CoM moves on purpose (1.7 cm measured): the start-up brings it from where the
  // posture hold left it over the centre of the feet. Printed, not judged.
  EXPECT_GE(t_end - 3.0, 29.99);
  EXPECT_FALSE(r.fell);
  EXPECT_LT(drift, 0.01);
  EXPECT_EQ(r.controller.steps_taken.value_or(0), 0u);
  EXPECT_EQ(run.adapter->mode(), firmware::WalkingControllerAdapter::Mode::kWalking);
}

TEST(WalkingScenario, EscherWalkEightStepsOfFifteenCentimetres) {
  WalkRun run(load("escher_walk"));
  expect_walked_to_plan(run, run.run(), 8);
}

TEST(WalkingScenario, BriskWalkSixteenStepsOfTwentyCentimetres) {
  WalkRun run(load("brisk_walk"));
  expect_walked_to_plan(run, run.run(), 16);
}

TEST(WalkingScenario, TurnsNinetyDegreesInPlace) {
  WalkRun run(load("turn_in_place"));
  const sim::ScenarioReport r = run.run();
  expect_walked_to_plan(run, r, 4);
  EXPECT_NEAR(r.final_base.yaw_rad, 1.5707963, kFinalYawTol_rad);
}

TEST(WalkingScenario, SideStepsHalfAMetre) {
  WalkRun run(load("sideways"));
  const sim::ScenarioReport r = run.run();
  expect_walked_to_plan(run, r, 8);
  EXPECT_NEAR(r.final_base.y_m, 0.5, kFinalPositionTol_m);
  EXPECT_NEAR(r.final_base.yaw_rad, 0.0, kFinalYawTol_rad);
}

TEST(WalkingScenario, WalksToAGoalTwoMetresAway) {
  WalkRun run(load("goal_2m"));
  const sim::ScenarioReport r = run.run();
  expect_walked_to_plan(run, r, 8);
  EXPECT_NEAR(r.final_base.x_m, 2.0, kFinalPositionTol_m);
  EXPECT_NEAR(r.final_base.y_m, 0.5, kFinalPositionTol_m);
}

TEST(WalkingScenario, BriskWalkWithModelMismatch) {
  WalkRun run(load("brisk_walk_mismatch"));
  expect_walked_to_plan(run, run.run(), 16);
}

// Step adjustment (ESCHER Eq. 5, issue 7): a lateral push of 10.5 N*s (0.34 N*s/kg) on the pelvis
// in mid-swing of the brisk walk, toward the swing foot's side. Judged by the ground truth.
// Measured (lockstep, seed 13): survived with adjustment at 10.0, 10.5 and 11.0 N*s (falls at
// 12); without it the robot survives 9.0 N*s and falls from 10.0 N*s on.
TEST(WalkingScenario, LateralPushMidSwingIsSurvivedWithStepAdjustment) {
  const sim::Scenario s = load("push_walk_lateral");
  double impulse = 0.0;
  for (const sim::PushSpec& p : s.pushes) {
    impulse += std::hypot(p.force_N[0], p.force_N[1], p.force_N[2]) * p.duration_s;
  }
  std::printf("[ scenario ] push: %.2f N*s\n", impulse);
  WalkRun run(s);
  // The retargeted swing foot must not jump: the largest change of the commanded swing-sole
  // position between two control periods of one single support.
  double max_swing_jump_m = 0.0;
  bool was_single = false;
  std::array<Eigen::Vector3d, 2> last{};
  const sim::ScenarioReport r = run.run([&](WalkRun& w) {
    const bool single = w.walking().state() == control::WalkingState::kSingleSupport;
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector3d p = w.walking().target().world_T_sole[i].translation();
      if (single && was_single) max_swing_jump_m = std::max(max_swing_jump_m, (p - last[i]).norm());
      last[i] = p;
    }
    was_single = single;
  });
  print(r);
  print_step_adjustment(run);
  std::printf("[ scenario ] largest sole command change per period in single support: %.4f m\n",
              max_swing_jump_m);
  EXPECT_LT(max_swing_jump_m, 0.005);
  EXPECT_FALSE(r.fell) << "fell at " << r.fell_at_s.value_or(-1.0) << " s";
  EXPECT_GT(r.controller.step_adjustments.value_or(0), 0u);
  EXPECT_GE(r.controller.steps_taken.value_or(0), 12u);
  EXPECT_EQ(r.controller.faults.value_or(1), 0u);
  EXPECT_GT(r.min_pelvis_height_m, 0.45);
}

// The same push with step adjustment disabled: the robot falls (the mechanism earns its place).
TEST(WalkingScenario, LateralPushMidSwingFallsWithoutStepAdjustment) {
  WalkRun run(load("push_walk_lateral"), [](firmware::RobotConfig& c) {
    ASSERT_TRUE(c.control.has_value());
    c.control->walking.step_adjustment.enabled = false;
  });
  const sim::ScenarioReport r = run.run();
  print(r);
  print_step_adjustment(run);
  EXPECT_TRUE(r.fell);
  EXPECT_EQ(r.controller.step_adjustments.value_or(1), 0u);
}

// The estimate against the ground truth while walking briskly with the model mismatch: CoM and
// DCM relative to the stance foot (what the stabilizer acts on: the world position drifts with
// the odometry by design), and the contact state.
TEST(WalkingScenario, EstimatorAgreesWithGroundTruthWhileWalkingWithMismatch) {
  const sim::Scenario scenario = load("brisk_walk_mismatch");
  WalkRun run(scenario);
  struct Sample {
    double t;
    bool gt[2];
    bool est[2];
    double fz_N[2];  // the true normal force on each foot
  };
  std::vector<Sample> samples;
  samples.reserve(10000);
  double com_err_max = 0.0, dcm_err_max = 0.0, com_err_sum = 0.0, dcm_err_sum = 0.0;
  int n = 0;
  const sim::ScenarioReport r = run.run([&](WalkRun& w) {
    const sim::GroundTruthSample& g = w.truth();
    const control::EstimatedState& e = w.walking().estimate();
    if (!e.valid) return;
    samples.push_back({g.t_s,
                       {g.left.in_contact, g.right.in_contact},
                       {e.feet[0].contact(), e.feet[1].contact()},
                       {g.left.contact_force_N[2], g.right.contact_force_N[2]}});
    if (g.t_s < 0.5) return;
    // The stance foot: the one the ground truth has in contact (the left one in double support).
    const int s = g.left.in_contact ? 0 : (g.right.in_contact ? 1 : -1);
    if (s < 0) return;
    const sim::FootTruth& ft = s == 0 ? g.left : g.right;
    const Eigen::Vector3d p_est = e.feet[s].world_T_sole.translation();
    const Eigen::Vector2d com_true(g.com_m[0] - ft.sole_pos_m[0], g.com_m[1] - ft.sole_pos_m[1]);
    const Eigen::Vector2d com_est = e.com_m.head<2>() - p_est.head<2>();
    const Eigen::Vector2d dcm_true(g.dcm_m[0] - ft.sole_pos_m[0], g.dcm_m[1] - ft.sole_pos_m[1]);
    const Eigen::Vector2d dcm_est = e.dcm_m - p_est.head<2>();
    const double ce = (com_est - com_true).norm();
    const double de = (dcm_est - dcm_true).norm();
    com_err_max = std::max(com_err_max, ce);
    dcm_err_max = std::max(dcm_err_max, de);
    com_err_sum += ce;
    dcm_err_sum += de;
    ++n;
  });
  ASSERT_FALSE(r.fell);
  ASSERT_GT(n, 1000);

  // Contact: disagreements farther than 20 ms from any ground-truth transition of that foot. A
  // transition is the ground truth changing its mind, and also every sample at which the foot
  // carries a load inside the truth's own hysteresis band (between its lift-off and touchdown
  // forces): a sole peeling off the floor chatters between 0 and ~40 N for tens of milliseconds
  // after the truth first saw it unloaded, and in that band the truth's state is its history, not
  // the foot's.
  constexpr double kWindow_s = 0.020;
  const double band_lo_N = scenario.sim.contact_force_liftoff_N;
  const double band_hi_N = scenario.sim.contact_force_touchdown_N;
  std::vector<double> transitions[2];
  for (std::size_t k = 0; k < samples.size(); ++k) {
    for (int f = 0; f < 2; ++f) {
      const bool flipped = k > 0 && samples[k].gt[f] != samples[k - 1].gt[f];
      const bool light = samples[k].fz_N[f] > band_lo_N && samples[k].fz_N[f] < band_hi_N;
      if (flipped || light) transitions[f].push_back(samples[k].t);
    }
  }
  std::size_t disagree = 0, disagree_outside = 0;
  for (const Sample& s : samples) {
    for (int f = 0; f < 2; ++f) {
      if (s.gt[f] == s.est[f]) continue;
      ++disagree;
      bool near = false;
      for (double tt : transitions[f]) near = near || std::abs(tt - s.t) <= kWindow_s;
      if (!near) {
        ++disagree_outside;
        std::printf("[ scenario ] contact disagreement at %.3f s, foot %d: truth %d estimate %d\n",
                    s.t, f, s.gt[f], s.est[f]);
      }
    }
  }
  std::printf(
      "[ scenario ] estimator vs ground truth (brisk walk, mismatch): CoM rel. stance foot max "
      "%.4f m mean %.4f m; DCM max %.4f m mean %.4f m; contact disagreements %zu of %zu foot "
      "samples, %zu outside 20 ms of a transition\n",
      com_err_max, com_err_sum / n, dcm_err_max, dcm_err_sum / n, disagree, 2 * samples.size(),
      disagree_outside);
  EXPECT_LT(com_err_max, 0.01);
  EXPECT_LT(dcm_err_max, 0.02);
  EXPECT_EQ(disagree_outside, 0u);
}

}  // namespace
}  // namespace stride::walking_test
