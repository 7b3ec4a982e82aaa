// Holds a configured joint posture with per-joint impedance (DriveRequest::kCommand: q target,
// dq 0, kp, kd, gravity feed-forward 0 for now). The first controller that makes the robot do
// something, and later the supervisor's "stand" behaviour.
//
// Phases (one frame per joint in every cycle, whatever the phase):
//   kEnterMotorMode  one cycle of "enter motor mode" to every drive (if configured): AK drives
//                    ignore MIT commands until then, and answer it with their state.
//   kWaitForState    zero-gain commands (kp = kd = tau = 0: limp, but every drive keeps replying)
//                    until every joint has a fresh reply; skipped when there is no ramp.
//   kRamping         from the posture measured at the start of the ramp to the target along a
//                    minimum-jerk profile s(x) = 10x^3 - 15x^4 + 6x^5, x = t / T: position,
//                    velocity and acceleration continuous, so no torque jump when it starts
//                    (q_ref = q_measured at t = 0) or ends.
//   kHolding         the target.
// restart_ramp() goes back to kWaitForState and ramps again from wherever the robot then is.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "stride/control/minimum_jerk.hpp"
#include "stride/firmware/config.hpp"
#include "stride/firmware/controller.hpp"

namespace stride::firmware {

struct PostureHoldConfig {
  std::vector<double> target_q_rad;  // per joint, HAL order
  std::vector<double> kp_Nm_per_rad;
  std::vector<double> kd_Nm_s_per_rad;
  double ramp_time_s = 0.0;  // 0 = no ramp: hold the target from the first command
  bool enter_motor_mode = true;
};

// From robot.yaml: posture_hold.posture, joints[].gains, posture_hold.ramp_time_s, ...
PostureHoldConfig posture_hold_config(const RobotConfig& config);

class PostureHold final : public Controller {
 public:
  enum class Phase : std::uint8_t { kEnterMotorMode, kWaitForState, kRamping, kHolding };

  // Throws std::invalid_argument when the vectors differ in size, exceed hal::kMaxJoints, hold
  // non-finite values, or the ramp time is negative.
  explicit PostureHold(const PostureHoldConfig& config);

  void step(std::int64_t now_ns, const hal::RobotState& state, hal::RobotCommand& command) override;

  void restart_ramp() noexcept;
  Phase phase() const { return phase_; }
  // 0 at the start of the ramp, 1 once holding.
  double ramp_progress() const { return progress_; }

 private:
  std::size_t n_;
  std::array<double, hal::kMaxJoints> target_{}, kp_{}, kd_{}, start_{};
  std::int64_t ramp_ns_;
  control::Quintic profile_;  // 0 to 1 over the ramp, minimum jerk
  Phase phase_;
  std::int64_t ramp_start_ns_ = 0;
  double progress_ = 0.0;
};

}  // namespace stride::firmware
