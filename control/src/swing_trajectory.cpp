#include "stride/control/swing_trajectory.hpp"

#include <algorithm>
#include <cmath>

namespace stride::control {

SwingTrajectory::SwingTrajectory(const SwingParams& params) : params_(params) {}

bool SwingTrajectory::reset(const Pose2& liftoff, double liftoff_z_m, const Pose2& touchdown,
                            double touchdown_z_m, double duration_s) {
  const bool lowering = params_.lowering_height_m > 0.0 && params_.lowering_speed_mps > 0.0;
  const double lowering_s = lowering ? params_.lowering_height_m / params_.lowering_speed_mps : 0.0;
  const bool ok = std::isfinite(duration_s) && duration_s > 0.0 && duration_s > lowering_s;
  touchdown_ = ok ? touchdown : liftoff;
  touchdown_z_ = ok ? touchdown_z_m : liftoff_z_m;
  duration_ = ok ? duration_s : 0.0;
  motion_ = ok ? duration_s - lowering_s : 0.0;
  lowering_speed_ = ok && lowering ? params_.lowering_speed_mps : 0.0;
  apex_t_ = std::clamp(params_.apex_fraction, 0.05, 0.95) * motion_;
  apex_z_ = std::max(liftoff_z_m, touchdown_z_) + params_.step_height_m;
  t_offset_ = 0.0;
  const double yaw_end = liftoff.yaw_rad + wrap_angle(touchdown_.yaw_rad - liftoff.yaw_rad);
  x_ = Quintic::rest_to_rest(liftoff.x_m, touchdown_.x_m, motion_);
  y_ = Quintic::rest_to_rest(liftoff.y_m, touchdown_.y_m, motion_);
  yaw_ = Quintic::rest_to_rest(liftoff.yaw_rad, yaw_end, motion_);
  if (!ok) {
    up_ = Quintic::rest_to_rest(liftoff_z_m, liftoff_z_m, 0.0);
    down_ = up_;
    apex_z_ = liftoff_z_m;
    return false;
  }
  const double lowering_height = lowering ? params_.lowering_height_m : 0.0;
  up_ = Quintic::rest_to_rest(liftoff_z_m, apex_z_, apex_t_);
  down_ = Quintic({apex_z_, 0.0, 0.0}, {touchdown_z_ + lowering_height, -lowering_speed_, 0.0},
                  motion_ - apex_t_);
  return true;
}

bool SwingTrajectory::retarget(const Pose2& touchdown, double t_s) {
  if (!(t_s >= t_offset_) || t_s > motion_ - params_.min_retarget_s) return false;
  const double remaining = motion_ - t_s;
  const ScalarState x = x_.at(t_s - t_offset_);
  const ScalarState y = y_.at(t_s - t_offset_);
  const ScalarState yaw = yaw_.at(t_s - t_offset_);
  const double yaw_end = yaw.position + wrap_angle(touchdown.yaw_rad - yaw.position);
  x_ = Quintic(x, {touchdown.x_m, 0.0, 0.0}, remaining);
  y_ = Quintic(y, {touchdown.y_m, 0.0, 0.0}, remaining);
  yaw_ = Quintic(yaw, {yaw_end, 0.0, 0.0}, remaining);
  t_offset_ = t_s;
  touchdown_ = touchdown;
  return true;
}

SwingSample SwingTrajectory::at(double t_s) const {
  SwingSample out;
  const double t = std::max(t_s, 0.0);
  const ScalarState x = x_.at(t - t_offset_);
  const ScalarState y = y_.at(t - t_offset_);
  const ScalarState yaw = yaw_.at(t - t_offset_);
  ScalarState z;
  if (t < apex_t_) {
    z = up_.at(t);
  } else if (t <= motion_) {
    z = down_.at(t - apex_t_);
  } else {
    // Constant-velocity lowering until loaded (the state machine ends it), then hold.
    const double floor = touchdown_z_ - params_.max_overtravel_m;
    const double end_z = down_.at(motion_ - apex_t_).position;
    const double zt = end_z - lowering_speed_ * (t - motion_);
    out.lowering = lowering_speed_ > 0.0;
    if (zt > floor || lowering_speed_ == 0.0) {
      z = {lowering_speed_ > 0.0 ? zt : end_z, -lowering_speed_, 0.0};
    } else {
      z = {floor, 0.0, 0.0};
    }
  }
  // After the motion the horizontal quintics hold their end (at rest).
  out.position_m = {x.position, y.position, z.position};
  out.velocity_mps = {x.velocity, y.velocity, z.velocity};
  out.acceleration_mps2 = {x.acceleration, y.acceleration, z.acceleration};
  out.yaw_rad = wrap_angle(yaw.position);
  out.yaw_rate_radps = yaw.velocity;
  out.yaw_acc_radps2 = yaw.acceleration;
  return out;
}

}  // namespace stride::control
