// Proves that the per-cycle calls of the control library do not allocate: malloc and friends
// are interposed (glibc's __libc_* do the work) and counted while a flag is set. Built only
// without sanitizers, which bring their own allocator.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <atomic>
#include <cstdlib>
#include <vector>

#include "stride/control/com_offset_estimator.hpp"
#include "stride/control/leg_ik.hpp"
#include "stride/control/robot_model.hpp"
#include "stride/control/weight_support.hpp"

// The hooks must use glibc's reserved names: that is the point of the interposition.
// NOLINTBEGIN(bugprone-reserved-identifier)
extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t n, size_t size);
void* __libc_realloc(void* p, size_t size);
void* __libc_memalign(size_t alignment, size_t size);

// Test-only process state: the hooks below cannot take arguments.
static std::atomic<bool> g_counting{false};
static std::atomic<long> g_allocations{0};

static void count() {
  if (g_counting.load(std::memory_order_relaxed))
    g_allocations.fetch_add(1, std::memory_order_relaxed);
}
void* malloc(size_t size) {
  count();
  return __libc_malloc(size);
}
void* calloc(size_t n, size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t size) {
  count();
  return __libc_realloc(p, size);
}
void* memalign(size_t alignment, size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(size_t alignment, size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, size_t alignment, size_t size) {
  count();
  *out = __libc_memalign(alignment, size);
  return *out != nullptr ? 0 : 12;  // ENOMEM
}
}
// NOLINTEND(bugprone-reserved-identifier)

namespace stride::control {
namespace {

class AllocationCounter {
 public:
  AllocationCounter() {
    g_allocations = 0;
    g_counting = true;
  }
  ~AllocationCounter() { g_counting = false; }
  long count() const { return g_allocations.load(); }
};

TEST(ControlAllocations, CounterSeesAllocations) {
  long n = 0;
  {
    AllocationCounter counter;
    std::vector<int>* v = new std::vector<int>(100);
    Eigen::VectorXd x(50);
    x.setZero();
    n = counter.count();
    delete v;
  }
  EXPECT_GE(n, 3);  // positive control: new, the vector's buffer, Eigen's buffer
}

TEST(ControlAllocations, PerCycleCallsDoNotAllocate) {
  RobotModel model = RobotModel::from_urdf_file(STRIDE_BIPED_URDF);
  const LegIk left(model, LegSide::kLeft), right(model, LegSide::kRight);
  const int n = model.num_dofs();
  Eigen::MatrixXd J(6, n), J_com(3, n);
  Eigen::VectorXd g(n), nu = Eigen::VectorXd::Ones(n), q = Eigen::VectorXd::Zero(12);
  Eigen::Isometry3d world_T_base = Eigen::Isometry3d::Identity();
  world_T_base.translation() << 0.1, -0.2, 0.55;
  world_T_base.linear() =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  q[3] = q[9] = 0.6;
  q[2] = q[8] = -0.3;
  q[4] = q[10] = -0.3;

  Eigen::Isometry3d reachable = Eigen::Isometry3d::Identity();
  reachable.translation() << 0.05, 0.1, -0.5;
  Eigen::Isometry3d too_far = reachable;
  too_far.translation().z() = -0.9;
  Eigen::Isometry3d beyond_limits = reachable;  // needs ~1.2 rad of hip yaw (limit 0.8)
  beyond_limits.linear() = Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  LegIk::LegJoints q_leg, qdot_leg;
  LegIk::LegJacobian J_leg;
  double sink = 0.0;
  IkStatus s1{}, s2{}, s3{};

  long allocations = 0;
  {
    AllocationCounter counter;
    for (int cycle = 0; cycle < 10; ++cycle) {
      model.update(world_T_base, q);
      for (int f = 0; f < model.num_frames(); ++f) {
        model.frame_jacobian(f, J);
        sink += J(0, 0) + model.world_T_frame(f).translation().x() + model.frame_velocity(f, nu)[0];
      }
      model.com_jacobian(J_com);
      model.gravity_torques(g);
      sink += model.com_world().z() + J_com(0, 6) + g[2];
      s1 = left.solve(reachable, q_leg);
      s2 = left.solve(too_far, q_leg);
      s3 = left.solve(beyond_limits, q_leg);
      right.solve_into(reachable, q);
      left.sole_jacobian(q_leg, J_leg);
      left.joint_velocities(q_leg, J_leg.col(0), qdot_leg);
      sink += q_leg.sum() + qdot_leg.sum() + left.pelvis_T_sole(q_leg).translation().x();
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0);
  // The three IK cases really took the three paths.
  EXPECT_EQ(s1, IkStatus::kOk);
  EXPECT_TRUE(reach_clamped(s2));
  EXPECT_TRUE(joint_limit_clamped(s3));
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(ControlAllocations, WeightSupportAllocatesNothing) {
  const RobotModel model = RobotModel::from_urdf_file(STRIDE_BIPED_URDF);
  WeightSupport support(model, {"l_sole", "r_sole"}, "imu_link", {});
  ComOffsetEstimator offset;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(12), dq = Eigen::VectorXd::Constant(12, 0.1);
  Eigen::VectorXd tau(12);
  q[3] = q[9] = 1.0;
  q[2] = q[8] = -0.55;
  q[4] = q[10] = -0.45;
  const Eigen::Quaterniond imu(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()));
  double sink = 0.0;
  int ok = 0;
  long allocations = 0;
  const Eigen::Isometry3d left_T_right = support.left_T_right_sole(q);
  {
    AllocationCounter counter;
    for (int cycle = 0; cycle < 10; ++cycle) {
      // Both feet, one, none: every path of compute().
      const std::array<double, 2> fz{cycle % 3 == 2 ? 0.0 : 140.0, cycle % 3 == 0 ? 140.0 : 0.0};
      ok += support.compute(q, dq, imu, fz, tau).ok ? 1 : 0;
      sink += tau.sum();
      offset.update({0.01, 0.0}, {0.0, 0.0}, {0.0, 0.0}, 0.3, true, 0.002);
      // Without the IMU, or without the F/T sensors: the kinematics stand in.
      const Eigen::Quaterniond level = support.attitude_with_sole_level(q, cycle % 2);
      const SoleContacts contacts = support.contacts_from_kinematics(q, level);
      ok += support.compute_with_contacts(q, dq, level, contacts, offset.offset_heading_m(), tau).ok
                ? 1
                : 0;
      sink += tau.sum();
      // A lost drive: spared, its position fitted from the closed chain.
      const JointSet lost = joint_bit(cycle % 12);
      const SoleContacts both{{true, true}, 0};
      ok += support.fit_unknown_by_closure(q, left_T_right, lost) ? 1 : 0;
      ok += support.compute_with_contacts(q, dq, imu, both, offset.offset_heading_m(), tau, lost).ok
                ? 1
                : 0;
      sink += tau.sum();
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(ok, 40);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace stride::control
