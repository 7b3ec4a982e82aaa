// Test-only reference: the same URDF through kdl_parser and orocos-KDL, with the floating base
// modelled as six virtual joints (TransX/Y/Z, RotX/Y/Z at zero, i.e. along the base axes) behind
// a fixed segment carrying world_T_base. KDL then reports poses and Jacobians in the world frame
// directly; the virtual-joint columns are the base twist expressed in the base frame.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <fstream>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/tree.hpp>
#include <kdl/treefksolverpos_recursive.hpp>
#include <kdl/treejnttojacsolver.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "stride/control/robot_model.hpp"

namespace stride::control::test {

inline std::string read_text_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline KDL::Frame to_kdl(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d& R = T.linear();
  return KDL::Frame(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0),
                                  R(2, 1), R(2, 2)),
                    KDL::Vector(T.translation().x(), T.translation().y(), T.translation().z()));
}

inline Eigen::Isometry3d from_kdl(const KDL::Frame& F) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = F.M(r, c);
    T.translation()[r] = F.p[r];
  }
  return T;
}

// Uniform joint angles inside the limits and a random base pose (|p| <= 1 m, any rotation).
struct RandomState {
  Eigen::Isometry3d world_T_base;
  Eigen::VectorXd q_rad;
};

inline RandomState random_state(const RobotModel& model, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  RandomState s;
  const JointLimits& lim = model.joint_limits();
  s.q_rad.resize(model.num_joints());
  for (int j = 0; j < model.num_joints(); ++j) {
    s.q_rad[j] = lim.lower_rad[j] + u(rng) * (lim.upper_rad[j] - lim.lower_rad[j]);
  }
  Eigen::Quaterniond q(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
  q.normalize();
  s.world_T_base = Eigen::Isometry3d::Identity();
  s.world_T_base.linear() = q.toRotationMatrix();
  s.world_T_base.translation() = Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * 2.0;
  return s;
}

class KdlFloatingReference {
 public:
  static constexpr const char* kVirtual[6] = {"virtual_tx", "virtual_ty", "virtual_tz",
                                              "virtual_rx", "virtual_ry", "virtual_rz"};

  KdlFloatingReference(const std::string& urdf_xml, const RobotModel& model, std::string base)
      : model_(model), base_(std::move(base)) {
    if (!kdl_parser::treeFromString(urdf_xml, parsed_)) {
      throw std::runtime_error("kdl_parser failed on the URDF");
    }
  }

  // Rebuilds the KDL tree for this base pose and sets the joint array.
  void set_state(const Eigen::Isometry3d& world_T_base, const Eigen::VectorXd& q_rad) {
    tree_ = KDL::Tree("kdl_world");
    std::string hook = "kdl_world";
    auto add = [&](const std::string& name, const KDL::Joint& joint, const KDL::Frame& f) {
      if (!tree_.addSegment(KDL::Segment(name, joint, f), hook)) {
        throw std::runtime_error("KDL addSegment failed for " + name);
      }
      hook = name;
    };
    add("kdl_base_pose", KDL::Joint("kdl_base_pose_fixed", KDL::Joint::None), to_kdl(world_T_base));
    const KDL::Joint::JointType types[6] = {KDL::Joint::TransX, KDL::Joint::TransY,
                                            KDL::Joint::TransZ, KDL::Joint::RotX,
                                            KDL::Joint::RotY,   KDL::Joint::RotZ};
    for (int i = 0; i < 6; ++i) {
      add(std::string(kVirtual[i]) + "_link", KDL::Joint(kVirtual[i], types[i]), KDL::Frame());
    }
    // The parsed tree is rooted at the URDF root; when that is `world`, its floating joint was
    // turned into a fixed segment at the joint origin: undo that offset.
    const auto base_it = parsed_.getSegment(base_);
    if (base_it == parsed_.getSegments().end()) throw std::runtime_error("no KDL segment " + base_);
    KDL::Frame root_T_base = KDL::Frame::Identity();
    if (parsed_.getRootSegment()->first != base_) {
      root_T_base = GetTreeElementSegment(base_it->second).getFrameToTip();
    }
    add("kdl_undo_origin", KDL::Joint("kdl_undo_origin_fixed", KDL::Joint::None),
        root_T_base.Inverse());
    if (parsed_.getRootSegment()->first == base_) {
      // Base is the URDF root: add a segment for it, then its subtree.
      add(base_, KDL::Joint(KDL::Joint::None), KDL::Frame());
    }
    if (!tree_.addTree(parsed_, hook)) throw std::runtime_error("KDL addTree failed");

    q_nr_.clear();
    for (const auto& [name, element] : tree_.getSegments()) {
      const KDL::Joint& j = GetTreeElementSegment(element).getJoint();
      if (j.getType() != KDL::Joint::None) q_nr_[j.getName()] = GetTreeElementQNr(element);
    }
    q_ = KDL::JntArray(tree_.getNrOfJoints());
    q_.data.setZero();
    for (int j = 0; j < model_.num_joints(); ++j) q_(q_nr_.at(model_.joint_names()[j])) = q_rad[j];
    fk_ = std::make_unique<KDL::TreeFkSolverPos_recursive>(tree_);
    jac_ = std::make_unique<KDL::TreeJntToJacSolver>(tree_);
  }

  Eigen::Isometry3d world_T(const std::string& frame) const {
    KDL::Frame F;
    if (fk_->JntToCart(q_, F, frame) < 0) throw std::runtime_error("KDL FK failed for " + frame);
    return from_kdl(F);
  }

  // 6 x (6 + n) in our column layout; base columns converted from the base-frame virtual joints
  // to world-frame base twist: J_world_cols = J_virtual * blockdiag(R, R)^T.
  Eigen::MatrixXd jacobian(const std::string& frame, const Eigen::Isometry3d& world_T_base) const {
    KDL::Jacobian J(tree_.getNrOfJoints());
    if (jac_->JntToJac(q_, J, frame) < 0) throw std::runtime_error("KDL Jacobian failed");
    return to_our_layout(J.data, world_T_base);
  }

  // CoM and its Jacobian from KDL link frames and link Jacobians moved to each link CoM.
  void com(const Eigen::Isometry3d& world_T_base, Eigen::Vector3d& c,
           Eigen::MatrixXd& J_com) const {
    double mass = 0.0;
    c.setZero();
    Eigen::MatrixXd J_sum = Eigen::MatrixXd::Zero(3, tree_.getNrOfJoints());
    for (const auto& [name, element] : tree_.getSegments()) {
      const KDL::Segment& seg = GetTreeElementSegment(element);
      const double m = seg.getInertia().getMass();
      if (m <= 0.0) continue;
      KDL::Frame F;
      fk_->JntToCart(q_, F, name);
      const KDL::Vector cog_world = F * seg.getInertia().getCOG();
      KDL::Jacobian J(tree_.getNrOfJoints());
      jac_->JntToJac(q_, J, name);
      J.changeRefPoint(cog_world - F.p);
      for (int r = 0; r < 3; ++r) c[r] += m * cog_world[r];
      J_sum += m * J.data.topRows(3);
      mass += m;
    }
    c /= mass;
    Eigen::MatrixXd J6 = Eigen::MatrixXd::Zero(6, tree_.getNrOfJoints());
    J6.topRows(3) = J_sum / mass;
    J_com = to_our_layout(J6, world_T_base).topRows(3);
  }

  const KDL::Tree& tree() const { return tree_; }
  const KDL::JntArray& q() const { return q_; }

 private:
  Eigen::MatrixXd to_our_layout(const Eigen::MatrixXd& Jk,
                                const Eigen::Isometry3d& world_T_base) const {
    const int n = model_.num_joints();
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, 6 + n);
    Eigen::MatrixXd J_virtual(6, 6);
    for (int i = 0; i < 6; ++i) J_virtual.col(i) = Jk.col(q_nr_.at(kVirtual[i]));
    const Eigen::Matrix3d R = world_T_base.linear();
    J.leftCols(3) = J_virtual.leftCols(3) * R.transpose();
    J.middleCols(3, 3) = J_virtual.rightCols(3) * R.transpose();
    for (int j = 0; j < n; ++j) J.col(6 + j) = Jk.col(q_nr_.at(model_.joint_names()[j]));
    return J;
  }

  const RobotModel& model_;
  std::string base_;
  KDL::Tree parsed_;
  KDL::Tree tree_;
  KDL::JntArray q_;
  std::map<std::string, unsigned> q_nr_;
  std::unique_ptr<KDL::TreeFkSolverPos_recursive> fk_;
  std::unique_ptr<KDL::TreeJntToJacSolver> jac_;
};

}  // namespace stride::control::test
