// The supervisor in closed loop with the simulated robot (label `scenario`): the `stride`
// executable's command buffer, supervisor and inner controller in lockstep with MuJoCo, from the
// gantry, through arming and standing to the fault drills, judged by the simulator's ground truth
// (never dropped: pelvis descent <= 1 m/s, no fall).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "supervised_run.hpp"

namespace stride::firmware {
namespace {

using test::arm_and_stand;
using test::SupervisedRun;

// The HIL rig's gantry: the rope catches a robot whose pelvis drops below 0.40 m.
std::string gantry(double duration_s, const std::string& extra = "") {
  return test::gantry_yaml(duration_s, 3, 0.40, extra);
}

double period_s(const SupervisedRun& r) { return 1e-9 * static_cast<double>(r.robot.period_ns()); }

void expect_lowered_not_dropped(const sim::ScenarioReport& rep) {
  EXPECT_FALSE(rep.fell);
  EXPECT_LE(rep.max_pelvis_descent_speed_mps, 1.0);
  std::printf(
      "ground truth: fell %s, max pelvis descent %.3f m/s, min pelvis height %.3f m, "
      "gantry catches %llu\n",
      rep.fell ? "yes" : "no", rep.max_pelvis_descent_speed_mps, rep.min_pelvis_height_m,
      static_cast<unsigned long long>(rep.gantry_catches));
}

TEST(SupervisorLockstep, DisarmedSendsNothingThenArmsRampsAndStands) {
  SupervisedRun r(test::scenario(gantry(8.0)));
  r.run_until(0.5);
  // Disarmed: reads the sensors, sends the drives nothing.
  EXPECT_EQ(r.runner.simulator().summary().drive_frames_received, 0u);
  EXPECT_TRUE(r.runner.core().state().imu.valid);
  for (std::size_t j = 0; j < r.robot.joints.size(); ++j) {
    EXPECT_FALSE(r.runner.simulator().drive(j).motor_mode()) << r.robot.joints[j].name;
  }

  ASSERT_TRUE(r.submit(ArmCommand{}));
  // No jump: the first ramp setpoint is where the joint is; the ramp reaches the posture.
  bool ramp_seen = false;
  double worst_start_error = 0.0;
  while (r.now_s() < 5.0 && r.step()) {
    if (!ramp_seen && r.supervisor.state() == SupervisorState::kRamping) {
      ramp_seen = true;
      const hal::RobotState& st = r.runner.core().state();
      const hal::RobotCommand& cmd = r.runner.core().command();
      for (std::size_t j = 0; j < r.robot.joints.size(); ++j) {
        ASSERT_EQ(cmd.joints[j].request, hal::DriveRequest::kCommand);
        worst_start_error =
            std::max(worst_start_error, std::abs(cmd.joints[j].q_rad - st.joints[j].q_rad));
      }
    }
  }
  EXPECT_TRUE(ramp_seen);
  EXPECT_LT(worst_start_error, 0.01);
  EXPECT_EQ(r.supervisor.state(), SupervisorState::kActive);
  for (std::size_t j = 0; j < r.robot.joints.size(); ++j) {
    EXPECT_TRUE(r.runner.simulator().drive(j).motor_mode()) << r.robot.joints[j].name;
    EXPECT_NEAR(r.runner.core().state().joints[j].q_rad, r.robot.posture_hold.q_rad[j], 0.1)
        << r.robot.joints[j].name;
  }
  // Active at probe + one cycle per drive + the ramp: well before the release.
  const auto& states = r.supervisor.state_history();
  ASSERT_GE(states.size(), 4u);
  EXPECT_EQ(states.back().to, SupervisorState::kActive);
  const double active_s = 1e-9 * static_cast<double>(states.back().t_ns);
  EXPECT_LT(active_s, 0.5 + r.robot.supervisor.ramp_time_s + 0.2);

  r.run_to_end();
  const sim::ScenarioReport rep = r.runner.report();
  EXPECT_FALSE(rep.fell);
  EXPECT_GT(r.runner.simulator().truth().base_pos_m[2], 0.5);  // standing on its feet
  EXPECT_EQ(r.supervisor.counters().faults, 0u);
  EXPECT_EQ(rep.drive_replies_sent, rep.drive_frames_received);
}

TEST(SupervisorLockstep, SilentDriveFaultsWithinTheThresholdAndTheRobotIsLowered) {
  SupervisedRun r(
      test::scenario(gantry(9.0, "faults: [{t_s: 5.5, kind: silent, joint: l_knee}]\n")));
  arm_and_stand(r);
  r.run_to_end();
  ASSERT_EQ(r.supervisor.fault_history().size(), 1u);
  const Finding& f = r.supervisor.fault_history().front();
  EXPECT_EQ(f.issue, Issue::kJointSilent);
  EXPECT_EQ(r.robot.joints[static_cast<std::size_t>(f.joint)].name, "l_knee");
  // The configured threshold is `joint_missed_reads_max` cycles without a reply; damping must
  // follow within 10 ms of it.
  const double threshold_s = r.robot.thresholds.joint_missed_reads_max * period_s(r);
  const double reaction_s = 1e-9 * static_cast<double>(f.t_ns) - 5.5;
  std::printf("silent l_knee at 5.500 s: fault at +%.1f ms (threshold %.1f ms): %s\n",
              reaction_s * 1e3, threshold_s * 1e3, describe(f, r.robot).c_str());
  EXPECT_GE(reaction_s, threshold_s - 1e-9);
  EXPECT_LE(reaction_s, threshold_s + 0.010);
  EXPECT_EQ(r.supervisor.state(), SupervisorState::kFault);
  // Damping on every joint: kp 0, kd > 0.
  for (const hal::JointCommand& jc : r.runner.core().command().joints) {
    if (jc.request == hal::DriveRequest::kNone) continue;
    EXPECT_EQ(jc.kp_Nm_per_rad, 0.0);
    EXPECT_GT(jc.kd_Nm_s_per_rad, 0.0);
  }
  expect_lowered_not_dropped(r.runner.report());
}

TEST(SupervisorLockstep, LimpDriveErrorByteFaults) {
  SupervisedRun r(
      test::scenario(gantry(8.0, "faults: [{t_s: 5.5, kind: limp, joint: r_hip_pitch}]\n")));
  arm_and_stand(r);
  r.run_to_end();
  ASSERT_GE(r.supervisor.fault_history().size(), 1u);
  const Finding& f = r.supervisor.fault_history().front();
  EXPECT_EQ(f.issue, Issue::kDriveError);
  EXPECT_EQ(r.robot.joints[static_cast<std::size_t>(f.joint)].name, "r_hip_pitch");
  EXPECT_LE(1e-9 * static_cast<double>(f.t_ns) - 5.5, 3 * period_s(r));
  expect_lowered_not_dropped(r.runner.report());
}

TEST(SupervisorLockstep, EStopDampsInTheSameCycle) {
  SupervisedRun r(test::scenario(gantry(8.0)));
  arm_and_stand(r);
  ASSERT_TRUE(r.submit(EStopCommand{}));
  ASSERT_TRUE(r.step());
  EXPECT_EQ(r.supervisor.state(), SupervisorState::kFault);
  EXPECT_EQ(r.supervisor.fault_history().back().issue, Issue::kEStop);
  for (std::size_t j = 0; j < r.robot.joints.size(); ++j) {
    const hal::JointCommand& jc = r.runner.core().command().joints[j];
    EXPECT_EQ(jc.request, hal::DriveRequest::kCommand);
    EXPECT_EQ(jc.kp_Nm_per_rad, 0.0);
    EXPECT_DOUBLE_EQ(jc.kd_Nm_s_per_rad, r.robot.supervisor.damping_kd_Nm_s_per_rad[j]);
  }
  r.run_to_end();
  expect_lowered_not_dropped(r.runner.report());
}

TEST(SupervisorLockstep, ShutdownLowersThenExitsMotorModeOnEveryDrive) {
  SupervisedRun r(test::scenario(gantry(12.0)));
  arm_and_stand(r);
  r.supervisor.request_shutdown();
  while (!r.supervisor.finished() && r.step()) {
  }
  ASSERT_TRUE(r.supervisor.finished()) << "shutdown did not finish by the scenario's end";
  const double off_s = r.now_s();
  std::vector<SupervisorState> seen;
  for (const StateChange& s : r.supervisor.state_history()) seen.push_back(s.to);
  ASSERT_GE(seen.size(), 3u);
  EXPECT_EQ(seen[seen.size() - 3], SupervisorState::kShutdownDamping);
  EXPECT_EQ(seen[seen.size() - 2], SupervisorState::kShutdownExit);
  EXPECT_EQ(seen.back(), SupervisorState::kOff);
  // Within the time-out, and the drives left motor mode.
  EXPECT_LE(off_s - 5.0, r.robot.supervisor.shutdown_timeout_s + 0.1);
  r.run_until(off_s + 0.1);
  for (std::size_t j = 0; j < r.robot.joints.size(); ++j) {
    EXPECT_FALSE(r.runner.simulator().drive(j).motor_mode()) << r.robot.joints[j].name;
  }
  std::printf("shutdown: off %.2f s after the request\n", off_s - 5.0);
  r.run_to_end();
  expect_lowered_not_dropped(r.runner.report());
}

TEST(SupervisorLockstep, ReArmAfterAFaultRampsToThePostureAgain) {
  SupervisedRun r(test::scenario(gantry(13.0)));
  arm_and_stand(r);
  ASSERT_TRUE(r.submit(DampCommand{}));
  r.run_until(7.5);  // lowered into the rope
  EXPECT_EQ(r.supervisor.state(), SupervisorState::kDamping);
  ASSERT_TRUE(r.submit(ArmCommand{}));
  r.run_until(12.0);
  EXPECT_EQ(r.supervisor.state(), SupervisorState::kActive);
  EXPECT_EQ(r.supervisor.counters().arms_completed, 2u);
  r.run_to_end();
  const sim::ScenarioReport rep = r.runner.report();
  std::printf("re-armed: pelvis at %.3f m\n", r.runner.simulator().truth().base_pos_m[2]);
  EXPECT_GT(r.runner.simulator().truth().base_pos_m[2], 0.5);
  expect_lowered_not_dropped(rep);
}

FootstepPlanCommand six_steps() {
  FootstepPlanCommand p;
  const double xs[6] = {0.10, 0.20, 0.30, 0.40, 0.50, 0.50};
  for (int i = 0; i < 6; ++i) {
    p.steps[static_cast<std::size_t>(i)].side = i % 2 == 0 ? Side::kLeft : Side::kRight;
    p.steps[static_cast<std::size_t>(i)].world_sole = {xs[i], i % 2 == 0 ? 0.10 : -0.10, 0.0};
  }
  p.num_steps = 6;
  p.step_duration_s = 0.8;
  p.double_support_s = 0.2;
  return p;
}

class SupervisorWalking : public ::testing::TestWithParam<const char*> {};

// At robot.yaml's 500 Hz, at the HIL rig's 250 Hz (robot_hil.yaml, the rate the vcan demo runs)
// and at 1 kHz on eight buses (robot_1khz.yaml).
INSTANTIATE_TEST_SUITE_P(Rates, SupervisorWalking,
                         ::testing::Values("robot.yaml", "robot_hil.yaml", "robot_1khz.yaml"));

TEST_P(SupervisorWalking, WalkingControllerWalksSixStepsFromTheGantry) {
  SupervisedRun r(test::scenario(gantry(16.0, std::string("robot: ") + GetParam() + "\n")),
                  "walking");
  ASSERT_NE(r.inner.sink, nullptr);
  ASSERT_NE(r.inner.hooks, nullptr);
  arm_and_stand(r);
  r.run_until(6.0);
  ASSERT_TRUE(r.submit(six_steps()));
  r.run_until(15.0);
  ASSERT_TRUE(r.submit(StandCommand{}));
  r.run_to_end();
  const sim::ScenarioReport rep = r.runner.report();
  for (const Finding& f : r.supervisor.fault_history()) {
    std::printf("fault %.3f s: %s\n", 1e-9 * static_cast<double>(f.t_ns),
                describe(f, r.robot).c_str());
  }
  std::printf("walking: steps %llu, touchdowns %llu, final base (%.3f, %.3f, %.3f), fell %s\n",
              static_cast<unsigned long long>(rep.controller.steps_taken.value_or(0)),
              static_cast<unsigned long long>(rep.touchdowns), rep.final_base.x_m,
              rep.final_base.y_m, rep.final_base.yaw_rad, rep.fell ? "yes" : "no");
  if (rep.cycle_time_us) {
    // Host compute time of the whole cycle (HAL read, supervisor, walking controller, HAL write).
    std::printf("cycle compute on this host: p50 %.1f us, p99 %.1f us, max %.1f us\n",
                rep.cycle_time_us->p50, rep.cycle_time_us->p99, rep.cycle_time_us->max);
  }
  EXPECT_EQ(r.supervisor.counters().faults, 0u);
  EXPECT_EQ(rep.controller.steps_taken.value_or(0), 6u);
  EXPECT_FALSE(rep.fell);
  EXPECT_EQ(rep.gantry_catches, 0u);
  EXPECT_NEAR(rep.final_base.x_m, 0.5, 0.15);
}

TEST(SupervisorLockstep, WatchdogStandsTheWalkingRobotWhenVelocityCommandsStop) {
  SupervisedRun r(test::scenario(gantry(16.0)), "walking");
  arm_and_stand(r);
  r.run_until(6.0);
  // A joystick stream at 10 Hz for 3 s, then silence.
  // Silence starts at the last command, not at the end of the tenth of a second after it.
  double silent_from = r.now_s();
  while (r.now_s() < 9.0) {
    ASSERT_TRUE(r.submit(WalkVelocityCommand{0.1, 0.0, 0.0, 0.0}));
    silent_from = r.now_s();
    r.run_until(r.now_s() + 0.1);
  }
  while (r.supervisor.counters().watchdog_stops == 0 && r.now_s() < silent_from + 2.0) r.step();
  EXPECT_EQ(r.supervisor.counters().watchdog_stops, 1u);
  EXPECT_NEAR(r.now_s() - silent_from, r.robot.supervisor.command_timeout_s, 0.05);
  // It finishes the step it is in and stands: no more steps after a step's time or two.
  r.run_until(silent_from + 3.0);
  const sim::ScenarioReport mid = r.runner.report();
  const double x_mid = r.runner.simulator().truth().base_pos_m[0];
  r.run_to_end();
  const sim::ScenarioReport rep = r.runner.report();
  std::printf("watchdog: %llu steps while commanded, %llu after; base moved %.3f m after\n",
              static_cast<unsigned long long>(mid.controller.steps_taken.value_or(0)),
              static_cast<unsigned long long>(rep.controller.steps_taken.value_or(0) -
                                              mid.controller.steps_taken.value_or(0)),
              r.runner.simulator().truth().base_pos_m[0] - x_mid);
  EXPECT_GT(mid.controller.steps_taken.value_or(0), 0u);
  EXPECT_EQ(rep.controller.steps_taken, mid.controller.steps_taken);
  EXPECT_NEAR(r.runner.simulator().truth().base_pos_m[0], x_mid, 0.03);
  EXPECT_EQ(r.supervisor.counters().faults, 0u);
  EXPECT_FALSE(rep.fell);
}

}  // namespace
}  // namespace stride::firmware
