// Proves that the walking modules' per-cycle calls allocate nothing after construction.
//
// The C allocator is interposed for the whole test binary: malloc, calloc, realloc, free and the
// aligned variants are defined here and forward to glibc's own entry points (__libc_malloc...),
// counting calls made while a counting window is open on this thread. operator new reaches
// malloc through libstdc++, so C++ allocations are counted too. Not built with the sanitizers,
// which interpose the allocator themselves.
#include <gtest/gtest.h>
#include <malloc.h>

#include <array>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "stride/control/cop_admittance.hpp"
#include "stride/control/dcm_planner.hpp"
#include "stride/control/dcm_stabilizer.hpp"
#include "stride/control/footstep_queue.hpp"
#include "stride/control/stepping_limits.hpp"
#include "stride/control/swing_trajectory.hpp"
#include "stride/control/walking_fsm.hpp"

// The forwarding targets are glibc's reserved names: that is the point of the interposition.
// NOLINTBEGIN(bugprone-reserved-identifier)
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void __libc_free(void* p);
void* __libc_memalign(std::size_t alignment, std::size_t size);
}
// NOLINTEND(bugprone-reserved-identifier)

namespace {
thread_local bool t_counting = false;
thread_local std::size_t t_calls = 0;

void note() {
  if (t_counting) ++t_calls;
}

// Counts allocator calls on this thread while alive.
class CountAllocations {
 public:
  CountAllocations() {
    t_calls = 0;
    t_counting = true;
  }
  ~CountAllocations() { t_counting = false; }
  std::size_t calls() const { return t_calls; }
};
}  // namespace

extern "C" {
void* malloc(std::size_t size) {
  note();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  note();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  note();
  return __libc_realloc(p, size);
}
void free(void* p) {
  if (p != nullptr) note();
  __libc_free(p);
}
void* memalign(std::size_t alignment, std::size_t size) {
  note();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  note();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  note();
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return EINVAL;
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}

namespace stride::control {
namespace {

TEST(WalkingAllocations, TheCounterSeesAllocations) {
  CountAllocations count;
  void* volatile p = std::malloc(64);
  std::free(p);
  int* volatile q = new int(3);
  delete q;
  EXPECT_EQ(count.calls(), 4u);
}

TEST(WalkingAllocations, PerCycleCallsAllocateNothing) {
  // Construction (allowed to allocate, though none of these does).
  const SteppingLimits limits;
  const StanceFeet start = feet_side_by_side({0.0, 0.0, 0.0}, 0.2);
  FootstepQueue queue(limits, GaitParams{}, start);
  DcmPlanner planner;
  SwingTrajectory swing(SwingParams{0.05, 0.5, 0.02, 0.1, 0.02, 0.05});
  DcmStabilizer stabilizer;
  CopAdmittance admittance;
  WalkingFsm fsm;
  std::array<Footstep, 6> plan{};
  for (std::size_t i = 0; i < plan.size(); ++i) {
    const Side s = i % 2 == 0 ? Side::kLeft : Side::kRight;
    plan[i] = {s, {0.15 * static_cast<double>(i + 1), outward_sign(s) * 0.1, 0.0}, {}};
  }
  std::array<char, 160> text{};
  double sink = 0.0;  // results are consumed so nothing is optimised away

  CountAllocations count;
  // Queue operations and stepping limits.
  sink += queue.replace(plan).ok() ? 1.0 : 0.0;
  sink += queue.plan_velocity({0.2, 0.05, 0.2, 4.0}).steps;
  sink += queue.plan_goal({1.5, -0.5, 1.0}, GoalPath::kTurnWalkTurn).steps;
  sink += queue.plan_goal({0.3, 0.1, 0.3}, GoalPath::kDirect).steps;
  sink += queue.transform_pending({0.01, -0.01, 0.02}, 1).steps;
  sink += queue.move_step(0, queue.front().world_T_sole).ok() ? 1.0 : 0.0;
  sink += static_cast<double>(queue.replace(plan).format(text));
  const Footstep stance{Side::kRight, start.right, {}};
  sink += limits.check(stance, plan[0]).value;
  sink += limits.project_to_feasible(stance, {Side::kLeft, {0.0, -0.1, 0.4}, {}}).world_T_sole.y_m;
  sink += static_cast<double>(limits.check_plan(start, plan).index);
  limits.check(stance, {Side::kLeft, {0.5, 0.1, 0.0}, {}}).format(text);

  // Planning and the per-cycle loop: planner queries, swing, stabilizer, admittance, FSM.
  DcmPlanStart s;
  s.t_s = 0.0;
  s.feet = start;
  sink += planner.plan(s, queue.steps()) == PlanStatus::kOk ? 1.0 : 0.0;
  swing.reset(start.left, 0.0, plan[0].world_T_sole, 0.0, 0.6);
  for (int k = 0; k < 2000; ++k) {
    const double t = 0.002 * k;
    const DcmReference ref = planner.at(t);
    const SwingSample sw = swing.at(t - 0.6);
    StabilizerInput in;
    in.omega_radps = planner.omega();
    in.xi_ref_m = ref.xi_m;
    in.cop_ref_m = ref.cop_m;
    in.xi_m = ref.xi_m + Eigen::Vector2d(0.01, -0.005);
    in.left_sole = start.left;
    in.right_sole = start.right;
    in.phase = k % 3 == 0 ? SupportPhase::kSingleSupport : SupportPhase::kDoubleSupport;
    in.right_support = k % 3 != 0;
    const StabilizerOutput st = stabilizer.update(in);
    CopAdmittanceInput ai;
    ai.left_desired = {st.feet.left.cop_sole_m, st.feet.left.fz_N};
    ai.right_desired = {st.feet.right.cop_sole_m, st.feet.right.fz_N};
    ai.left_measured = {st.feet.left.cop_sole_m + Eigen::Vector2d(0.005, 0.0), st.feet.left.fz_N};
    ai.zmp_desired_m = st.zmp_m;
    ai.zmp_measured_m = st.zmp_m + Eigen::Vector2d(0.0, 0.01);
    const CopAdmittanceOutput ad = admittance.update(ai);
    WalkingFsmInput fi;
    fi.t_s = t;
    fi.steps_queued = queue.size();
    fi.swing_foot_fz_N = fsm.state() == WalkingState::kHeelStrike ? 200.0 : 0.0;
    const WalkingFsmOutput fo = fsm.step(fi);
    if (fo.events.touchdown) queue.pop();
    if (k == 700) swing.retarget({0.2, 0.15, 0.0}, 0.1);
    sink += ref.com_m.x() + sw.position_m.z() + st.zmp_m.y() + ad.com_offset_m.x() +
            static_cast<double>(fo.transitions);
  }
  // A replan mid-walk from the estimate (the queue changed).
  s.t_s = 1.0;
  s.phase = PlanPhase::kSingleSupport;
  s.remaining_s = 0.3;
  s.xi_m = planner.at(1.0).xi_m + Eigen::Vector2d(0.01, 0.0);
  s.com_m = planner.at(1.0).com_m;
  sink += planner.plan(s, queue.steps()) == PlanStatus::kOk ? 1.0 : 0.0;
  const std::size_t calls = count.calls();
  EXPECT_EQ(calls, 0u) << "allocator calls during the per-cycle work";
  EXPECT_NE(sink, 0.0);
  // The loop really walked: the FSM went through its phases and the queue was consumed.
  EXPECT_GT(fsm.transition_count(), 8u);
  EXPECT_LT(queue.size(), plan.size());
}

}  // namespace
}  // namespace stride::control
