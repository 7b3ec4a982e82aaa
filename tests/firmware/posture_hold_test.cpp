// PostureHold phases and the ramp: no jump at the start, the target at the end.
#include "stride/firmware/posture_hold.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace stride::firmware {
namespace {

using hal::DriveRequest;
using Phase = PostureHold::Phase;

constexpr std::int64_t kPeriodNs = 2'000'000;

PostureHoldConfig two_joints(double ramp_s, bool enter) {
  return {{0.5, -0.2}, {100.0, 40.0}, {2.0, 1.0}, ramp_s, enter};
}

hal::RobotState measured(double q0, double q1, bool fresh = true) {
  hal::RobotState s;
  s.num_joints = 2;
  s.joints[0].q_rad = q0;
  s.joints[1].q_rad = q1;
  for (int i = 0; i < 2; ++i) s.joints[i].valid = s.joints[i].fresh = fresh;
  return s;
}

hal::RobotCommand blank() {
  hal::RobotCommand c;
  c.num_joints = 2;
  return c;
}

TEST(PostureHold, EntersMotorModeWaitsThenRampsWithoutAJump) {
  PostureHold ctrl(two_joints(1.0, true));
  EXPECT_EQ(ctrl.phase(), Phase::kEnterMotorMode);
  hal::RobotCommand cmd = blank();
  ctrl.step(0, measured(0, 0, false), cmd);
  EXPECT_EQ(cmd.joints[0].request, DriveRequest::kEnterMotorMode);
  EXPECT_EQ(cmd.joints[1].request, DriveRequest::kEnterMotorMode);
  EXPECT_EQ(ctrl.phase(), Phase::kWaitForState);

  // No fresh state yet: zero-gain commands keep the drives answering, nothing moves.
  cmd = blank();
  ctrl.step(kPeriodNs, measured(0, 0, false), cmd);
  EXPECT_EQ(cmd.joints[0].request, DriveRequest::kCommand);
  EXPECT_EQ(cmd.joints[0].kp_Nm_per_rad, 0.0);
  EXPECT_EQ(cmd.joints[0].kd_Nm_s_per_rad, 0.0);
  EXPECT_EQ(cmd.joints[0].tau_ff_Nm, 0.0);
  EXPECT_EQ(ctrl.phase(), Phase::kWaitForState);

  // Fresh state at q = (0.1, 0.3): the ramp starts exactly there.
  const std::int64_t t0 = 2 * kPeriodNs;
  cmd = blank();
  ctrl.step(t0, measured(0.1, 0.3), cmd);
  EXPECT_EQ(ctrl.phase(), Phase::kRamping);
  EXPECT_DOUBLE_EQ(cmd.joints[0].q_rad, 0.1);
  EXPECT_DOUBLE_EQ(cmd.joints[1].q_rad, 0.3);
  EXPECT_DOUBLE_EQ(cmd.joints[0].dq_radps, 0.0);
  EXPECT_DOUBLE_EQ(cmd.joints[0].kp_Nm_per_rad, 100.0);
  EXPECT_DOUBLE_EQ(cmd.joints[1].kd_Nm_s_per_rad, 1.0);

  // Half way: s(0.5) = 0.5, ds/dt = 30 x 0.25 x 0.25 / 1 s = 1.875 /s.
  cmd = blank();
  ctrl.step(t0 + 500'000'000, measured(0.3, 0.05), cmd);
  EXPECT_NEAR(cmd.joints[0].q_rad, 0.1 + 0.5 * (0.5 - 0.1), 1e-12);
  EXPECT_NEAR(cmd.joints[0].dq_radps, 1.875 * (0.5 - 0.1), 1e-9);
  EXPECT_NEAR(cmd.joints[1].q_rad, 0.3 + 0.5 * (-0.2 - 0.3), 1e-12);
  EXPECT_NEAR(ctrl.ramp_progress(), 0.5, 1e-12);

  // At the end: the target, at rest.
  cmd = blank();
  ctrl.step(t0 + 1'000'000'000, measured(0.5, -0.2), cmd);
  EXPECT_EQ(ctrl.phase(), Phase::kHolding);
  EXPECT_DOUBLE_EQ(cmd.joints[0].q_rad, 0.5);
  EXPECT_DOUBLE_EQ(cmd.joints[1].q_rad, -0.2);
  EXPECT_DOUBLE_EQ(cmd.joints[0].dq_radps, 0.0);
  EXPECT_DOUBLE_EQ(ctrl.ramp_progress(), 1.0);
}

TEST(PostureHold, RampIsSmoothCycleToCycle) {
  PostureHold ctrl(two_joints(1.0, false));
  EXPECT_EQ(ctrl.phase(), Phase::kWaitForState);
  hal::RobotCommand cmd = blank();
  ctrl.step(0, measured(-0.1, 0.4), cmd);
  double prev_q = cmd.joints[0].q_rad, prev_dq = cmd.joints[0].dq_radps;
  // Peak velocity 1.875 x 0.6 rad / 1 s = 1.125 rad/s: at most 2.25 mrad per 2 ms cycle; the
  // velocity reference changes by at most (max |d2s/dt2| = 5.77 /s^2) x 0.6 x 2 ms = 7 mrad/s.
  for (std::int64_t t = kPeriodNs; t <= 1'100'000'000; t += kPeriodNs) {
    cmd = blank();
    ctrl.step(t, measured(0, 0), cmd);
    EXPECT_LE(std::abs(cmd.joints[0].q_rad - prev_q), 0.00226) << t;
    EXPECT_LE(std::abs(cmd.joints[0].dq_radps - prev_dq), 0.0071) << t;
    EXPECT_LE(std::abs(cmd.joints[0].dq_radps), 1.1251) << t;
    prev_q = cmd.joints[0].q_rad;
    prev_dq = cmd.joints[0].dq_radps;
  }
  EXPECT_EQ(ctrl.phase(), Phase::kHolding);
  EXPECT_DOUBLE_EQ(prev_q, 0.5);
}

TEST(PostureHold, WithoutRampHoldsFromTheFirstCommand) {
  PostureHold ctrl(two_joints(0.0, false));
  EXPECT_EQ(ctrl.phase(), Phase::kHolding);
  hal::RobotCommand cmd = blank();
  ctrl.step(0, measured(0, 0, false), cmd);
  EXPECT_EQ(cmd.joints[0].request, DriveRequest::kCommand);
  EXPECT_DOUBLE_EQ(cmd.joints[0].q_rad, 0.5);
  EXPECT_DOUBLE_EQ(cmd.joints[0].kp_Nm_per_rad, 100.0);
}

TEST(PostureHold, RestartRampsFromWhereTheRobotIs) {
  PostureHold ctrl(two_joints(0.5, false));
  hal::RobotCommand cmd = blank();
  ctrl.step(0, measured(0.0, 0.0), cmd);
  ctrl.step(600'000'000, measured(0.5, -0.2), cmd);
  ASSERT_EQ(ctrl.phase(), Phase::kHolding);
  ctrl.restart_ramp();
  EXPECT_EQ(ctrl.phase(), Phase::kWaitForState);
  cmd = blank();
  ctrl.step(700'000'000, measured(0.2, 0.1), cmd);
  EXPECT_EQ(ctrl.phase(), Phase::kRamping);
  EXPECT_DOUBLE_EQ(cmd.joints[0].q_rad, 0.2);
}

TEST(PostureHold, RejectsBadConfigs) {
  PostureHoldConfig c = two_joints(1.0, true);
  c.kp_Nm_per_rad.pop_back();
  EXPECT_THROW(PostureHold{c}, std::invalid_argument);
  c = two_joints(-1.0, true);
  EXPECT_THROW(PostureHold{c}, std::invalid_argument);
  c = two_joints(1.0, true);
  c.target_q_rad[0] = std::nan("");
  EXPECT_THROW(PostureHold{c}, std::invalid_argument);
}

TEST(PostureHold, ConfigFromRobotYaml) {
  const RobotConfig rc =
      load_robot_config(std::filesystem::path(STRIDE_ROBOTS_DIR) / "stride_biped" / "robot.yaml");
  const PostureHoldConfig p = posture_hold_config(rc);
  ASSERT_EQ(p.target_q_rad.size(), 12u);
  EXPECT_DOUBLE_EQ(p.target_q_rad[3], 0.6);  // l_knee
  EXPECT_DOUBLE_EQ(p.kp_Nm_per_rad[3], rc.joints[3].gains.kp_Nm_per_rad);
  EXPECT_DOUBLE_EQ(p.ramp_time_s, 2.0);
  EXPECT_TRUE(p.enter_motor_mode);
}

}  // namespace
}  // namespace stride::firmware
