// A simulated MIT-protocol joint drive ("mini cheetah" / CubeMars AK "MIT mode"), seen from the
// drive's side of the bus. Behaviour follows ../shared/ARCHITECTURE.md, "Joint drives":
//   - every frame addressed to the drive is answered with position, velocity, torque (and, for a
//     7- or 8-byte reply, temperature and error bytes), in and out of motor mode;
//   - enter / exit motor mode: no torque outside motor mode;
//   - set zero: the drive's current reading becomes its zero;
//   - command: the impedance setpoint (p, v, kp, kd, τ_ff) the inner loop tracks at physics rate,
//         τ = kp (p − p_meas) + kd (v − v_meas) + τ_ff, clamped to ±torque_limit;
//   - about 25 ms after the last command it goes limp (kp = kd = τ_ff = 0).
// The drive works in its own units (its sign and zero); the joint ↔ drive mapping is the inverse
// of what CanRobotHal does and uses the same helpers (hal/can_robot_hal.hpp).
//
// Imperfections: frames can take effect `latency_steps` physics steps late (the reply follows
// then, with the state of that moment), the reported position/velocity can carry Gaussian noise,
// the drive heats up with τ² (first-order thermal model) and flags over-temperature in its error
// byte. Faults: `silent` (hears and says nothing: the timeout then makes it limp) and `limp`
// (no torque, still answers, error byte set).
//
// Per-step work is allocation-free: the frame queue is a fixed ring, replies go into a caller's
// buffer with reserved capacity.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "stride/hal/can_frame.hpp"
#include "stride/hal/can_robot_hal.hpp"
#include "stride/hal/mit_protocol.hpp"
#include "stride/sim/rng.hpp"
#include "stride/sim/sim_config.hpp"

namespace stride::sim {

enum class DriveFault : std::uint8_t { kNone, kSilent, kLimp };

// Error byte bits the simulated drive reports (byte 7 of an 8-byte reply).
inline constexpr std::uint8_t kDriveErrorOverTemperature = 0x01;
inline constexpr std::uint8_t kDriveErrorFault = 0x80;

class SimDrive {
 public:
  // `joint` is the firmware's view of the drive (id, ranges, direction, zero, reply length),
  // `host_id` the CAN id it answers on, `torque_limit_Nm` the smaller of its MIT torque range and
  // the URDF effort.
  SimDrive(const hal::CanJointConfig& joint, std::uint32_t host_id, double torque_limit_Nm,
           const DriveSimParams& params, const ThermalParams& thermal, Rng rng);

  std::uint32_t drive_id() const { return joint_.drive_id; }
  const hal::CanJointConfig& joint_config() const { return joint_; }

  // A frame with this drive's id was heard on its bus during physics step `step`.
  void receive(const hal::CanFrame& frame, std::int64_t step);

  // One physics step of the drive's inner loop at simulated time `now_ns`, with the joint-side
  // state. Applies the frames that are due (answering each into `replies`), handles the timeout,
  // integrates the thermal model and returns the joint-side torque to apply.
  double update(std::int64_t step, std::int64_t now_ns, double q_rad, double dq_radps, double dt_s,
                std::vector<hal::CanFrame>& replies);

  // `standing` start: as if the firmware had entered motor mode and commanded this hold at t = 0.
  void preload_hold(std::int64_t now_ns, double q_joint_rad, double kp, double kd);

  void set_fault(DriveFault fault) { fault_ = fault; }
  DriveFault fault() const { return fault_; }

  bool motor_mode() const { return motor_mode_; }
  bool timed_out() const { return timed_out_; }
  const hal::MitCommand& command() const { return cmd_; }  // drive side, as last received
  double torque_drive_Nm() const { return tau_drive_Nm_; }
  double temperature_C() const { return temperature_C_; }
  std::uint64_t frames_received() const { return frames_received_; }
  std::uint64_t replies_sent() const { return replies_sent_; }
  std::uint64_t frames_dropped() const { return frames_dropped_; }
  // "Exit motor mode" frames applied, and the simulated time of the last one (-1: none): the
  // drive's own witness that a shutdown reached it.
  std::uint64_t motor_mode_exits() const { return motor_mode_exits_; }
  double last_motor_mode_exit_s() const { return last_motor_mode_exit_s_; }

 private:
  struct Pending {
    std::int64_t due_step = 0;
    hal::CanFrame frame{};
  };
  static constexpr std::size_t kQueue = 32;

  void apply_frame(const hal::CanFrame& frame, std::int64_t now_ns, double p_drive);
  hal::CanFrame make_reply(double p_drive, double v_drive);
  double drive_position(double q_rad) const;

  hal::CanJointConfig joint_;
  std::uint32_t host_id_;
  double torque_limit_Nm_;
  DriveSimParams params_;
  ThermalParams thermal_;
  Rng rng_;
  std::int64_t timeout_ns_;

  std::array<Pending, kQueue> queue_{};
  std::size_t q_head_ = 0, q_count_ = 0;

  bool motor_mode_ = false;
  bool timed_out_ = true;
  bool ever_commanded_ = false;
  std::int64_t last_command_ns_ = 0;
  hal::MitCommand cmd_{};
  double zero_shift_rad_ = 0.0;  // set-zero: subtracted from the calibrated reading
  double tau_drive_Nm_ = 0.0;
  double temperature_C_;
  DriveFault fault_ = DriveFault::kNone;

  std::uint64_t frames_received_ = 0;
  std::uint64_t motor_mode_exits_ = 0;
  double last_motor_mode_exit_s_ = -1.0;
  std::uint64_t replies_sent_ = 0;
  std::uint64_t frames_dropped_ = 0;
};

}  // namespace stride::sim
