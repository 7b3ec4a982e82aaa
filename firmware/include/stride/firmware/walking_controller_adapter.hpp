// The walking controller behind the firmware's Controller and CommandSink interfaces: converts the
// HAL's RobotState into the control library's sensor input (joints by name in the model's order,
// IMU, the two foot F/T sensors), turns the walking controller's joint targets into one MIT
// impedance setpoint per joint (within the configured joint limits and drive ranges), and turns
// operator commands into footstep-queue operations.
//
// Modes:
//   kStartup  the posture-hold start-up (enter motor mode, ramp to the configured posture) until
//             it holds, the IMU and every joint are valid and both feet carry load;
//   kBlend    the walking controller runs; its targets are blended in from the posture hold's
//             over startup_blend_s (minimum-jerk; gains and feed-forward too);
//   kWalking  the walking controller's targets;
//   kDamping  Damp, EStop or a detected fall: kp = 0, kd = damping_kd, no torque. Left by Arm
//             (EStop) or Arm / Stand (Damp): the posture hold ramps from where the robot is.
//
// A velocity command with duration 0 walks open-ended: it plans open_velocity_horizon_s of steps,
// the next one replans from where the robot then is, and Stand (the supervisor's command
// watchdog) finishes the step in progress and stands.
//
// Commands are validated in submit(): finite numbers, ranges, plan length and timing, and step
// feasibility from the current feet through the stepping limits (the footstep queue). A rejected
// command changes nothing and names the reason. Before the walking controller runs, a walking
// command is checked against the feet the configured standing posture puts under the robot and
// applied once the controller runs (a late rejection is counted).
//
// Threading: submit() must be called from the cycle's thread between step() calls (the lockstep
// runner and CycleCore do so). A command path from another thread needs a latest-value buffer
// in front of it.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>

#include "stride/control/com_offset_estimator.hpp"
#include "stride/control/robot_model.hpp"
#include "stride/control/walking_controller.hpp"
#include "stride/control/weight_support.hpp"
#include "stride/firmware/commands.hpp"
#include "stride/firmware/config.hpp"
#include "stride/firmware/control_config.hpp"
#include "stride/firmware/controller.hpp"
#include "stride/firmware/posture_hold.hpp"
#include "stride/firmware/supervised_controller.hpp"

namespace stride::firmware {

class WalkingControllerAdapter final : public Controller, public CommandSink {
 public:
  enum class Mode : std::uint8_t { kStartup, kBlend, kWalking, kDamping };

  // `startup`: the posture hold that brings the robot up (e.g. posture_hold_config(robot), with
  // the ramp skipped when the robot already holds its posture). Throws std::runtime_error /
  // std::invalid_argument for a config the controller cannot run with (missing frames, F/T
  // sensors not named l_* / r_*, bad parameters).
  WalkingControllerAdapter(const RobotConfig& robot, const ControlConfig& control,
                           const PostureHoldConfig& startup);

  void step(std::int64_t now_ns, const hal::RobotState& state, hal::RobotCommand& command) override;
  void fill_report(ControllerReport& report) const override;
  bool submit(std::int64_t now_ns, const Command& command, const char** reason) override;

  Mode mode() const { return mode_; }
  const control::WalkingController& walking() const { return *walking_; }
  // For what the firmware's command set does not carry (a scenario's command_sway), from the
  // cycle's thread between steps.
  control::WalkingController& walking() { return *walking_; }
  const control::SensorInput& sensor_input() const { return input_; }
  std::uint64_t late_rejections() const { return late_rejections_; }
  // SupervisedController::weight_support: the torques that carry the weight at the measured
  // posture (control::WeightSupport), with the sensors `trust` names and sparing its lost joints.
  // Cycle's thread; allocation free.
  bool weight_support(const hal::RobotState& state, const SupervisedController::SensorTrust& trust,
                      std::span<double> tau_Nm);
  // weight_support() refuses once a joint not in `lost` has missed more replies in a row than
  // this; a lost one's position is then fitted (its sole level at the IMU's attitude).
  static constexpr std::uint32_t kSupportMissedReadsMax = 2;
  // The walking controller's joint targets move at most this fraction of each joint's
  // velocity_max_radps. A recovery step's swing knee was commanded to 5.7 rad/s, its limit, and
  // overshot it to 5.9 rad/s as the foot reached out: the supervisor's velocity-limit fault then
  // damped a robot that was recovering (pushes of 0.5-0.8 N*s/kg, tests/supervisor). The margin
  // leaves room for the overshoot of a joint tracking its target at kp.
  static constexpr double kCommandSpeedFraction = 0.9;

 private:
  bool validate_walk(const Command& command, const char** reason);
  // Applies a validated walking command to the controller; false with a reason on rejection.
  bool apply_walk(const Command& command, const char** reason);
  void fill_input(std::int64_t now_ns, const hal::RobotState& state);
  bool ready_to_walk(const hal::RobotState& state) const;
  void learn_com_offset(std::int64_t now_ns, bool standing);
  control::VelocityCommand velocity(const WalkVelocityCommand& v) const;
  void damping_command(const hal::RobotState& state, hal::RobotCommand& command) const;
  void clamp_into(std::size_t j, hal::JointCommand& c) const;
  // Holds each commanded position within kCommandSpeedFraction of its joint's speed limit from
  // the last one sent at last_q_cmd_ns (-1: none, no limit this cycle), and the velocity
  // feedforward to that speed.
  void limit_speed(std::int64_t now_ns, std::int64_t last_q_cmd_ns, const hal::RobotState& state,
                   hal::RobotCommand& command, std::size_t n);
  const char* reject(const char* why, const char** reason);
  const char* reject_queue(const control::QueueResult& r, const char** reason);

  std::size_t n_;
  ControlConfig control_;
  std::vector<JointLimits> limits_;
  std::vector<hal::MitRanges> ranges_;
  std::array<int, 2> ft_index_{-1, -1};  // RobotState::ft index of the left / right sensor
  control::RobotModel model_;
  std::unique_ptr<control::WalkingController> walking_;
  std::unique_ptr<control::WeightSupport> support_;
  // The model's CoM error, learnt while the robot stands under the walking controller; the weight
  // support places its CoP by the corrected CoM.
  control::ComOffsetEstimator com_offset_;
  std::int64_t com_offset_last_ns_ = -1;
  // The right sole in the left sole's frame, recorded while both feet are down and every joint
  // answers; forgotten when a foot leaves the ground.
  void record_feet(bool both_down, bool all_fresh);
  // Positions of joints that stopped answering (`unknown`) for the weight support, written into
  // input_.q_rad; `contacts` may lose the dead leg's foot. False: not known well enough to carry
  // the robot by.
  bool find_unknown(control::JointSet unknown, bool ft_ok, bool both_down,
                    const std::array<double, 2>& fz_N, control::SoleContacts& contacts);
  Eigen::Isometry3d left_T_right_sole_ = Eigen::Isometry3d::Identity();
  bool left_T_right_valid_ = false;
  PostureHold startup_;
  PostureHold recovery_;
  PostureHold* hold_;  // the one running in kStartup
  control::SensorInput input_;
  hal::RobotCommand hold_command_{};
  control::StanceFeet predicted_feet_{};  // under the robot in the configured posture
  Mode mode_ = Mode::kStartup;
  bool estop_latched_ = false;
  std::int64_t blend_start_ns_ = 0;
  std::array<double, hal::kMaxJoints> last_q_cmd_rad_{};
  std::int64_t last_q_cmd_ns_ = -1;  // when last_q_cmd_rad_ was sent; -1: not the last cycle
  std::optional<Command> pending_;
  std::uint64_t late_rejections_ = 0;
  std::uint64_t damping_entries_ = 0;
  std::array<control::Footstep, kMaxPlanSteps> steps_{};
  char reason_[192] = {};
};

}  // namespace stride::firmware
