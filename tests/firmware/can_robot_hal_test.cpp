// CanRobotHal over the in-process wire, against fake MIT drives.
#include "stride/hal/can_robot_hal.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "fake_drives.hpp"
#include "stride/hal/bus_load.hpp"
#include "stride/hal/gantry_protocol.hpp"
#include "stride/hal/in_process_can.hpp"
#include "stride/hal/sensor_protocol.hpp"

namespace stride::hal {
namespace {

using test::CountingBus;
using test::FakeDriveBus;

constexpr std::int64_t kPeriodNs = 2'000'000;  // 500 Hz
// Quantisation of the default MIT ranges: p 25 rad / 65535, v 16 rad/s / 4095, tau 288 N·m / 4095.
constexpr double kPTol = 1e-3;
constexpr double kVTol = 1e-2;
constexpr double kTauTol = 0.1;

// Two buses with different host ids. Bus 0: j0 (drive 1, +1, offset 0), j1 (drive 2, -1, offset
// 0.5), the IMU. Bus 1: j2 (drive 1 again: ids only need to be unique per bus), the F/T sensor.
CanRobotConfig test_config() {
  CanRobotConfig c;
  c.buses = {{"b0", "vcan0", 1'000'000, 0x000}, {"b1", "vcan1", 1'000'000, 0x010}};
  CanJointConfig j;
  j.position_min_rad = -2.0;
  j.position_max_rad = 2.0;
  j.velocity_max_radps = 5.7;
  j.name = "j0", j.bus = 0, j.drive_id = 1, j.direction = 1, j.zero_offset_rad = 0.0;
  c.joints.push_back(j);
  j.name = "j1", j.bus = 0, j.drive_id = 2, j.direction = -1, j.zero_offset_rad = 0.5;
  c.joints.push_back(j);
  j.name = "j2", j.bus = 1, j.drive_id = 1, j.direction = 1, j.zero_offset_rad = 0.0;
  c.joints.push_back(j);
  c.has_imu = true;
  c.imu = {0, 0x40, 0.0};
  c.ft_sensors = {{"foot", 1, 0x50, 0.0}};
  c.loop_rate_hz = 500.0;
  return c;
}

class CanRobotHalTest : public ::testing::Test {
 protected:
  explicit CanRobotHalTest(const CanRobotConfig& config = test_config())
      : w0_("w0"),
        w1_("w1"),
        h0_(w0_.open_endpoint("host")),
        h1_(w1_.open_endpoint("host")),
        d0_(w0_.open_endpoint("drives")),
        d1_(w1_.open_endpoint("drives")),
        c0_(h0_),
        c1_(h1_),
        fd0_(d0_, 0x000),
        fd1_(d1_, 0x010),
        config_(config),
        hal_(config, {&c0_, &c1_}) {
    fd0_.add(1);
    fd0_.add(2);
    fd1_.add(1);
  }

  // One cycle as the firmware runs it: write, the drives answer, read.
  HalIoStats cycle(const RobotCommand& cmd) {
    hal_.write(cmd);
    fd0_.serve();
    fd1_.serve();
    return hal_.read(now_ += kPeriodNs, state_);
  }
  HalIoStats cycle() { return cycle(zero_gain_all()); }

  // A command every drive answers without moving: kp = kd = 0.
  RobotCommand zero_gain_all() const {
    RobotCommand cmd;
    cmd.num_joints = hal_.num_joints();
    for (std::size_t i = 0; i < cmd.num_joints; ++i) cmd.joints[i].request = DriveRequest::kCommand;
    return cmd;
  }

  InProcessCanWire w0_, w1_;
  InProcessCanBus &h0_, &h1_, &d0_, &d1_;
  CountingBus c0_, c1_;
  FakeDriveBus fd0_, fd1_;
  CanRobotConfig config_;
  CanRobotHal hal_;
  RobotState state_{};
  std::int64_t now_ = 0;
};

TEST_F(CanRobotHalTest, RepliesAreDecodedWithDirectionAndOffset) {
  fd0_.drive(1).p_rad = 0.3;
  fd0_.drive(2).p_rad = 1.2;  // j1: q = -(1.2 - 0.5) = -0.7
  fd0_.drive(2).v_radps = 0.4;
  fd0_.drive(2).tau_Nm = 10.0;
  fd0_.drive(2).temperature_raw = 75;  // 75 - 40 = 35 °C
  fd0_.drive(2).error_code = 0x02;
  const HalIoStats io = cycle();

  EXPECT_EQ(io.frames_received, 3u);  // one reply per joint, both buses
  EXPECT_EQ(state_.num_joints, 3u);
  EXPECT_EQ(state_.stamp_ns, now_);
  EXPECT_NEAR(state_.joints[0].q_rad, 0.3, kPTol);
  const JointState& j1 = state_.joints[1];
  EXPECT_TRUE(j1.valid);
  EXPECT_TRUE(j1.fresh);
  EXPECT_EQ(j1.missed_reads, 0u);
  EXPECT_EQ(j1.age_ns, 0);
  EXPECT_NEAR(j1.q_rad, -0.7, kPTol);
  EXPECT_NEAR(j1.dq_radps, -0.4, kVTol);
  EXPECT_NEAR(j1.tau_Nm, -10.0, kTauTol);
  EXPECT_TRUE(j1.has_temperature);
  EXPECT_DOUBLE_EQ(j1.temperature_C, 35.0);
  EXPECT_EQ(j1.drive_error, 0x02);
  EXPECT_EQ(j1.rejected_frames, 0u);
}

TEST_F(CanRobotHalTest, CommandsAreConvertedToTheDriveSide) {
  RobotCommand cmd = zero_gain_all();
  JointCommand& jc = cmd.joints[1];  // direction -1, offset 0.5
  jc.q_rad = 0.3;
  jc.dq_radps = 0.2;
  jc.kp_Nm_per_rad = 100.0;
  jc.kd_Nm_s_per_rad = 2.0;
  jc.tau_ff_Nm = 5.0;
  cycle(cmd);

  const auto& got = fd0_.drive(2).last_command;
  ASSERT_TRUE(got.has_value());
  EXPECT_NEAR(got->p_rad, -0.3 + 0.5, kPTol);  // p = d q + o
  EXPECT_NEAR(got->v_radps, -0.2, kVTol);
  EXPECT_NEAR(got->kp, 100.0, 0.2);
  EXPECT_NEAR(got->kd, 2.0, 0.01);
  EXPECT_NEAR(got->tau_ff_Nm, -5.0, kTauTol);
  // And the helpers invert each other.
  const CanJointConfig& j = config_.joints[1];
  EXPECT_DOUBLE_EQ(joint_position_from_drive(j, drive_position_from_joint(j, 0.3)), 0.3);
}

TEST_F(CanRobotHalTest, MissingRepliesGoStaleAndAreCounted) {
  fd0_.drive(1).p_rad = 0.25;
  cycle();
  ASSERT_TRUE(state_.joints[0].fresh);
  const std::int64_t last_reply = now_;

  fd0_.drive(1).respond = false;
  for (int k = 0; k < 3; ++k) cycle();
  const JointState& j0 = state_.joints[0];
  EXPECT_TRUE(j0.valid);
  EXPECT_FALSE(j0.fresh);
  EXPECT_EQ(j0.missed_reads, 3u);
  EXPECT_EQ(j0.age_ns, now_ - last_reply);
  EXPECT_NEAR(j0.q_rad, 0.25, kPTol);   // the last value is kept
  EXPECT_TRUE(state_.joints[1].fresh);  // the others are unaffected

  fd0_.drive(1).respond = true;
  cycle();
  EXPECT_TRUE(state_.joints[0].fresh);
  EXPECT_EQ(state_.joints[0].missed_reads, 0u);
}

TEST_F(CanRobotHalTest, AJointThatNeverAnsweredIsInvalid) {
  fd1_.drive(1).respond = false;
  cycle();
  cycle();
  EXPECT_FALSE(state_.joints[2].valid);
  EXPECT_FALSE(state_.joints[2].fresh);
  EXPECT_EQ(state_.joints[2].missed_reads, 2u);
}

TEST_F(CanRobotHalTest, UnknownIdsAreCountedPerBus) {
  CanFrame stray;
  stray.id = 0x123;
  stray.len = 8;
  fd0_.send_raw(stray);
  test::FakeDrive ghost;
  ghost.id = 9;  // no joint has drive id 9: a reply from it is unknown
  fd0_.send_raw(fd0_.make_reply(ghost));
  CanFrame empty;  // a zero-length frame on the host id has no drive id at all
  empty.id = 0x000;
  empty.len = 0;
  fd0_.send_raw(empty);
  cycle();
  EXPECT_EQ(state_.buses[0].unknown_id_frames, 3u);
  EXPECT_EQ(state_.buses[1].unknown_id_frames, 0u);
  EXPECT_EQ(state_.num_buses, 2u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(state_.joints[i].rejected_frames, 0u);
}

TEST_F(CanRobotHalTest, WrongLengthRepliesAreRejectedOnTheJoint) {
  fd0_.drive(1).p_rad = 0.1;
  cycle();
  fd0_.drive(1).p_rad = 0.12;
  fd0_.drive(1).reply_len = 5;  // malformed
  cycle();
  EXPECT_EQ(state_.joints[0].rejected_frames, 1u);
  EXPECT_FALSE(state_.joints[0].fresh);
  EXPECT_NEAR(state_.joints[0].q_rad, 0.1, kPTol);

  fd0_.drive(1).reply_len = 6;  // valid MIT length, but not what this drive is configured to send
  cycle();
  EXPECT_EQ(state_.joints[0].rejected_frames, 2u);
  EXPECT_FALSE(state_.joints[0].fresh);
}

TEST_F(CanRobotHalTest, ImplausibleJumpIsRejectedUntilTimeAllowsIt) {
  fd0_.drive(1).p_rad = 0.1;
  cycle();
  ASSERT_NEAR(state_.joints[0].q_rad, 0.1, kPTol);

  // 2 ms later 0.9 rad away. Allowed: 5.7 rad/s x (2 ms + one 2 ms period) + 0.05 = 0.0728 rad.
  fd0_.drive(1).p_rad = 1.0;
  cycle();
  EXPECT_EQ(state_.joints[0].rejected_frames, 1u);
  EXPECT_FALSE(state_.joints[0].fresh);
  EXPECT_NEAR(state_.joints[0].q_rad, 0.1, kPTol);

  // A move the velocity limit allows is accepted: 0.05 rad, 4 ms after the last trusted reply
  // (allowed 5.7 x (4 + 2) ms + 0.05 = 0.084 rad).
  fd0_.drive(1).p_rad = 0.15;
  cycle();
  EXPECT_TRUE(state_.joints[0].fresh);
  EXPECT_NEAR(state_.joints[0].q_rad, 0.15, kPTol);

  // A real move that persists is accepted once 0.85 rad <= 5.7 x (dt + 2 ms) + 0.05, i.e. after
  // dt >= 138 ms: the joint was stale meanwhile, never locked out.
  fd0_.drive(1).p_rad = 1.0;
  std::uint64_t rejected_before = state_.joints[0].rejected_frames;
  for (int k = 0; k < 100; ++k) {
    cycle();
    if (state_.joints[0].fresh) break;
  }
  EXPECT_TRUE(state_.joints[0].fresh);
  EXPECT_NEAR(state_.joints[0].q_rad, 1.0, kPTol);
  EXPECT_GT(state_.joints[0].rejected_frames, rejected_before);
}

TEST_F(CanRobotHalTest, PositionsOutsideTheCalibratedRangeAreRejected) {
  // Limits +-2 rad, margin 0.2 rad: 2.5 rad is impossible, even on the very first reply.
  fd0_.drive(1).p_rad = 2.5;
  cycle();
  EXPECT_FALSE(state_.joints[0].valid);
  EXPECT_EQ(state_.joints[0].rejected_frames, 1u);
  // A saturated field (the range end) is no measurement either.
  fd0_.drive(1).p_rad = 12.5;
  cycle();
  EXPECT_FALSE(state_.joints[0].valid);
  EXPECT_EQ(state_.joints[0].rejected_frames, 2u);
  // 2.1 rad is within the margin.
  fd0_.drive(1).p_rad = 2.1;
  cycle();
  EXPECT_TRUE(state_.joints[0].valid);
  EXPECT_NEAR(state_.joints[0].q_rad, 2.1, kPTol);
}

TEST_F(CanRobotHalTest, NonFiniteCommandIsNotSentAndIsCounted) {
  cycle();
  const std::size_t before0 = fd0_.drive(1).frames_received;
  const std::size_t before1 = fd0_.drive(2).frames_received;
  RobotCommand cmd = zero_gain_all();
  cmd.joints[0].q_rad = std::numeric_limits<double>::quiet_NaN();
  cmd.joints[2].kp_Nm_per_rad = std::numeric_limits<double>::infinity();
  const HalIoStats io = hal_.write(cmd);
  fd0_.serve();
  fd1_.serve();
  EXPECT_EQ(io.frames_sent, 1u);
  EXPECT_EQ(io.frames_dropped, 2u);
  EXPECT_EQ(fd0_.drive(1).frames_received, before0);  // nothing reached drive 1 on bus 0
  EXPECT_EQ(fd0_.drive(2).frames_received, before1 + 1);
  EXPECT_EQ(hal_.tx_stats(0).refused_non_finite, 1u);
  EXPECT_EQ(hal_.tx_stats(2).refused_non_finite, 1u);
  hal_.read(now_ += kPeriodNs, state_);
  EXPECT_EQ(state_.buses[0].counters.tx_dropped_invalid, 1u);
  EXPECT_EQ(state_.buses[1].counters.tx_dropped_invalid, 1u);
  EXPECT_GE(state_.buses[0].counters.tx_dropped, 1u);
}

TEST_F(CanRobotHalTest, OutOfRangeCommandIsClampedAndSent) {
  RobotCommand cmd = zero_gain_all();
  cmd.joints[0].kp_Nm_per_rad = 900.0;  // range 0..500
  cycle(cmd);
  EXPECT_EQ(hal_.tx_stats(0).clamped, 1u);
  ASSERT_TRUE(fd0_.drive(1).last_command.has_value());
  EXPECT_NEAR(fd0_.drive(1).last_command->kp, 500.0, 1e-9);
}

TEST_F(CanRobotHalTest, MultiBusRoutingKeepsEachJointOnItsBus) {
  // Only j2 (bus 1, drive id 1) is commanded; bus 0 also has a drive with id 1.
  fd0_.clear_log();
  fd1_.clear_log();
  RobotCommand cmd;
  cmd.num_joints = 3;
  cmd.joints[2].request = DriveRequest::kCommand;
  cmd.joints[2].q_rad = 0.7;
  cmd.joints[2].kp_Nm_per_rad = 10.0;
  fd1_.drive(1).p_rad = 0.65;
  cycle(cmd);
  EXPECT_TRUE(fd0_.log().empty());
  ASSERT_EQ(fd1_.log().size(), 1u);
  EXPECT_EQ(fd1_.log()[0].id, 1u);
  ASSERT_TRUE(fd1_.drive(1).last_command.has_value());
  EXPECT_NEAR(fd1_.drive(1).last_command->p_rad, 0.7, kPTol);
  EXPECT_FALSE(fd0_.drive(1).last_command.has_value());
  EXPECT_NEAR(state_.joints[2].q_rad, 0.65, kPTol);
  EXPECT_FALSE(state_.joints[0].valid);

  // A reply from "drive 1" on bus 1's host id never updates bus 0's j0, and vice versa.
  test::FakeDrive other;
  other.id = 1;
  other.p_rad = -0.4;
  fd0_.send_raw(fd0_.make_reply(other));  // host id 0x000 on bus 0: j0
  hal_.read(now_ += kPeriodNs, state_);
  EXPECT_NEAR(state_.joints[0].q_rad, -0.4, kPTol);
  EXPECT_FALSE(state_.joints[2].fresh);
  EXPECT_NEAR(state_.joints[2].q_rad, 0.65, kPTol);

  // Bus 1 listens on 0x010 only: a reply sent to 0x000 there is nobody's.
  fd0_.send_raw(fd0_.make_reply(other));  // (bus 0 again, to show the counters stay apart)
  CanFrame wrong_host = fd0_.make_reply(other);
  fd1_.send_raw(wrong_host);  // id 0x000 on bus 1
  hal_.read(now_ += kPeriodNs, state_);
  EXPECT_EQ(state_.buses[1].unknown_id_frames, 1u);
  EXPECT_EQ(state_.buses[0].unknown_id_frames, 0u);
  EXPECT_FALSE(state_.joints[2].fresh);
}

TEST_F(CanRobotHalTest, ExactlyOneFramePerJointAndOneSendPerBus) {
  cycle();
  EXPECT_EQ(c0_.send_calls, 1u);
  EXPECT_EQ(c0_.last_batch, 2u);
  EXPECT_EQ(c1_.send_calls, 1u);
  EXPECT_EQ(c1_.last_batch, 1u);
  EXPECT_EQ(fd0_.drive(1).frames_received, 1u);
  EXPECT_EQ(fd0_.drive(2).frames_received, 1u);
  EXPECT_EQ(fd1_.drive(1).frames_received, 1u);

  // kNone sends nothing at all; a bus with nothing to send is not called.
  RobotCommand none;
  none.num_joints = 3;
  const HalIoStats io = hal_.write(none);
  EXPECT_EQ(io.frames_sent, 0u);
  EXPECT_EQ(c0_.send_calls, 1u);
  EXPECT_EQ(c1_.send_calls, 1u);
}

TEST_F(CanRobotHalTest, SpecialRequestsSendTheSpecialFrames) {
  RobotCommand cmd;
  cmd.num_joints = 3;
  cmd.joints[0].request = DriveRequest::kEnterMotorMode;
  cmd.joints[1].request = DriveRequest::kSetZero;
  cmd.joints[2].request = DriveRequest::kExitMotorMode;
  cycle(cmd);
  EXPECT_EQ(fd0_.drive(1).last_special, MitSpecial::kEnterMotorMode);
  EXPECT_EQ(fd0_.drive(2).last_special, MitSpecial::kSetZero);
  EXPECT_EQ(fd1_.drive(1).last_special, MitSpecial::kExitMotorMode);
  // Drives answer special frames too.
  EXPECT_TRUE(state_.joints[0].fresh);
  EXPECT_TRUE(state_.joints[2].fresh);
}

TEST_F(CanRobotHalTest, SensorsAreDecodedOnTheirBusOnly) {
  ImuSample imu;
  imu.world_q_imu_wxyz = {0.9238795, 0.0, 0.3826834, 0.0};  // 45 deg about y
  imu.gyro_radps = {0.1, -0.2, 0.3};
  imu.accel_mps2 = {0.0, 0.0, 9.81};
  std::array<CanFrame, kImuFrameCount> imu_frames;
  imu_encode(0x40, 7, imu, imu_frames);
  for (const CanFrame& f : imu_frames) fd0_.send_raw(f);

  FtSample ft;
  ft.force_N = {1.0, 2.0, 150.0};
  ft.torque_Nm = {0.5, -0.5, 0.0};
  std::array<CanFrame, kFtFrameCount> ft_frames;
  ft_encode(0x50, 3, ft, ft_frames);
  for (const CanFrame& f : ft_frames) fd1_.send_raw(f);
  for (const CanFrame& f : ft_frames) fd0_.send_raw(f);  // wrong bus: nobody's there

  cycle();
  EXPECT_TRUE(state_.imu.fresh);
  EXPECT_TRUE(state_.imu.valid);
  EXPECT_NEAR(state_.imu.world_q_imu_wxyz[2], 0.3826834, 1e-3);
  EXPECT_NEAR(state_.imu.gyro_radps[1], -0.2, 2e-3);
  EXPECT_NEAR(state_.imu.accel_mps2[2], 9.81, 1e-2);
  ASSERT_EQ(state_.num_ft, 1u);
  EXPECT_TRUE(state_.ft[0].fresh);
  EXPECT_NEAR(state_.ft[0].force_N[2], 150.0, 0.1);
  EXPECT_NEAR(state_.ft[0].torque_Nm[1], -0.5, 0.01);
  EXPECT_EQ(state_.buses[0].unknown_id_frames, 2u);
  EXPECT_EQ(state_.buses[1].unknown_id_frames, 0u);

  cycle();
  EXPECT_FALSE(state_.imu.fresh);
  EXPECT_TRUE(state_.imu.valid);
  EXPECT_EQ(state_.imu.missed_reads, 1u);
  EXPECT_EQ(state_.imu.age_ns, kPeriodNs);
  EXPECT_EQ(state_.ft[0].missed_reads, 1u);
}

TEST_F(CanRobotHalTest, BusStateAndDroppedFramesAreReported) {
  w1_.set_down(true);
  const HalIoStats io = hal_.write(zero_gain_all());
  EXPECT_EQ(io.frames_sent, 2u);
  EXPECT_EQ(io.frames_dropped, 1u);
  hal_.read(now_ += kPeriodNs, state_);
  EXPECT_EQ(state_.buses[1].state, CanBusState::kDown);
  EXPECT_EQ(state_.buses[1].counters.tx_dropped_netdown, 1u);
  EXPECT_EQ(state_.buses[0].state, CanBusState::kActive);
}

TEST_F(CanRobotHalTest, StateIsCompleteEvenInAFreshStruct) {
  fd0_.drive(1).p_rad = 0.2;
  cycle();
  // The HAL keeps the authoritative state: a caller passing a new struct still gets everything.
  RobotState fresh_struct;
  fd0_.drive(1).respond = false;
  hal_.write(zero_gain_all());
  fd0_.serve();
  fd1_.serve();
  hal_.read(now_ += kPeriodNs, fresh_struct);
  EXPECT_TRUE(fresh_struct.joints[0].valid);
  EXPECT_NEAR(fresh_struct.joints[0].q_rad, 0.2, kPTol);
  EXPECT_EQ(fresh_struct.joints[0].missed_reads, 1u);
}

class CanRobotHalRxCapTest : public CanRobotHalTest {
 protected:
  static CanRobotConfig capped() {
    CanRobotConfig c = test_config();
    c.max_rx_frames_per_bus = 40;
    return c;
  }
  CanRobotHalRxCapTest() : CanRobotHalTest(capped()) {}
};

TEST_F(CanRobotHalRxCapTest, AFloodIsDrainedOverSeveralCycles) {
  CanFrame stray;
  stray.id = 0x300;
  stray.len = 8;
  for (int k = 0; k < 100; ++k) fd0_.send_raw(stray);
  EXPECT_EQ(hal_.read(now_ += kPeriodNs, state_).frames_received, 40u);
  EXPECT_EQ(hal_.read(now_ += kPeriodNs, state_).frames_received, 40u);
  EXPECT_EQ(hal_.read(now_ += kPeriodNs, state_).frames_received, 20u);
  EXPECT_EQ(state_.buses[0].unknown_id_frames, 100u);
}

TEST(CanRobotHalConstruction, RefusesAnInvalidConfigNamingTheKey) {
  InProcessCanWire w0("w0"), w1("w1");
  InProcessCanBus& b0 = w0.open_endpoint("host");
  InProcessCanBus& b1 = w1.open_endpoint("host");
  CanRobotConfig c = test_config();
  c.joints[1].drive_id = 1;  // same as j0 on bus 0
  try {
    CanRobotHal hal(c, {&b0, &b1});
    FAIL() << "accepted a duplicate drive id";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("joints[1].drive_id"), std::string::npos) << e.what();
  }
  EXPECT_THROW(CanRobotHal(test_config(), {&b0}), std::invalid_argument);
  EXPECT_THROW(CanRobotHal(test_config(), {&b0, nullptr}), std::invalid_argument);
}

TEST(CanRobotHalValidate, ReportsEveryProblemWithItsPath) {
  CanRobotConfig c = test_config();
  c.joints[0].direction = 0;
  c.joints[1].ranges.kd_max = -1.0;
  c.imu.base_id = 0x001;  // collides with drive 1 on bus 0
  c.joints[2].reply_bytes = 9;
  const std::vector<CanConfigIssue> issues = validate(c);
  auto has = [&](const std::string& path) {
    for (const CanConfigIssue& i : issues) {
      if (i.path == path) return true;
    }
    return false;
  };
  EXPECT_TRUE(has("joints[0].direction"));
  EXPECT_TRUE(has("joints[1].ranges.kd_max"));
  EXPECT_TRUE(has("imu.base_id"));
  EXPECT_TRUE(has("joints[2].reply_bytes"));
  EXPECT_TRUE(validate(test_config()).empty());
}


TEST(CanRobotHalGantry, ReleaseGoesOnTheGantrysBusOnlyWhenRequested) {
  CanRobotConfig c = test_config();
  c.has_gantry = true;
  c.gantry = {1, 0x060};
  InProcessCanWire w0("w0"), w1("w1");
  InProcessCanBus& h0 = w0.open_endpoint("host");
  InProcessCanBus& h1 = w1.open_endpoint("host");
  InProcessCanBus& s0 = w0.open_endpoint("sniffer");
  InProcessCanBus& s1 = w1.open_endpoint("sniffer");
  CanRobotHal hal(c, {&h0, &h1});
  std::array<CanFrame, 8> rx{};

  RobotCommand cmd;
  cmd.num_joints = 3;  // every joint kNone: only the gantry could be on the wire
  hal.write(cmd);
  EXPECT_EQ(s0.receive(rx), 0u);
  EXPECT_EQ(s1.receive(rx), 0u);

  cmd.gantry = GantryRequest::kRelease;
  const HalIoStats io = hal.write(cmd);
  EXPECT_EQ(io.frames_sent, 1u);
  EXPECT_EQ(s0.receive(rx), 0u);
  ASSERT_EQ(s1.receive(rx), 1u);
  EXPECT_EQ(decode_gantry_frame(0x060, rx[0]), GantryRequest::kRelease);

  // With every joint commanded as well, the gantry's frame still fits in the batch.
  cmd = RobotCommand{};
  cmd.num_joints = 3;
  for (std::size_t i = 0; i < 3; ++i) cmd.joints[i].request = DriveRequest::kCommand;
  cmd.gantry = GantryRequest::kRelease;
  EXPECT_EQ(hal.write(cmd).frames_sent, 4u);
  ASSERT_EQ(s1.receive(rx), 2u);
  EXPECT_EQ(decode_gantry_frame(0x060, rx[1]), GantryRequest::kRelease);
}

TEST(CanRobotHalGantry, ConfigIsValidatedAndCountedInTheBusLoad) {
  CanRobotConfig c = test_config();
  c.has_gantry = true;
  c.gantry = {1, 0x060};
  EXPECT_TRUE(validate(c).empty());
  const std::vector<BusLoad> loads = compute_bus_loads(c);
  bool counted = false;
  for (const FrameStream& f : loads[1].streams) counted = counted || f.label == "gantry frames";
  EXPECT_TRUE(counted);
  auto paths = [](const CanRobotConfig& bad) {
    std::string all;
    for (const CanConfigIssue& i : validate(bad)) all += i.path + ": " + i.message + "\n";
    return all;
  };
  c.gantry = {1, 0x050};  // the F/T sensor's first id on bus 1
  EXPECT_NE(paths(c).find("gantry.id: id 0x050 on bus 'b1' is already used by"),
            std::string::npos)
      << paths(c);
  c.gantry = {2, 0x060};
  EXPECT_NE(paths(c).find("gantry.bus"), std::string::npos) << paths(c);
  c.gantry = {0, 0x800};
  EXPECT_NE(paths(c).find("gantry.id"), std::string::npos) << paths(c);
}

}  // namespace
}  // namespace stride::hal
