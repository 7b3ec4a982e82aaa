// A short history of where the robot believed itself, one sample per control cycle, so that a
// localization estimate stamped in the past is compared with the robot at its stamp, not at its
// arrival (latency compensation).
//
// Trajectory following of Moulard, Lamiraux, Stasse, "Trajectory following for legged robots"
// (BioRob 2012), Sec. IV-c: the error dx = x_planned . x_hat^-1 is taken "at time t"; and Ortiz
// et al. (vision-based navigation of HRP-2, paper 001): the camera pose is carried to the
// reference body (there the left ankle) through the kinematics of the instant the image was
// taken. Each sample holds, in the estimator's world frame, the ground pose (x, y, yaw) of the
// reference body and of the frame the localization measures, both from the kinematics of that
// cycle.
//
// Real-time contract: fixed capacity, nothing allocates.
#pragma once

#include <array>
#include <cstddef>
#include <optional>

#include "stride/control/footstep.hpp"

namespace stride::control {

struct PoseSample {
  double t_s = 0.0;
  Pose2 world_T_reference{};  // the reference body (the pelvis: the base pose)
  Pose2 world_T_frame{};      // the frame the localization measures
};

class PoseHistory {
 public:
  // 2 s at 500 Hz, 1 s at 1 kHz: above any latency an estimate is accepted with.
  static constexpr std::size_t kCapacity = 1024;

  void clear() { size_ = 0; }
  // Samples must come in increasing time; an older or equal one replaces nothing and is dropped.
  void push(const PoseSample& sample);
  std::size_t size() const { return size_; }
  // Oldest and newest sample time (meaningful when size() > 0).
  double oldest_s() const;
  double newest_s() const;

  // The sample at t_s, interpolated between the two cycles around it (yaw along the shorter
  // arc). Empty when t_s is outside the history.
  std::optional<PoseSample> at(double t_s) const;

 private:
  const PoseSample& get(std::size_t i) const;  // i = 0: oldest

  std::array<PoseSample, kCapacity> ring_{};
  std::size_t head_ = 0;  // index of the oldest sample
  std::size_t size_ = 0;
};

// a + s (b - a) with the yaw along the shorter arc.
Pose2 interpolate(const Pose2& a, const Pose2& b, double s);

}  // namespace stride::control
