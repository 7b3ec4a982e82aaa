// Proves that the walking controller's cycle (RobotState -> estimator -> FSM, planner, stabilizer,
// whole-body reference, IK -> RobotCommand, i.e. WalkingControllerAdapter::step) allocates nothing
// after start-up, across 10 s of brisk walking in lockstep with the simulator: the C allocator
// is interposed for the whole executable (tests/firmware/malloc_counter.cpp) and only the
// controller's step is counted, not the simulator around it. In debug builds the control library
// is compiled with EIGEN_RUNTIME_NO_MALLOC and Eigen's own check is switched on around the step
// as well (an Eigen allocation then asserts at the line that made it).
#include <gtest/gtest.h>

#include <cstdint>

#include "walking_scenario_util.hpp"

#if STRIDE_MALLOC_COUNTER
#include "malloc_counter.hpp"
#endif

namespace stride::walking_test {
namespace {

#if STRIDE_MALLOC_COUNTER
using test::MallocCount;
bool counter_active() { return test::malloc_counter_active(); }
#else
struct MallocCount {
  std::size_t allocations() const { return 0; }
  std::size_t frees() const { return 0; }
};
bool counter_active() { return false; }
#endif

// Counts the allocations of the wrapped controller's step() from `from_ns` on.
class CountingController final : public firmware::Controller {
 public:
  CountingController(firmware::Controller& inner, std::int64_t from_ns)
      : inner_(inner), from_ns_(from_ns) {}

  void step(std::int64_t now_ns, const hal::RobotState& state,
            hal::RobotCommand& command) override {
    if (now_ns < from_ns_) {
      inner_.step(now_ns, state, command);
      return;
    }
#ifdef EIGEN_RUNTIME_NO_MALLOC
    Eigen::internal::set_is_malloc_allowed(false);
#endif
    {
      MallocCount count;
      inner_.step(now_ns, state, command);
      if (count.allocations() > 0 && first_alloc_ns_ < 0) first_alloc_ns_ = now_ns;
      allocations_ += count.allocations();
      frees_ += count.frees();
    }
#ifdef EIGEN_RUNTIME_NO_MALLOC
    Eigen::internal::set_is_malloc_allowed(true);
#endif
    ++counted_;
  }
  void fill_report(firmware::ControllerReport& r) const override { inner_.fill_report(r); }

  std::size_t allocations_ = 0, frees_ = 0, counted_ = 0;
  std::int64_t first_alloc_ns_ = -1;  // the cycle of the first allocation, for the message

 private:
  firmware::Controller& inner_;
  std::int64_t from_ns_;
};

TEST(WalkingAllocation, TenSecondsOfWalkingAllocateNothing) {
  if (!counter_active()) GTEST_SKIP() << "malloc interposer not linked (sanitizer build)";
  sim::Scenario s = load("brisk_walk");
  s.duration_s = 10.0;
  s.walk.start_s = 1.0;
  const firmware::RobotConfig robot = firmware::load_robot_config(s.robot_config_path);
  sim::ControllerBundle bundle = sim::make_walking_controller(robot, s);
  auto* adapter = dynamic_cast<firmware::WalkingControllerAdapter*>(bundle.controller.get());
  ASSERT_NE(adapter, nullptr);
  // From the second cycle on: the first one is the start-up (enter motor mode).
  CountingController counting(*bundle.controller, 2'000'000);
  sim::LockstepRunner runner(s, robot, counting, bundle.sink);
  const sim::ScenarioReport r = runner.run();
  std::printf(
      "[ alloc    ] %zu controller cycles counted (%llu steps walked): %zu allocations, %zu "
      "frees\n",
      counting.counted_, static_cast<unsigned long long>(r.controller.steps_taken.value_or(0)),
      counting.allocations_, counting.frees_);
  EXPECT_FALSE(r.fell);
  EXPECT_GE(r.controller.steps_taken.value_or(0), 8u);  // it really walked
  EXPECT_EQ(adapter->mode(), firmware::WalkingControllerAdapter::Mode::kWalking);
  EXPECT_GT(counting.counted_, 4900u);
  EXPECT_EQ(counting.allocations_, 0u)
      << "first in the cycle at " << static_cast<double>(counting.first_alloc_ns_) * 1e-9 << " s";
  EXPECT_EQ(counting.frees_, 0u);
}

}  // namespace
}  // namespace stride::walking_test

namespace stride::walking_test {
namespace {

// Counts the allocations of the localization estimates handed to the wrapped sink.
class CountingSink final : public firmware::CommandSink {
 public:
  explicit CountingSink(firmware::CommandSink& inner) : inner_(inner) {}
  bool submit(std::int64_t now_ns, const firmware::Command& command, const char** reason) override {
    if (!std::holds_alternative<firmware::LocalizationPoseCommand>(command)) {
      return inner_.submit(now_ns, command, reason);
    }
    MallocCount count;
    const bool ok = inner_.submit(now_ns, command, reason);
    allocations_ += count.allocations();
    ++counted_;
    return ok;
  }
  std::size_t allocations_ = 0, counted_ = 0;

 private:
  firmware::CommandSink& inner_;
};

// Trajectory following (issue 8): the localization estimates (gated, pooled) and the corrections
// (footsteps moved, DCM replanned, swings reshaped) allocate nothing either.
TEST(WalkingAllocation, TrajectoryFollowingAllocatesNothing) {
  if (!counter_active()) GTEST_SKIP() << "malloc interposer not linked (sanitizer build)";
  sim::Scenario s = load("follow_32_steps_drift");
  s.duration_s = 12.0;
  const firmware::RobotConfig robot = firmware::load_robot_config(s.robot_config_path);
  sim::ControllerBundle bundle = sim::make_walking_controller(robot, s);
  auto* adapter = dynamic_cast<firmware::WalkingControllerAdapter*>(bundle.controller.get());
  ASSERT_NE(adapter, nullptr);
  ASSERT_NE(bundle.sink, nullptr);
  CountingController counting(*bundle.controller, 2'000'000);
  CountingSink sink(*bundle.sink);
  sim::LockstepRunner runner(s, robot, counting, &sink);
  const sim::ScenarioReport r = runner.run();
  const std::uint64_t corrections = adapter->walking().stats().corrections;
  std::printf(
      "[ alloc    ] %zu controller cycles, %zu localization estimates, %llu corrections: %zu + "
      "%zu allocations\n",
      counting.counted_, sink.counted_, static_cast<unsigned long long>(corrections),
      counting.allocations_, sink.allocations_);
  EXPECT_FALSE(r.fell);
  EXPECT_GT(sink.counted_, 100u);
  EXPECT_GT(corrections, 0u);  // the correction path really ran
  EXPECT_EQ(counting.allocations_, 0u) << "first at " << counting.first_alloc_ns_ << " ns";
  EXPECT_EQ(sink.allocations_, 0u);
}

}  // namespace
}  // namespace stride::walking_test
