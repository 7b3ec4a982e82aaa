// Trajectory following from localization (issue 8; Moulard, Lamiraux, Stasse, BioRob 2012,
// Algorithm 1; the localization and drift of paper 001), closed loop in lockstep with the MuJoCo
// simulator: the robot drifts (the simulator moves it about the stance foot at every touchdown;
// the estimator, which believes its foot anchors, never sees it), a simulated localization sees
// the true pelvis (noise, outliers, latency, a dropout). Judged by the simulator's ground truth
// against the original plan's final pose (the report's final_error_m), never by the controller's
// own belief. Each walk runs twice: with the correction and open loop (correction disabled).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "walking_scenario_util.hpp"

namespace stride::walking_test {
namespace {

struct Outcome {
  sim::ScenarioReport report;
  control::CorrectionStats corrections;
  control::LocalizationGateStats gate;
  std::uint64_t steps_refused = 0;
  double wall_s = 0.0;
};

// com_cubic: the CoM reshaped by Eq. 7's cubic (the default), else by the DCM replan alone.
Outcome run(const sim::Scenario& s, bool correction, bool com_cubic = true) {
  const auto t0 = std::chrono::steady_clock::now();
  WalkRun w(s, [&](firmware::RobotConfig& c) {
    ASSERT_TRUE(c.control.has_value());
    c.control->walking.correction.enabled = correction;
    c.control->walking.correction.com_cubic = com_cubic;
  });
  Outcome o;
  o.report = w.run();
  o.corrections = w.walking().trajectory_correction().stats();
  o.gate = w.walking().localization_gate().stats();
  o.steps_refused = w.walking().stats().replan_failures;
  o.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  print(o.report);
  const control::CorrectionStats& c = o.corrections;
  const control::LocalizationGateStats& g = o.gate;
  std::printf(
      "[ following ] %s, correction %s: final error %.4f m, %.4f rad; drift events %llu; "
      "corrections %llu (bounded %llu, halved for the ZMP %llu; no estimate %llu, infeasible "
      "%llu, inward %llu, ZMP %llu, deadband %llu); estimates %llu: accepted %llu (slips %llu), "
      "outliers %llu, stale %llu; wall %.1f s\n",
      o.report.scenario.c_str(), correction ? "on" : "off", o.report.final_error_m.value_or(-1.0),
      o.report.final_yaw_error_rad.value_or(0.0),
      static_cast<unsigned long long>(o.report.drift_events),
      static_cast<unsigned long long>(c.applied), static_cast<unsigned long long>(c.bounded),
      static_cast<unsigned long long>(c.zmp_halved), static_cast<unsigned long long>(c.no_estimate),
      static_cast<unsigned long long>(c.infeasible), static_cast<unsigned long long>(c.inward),
      static_cast<unsigned long long>(c.zmp_outside),
      static_cast<unsigned long long>(c.within_deadband),
      static_cast<unsigned long long>(g.received), static_cast<unsigned long long>(g.accepted),
      static_cast<unsigned long long>(g.slips_accepted),
      static_cast<unsigned long long>(g.outliers), static_cast<unsigned long long>(g.stale),
      o.wall_s);
  {
    // The last decisions (the log keeps 16): what was corrected when, and why not.
    const control::TrajectoryCorrection& tc = w.walking().trajectory_correction();
    for (std::size_t i = 0; i < tc.log_size(); ++i) {
      const control::CorrectionRecord& l = tc.log(i);
      std::printf(
          "[ following ]   %.2f s %s: error (%.4f, %.4f, %.4f), anticipated (%.4f, %.4f, %.4f), %d "
          "estimates\n",
          l.t_s, control::to_string(l.outcome), l.error.x_m, l.error.y_m, l.error.yaw_rad,
          l.anticipated.x_m, l.anticipated.y_m, l.anticipated.yaw_rad, l.samples);
    }
    if (o.report.controller.planned_final_base) {
      const auto& p = *o.report.controller.planned_final_base;
      std::printf("[ following ] final base (%.4f, %.4f, %.4f), planned (%.4f, %.4f, %.4f)\n",
                  o.report.final_base.x_m, o.report.final_base.y_m, o.report.final_base.yaw_rad,
                  p.x_m, p.y_m, p.yaw_rad);
    }
  }
  if (const auto* last = w.walking().trajectory_correction().last()) {
    std::printf(
        "[ following ] last decision at %.2f s: %s, error (%.4f, %.4f, %.4f), applied "
        "(%.4f, %.4f, %.4f)%s, %d estimates\n",
        last->t_s, control::to_string(last->outcome), last->error.x_m, last->error.y_m,
        last->error.yaw_rad, last->applied.x_m, last->applied.y_m, last->applied.yaw_rad,
        last->bounded ? " bounded" : "", last->samples);
  }
  return o;
}

void expect_walked(const Outcome& o, std::uint64_t min_steps) {
  const sim::ScenarioReport& r = o.report;
  EXPECT_FALSE(r.fell) << "fell at " << r.fell_at_s.value_or(-1.0) << " s";
  EXPECT_TRUE(r.walk_command_delivered) << r.walk_command_rejected.value_or("");
  EXPECT_GE(r.controller.steps_taken.value_or(0), min_steps);
  // No infeasible step: every plan the DCM planner was given was usable, nothing faulted.
  EXPECT_EQ(o.steps_refused, 0u);
  EXPECT_EQ(r.controller.faults.value_or(1), 0u);
  EXPECT_GT(r.min_pelvis_height_m, 0.45);
  EXPECT_GE(r.drift_events, min_steps - 2);  // the drift really happened
}

// Closed loop within the paper's +-2 cm (and 0.03 rad) of the original plan's final pose; open
// loop at least five times worse.
void expect_follows(const Outcome& closed, const Outcome& open) {
  ASSERT_TRUE(closed.report.final_error_m && open.report.final_error_m);
  const double ec = *closed.report.final_error_m, eo = *open.report.final_error_m;
  const double yc = std::abs(closed.report.final_yaw_error_rad.value_or(1.0));
  const double yo = std::abs(open.report.final_yaw_error_rad.value_or(0.0));
  std::printf(
      "[ following ] %s: closed loop %.4f m / %.4f rad, open loop %.4f m / %.4f rad "
      "(ratio %.1f)\n",
      closed.report.scenario.c_str(), ec, yc, eo, yo, eo / std::max(ec, 1e-6));
  EXPECT_LE(ec, 0.02);
  EXPECT_LE(yc, 0.03);
  EXPECT_GE(eo, 5.0 * ec);
  EXPECT_GT(closed.corrections.applied, 0u);
  EXPECT_EQ(open.corrections.applied, 0u);
  // The simulated localization's outliers are gated out, most of the rest accepted.
  EXPECT_GT(closed.gate.outliers, 0u);
  EXPECT_GT(closed.gate.accepted, 10 * closed.gate.outliers);
  // The report carries the corrections.
  ASSERT_TRUE(closed.report.controller.trajectory_following.has_value());
  EXPECT_EQ(closed.report.controller.trajectory_following->corrections_applied,
            closed.corrections.applied);
  EXPECT_EQ(closed.report.controller.corrections.value_or(0), closed.corrections.applied);
}

TEST(TrajectoryFollowing, PaperWalkOfTwoAndAHalfMetresInFortySeconds) {
  const sim::Scenario s = load("follow_walk_2m5");
  const Outcome closed = run(s, true);
  const Outcome open = run(s, false);
  expect_walked(closed, 19);
  expect_walked(open, 19);
  expect_follows(closed, open);
}

TEST(TrajectoryFollowing, ThirtyTwoStepsWithDriftInXYAndYaw) {
  const sim::Scenario s = load("follow_32_steps_drift");
  const Outcome closed = run(s, true);
  const Outcome open = run(s, false);
  expect_walked(closed, 32);
  expect_walked(open, 32);
  expect_follows(closed, open);
}

// The CoM by the DCM replan over the corrected footholds instead of Eq. 7's cubic (com_cubic
// false, the LIPM's own response): the same walk within the same bounds, for comparison.
TEST(TrajectoryFollowing, ThirtyTwoStepsWithTheCoMByTheDcmReplan) {
  const Outcome o = run(load("follow_32_steps_drift"), true, false);
  expect_walked(o, 32);
  ASSERT_TRUE(o.report.final_error_m.has_value());
  EXPECT_LE(*o.report.final_error_m, 0.02);
  EXPECT_LE(std::abs(o.report.final_yaw_error_rad.value_or(1.0)), 0.03);
}

// No estimate at all (one dropout over the whole run): no correction, never a guess; the walk
// is the open-loop one.
TEST(TrajectoryFollowing, MissingEstimateMeansNoCorrection) {
  sim::Scenario s = load("follow_32_steps_drift");
  s.localization.dropouts = {{0.0, 1e6}};
  const Outcome o = run(s, true);
  expect_walked(o, 32);
  EXPECT_EQ(o.gate.received, 0u);
  EXPECT_EQ(o.corrections.applied, 0u);
  EXPECT_GT(o.corrections.no_estimate, 10u);
  EXPECT_EQ(o.report.controller.corrections.value_or(1), 0u);
}

}  // namespace
}  // namespace stride::walking_test
