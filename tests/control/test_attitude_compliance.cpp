// Compliant attitude control (COMAN A3): for arbitrary pitch, roll, mu and reference poses the
// feet keep their heights and their relative position, the pelvis follows mu times the measured
// attitude, and mu = 0 changes nothing.
#include <gtest/gtest.h>

#include <random>

#include "stride/control/attitude_compliance.hpp"

namespace stride::control {
namespace {

Eigen::Isometry3d pose(const Eigen::Vector3d& p, double yaw, double pitch = 0.0,
                       double roll = 0.0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = p;
  return T;
}

struct Case {
  ReferenceTriple ref;
  PitchRoll imu;
  double mu;
};

Case random_case(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Case c;
  const double yaw = 3.0 * u(rng);
  const Eigen::Vector3d pelvis(u(rng), u(rng), 0.6 + 0.1 * u(rng));
  c.ref.world_T_pelvis = pose(pelvis, yaw);
  c.ref.world_T_rfoot =
      pose(pelvis + Eigen::Vector3d(0.2 * u(rng), -0.1 + 0.1 * u(rng), -0.55 + 0.05 * u(rng)),
           yaw + 0.3 * u(rng), 0.2 * u(rng), 0.1 * u(rng));
  c.ref.world_T_lfoot =
      pose(pelvis + Eigen::Vector3d(0.2 * u(rng), 0.1 + 0.1 * u(rng), -0.55 + 0.05 * u(rng)),
           yaw + 0.3 * u(rng), 0.2 * u(rng), 0.1 * u(rng));
  c.imu = {0.6 * u(rng), 0.6 * u(rng)};
  c.mu = 0.5 * (1.0 + u(rng)) * 0.95;
  return c;
}

TEST(AttitudeCompliance, FeetKeepTheirHeightsAndRelativePositionForAnyAttitudeAndMu) {
  std::mt19937 rng(7);
  for (int k = 0; k < 2000; ++k) {
    const Case c = random_case(rng);
    const ReferenceTriple t = comply_attitude(c.ref, c.imu, c.mu);
    // Heights (R~ keeps z).
    EXPECT_NEAR(t.world_T_rfoot.translation().z(), c.ref.world_T_rfoot.translation().z(), 1e-12);
    EXPECT_NEAR(t.world_T_lfoot.translation().z(), c.ref.world_T_lfoot.translation().z(), 1e-12);
    EXPECT_NEAR(t.world_T_pelvis.translation().z(), c.ref.world_T_pelvis.translation().z(), 1e-12);
    // Relative position of the feet (v).
    const Eigen::Vector3d rel0 =
        c.ref.world_T_rfoot.translation() - c.ref.world_T_lfoot.translation();
    const Eigen::Vector3d rel1 = t.world_T_rfoot.translation() - t.world_T_lfoot.translation();
    EXPECT_LT((rel1 - rel0).norm(), 1e-12) << "case " << k;
    // Foot orientations are kept.
    EXPECT_TRUE(t.world_T_rfoot.linear().isApprox(c.ref.world_T_rfoot.linear(), 1e-12));
    EXPECT_TRUE(t.world_T_lfoot.linear().isApprox(c.ref.world_T_lfoot.linear(), 1e-12));
    // The pelvis now has mu times the measured pitch and roll, about its own heading.
    const Eigen::Matrix3d heading_T = c.ref.world_T_pelvis.linear().transpose();
    const PitchRoll got = pitch_roll_of(heading_T * t.world_T_pelvis.linear());
    EXPECT_NEAR(got.pitch_rad, c.mu * c.imu.pitch_rad, 1e-9);
    EXPECT_NEAR(got.roll_rad, c.mu * c.imu.roll_rad, 1e-9);
  }
}

TEST(AttitudeCompliance, MuZeroIsTheIdentity) {
  std::mt19937 rng(11);
  for (int k = 0; k < 200; ++k) {
    const Case c = random_case(rng);
    const ReferenceTriple t = comply_attitude(c.ref, c.imu, 0.0);
    EXPECT_TRUE(t.world_T_pelvis.isApprox(c.ref.world_T_pelvis, 1e-14));
    EXPECT_TRUE(t.world_T_rfoot.isApprox(c.ref.world_T_rfoot, 1e-14));
    EXPECT_TRUE(t.world_T_lfoot.isApprox(c.ref.world_T_lfoot, 1e-14));
    EXPECT_LT(pelvis_shift_m(c.ref, c.imu, 0.0).norm(), 1e-14);
  }
}

// Without v (R~ alone) the relative foot position changes: the test above can fail.
TEST(AttitudeCompliance, HeightKeepingRotationAloneWouldMoveTheFeetApart) {
  ReferenceTriple ref;
  ref.world_T_pelvis = pose({0, 0, 0.6}, 0.0);
  ref.world_T_rfoot = pose({0, -0.1, 0.05}, 0.0);
  ref.world_T_lfoot = pose({0, 0.1, 0.05}, 0.0);
  const PitchRoll imu{0.0, 0.3};
  const Eigen::Matrix3d R = compliance_rotation(imu, 0.5, 0.0);
  Eigen::Matrix3d Rt = R;
  Rt.row(2) << 0, 0, 1;
  const Eigen::Vector3d naive_rel =
      Rt * (ref.world_T_rfoot.translation() - ref.world_T_lfoot.translation());
  EXPECT_GT((naive_rel - Eigen::Vector3d(0, -0.2, 0)).norm(), 1e-3);
  // A pure roll: both feet slide sideways together, by the same amount (the pelvis shift).
  const ReferenceTriple t = comply_attitude(ref, imu, 0.5);
  const Eigen::Vector3d dr = t.world_T_rfoot.translation() - ref.world_T_rfoot.translation();
  const Eigen::Vector3d dl = t.world_T_lfoot.translation() - ref.world_T_lfoot.translation();
  EXPECT_LT((dr - dl).norm(), 1e-12);
  EXPECT_GT(std::abs(dr.y()), 0.05);  // roll 0.15 rad of legs 0.55 m long: ~0.08 m
  EXPECT_LT((pelvis_shift_m(ref, imu, 0.5) + dr).norm(), 1e-12);
}

TEST(AttitudeCompliance, PitchRollOfIgnoresYaw) {
  for (double yaw : {-2.0, 0.0, 1.0, 3.0}) {
    const PitchRoll pr = pitch_roll_of(pose({0, 0, 0}, yaw, 0.2, -0.1).linear());
    EXPECT_NEAR(pr.pitch_rad, 0.2, 1e-12);
    EXPECT_NEAR(pr.roll_rad, -0.1, 1e-12);
  }
}

TEST(AttitudeCompliance, Validation) {
  EXPECT_STREQ(validate(AttitudeComplianceParams{0.25, 0.02}), "");
  EXPECT_STRNE(validate(AttitudeComplianceParams{1.0, 0.02}), "");
  EXPECT_STRNE(validate(AttitudeComplianceParams{-0.1, 0.02}), "");
}

}  // namespace
}  // namespace stride::control
