// The real-time loop on its own thread, in real time: cycles on the absolute schedule, timing
// accounted, the black box written, a stop request ending in the supervisor's shutdown; and the
// real-time thread falling back (with a warning) where a priority or a CPU is not available.
#include "stride/firmware/rt_loop.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "supervisor_rig.hpp"

namespace stride::firmware {
namespace {

// The rig's HAL with its scripted drives and sensors served after every write, all on the loop's
// thread (the in-process wires are single-threaded by design).
class ServedHal final : public hal::RobotHal {
 public:
  explicit ServedHal(test::SupervisorRig& rig) : rig_(rig) {}
  std::size_t num_joints() const override { return rig_.hal->num_joints(); }
  hal::HalIoStats read(std::int64_t now_ns, hal::RobotState& state) override {
    return rig_.hal->read(now_ns, state);
  }
  hal::HalIoStats write(const hal::RobotCommand& command) override {
    const hal::HalIoStats io = rig_.hal->write(command);
    for (auto& d : rig_.drives) d->serve();
    rig_.send_sensors();
    return io;
  }

 private:
  test::SupervisorRig& rig_;
};

TEST(RtLoop, RunsOnScheduleArmsAndShutsDownOnStop) {
  test::SupervisorRig rig;
  ServedHal served(rig);
  CycleCoreOptions o;
  o.period_ns = rig.robot.period_ns();
  o.time_source = TimeSource::kMonotonic;
  CycleCore core(served, *rig.supervisor, o);
  // No deadline-miss fault here (the machine may be busy): this is about the loop, not the limit.
  BlackBox bb(1.0, o.period_ns);
  std::atomic<bool> stop{false};
  RtLoop loop(core, *rig.supervisor, &bb, o.period_ns, stop);
  rig.submit(ArmCommand{});
  // Priority 1 and no pinning: polite to whatever else runs on this machine.
  RtThread thread(1, -1, [&loop] { loop.run(); });
  std::this_thread::sleep_for(std::chrono::milliseconds(3000));
  const SupervisorState before_stop = rig.supervisor->state();
  stop = true;
  thread.join();  // returns once the supervisor has finished its shutdown
  EXPECT_EQ(before_stop, SupervisorState::kActive);
  EXPECT_TRUE(rig.supervisor->finished());
  const RtLoopStats s = loop.stats();
  const double span_s = 1e-9 * static_cast<double>(s.last_wake_ns - s.first_wake_ns);
  // On the absolute grid: every period either ran or was counted as skipped.
  EXPECT_NEAR(static_cast<double>(s.cycles + s.skipped_periods - 1),
              span_s * rig.robot.loop_rate_hz, 2.0);
  EXPECT_EQ(core.timing().cycles(), s.cycles);
  EXPECT_GT(core.timing().compute_stats().p50_ns, 0);
  EXPECT_GE(core.timing().wake_latency_stats().max_ns, core.timing().wake_latency_stats().p50_ns);
  EXPECT_EQ(bb.cycles(), s.cycles);
  std::printf("RtLoop: %llu cycles in %.3f s, %llu skipped, %llu deadline misses\n%s",
              static_cast<unsigned long long>(s.cycles), span_s,
              static_cast<unsigned long long>(s.skipped_periods),
              static_cast<unsigned long long>(core.timing().deadline_misses()),
              core.timing().summary().c_str());
  for (const std::string& w : thread.report().warnings) std::printf("warning: %s\n", w.c_str());
}

TEST(RtThread, FallsBackWithAWarningWhereACpuDoesNotExist) {
  std::atomic<bool> ran{false};
  RtThread t(1, 4000, [&ran] { ran = true; });
  t.join();
  EXPECT_TRUE(ran);
  EXPECT_FALSE(t.report().pinned);
  ASSERT_FALSE(t.report().warnings.empty());
  EXPECT_NE(t.report().warnings.front().find("not pinned"), std::string::npos);
}

}  // namespace
}  // namespace stride::firmware
