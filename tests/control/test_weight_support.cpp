// WeightSupport (control/weight_support.hpp): the torques it returns, read back through the legs'
// Jacobians, must be those of a robot at rest on its soles: the ground wrenches they imply balance
// gravity on the floating base, are pure pushes at a CoP inside each loaded sole, and put the
// whole weight's CoP under the CoM (or ahead of it on the DCM, for a moving CoM).
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

#include "stride/control/robot_model.hpp"
#include "stride/control/weight_support.hpp"

namespace stride::control {
namespace {

constexpr int kJoints = 12;

struct Bench {
  Bench() : model(RobotModel::from_urdf_file(STRIDE_BIPED_URDF)) {
    model.update(Eigen::Isometry3d::Identity(), Eigen::VectorXd::Zero(kJoints));
    pelvis_R_imu = model.world_T_frame(model.require_frame("imu_link")).linear();
    sole = {model.require_frame("l_sole"), model.require_frame("r_sole")};
  }
  WeightSupport support(double gain = 0.0) const {
    WeightSupportParams p;
    p.com_velocity_gain = gain;
    return WeightSupport(model, {"l_sole", "r_sole"}, "imu_link", p);
  }
  // The IMU attitude that puts the pelvis at world_R_pelvis.
  Eigen::Quaterniond imu(const Eigen::Matrix3d& world_R_pelvis) const {
    return Eigen::Quaterniond(world_R_pelvis * pelvis_R_imu);
  }

  // The ground wrench on each sole ([f; moment about the sole origin], world) that the joint
  // torques imply: each leg's six joints see tau = g - J_leg^T w.
  std::array<Eigen::Matrix<double, 6, 1>, 2> implied_wrenches(const Eigen::VectorXd& q,
                                                              const Eigen::Matrix3d& world_R_pelvis,
                                                              const Eigen::VectorXd& tau) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = world_R_pelvis;
    model.update(T, q);
    Eigen::VectorXd g(6 + kJoints);
    model.gravity_torques(g);
    std::array<Eigen::Matrix<double, 6, 1>, 2> w{};
    for (int i = 0; i < 2; ++i) {
      Eigen::MatrixXd J(6, 6 + kJoints);
      model.frame_jacobian(sole[i], J);
      const Eigen::Matrix<double, 6, 6> J_leg = J.block<6, 6>(0, 6 + 6 * i);
      const Eigen::Matrix<double, 6, 1> rhs = g.segment<6>(6 + 6 * i) - tau.segment<6>(6 * i);
      w[i] = J_leg.transpose().partialPivLu().solve(rhs);
    }
    return w;
  }
  // Base rows of g - sum J_base^T w: zero when the wrenches hold the robot at rest.
  Eigen::Matrix<double, 6, 1> base_imbalance(const std::array<Eigen::Matrix<double, 6, 1>, 2>& w) {
    Eigen::VectorXd g(6 + kJoints);
    model.gravity_torques(g);
    Eigen::Matrix<double, 6, 1> r = g.head<6>();
    for (int i = 0; i < 2; ++i) {
      Eigen::MatrixXd J(6, 6 + kJoints);
      model.frame_jacobian(sole[i], J);
      r -= J.leftCols<6>().transpose() * w[i];
    }
    return r;
  }
  // Where a wrench's force acts on the sole plane (sole frame x, y), and its torque about the
  // vertical through that point.
  Eigen::Vector2d cop_sole(int i, const Eigen::Matrix<double, 6, 1>& w) const {
    const Eigen::Matrix3d R = model.world_T_frame(sole[i]).linear();
    const Eigen::Vector3d f = R.transpose() * w.head<3>();
    const Eigen::Vector3d m = R.transpose() * w.tail<3>();
    return {-m.y() / f.z(), m.x() / f.z()};
  }
  Eigen::Vector2d cop_world(int i, const Eigen::Matrix<double, 6, 1>& w) const {
    const Eigen::Vector2d c = cop_sole(i, w);
    return (model.world_T_frame(sole[i]) * Eigen::Vector3d(c.x(), c.y(), 0.0)).head<2>();
  }

  RobotModel model;
  Eigen::Matrix3d pelvis_R_imu;
  std::array<int, 2> sole{};
};

// Standing postures: bent knees, the pelvis level, feet flat and a little apart.
Eigen::VectorXd standing(double knee, double lean = 0.0, double roll = 0.0) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(kJoints);
  for (int s = 0; s < 2; ++s) {
    q[6 * s + 1] = roll;
    q[6 * s + 2] = -0.55 * knee + lean;
    q[6 * s + 3] = knee;
    q[6 * s + 4] = -0.45 * knee - lean;
    q[6 * s + 5] = -roll;
  }
  return q;
}

TEST(WeightSupport, TorquesHoldTheRobotAtRestWithTheCopUnderTheCom) {
  Bench b;
  WeightSupport ws = b.support();
  const Eigen::VectorXd dq = Eigen::VectorXd::Zero(kJoints);
  const double weight_N = b.model.total_mass() * RobotModel::kStandardGravity_m_s2;
  for (const Eigen::VectorXd& q :
       {standing(1.0), standing(1.6, 0.1), standing(0.6, -0.05, 0.04), standing(2.0, 0.2)}) {
    Eigen::VectorXd tau(kJoints);
    const WeightSupportResult& r =
        ws.compute(q, dq, b.imu(Eigen::Matrix3d::Identity()), {150.0, 150.0}, tau);
    ASSERT_TRUE(r.ok);
    EXPECT_EQ(r.loaded_feet, 2);
    EXPECT_EQ(r.cop_clamp_m, 0.0);
    const auto w = b.implied_wrenches(q, Eigen::Matrix3d::Identity(), tau);
    EXPECT_LT(b.base_imbalance(w).norm(), 1e-6) << "not at rest, knee " << q[3];
    EXPECT_NEAR(w[0](2) + w[1](2), weight_N, 1e-6);
    Eigen::Vector2d cop = Eigen::Vector2d::Zero();
    for (int i = 0; i < 2; ++i) {
      EXPECT_GT(w[i](2), 0.0);                        // pushes, never pulls
      EXPECT_NEAR(w[i].head<2>().norm(), 0.0, 1e-6);  // no friction needed
      const Eigen::Vector2d c = b.cop_sole(i, w[i]);
      EXPECT_LE(std::abs(c.x()), 0.11 + 1e-9);
      EXPECT_LE(std::abs(c.y()), 0.055 + 1e-9);
      cop += w[i](2) / weight_N * b.cop_world(i, w[i]);
    }
    EXPECT_NEAR((cop - r.com_world_m.head<2>()).norm(), 0.0, 1e-6);
  }
}

// The model CoM's error (heading frame) moves the whole weight's CoP by that error turned with
// the pelvis' heading.
TEST(WeightSupport, AComOffsetMovesTheCopWithTheHeading) {
  Bench b;
  WeightSupport ws = b.support();
  const Eigen::VectorXd q = standing(1.2);
  const Eigen::VectorXd dq = Eigen::VectorXd::Zero(kJoints);
  const double weight_N = b.model.total_mass() * RobotModel::kStandardGravity_m_s2;
  const double heading = 0.6;
  const Eigen::Matrix3d world_R_pelvis =
      Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector2d offset(0.02, -0.01);
  const SoleContacts both{{true, true}, 0};
  Eigen::VectorXd tau(kJoints);
  const WeightSupportResult& r =
      ws.compute_with_contacts(q, dq, b.imu(world_R_pelvis), both, offset, tau);
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.cop_clamp_m, 0.0);
  const auto w = b.implied_wrenches(q, world_R_pelvis, tau);
  // The model is at rest only up to the moment of its weight about the offset: that is the point.
  EXPECT_NEAR(b.base_imbalance(w).norm(), weight_N * offset.norm(), 1e-6);
  EXPECT_NEAR(w[0](2) + w[1](2), weight_N, 1e-6);
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();
  for (int i = 0; i < 2; ++i) cop += w[i](2) / weight_N * b.cop_world(i, w[i]);
  const Eigen::Vector2d expected = r.com_world_m.head<2>() + Eigen::Rotation2Dd(heading) * offset;
  EXPECT_NEAR((cop - expected).norm(), 0.0, 1e-6);
  Eigen::VectorXd nan_offset_tau(kJoints);
  EXPECT_FALSE(ws.compute_with_contacts(q, dq, b.imu(world_R_pelvis), both,
                                        Eigen::Vector2d(std::nan(""), 0.0), nan_offset_tau)
                   .ok);
}

TEST(WeightSupport, OneLoadedFootCarriesEverythingAndNoFootOnlyTheLegs) {
  Bench b;
  WeightSupport ws = b.support();
  const Eigen::VectorXd q = standing(1.0);
  const Eigen::VectorXd dq = Eigen::VectorXd::Zero(kJoints);
  Eigen::VectorXd tau(kJoints);
  ASSERT_TRUE(ws.compute(q, dq, b.imu(Eigen::Matrix3d::Identity()), {0.0, 250.0}, tau).ok);
  auto w = b.implied_wrenches(q, Eigen::Matrix3d::Identity(), tau);
  EXPECT_LT(w[0].norm(), 1e-6);  // the lifted leg holds up its own links only
  EXPECT_NEAR(w[1](2), b.model.total_mass() * RobotModel::kStandardGravity_m_s2, 1e-6);

  // Hanging (a gantry): each leg holds its own links, nothing is pushed into the ground.
  ASSERT_TRUE(ws.compute(q, dq, b.imu(Eigen::Matrix3d::Identity()), {5.0, 3.0}, tau).ok);
  w = b.implied_wrenches(q, Eigen::Matrix3d::Identity(), tau);
  EXPECT_LT(w[0].norm() + w[1].norm(), 1e-6);
}

TEST(WeightSupport, ACopOutsideTheSolesIsClampedToTheirEdge) {
  Bench b;
  WeightSupport ws = b.support();
  const Eigen::VectorXd q = standing(1.0);
  // The whole robot pitched forward by 0.4 rad about the feet: the CoM is far ahead of the toes.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()).toRotationMatrix();
  Eigen::VectorXd tau(kJoints);
  const WeightSupportResult& r =
      ws.compute(q, Eigen::VectorXd::Zero(kJoints), b.imu(R), {150.0, 150.0}, tau);
  ASSERT_TRUE(r.ok);
  EXPECT_GT(r.cop_clamp_m, 0.05);
  const auto w = b.implied_wrenches(q, R, tau);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(b.cop_sole(i, w[i]).x(), 0.11, 1e-6);  // on the toe edge, no further
  }
}

TEST(WeightSupport, AMovingComPutsTheCopAheadOnTheDcm) {
  Bench b;
  WeightSupport still = b.support(0.0), dcm = b.support(1.0);
  const Eigen::VectorXd q = standing(1.0);
  // Both ankles pitching: the legs rotate about the ankles, feet flat, the body moves forward.
  Eigen::VectorXd dq = Eigen::VectorXd::Zero(kJoints);
  dq[4] = dq[10] = -0.2;
  Eigen::VectorXd tau(kJoints), tau0(kJoints);
  const Eigen::Quaterniond level = b.imu(Eigen::Matrix3d::Identity());
  const WeightSupportResult r = dcm.compute(q, dq, level, {150.0, 150.0}, tau);
  ASSERT_TRUE(still.compute(q, dq, level, {150.0, 150.0}, tau0).ok);
  ASSERT_TRUE(r.ok);
  EXPECT_GT(std::abs(r.com_velocity_mps.x()), 0.02);
  // The sign of the CoM's motion follows the ankles' convention; the CoP leads it either way.
  const auto w = b.implied_wrenches(q, Eigen::Matrix3d::Identity(), tau);
  const double height_m = r.com_world_m.z() - b.model.world_T_frame(b.sole[0]).translation().z();
  const double omega = std::sqrt(b.model.gravity().norm() / height_m);
  const auto w0 = b.implied_wrenches(q, Eigen::Matrix3d::Identity(), tau0);
  const double weight_N = w[0](2) + w[1](2);
  const double cop_x =
      (w[0](2) * b.cop_world(0, w[0]).x() + w[1](2) * b.cop_world(1, w[1]).x()) / weight_N;
  const double cop0_x =
      (w0[0](2) * b.cop_world(0, w0[0]).x() + w0[1](2) * b.cop_world(1, w0[1]).x()) / weight_N;
  EXPECT_NEAR(cop0_x, r.com_world_m.x(), 1e-6);
  // The CoM velocity with the sole held still, by finite differences of the CoM seen from the sole.
  auto com_in_sole = [&](const Eigen::VectorXd& qq) {
    b.model.update(Eigen::Isometry3d::Identity(), qq);
    return Eigen::Vector3d(b.model.world_T_frame(b.sole[0]).inverse() * b.model.com_world());
  };
  const double h = 1e-6;
  const Eigen::Vector3d v_sole = (com_in_sole(q + h * dq) - com_in_sole(q - h * dq)) / (2 * h);
  b.model.update(Eigen::Isometry3d::Identity(), q);
  const Eigen::Vector3d v = b.model.world_T_frame(b.sole[0]).linear() * v_sole;
  EXPECT_NEAR((v - r.com_velocity_mps).norm(), 0.0, 1e-6);
  EXPECT_NEAR(cop_x - cop0_x, r.com_velocity_mps.x() / omega, 1e-6);
}

// Without the IMU: the attitude that puts a sole level gives the statics of the true attitude
// whenever that sole really is level (whatever the heading: gravity alone enters them).
TEST(WeightSupport, ALevelSoleStandsInForTheImu) {
  Bench b;
  WeightSupport ws = b.support();
  const Eigen::VectorXd dq = Eigen::VectorXd::Zero(kJoints);
  // The pelvis pitched or rolled in the world (and turned), the hips bent back so that both soles
  // stay level.
  for (const auto& [pitch, roll] :
       {std::pair{-0.3, 0.0}, std::pair{0.2, 0.0}, std::pair{0.0, -0.1}, std::pair{0.0, 0.08}}) {
    Eigen::VectorXd q = standing(1.2);
    for (int leg = 0; leg < 2; ++leg) {
      q[6 * leg + 1] -= roll;
      q[6 * leg + 2] -= pitch;
    }
    const Eigen::Matrix3d world_R_pelvis = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                                            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                               .toRotationMatrix();
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = world_R_pelvis;
    b.model.update(T, q);
    for (int side = 0; side < 2; ++side) {
      ASSERT_NEAR(b.model.world_T_frame(b.sole[side]).linear()(2, 2), 1.0, 1e-9);  // the premise
    }
    for (int side = 0; side < 2; ++side) {
      const Eigen::Quaterniond level = ws.attitude_with_sole_level(q, side);
      Eigen::VectorXd tau_true(kJoints), tau_level(kJoints);
      ASSERT_TRUE(ws.compute(q, dq, b.imu(world_R_pelvis), {150.0, 150.0}, tau_true).ok);
      ASSERT_TRUE(ws.compute(q, dq, level, {150.0, 150.0}, tau_level).ok);
      EXPECT_LT((tau_true - tau_level).norm(), 1e-6) << "pitch " << pitch << " roll " << roll;
      T.linear() = level.toRotationMatrix() * b.pelvis_R_imu.transpose();
      b.model.update(T, q);
      EXPECT_NEAR(b.model.world_T_frame(b.sole[side]).linear()(2, 2), 1.0, 1e-9);
    }
  }
  EXPECT_TRUE(
      ws.attitude_with_sole_level(standing(1.0), 2).isApprox(Eigen::Quaterniond::Identity()));
  Eigen::VectorXd bad = standing(1.0);
  bad[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(ws.attitude_with_sole_level(bad, 0).isApprox(Eigen::Quaterniond::Identity()));
}

// Without the F/T sensors: the feet on the ground are the soles at the lowest height, and the
// support computed on them is the one the loads would have given.
TEST(WeightSupport, TheSolesHeightsStandInForTheFootLoads) {
  Bench b;
  WeightSupport ws = b.support(1.0);
  const Eigen::Quaterniond level = b.imu(Eigen::Matrix3d::Identity());
  const Eigen::VectorXd q = standing(1.0);
  SoleContacts both = ws.contacts_from_kinematics(q, level);
  EXPECT_TRUE(both.loaded[0]);
  EXPECT_TRUE(both.loaded[1]);
  // The left knee bent further lifts the left sole (several cm): the right one carries the robot.
  Eigen::VectorXd lifted = q;
  lifted[2] -= 0.25;
  lifted[3] += 0.5;
  lifted[4] -= 0.25;
  const SoleContacts right = ws.contacts_from_kinematics(lifted, level);
  EXPECT_FALSE(right.loaded[0]);
  EXPECT_TRUE(right.loaded[1]);
  EXPECT_EQ(right.still, 1);
  Eigen::VectorXd dq = Eigen::VectorXd::Zero(kJoints);
  dq[3] = 0.4;  // moving: the CoM velocity is measured about the still sole
  Eigen::VectorXd tau_loads(kJoints), tau_kin(kJoints);
  ASSERT_TRUE(ws.compute(lifted, dq, level, {0.0, 250.0}, tau_loads).ok);
  ASSERT_TRUE(
      ws.compute_with_contacts(lifted, dq, level, right, Eigen::Vector2d::Zero(), tau_kin).ok);
  EXPECT_LT((tau_loads - tau_kin).norm(), 1e-9);
  // A sole a few millimetres up, within contact_height_tol_m (1 cm), still counts as on the ground.
  Eigen::VectorXd hover = q;
  hover[3] += 0.03;
  hover[2] -= 0.015;
  hover[4] -= 0.015;
  b.model.update(Eigen::Isometry3d::Identity(), hover);
  const double dz_m = b.model.world_T_frame(b.sole[0]).translation().z() -
                      b.model.world_T_frame(b.sole[1]).translation().z();
  EXPECT_GT(dz_m, 0.002);
  EXPECT_LT(dz_m, 0.01);
  const SoleContacts near = ws.contacts_from_kinematics(hover, level);
  EXPECT_TRUE(near.loaded[0]);
  EXPECT_TRUE(near.loaded[1]);
  EXPECT_EQ(near.still, 1);
  Eigen::VectorXd bad = q;
  bad[0] = std::numeric_limits<double>::infinity();
  const SoleContacts none = ws.contacts_from_kinematics(bad, level);
  EXPECT_FALSE(none.loaded[0] || none.loaded[1]);
}

TEST(WeightSupport, NonFiniteOrMissizedInputsGiveNothing) {
  Bench b;
  WeightSupport ws = b.support(1.0);
  const Eigen::Quaterniond level = b.imu(Eigen::Matrix3d::Identity());
  Eigen::VectorXd q = standing(1.0), dq = Eigen::VectorXd::Zero(kJoints), tau(kJoints);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  tau.setConstant(3.0);
  q[3] = nan;
  EXPECT_FALSE(ws.compute(q, dq, level, {150.0, 150.0}, tau).ok);
  EXPECT_EQ(tau.norm(), 0.0);
  q = standing(1.0);
  dq[2] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(ws.compute(q, dq, level, {150.0, 150.0}, tau).ok);
  dq.setZero();
  EXPECT_FALSE(ws.compute(q, dq, level, {nan, 150.0}, tau).ok);
  EXPECT_FALSE(ws.compute(q, dq, Eigen::Quaterniond(0, 0, 0, 0), {150.0, 150.0}, tau).ok);
  Eigen::VectorXd short_tau(3);
  EXPECT_FALSE(ws.compute(q, dq, level, {150.0, 150.0}, short_tau).ok);
  EXPECT_TRUE(ws.compute(q, dq, level, {150.0, 150.0}, tau).ok);
}

// A joint whose drive delivers nothing is spared: the feet's ground forces change until it needs
// no torque, the robot still at rest on pushes inside its soles and within friction.
TEST(WeightSupport, ALostJointNeedsNoTorqueWhileTheOtherFootTakesTheDifference) {
  Bench b;
  WeightSupport ws = b.support();
  const Eigen::VectorXd dq = Eigen::VectorXd::Zero(kJoints);
  const SoleContacts both{{true, true}, 0};
  const double weight_N = b.model.total_mass() * RobotModel::kStandardGravity_m_s2;
  int checked = 0;
  for (const Eigen::VectorXd& q : {standing(1.2, 0.1), standing(1.6, -0.05, 0.04)}) {
    for (const char* name : {"l_ankle_pitch", "l_knee", "l_hip_pitch", "r_ankle_roll", "r_hip_roll",
                             "r_ankle_pitch"}) {
      const int j = b.model.require_joint(name);
      Eigen::VectorXd nominal(kJoints);
      ASSERT_TRUE(ws.compute_with_contacts(q, dq, b.imu(Eigen::Matrix3d::Identity()), both,
                                           Eigen::Vector2d::Zero(), nominal)
                      .ok);
      Eigen::VectorXd tau(kJoints);
      const WeightSupportResult& r =
          ws.compute_with_contacts(q, dq, b.imu(Eigen::Matrix3d::Identity()), both,
                                   Eigen::Vector2d::Zero(), tau, joint_bit(j));
      ASSERT_TRUE(r.ok);
      if (std::abs(nominal[j]) < 0.2) continue;  // nothing to spare at this posture
      ++checked;
      EXPECT_DOUBLE_EQ(r.redistribution, 1.0) << name;
      EXPECT_LT(std::abs(tau[j]), 1e-2) << name << " still needs " << tau[j];
      EXPECT_LT(r.lost_torque_Nm, 1e-2) << name;
      const auto w = b.implied_wrenches(q, Eigen::Matrix3d::Identity(), tau);
      EXPECT_LT(b.base_imbalance(w).norm(), 1e-2) << "not at rest without " << name;
      EXPECT_NEAR(w[0](2) + w[1](2), weight_N, 1e-2);
      for (int i = 0; i < 2; ++i) {
        EXPECT_GT(w[i](2), 0.0) << name;
        const Eigen::Vector2d c = b.cop_sole(i, w[i]);
        EXPECT_LE(std::abs(c.x()), 0.11 + 1e-6) << name;
        EXPECT_LE(std::abs(c.y()), 0.055 + 1e-6) << name;
        EXPECT_LE(w[i].head<2>().norm(), 0.5 * w[i](2) + 1e-6) << name;
      }
    }
  }
  EXPECT_GE(checked, 6);  // the postures load the joints
}

// On one foot a lost joint of the stance leg has no static alternative, and one of the lifted leg
// carries only its own links: nothing is redistributed, the torques are the nominal ones.
TEST(WeightSupport, OnOneFootALostJointChangesNothing) {
  Bench b;
  WeightSupport ws = b.support();
  const Eigen::VectorXd q = standing(1.2, 0.1);
  const Eigen::VectorXd dq = Eigen::VectorXd::Zero(kJoints);
  const SoleContacts left{{true, false}, 0};
  Eigen::VectorXd nominal(kJoints);
  Eigen::VectorXd tau(kJoints);
  ASSERT_TRUE(ws.compute_with_contacts(q, dq, b.imu(Eigen::Matrix3d::Identity()), left,
                                       Eigen::Vector2d::Zero(), nominal)
                  .ok);
  for (const char* name : {"l_ankle_pitch", "r_knee"}) {
    const int j = b.model.require_joint(name);
    const WeightSupportResult& r =
        ws.compute_with_contacts(q, dq, b.imu(Eigen::Matrix3d::Identity()), left,
                                 Eigen::Vector2d::Zero(), tau, joint_bit(j));
    ASSERT_TRUE(r.ok);
    EXPECT_EQ(r.redistribution, 0.0) << name;
    EXPECT_LT((tau - nominal).norm(), 1e-12) << name;
    EXPECT_NEAR(r.lost_torque_Nm, std::abs(nominal[j]), 1e-12) << name;
  }
}

// Positions that stopped coming, found again from the closed chain through the ground: the feet
// stay where they were, so the other leg's measured joints fix the sole the lost joints carry;
// exact for half a leg out of reach at once (knee and both ankle joints), with no IMU.
TEST(WeightSupport, UnknownPositionsComeBackFromTheClosedChain) {
  Bench b;
  WeightSupport ws = b.support();
  const int l_knee = b.model.require_joint("l_knee");
  const int l_ankle_pitch = b.model.require_joint("l_ankle_pitch");
  const int l_ankle_roll = b.model.require_joint("l_ankle_roll");
  const int r_hip_roll = b.model.require_joint("r_hip_roll");
  const JointSet lower_left =
      joint_bit(l_knee) | joint_bit(l_ankle_pitch) | joint_bit(l_ankle_roll);
  // Recorded while every joint answered; the lost joints' last replies are then 0.15 rad off.
  const Eigen::VectorXd truth = standing(0.8, 0.1, 0.03);
  const Eigen::Isometry3d left_T_right = ws.left_T_right_sole(truth);
  for (const JointSet unknown : {lower_left, joint_bit(r_hip_roll)}) {
    Eigen::VectorXd q = truth;
    for (int j = 0; j < kJoints; ++j) {
      if (unknown & joint_bit(j)) q[j] += 0.15;  // the last replies, since moved on
    }
    ASSERT_TRUE(ws.fit_unknown_by_closure(q, left_T_right, unknown));
    EXPECT_LT((q - truth).norm(), 1e-6);
  }
  // Unknown joints in both legs (nothing measured to hold the chain), or none: no fit.
  Eigen::VectorXd q = truth;
  EXPECT_FALSE(ws.fit_unknown_by_closure(q, left_T_right, lower_left | joint_bit(r_hip_roll)));
  EXPECT_FALSE(ws.fit_unknown_by_closure(q, left_T_right, 0));
  EXPECT_EQ(q, truth);
  q[l_knee] = std::nan("");
  EXPECT_FALSE(ws.fit_unknown_by_closure(q, left_T_right, lower_left));
}

// A foot that landed after its joints stopped answering: flat on the ground the other foot stands
// on, which fixes its height and tilt, so up to three unknown joints of the leg come back; a hip
// yaw turns the sole within the ground and keeps its last position.
TEST(WeightSupport, UnknownPositionsComeBackFromTheGroundBothSolesStandOn) {
  Bench b;
  WeightSupport ws = b.support();
  const int l_hip_yaw = b.model.require_joint("l_hip_yaw");
  const int l_knee = b.model.require_joint("l_knee");
  const int l_ankle_pitch = b.model.require_joint("l_ankle_pitch");
  const int l_ankle_roll = b.model.require_joint("l_ankle_roll");
  const int r_hip_roll = b.model.require_joint("r_hip_roll");
  const Eigen::VectorXd truth = standing(0.8, 0.1, 0.03);
  const JointSet lower_left =
      joint_bit(l_knee) | joint_bit(l_ankle_pitch) | joint_bit(l_ankle_roll);
  for (const JointSet unknown : {joint_bit(l_knee), lower_left, joint_bit(r_hip_roll)}) {
    Eigen::VectorXd q = truth;
    for (int j = 0; j < kJoints; ++j) {
      if (unknown & joint_bit(j)) q[j] += 0.1;
    }
    ASSERT_TRUE(ws.fit_unknown_by_ground(q, unknown));
    EXPECT_LT((q - truth).norm(), 1e-6);
  }
  Eigen::VectorXd q = truth;
  q[l_hip_yaw] += 0.1;
  ASSERT_TRUE(ws.fit_unknown_by_ground(q, joint_bit(l_hip_yaw)));
  EXPECT_NEAR(q[l_hip_yaw], truth[l_hip_yaw] + 0.1, 1e-9);
  // The other sole on its edge (rolled 0.2 rad): no knee of this leg puts the soles on one
  // plane; nothing changes.
  Eigen::VectorXd stepped = truth;
  stepped[b.model.require_joint("r_ankle_roll")] += 0.2;
  q = stepped;
  EXPECT_FALSE(ws.fit_unknown_by_ground(q, joint_bit(l_knee)));
  EXPECT_EQ(q, stepped);
  EXPECT_FALSE(ws.fit_unknown_by_ground(q, lower_left | joint_bit(r_hip_roll)));
  EXPECT_FALSE(ws.fit_unknown_by_ground(q, 0));
  q[l_knee] = std::nan("");
  EXPECT_FALSE(ws.fit_unknown_by_ground(q, joint_bit(l_knee)));
}

// A foot that touches without carrying counts for the chain through the ground, not as a load.
TEST(WeightSupport, AFootTouchesBelowTheLoadThatCarries) {
  Bench b;
  const WeightSupport s = b.support();
  const WeightSupportParams p;
  const double light_N = 0.5 * (p.contact_touch_N + p.contact_min_N);
  const SoleContacts carrying = s.contacts_from_loads({300.0, light_N});
  EXPECT_TRUE(carrying.loaded[0]);
  EXPECT_FALSE(carrying.loaded[1]);
  const SoleContacts touching = s.contacts_touching({300.0, light_N});
  EXPECT_TRUE(touching.loaded[0]);
  EXPECT_TRUE(touching.loaded[1]);
  EXPECT_EQ(touching.still, 0);  // the loaded foot stays the one held still
  const SoleContacts lifted = s.contacts_touching({300.0, 0.5 * p.contact_touch_N});
  EXPECT_FALSE(lifted.loaded[1]);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(s.contacts_touching({nan, 300.0}).loaded[0]);
}

TEST(WeightSupport, RejectsBadParametersAndUnknownFrames) {
  Bench b;
  WeightSupportParams p;
  p.foot_length_m = 0.0;
  EXPECT_THROW(WeightSupport(b.model, {"l_sole", "r_sole"}, "imu_link", p), std::invalid_argument);
  p = {};
  p.com_velocity_gain = -1.0;
  EXPECT_THROW(WeightSupport(b.model, {"l_sole", "r_sole"}, "imu_link", p), std::invalid_argument);
  p = {};
  p.friction_coefficient = 0.0;
  EXPECT_THROW(WeightSupport(b.model, {"l_sole", "r_sole"}, "imu_link", p), std::invalid_argument);
  p = {};
  p.contact_touch_N = p.contact_min_N + 1.0;
  EXPECT_THROW(WeightSupport(b.model, {"l_sole", "r_sole"}, "imu_link", p), std::invalid_argument);
  EXPECT_THROW(WeightSupport(b.model, {"l_sole", "no_sole"}, "imu_link", {}), std::runtime_error);
}

}  // namespace
}  // namespace stride::control
