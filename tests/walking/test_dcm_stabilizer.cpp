#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "stride/control/dcm_stabilizer.hpp"

namespace stride::control {
namespace {

constexpr double kOmega = 4.2;

StabilizerInput input(SupportPhase phase = SupportPhase::kDoubleSupport) {
  StabilizerInput in;
  in.dt_s = 0.002;
  in.omega_radps = kOmega;
  in.phase = phase;
  in.left_sole = {0.0, 0.1, 0.0};
  in.right_sole = {0.0, -0.1, 0.0};
  in.xi_ref_m = {0.01, 0.0};
  in.cop_ref_m = {0.0, 0.0};
  in.xi_m = in.xi_ref_m;
  return in;
}

TEST(DcmStabilizer, ZeroErrorGivesTheReferenceCop) {
  DcmStabilizer st;
  StabilizerInput in = input();
  in.cop_ref_m = {0.02, -0.03};
  const StabilizerOutput out = st.update(in);
  EXPECT_LT((out.zmp_m - in.cop_ref_m).norm(), 1e-15);
  EXPECT_FALSE(out.saturated);
  EXPECT_LT(out.integral_m_s.norm(), 1e-15);
}

TEST(DcmStabilizer, ProportionalTermPushesTheZmpPastTheErrorWithTheExpectedGain) {
  DcmStabilizerParams p;
  p.ki_per_s2 = 0.0;
  DcmStabilizer st(p);
  StabilizerInput in = input();
  in.xi_m = in.xi_ref_m + Eigen::Vector2d(0.01, -0.005);
  const StabilizerOutput out = st.update(in);
  const double gain = 1.0 + p.kp_per_s / kOmega;
  EXPECT_NEAR(out.zmp_m.x(), gain * 0.01, 1e-12);
  EXPECT_NEAR(out.zmp_m.y(), -gain * 0.005, 1e-12);
  // Closed loop on the LIPM: xi_dot = omega (xi - zmp) makes the error shrink at rate kp.
  const Eigen::Vector2d xi_dot_ref = kOmega * (in.xi_ref_m - in.cop_ref_m);
  const Eigen::Vector2d xi_dot = kOmega * (in.xi_m - out.zmp_m);
  const Eigen::Vector2d e = in.xi_m - in.xi_ref_m;
  EXPECT_LT((xi_dot - xi_dot_ref + p.kp_per_s * e).norm(), 1e-12);
  // A larger gain moves the ZMP further.
  p.kp_per_s = 6.0;
  DcmStabilizer stiffer(p);
  EXPECT_GT(stiffer.update(in).zmp_m.x(), out.zmp_m.x());
}

TEST(DcmStabilizer, IntegralAccumulatesInDoubleSupportInTheErrorDirection) {
  DcmStabilizer st;
  StabilizerInput in = input();
  in.xi_m = in.xi_ref_m + Eigen::Vector2d(0.005, 0.0);
  StabilizerOutput out;
  for (int i = 0; i < 500; ++i) out = st.update(in);  // 1 s
  EXPECT_TRUE(out.integrating);
  // e * T, less the slow leak (tau 5 s).
  EXPECT_NEAR(out.integral_m_s.x(), 0.005 * 5.0 * (1.0 - std::exp(-1.0 / 5.0)), 1e-6);
  const double p_only = (1.0 + 3.0 / kOmega) * 0.005;
  EXPECT_NEAR(out.zmp_m.x(), p_only + out.integral_m_s.x() / kOmega, 1e-12);
  EXPECT_GT(out.zmp_m.x(), p_only);
  // The error gone: the leak brings it back toward zero.
  in.xi_m = in.xi_ref_m;
  const double held = out.integral_m_s.x();
  for (int i = 0; i < 500; ++i) out = st.update(in);
  EXPECT_NEAR(out.integral_m_s.x(), held * std::exp(-1.0 / 5.0), 1e-9);
}

TEST(DcmStabilizer, IntegralIsFrozenInSingleSupportAndHeelStrike) {
  DcmStabilizer st;
  StabilizerInput in = input();
  in.xi_m = in.xi_ref_m + Eigen::Vector2d(0.004, 0.002);
  for (int i = 0; i < 200; ++i) st.update(in);
  const Eigen::Vector2d held = st.integral();
  ASSERT_GT(held.norm(), 0.0);
  for (SupportPhase phase : {SupportPhase::kSingleSupport, SupportPhase::kHeelStrike}) {
    in.phase = phase;
    in.right_support = phase != SupportPhase::kSingleSupport;
    for (int i = 0; i < 300; ++i) {
      const StabilizerOutput out = st.update(in);
      EXPECT_FALSE(out.integrating);
      EXPECT_EQ(out.integral_m_s, held);
    }
  }
  // Still applied while frozen: the ZMP includes the held term.
  in.phase = SupportPhase::kSingleSupport;
  in.right_support = false;
  const StabilizerOutput out = st.update(in);
  const Eigen::Vector2d e = in.xi_m - in.xi_ref_m;
  const Eigen::Vector2d want = in.cop_ref_m + (1.0 + 3.0 / kOmega) * e + held / kOmega;
  EXPECT_LT((out.zmp_unclamped_m - want).norm(), 1e-12);
  // Or left out while frozen, and back in double support.
  DcmStabilizerParams p;
  p.apply_frozen_integral = false;
  DcmStabilizer off(p);
  in.phase = SupportPhase::kDoubleSupport;
  in.right_support = true;
  for (int i = 0; i < 200; ++i) off.update(in);
  in.phase = SupportPhase::kSingleSupport;
  in.right_support = false;
  const StabilizerOutput frozen = off.update(in);
  EXPECT_LT((frozen.zmp_unclamped_m - (in.cop_ref_m + (1.0 + 3.0 / kOmega) * e)).norm(), 1e-12);
  EXPECT_EQ(frozen.integral_m_s, held);
}

TEST(DcmStabilizer, AntiWindupBoundsTheIntegral) {
  DcmStabilizerParams p;
  p.integral_limit_m_s = 0.02;
  p.integral_leak_time_s = 0.0;  // no leak: only the clamp and the saturation stop it
  DcmStabilizer st(p);
  StabilizerInput in = input();
  // Small enough not to saturate the polygon, for long enough to hit the bound.
  in.xi_m = in.xi_ref_m + Eigen::Vector2d(0.0, 0.01);
  for (int i = 0; i < 5000; ++i) st.update(in);
  EXPECT_NEAR(st.integral().norm(), 0.02, 1e-12);
  // A huge error saturates the ZMP: the integral does not grow at all.
  DcmStabilizer sat(p);
  in.xi_m = in.xi_ref_m + Eigen::Vector2d(0.5, 0.0);
  StabilizerOutput out;
  for (int i = 0; i < 1000; ++i) out = sat.update(in);
  EXPECT_TRUE(out.saturated);
  EXPECT_LT(sat.integral().norm(), 1e-12);
}

TEST(DcmStabilizer, DesiredZmpIsClampedIntoTheSupportPolygon) {
  DcmStabilizer st;
  StabilizerInput in = input();
  in.xi_m = in.xi_ref_m + Eigen::Vector2d(0.3, 0.05);
  StabilizerOutput out = st.update(in);
  const ConvexPolygon poly = st.support_polygon(in);
  EXPECT_TRUE(out.saturated);
  EXPECT_TRUE(poly.contains(out.zmp_m, 1e-12));
  EXPECT_NEAR(out.zmp_m.x(), 0.11 - 0.01, 1e-12);  // front edge of the soles, less the margin
  // Single support on the left foot: only that sole counts.
  in.phase = SupportPhase::kSingleSupport;
  in.right_support = false;
  in.xi_m = in.xi_ref_m + Eigen::Vector2d(0.0, -0.3);
  out = st.update(in);
  EXPECT_TRUE(out.saturated);
  EXPECT_NEAR(out.zmp_m.y(), 0.1 - 0.055 + 0.01, 1e-12);  // inner edge of the left sole
  EXPECT_EQ(out.feet.left.share, 1.0);
  EXPECT_EQ(out.feet.right.share, 0.0);
  EXPECT_LT((out.feet.left.cop_m - out.zmp_m).norm(), 1e-15);
}

void expect_valid_split(const WrenchSplit& s, const ConvexPolygon& L, const ConvexPolygon& R,
                        const Eigen::Vector2d& zmp, double fz, double tol) {
  EXPECT_NEAR(s.left.share + s.right.share, 1.0, 1e-12);
  EXPECT_NEAR(s.left.fz_N + s.right.fz_N, fz, 1e-9);
  EXPECT_GE(s.left.share, 0.0);
  EXPECT_GE(s.right.share, 0.0);
  EXPECT_TRUE(L.contains(s.left.cop_m, 1e-12));
  EXPECT_TRUE(R.contains(s.right.cop_m, 1e-12));
  const Eigen::Vector2d net = s.left.share * s.left.cop_m + s.right.share * s.right.cop_m;
  EXPECT_LT((net - zmp).norm(), tol) << zmp.transpose();
  EXPECT_NEAR(s.residual_m, (net - zmp).norm(), 1e-12);
}

TEST(DcmStabilizer, WrenchSplitSumsToTheTotalAndKeepsEachCopInItsFoot) {
  const double fz = 30.5 * 9.80665;
  // Side by side, and staggered and turned (one foot ahead).
  const Pose2 configs[][2] = {{{0.0, 0.1, 0.0}, {0.0, -0.1, 0.0}},
                              {{0.2, 0.12, 0.3}, {0.0, -0.1, -0.1}}};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const auto& c : configs) {
    const ConvexPolygon L = ConvexPolygon::rectangle(c[0], 0.2, 0.09);
    const ConvexPolygon R = ConvexPolygon::rectangle(c[1], 0.2, 0.09);
    const ConvexPolygon hull = ConvexPolygon::hull(L, R);
    for (int i = 0; i < 400; ++i) {
      // Random point of the hull: a random convex combination of two random sole points.
      const Eigen::Vector2d a =
          transform_point(c[0], {0.2 * (u(rng) - 0.5), 0.09 * (u(rng) - 0.5)});
      const Eigen::Vector2d b =
          transform_point(c[1], {0.2 * (u(rng) - 0.5), 0.09 * (u(rng) - 0.5)});
      const double t = u(rng);
      const Eigen::Vector2d zmp = (1.0 - t) * a + t * b;
      ASSERT_TRUE(hull.contains(zmp, 1e-12));
      expect_valid_split(distribute(zmp, c[0], L, c[1], R, fz), L, R, zmp, fz, 1e-4);
    }
  }
  // Over one foot: that foot carries everything.
  const ConvexPolygon L = ConvexPolygon::rectangle({0.0, 0.1, 0.0}, 0.2, 0.09);
  const ConvexPolygon R = ConvexPolygon::rectangle({0.0, -0.1, 0.0}, 0.2, 0.09);
  const WrenchSplit on_left = distribute({0.03, 0.1}, {0.0, 0.1, 0.0}, L, {0.0, -0.1, 0.0}, R, fz);
  EXPECT_NEAR(on_left.left.share, 1.0, 1e-12);
  EXPECT_NEAR(on_left.left.cop_sole_m.x(), 0.03, 1e-12);
  // Halfway between the feet: half each, by the ratio of distances.
  const WrenchSplit middle = distribute({0.0, 0.0}, {0.0, 0.1, 0.0}, L, {0.0, -0.1, 0.0}, R, fz);
  EXPECT_NEAR(middle.left.share, 0.5, 1e-12);
  EXPECT_NEAR(middle.left.fz_N, 0.5 * fz, 1e-9);
  // A quarter of the way from the inner edge of the left sole: 1/4 on the right foot.
  const WrenchSplit quarter =
      distribute({0.0, 0.055 - 0.25 * 0.11}, {0.0, 0.1, 0.0}, L, {0.0, -0.1, 0.0}, R, fz);
  EXPECT_NEAR(quarter.right.share, 0.25, 1e-12);
  EXPECT_LT(quarter.residual_m, 1e-9);
}

TEST(DcmStabilizer, DoubleSupportOutputCarriesTheSplit) {
  DcmStabilizer st;
  StabilizerInput in = input();
  in.cop_ref_m = {0.01, 0.03};
  const StabilizerOutput out = st.update(in);
  const double fz = 30.5 * 9.80665;
  EXPECT_NEAR(out.feet.left.fz_N + out.feet.right.fz_N, fz, 1e-9);
  EXPECT_GT(out.feet.left.share, out.feet.right.share);  // ZMP on the left of the middle
  EXPECT_LT(out.feet.residual_m, 1e-6);
  // Sole-frame CoPs are the world CoPs seen from each sole.
  EXPECT_LT((out.feet.left.cop_sole_m - (out.feet.left.cop_m - Eigen::Vector2d(0.0, 0.1))).norm(),
            1e-12);
}

}  // namespace
}  // namespace stride::control
