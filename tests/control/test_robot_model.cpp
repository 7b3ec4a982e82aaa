// RobotModel against orocos-KDL (same URDF through kdl_parser) and against finite differences of
// its own forward kinematics and potential energy.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>
#include <string>

#include "kdl_reference.hpp"
#include "stride/control/robot_model.hpp"

namespace stride::control {
namespace {

using test::KdlFloatingReference;
using test::random_state;

constexpr int kSamples = 60;
constexpr double kKdlTol = 1e-9;

const std::string& urdf_text() {
  static const std::string text = test::read_text_file(STRIDE_BIPED_URDF);
  return text;
}

// Angular displacement taking R0 to R1, expressed in the world frame: log(R1 R0^T).
Eigen::Vector3d rotation_delta(const Eigen::Matrix3d& R1, const Eigen::Matrix3d& R0) {
  const Eigen::AngleAxisd aa(R1 * R0.transpose());
  return aa.angle() * aa.axis();
}

// Perturbs generalized coordinate k of (world_T_base, q) by h along our velocity convention.
void perturb(int k, double h, Eigen::Isometry3d& world_T_base, Eigen::VectorXd& q) {
  if (k < 3) {
    world_T_base.translation()[k] += h;
  } else if (k < 6) {
    world_T_base.linear() = Eigen::AngleAxisd(h, Eigen::Vector3d::Unit(k - 3)).toRotationMatrix() *
                            world_T_base.linear();
  } else {
    q[k - 6] += h;
  }
}

TEST(RobotModel, LoadsTheBiped) {
  const RobotModel model = RobotModel::from_urdf_file(STRIDE_BIPED_URDF);
  EXPECT_EQ(model.num_joints(), 12);
  EXPECT_EQ(model.num_dofs(), 18);
  EXPECT_EQ(model.frame_name(model.base_frame_index()), "pelvis");
  EXPECT_NEAR(model.total_mass(), 30.5, 1e-12);
  for (int j = 0; j < 12; ++j) {
    EXPECT_EQ(model.joint_names()[j], RobotModel::kCanonicalJointNames[j]);
  }
  for (const char* f : {"torso", "imu_link", "head_camera", "l_sole", "r_sole", "l_ft_sensor",
                        "r_ft_sensor", "l_foot", "r_foot"}) {
    EXPECT_GE(model.frame_index(f), 0) << f;
  }
  EXPECT_EQ(model.frame_index("world"), -1);
  EXPECT_EQ(model.frame_index("no_such_frame"), -1);
  EXPECT_THROW(model.require_frame("no_such_frame"), std::runtime_error);
  const JointLimits& lim = model.joint_limits();
  const int knee = model.require_joint("l_knee");
  EXPECT_DOUBLE_EQ(lim.lower_rad[knee], 0.0);
  EXPECT_DOUBLE_EQ(lim.upper_rad[knee], 2.2);
  EXPECT_DOUBLE_EQ(lim.effort_nm[knee], 120.0);
  EXPECT_DOUBLE_EQ(lim.velocity_rad_s[knee], 5.7);

  // Standing straight with the pelvis at its nominal height: soles on z = 0, 0.2 m apart.
  RobotModel m = model;
  Eigen::Isometry3d world_T_base = Eigen::Isometry3d::Identity();
  world_T_base.translation().z() = 0.595;
  m.update(world_T_base, Eigen::VectorXd::Zero(12));
  const Eigen::Vector3d l = m.world_T_frame(m.require_frame("l_sole")).translation();
  const Eigen::Vector3d r = m.world_T_frame(m.require_frame("r_sole")).translation();
  EXPECT_NEAR(l.z(), 0.0, 1e-12);
  EXPECT_NEAR(r.z(), 0.0, 1e-12);
  EXPECT_NEAR(l.y() - r.y(), 0.2, 1e-12);
  EXPECT_NEAR(m.com_world().y(), 0.0, 1e-12);
}

TEST(RobotModel, RejectsBadInput) {
  EXPECT_THROW(RobotModel::from_urdf_string("<robot"), std::runtime_error);
  EXPECT_THROW(RobotModel::from_urdf_file("/nonexistent/robot.urdf"), std::runtime_error);
  const std::vector<std::string> too_few = {"l_hip_yaw"};
  EXPECT_THROW(RobotModel::from_urdf_string(urdf_text(), too_few), std::runtime_error);
  std::vector<std::string> unknown(RobotModel::kCanonicalJointNames.begin(),
                                   RobotModel::kCanonicalJointNames.end());
  unknown.push_back("no_such_joint");
  EXPECT_THROW(RobotModel::from_urdf_string(urdf_text(), unknown), std::runtime_error);
  const std::string prismatic = R"(<robot name="p"><link name="a"><inertial><mass value="1"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link><link name="b"/>
    <joint name="s" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="1" effort="1" velocity="1"/></joint></robot>)";
  const std::vector<std::string> order = {"s"};
  EXPECT_THROW(RobotModel::from_urdf_string(prismatic, order), std::runtime_error);
}

TEST(RobotModel, CustomJointOrder) {
  std::vector<std::string> order(RobotModel::kCanonicalJointNames.rbegin(),
                                 RobotModel::kCanonicalJointNames.rend());
  RobotModel reversed = RobotModel::from_urdf_string(urdf_text(), order);
  RobotModel canonical = RobotModel::from_urdf_string(urdf_text());
  std::mt19937 rng(7);
  const auto s = random_state(canonical, rng);
  canonical.update(s.world_T_base, s.q_rad);
  reversed.update(s.world_T_base, s.q_rad.reverse());
  for (int f = 0; f < canonical.num_frames(); ++f) {
    const int g = reversed.require_frame(canonical.frame_name(f));
    EXPECT_TRUE(canonical.world_T_frame(f).isApprox(reversed.world_T_frame(g), 1e-12));
  }
  EXPECT_DOUBLE_EQ(reversed.joint_limits().upper_rad[0], canonical.joint_limits().upper_rad[11]);
}

TEST(RobotModel, MatchesKdlFkJacobiansAndCom) {
  RobotModel model = RobotModel::from_urdf_string(urdf_text());
  KdlFloatingReference kdl(urdf_text(), model, "pelvis");
  std::mt19937 rng(42);
  Eigen::MatrixXd J(6, model.num_dofs());
  Eigen::MatrixXd J_com(3, model.num_dofs());
  double worst_pose = 0.0, worst_jac = 0.0, worst_com = 0.0;
  for (int sample = 0; sample < kSamples; ++sample) {
    const auto s = random_state(model, rng);
    model.update(s.world_T_base, s.q_rad);
    kdl.set_state(s.world_T_base, s.q_rad);
    // Every frame: the base, every link, and the fixed sensor frames (soles, F/T, IMU, camera).
    for (int f = 0; f < model.num_frames(); ++f) {
      const std::string& name = model.frame_name(f);
      const Eigen::Isometry3d T_kdl = kdl.world_T(name);
      const double pose_err =
          (model.world_T_frame(f).matrix() - T_kdl.matrix()).cwiseAbs().maxCoeff();
      worst_pose = std::max(worst_pose, pose_err);
      EXPECT_LE(pose_err, kKdlTol) << name << " sample " << sample;

      model.frame_jacobian(f, J);
      const double jac_err = (J - kdl.jacobian(name, s.world_T_base)).cwiseAbs().maxCoeff();
      worst_jac = std::max(worst_jac, jac_err);
      EXPECT_LE(jac_err, kKdlTol) << name << " sample " << sample;
    }
    Eigen::Vector3d c_kdl;
    Eigen::MatrixXd J_com_kdl;
    kdl.com(s.world_T_base, c_kdl, J_com_kdl);
    model.com_jacobian(J_com);
    const double com_err = std::max((model.com_world() - c_kdl).cwiseAbs().maxCoeff(),
                                    (J_com - J_com_kdl).cwiseAbs().maxCoeff());
    worst_com = std::max(worst_com, com_err);
    EXPECT_LE(com_err, kKdlTol) << "sample " << sample;
  }
  RecordProperty("worst_pose_err", std::to_string(worst_pose));
  RecordProperty("worst_jacobian_err", std::to_string(worst_jac));
  RecordProperty("worst_com_err", std::to_string(worst_com));
  std::printf("KDL agreement over %d samples: pose %.3g, Jacobian %.3g, CoM %.3g\n", kSamples,
              worst_pose, worst_jac, worst_com);
}

TEST(RobotModel, JacobiansMatchFiniteDifferences) {
  RobotModel model = RobotModel::from_urdf_string(urdf_text());
  std::mt19937 rng(3);
  const double h = 1e-6;
  Eigen::MatrixXd J(6, model.num_dofs()), J_com(3, model.num_dofs());
  const int frames[] = {model.require_frame("l_sole"),      model.require_frame("r_sole"),
                        model.require_frame("head_camera"), model.require_frame("r_ft_sensor"),
                        model.require_frame("l_thigh"),     model.base_frame_index()};
  for (int sample = 0; sample < 20; ++sample) {
    const auto s = random_state(model, rng);
    model.update(s.world_T_base, s.q_rad);
    model.com_jacobian(J_com);
    for (int f : frames) {
      model.frame_jacobian(f, J);
      for (int k = 0; k < model.num_dofs(); ++k) {
        RobotModel plus = model, minus = model;
        Eigen::Isometry3d Tp = s.world_T_base, Tm = s.world_T_base;
        Eigen::VectorXd qp = s.q_rad, qm = s.q_rad;
        perturb(k, h, Tp, qp);
        perturb(k, -h, Tm, qm);
        plus.update(Tp, qp);
        minus.update(Tm, qm);
        Eigen::Matrix<double, 6, 1> fd;
        fd.head<3>() =
            (plus.world_T_frame(f).translation() - minus.world_T_frame(f).translation()) / (2 * h);
        fd.tail<3>() =
            rotation_delta(plus.world_T_frame(f).linear(), minus.world_T_frame(f).linear()) /
            (2 * h);
        EXPECT_LE((J.col(k) - fd).cwiseAbs().maxCoeff(), 1e-7)
            << model.frame_name(f) << " col " << k;
        const Eigen::Vector3d fd_com = (plus.com_world() - minus.com_world()) / (2 * h);
        EXPECT_LE((J_com.col(k) - fd_com).cwiseAbs().maxCoeff(), 1e-7) << "com col " << k;
      }
    }
  }
}

TEST(RobotModel, FrameVelocityIsJacobianTimesNu) {
  RobotModel model = RobotModel::from_urdf_string(urdf_text());
  std::mt19937 rng(5);
  std::normal_distribution<double> n01;
  Eigen::MatrixXd J(6, model.num_dofs());
  for (int sample = 0; sample < 10; ++sample) {
    const auto s = random_state(model, rng);
    model.update(s.world_T_base, s.q_rad);
    Eigen::VectorXd nu(model.num_dofs());
    for (int i = 0; i < nu.size(); ++i) nu[i] = n01(rng);
    for (int f = 0; f < model.num_frames(); ++f) {
      model.frame_jacobian(f, J);
      EXPECT_LE((model.frame_velocity(f, nu) - J * nu).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

TEST(RobotModel, GravityIsGradientOfPotentialEnergy) {
  RobotModel model = RobotModel::from_urdf_string(urdf_text());
  std::mt19937 rng(11);
  const double h = 1e-6;
  auto potential = [&](const RobotModel& m) {
    return -m.total_mass() * m.gravity().dot(m.com_world());
  };
  Eigen::VectorXd g(model.num_dofs());
  Eigen::MatrixXd J_com(3, model.num_dofs());
  for (int sample = 0; sample < 20; ++sample) {
    const auto s = random_state(model, rng);
    model.update(s.world_T_base, s.q_rad);
    model.gravity_torques(g);
    model.com_jacobian(J_com);
    // Same quantity two ways: J_com^T (-M gravity).
    EXPECT_LE(
        (g - J_com.transpose() * (-model.total_mass() * model.gravity())).cwiseAbs().maxCoeff(),
        1e-10);
    for (int k = 0; k < model.num_dofs(); ++k) {
      RobotModel plus = model, minus = model;
      Eigen::Isometry3d Tp = s.world_T_base, Tm = s.world_T_base;
      Eigen::VectorXd qp = s.q_rad, qm = s.q_rad;
      perturb(k, h, Tp, qp);
      perturb(k, -h, Tm, qm);
      plus.update(Tp, qp);
      minus.update(Tm, qm);
      EXPECT_NEAR(g[k], (potential(plus) - potential(minus)) / (2 * h), 1e-6) << "coordinate " << k;
    }
  }
  // Sanity: the base's vertical generalized force is the weight.
  EXPECT_NEAR(g[2], model.total_mass() * RobotModel::kStandardGravity_m_s2, 1e-12);
}

}  // namespace
}  // namespace stride::control
