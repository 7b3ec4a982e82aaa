#include "stride/control/dcm_planner.hpp"

#include <algorithm>
#include <cmath>

namespace stride::control {
namespace {

bool finite(const Eigen::Vector2d& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }
bool finite(const Pose2& p) {
  return std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.yaw_rad);
}

Eigen::Vector2d feet_centre(const StanceFeet& feet) {
  return 0.5 * (translation(feet.left) + translation(feet.right));
}

// The segment's CoP slope and the constant K of the closed-form solution (header comment).
struct SegmentTerms {
  Eigen::Vector2d rdot;
  Eigen::Vector2d k;
  double duration;
};

SegmentTerms terms(const DcmSegment& s, double omega) {
  const double T = s.t1_s - s.t0_s;
  const Eigen::Vector2d rdot = (s.cop1_m - s.cop0_m) / T;
  return {rdot, s.xi1_m - s.cop1_m - rdot / omega, T};
}

}  // namespace

DcmPlanner::DcmPlanner(const DcmPlannerParams& params)
    : params_(params), omega_(std::sqrt(params.gravity_mps2 / params.com_height_m)) {}

Eigen::Vector2d DcmPlanner::cop_waypoint(Side support, const Pose2& world_T_sole,
                                         double along_m) const {
  // Inward is toward the other foot: -y for the left sole, +y for the right (ESCHER Fig. 4).
  return transform_point(world_T_sole,
                         {along_m, -outward_sign(support) * params_.cop_inward_shift_m});
}

bool DcmPlanner::add_segment(SegmentKind kind, std::int32_t step, Side support, double duration_s,
                             const Eigen::Vector2d& cop0, const Eigen::Vector2d& cop1) {
  // A zero-length phase only moves the CoP instantly; it adds no segment.
  if (!(duration_s > 0.0)) return true;
  if (build_count_ >= kMaxSegments) return false;
  DcmSegment& s = build_[build_count_++];
  s.kind = kind;
  s.step = step;
  s.support = support;
  s.t0_s = t_cursor_;
  s.t1_s = t_cursor_ + duration_s;
  s.cop0_m = cop0;
  s.cop1_m = cop1;
  t_cursor_ = s.t1_s;
  return true;
}

PlanStatus DcmPlanner::plan(const DcmPlanStart& start, std::span<const Footstep> steps) {
  if (steps.size() > kMaxSteps) return PlanStatus::kTooManySteps;
  if (!std::isfinite(start.t_s) || !finite(start.xi_m) || !finite(start.com_m) ||
      !finite(start.feet.left) || !finite(start.feet.right) || !std::isfinite(start.remaining_s) ||
      !(omega_ > 0.0) || !std::isfinite(omega_)) {
    return PlanStatus::kBadInput;
  }
  if (start.phase == PlanPhase::kSingleSupport && steps.empty()) return PlanStatus::kBadInput;
  for (const Footstep& s : steps) {
    if (!finite(s.world_T_sole)) return PlanStatus::kBadInput;
  }
  auto timing = [&](std::size_t i) {
    return steps[i].timing ? *steps[i].timing : params_.default_timing;
  };
  const double heel = params_.heel_to_toe ? params_.heel_offset_m : 0.0;
  const double toe = params_.heel_to_toe ? params_.toe_offset_m : 0.0;

  // --- Timeline and CoP waypoints (cop0 of the first segment is solved below). ---
  build_count_ = 0;
  t_cursor_ = start.t_s;
  std::array<StepWindow, kMaxSteps> windows{};
  StanceFeet feet = start.feet;
  double first_s = start.remaining_s;
  Eigen::Vector2d nominal_first_cop = feet_centre(feet);
  if (first_s < 0.0) {
    switch (start.phase) {
      case PlanPhase::kStanding:
        first_s = params_.initial_transfer_s;
        break;
      case PlanPhase::kDoubleSupport:
        first_s = steps.empty() ? params_.final_transfer_s : timing(0).double_support_s;
        break;
      case PlanPhase::kSingleSupport:
        first_s = timing(0).single_support_s;
        break;
    }
  }
  first_s = std::max(first_s, params_.min_first_segment_s);

  bool ok = true;
  std::size_t next = 0;                                    // next step to lay out
  Eigen::Vector2d previous_cop = Eigen::Vector2d::Zero();  // CoP at the end of the last segment
  if (start.phase == PlanPhase::kSingleSupport) {
    const Side support = opposite(steps[0].side);
    const Pose2& sole = feet.of(support);
    nominal_first_cop = cop_waypoint(support, sole, heel);
    previous_cop = cop_waypoint(support, sole, toe);
    windows[0] = {start.t_s, start.t_s + first_s};
    ok = add_segment(SegmentKind::kSingleSupport, 0, support, first_s, nominal_first_cop,
                     previous_cop);
    feet.of(steps[0].side) = steps[0].world_T_sole;
    next = 1;
  } else if (steps.empty()) {
    previous_cop = feet_centre(feet);
    ok = add_segment(SegmentKind::kFinalTransfer, -1, Side::kLeft, first_s, nominal_first_cop,
                     previous_cop);
  } else {
    // Before steps[0] the weight moves off the foot that will swing onto the other one.
    if (start.phase == PlanPhase::kDoubleSupport) {
      nominal_first_cop = cop_waypoint(steps[0].side, feet.of(steps[0].side), toe);
    }
    // The single support of steps[0] is laid out by the loop below, its DS here.
    const Side support = opposite(steps[0].side);
    const Eigen::Vector2d heel_cop = cop_waypoint(support, feet.of(support), heel);
    ok = add_segment(SegmentKind::kDoubleSupport, 0, support, first_s, nominal_first_cop, heel_cop);
    previous_cop = heel_cop;
    const Eigen::Vector2d toe_cop = cop_waypoint(support, feet.of(support), toe);
    const double ss = timing(0).single_support_s;
    windows[0] = {t_cursor_, t_cursor_ + ss};
    ok = ok && add_segment(SegmentKind::kSingleSupport, 0, support, ss, heel_cop, toe_cop);
    previous_cop = toe_cop;
    feet.of(steps[0].side) = steps[0].world_T_sole;
    next = 1;
  }
  for (std::size_t i = next; ok && i < steps.size(); ++i) {
    const Side support = opposite(steps[i].side);
    const Pose2& sole = feet.of(support);
    const Eigen::Vector2d heel_cop = cop_waypoint(support, sole, heel);
    const Eigen::Vector2d toe_cop = cop_waypoint(support, sole, toe);
    const StepTiming t = timing(i);
    ok = add_segment(SegmentKind::kDoubleSupport, static_cast<std::int32_t>(i), support,
                     t.double_support_s, previous_cop, heel_cop);
    windows[i] = {t_cursor_, t_cursor_ + t.single_support_s};
    ok = ok && add_segment(SegmentKind::kSingleSupport, static_cast<std::int32_t>(i), support,
                           t.single_support_s, heel_cop, toe_cop);
    previous_cop = toe_cop;
    feet.of(steps[i].side) = steps[i].world_T_sole;
  }
  const Eigen::Vector2d final_cop = feet_centre(feet);
  if (ok && !steps.empty()) {
    ok = add_segment(SegmentKind::kFinalTransfer, -1, Side::kLeft, params_.final_transfer_s,
                     previous_cop, final_cop);
  }
  if (!ok || build_count_ == 0) return PlanStatus::kTooManySteps;

  // --- Reverse time: the DCM ends at rest over the final CoP (ESCHER Sec. IV-B). ---
  const double w = omega_;
  Eigen::Vector2d xi_end = final_cop;
  for (std::size_t k = build_count_; k-- > 1;) {
    DcmSegment& s = build_[k];
    s.xi1_m = xi_end;
    const SegmentTerms st = terms(s, w);
    s.xi0_m = s.cop0_m + st.rdot / w + std::exp(-w * st.duration) * st.k;
    xi_end = s.xi0_m;
  }
  // First segment: choose its initial CoP r_a so that xi(t0) is the given DCM. With x = w T,
  // e = exp(-x): xi0 = a r_a + b r_b + e xi1, a = 1 - (1 - e) / x, b = (1 - e) / x - e; a > 0.
  {
    DcmSegment& s = build_[0];
    s.xi1_m = xi_end;
    const double x = w * (s.t1_s - s.t0_s);
    const double e = std::exp(-x);
    const double a = 1.0 - (1.0 - e) / x;
    const double b = (1.0 - e) / x - e;
    s.cop0_m = (start.xi_m - b * s.cop1_m - e * s.xi1_m) / a;
    s.xi0_m = start.xi_m;
    first_cop_offset_ = (s.cop0_m - nominal_first_cop).norm();
  }

  // --- Forward time: the CoM from its current position, x_dot = w (xi - x). ---
  Eigen::Vector2d com = start.com_m;
  for (std::size_t k = 0; k < build_count_; ++k) {
    DcmSegment& s = build_[k];
    const SegmentTerms st = terms(s, w);
    const double e = std::exp(-w * st.duration);
    s.com_d_m = com - s.cop0_m - 0.5 * st.k * e;
    com = s.cop1_m + 0.5 * st.k + s.com_d_m * e;
  }

  std::copy_n(build_.begin(), build_count_, segments_.begin());
  count_ = build_count_;
  std::copy_n(windows.begin(), steps.size(), windows_.begin());
  step_count_ = steps.size();
  final_cop_ = final_cop;
  final_com_ = com;
  return PlanStatus::kOk;
}

std::size_t DcmPlanner::segment_index(double t_s) const {
  if (count_ == 0) return 0;
  const auto end = segments_.begin() + static_cast<std::ptrdiff_t>(count_);
  const auto it = std::upper_bound(segments_.begin(), end, t_s,
                                   [](double t, const DcmSegment& s) { return t < s.t1_s; });
  return it == end ? count_ - 1 : static_cast<std::size_t>(it - segments_.begin());
}

DcmReference DcmPlanner::at(double t_s) const {
  DcmReference r;
  if (count_ == 0) return r;
  const double w = omega_;
  t_s = std::max(t_s, segments_[0].t0_s);
  if (t_s >= segments_[count_ - 1].t1_s) {
    // At rest: xi = r = final CoP; the CoM converges to it, x - r = (x_end - r) exp(-w t).
    const double e = std::exp(-w * (t_s - segments_[count_ - 1].t1_s));
    r.xi_m = final_cop_;
    r.cop_m = final_cop_;
    r.com_m = final_cop_ + (final_com_ - final_cop_) * e;
    r.com_vel_mps = w * (r.xi_m - r.com_m);
    r.com_acc_mps2 = w * w * (r.com_m - final_cop_);
    return r;
  }
  const DcmSegment& s = segments_[segment_index(t_s)];
  const SegmentTerms st = terms(s, w);
  const double tau = t_s - s.t0_s;
  const double grow = std::exp(w * (tau - st.duration));
  const double decay = std::exp(-w * tau);
  r.cop_m = s.cop0_m + st.rdot * tau;
  r.xi_m = r.cop_m + st.rdot / w + grow * st.k;
  r.xi_dot_mps = st.rdot + w * grow * st.k;
  r.com_m = r.cop_m + 0.5 * grow * st.k + decay * s.com_d_m;
  r.com_vel_mps = st.rdot + 0.5 * w * grow * st.k - w * decay * s.com_d_m;
  r.com_acc_mps2 = w * w * (0.5 * grow * st.k + decay * s.com_d_m);
  return r;
}

}  // namespace stride::control
