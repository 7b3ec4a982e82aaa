#include "stride/firmware/posture_hold.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace stride::firmware {

PostureHoldConfig posture_hold_config(const RobotConfig& c) {
  PostureHoldConfig p;
  p.target_q_rad = c.posture_hold.q_rad;
  for (const JointConfig& j : c.joints) {
    p.kp_Nm_per_rad.push_back(j.gains.kp_Nm_per_rad);
    p.kd_Nm_s_per_rad.push_back(j.gains.kd_Nm_s_per_rad);
  }
  p.ramp_time_s = c.posture_hold.ramp_time_s;
  p.enter_motor_mode = c.posture_hold.enter_motor_mode;
  return p;
}

PostureHold::PostureHold(const PostureHoldConfig& c)
    : n_(c.target_q_rad.size()),
      ramp_ns_(static_cast<std::int64_t>(std::llround(c.ramp_time_s * 1e9))),
      profile_(control::Quintic::rest_to_rest(0.0, 1.0, 1e-9 * static_cast<double>(ramp_ns_))),
      phase_(c.enter_motor_mode ? Phase::kEnterMotorMode : Phase::kWaitForState) {
  if (c.kp_Nm_per_rad.size() != n_ || c.kd_Nm_s_per_rad.size() != n_) {
    throw std::invalid_argument("PostureHold: target, kp and kd must have one entry per joint");
  }
  if (n_ > hal::kMaxJoints) throw std::invalid_argument("PostureHold: too many joints");
  if (!(c.ramp_time_s >= 0.0) || !std::isfinite(c.ramp_time_s)) {
    throw std::invalid_argument("PostureHold: ramp_time_s must be >= 0");
  }
  for (std::size_t i = 0; i < n_; ++i) {
    if (!std::isfinite(c.target_q_rad[i]) || !std::isfinite(c.kp_Nm_per_rad[i]) ||
        !std::isfinite(c.kd_Nm_s_per_rad[i])) {
      throw std::invalid_argument("PostureHold: non-finite target or gain");
    }
    target_[i] = c.target_q_rad[i];
    kp_[i] = c.kp_Nm_per_rad[i];
    kd_[i] = c.kd_Nm_s_per_rad[i];
  }
  if (phase_ == Phase::kWaitForState && ramp_ns_ == 0) phase_ = Phase::kHolding;
}

void PostureHold::restart_ramp() noexcept {
  phase_ = ramp_ns_ > 0 ? Phase::kWaitForState : Phase::kHolding;
  progress_ = ramp_ns_ > 0 ? 0.0 : 1.0;
}

void PostureHold::step(std::int64_t now_ns, const hal::RobotState& state,
                       hal::RobotCommand& command) {
  const std::size_t n = std::min(n_, command.num_joints);

  if (phase_ == Phase::kEnterMotorMode) {
    for (std::size_t i = 0; i < n; ++i) {
      command.joints[i] = {};
      command.joints[i].request = hal::DriveRequest::kEnterMotorMode;
    }
    phase_ = ramp_ns_ > 0 ? Phase::kWaitForState : Phase::kHolding;
    progress_ = ramp_ns_ > 0 ? 0.0 : 1.0;
    return;
  }

  if (phase_ == Phase::kWaitForState) {
    bool all_fresh = n == n_ && state.num_joints >= n;
    for (std::size_t i = 0; i < n && all_fresh; ++i) all_fresh = state.joints[i].fresh;
    if (all_fresh) {
      for (std::size_t i = 0; i < n; ++i) start_[i] = state.joints[i].q_rad;
      ramp_start_ns_ = now_ns;
      phase_ = Phase::kRamping;
    } else {
      // Limp but talking: zero gains and torque elicit a reply without moving anything.
      for (std::size_t i = 0; i < n; ++i) {
        command.joints[i] = {};
        command.joints[i].request = hal::DriveRequest::kCommand;
        command.joints[i].q_rad = state.joints[i].valid ? state.joints[i].q_rad : 0.0;
      }
      return;
    }
  }

  double s = 1.0, ds_dt = 0.0;  // profile position and its time derivative (1/s)
  if (phase_ == Phase::kRamping) {
    const double x = std::clamp(
        static_cast<double>(now_ns - ramp_start_ns_) / static_cast<double>(ramp_ns_), 0.0, 1.0);
    const control::ScalarState p = profile_.at(1e-9 * static_cast<double>(now_ns - ramp_start_ns_));
    s = p.position;
    ds_dt = p.velocity;
    progress_ = x;
    if (x >= 1.0) {
      phase_ = Phase::kHolding;
      s = 1.0;
      ds_dt = 0.0;
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    hal::JointCommand& jc = command.joints[i];
    jc.request = hal::DriveRequest::kCommand;
    if (phase_ == Phase::kHolding) {
      jc.q_rad = target_[i];
      jc.dq_radps = 0.0;
    } else {
      jc.q_rad = start_[i] + s * (target_[i] - start_[i]);
      jc.dq_radps = ds_dt * (target_[i] - start_[i]);
    }
    jc.kp_Nm_per_rad = kp_[i];
    jc.kd_Nm_s_per_rad = kd_[i];
    jc.tau_ff_Nm = 0.0;  // gravity feed-forward: a later issue (needs the model)
  }
  if (phase_ == Phase::kHolding) progress_ = 1.0;
}

}  // namespace stride::firmware
