#include "stride/firmware/command_validation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "stride/firmware/command_buffer.hpp"
#include "stride/firmware/config.hpp"

namespace stride::firmware {
namespace {

constexpr double kPi = std::numbers::pi;

bool yaw_ok(double yaw_rad) { return std::abs(yaw_rad) <= kPi; }

const char* formatted(std::span<char> buf, const char* fmt, double a, double b) {
  if (buf.empty()) return "command rejected (no room for the reason)";
  std::snprintf(buf.data(), buf.size(), fmt, a, b);
  return buf.data();
}

const char* check_velocity(const WalkVelocityCommand& v, const CommandLimits& l,
                           std::span<char> buf) {
  if (std::abs(v.vx_mps) > l.max_speed_mps || std::abs(v.vy_mps) > l.max_speed_mps) {
    return formatted(buf, "walk_velocity: |vx|, |vy| must be <= %.3g m/s (got %.3g)",
                     l.max_speed_mps, std::max(std::abs(v.vx_mps), std::abs(v.vy_mps)));
  }
  if (std::abs(v.wz_radps) > l.max_turn_rate_radps) {
    return formatted(buf, "walk_velocity: |wz| must be <= %.3g rad/s (got %.3g)",
                     l.max_turn_rate_radps, std::abs(v.wz_radps));
  }
  if (v.duration_s > l.max_walk_duration_s) {
    return formatted(buf, "walk_velocity: duration_s must be <= %.4g s (got %.4g)",
                     l.max_walk_duration_s, v.duration_s);
  }
  return nullptr;
}

const char* check_goal(const GoalCommand& g, const CommandLimits& l, std::span<char> buf) {
  if (!yaw_ok(g.world_goal.yaw_rad)) return "goal: yaw_rad must be in [-pi, pi]";
  const double d = std::hypot(g.world_goal.x_m, g.world_goal.y_m);
  if (d > l.max_goal_distance_m) {
    return formatted(buf, "goal: must be within %.4g m of the world origin (got %.4g m)",
                     l.max_goal_distance_m, d);
  }
  return nullptr;
}

const char* check_localization(const LocalizationPoseCommand& p, const CommandLimits& l,
                               std::span<char> buf) {
  if (!yaw_ok(p.world_frame_pose.yaw_rad)) return "localization: yaw_rad must be in [-pi, pi]";
  const double d = std::hypot(p.world_frame_pose.x_m, p.world_frame_pose.y_m);
  if (d > l.max_localization_distance_m) {
    return formatted(buf, "localization: must be within %.4g m of the world origin (got %.4g m)",
                     l.max_localization_distance_m, d);
  }
  // A covariance is symmetric with |c_ij| <= sqrt(c_ii c_jj); anything else is not one (a
  // transposed or garbled matrix), and a filter fed with it misbehaves.
  const auto& c = p.covariance;
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = i + 1; j < 3; ++j) {
      const double a = c[3 * i + j], b = c[3 * j + i];
      const double scale = std::sqrt(c[4 * i] * c[4 * j]);
      if (std::abs(a - b) > 1e-9 * std::max(1.0, scale)) {
        return "localization: covariance is not symmetric";
      }
      if (std::abs(a) > scale * (1.0 + 1e-9) + 1e-15) {
        return "localization: covariance has |c_ij| > sqrt(c_ii c_jj) (not a covariance)";
      }
    }
  }
  return nullptr;
}

const char* check_plan(const FootstepPlanCommand& p, const CommandLimits& l,
                       const control::StanceFeet* feet, std::span<char> buf) {
  if (p.step_duration_s > l.max_step_duration_s) {
    return formatted(buf, "footsteps: step_duration_s must be <= %.4g s (got %.4g)",
                     l.max_step_duration_s, p.step_duration_s);
  }
  const control::StepTiming def = l.default_timing;
  const double ds = p.double_support_s > 0.0 ? p.double_support_s : def.double_support_s;
  const double step =
      p.step_duration_s > 0.0 ? p.step_duration_s : def.double_support_s + def.single_support_s;
  const control::StepTiming timing{ds, step - ds};
  if (timing.single_support_s < l.stepping.min_single_support_s) {
    return formatted(buf,
                     "footsteps: single support (step_duration_s - double_support_s) %.3g s is "
                     "shorter than the stepping limits' %.3g s",
                     timing.single_support_s, l.stepping.min_single_support_s);
  }
  std::array<control::Footstep, kMaxPlanSteps> steps{};
  for (std::size_t i = 0; i < p.num_steps; ++i) {
    const Footstep& s = p.steps[i];
    if (!yaw_ok(s.world_sole.yaw_rad)) return "footsteps: a step's yaw_rad is outside [-pi, pi]";
    steps[i].side = s.side == Side::kLeft ? control::Side::kLeft : control::Side::kRight;
    steps[i].world_T_sole = {s.world_sole.x_m, s.world_sole.y_m, s.world_sole.yaw_rad};
    steps[i].timing = timing;
  }
  const control::SteppingLimits limits(l.stepping);
  if (feet != nullptr) {
    const control::PlanFeasibility f = limits.check_plan(*feet, {steps.data(), p.num_steps});
    if (f.ok) return nullptr;
    const int n = buf.empty() ? 0 : std::snprintf(buf.data(), buf.size(), "footsteps: ");
    if (n > 0 && static_cast<std::size_t>(n) < buf.size()) f.format(buf.subspan(n));
    return buf.empty() ? "footsteps: infeasible step" : buf.data();
  }
  // Feet unknown (or the robot walking, when the plan follows the step in the air): each step
  // against the last pose of the other foot within the plan; a foot's first step has nothing to
  // be checked against here (the walking controller checks it in the cycle).
  std::array<const control::Footstep*, 2> last{nullptr, nullptr};
  for (std::size_t i = 0; i < p.num_steps; ++i) {
    const control::Footstep& s = steps[i];
    const auto other = static_cast<std::size_t>(control::opposite(s.side));
    if (const control::Footstep* stance = last[other]) {
      const control::Feasibility f = limits.check(*stance, s);
      if (!f.ok) {
        if (buf.empty()) return "footsteps: infeasible step";
        const int n = std::snprintf(buf.data(), buf.size(), "footsteps: step %zu: ", i);
        if (n > 0 && static_cast<std::size_t>(n) < buf.size()) f.format(buf.subspan(n));
        return buf.data();
      }
    }
    last[static_cast<std::size_t>(s.side)] = &s;
  }
  return nullptr;
}

}  // namespace

CommandLimits command_limits(const RobotConfig& config) {
  CommandLimits l;
  const ControlConfig control = config.control.value_or(ControlConfig{});
  l.stepping = control.walking.limits;
  l.default_timing = control.walking.gait.default_timing;
  l.max_age_s = config.dds.commands.max_age_s;
  l.max_future_s = config.dds.commands.max_future_s;
  l.localization_max_age_s = config.dds.commands.localization_max_age_s;
  return l;
}

const char* check_command(const Command& command, const CommandLimits& limits,
                          const control::StanceFeet* feet, std::span<char> buf) noexcept {
  if (const char* why = validate_command(command)) return why;
  if (const auto* v = std::get_if<WalkVelocityCommand>(&command)) {
    return check_velocity(*v, limits, buf);
  }
  if (const auto* g = std::get_if<GoalCommand>(&command)) return check_goal(*g, limits, buf);
  if (const auto* p = std::get_if<FootstepPlanCommand>(&command)) {
    return check_plan(*p, limits, feet, buf);
  }
  if (const auto* p = std::get_if<LocalizationPoseCommand>(&command)) {
    return check_localization(*p, limits, buf);
  }
  return nullptr;  // arm, stand, damp, estop
}

const char* check_stamp(std::int64_t now_ns, std::int64_t stamp_ns, double max_age_s,
                        double max_future_s, std::span<char> buf) noexcept {
  // In double seconds: differences of arbitrary int64 stamps could overflow in integers.
  const double age_s = (static_cast<double>(now_ns) - static_cast<double>(stamp_ns)) * 1e-9;
  if (stamp_ns <= 0) return "stale: no stamp (stamp the command with the robot's clock)";
  if (age_s > max_age_s) {
    return formatted(buf, "stale: stamped %.3f s ago (limit %.3f s; stamp with the robot's clock)",
                     age_s, max_age_s);
  }
  if (-age_s > max_future_s) {
    return formatted(buf, "stale: stamped %.3f s in the future (limit %.3f s)", -age_s,
                     max_future_s);
  }
  return nullptr;
}

}  // namespace stride::firmware
