// Proves that the per-cycle paths allocate nothing after construction: CanRobotHal::read() and
// write(), PostureHold::step() and CycleCore::run_once(), with every joint, sensor and error path
// exercised (replies, rejected replies, unknown ids, non-finite commands, special frames).
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <limits>

#include "fake_drives.hpp"
#include "stride/firmware/config.hpp"
#include "stride/firmware/cycle_core.hpp"
#include "stride/firmware/posture_hold.hpp"
#include "stride/hal/can_robot_hal.hpp"
#include "stride/hal/sensor_protocol.hpp"

#if STRIDE_MALLOC_COUNTER
#include "malloc_counter.hpp"
#endif

namespace stride::firmware {
namespace {

#if STRIDE_MALLOC_COUNTER
using test::MallocCount;
#else
// Sanitizer build: no interposer. The test skips; this stub only keeps it compiling.
struct MallocCount {
  std::size_t allocations() const { return 0; }
  std::size_t frees() const { return 0; }
};
#endif

bool counter_active() {
#if STRIDE_MALLOC_COUNTER
  return test::malloc_counter_active();
#else
  return false;
#endif
}

const std::filesystem::path kRobotYaml =
    std::filesystem::path(STRIDE_ROBOTS_DIR) / "stride_biped" / "robot.yaml";

TEST(Allocation, TheCounterSeesAllocations) {
  if (!counter_active()) GTEST_SKIP() << "malloc interposer not linked (sanitizer build)";
  std::size_t n = 0;
  {
    MallocCount count;
    // The compiler may elide a new/delete or malloc/free pair it can see through: let the
    // pointers escape.
    auto* p = new int[100];
    asm volatile("" : : "g"(p) : "memory");
    delete[] p;
    void* q = std::malloc(16);
    asm volatile("" : : "g"(q) : "memory");
    std::free(q);
    n = count.allocations();
  }
  EXPECT_GE(n, 2u);
}

TEST(Allocation, CyclePathsAllocateNothing) {
  if (!counter_active()) GTEST_SKIP() << "malloc interposer not linked (sanitizer build)";
  const RobotConfig config = load_robot_config(kRobotYaml);
  const hal::CanRobotConfig can = to_can_robot_config(config);
  test::FakeRobot robot(can);
  robot.set_logging(false);
  hal::CanRobotHal hal(can, robot.buses());
  PostureHold posture(posture_hold_config(config));
  CycleCore core(hal, posture, {config.period_ns(), 0, TimeSource::kSimulated});
  for (std::size_t j = 0; j < can.joints.size(); ++j) robot.set_joint_position(j, 0.0);

  // Sensor frames and strays, prepared outside the counted sections.
  std::array<hal::CanFrame, hal::kImuFrameCount> imu{};
  hal::imu_encode(can.imu.base_id, 1, hal::ImuSample{}, imu);
  std::array<hal::CanFrame, hal::kFtFrameCount> ft{};
  hal::ft_encode(can.ft_sensors[0].base_id, 1, hal::FtSample{}, ft);
  hal::CanFrame stray;
  stray.id = 0x3FF;
  stray.len = 8;

  hal::RobotState state;
  hal::RobotCommand cmd;
  cmd.num_joints = can.joints.size();
  std::int64_t t = 0;
  const std::int64_t dt = config.period_ns();
  std::size_t allocations = 0;

  // Warm-up outside counting (first-use paths of the library, e.g. thread-local init).
  core.run_once(t += dt);
  robot.serve();

  for (int cycle = 0; cycle < 200; ++cycle) {
    // Traffic of every kind, injected before the read.
    const std::size_t imu_bus = can.imu.bus, ft_bus = can.ft_sensors[0].bus;
    for (const hal::CanFrame& f : imu) robot.drives(imu_bus).send_raw(f);
    for (const hal::CanFrame& f : ft) robot.drives(ft_bus).send_raw(f);
    robot.drives(0).send_raw(stray);
    robot.drive_of(1).reply_len = cycle % 10 == 5 ? 5 : 8;     // a malformed reply now and then
    robot.set_joint_position(2, cycle % 10 == 7 ? 1.5 : 0.0);  // and an implausible jump

    {
      MallocCount count;
      core.run_once(t += dt);  // read -> posture hold (all phases over 200 cycles) -> write
      allocations += count.allocations();
    }
    robot.serve();

    // The HAL directly: special frames and a non-finite command.
    for (std::size_t j = 0; j < cmd.num_joints; ++j) {
      cmd.joints[j] = {};
      cmd.joints[j].request = hal::DriveRequest::kCommand;
    }
    cmd.joints[0].request = hal::DriveRequest::kEnterMotorMode;
    cmd.joints[1].request = hal::DriveRequest::kSetZero;
    cmd.joints[3].q_rad = std::numeric_limits<double>::quiet_NaN();
    {
      MallocCount count;
      hal.write(cmd);
      allocations += count.allocations();
    }
    robot.serve();
    {
      MallocCount count;
      hal.read(t += dt, state);
      allocations += count.allocations();
    }
  }
  EXPECT_EQ(allocations, 0u);
  // The paths above really ran.
  EXPECT_GT(state.joints[1].rejected_frames, 0u);
  EXPECT_GT(state.joints[2].rejected_frames, 0u);
  EXPECT_GT(state.buses[0].unknown_id_frames, 0u);
  EXPECT_GT(hal.tx_stats(3).refused_non_finite, 0u);
  EXPECT_TRUE(state.imu.valid);
  EXPECT_EQ(posture.phase(), PostureHold::Phase::kRamping);
  EXPECT_EQ(core.timing().cycles(), 201u);
}

}  // namespace
}  // namespace stride::firmware
