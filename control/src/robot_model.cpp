// Rigid-body kinematic model from URDF; see robot_model.hpp for the method, sources and
// conventions.
#include "stride/control/robot_model.hpp"

#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace stride::control {
namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << pose.position.x, pose.position.y, pose.position.z;
  const Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  T.linear() = q.normalized().toRotationMatrix();
  return T;
}

[[noreturn]] void fail(const std::string& what) {
  throw std::runtime_error("stride::control::RobotModel: " + what);
}

}  // namespace

RobotModel RobotModel::from_urdf_file(const std::string& path,
                                      std::span<const std::string> joint_order) {
  std::ifstream in(path);
  if (!in) fail("cannot open URDF file '" + path + "'");
  std::stringstream text;
  text << in.rdbuf();
  return from_urdf_string(text.str(), joint_order);
}

RobotModel RobotModel::from_urdf_string(const std::string& urdf_xml,
                                        std::span<const std::string> joint_order) {
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(urdf_xml);
  if (!urdf) fail("urdfdom could not parse the URDF (malformed XML or invalid robot tree)");

  // The base is the root link, or the child of a root link named `world` (the convention that
  // lets one URDF serve MuJoCo, which turns world->pelvis `floating` into a free joint).
  urdf::LinkConstSharedPtr base = urdf->getRoot();
  if (!base) fail("the URDF has no root link");
  if (base->name == "world") {
    if (base->child_links.size() != 1) {
      fail("link 'world' must have exactly one child (the floating base), it has " +
           std::to_string(base->child_links.size()));
    }
    const urdf::JointConstSharedPtr& j = base->child_joints.front();
    if (j->type != urdf::Joint::FLOATING) {
      fail("joint '" + j->name + "' from 'world' to the base must be of type floating");
    }
    base = base->child_links.front();
  }

  std::vector<std::string> order;
  if (joint_order.empty()) {
    order.assign(kCanonicalJointNames.begin(), kCanonicalJointNames.end());
  } else {
    order.assign(joint_order.begin(), joint_order.end());
  }

  RobotModel m;
  m.num_joints_ = static_cast<int>(order.size());
  m.joint_names_ = order;
  m.joint_frame_.assign(order.size(), -1);
  const double inf = std::numeric_limits<double>::infinity();
  m.limits_.lower_rad = Eigen::VectorXd::Constant(m.num_joints_, -inf);
  m.limits_.upper_rad = Eigen::VectorXd::Constant(m.num_joints_, inf);
  m.limits_.velocity_rad_s = Eigen::VectorXd::Constant(m.num_joints_, inf);
  m.limits_.effort_nm = Eigen::VectorXd::Constant(m.num_joints_, inf);

  // Breadth-first walk: every parent is placed before its children, which is all update() needs.
  struct Pending {
    urdf::LinkConstSharedPtr link;
    int parent;
    urdf::JointConstSharedPtr joint;
  };
  std::vector<Pending> queue{{base, -1, nullptr}};
  for (std::size_t next = 0; next < queue.size(); ++next) {
    const Pending item = queue[next];
    Frame f;
    f.name = item.link->name;
    f.parent = item.parent;
    if (item.link->inertial) {
      f.mass_kg = item.link->inertial->mass;
      if (!(f.mass_kg >= 0.0)) fail("link '" + f.name + "' has a negative mass");
      const urdf::Vector3& c = item.link->inertial->origin.position;
      f.com_local << c.x, c.y, c.z;
    }
    if (item.joint) {
      const urdf::Joint& uj = *item.joint;
      f.parent_T_joint = to_isometry(uj.parent_to_joint_origin_transform);
      switch (uj.type) {
        case urdf::Joint::FIXED:
          break;
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS: {
          int idx = -1;
          for (int i = 0; i < m.num_joints_; ++i) {
            if (order[i] == uj.name) idx = i;
          }
          if (idx < 0) {
            fail("movable joint '" + uj.name + "' is not in the joint order (" +
                 (joint_order.empty() ? std::string("canonical 12-joint biped order")
                                      : std::string("the list given")) +
                 ")");
          }
          if (m.joint_frame_[idx] >= 0) fail("joint '" + uj.name + "' appears twice");
          f.joint = idx;
          f.axis << uj.axis.x, uj.axis.y, uj.axis.z;
          if (f.axis.norm() < 1e-12) fail("joint '" + uj.name + "' has a zero axis");
          f.axis.normalize();
          m.joint_frame_[idx] = static_cast<int>(m.frames_.size());
          if (uj.limits) {
            if (uj.type == urdf::Joint::REVOLUTE) {
              m.limits_.lower_rad[idx] = uj.limits->lower;
              m.limits_.upper_rad[idx] = uj.limits->upper;
              if (!(uj.limits->lower <= uj.limits->upper)) {
                fail("joint '" + uj.name + "' has lower limit above upper limit");
              }
            }
            // URDF treats 0 as "not given" for these two; keep infinity then.
            if (uj.limits->velocity > 0.0) m.limits_.velocity_rad_s[idx] = uj.limits->velocity;
            if (uj.limits->effort > 0.0) m.limits_.effort_nm[idx] = uj.limits->effort;
          }
          break;
        }
        default:
          fail("joint '" + uj.name +
               "' has an unsupported type (only revolute, continuous and fixed below the base)");
      }
    }
    const int self = static_cast<int>(m.frames_.size());
    m.frames_.push_back(f);
    for (std::size_t c = 0; c < item.link->child_links.size(); ++c) {
      queue.push_back({item.link->child_links[c], self, item.link->child_joints[c]});
    }
  }
  for (int i = 0; i < m.num_joints_; ++i) {
    if (m.joint_frame_[i] < 0)
      fail("joint '" + order[i] + "' of the joint order is not in the URDF");
  }

  // Supporting joints per frame, from the parent chain.
  const int nf = static_cast<int>(m.frames_.size());
  m.support_begin_.reserve(nf + 1);
  for (int f = 0; f < nf; ++f) {
    m.support_begin_.push_back(static_cast<int>(m.support_.size()));
    for (int a = f; a >= 0; a = m.frames_[a].parent) {
      if (m.frames_[a].joint >= 0) m.support_.push_back(m.frames_[a].joint);
    }
  }
  m.support_begin_.push_back(static_cast<int>(m.support_.size()));

  m.subtree_mass_kg_.assign(nf, 0.0);
  for (int f = nf - 1; f >= 0; --f) {
    m.subtree_mass_kg_[f] += m.frames_[f].mass_kg;
    if (m.frames_[f].parent >= 0) m.subtree_mass_kg_[m.frames_[f].parent] += m.subtree_mass_kg_[f];
  }
  m.total_mass_kg_ = m.subtree_mass_kg_[0];
  if (!(m.total_mass_kg_ > 0.0)) fail("the robot has no mass (no <inertial> below the base)");

  m.q_rad_ = Eigen::VectorXd::Zero(m.num_joints_);
  m.world_T_frame_.assign(nf, Eigen::Isometry3d::Identity());
  m.axis_world_.assign(m.num_joints_, Eigen::Vector3d::UnitZ());
  m.subtree_mass_com_.assign(nf, Eigen::Vector3d::Zero());
  m.update(Eigen::Isometry3d::Identity(), m.q_rad_);
  return m;
}

int RobotModel::frame_index(std::string_view name) const {
  for (int i = 0; i < num_frames(); ++i) {
    if (frames_[i].name == name) return i;
  }
  return -1;
}

int RobotModel::joint_index(std::string_view name) const {
  for (int i = 0; i < num_joints_; ++i) {
    if (joint_names_[i] == name) return i;
  }
  return -1;
}

int RobotModel::require_frame(std::string_view name) const {
  const int idx = frame_index(name);
  if (idx < 0) fail("no frame (link) named '" + std::string(name) + "'");
  return idx;
}

int RobotModel::require_joint(std::string_view name) const {
  const int idx = joint_index(name);
  if (idx < 0) fail("no joint named '" + std::string(name) + "'");
  return idx;
}

void RobotModel::update(const Eigen::Isometry3d& world_T_base,
                        const Eigen::Ref<const Eigen::VectorXd>& q_rad) {
  eigen_assert(q_rad.size() == num_joints_);
  q_rad_ = q_rad;  // same size: no reallocation
  const int nf = num_frames();
  world_T_frame_[0] = world_T_base;
  for (int f = 1; f < nf; ++f) {
    const Frame& fr = frames_[f];
    Eigen::Isometry3d& T = world_T_frame_[f];
    T = world_T_frame_[fr.parent] * fr.parent_T_joint;
    if (fr.joint >= 0) {
      // The rotation about the joint's own axis leaves that axis unchanged, so the world axis
      // can be read from the joint frame before or after applying q.
      axis_world_[fr.joint] = T.linear() * fr.axis;
      T.linear() = T.linear() * Eigen::AngleAxisd(q_rad_[fr.joint], fr.axis).toRotationMatrix();
    }
  }
  // Mass-weighted CoM sums per subtree, leaves first (children follow parents in frames_).
  for (int f = 0; f < nf; ++f) {
    subtree_mass_com_[f] = frames_[f].mass_kg * (world_T_frame_[f] * frames_[f].com_local);
  }
  for (int f = nf - 1; f > 0; --f) subtree_mass_com_[frames_[f].parent] += subtree_mass_com_[f];
  com_world_ = subtree_mass_com_[0] / total_mass_kg_;
}

void RobotModel::frame_jacobian(int frame_idx, Eigen::Ref<Eigen::MatrixXd> J) const {
  eigen_assert(J.rows() == 6 && J.cols() == num_dofs());
  const Eigen::Vector3d& p = world_T_frame_[frame_idx].translation();
  const Eigen::Vector3d& p_base = world_T_frame_[0].translation();
  J.setZero();
  J.block<3, 3>(0, 0).setIdentity();
  J.block<3, 3>(0, 3) = -skew(p - p_base);
  J.block<3, 3>(3, 3).setIdentity();
  for (int s = support_begin_[frame_idx]; s < support_begin_[frame_idx + 1]; ++s) {
    const int j = support_[s];
    const Eigen::Vector3d& a = axis_world_[j];
    J.block<3, 1>(0, 6 + j) = a.cross(p - world_T_frame_[joint_frame_[j]].translation());
    J.block<3, 1>(3, 6 + j) = a;
  }
}

Eigen::Matrix<double, 6, 1> RobotModel::frame_velocity(
    int frame_idx, const Eigen::Ref<const Eigen::VectorXd>& nu) const {
  eigen_assert(nu.size() == num_dofs());
  const Eigen::Vector3d& p = world_T_frame_[frame_idx].translation();
  Eigen::Vector3d v = nu.head<3>() + nu.segment<3>(3).cross(p - world_T_frame_[0].translation());
  Eigen::Vector3d w = nu.segment<3>(3);
  for (int s = support_begin_[frame_idx]; s < support_begin_[frame_idx + 1]; ++s) {
    const int j = support_[s];
    const Eigen::Vector3d& a = axis_world_[j];
    v += a.cross(p - world_T_frame_[joint_frame_[j]].translation()) * nu[6 + j];
    w += a * nu[6 + j];
  }
  Eigen::Matrix<double, 6, 1> twist;
  twist << v, w;
  return twist;
}

void RobotModel::com_jacobian(Eigen::Ref<Eigen::MatrixXd> J_com) const {
  eigen_assert(J_com.rows() == 3 && J_com.cols() == num_dofs());
  J_com.block<3, 3>(0, 0).setIdentity();
  J_com.block<3, 3>(0, 3) = -skew(com_world_ - world_T_frame_[0].translation());
  for (int j = 0; j < num_joints_; ++j) {
    const int f = joint_frame_[j];
    // (1/M) a x sum_i m_i (c_i - o) over the subtree moved by joint j.
    const Eigen::Vector3d moment =
        subtree_mass_com_[f] - subtree_mass_kg_[f] * world_T_frame_[f].translation();
    J_com.col(6 + j) = axis_world_[j].cross(moment) / total_mass_kg_;
  }
}

void RobotModel::gravity_torques(Eigen::Ref<Eigen::VectorXd> g) const {
  eigen_assert(g.size() == num_dofs());
  // g = J_com^T * (-M * gravity), evaluated column by column without forming J_com.
  const Eigen::Vector3d weight = total_mass_kg_ * gravity_world_;  // gravity force on the robot
  g.head<3>() = -weight;
  g.segment<3>(3) = -(com_world_ - world_T_frame_[0].translation()).cross(weight);
  for (int j = 0; j < num_joints_; ++j) {
    const int f = joint_frame_[j];
    const Eigen::Vector3d moment =
        subtree_mass_com_[f] - subtree_mass_kg_[f] * world_T_frame_[f].translation();
    g[6 + j] = -axis_world_[j].dot(moment.cross(gravity_world_));
  }
}

}  // namespace stride::control
