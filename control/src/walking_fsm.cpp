#include "stride/control/walking_fsm.hpp"

#include <algorithm>
#include <limits>

namespace stride::control {
namespace {
constexpr double kOpenEnded = std::numeric_limits<double>::infinity();
}  // namespace

const char* to_string(WalkingState s) {
  switch (s) {
    case WalkingState::kStanding:
      return "standing";
    case WalkingState::kDoubleSupport:
      return "double support";
    case WalkingState::kToeOff:
      return "toe-off";
    case WalkingState::kSingleSupport:
      return "single support";
    case WalkingState::kHeelStrike:
      return "heel-strike";
    case WalkingState::kStopping:
      return "stopping";
    case WalkingState::kFault:
      return "fault";
  }
  return "unknown";
}

WalkingFsm::WalkingFsm(const WalkingFsmParams& params) : params_(params) { reset(0.0); }

void WalkingFsm::reset(double t_s) {
  state_ = WalkingState::kStanding;
  phase_start_ = t_s;
  phase_end_ = kOpenEnded;
  first_step_ = false;
  transitions_ = 0;
  entries_ = {};
  for (auto& row : matrix_) row = {};
}

void WalkingFsm::enter(WalkingState next, double t_s, double duration_s) {
  ++matrix_[static_cast<std::size_t>(state_)][static_cast<std::size_t>(next)];
  ++entries_[static_cast<std::size_t>(next)];
  ++transitions_;
  state_ = next;
  phase_start_ = t_s;
  phase_end_ = t_s + std::max(duration_s, 0.0);
}

WalkingFsmOutput WalkingFsm::step(const WalkingFsmInput& in) {
  WalkingFsmOutput out;
  out.previous = state_;
  WalkingFsmEvents& ev = out.events;
  const WalkingFsmParams& p = params_;
  const double t = in.t_s;
  const bool loaded = in.swing_foot_fz_N >= p.touchdown_force_N;
  // The swing motion: single support minus the constant-velocity lowering (heel-strike).
  const double motion_s = std::max(in.front_timing.single_support_s - p.heel_strike_nominal_s, 0.0);

  if (in.fall_detected && state_ != WalkingState::kFault) {
    enter(WalkingState::kFault, t, kOpenEnded);
    ev.fault = true;
  } else {
    switch (state_) {
      case WalkingState::kStanding:
        if (in.steps_queued > 0 && !in.stop_requested) {
          first_step_ = true;
          enter(WalkingState::kDoubleSupport, t,
                in.initial_transfer_s >= 0.0 ? in.initial_transfer_s : p.initial_transfer_s);
          ev.started = true;
        }
        break;
      case WalkingState::kDoubleSupport:
      case WalkingState::kToeOff:
        if (in.stop_requested || in.steps_queued == 0) {
          first_step_ = false;
          enter(WalkingState::kStopping, t, p.final_transfer_s);
        } else if (t >= phase_end_) {
          first_step_ = false;
          enter(WalkingState::kSingleSupport, t, motion_s);
          ev.liftoff = true;
        } else if (state_ == WalkingState::kDoubleSupport && in.toe_off_required) {
          // Toe-off is part of the double support: it keeps that phase's end.
          const double end = phase_end_;
          enter(WalkingState::kToeOff, t, 0.0);
          phase_end_ = end;
        }
        break;
      case WalkingState::kSingleSupport: {
        const double elapsed = t - phase_start_;
        const double next_ds = in.steps_queued > 1 ? in.next_timing.double_support_s : 0.0;
        if (loaded && t < phase_end_ && elapsed >= p.early_touchdown_fraction * motion_s) {
          enter(WalkingState::kDoubleSupport, t, next_ds);
          ev.touchdown = true;
          ev.early_touchdown = true;
        } else if (t >= phase_end_) {
          enter(WalkingState::kHeelStrike, t, p.heel_strike_nominal_s + p.heel_strike_timeout_s);
          ev.heel_strike = true;
        }
        break;
      }
      case WalkingState::kHeelStrike: {
        const double next_ds = in.steps_queued > 1 ? in.next_timing.double_support_s : 0.0;
        if (loaded || t >= phase_end_) {
          ev.touchdown = true;
          ev.touchdown_timeout = !loaded;
          enter(WalkingState::kDoubleSupport, t, next_ds);
        }
        break;
      }
      case WalkingState::kStopping:
        if (t >= phase_end_) {
          enter(WalkingState::kStanding, t, kOpenEnded);
          ev.stopped = true;
        }
        break;
      case WalkingState::kFault:
        if (in.fault_reset && !in.fall_detected) {
          first_step_ = false;
          enter(WalkingState::kStanding, t, kOpenEnded);
        }
        break;
    }
  }
  out.state = state_;
  out.transitioned = out.state != out.previous;
  out.phase_start_s = phase_start_;
  out.phase_end_s = phase_end_;
  out.first_step = first_step_;
  out.transitions = transitions_;
  return out;
}

}  // namespace stride::control
