// Swing foot reference from liftoff to touchdown.
//
// ESCHER (Hopkins et al., Humanoids 2015): the swing foot pose is a piecewise minimum-jerk
// trajectory between intermediate waypoints from the initial and final foothold poses
// (Sec. IV-B); after the predetermined swing duration the state machine enters heel-strike, "at
// which point the swing foot is lowered at a constant velocity until it contacts the ground"
// (Sec. IV-A).
//
// Here:
// - horizontal position and yaw: one minimum-jerk quintic each, at rest at liftoff and at the end
//   of the swing motion (yaw along the shorter arc);
// - height: a quintic up to the apex (max(z_liftoff, z_touchdown) + step height, at
//   apex_fraction of the motion, at rest there) and a quintic down to lowering_height_m above the
//   touchdown height, arriving with the lowering speed and zero acceleration;
// - then, with lowering enabled, constant-velocity descent, which continues past the nominal
//   touchdown (down to max_overtravel_m below it) until the state machine sees the load.
// The nominal single support (duration_s) ends at the nominal touchdown:
//   motion = duration - lowering_height / lowering_speed.
// retarget() moves the touchdown target mid-swing (step adjustment, ESCHER Eq. 5) with position,
// velocity and acceleration continuous.
//
// Real-time contract: everything is allocation free.
#pragma once

#include <Eigen/Core>

#include "stride/control/footstep.hpp"
#include "stride/control/minimum_jerk.hpp"

namespace stride::control {

struct SwingParams {
  double step_height_m = 0.05;
  double apex_fraction = 0.5;      // of the swing motion
  double lowering_height_m = 0.0;  // 0: no constant-velocity lowering (land at rest)
  double lowering_speed_mps = 0.1;
  double max_overtravel_m = 0.02;  // lowering stops this far below the touchdown height
  double min_retarget_s = 0.05;    // no retarget closer than this to the end of the motion
};

struct SwingSample {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // world, sole centre
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration_mps2 = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  double yaw_rate_radps = 0.0;
  double yaw_acc_radps2 = 0.0;
  bool lowering = false;  // in the constant-velocity descent
};

class SwingTrajectory {
 public:
  explicit SwingTrajectory(const SwingParams& params = {});

  const SwingParams& params() const { return params_; }

  // New swing. `duration_s` is the single support (liftoff to nominal touchdown), time is
  // counted from liftoff. Returns false (and holds the liftoff pose) if the duration cannot hold
  // the lowering or is not positive.
  bool reset(const Pose2& liftoff, double liftoff_z_m, const Pose2& touchdown, double touchdown_z_m,
             double duration_s);

  // Moves the horizontal target and yaw at time t (since liftoff), keeping the state at t; the
  // end time does not change. False (nothing changed) within min_retarget_s of the motion's end.
  bool retarget(const Pose2& touchdown, double t_s);

  SwingSample at(double t_s) const;

  double duration_s() const { return duration_; }
  double motion_duration_s() const { return motion_; }
  double apex_time_s() const { return apex_t_; }
  double apex_height_m() const { return apex_z_; }
  const Pose2& touchdown() const { return touchdown_; }

 private:
  SwingParams params_;
  Pose2 touchdown_{};
  double touchdown_z_ = 0.0;
  double duration_ = 0.0;
  double motion_ = 0.0;
  double apex_t_ = 0.0;
  double apex_z_ = 0.0;
  double lowering_speed_ = 0.0;  // 0 when lowering is disabled
  // Horizontal pieces start at t_offset_ (0, or the last retarget time).
  double t_offset_ = 0.0;
  Quintic x_, y_, yaw_;
  Quintic up_, down_;
};

}  // namespace stride::control
