// The pelvis's vertical velocity from its IMU alone, for the supervisor to judge how a robot it
// let down went down: lowered (issue 5: the pelvis descends no faster than 1 m/s) or dropped.
//
// The vertical channel of a strapdown inertial navigator: the accelerometer's specific force f,
// rotated into the world by the IMU's attitude, plus gravity, is the IMU's acceleration; its
// integral is the velocity (D. Titterton, J. Weston, "Strapdown Inertial Navigation Technology",
// 2nd ed., IET 2004, ch. 3: v_dot = C f + g). The channel's error grows with the accelerometer's
// bias times the time, so:
// - while the robot is up (standing, walking) the pelvis does not climb or sink on average: the
//   mean vertical acceleration measured then is the bias, learnt by a bounded low-pass, and a
//   leak pulls the velocity towards 0 over leak_time_s (a high-pass that keeps a step's bob and a
//   fall's start, and forgets the drift);
// - while it is let down, the velocity is integrated without a leak from where it was, the bias
//   taken off, and set to 0 once the caller has seen the robot at rest for rest_time_s (zero
//   velocity update).
// An accelerometer saturates in a hard landing (hal's IMU: 16 g). The deceleration it then misses
// would leave a velocity that the landing took away, added to whatever follows (a robot tipping on
// over its knees): a sample the sensor flagged saturated is taken as a contact that stopped the
// pelvis, and the velocity restarts from 0 after it. The largest descent is the one before the
// landing.
//
// Real-time contract: allocation free, no I/O.
#pragma once

#include <array>

namespace stride::firmware {

struct DescentMonitorParams {
  double gravity_mps2 = 9.80665;
  double bias_time_constant_s = 2.0;  // the vertical bias's low-pass while up
  double max_bias_mps2 = 0.5;         // |bias| learnt at most (a MEMS accelerometer's is less)
  double leak_time_s = 1.0;           // the velocity's leak towards 0 while up
  double rest_time_s = 0.2;           // at rest this long while down: the velocity is 0
};

// One IMU sample and what the caller knows of the robot then.
struct DescentSample {
  double dt_s = 0.0;                                           // since the previous sample
  std::array<double, 4> world_q_imu_wxyz{1.0, 0.0, 0.0, 0.0};  // need not be normalised
  std::array<double, 3> accel_mps2{};                          // specific force, IMU frame
  bool accel_saturated = false;  // the sensor clipped it at its full scale
  bool up = false;       // standing or walking under control (bias learnt, leaky); else let down
  bool at_rest = false;  // only read while down: nothing moves (joints still, no rotation)
};

class DescentMonitor {
 public:
  explicit DescentMonitor(const DescentMonitorParams& params = {});

  void update(const DescentSample& s);

  // A damping episode begins: the largest descent counts from here.
  void begin_episode();

  double vertical_velocity_mps() const { return v_mps_; }
  double max_descent_mps() const { return max_descent_mps_; }  // this episode's, >= 0
  double bias_mps2() const { return bias_mps2_; }

 private:
  DescentMonitorParams p_;
  double v_mps_ = 0.0;
  double bias_mps2_ = 0.0;
  double max_descent_mps_ = 0.0;
  double rest_s_ = 0.0;
};

}  // namespace stride::firmware
