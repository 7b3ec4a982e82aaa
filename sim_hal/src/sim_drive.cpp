#include "stride/sim/sim_drive.hpp"

#include <algorithm>
#include <cmath>

#include "stride/sim/sim_time.hpp"

namespace stride::sim {

SimDrive::SimDrive(const hal::CanJointConfig& joint, std::uint32_t host_id, double torque_limit_Nm,
                   const DriveSimParams& params, const ThermalParams& thermal, Rng rng)
    : joint_(joint),
      host_id_(host_id),
      torque_limit_Nm_(torque_limit_Nm),
      params_(params),
      thermal_(thermal),
      rng_(rng),
      timeout_ns_(seconds_to_ns(params.timeout_s)),
      temperature_C_(thermal.ambient_C) {}

double SimDrive::drive_position(double q_rad) const {
  // The drive's calibrated reading (what CanRobotHal inverts), less any set-zero done since.
  return hal::drive_position_from_joint(joint_, q_rad) - zero_shift_rad_;
}

void SimDrive::receive(const hal::CanFrame& frame, std::int64_t step) {
  if (fault_ == DriveFault::kSilent) return;  // deaf as well as mute
  if (q_count_ == kQueue) {
    // The drive's receive mailbox is full: the frame is lost, as on a real controller.
    ++frames_dropped_;
    return;
  }
  Pending& p = queue_[(q_head_ + q_count_) % kQueue];
  p.due_step = step + params_.latency_steps;
  p.frame = frame;
  ++q_count_;
}

void SimDrive::preload_hold(std::int64_t now_ns, double q_joint_rad, double kp, double kd) {
  motor_mode_ = true;
  ever_commanded_ = true;
  timed_out_ = false;
  last_command_ns_ = now_ns;
  cmd_ = hal::MitCommand{drive_position(q_joint_rad), 0.0, kp, kd, 0.0};
}

void SimDrive::apply_frame(const hal::CanFrame& frame, std::int64_t now_ns, double p_drive) {
  switch (hal::mit_classify_special(frame)) {
    case hal::MitSpecial::kEnterMotorMode:
      // Entering from rest starts with a zero setpoint (an old command is never resumed); asking
      // again while in motor mode changes nothing.
      if (!motor_mode_) cmd_ = hal::MitCommand{};
      motor_mode_ = true;
      return;
    case hal::MitSpecial::kExitMotorMode:
      motor_mode_ = false;
      cmd_ = hal::MitCommand{};
      ++motor_mode_exits_;
      last_motor_mode_exit_s_ = 1e-9 * static_cast<double>(now_ns);
      return;
    case hal::MitSpecial::kSetZero:
      // The current reading becomes zero.
      zero_shift_rad_ += p_drive;
      return;
    case hal::MitSpecial::kNone:
      break;
  }
  const auto cmd = hal::mit_decode_command(frame, joint_.ranges);
  if (!cmd) return;  // malformed: answered, otherwise ignored
  cmd_ = *cmd;
  ever_commanded_ = true;
  timed_out_ = false;
  last_command_ns_ = now_ns;
}

hal::CanFrame SimDrive::make_reply(double p_drive, double v_drive) {
  hal::MitReply r;
  r.drive_id = static_cast<std::uint8_t>(joint_.drive_id);
  r.p_rad = p_drive + rng_.gaussian(params_.encoder_noise_rad);
  r.v_radps = v_drive + rng_.gaussian(params_.velocity_noise_radps);
  r.tau_Nm = tau_drive_Nm_;
  r.has_temperature = joint_.reply_bytes >= 7;
  r.temperature_raw = hal::mit_temperature_raw(temperature_C_);
  r.has_error = joint_.reply_bytes >= 8;
  std::uint8_t err = 0;
  if (temperature_C_ > thermal_.error_above_C) err |= kDriveErrorOverTemperature;
  if (fault_ == DriveFault::kLimp) err |= kDriveErrorFault;
  r.error_code = err;
  ++replies_sent_;
  return hal::mit_encode_reply(host_id_, r, joint_.ranges);
}

double SimDrive::update(std::int64_t step, std::int64_t now_ns, double q_rad, double dq_radps,
                        double dt_s, std::vector<hal::CanFrame>& replies) {
  const double v_drive = hal::drive_signed_from_joint(joint_, dq_radps);

  // Frames due now, in arrival order. Each is answered after it took effect, with the torque the
  // new setpoint produces: that is what a drive's reply to a command carries.
  std::size_t to_answer = 0;
  while (q_count_ > 0 && queue_[q_head_].due_step <= step) {
    ++frames_received_;
    apply_frame(queue_[q_head_].frame, now_ns, drive_position(q_rad));
    q_head_ = (q_head_ + 1) % kQueue;
    --q_count_;
    ++to_answer;
  }

  if (ever_commanded_ && !timed_out_ && now_ns - last_command_ns_ > timeout_ns_) {
    // Watchdog: the host went quiet. Limp, not braking: kp = kd = τ_ff = 0.
    timed_out_ = true;
    cmd_.kp = 0.0;
    cmd_.kd = 0.0;
    cmd_.tau_ff_Nm = 0.0;
  }

  const double p_drive = drive_position(q_rad);  // after any set-zero among those frames
  double tau = 0.0;
  if (motor_mode_ && fault_ == DriveFault::kNone) {
    tau = cmd_.kp * (cmd_.p_rad - p_drive) + cmd_.kd * (cmd_.v_radps - v_drive) + cmd_.tau_ff_Nm;
    tau = std::clamp(tau, -torque_limit_Nm_, torque_limit_Nm_);
  }
  tau_drive_Nm_ = tau;

  // C dT/dt = k τ² − (T − T_amb)/R, explicit Euler (thermal time constants are minutes).
  const double heat_W = thermal_.loss_W_per_Nm2 * tau * tau;
  const double leak_W = (temperature_C_ - thermal_.ambient_C) / thermal_.resistance_K_per_W;
  temperature_C_ += dt_s * (heat_W - leak_W) / thermal_.capacitance_J_per_K;

  if (fault_ != DriveFault::kSilent) {
    for (std::size_t i = 0; i < to_answer; ++i) replies.push_back(make_reply(p_drive, v_drive));
  }
  return hal::joint_signed_from_drive(joint_, tau);
}

}  // namespace stride::sim
