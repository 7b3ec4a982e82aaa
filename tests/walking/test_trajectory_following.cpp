// Trajectory following from localization (issue 8): the pose history (latency compensation), the
// localization gate (staleness, NaN, covariance gate, slip acceptance) and the pieces of
// Algorithm 1 of Moulard et al. (BioRob 2012): the bound, Eq. 7's cubic, the outward rule, the
// schedule (double support only, t_next = t + 2 T_step, retry at the next double support).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "stride/control/localization_gate.hpp"
#include "stride/control/pose_history.hpp"
#include "stride/control/trajectory_correction.hpp"

namespace stride::control {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::array<double, 9> cov(double sm, double srad) {
  return {sm * sm, 0, 0, 0, sm * sm, 0, 0, 0, srad * srad};
}

// A robot walking forward at 0.25 m/s along y = 0.1, turning slowly, sampled at 500 Hz.
PoseHistory walking_history(double t0, double t1, const Pose2& frame_in_reference = {}) {
  PoseHistory h;
  for (double t = t0; t <= t1 + 1e-9; t += 0.002) {
    const Pose2 ref{0.25 * t, 0.1, 0.05 * t};
    h.push({t, ref, compose(ref, frame_in_reference)});
  }
  return h;
}

TEST(PoseHistory, InterpolatesBetweenCyclesAndRefusesOutsideItsSpan) {
  PoseHistory h;
  h.push({1.0, {0.0, 0.0, 3.1}, {}});
  h.push({1.002, {0.002, 0.0, -3.1}, {}});  // across +-pi
  const auto mid = h.at(1.001);
  ASSERT_TRUE(mid.has_value());
  EXPECT_NEAR(mid->world_T_reference.x_m, 0.001, 1e-12);
  EXPECT_NEAR(std::abs(mid->world_T_reference.yaw_rad), 3.14159, 1e-3);  // the shorter arc
  EXPECT_FALSE(h.at(0.999).has_value());
  EXPECT_FALSE(h.at(1.003).has_value());
  h.push({1.001, {}, {}});  // older than the newest: dropped
  EXPECT_EQ(h.size(), 2u);
}

TEST(PoseHistory, KeepsTheNewestCapacitySamples) {
  PoseHistory h;
  for (std::size_t k = 0; k < PoseHistory::kCapacity + 10; ++k) {
    h.push({0.001 * static_cast<double>(k), {static_cast<double>(k), 0.0, 0.0}, {}});
  }
  EXPECT_EQ(h.size(), PoseHistory::kCapacity);
  EXPECT_NEAR(h.oldest_s(), 0.010, 1e-12);
  EXPECT_NEAR(h.at(h.oldest_s())->world_T_reference.x_m, 10.0, 1e-9);
}

TEST(LocalizationGate, RejectsNonFiniteBadCovarianceAndStaleEstimates) {
  const PoseHistory h = walking_history(0.0, 2.0);
  LocalizationGate g;
  LocalizationEstimate e{1.9, {0.25 * 1.9, 0.1, 0.05 * 1.9}, cov(0.01, 0.01)};
  EXPECT_EQ(g.check(e, 2.0, h).verdict, LocalizationVerdict::kAccepted);
  LocalizationEstimate nan = e;
  nan.world_T_frame.y_m = kNaN;
  EXPECT_EQ(g.check(nan, 2.0, h).verdict, LocalizationVerdict::kNotFinite);
  LocalizationEstimate nan_cov = e;
  nan_cov.covariance[4] = kNaN;
  EXPECT_EQ(g.check(nan_cov, 2.0, h).verdict, LocalizationVerdict::kNotFinite);
  LocalizationEstimate zero_cov = e;
  zero_cov.covariance = {};
  EXPECT_EQ(g.check(zero_cov, 2.0, h).verdict, LocalizationVerdict::kBadCovariance);
  LocalizationEstimate asym = e;
  asym.covariance[1] = 1e-5;
  EXPECT_EQ(g.check(asym, 2.0, h).verdict, LocalizationVerdict::kBadCovariance);
  LocalizationEstimate old = e;
  old.t_s = 1.4;  // 0.6 s old > max_age_s 0.5
  EXPECT_EQ(g.check(old, 2.0, h).verdict, LocalizationVerdict::kStale);
  LocalizationEstimate future = e;
  future.t_s = 2.5;
  EXPECT_EQ(g.check(future, 2.0, h).verdict, LocalizationVerdict::kStale);
  EXPECT_EQ(g.stats().received, 7u);
  EXPECT_EQ(g.stats().accepted, 1u);
  EXPECT_EQ(g.stats().not_finite, 2u);
  EXPECT_EQ(g.stats().bad_covariance, 2u);
  EXPECT_EQ(g.stats().stale, 2u);
}

TEST(LocalizationGate, ComparesWithTheRobotAtTheStampNotAtArrival) {
  // 0.1 s of latency at 0.25 m/s is 2.5 cm: judged at arrival, a perfect estimate of a robot
  // whose estimator drifted by 2 cm would look 4.5 cm off; at its stamp it is 2 cm off.
  const PoseHistory h = walking_history(0.0, 2.0);
  LocalizationGateParams p;
  p.prior_m = 0.01;
  p.prior_rad = 0.01;
  LocalizationGate g(p);
  const Pose2 at_stamp{0.25 * 1.9 + 0.02, 0.1, 0.05 * 1.9};
  const GateResult r = g.check({1.9, at_stamp, cov(0.005, 0.005)}, 2.0, h);
  ASSERT_EQ(r.verdict, LocalizationVerdict::kAccepted);
  EXPECT_NEAR(r.estimator_T_reference.x_m, 0.25 * 1.9, 1e-9);
  EXPECT_NEAR(r.world_T_reference.x_m - r.estimator_T_reference.x_m, 0.02, 1e-9);
  // 0.02 m with sigma^2 = 0.005^2 + 0.01^2 along x: d^2 = 3.2.
  EXPECT_NEAR(r.mahalanobis_sq, 0.02 * 0.02 / (0.005 * 0.005 + 0.01 * 0.01), 1e-6);
}

TEST(LocalizationGate, CarriesAnotherFrameToTheReferenceBody) {
  // A head camera 0.1 m ahead of the pelvis and 0.4 rad turned: its estimate tells where the
  // pelvis is through the kinematics of the stamp.
  const Pose2 pelvis_T_camera{0.1, 0.0, 0.4};
  const PoseHistory h = walking_history(0.0, 2.0, pelvis_T_camera);
  LocalizationGate g;
  const Pose2 pelvis{0.25 * 1.8 + 0.01, 0.1 - 0.01, 0.05 * 1.8};
  const GateResult r = g.check({1.8, compose(pelvis, pelvis_T_camera), cov(0.01, 0.01)}, 2.0, h);
  ASSERT_EQ(r.verdict, LocalizationVerdict::kAccepted);
  EXPECT_NEAR(r.world_T_reference.x_m, pelvis.x_m, 1e-9);
  EXPECT_NEAR(r.world_T_reference.y_m, pelvis.y_m, 1e-9);
  EXPECT_NEAR(r.world_T_reference.yaw_rad, pelvis.yaw_rad, 1e-9);
}

TEST(LocalizationGate, GatesOutliersButAcceptsAPersistentSlipAfterABoundedTime) {
  const PoseHistory h = walking_history(0.9, 2.9);  // 2 s: the history's span at 500 Hz
  LocalizationGateParams p;
  LocalizationGate g(p);
  auto truth = [](double t, double offset) { return Pose2{0.25 * t + offset, 0.1, 0.05 * t}; };
  // An isolated outlier 0.3 m off is rejected, the next good estimate accepted.
  EXPECT_EQ(g.check({1.0, truth(1.0, 0.3), cov(0.01, 0.01)}, 1.05, h).verdict,
            LocalizationVerdict::kOutlier);
  EXPECT_EQ(g.check({1.06, truth(1.06, 0.0), cov(0.01, 0.01)}, 1.1, h).verdict,
            LocalizationVerdict::kAccepted);
  // A real slip of 0.15 m: rejected at first (it looks like an outlier), accepted once it was
  // seen consistently for slip_accept_s, then the new estimates pass the gate directly.
  int rejected = 0;
  double accepted_at = -1.0;
  for (double t = 1.2; t < 2.7; t += 1.0 / 16.0) {
    const LocalizationVerdict v =
        g.check({t, truth(t, 0.15), cov(0.01, 0.01)}, t + 0.05, h).verdict;
    if (v == LocalizationVerdict::kOutlier) ++rejected;
    if (v == LocalizationVerdict::kAcceptedSlip && accepted_at < 0.0) accepted_at = t;
    if (accepted_at > 0.0 && t > accepted_at) {
      EXPECT_EQ(v, LocalizationVerdict::kAccepted) << t;
    }
  }
  ASSERT_GT(accepted_at, 0.0);
  EXPECT_GE(accepted_at - 1.2, p.slip_accept_s - 1e-9);
  EXPECT_LE(accepted_at - 1.2, p.slip_accept_s + 0.1);
  EXPECT_GE(rejected, p.slip_min_samples - 1);
  EXPECT_EQ(g.stats().slips_accepted, 1u);
  EXPECT_NEAR(g.world_T_estimator().x_m, 0.15, 0.01);
}

TEST(LocalizationGate, ScatteredOutliersNeverBecomeASlip) {
  const PoseHistory h = walking_history(0.9, 2.9);
  LocalizationGate g;
  int k = 0;
  for (double t = 1.0; t < 2.8; t += 1.0 / 16.0, ++k) {
    // Alternating far-apart aberrant values: never consistent with each other.
    const double off = (k % 2 == 0 ? 0.4 : -0.3) + 0.05 * (k % 3);
    const Pose2 bad{0.25 * t + off, 0.1 - off, 0.05 * t};
    EXPECT_EQ(g.check({t, bad, cov(0.01, 0.01)}, t + 0.05, h).verdict,
              LocalizationVerdict::kOutlier);
  }
  EXPECT_EQ(g.stats().slips_accepted, 0u);
}

TEST(TrajectoryCorrection, BoundsTheErrorPerAxisInTheRobotFrame) {
  bool bounded = true;
  Pose2 e = bound_error({0.03, -0.02, 0.05}, CorrectionBound{}, &bounded);
  EXPECT_FALSE(bounded);
  EXPECT_DOUBLE_EQ(e.x_m, 0.03);
  e = bound_error({0.2, -0.09, -0.3}, CorrectionBound{}, &bounded);
  EXPECT_TRUE(bounded);
  EXPECT_DOUBLE_EQ(e.x_m, 0.05);
  EXPECT_DOUBLE_EQ(e.y_m, -0.04);
  EXPECT_DOUBLE_EQ(e.yaw_rad, -0.1);
}

TEST(TrajectoryCorrection, Eq7CubicMeetsItsFourConstraints) {
  const double t1 = 2.0, t2 = 2.6;
  EXPECT_DOUBLE_EQ(correction_profile(t1, t1, t2), 0.0);
  EXPECT_DOUBLE_EQ(correction_profile(t2, t1, t2), 1.0);
  EXPECT_DOUBLE_EQ(correction_profile_rate(t1, t1, t2), 0.0);
  EXPECT_DOUBLE_EQ(correction_profile_rate(t2, t1, t2), 0.0);
  EXPECT_DOUBLE_EQ(correction_profile(1.0, t1, t2), 0.0);  // before and after: held
  EXPECT_DOUBLE_EQ(correction_profile(3.0, t1, t2), 1.0);
  EXPECT_NEAR(correction_profile(2.3, t1, t2), 0.5, 1e-12);  // symmetric
  // A cubic: its rate is the derivative (central difference) and peaks at 1.5 / T mid-way.
  for (double t = t1 + 0.01; t < t2 - 0.01; t += 0.05) {
    const double h = 1e-6;
    const double num =
        (correction_profile(t + h, t1, t2) - correction_profile(t - h, t1, t2)) / 2 / h;
    EXPECT_NEAR(correction_profile_rate(t, t1, t2), num, 1e-6);
  }
  EXPECT_NEAR(correction_profile_rate(2.3, t1, t2), 1.5 / 0.6, 1e-12);
}

TEST(TrajectoryCorrection, OutwardRuleOfThePaper) {
  const Pose2 left{1.0, 0.1, 0.0}, right{1.0, -0.1, 0.0};
  EXPECT_TRUE(moves_outward(Side::kLeft, left, {1.02, 0.12, 0.0}, 0.0));
  EXPECT_FALSE(moves_outward(Side::kLeft, left, {1.02, 0.08, 0.0}, 0.0));
  EXPECT_TRUE(moves_outward(Side::kRight, right, {1.02, -0.12, 0.0}, 0.0));
  EXPECT_FALSE(moves_outward(Side::kRight, right, {1.02, -0.08, 0.0}, 0.0));
  // In the original foot's frame: a foot turned by -90 degrees has its y along world +x.
  EXPECT_TRUE(moves_outward(Side::kLeft, {0.0, 0.0, -1.5707963}, {0.02, 0.0, -1.5707963}, 0.0));
  EXPECT_FALSE(moves_outward(Side::kLeft, {0.0, 0.0, -1.5707963}, {-0.02, 0.0, -1.5707963}, 0.0));
  // A pure forward correction is not inward.
  EXPECT_TRUE(moves_outward(Side::kLeft, left, {1.03, 0.1, 0.0}, 1e-9));
}

TEST(TrajectoryCorrection, WorldCorrectionMovesTheRobotByItsOwnFrameError) {
  const Pose2 x{2.0, 1.0, 0.7};
  const Pose2 e{0.03, -0.02, 0.05};
  const Pose2 dx = world_correction(x, e);
  const Pose2 a = compose(dx, x), b = compose(x, e);
  EXPECT_NEAR(a.x_m, b.x_m, 1e-12);
  EXPECT_NEAR(a.y_m, b.y_m, 1e-12);
  EXPECT_NEAR(a.yaw_rad, b.yaw_rad, 1e-12);
}

TEST(TrajectoryCorrection, Algorithm1OnlyInDoubleSupportAndEveryTwoSteps) {
  TrajectoryCorrectionParams p;
  p.target_samples = 2;
  TrajectoryCorrection c(p);
  c.restart_window(10.0);  // a touchdown
  // No estimate yet: not due before the end of the double support, then "no estimate".
  EXPECT_FALSE(c.due(10.05, true, 10.2, true));
  EXPECT_TRUE(c.due(10.18, true, 10.2, true));
  CorrectionRecord r = c.decide(10.18);
  EXPECT_EQ(r.outcome, CorrectionOutcome::kNoEstimate);
  c.reject(r);
  EXPECT_FALSE(c.due(10.19, true, 10.2, true));  // one decision per double support
  // Next step: two estimates since its touchdown (an older one does not count).
  c.add_error(10.5, {0.5, 0.5, 0.5});
  c.restart_window(10.8);
  c.add_error(10.85, {0.02, 0.01, 0.0});
  EXPECT_FALSE(c.due(10.87, false, 11.0, true));  // single support
  EXPECT_FALSE(c.due(10.87, true, 11.0, false));  // nothing queued
  c.add_error(10.9, {0.04, -0.01, 0.02});
  ASSERT_TRUE(c.due(10.92, true, 11.0, true));
  r = c.decide(10.92);
  ASSERT_EQ(r.outcome, CorrectionOutcome::kApplied);
  EXPECT_EQ(r.samples, 2);
  EXPECT_NEAR(r.error.x_m, 0.03, 1e-12);
  EXPECT_NEAR(r.error.y_m, 0.0, 1e-12);
  EXPECT_NEAR(r.error.yaw_rad, 0.01, 1e-12);
  c.commit(r, 0.8);
  EXPECT_NEAR(c.next_correction_s(), 10.92 + 1.6, 1e-12);
  // The next double support is within 2 T_step: no correction, however large the error.
  c.restart_window(11.6);
  c.add_error(11.65, {0.3, 0.3, 0.3});
  c.add_error(11.7, {0.3, 0.3, 0.3});
  EXPECT_FALSE(c.due(11.75, true, 11.8, true));
  // Two steps later it is; the error is bounded.
  c.restart_window(12.4);
  c.add_error(12.45, {0.3, -0.3, 0.3});
  c.add_error(12.5, {0.3, -0.3, 0.3});
  ASSERT_TRUE(c.due(12.55, true, 12.6, true));
  r = c.decide(12.55);
  EXPECT_TRUE(r.bounded);
  EXPECT_DOUBLE_EQ(r.applied.x_m, 0.05);
  EXPECT_DOUBLE_EQ(r.applied.y_m, -0.04);
  EXPECT_DOUBLE_EQ(r.applied.yaw_rad, 0.1);
  // Rejected (say by the outward rule): retried at the next double support, not in this one.
  r.outcome = CorrectionOutcome::kInward;
  c.reject(r);
  EXPECT_FALSE(c.due(12.58, true, 12.6, true));
  c.restart_window(13.2);
  c.add_error(13.25, {0.02, 0.02, 0.0});
  c.add_error(13.3, {0.02, 0.02, 0.0});
  EXPECT_TRUE(c.due(13.32, true, 13.4, true));
  EXPECT_EQ(c.stats().no_estimate, 1u);
  EXPECT_EQ(c.stats().applied, 1u);
  EXPECT_EQ(c.stats().inward, 1u);
  ASSERT_NE(c.last(), nullptr);
  EXPECT_EQ(c.last()->outcome, CorrectionOutcome::kInward);
}

// Beyond the paper: the drift integral anticipates a systematic drift, and pooled estimates from
// before a touchdown are carried across it by the learnt per-step drift.
TEST(TrajectoryCorrection, DriftIntegralAndPooledEstimates) {
  TrajectoryCorrectionParams p;
  p.drift_gain = 0.5;
  p.pool_s = 2.0;
  p.window_max_s = 3.0;
  TrajectoryCorrection c(p);
  c.restart_window(1.0);
  c.add_error(1.05, {-0.02, 0.0, 0.0});
  CorrectionRecord r = c.decide(1.1);
  ASSERT_EQ(r.outcome, CorrectionOutcome::kApplied);
  EXPECT_NEAR(r.applied.x_m, -0.02, 1e-12);  // nothing anticipated yet
  c.commit(r, 0.8);
  // Integral: half the measured error, per correction period (two steps).
  EXPECT_NEAR(c.drift_integral().x_m, -0.01, 1e-12);
  // The estimate before the commit is reduced by what was applied: it now reads 0. One step
  // later it is carried across the touchdown by the per-step drift (-0.005); a new estimate
  // after the touchdown reads -0.012.
  c.restart_window(1.8);
  c.add_error(1.85, {-0.012, 0.0, 0.0});
  c.restart_window(2.6);
  r = c.decide(2.7);
  ASSERT_EQ(r.outcome, CorrectionOutcome::kApplied);
  EXPECT_EQ(r.samples, 2);
  // (0 - 2 * 0.005 + (-0.012 - 0.005)) / 2
  EXPECT_NEAR(r.error.x_m, 0.5 * (-0.010 - 0.017), 1e-12);
  EXPECT_NEAR(r.anticipated.x_m, -0.01, 1e-12);
  EXPECT_NEAR(r.applied.x_m, r.error.x_m - 0.01, 1e-12);
  // Older than pool_s: not used.
  EXPECT_EQ(c.decide(3.2).samples, 1);
}

// The final correction standing after the plan: the mean of the standing estimates alone, the
// threshold, the first pair aimed at the error alone (not the walking drift integral), after a
// pair its residual taken for that pair's drift and anticipated in full; not bounded per two
// steps (the walking controller halves a pair to the stepping limits).
TEST(TrajectoryCorrection, FinalCorrectionPoolsTheStandingEstimates) {
  TrajectoryCorrectionParams p;
  p.final_max_corrections = 2;
  p.final_threshold_m = 0.008;
  p.final_threshold_rad = 0.01;
  p.drift_gain = 0.5;
  TrajectoryCorrection c(p);
  // A walking correction gives a drift integral of -0.01 m forward.
  c.add_error(1.0, {-0.02, 0.0, 0.0});
  CorrectionRecord r = c.decide(1.1);
  ASSERT_EQ(r.outcome, CorrectionOutcome::kApplied);
  c.commit(r, 0.8);
  ASSERT_NEAR(c.drift_integral().x_m, -0.01, 1e-12);
  // Standing from 5 s: an estimate before it is not used; noisy ones after average out.
  c.add_error(4.9, {0.5, 0.5, 0.0});
  EXPECT_EQ(c.decide_final(6.0, 5.0, false).outcome, CorrectionOutcome::kNoEstimate);
  c.add_error(5.2, {-0.004, 0.002, 0.0});
  c.add_error(5.5, {-0.006, -0.002, 0.0});
  r = c.decide_final(6.0, 5.0, false);
  EXPECT_EQ(r.samples, 2);
  EXPECT_EQ(r.outcome, CorrectionOutcome::kWithinDeadband);  // 5 mm < 8 mm
  c.add_error(5.8, {-0.035, 0.0, 0.0});
  r = c.decide_final(6.0, 5.0, false);
  ASSERT_EQ(r.outcome, CorrectionOutcome::kApplied);
  EXPECT_NEAR(r.error.x_m, -0.015, 1e-12);
  EXPECT_NEAR(r.anticipated.x_m, 0.0, 1e-12);  // the walking integral describes strides
  EXPECT_NEAR(r.applied.x_m, -0.015, 1e-12);
  c.commit_final(r, 0.8);
  EXPECT_NEAR(c.next_correction_s(), 7.6, 1e-12);
  EXPECT_NEAR(c.drift_integral().x_m, -0.01, 1e-12);  // kept for the next walk
  // After the pair: 1 cm left over (the pair drifted 1 cm).
  c.add_error(9.0, {-0.01, 0.0, 0.0});
  r = c.decide_final(9.5, 8.8, true);
  ASSERT_EQ(r.outcome, CorrectionOutcome::kApplied);
  EXPECT_NEAR(r.anticipated.x_m, -0.01, 1e-12);
  EXPECT_NEAR(r.applied.x_m, -0.02, 1e-12);
  c.commit_final(r, 0.8);
  // Another centimetre left: the anticipation grows by it.
  c.add_error(12.0, {-0.01, 0.0, 0.0});
  r = c.decide_final(12.5, 11.8, true);
  EXPECT_NEAR(r.anticipated.x_m, -0.02, 1e-12);
  EXPECT_NEAR(r.applied.x_m, -0.03, 1e-12);
  c.commit_final(r, 0.8);
  // A large error is not cut to the bound per two steps; the anticipation still is.
  c.add_error(15.0, {-0.2, 0.0, 0.0});
  r = c.decide_final(15.5, 14.8, true);
  EXPECT_FALSE(r.bounded);
  EXPECT_NEAR(r.anticipated.x_m, -p.bound.forward_m, 1e-12);
  EXPECT_NEAR(r.applied.x_m, -0.2 - p.bound.forward_m, 1e-12);
  // The walking controller had to halve that pair to the stepping limits: what it left is not
  // taken for its drift.
  r.bounded = true;
  c.commit_final(r, 0.8);
  c.add_error(18.0, {-0.1, 0.0, 0.0});
  r = c.decide_final(18.5, 17.8, true);
  EXPECT_NEAR(r.anticipated.x_m, -p.bound.forward_m, 1e-12);
  EXPECT_NEAR(r.applied.x_m, -0.1 - p.bound.forward_m, 1e-12);
}

TEST(TrajectoryCorrection, DisabledNeverCorrects) {
  TrajectoryCorrectionParams p;
  p.enabled = false;
  TrajectoryCorrection c(p);
  c.add_error(1.0, {0.03, 0.0, 0.0});
  EXPECT_FALSE(c.due(1.1, true, 1.2, true));
}

TEST(TrajectoryCorrection, ValidatesItsParameters) {
  TrajectoryCorrectionParams p;
  EXPECT_STREQ(validate(p), "");
  p.bound.lateral_m = -0.01;
  EXPECT_STRNE(validate(p), "");
  p = {};
  p.final_max_corrections = 11;
  EXPECT_STRNE(validate(p), "");
  p = {};
  p.final_pool_s = 0.0;
  EXPECT_STRNE(validate(p), "");
  p = {};
  p.final_threshold_m = 0.1;
  EXPECT_STRNE(validate(p), "");
  LocalizationGateParams g;
  EXPECT_STREQ(validate(g), "");
  g.max_age_s = 5.0;  // beyond the pose history
  EXPECT_STRNE(validate(g), "");
}

}  // namespace
}  // namespace stride::control
