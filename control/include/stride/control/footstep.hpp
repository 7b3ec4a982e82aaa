// Footsteps: which foot, where its sole centre lands, and optionally how long the step takes.
//
// ESCHER's step controller "obtains desired foothold poses and step durations from a footstep
// queue" (Hopkins et al., "Design of a Compliant Bipedal Walking Controller for the DARPA Robotics
// Challenge", Humanoids 2015, Sec. IV-B). This header holds those plain data types and the planar
// rigid transforms (SE(2)) they are expressed with; the queue, the stepping limits, the DCM planner
// and the walking state machine all speak them.
//
// Frames: REP 103 (x forward, y left, z up). A footstep's pose is world_T_sole of the sole centre
// projected on the ground plane (x, y, yaw). The trajectory-following correction of the HRP-2
// papers (s <- dx * s, a left multiplication by a world-frame transform) is compose(dx, s).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>

namespace stride::control {

enum class Side : std::uint8_t { kLeft = 0, kRight = 1 };

constexpr Side opposite(Side s) { return s == Side::kLeft ? Side::kRight : Side::kLeft; }

// +1 for the left foot, -1 for the right: the sign of "outward" (away from the other foot) along
// the y axis of a sole frame. Inward is -outward_sign.
constexpr double outward_sign(Side s) { return s == Side::kLeft ? 1.0 : -1.0; }

constexpr const char* to_string(Side s) { return s == Side::kLeft ? "left" : "right"; }

// Planar rigid transform. For a_T_b: a point p given in frame b is at R(yaw) p + (x, y) in a.
struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

// Angle wrapped to [-pi, pi).
inline double wrap_angle(double a_rad) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double w = std::fmod(a_rad + std::numbers::pi, kTwoPi);
  if (w < 0.0) w += kTwoPi;
  return w - std::numbers::pi;
}

// The heading of a 3D rotation: the yaw of its x axis seen from above, the angle a Pose2 keeps of
// a pose (ZYX convention, so pitch and roll do not leak into it below 90 degrees of pitch).
inline double heading_of(const Eigen::Matrix3d& world_R_frame) {
  return std::atan2(world_R_frame(1, 0), world_R_frame(0, 0));
}

// a_T_c = a_T_b * b_T_c.
inline Pose2 compose(const Pose2& a_T_b, const Pose2& b_T_c) {
  const double c = std::cos(a_T_b.yaw_rad);
  const double s = std::sin(a_T_b.yaw_rad);
  return {a_T_b.x_m + c * b_T_c.x_m - s * b_T_c.y_m, a_T_b.y_m + s * b_T_c.x_m + c * b_T_c.y_m,
          wrap_angle(a_T_b.yaw_rad + b_T_c.yaw_rad)};
}

// b_T_a from a_T_b.
inline Pose2 inverse(const Pose2& a_T_b) {
  const double c = std::cos(a_T_b.yaw_rad);
  const double s = std::sin(a_T_b.yaw_rad);
  return {-c * a_T_b.x_m - s * a_T_b.y_m, s * a_T_b.x_m - c * a_T_b.y_m,
          wrap_angle(-a_T_b.yaw_rad)};
}

// a_T_b from world_T_a and world_T_b: where b is, seen from a.
inline Pose2 relative(const Pose2& world_T_a, const Pose2& world_T_b) {
  return compose(inverse(world_T_a), world_T_b);
}

// A point given in the frame of a_T_b, expressed in a.
inline Eigen::Vector2d transform_point(const Pose2& a_T_b, const Eigen::Vector2d& p_b) {
  const double c = std::cos(a_T_b.yaw_rad);
  const double s = std::sin(a_T_b.yaw_rad);
  return {a_T_b.x_m + c * p_b.x() - s * p_b.y(), a_T_b.y_m + s * p_b.x() + c * p_b.y()};
}

// A point given in a, expressed in the frame of a_T_b.
inline Eigen::Vector2d inverse_transform_point(const Pose2& a_T_b, const Eigen::Vector2d& p_a) {
  const double c = std::cos(a_T_b.yaw_rad);
  const double s = std::sin(a_T_b.yaw_rad);
  const double dx = p_a.x() - a_T_b.x_m;
  const double dy = p_a.y() - a_T_b.y_m;
  return {c * dx + s * dy, -s * dx + c * dy};
}

inline Eigen::Vector2d translation(const Pose2& p) { return {p.x_m, p.y_m}; }

// Largest of the position distance (m) and the yaw difference (rad): "are these the same pose".
inline double pose_distance(const Pose2& a, const Pose2& b) {
  return std::max(std::hypot(a.x_m - b.x_m, a.y_m - b.y_m),
                  std::abs(wrap_angle(a.yaw_rad - b.yaw_rad)));
}

// Duration of one step: the double support that shifts the weight onto the stance foot, then the
// single support during which the other foot swings (ESCHER Sec. VI-A: 0.6 s + 1.4 s).
struct StepTiming {
  double double_support_s = 0.2;
  double single_support_s = 0.6;
};

struct Footstep {
  Side side = Side::kLeft;             // the foot that moves
  Pose2 world_T_sole{};                // where its sole centre lands
  std::optional<StepTiming> timing{};  // empty: the gait's default timing
};

// Where both soles are (world_T_sole of each).
struct StanceFeet {
  Pose2 left{0.0, 0.1, 0.0};
  Pose2 right{0.0, -0.1, 0.0};

  const Pose2& of(Side s) const { return s == Side::kLeft ? left : right; }
  Pose2& of(Side s) { return s == Side::kLeft ? left : right; }
};

// The frame between the two soles: position halfway, yaw halfway (along the shorter arc).
inline Pose2 midpoint(const StanceFeet& feet) {
  const double dyaw = wrap_angle(feet.left.yaw_rad - feet.right.yaw_rad);
  return {0.5 * (feet.left.x_m + feet.right.x_m), 0.5 * (feet.left.y_m + feet.right.y_m),
          wrap_angle(feet.right.yaw_rad + 0.5 * dyaw)};
}

// Feet parallel and side by side about world_T_mid, sole centres width_m apart.
inline StanceFeet feet_side_by_side(const Pose2& world_T_mid, double width_m) {
  return {compose(world_T_mid, {0.0, 0.5 * width_m, 0.0}),
          compose(world_T_mid, {0.0, -0.5 * width_m, 0.0})};
}

}  // namespace stride::control
