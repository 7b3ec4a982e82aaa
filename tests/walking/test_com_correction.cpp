// The CoM's share of a trajectory-following correction (issue 8; Moulard et al., BioRob 2012,
// Eq. 6, 7, with the LIPM of Eq. 3): the cubic offset and what it does to the DCM and ZMP, and
// the identity the walking controller relies on: a DCM plan over the corrected steps from a start
// moved by the correction, less the part of the cubic still to come, is the original plan plus
// the cubic (the literal c'(t) = c(t) + Delta(t) of Eq. 6).
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "stride/control/com_correction.hpp"
#include "stride/control/dcm_planner.hpp"
#include "stride/control/trajectory_correction.hpp"

namespace stride::control {
namespace {

constexpr double kOmega = 4.22;  // sqrt(9.81 / 0.55)

TEST(ComCorrection, Eq7ConstraintsOnTheCoM) {
  const double t1 = 3.0, t2 = 3.9;
  const Eigen::Vector2d d(0.02, -0.015);
  const ComCorrection a = com_correction(t1, t1, t2, d, kOmega);
  const ComCorrection b = com_correction(t2, t1, t2, d, kOmega);
  EXPECT_NEAR(a.com_m.norm(), 0.0, 1e-15);        // Delta(t1) = 0
  EXPECT_NEAR(a.com_vel_mps.norm(), 0.0, 1e-15);  // Delta'(t1) = 0
  EXPECT_NEAR((b.com_m - d).norm(), 0.0, 1e-15);  // Delta(t2) = dx
  EXPECT_NEAR(b.com_vel_mps.norm(), 0.0, 1e-15);  // Delta'(t2) = 0
  // Held outside the window.
  EXPECT_NEAR(com_correction(2.0, t1, t2, d, kOmega).com_m.norm(), 0.0, 1e-15);
  EXPECT_NEAR((com_correction(5.0, t1, t2, d, kOmega).com_m - d).norm(), 0.0, 1e-15);
  EXPECT_NEAR(com_correction(5.0, t1, t2, d, kOmega).zmp_m.x(), d.x(), 1e-15);
  // Rate and acceleration are the derivatives (central differences).
  const double h = 1e-5;
  for (double t = t1 + 0.01; t < t2 - 0.01; t += 0.07) {
    const ComCorrection c = com_correction(t, t1, t2, d, kOmega);
    const ComCorrection p = com_correction(t + h, t1, t2, d, kOmega);
    const ComCorrection m = com_correction(t - h, t1, t2, d, kOmega);
    EXPECT_NEAR((c.com_vel_mps - (p.com_m - m.com_m) / (2 * h)).norm(), 0.0, 1e-8);
    EXPECT_NEAR((c.com_acc_mps2 - (p.com_vel_mps - m.com_vel_mps) / (2 * h)).norm(), 0.0, 1e-6);
  }
}

TEST(ComCorrection, DcmAndZmpOfTheCorrectedCoMFollowTheLipm) {
  const double t1 = 0.0, t2 = 0.8;
  const Eigen::Vector2d d(0.03, 0.01);
  for (double t = t1; t <= t2; t += 0.05) {
    const ComCorrection c = com_correction(t, t1, t2, d, kOmega);
    // Eq. 3: z = c - c'' / omega^2; the DCM xi = c + c' / omega and xi' = omega (xi - z).
    EXPECT_NEAR((c.zmp_m - (c.com_m - c.com_acc_mps2 / (kOmega * kOmega))).norm(), 0.0, 1e-15);
    EXPECT_NEAR((c.xi_m - (c.com_m + c.com_vel_mps / kOmega)).norm(), 0.0, 1e-15);
    EXPECT_NEAR((c.xi_dot_mps - kOmega * (c.xi_m - c.zmp_m)).norm(), 0.0, 1e-12);
  }
  // The ZMP offset is largest at the ends, where the cubic's acceleration is 6 dx / T^2: the
  // reason the controller spreads the CoM's correction over a step, not a double support.
  const double k = 6.0 / std::pow(kOmega * (t2 - t1), 2);
  EXPECT_NEAR((com_correction(t1, t1, t2, d, kOmega).zmp_m + k * d).norm(), 0.0, 1e-12);
  EXPECT_NEAR((com_correction(t2, t1, t2, d, kOmega).zmp_m - (1 + k) * d).norm(), 0.0, 1e-12);
}

// The walking controller's construction (WalkingController::correct_trajectory): the plan is
// made over the corrected steps from a start moved by delta, and the reference is that plan
// plus Delta(t) - delta. For a translation that is the original plan plus Delta(t), exactly
// Eq. 6, whatever the phase: the cubic runs over the double support, the swing and the double
// support onto the corrected foot.
TEST(ComCorrection, ShiftedPlanLessTheCubicToComeIsTheOriginalPlanPlusEq7) {
  DcmPlannerParams pp;
  pp.com_height_m = 0.55;
  DcmPlanner original(pp), shifted(pp);
  const Eigen::Vector2d delta(0.02, 0.015);
  const Pose2 dx{delta.x(), delta.y(), 0.0};
  DcmPlanStart s;
  s.t_s = 5.0;
  s.phase = PlanPhase::kDoubleSupport;
  s.remaining_s = 0.12;
  s.feet.left = {0.24, 0.1, 0.0};
  s.feet.right = {0.12, -0.1, 0.0};
  s.xi_m = {0.2, -0.02};
  s.com_m = {0.19, 0.0};
  const std::array<Footstep, 3> steps{Footstep{Side::kRight, {0.36, -0.1, 0.0}, std::nullopt},
                                      Footstep{Side::kLeft, {0.48, 0.1, 0.0}, std::nullopt},
                                      Footstep{Side::kRight, {0.48, -0.1, 0.0}, std::nullopt}};
  ASSERT_EQ(original.plan(s, steps), PlanStatus::kOk);
  DcmPlanStart m = s;
  m.xi_m += delta;
  m.com_m += delta;
  m.feet.left = compose(dx, s.feet.left);
  m.feet.right = compose(dx, s.feet.right);
  std::array<Footstep, 3> moved = steps;
  for (Footstep& f : moved) f.world_T_sole = compose(dx, f.world_T_sole);
  ASSERT_EQ(shifted.plan(m, moved), PlanStatus::kOk);
  const double t1 = s.t_s, t2 = original.step_window(1).liftoff_s;  // the other foot lifts
  ASSERT_GT(t2, t1 + 0.5);
  double zmp_max_m = 0.0;
  for (double t = t1; t <= t2 + 0.5; t += 0.01) {
    const ComCorrection c = com_correction(t, t1, t2, delta, shifted.omega());
    const DcmReference r = offset_reference(shifted.at(t), c, delta);
    const DcmReference o = original.at(t);
    EXPECT_NEAR((r.com_m - (o.com_m + c.com_m)).norm(), 0.0, 1e-9) << t;
    EXPECT_NEAR((r.xi_m - (o.xi_m + c.xi_m)).norm(), 0.0, 1e-9) << t;
    EXPECT_NEAR((r.cop_m - (o.cop_m + c.zmp_m)).norm(), 0.0, 1e-9) << t;
    zmp_max_m = std::max(zmp_max_m, (r.cop_m - o.cop_m - c.com_m).norm());
    if (t >= t2) {
      // Done: the reference is the corrected plan itself, the original one moved by delta.
      EXPECT_NEAR((r.com_m - shifted.at(t).com_m).norm(), 0.0, 1e-12);
      EXPECT_NEAR((r.com_m - (o.com_m + delta)).norm(), 0.0, 1e-9);
    }
  }
  // The ZMP's departure from the moving CoM offset: within 6 |delta| / (omega T)^2.
  EXPECT_LE(zmp_max_m, 6.0 * delta.norm() / std::pow(shifted.omega() * (t2 - t1), 2) + 1e-9);
}

}  // namespace
}  // namespace stride::control
