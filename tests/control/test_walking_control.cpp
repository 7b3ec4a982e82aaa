// Unit tests of the walking controller's own modules: the foot wrench / CoP / contact estimate,
// the fall detector, the whole-body reference (CoM through the pelvis, joint velocities, the
// physics of the feed-forward torque) and the state estimator against synthetic, consistent
// sensor data.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "stride/control/fall_detector.hpp"
#include "stride/control/foot_wrench.hpp"
#include "stride/control/robot_model.hpp"
#include "stride/control/state_estimator.hpp"
#include "stride/control/walking_controller.hpp"
#include "stride/control/whole_body_reference.hpp"

namespace stride::control {
namespace {

const RobotModel& biped() {
  static const RobotModel model = RobotModel::from_urdf_file(STRIDE_BIPED_URDF);
  return model;
}

Eigen::Isometry3d pose(double x, double y, double z, double yaw, double pitch = 0.0,
                       double roll = 0.0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() << x, y, z;
  return T;
}

// ---------------------------------------------------------------------------------------------
// Foot wrench.

TEST(FootWrench, RecoversTheCopFromASensorAboveTheSole) {
  // Sensor 0.035 m above the sole, axes aligned; foot 0.9 kg with its CoM 0.01 m behind and
  // 0.02 m above the sensor.
  Eigen::Isometry3d sole_T_sensor = Eigen::Isometry3d::Identity();
  sole_T_sensor.translation() << 0.0, 0.0, 0.035;
  const Eigen::Vector3d r_com(-0.01, 0.0, 0.02);
  const double m_foot = 0.9;
  FootWrenchEstimator est({}, sole_T_sensor, m_foot, r_com);
  const Eigen::Vector3d g(0.0, 0.0, -9.81);
  // Ground force (with some shear) acting at the CoP, on the sole plane.
  const Eigen::Vector3d f_ground(12.0, -7.0, 250.0);
  const Eigen::Vector3d cop_sole(0.04, -0.015, 0.0);
  // What the sensor measures: the ground wrench plus the foot's weight, about its origin.
  const Eigen::Vector3d cop_from_sensor = cop_sole - sole_T_sensor.translation();
  const Eigen::Vector3d f_meas = f_ground + m_foot * g;
  const Eigen::Vector3d tau_meas = cop_from_sensor.cross(f_ground) + r_com.cross(m_foot * g);
  const FootWrench& w = est.update(f_meas, tau_meas, true, Eigen::Matrix3d::Identity(), g);
  EXPECT_NEAR(w.fz_N, 250.0, 1e-9);
  EXPECT_TRUE(w.cop_valid);
  EXPECT_NEAR(w.cop_sole_m.x(), 0.04, 1e-12);
  EXPECT_NEAR(w.cop_sole_m.y(), -0.015, 1e-12);
  EXPECT_TRUE(w.contact);
}

TEST(FootWrench, ContactHasHysteresis) {
  FootWrenchParams p;
  p.contact_on_N = 45.0;
  p.contact_off_N = 18.0;
  p.contact_off_samples = 1;
  FootWrenchEstimator est(p, Eigen::Isometry3d::Identity(), 0.0, Eigen::Vector3d::Zero());
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d g(0.0, 0.0, -9.81);
  auto fz = [&](double f) {
    return est.update({0.0, 0.0, f}, Eigen::Vector3d::Zero(), true, I, g).contact;
  };
  EXPECT_FALSE(fz(30.0));
  EXPECT_TRUE(fz(50.0));
  EXPECT_TRUE(fz(30.0));  // between the thresholds: stays on
  EXPECT_TRUE(fz(19.0));
  EXPECT_FALSE(fz(17.0));
  EXPECT_FALSE(fz(40.0));  // between: stays off
  // Debounced liftoff: off only after contact_off_samples samples below the threshold.
  FootWrenchParams q = p;
  q.contact_off_samples = 3;
  FootWrenchEstimator deb(q, Eigen::Isometry3d::Identity(), 0.0, Eigen::Vector3d::Zero());
  auto dz = [&](double f) {
    return deb.update({0.0, 0.0, f}, Eigen::Vector3d::Zero(), true, I, g).contact;
  };
  EXPECT_TRUE(dz(100.0));
  EXPECT_TRUE(dz(2.0));
  EXPECT_TRUE(dz(40.0));  // chatter: the count restarts
  EXPECT_TRUE(dz(2.0));
  EXPECT_TRUE(dz(2.0));
  EXPECT_FALSE(dz(2.0));
  // An invalid reading keeps the state and reports no force.
  EXPECT_TRUE(fz(60.0));
  const FootWrench& w = est.update({0.0, 0.0, 0.0}, Eigen::Vector3d::Zero(), false, I, g);
  EXPECT_TRUE(w.contact);
  EXPECT_FALSE(w.sensor_valid);
  EXPECT_EQ(w.fz_N, 0.0);
}

// ---------------------------------------------------------------------------------------------
// Fall detector.

TEST(FallDetector, TiltAndDcmTripAfterTheirDurationAndLatch) {
  FallDetectorParams p;
  p.max_tilt_rad = 0.5;
  p.max_dcm_distance_m = 0.1;
  p.min_duration_s = 0.01;
  FallDetector fd(p);
  const ConvexPolygon foot = ConvexPolygon::rectangle({0.0, 0.0, 0.0}, 0.22, 0.11);
  EXPECT_FALSE(fd.update(0.002, 0.1, {0.0, 0.0}, foot).falling);
  // A single tilted sample is not a fall.
  EXPECT_FALSE(fd.update(0.002, 0.7, {0.0, 0.0}, foot).falling);
  EXPECT_FALSE(fd.update(0.002, 0.1, {0.0, 0.0}, foot).falling);
  for (int i = 0; i < 5; ++i) fd.update(0.002, 0.7, {0.0, 0.0}, foot);
  EXPECT_TRUE(fd.status().falling);
  EXPECT_EQ(fd.status().reason, FallReason::kTilt);
  EXPECT_TRUE(fd.update(0.002, 0.0, {0.0, 0.0}, foot).falling);  // latched
  fd.reset();
  EXPECT_FALSE(fd.status().falling);
  // DCM 0.2 m beyond the toe (0.11 + 0.2): outside the 0.1 m margin.
  for (int i = 0; i < 6; ++i) fd.update(0.002, 0.0, {0.31, 0.0}, foot);
  EXPECT_TRUE(fd.status().falling);
  EXPECT_EQ(fd.status().reason, FallReason::kDcmOutside);
  EXPECT_NEAR(fd.status().dcm_distance_m, 0.2, 1e-9);
  // Within the margin: fine.
  fd.reset();
  for (int i = 0; i < 20; ++i) fd.update(0.002, 0.0, {0.19, 0.0}, foot);
  EXPECT_FALSE(fd.status().falling);
  // Non-finite tilt counts as tilted.
  for (int i = 0; i < 6; ++i) fd.update(0.002, std::nan(""), {0.0, 0.0}, foot);
  EXPECT_TRUE(fd.status().falling);
}

// ---------------------------------------------------------------------------------------------
// Whole-body reference.

WholeBodyTarget standing_target(double cx, double cy, double cz) {
  WholeBodyTarget t;
  t.com_m << cx, cy, cz;
  t.world_T_sole[0] = pose(0.0, 0.1, 0.0, 0.0);
  t.world_T_sole[1] = pose(0.0, -0.1, 0.0, 0.0);
  return t;
}

TEST(WholeBodyReference, PutsTheModelComOnTheTarget) {
  WholeBodyReference wb(biped());
  WholeBodyTarget t = standing_target(0.02, -0.03, 0.50);
  t.world_T_sole[0] = pose(0.08, 0.12, 0.0, 0.2);
  const WholeBodySolution& s = wb.solve(t);
  EXPECT_LT(s.com_error_m, 1e-4);
  EXPECT_EQ(s.ik[0], IkStatus::kOk);
  EXPECT_EQ(s.ik[1], IkStatus::kOk);
  // The soles are where they were asked to be.
  RobotModel m = biped();
  m.update(s.world_T_pelvis, s.q_rad);
  for (int i = 0; i < 2; ++i) {
    const Eigen::Isometry3d& T = m.world_T_frame(m.require_frame(i == 0 ? "l_sole" : "r_sole"));
    EXPECT_LT((T.translation() - t.world_T_sole[i].translation()).norm(), 1e-9);
    EXPECT_LT((T.linear() - t.world_T_sole[i].linear()).norm(), 1e-9);
  }
  EXPECT_LT((m.com_world() - t.com_m).norm(), 1e-4);
}

TEST(WholeBodyReference, JointVelocitiesMatchFiniteDifferences) {
  // Converged tightly: finite differences over 1e-5 s amplify any residual of the iteration.
  WholeBodyReference wb(biped(), {50, 1e-13});
  // CoM moving sideways and forward, left foot swinging up and forward.
  auto target = [](double time) {
    WholeBodyTarget t = standing_target(0.01 + 0.1 * time, -0.02 * time, 0.50);
    t.com_velocity_mps << 0.1, -0.02, 0.0;
    t.world_T_sole[0] = pose(0.05 + 0.3 * time, 0.1, 0.03 + 0.1 * time, 0.0);
    t.sole_twist_world[0] << 0.3, 0.0, 0.1, 0.0, 0.0, 0.0;
    return t;
  };
  wb.solve(target(0.0));  // warm start
  const double h = 1e-5;
  const Eigen::VectorXd q0 = wb.solve(target(0.1)).q_rad;
  const Eigen::VectorXd dq = wb.solution().dq_radps;
  wb.solve(target(0.1 + h));
  const Eigen::VectorXd q1 = wb.solution().q_rad;
  const Eigen::VectorXd fd = (q1 - q0) / h;
  // The pelvis velocity is corrected once for the legs' share of the CoM motion: close, not exact.
  EXPECT_LT((fd - dq).cwiseAbs().maxCoeff(), 2e-3)
      << "fd " << fd.transpose() << "\ndq " << dq.transpose();
}

TEST(WholeBodyReference, FeedForwardBalancesGravityThroughTheStanceFoot) {
  // Single support on the right foot, the CoP under the CoM: the generalized forces on the base
  // (first six rows of g - J_c^T f) vanish, i.e. f is the weight, and the joint torques are the
  // joint rows: the stance leg carries the body.
  const RobotModel& model = biped();
  WholeBodyReference wb(model);
  WholeBodyTarget t = standing_target(0.0, -0.08, 0.50);
  t.world_T_sole[0] = pose(0.1, 0.1, 0.05, 0.0);  // left foot in the air
  const double mg = model.total_mass() * model.gravity().norm();
  t.contact[1].active = true;
  t.contact[1].force_world_N << 0.0, 0.0, mg;
  t.contact[1].cop_world_m << 0.0, -0.08, 0.0;
  const WholeBodySolution& s = wb.solve(t);
  ASSERT_LT(s.com_error_m, 1e-4);
  RobotModel m = model;
  m.update(s.world_T_pelvis, s.q_rad);
  Eigen::VectorXd g(m.num_dofs());
  m.gravity_torques(g);
  Eigen::MatrixXd J(6, m.num_dofs());
  const int sole = m.require_frame("r_sole");
  m.frame_jacobian(sole, J);
  Eigen::Matrix<double, 6, 1> w;
  w.head<3>() = t.contact[1].force_world_N;
  w.tail<3>() = (t.contact[1].cop_world_m - m.world_T_frame(sole).translation())
                    .cross(t.contact[1].force_world_N);
  const Eigen::VectorXd residual = g - J.transpose() * w;
  // The CoM is on the target to 1e-4 m: the moment residual is mg * 1e-4 at most.
  EXPECT_LT(residual.head<3>().norm(), 1e-6);
  EXPECT_LT(residual.segment<3>(3).norm(), mg * 2e-4);
  EXPECT_LT((residual.tail(m.num_joints()) - s.tau_ff_Nm).norm(), 1e-9);
  // The swing leg holds only itself: its hip pitch torque is that of one leg, not of the body.
  const int l_hip_pitch = m.require_joint("l_hip_pitch");
  const int r_knee = m.require_joint("r_knee");
  EXPECT_LT(std::abs(s.tau_ff_Nm[l_hip_pitch]), 7.5 * 9.81 * 0.3);
  EXPECT_GT(std::abs(s.tau_ff_Nm[r_knee]), 1.0);
}

// ---------------------------------------------------------------------------------------------
// State estimator against synthetic data from the model itself.

struct Synthetic {
  SensorInput in;
  Eigen::Isometry3d world_T_pelvis;
  Eigen::Vector3d com;
};

// The robot standing on both feet at world_T_mid (feet 0.2 m apart), CoM at `com_local` in the
// mid frame, weight split evenly, IMU yaw off by `imu_yaw_error`.
class EstimatorFixture : public ::testing::Test {
 protected:
  // Converged tightly: the tests differentiate the joint angles numerically.
  EstimatorFixture() : wb_(biped(), {50, 1e-13}) {}

  Synthetic make(double t, const Pose2& mid, const Eigen::Vector3d& com_mid, double imu_yaw_error,
                 double pelvis_pitch = 0.0) {
    const RobotModel& model = biped();
    WholeBodyTarget tgt;
    const Eigen::Isometry3d w_mid = pose(mid.x_m, mid.y_m, 0.0, mid.yaw_rad);
    tgt.com_m = w_mid * com_mid;
    tgt.world_R_pelvis =
        w_mid.linear() *
        Eigen::AngleAxisd(pelvis_pitch, Eigen::Vector3d::UnitY()).toRotationMatrix();
    tgt.world_T_sole[0] = w_mid * pose(0.0, 0.1, 0.0, 0.0);
    tgt.world_T_sole[1] = w_mid * pose(0.0, -0.1, 0.0, 0.0);
    const WholeBodySolution& s = wb_.solve(tgt);
    Synthetic out;
    out.world_T_pelvis = s.world_T_pelvis;
    out.com = tgt.com_m;
    out.in.t_s = t;
    out.in.q_rad = s.q_rad;
    out.in.dq_radps = Eigen::VectorXd::Zero(model.num_joints());
    out.in.joints_valid = true;
    RobotModel m = model;
    m.update(s.world_T_pelvis, s.q_rad);
    const Eigen::Matrix3d world_R_imu = m.world_T_frame(m.require_frame("imu_link")).linear();
    out.in.imu.world_q_imu = Eigen::Quaterniond(
        Eigen::AngleAxisd(imu_yaw_error, Eigen::Vector3d::UnitZ()) * world_R_imu);
    out.in.imu.valid = true;
    // Each foot carries half the weight at its sole centre; the sensor sees that plus the foot.
    const double mg = model.total_mass() * 9.80665;
    for (int i = 0; i < 2; ++i) {
      const Eigen::Isometry3d& sensor =
          m.world_T_frame(m.require_frame(i == 0 ? "l_ft_sensor" : "r_ft_sensor"));
      const int foot = m.require_frame(i == 0 ? "l_foot" : "r_foot");
      const Eigen::Vector3d f_ground_w(0.0, 0.0, 0.5 * mg);
      const Eigen::Vector3d cop_w = tgt.world_T_sole[i].translation();
      const Eigen::Vector3d weight_w = m.link_mass_kg(foot) * m.gravity();
      const Eigen::Vector3d com_foot_w = m.world_T_frame(foot) * m.link_com_local(foot);
      const Eigen::Vector3d p = sensor.translation();
      const Eigen::Vector3d f_w = f_ground_w + weight_w;
      const Eigen::Vector3d tau_w =
          (cop_w - p).cross(f_ground_w) + (com_foot_w - p).cross(weight_w);
      out.in.ft[i].force_N = sensor.linear().transpose() * f_w;
      out.in.ft[i].torque_Nm = sensor.linear().transpose() * tau_w;
      out.in.ft[i].valid = true;
    }
    return out;
  }

  WholeBodyReference wb_;
};

TEST_F(EstimatorFixture, StandingEstimateMatchesTheTruth) {
  StateEstimator est(biped(), {});
  const Pose2 mid{0.0, 0.0, 0.0};
  const Synthetic s = make(0.0, mid, {0.01, 0.0, 0.5}, 0.0, 0.05);
  // The base starts at the world origin: put the truth there too.
  est.reset(s.world_T_pelvis.translation().head<2>());
  const EstimatedState& e = est.update(s.in);
  ASSERT_TRUE(e.valid);
  EXPECT_LT((e.world_T_pelvis.translation() - s.world_T_pelvis.translation()).norm(), 1e-9);
  EXPECT_LT((e.world_T_pelvis.linear() - s.world_T_pelvis.linear()).norm(), 1e-9);
  EXPECT_LT((e.com_m - s.com).norm(), 2e-4);
  EXPECT_TRUE(e.feet[0].contact());
  EXPECT_TRUE(e.feet[1].contact());
  EXPECT_NEAR(e.feet[0].wrench.fz_N, 0.5 * biped().total_mass() * 9.80665, 1e-6);
  EXPECT_LT(e.feet[0].wrench.cop_sole_m.norm(), 1e-9);
  EXPECT_LT((e.zmp_m - Eigen::Vector2d(0.0, 0.0)).norm(), 1e-9);
  EXPECT_NEAR(e.tilt_rad, 0.05, 1e-9);
}

TEST_F(EstimatorFixture, YawStaysAnchoredOnTheFeetWhileTheGyroDrifts) {
  StateEstimator est(biped(), {});
  const Pose2 mid{0.0, 0.0, 0.3};
  Synthetic s = make(0.0, mid, {0.0, 0.0, 0.5}, 0.0);
  est.reset(s.world_T_pelvis.translation().head<2>());
  est.update(s.in);
  // The robot stands still; the gyro reads a bias of 0.02 rad/s about z (and the AHRS's yaw
  // drifts with it): over 10 s the integrated yaw is off by 0.2 rad.
  for (int k = 1; k <= 1000; ++k) {
    s = make(0.01 * k, mid, {0.0, 0.0, 0.5}, 0.0002 * k);
    s.in.imu.gyro_imu_radps << 0.0, 0.0, 0.02;
    est.update(s.in);
  }
  // The yaw follows the gyro between anchor corrections (a PI loop that learns the bias while
  // standing): within a fraction of a milliradian of the anchors, not drifting 0.2 rad.
  const EstimatedState& e = est.state();
  EXPECT_NEAR(e.base_pose().yaw_rad, 0.3, 1e-3);
  EXPECT_NEAR(e.yaw_correction_rad, -0.2, 1e-3);
  EXPECT_LT((e.world_T_pelvis.translation() - s.world_T_pelvis.translation()).norm(), 1e-4);
  EXPECT_LT((e.world_T_pelvis.linear() - s.world_T_pelvis.linear()).norm(), 2e-3);
}

TEST_F(EstimatorFixture, TiltFollowsTheFlatFeetNotTheAhrs) {
  // The AHRS reports 0.05 rad of pitch that is not there (it mistook an acceleration for tilt);
  // the feet are flat and loaded: the estimate converges to the true attitude.
  StateEstimator est(biped(), {});
  const Pose2 mid{0.0, 0.0, 0.0};
  Synthetic s = make(0.0, mid, {0.0, 0.0, 0.5}, 0.0, 0.03);
  est.reset(s.world_T_pelvis.translation().head<2>());
  const Eigen::Quaterniond wrong =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY())) * s.in.imu.world_q_imu;
  s.in.imu.world_q_imu = wrong;
  est.update(s.in);  // initialised from the (wrong) AHRS
  for (int k = 1; k <= 200; ++k) {
    s.in.t_s = 0.002 * k;
    est.update(s.in);
  }
  const EstimatedState& e = est.state();
  EXPECT_NEAR(e.tilt_rad, 0.03, 1e-4);
  EXPECT_LT((e.world_T_pelvis.linear() - s.world_T_pelvis.linear()).norm(), 2e-4);
}

TEST_F(EstimatorFixture, ComVelocityFromLegKinematics) {
  StateEstimatorParams p;
  p.com_velocity_cutoff_hz = 0.0;  // unfiltered: compare with the exact rate
  StateEstimator est(biped(), p);
  const Pose2 mid{0.0, 0.0, 0.0};
  const double dt = 0.002;
  const Eigen::Vector3d v(0.1, -0.05, 0.02);
  auto at = [&](int k) {
    return make(k * dt, mid, Eigen::Vector3d(0.0, 0.0, 0.48) + v * (k * dt), 0.0);
  };
  Synthetic s0 = at(0);
  est.reset(s0.world_T_pelvis.translation().head<2>());
  est.update(s0.in);
  for (int k = 1; k <= 5; ++k) {
    Synthetic prev = at(k - 1), next = at(k + 1), s = at(k);
    s.in.dq_radps = (next.in.q_rad - prev.in.q_rad) / (2.0 * dt);
    // Pelvis rate for the gyro (it stays level here: zero).
    est.update(s.in);
    const EstimatedState& e = est.state();
    EXPECT_LT((e.com_velocity_mps - v).norm(), 2e-3) << e.com_velocity_mps.transpose();
    const double omega = std::sqrt(9.80665 / p.com_height_m);
    EXPECT_LT((e.dcm_m - (s.com.head<2>() + v.head<2>() / omega)).norm(), 2e-3);
  }
}

// ---------------------------------------------------------------------------------------------
// Walking controller parameters.

TEST(WalkingControllerParams, DefaultsAreValidAndBadOnesAreNamed) {
  WalkingControllerParams p;
  EXPECT_STREQ(validate(p), "");
  p.com_height_m = -1.0;
  EXPECT_STRNE(validate(p), "");
  p = {};
  p.stance_gains.kp_Nm_per_rad[3] = std::nan("");
  EXPECT_STRNE(validate(p), "");
  p = {};
  p.estimator.contact.contact_off_N = 100.0;
  EXPECT_STRNE(validate(p), "");
  EXPECT_THROW(WalkingController(biped(), p), std::invalid_argument);
}

}  // namespace
}  // namespace stride::control
