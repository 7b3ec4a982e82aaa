#include <gtest/gtest.h>

#include <cmath>

#include "stride/control/cop_admittance.hpp"

namespace stride::control {
namespace {

constexpr double kFz = 150.0;  // half the weight on each foot

CopAdmittanceInput balanced() {
  CopAdmittanceInput in;
  in.dt_s = 0.002;
  in.left_desired = {{0.01, -0.01}, kFz};
  in.right_desired = {{0.01, 0.01}, kFz};
  in.left_measured = in.left_desired;
  in.right_measured = in.right_desired;
  in.zmp_desired_m = {0.01, 0.0};
  in.zmp_measured_m = in.zmp_desired_m;
  return in;
}

// "Nothing to correct" is zero up to the rounding of one product: GCC fuses a*b - c*d into a
// multiply-add on AArch64 (-ffp-contract=fast), leaving ~1e-21 where x86-64 gets exactly 0.
constexpr double kZero = 1e-15;

TEST(CopAdmittance, NoErrorNoOffset) {
  CopAdmittance ad;
  CopAdmittanceOutput out;
  for (int i = 0; i < 100; ++i) out = ad.update(balanced());
  EXPECT_NEAR(out.left.roll_rad, 0.0, kZero);
  EXPECT_NEAR(out.left.pitch_rad, 0.0, kZero);
  EXPECT_NEAR(out.right.roll_rad, 0.0, kZero);
  EXPECT_NEAR(out.com_offset_m.norm(), 0.0, kZero);
}

TEST(CopAdmittance, FootYieldsToLiftTheOverloadedEdge) {
  CopAdmittance ad;
  CopAdmittanceInput in = balanced();
  // Left foot: CoP measured 2 cm further left (+y, outer edge) and 1 cm further forward.
  in.left_measured.cop_sole_m += Eigen::Vector2d(0.01, 0.02);
  const CopAdmittanceOutput out = ad.update(in);
  // Rolling about +x lifts the +y edge; pitching about -y lifts the toes: both unload the edge
  // where the CoP went, so it comes back.
  EXPECT_GT(out.left.roll_rad, 0.0);
  EXPECT_LT(out.left.pitch_rad, 0.0);
  EXPECT_NEAR(out.right.roll_rad, 0.0, kZero);
  // Rate from the law: (tau_meas - tau_des) / D at theta = 0.
  const CopAdmittanceParams& p = ad.params();
  EXPECT_NEAR(out.left.roll_rate_radps,
              0.02 * kFz / p.roll_damping_Nms_per_rad - out.left.roll_rad / p.ankle_leak_time_s,
              1e-12);
  EXPECT_NEAR(out.left.pitch_rate_radps,
              -0.01 * kFz / p.pitch_damping_Nms_per_rad - out.left.pitch_rad / p.ankle_leak_time_s,
              1e-12);
  // One cycle of the exact first-order step.
  const double u = 0.02 * kFz / p.roll_damping_Nms_per_rad;
  const double e = std::exp(-in.dt_s / p.ankle_leak_time_s);
  EXPECT_NEAR(out.left.roll_rad, p.ankle_leak_time_s * (1.0 - e) * u, 1e-15);
}

TEST(CopAdmittance, OffsetsAreBoundedAndLeakBack) {
  CopAdmittance ad;
  CopAdmittanceInput in = balanced();
  in.right_measured.cop_sole_m.y() -= 0.05;
  CopAdmittanceOutput out;
  for (int i = 0; i < 5000; ++i) out = ad.update(in);
  // Steady state u T = (-0.05 150 / 100) 1 = -0.075 rad, inside the 0.15 bound.
  EXPECT_NEAR(out.right.roll_rad, -0.075, 1e-5);
  in.right_measured.cop_sole_m.y() -= 0.2;
  for (int i = 0; i < 5000; ++i) out = ad.update(in);
  EXPECT_NEAR(out.right.roll_rad, -ad.params().max_ankle_offset_rad, 1e-15);
  EXPECT_EQ(out.right.roll_rate_radps, 0.0);  // pinned on the bound
  // Error gone: back toward level with the leak time constant.
  in = balanced();
  for (int i = 0; i < 500; ++i) out = ad.update(in);
  EXPECT_NEAR(out.right.roll_rad, -0.15 * std::exp(-1.0), 1e-9);
}

TEST(CopAdmittance, UnloadedFootIsNotControlled) {
  CopAdmittance ad;
  CopAdmittanceInput in = balanced();
  in.left_measured.fz_N = 5.0;  // swinging
  in.left_measured.cop_sole_m = {0.1, 0.05};
  const CopAdmittanceOutput out = ad.update(in);
  EXPECT_NEAR(out.left.roll_rad, 0.0, kZero);
  EXPECT_NEAR(out.left.pitch_rad, 0.0, kZero);
  in = balanced();
  in.right_contact = false;
  in.right_measured.cop_sole_m = {0.1, 0.05};
  EXPECT_NEAR(ad.update(in).right.roll_rad, 0.0, kZero);
}

TEST(CopAdmittance, ComOffsetYieldsInTheDirectionOfTheZmpError) {
  CopAdmittance ad;
  CopAdmittanceInput in = balanced();
  in.zmp_measured_m += Eigen::Vector2d(0.02, -0.01);  // pushed forward and to the right
  CopAdmittanceOutput out;
  for (int i = 0; i < 100; ++i) out = ad.update(in);
  EXPECT_GT(out.com_offset_m.x(), 0.0);
  EXPECT_LT(out.com_offset_m.y(), 0.0);
  EXPECT_GT(out.com_offset_rate_mps.x(), 0.0);
  // The exposed rate is the derivative of the offset (COMAN's disturbance vector needs it).
  const Eigen::Vector2d before = out.com_offset_m;
  const Eigen::Vector2d rate = out.com_offset_rate_mps;
  out = ad.update(in);
  EXPECT_LT(((out.com_offset_m - before) / in.dt_s - 0.5 * (rate + out.com_offset_rate_mps)).norm(),
            1e-6);
  EXPECT_EQ(ad.com_offset_m(), out.com_offset_m);
  // Steady state K e T = (0.02, -0.01) m, bounded by max_com_offset_m for larger errors.
  for (int i = 0; i < 10000; ++i) out = ad.update(in);
  EXPECT_LT((out.com_offset_m - Eigen::Vector2d(0.02, -0.01)).norm(), 1e-6);
  in.zmp_measured_m += Eigen::Vector2d(0.5, 0.0);
  for (int i = 0; i < 10000; ++i) out = ad.update(in);
  EXPECT_NEAR(out.com_offset_m.norm(), ad.params().max_com_offset_m, 1e-12);
  // Invalid ZMP (no foot loaded): only the leak acts.
  in.zmp_valid = false;
  const double n = out.com_offset_m.norm();
  out = ad.update(in);
  EXPECT_NEAR(out.com_offset_m.norm(), n * std::exp(-in.dt_s / ad.params().com_leak_time_s), 1e-12);
}

TEST(CopAdmittance, ResultDoesNotDependOnTheCycleRate) {
  CopAdmittanceInput in = balanced();
  in.left_measured.cop_sole_m.y() += 0.02;
  in.zmp_measured_m.x() += 0.01;
  CopAdmittance slow, fast;
  CopAdmittanceOutput a, b;
  in.dt_s = 0.002;
  for (int i = 0; i < 500; ++i) a = slow.update(in);
  in.dt_s = 0.001;
  for (int i = 0; i < 1000; ++i) b = fast.update(in);
  EXPECT_NEAR(a.left.roll_rad, b.left.roll_rad, 1e-12);
  EXPECT_NEAR(a.com_offset_m.x(), b.com_offset_m.x(), 1e-12);
}

}  // namespace
}  // namespace stride::control
