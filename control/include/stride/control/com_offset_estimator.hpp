// The error of the model's CoM, seen by the foot force sensors while the robot stands still: a
// robot at rest has its measured ZMP right under its true CoM (S. Kajita et al., "Introduction to
// Humanoid Robotics", Springer 2014, sec. 3.2), so the difference between the measured ZMP and the
// model's CoM projection is the model's CoM error (a torso heavier on one side, a battery moved).
// Kept as a first-order low-pass of that difference over the samples that are static (both feet
// loaded, the CoM slower than still_speed_max_mps), frozen otherwise (walking: the ZMP then also
// carries the CoM's acceleration), in the pelvis heading frame (x forward, y left) so that it
// turns with the robot. Balance on a CoM with a constant offset estimated from force sensing is
// the CoM-offset state of B. Stephens, "State estimation for force-controlled humanoid balance
// using simple models in the presence of modeling error", ICRA 2011; here it is a plain filter.
//
// What it is for: the weight support the supervisor lowers the robot with puts the CoP under the
// model's CoM (weight_support.hpp); with the model off by a centimetre the robot drifts off its
// feet while being lowered (measured: a torso CoM 2 cm forward of the URDF's tipped the robot over
// at 1.27 m/s).
// Real-time contract: update() is allocation free and does not throw.
#pragma once

#include <Eigen/Core>

namespace stride::control {

struct ComOffsetParams {
  double time_constant_s = 1.0;
  double still_speed_max_mps = 0.02;  // a static sample: the CoM slower than this
  double offset_max_m = 0.05;         // clamp: more is a broken sensor, not a model error
};

class ComOffsetEstimator {
 public:
  // Throws std::invalid_argument for a non-positive time constant or speed, a negative clamp.
  explicit ComOffsetEstimator(const ComOffsetParams& params = {});

  // One control period: the measured ZMP and the model's CoM (world, horizontal), the CoM's
  // velocity (world), the pelvis' heading (rad) and whether both feet carry load. Non-finite
  // inputs are skipped.
  void update(const Eigen::Vector2d& zmp_m, const Eigen::Vector2d& com_m,
              const Eigen::Vector2d& com_velocity_mps, double heading_rad, bool both_feet_loaded,
              double dt_s);
  void reset() { offset_ = Eigen::Vector2d::Zero(); }

  // True CoM minus model CoM, in the pelvis heading frame.
  const Eigen::Vector2d& offset_heading_m() const { return offset_; }

 private:
  ComOffsetParams params_;
  Eigen::Vector2d offset_ = Eigen::Vector2d::Zero();
};

}  // namespace stride::control
