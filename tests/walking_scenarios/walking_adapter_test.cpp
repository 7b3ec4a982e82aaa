// The firmware side of the walking controller (label unit): the `control:` section of robot.yaml
// (validated key by key with its path), and the adapter's command validation (a rejection names
// the reason and changes nothing) and damping modes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "stride/firmware/config.hpp"
#include "stride/firmware/posture_hold.hpp"
#include "stride/firmware/walking_controller_adapter.hpp"

namespace stride::firmware {
namespace {

const std::string kRobotYaml = std::string(STRIDE_ROBOTS_DIR) + "/stride_biped/robot.yaml";

std::string shipped_text() {
  std::FILE* f = std::fopen(kRobotYaml.c_str(), "rb");
  std::string s;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  std::fclose(f);
  return s;
}

RobotConfig parse_with(const std::string& from, const std::string& to) {
  std::string text = shipped_text();
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  return parse_robot_config(text, "robot.yaml", std::string(STRIDE_ROBOTS_DIR) + "/stride_biped");
}

TEST(ControlConfig, TheShippedConfigHasTheWalkingSection) {
  const RobotConfig c = load_robot_config(kRobotYaml);
  ASSERT_TRUE(c.control.has_value());
  const control::WalkingControllerParams& w = c.control->walking;
  EXPECT_DOUBLE_EQ(w.com_height_m, 0.50);
  EXPECT_DOUBLE_EQ(w.gait.default_timing.double_support_s, 0.2);
  EXPECT_DOUBLE_EQ(w.gait.default_timing.single_support_s, 0.6);
  EXPECT_DOUBLE_EQ(w.stabilizer.kp_per_s, 3.0);
  EXPECT_DOUBLE_EQ(w.stabilizer.ki_per_s2, 1.0);
  EXPECT_DOUBLE_EQ(w.stance_gains.kp_Nm_per_rad[3], 400.0);  // knee
  EXPECT_DOUBLE_EQ(w.swing_gains.kd_Nm_s_per_rad[5], 0.8);   // ankle roll
  EXPECT_STREQ(control::validate(w), "");
}

TEST(ControlConfig, ErrorsNameTheKey) {
  try {
    parse_with("  com_height_m: 0.50", "  com_height_m: 5.0");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.path(), "control.com_height_m") << e.what();
  }
  try {
    // A gain beyond the AK80-64's MIT kd range (5).
    parse_with("      knee: {kp: 400.0, kd: 5.0}", "      knee: {kp: 400.0, kd: 9.0}");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.path(), "control.gains.stance.knee.kd") << e.what();
  }
  try {
    parse_with("    double_support_s: 0.2\n    step_height_m",
               "    double_support_s: 0.9\n    step_height_m");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.path(), "control.gait.double_support_s") << e.what();
  }
  try {
    parse_with("  fall: {max_tilt_rad: 0.6,", "  fall: {max_tilt_radians: 0.6,");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("control.fall"), std::string::npos) << e.what();
  }
}

TEST(ControlConfig, StepAdjustmentIsOnWithADeadbandAboveTheWalksDcmError) {
  const RobotConfig c = load_robot_config(kRobotYaml);
  ASSERT_TRUE(c.control.has_value());
  const control::StepAdjustmentParams& a = c.control->walking.step_adjustment;
  EXPECT_TRUE(a.enabled);
  EXPECT_DOUBLE_EQ(a.deadband_m, 0.05);
  EXPECT_DOUBLE_EQ(a.gain, 1.0);
  EXPECT_STREQ(control::validate(a), "");
  const RobotConfig off =
      parse_with("  step_adjustment: {enabled: true,", "  step_adjustment: {enabled: false,");
  EXPECT_FALSE(off.control->walking.step_adjustment.enabled);
  try {
    parse_with("deadband_m: 0.05,", "deadband_m: -0.01,");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.path(), "control.step_adjustment.deadband_m") << e.what();
  }
  try {
    parse_with("max_radius_m: 0.40,", "max_radius_m: 0.10,");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.path(), "control.step_adjustment.max_radius_m") << e.what();
  }
  try {
    parse_with("half_angle_rad: 1.3}", "half_angle: 1.3}");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("control.step_adjustment"), std::string::npos) << e.what();
  }
}

// The model CoM's error the weight support learns: defaults, and a bad value names its key.
TEST(ControlConfig, ComOffsetLearningIsConfigured) {
  const RobotConfig c = load_robot_config(kRobotYaml);
  ASSERT_TRUE(c.control.has_value());
  EXPECT_DOUBLE_EQ(c.control->com_offset.time_constant_s, 1.0);
  EXPECT_DOUBLE_EQ(c.control->com_offset.offset_max_m, 0.05);
  const std::string at = "  estimator: {contact_on_N";
  const RobotConfig off = parse_with(at, "  com_offset: {offset_max_m: 0.0}\n" + at);
  EXPECT_EQ(off.control->com_offset.offset_max_m, 0.0);
  for (const auto& [bad, key] :
       {std::pair{"{offset_max_m: 0.5}", "control.com_offset.offset_max_m"},
        std::pair{"{time_constant_s: 0}", "control.com_offset.time_constant_s"}}) {
    try {
      parse_with(at, std::string("  com_offset: ") + bad + "\n" + at);
      FAIL() << "accepted " << bad;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.path(), key) << e.what();
    }
  }
}

// COMAN balance recovery (issue 7): the paper's K, d_max, t_wait, lambda and durations, the
// sector scaled to this robot, mu; a bad value or an unknown key is an error naming it.
TEST(ControlConfig, BalanceRecoveryHasThePapersNumbers) {
  const RobotConfig c = load_robot_config(kRobotYaml);
  ASSERT_TRUE(c.control.has_value());
  const control::WalkingControllerParams& w = c.control->walking;
  EXPECT_DOUBLE_EQ(w.attitude_compliance.mu, 0.25);
  EXPECT_TRUE(w.disturbance.enabled);
  EXPECT_DOUBLE_EQ(w.disturbance.k_s, 0.13);
  EXPECT_DOUBLE_EQ(w.disturbance.d_max_m, 0.01);
  EXPECT_DOUBLE_EQ(w.disturbance.t_wait_s, 0.15);
  const control::SteppingStrategyParams& s = w.stepping_strategy;
  EXPECT_DOUBLE_EQ(s.lambda, 300.0);
  EXPECT_DOUBLE_EQ(s.single_step_s, 0.7);
  EXPECT_DOUBLE_EQ(s.two_step_s, 1.0);
  EXPECT_LT(s.delta_m, s.l_max_m - s.l_min_m);  // the paper's side of the topology change
  EXPECT_STREQ(control::validate(s), "");
  const RobotConfig off =
      parse_with("attitude_compliance: {mu: 0.25,", "attitude_compliance: {mu: 0.0,");
  EXPECT_EQ(off.control->walking.attitude_compliance.mu, 0.0);
  try {
    parse_with("attitude_compliance: {mu: 0.25,", "attitude_compliance: {mu: 1.0,");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.path(), "control.attitude_compliance.mu") << e.what();
  }
  try {
    parse_with("l_max_m: 0.33,", "l_max_m: 0.15,");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.path(), "control.stepping_strategy.l_max_m") << e.what();
  }
  try {
    parse_with("t_wait_s: 0.15}", "t_wait: 0.15}");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("control.disturbance"), std::string::npos) << e.what();
  }
}

struct AdapterFixture : ::testing::Test {
  AdapterFixture()
      : robot(load_robot_config(kRobotYaml)),
        adapter(robot, robot.control.value_or(ControlConfig{}), posture_hold_config(robot)) {}
  RobotConfig robot;
  WalkingControllerAdapter adapter;
};

FootstepPlanCommand forward_plan(double stride_m) {
  FootstepPlanCommand p;
  p.num_steps = 2;
  p.steps[0] = {Side::kLeft, {stride_m, 0.1, 0.0}};
  p.steps[1] = {Side::kRight, {stride_m, -0.1, 0.0}};
  p.step_duration_s = 1.0;
  p.double_support_s = 0.3;
  return p;
}

// Trajectory following (issue 8): the bound of Moulard et al. per two steps, the localized frame,
// the gate; a bad value or an unknown key is an error naming it.
TEST(ControlConfig, TrajectoryFollowingHasThePapersBound) {
  const RobotConfig c = load_robot_config(kRobotYaml);
  ASSERT_TRUE(c.control.has_value());
  const control::WalkingControllerParams& w = c.control->walking;
  EXPECT_TRUE(w.correction.enabled);
  EXPECT_DOUBLE_EQ(w.correction.bound.forward_m, 0.05);
  EXPECT_DOUBLE_EQ(w.correction.bound.lateral_m, 0.04);
  EXPECT_DOUBLE_EQ(w.correction.bound.yaw_rad, 0.1);
  EXPECT_EQ(w.localization_frame, "pelvis");
  EXPECT_STREQ(control::validate(w.correction), "");
  EXPECT_STREQ(control::validate(w.localization), "");
  try {
    parse_with("bound: {forward_m: 0.05,", "bound: {forward_m: -0.05,");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.path(), "control.trajectory_following.bound.forward_m") << e.what();
  }
  try {
    parse_with("    frame: pelvis\n", "    frame: pelvis\n    framez: 1\n");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("framez"), std::string::npos) << e.what();
  }
  try {
    parse_with("slip_accept_s: 0.5,", "slip_accept_s: 0.0,");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.path(), "control.trajectory_following.gate.slip_accept_s") << e.what();
  }
}

// A localization estimate before the walking controller runs is refused with a reason.
TEST_F(AdapterFixture, RefusesLocalizationBeforeTheControllerRuns) {
  const char* why = nullptr;
  LocalizationPoseCommand l;
  l.covariance = {1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4};
  EXPECT_FALSE(adapter.submit(0, Command{l}, &why));
  ASSERT_NE(why, nullptr);
  EXPECT_NE(std::string(why).find("localization"), std::string::npos) << why;
}

TEST_F(AdapterFixture, RejectsBadCommandsWithAReason) {
  const char* why = nullptr;
  FootstepPlanCommand nan_plan = forward_plan(0.1);
  nan_plan.steps[1].world_sole.x_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(adapter.submit(0, Command{nan_plan}, &why));
  ASSERT_NE(why, nullptr);
  EXPECT_NE(std::string(why).find("not finite"), std::string::npos) << why;

  // 0.5 m in one step: beyond the stepping limits' forward reach.
  EXPECT_FALSE(adapter.submit(0, Command{forward_plan(0.5)}, &why));
  EXPECT_NE(std::string(why).find("infeasible plan: step 0"), std::string::npos) << why;
  EXPECT_NE(std::string(why).find("forward"), std::string::npos) << why;

  FootstepPlanCommand fast = forward_plan(0.1);
  fast.step_duration_s = 0.3;
  fast.double_support_s = 0.2;  // 0.1 s of swing
  EXPECT_FALSE(adapter.submit(0, Command{fast}, &why));
  EXPECT_NE(std::string(why).find("single support"), std::string::npos) << why;

  EXPECT_FALSE(adapter.submit(0, Command{WalkVelocityCommand{0.1, 0.0, 0.0, -1.0}}, &why));
  EXPECT_NE(std::string(why).find("duration_s"), std::string::npos) << why;
  // Open-ended (0): accepted, a horizon of steps is planned.
  EXPECT_TRUE(adapter.submit(0, Command{WalkVelocityCommand{0.1, 0.0, 0.0, 0.0}}, &why));
  EXPECT_FALSE(adapter.submit(0, Command{WalkVelocityCommand{5.0, 0.0, 0.0, 1.0}}, &why));

  GoalCommand goal;
  goal.world_goal = {std::numeric_limits<double>::infinity(), 0.0, 0.0};
  EXPECT_FALSE(adapter.submit(0, Command{goal}, &why));

  EXPECT_FALSE(adapter.submit(0, Command{LocalizationPoseCommand{}}, &why));
  EXPECT_NE(std::string(why).find("localization"), std::string::npos) << why;

  // Feasible: accepted (pending until the controller runs).
  EXPECT_TRUE(adapter.submit(0, Command{forward_plan(0.1)}, &why)) << (why ? why : "");
  EXPECT_EQ(adapter.mode(), WalkingControllerAdapter::Mode::kStartup);
}

TEST_F(AdapterFixture, DampAndEStopGoLimpWithDamping) {
  const char* why = nullptr;
  hal::RobotState state{};
  state.num_joints = robot.joints.size();
  for (std::size_t i = 0; i < state.num_joints; ++i) {
    state.joints[i].valid = true;
    state.joints[i].q_rad = 0.1 * static_cast<double>(i % 3);
  }
  hal::RobotCommand cmd{};
  cmd.num_joints = robot.joints.size();

  EXPECT_TRUE(adapter.submit(0, Command{EStopCommand{}}, &why));
  EXPECT_EQ(adapter.mode(), WalkingControllerAdapter::Mode::kDamping);
  adapter.step(2'000'000, state, cmd);
  for (std::size_t i = 0; i < cmd.num_joints; ++i) {
    EXPECT_EQ(cmd.joints[i].request, hal::DriveRequest::kCommand);
    EXPECT_EQ(cmd.joints[i].kp_Nm_per_rad, 0.0);
    EXPECT_GT(cmd.joints[i].kd_Nm_s_per_rad, 0.0);
    EXPECT_EQ(cmd.joints[i].tau_ff_Nm, 0.0);
    EXPECT_DOUBLE_EQ(cmd.joints[i].q_rad, state.joints[i].q_rad);
  }
  // Walking commands are refused while damping; an e-stop is left only by Arm.
  EXPECT_FALSE(adapter.submit(0, Command{forward_plan(0.1)}, &why));
  EXPECT_FALSE(adapter.submit(0, Command{StandCommand{}}, &why));
  EXPECT_EQ(adapter.mode(), WalkingControllerAdapter::Mode::kDamping);
  EXPECT_TRUE(adapter.submit(0, Command{ArmCommand{}}, &why));
  EXPECT_EQ(adapter.mode(), WalkingControllerAdapter::Mode::kStartup);

  // Damp is left by Stand too.
  EXPECT_TRUE(adapter.submit(0, Command{DampCommand{}}, &why));
  EXPECT_EQ(adapter.mode(), WalkingControllerAdapter::Mode::kDamping);
  EXPECT_TRUE(adapter.submit(0, Command{StandCommand{}}, &why));
  EXPECT_EQ(adapter.mode(), WalkingControllerAdapter::Mode::kStartup);
}

}  // namespace
}  // namespace stride::firmware
