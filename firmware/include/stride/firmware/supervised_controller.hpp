// What an inner controller may offer the supervisor that wraps it, besides firmware::Controller
// (and, for walking commands, firmware::CommandSink). All optional: a controller that implements
// none of it (PostureHold) is supervised on measurements alone.
//
// The walking controller's adapter implements it to report its fall detector and the health of its
// state estimate, and to restart cleanly whenever the supervisor hands it the robot.
#pragma once

#include <cstdint>
#include <span>

#include "stride/hal/robot_hal.hpp"

namespace stride::firmware {

class SupervisedController {
 public:
  virtual ~SupervisedController() = default;

  // True once the controller has detected a fall. Read by the supervisor after every step(); a
  // fall puts every drive in damping.
  virtual bool fallen() const = 0;

  // False when the controller's state estimate holds a NaN or infinity (checked every cycle, after
  // step()).
  virtual bool estimate_finite() const { return true; }

  // Which of the robot's sensors the supervisor still trusts this cycle (fresh and finite).
  // And which joints' drives deliver nothing (bit j: the config's joint j): silent, in error,
  // overheated or on a bus out of reach. The support spares them (control/weight_support.hpp).
  struct SensorTrust {
    bool imu = true;
    // Bit i: the HAL's F/T sensor i (RobotState::ft[i]); a bus that goes down takes one foot's
    // sensor, and the other's still says what it carries.
    std::uint32_t ft = ~std::uint32_t{0};
    std::uint64_t lost_joints = 0;
    bool ft_trusted(int i) const {
      return i >= 0 && static_cast<std::size_t>(i) < hal::kMaxFtSensors && ((ft >> i) & 1u) != 0;
    }
  };
  static_assert(hal::kMaxFtSensors <= 32, "SensorTrust::ft has a bit per F/T sensor");

  // Joint torques (the config's joint order) that carry the robot's weight at the posture `state`
  // measures, through the feet that carry load (control/weight_support.hpp): the feed-forward the
  // supervisor adds to its damping setpoints and fades out, so that a robot on the ground is
  // lowered rather than folding under its weight. A sensor not trusted is not read: its share comes
  // from the leg kinematics (the IMU's attitude from a level sole, the feet on the ground from the
  // soles' heights), one of the two at a time. False (tau not to be used) when the controller has
  // no model or the measurements do not allow it (a joint not answering, neither sensor trusted).
  // The supervisor does not ask again in the same damping episode after a false.
  // Called on the cycle's thread while the supervisor damps; real-time: no allocation.
  virtual bool weight_support(const hal::RobotState& state, SensorTrust trust,
                              std::span<double> tau_Nm) {
    (void)state;
    (void)trust;
    (void)tau_Nm;
    return false;
  }

  // Called on the cycle's thread just before the first step() after the supervisor hands the robot
  // to this controller: at the end of every arming ramp, re-arms after a fault included. The robot
  // then stands in the configured posture; plans and fault states of an earlier session must be
  // forgotten here. Real-time: must not allocate or block.
  virtual void engage(std::int64_t now_ns, const hal::RobotState& state) {
    (void)now_ns;
    (void)state;
  }
};

}  // namespace stride::firmware
