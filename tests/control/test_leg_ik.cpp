// LegIk: geometry read from the model, round trips FK -> IK -> FK, and behaviour outside the
// workspace (reach and joint limits): flags, no NaN, limits respected, nearest pose.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <limits>
#include <random>

#include "stride/control/leg_ik.hpp"
#include "stride/control/robot_model.hpp"

namespace stride::control {
namespace {

using LegJoints = LegIk::LegJoints;

RobotModel load() { return RobotModel::from_urdf_file(STRIDE_BIPED_URDF); }

double pose_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

// FK through the full RobotModel (independent of LegIk's own product-of-exponentials FK).
Eigen::Isometry3d model_pelvis_T_sole(RobotModel& model, const LegIk& ik, const LegJoints& q_leg,
                                      int sole) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.num_joints());
  for (int i = 0; i < 6; ++i) q[ik.joint_indices()[i]] = q_leg[i];
  model.update(Eigen::Isometry3d::Identity(), q);
  return model.world_T_frame(sole);
}

LegJoints random_leg(const LegIk& ik, std::mt19937& rng, double margin) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  LegJoints q;
  for (int i = 0; i < 6; ++i) {
    const double lo = ik.lower_rad()[i] + margin, hi = ik.upper_rad()[i] - margin;
    q[i] = lo + u(rng) * (hi - lo);
  }
  return q;
}

bool within_limits(const LegIk& ik, const LegJoints& q) {
  return (q.array() >= ik.lower_rad().array()).all() && (q.array() <= ik.upper_rad().array()).all();
}

double weighted_cost(const LegIk& ik, const Eigen::Isometry3d& target, const LegJoints& q) {
  const Eigen::Isometry3d T = ik.pelvis_T_sole(q);
  const Eigen::AngleAxisd aa(target.linear() * T.linear().transpose());
  return (target.translation() - T.translation()).squaredNorm() +
         std::pow(LegIk::kOrientationWeight_m_rad * aa.angle(), 2);
}

TEST(LegIk, GeometryFromTheModel) {
  const RobotModel model = load();
  for (LegSide side : {LegSide::kLeft, LegSide::kRight}) {
    const LegIk ik(model, side);
    const double y = side == LegSide::kLeft ? 0.1 : -0.1;
    EXPECT_NEAR(ik.thigh_length_m(), 0.23, 1e-12);
    EXPECT_NEAR(ik.shank_length_m(), 0.23, 1e-12);
    EXPECT_TRUE(ik.pelvis_p_hip().isApprox(Eigen::Vector3d(0, y, -0.08), 1e-12));
    EXPECT_TRUE(ik.sole_p_ankle().isApprox(Eigen::Vector3d(0, 0, 0.055), 1e-12));
    EXPECT_EQ(ik.joint_indices()[0], side == LegSide::kLeft ? 0 : 6);
  }
}

TEST(LegIk, RejectsAWrongChain) {
  const RobotModel model = load();
  // Hip roll and hip pitch swapped: axes do not match the expected order.
  EXPECT_THROW(
      LegIk(model,
            {"l_hip_yaw", "l_hip_pitch", "l_hip_roll", "l_knee", "l_ankle_pitch", "l_ankle_roll"},
            "l_sole"),
      std::runtime_error);
  // A right-leg joint in a left-leg chain.
  EXPECT_THROW(
      LegIk(model,
            {"l_hip_yaw", "l_hip_roll", "l_hip_pitch", "r_knee", "l_ankle_pitch", "l_ankle_roll"},
            "l_sole"),
      std::runtime_error);
}

TEST(LegIk, RoundTripReachablePoses) {
  RobotModel model = load();
  std::mt19937 rng(1);
  for (LegSide side : {LegSide::kLeft, LegSide::kRight}) {
    const LegIk ik(model, side);
    const int sole = model.require_frame(side == LegSide::kLeft ? "l_sole" : "r_sole");
    double worst = 0.0;
    for (int sample = 0; sample < 500; ++sample) {
      const LegJoints q_true = random_leg(ik, rng, 1e-3);
      const Eigen::Isometry3d target = model_pelvis_T_sole(model, ik, q_true, sole);
      EXPECT_LE(pose_error(ik.pelvis_T_sole(q_true), target), 1e-12);  // both FKs agree
      LegJoints q;
      const IkStatus status = ik.solve(target, q);
      EXPECT_EQ(status, IkStatus::kOk) << "sample " << sample;
      const double err = pose_error(model_pelvis_T_sole(model, ik, q, sole), target);
      worst = std::max(worst, err);
      EXPECT_LE(err, 1e-9) << "sample " << sample;
      EXPECT_LE((q - q_true).cwiseAbs().maxCoeff(), 1e-6) << "sample " << sample;
    }
    std::printf("IK round trip worst pose error %.3g\n", worst);
  }
}

TEST(LegIk, SolveIntoWritesTheLegEntriesOnly) {
  RobotModel model = load();
  const LegIk ik(model, LegSide::kRight);
  std::mt19937 rng(2);
  const LegJoints q_true = random_leg(ik, rng, 1e-3);
  const Eigen::Isometry3d target = ik.pelvis_T_sole(q_true);
  Eigen::VectorXd q = Eigen::VectorXd::Constant(12, 0.123);
  EXPECT_EQ(ik.solve_into(target, q), IkStatus::kOk);
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(q[i], 0.123);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(q[6 + i], q_true[i], 1e-6);
}

TEST(LegIk, OutOfReachGivesStraightLegTowardsTheTarget) {
  const RobotModel model = load();
  const LegIk ik(model, LegSide::kLeft);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double reach = ik.thigh_length_m() + ik.shank_length_m();
  for (int sample = 0; sample < 200; ++sample) {
    // Foot flat (small tilt), ankle 0.47..0.8 m from the hip, within the hip's cone below it.
    Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
    target.linear() = (Eigen::AngleAxisd(0.1 * u(rng), Eigen::Vector3d::UnitX()) *
                       Eigen::AngleAxisd(0.1 * u(rng), Eigen::Vector3d::UnitY()))
                          .toRotationMatrix();
    const Eigen::Vector3d dir = Eigen::Vector3d(0.2 * u(rng), 0.1 * u(rng), -1.0).normalized();
    const double dist = reach + 0.01 + 0.3 * (u(rng) + 1.0) / 2.0;
    const Eigen::Vector3d ankle = ik.pelvis_p_hip() + dist * dir;
    target.translation() = ankle - target.linear() * ik.sole_p_ankle();

    LegJoints q;
    const IkStatus status = ik.solve(target, q);
    ASSERT_TRUE(reach_clamped(status)) << "sample " << sample;
    ASSERT_TRUE(q.allFinite());
    EXPECT_TRUE(within_limits(ik, q));
    if (joint_limit_clamped(status)) continue;  // then the refinement decides (test below)
    EXPECT_NEAR(q[3], 0.0, 1e-12);              // straight knee
    const Eigen::Isometry3d got = ik.pelvis_T_sole(q);
    // Orientation exact; ankle on the hip->target ray at full reach: the nearest reachable point.
    EXPECT_LE((got.linear() - target.linear()).cwiseAbs().maxCoeff(), 1e-9);
    const Eigen::Vector3d got_ankle = got * ik.sole_p_ankle();
    EXPECT_NEAR((got_ankle - ik.pelvis_p_hip()).norm(), reach, 1e-9);
    EXPECT_LE((got_ankle - (ik.pelvis_p_hip() + reach * dir)).norm(), 1e-9);
  }
}

TEST(LegIk, DegenerateTargetsStayFinite) {
  const RobotModel model = load();
  const LegIk ik(model, LegSide::kLeft);
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  LegJoints q;
  // Ankle exactly at the hip centre, far above, far behind.
  for (const Eigen::Vector3d& ankle :
       {ik.pelvis_p_hip(), Eigen::Vector3d(0, 0.1, 5.0), Eigen::Vector3d(-3, 0, 0),
        Eigen::Vector3d(0, 0.1, -0.08 - 0.46)}) {
    target.translation() = ankle - ik.sole_p_ankle();
    const IkStatus status = ik.solve(target, q);
    EXPECT_TRUE(q.allFinite());
    EXPECT_TRUE(within_limits(ik, q));
    (void)status;
  }
  // A non-finite target is refused, the output stays a valid posture.
  target.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ik.solve(target, q), IkStatus::kInvalidTarget);
  EXPECT_TRUE(q.allFinite());
  EXPECT_TRUE(within_limits(ik, q));
  target.translation().x() = 0.0;
  // The straight leg itself is reachable exactly (knee at its lower limit 0).
  target.translation() = Eigen::Vector3d(0, 0.1, -0.08 - 0.46) - ik.sole_p_ankle();
  EXPECT_EQ(ik.solve(target, q), IkStatus::kOk);
  EXPECT_LE(pose_error(ik.pelvis_T_sole(q), target), 1e-9);
}

TEST(LegIk, JointLimitsAreRespectedAndTheFootIsAsCloseAsPossible) {
  const RobotModel model = load();
  const LegIk ik(model, LegSide::kLeft);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> n01;
  int limited = 0;
  for (int sample = 0; sample < 300; ++sample) {
    // Joint angles up to 0.6 rad beyond the limits on random joints: a reachable pose, but
    // not within limits.
    LegJoints q_out = random_leg(ik, rng, 0.0);
    for (int i = 0; i < 6; ++i) {
      if (u(rng) < 0.3)
        q_out[i] =
            u(rng) < 0.5 ? ik.lower_rad()[i] - 0.6 * u(rng) : ik.upper_rad()[i] + 0.6 * u(rng);
    }
    q_out[3] = std::max(q_out[3], 0.05);  // keep the knee on the solvable (bent-forward) branch
    const Eigen::Isometry3d target = ik.pelvis_T_sole(q_out);
    LegJoints q;
    const IkStatus status = ik.solve(target, q);
    ASSERT_TRUE(q.allFinite());
    ASSERT_TRUE(within_limits(ik, q)) << q.transpose();
    if (!joint_limit_clamped(status)) {
      EXPECT_LE(pose_error(ik.pelvis_T_sole(q), target), 1e-9);
      continue;
    }
    ++limited;
    // Better than clamping the exact solution, and locally optimal inside the limits.
    LegJoints q_clamped = q_out.cwiseMax(ik.lower_rad()).cwiseMin(ik.upper_rad());
    const double cost = weighted_cost(ik, target, q);
    EXPECT_LE(cost, weighted_cost(ik, target, q_clamped) + 1e-15);
    for (int trial = 0; trial < 50; ++trial) {
      LegJoints dq;
      for (int i = 0; i < 6; ++i) dq[i] = 1e-3 * n01(rng);
      const LegJoints q_near = (q + dq).cwiseMax(ik.lower_rad()).cwiseMin(ik.upper_rad());
      EXPECT_GE(weighted_cost(ik, target, q_near), cost - 1e-12) << "sample " << sample;
    }
  }
  EXPECT_GT(limited, 100);
}

TEST(LegIk, RandomPosesNeverProduceNaN) {
  const RobotModel model = load();
  const LegIk ik(model, LegSide::kRight);
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int sample = 0; sample < 2000; ++sample) {
    Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
    target.linear() =
        Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    target.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng) - 0.5);
    LegJoints q;
    const IkStatus status = ik.solve(target, q);
    ASSERT_TRUE(q.allFinite()) << "sample " << sample;
    ASSERT_TRUE(within_limits(ik, q));
    if (status == IkStatus::kOk) {
      EXPECT_LE(pose_error(ik.pelvis_T_sole(q), target), 1e-9);
    }
  }
}

TEST(LegIk, SoleJacobianAndJointVelocities) {
  const RobotModel model = load();
  const LegIk ik(model, LegSide::kLeft);
  std::mt19937 rng(13);
  const double h = 1e-6;
  for (int sample = 0; sample < 20; ++sample) {
    const LegJoints q = random_leg(ik, rng, 0.05);
    LegIk::LegJacobian J;
    ik.sole_jacobian(q, J);
    for (int i = 0; i < 6; ++i) {
      LegJoints qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const Eigen::Isometry3d Tp = ik.pelvis_T_sole(qp), Tm = ik.pelvis_T_sole(qm);
      const Eigen::AngleAxisd aa(Tp.linear() * Tm.linear().transpose());
      Eigen::Matrix<double, 6, 1> fd;
      fd << (Tp.translation() - Tm.translation()) / (2 * h), aa.angle() * aa.axis() / (2 * h);
      EXPECT_LE((J.col(i) - fd).cwiseAbs().maxCoeff(), 1e-7);
    }
    const Eigen::Matrix<double, 6, 1> twist = J * LegJoints::Ones();
    LegJoints qdot;
    ASSERT_TRUE(ik.joint_velocities(q, twist, qdot));
    EXPECT_LE((qdot - LegJoints::Ones()).cwiseAbs().maxCoeff(), 1e-6);
  }
  // Straight knee: singular, reported, zero output.
  LegJoints qdot;
  EXPECT_FALSE(ik.joint_velocities(LegJoints::Zero(), Eigen::Matrix<double, 6, 1>::Ones(), qdot));
  EXPECT_TRUE(qdot.isZero());
}

}  // namespace
}  // namespace stride::control
