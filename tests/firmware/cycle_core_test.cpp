// The cycle core with the posture-hold controller over CanRobotHal and fake drives, configured
// from the shipped robot.yaml.
#include "stride/firmware/cycle_core.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "fake_drives.hpp"
#include "stride/firmware/config.hpp"
#include "stride/firmware/posture_hold.hpp"
#include "stride/hal/can_robot_hal.hpp"

namespace stride::firmware {
namespace {

const std::filesystem::path kRobotYaml =
    std::filesystem::path(STRIDE_ROBOTS_DIR) / "stride_biped" / "robot.yaml";

class CycleCoreTest : public ::testing::Test {
 protected:
  CycleCoreTest()
      : config_(load_robot_config(kRobotYaml)),
        can_(to_can_robot_config(config_)),
        robot_(can_),
        hal_(can_, robot_.buses()),
        posture_(posture_hold_config(config_)),
        core_(hal_, posture_, {config_.period_ns(), 0, TimeSource::kSimulated}) {
    for (std::size_t j = 0; j < can_.joints.size(); ++j) robot_.set_joint_position(j, 0.0);
  }

  // Lockstep: the core runs, then the "simulator" (the fake drives) answers.
  CycleReport step() {
    const CycleReport r = core_.run_once(t_ns_);
    robot_.serve();
    t_ns_ += config_.period_ns();
    return r;
  }

  RobotConfig config_;
  hal::CanRobotConfig can_;
  test::FakeRobot robot_;
  hal::CanRobotHal hal_;
  PostureHold posture_;
  CycleCore core_;
  std::int64_t t_ns_ = 0;
};

TEST_F(CycleCoreTest, OneCycleSendsExactlyOneFramePerJoint) {
  for (int cycle = 0; cycle < 4; ++cycle) {
    SCOPED_TRACE(cycle);
    std::vector<std::size_t> before(can_.joints.size());
    for (std::size_t j = 0; j < can_.joints.size(); ++j) {
      before[j] = robot_.drive_of(j).frames_received;
    }
    std::vector<std::size_t> calls_before;
    for (std::size_t b = 0; b < can_.buses.size(); ++b) {
      calls_before.push_back(robot_.counting(b).send_calls);
    }
    const CycleReport r = step();
    EXPECT_EQ(r.write.frames_sent, 12u);
    EXPECT_EQ(r.write.frames_dropped, 0u);
    for (std::size_t j = 0; j < can_.joints.size(); ++j) {
      EXPECT_EQ(robot_.drive_of(j).frames_received, before[j] + 1) << can_.joints[j].name;
    }
    for (std::size_t b = 0; b < can_.buses.size(); ++b) {
      EXPECT_EQ(robot_.counting(b).send_calls, calls_before[b] + 1) << can_.buses[b].name;
      EXPECT_EQ(robot_.counting(b).last_batch, 3u) << can_.buses[b].name;
    }
  }
}

TEST_F(CycleCoreTest, PostureHoldStartsUpThroughTheHal) {
  step();  // enter motor mode
  for (std::size_t j = 0; j < can_.joints.size(); ++j) {
    EXPECT_EQ(robot_.drive_of(j).last_special, hal::MitSpecial::kEnterMotorMode);
  }
  step();  // the replies to "enter" are read: every joint fresh, the ramp starts at q = 0
  EXPECT_EQ(posture_.phase(), PostureHold::Phase::kRamping);
  for (std::size_t j = 0; j < 12; ++j) {
    EXPECT_TRUE(core_.state().joints[j].fresh) << j;
    EXPECT_NEAR(core_.state().joints[j].q_rad, 0.0, 1e-3) << j;
    EXPECT_EQ(core_.command().joints[j].request, hal::DriveRequest::kCommand);
  }
  // Commands arrive drive-side with direction applied: r_knee (direction -1) at its ramp start.
  const std::size_t r_knee = *config_.joint_index("r_knee");
  ASSERT_TRUE(robot_.drive_of(r_knee).last_command.has_value());
  EXPECT_NEAR(robot_.drive_of(r_knee).last_command->p_rad, 0.0, 1e-3);
  EXPECT_NEAR(robot_.drive_of(r_knee).last_command->kp, config_.joints[r_knee].gains.kp_Nm_per_rad,
              0.2);

  // After the 2 s ramp the drives receive the standing posture, r_knee at -0.6 drive-side.
  for (int k = 0; k < 1010; ++k) step();
  EXPECT_EQ(posture_.phase(), PostureHold::Phase::kHolding);
  EXPECT_NEAR(robot_.drive_of(r_knee).last_command->p_rad, -0.6, 1e-3);
  EXPECT_EQ(core_.timing().cycles(), 1012u);
}

// A controller that commands nothing: the core's reset means nothing is sent.
class SilentController final : public Controller {
 public:
  void step(std::int64_t, const hal::RobotState&, hal::RobotCommand&) override { ++steps; }
  int steps = 0;
};

TEST_F(CycleCoreTest, RequestsAreResetEveryCycle) {
  step();
  step();
  SilentController silent;
  CycleCore core(hal_, silent, {config_.period_ns(), 0, TimeSource::kSimulated});
  const CycleReport r = core.run_once(t_ns_);
  EXPECT_EQ(silent.steps, 1);
  EXPECT_EQ(r.write.frames_sent, 0u);
  EXPECT_EQ(core.command().num_joints, 12u);
}

TEST_F(CycleCoreTest, SimulatedTimeCountsComputeAgainstTheDeadline) {
  SilentController silent;
  CycleCore strict(hal_, silent, {config_.period_ns(), 1, TimeSource::kSimulated});  // 1 ns
  for (int k = 0; k < 3; ++k) {
    const CycleReport r = strict.run_once(t_ns_ + k * config_.period_ns());
    EXPECT_TRUE(r.timing.deadline_missed);
    EXPECT_EQ(r.timing.wake_latency_ns, -1);
    EXPECT_GT(r.timing.compute_ns, 0);
  }
  EXPECT_EQ(strict.timing().deadline_misses(), 3u);
  EXPECT_EQ(strict.timing().consecutive_misses(), 3u);
  EXPECT_EQ(strict.timing().wake_latency().count(), 0u);

  // A 1 s deadline (not the 2 ms period: shared CI machines and sanitizer builds stall now and
  // then) is never missed.
  CycleCore lenient(hal_, silent, {config_.period_ns(), 1'000'000'000, TimeSource::kSimulated});
  for (int k = 0; k < 5; ++k) EXPECT_FALSE(lenient.run_once(t_ns_ + k).timing.deadline_missed);
  EXPECT_EQ(lenient.timing().deadline_misses(), 0u);
  EXPECT_EQ(lenient.timing().cycles(), 5u);
}

TEST_F(CycleCoreTest, MonotonicTimeMeasuresWakeLatency) {
  SilentController silent;
  CycleCore rt(hal_, silent, {2'000'000, 0, TimeSource::kMonotonic});
  // Scheduled 5 ms ago: 5 ms late, past a 2 ms deadline.
  CycleReport r = rt.run_once(monotonic_now_ns() - 5'000'000);
  EXPECT_GE(r.timing.wake_latency_ns, 5'000'000);
  EXPECT_TRUE(r.timing.deadline_missed);
  // On time: sleep to an absolute wake time just ahead.
  const std::int64_t wake = monotonic_now_ns() + 1'000'000;
  sleep_until_ns(wake);
  r = rt.run_once(wake);
  EXPECT_GE(r.timing.wake_latency_ns, 0);
  // Sanity only (a loaded machine can oversleep by milliseconds): measured against the schedule.
  EXPECT_LT(r.timing.wake_latency_ns, 100'000'000);
  EXPECT_EQ(rt.timing().wake_latency().count(), 2u);
  EXPECT_EQ(rt.timing().consecutive_misses(), r.timing.deadline_missed ? 2u : 0u);
  EXPECT_NE(rt.timing().summary().find("wake latency:"), std::string::npos);
}

TEST(CycleCoreOptions, AreValidated) {
  hal::CanRobotConfig can = to_can_robot_config(load_robot_config(kRobotYaml));
  test::FakeRobot robot(can);
  hal::CanRobotHal hal(can, robot.buses());
  SilentController c;
  EXPECT_THROW(CycleCore(hal, c, {0, 0, TimeSource::kSimulated}), std::invalid_argument);
  EXPECT_THROW(CycleCore(hal, c, {1'000'000, -1, TimeSource::kSimulated}), std::invalid_argument);
  CycleCore ok(hal, c, {1'000'000, 0, TimeSource::kSimulated});
  EXPECT_EQ(ok.options().deadline_ns, 1'000'000);
}

}  // namespace
}  // namespace stride::firmware
