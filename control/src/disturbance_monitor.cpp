#include "stride/control/disturbance_monitor.hpp"

#include <algorithm>
#include <cmath>

namespace stride::control {

const char* validate(const DisturbanceParams& p) {
  if (!(std::isfinite(p.k_s) && p.k_s >= 0.0)) return "disturbance.k_s must be >= 0";
  if (!(std::isfinite(p.d_max_m) && p.d_max_m > 0.0)) return "disturbance.d_max_m must be > 0";
  if (!(std::isfinite(p.t_wait_s) && p.t_wait_s >= 0.0)) return "disturbance.t_wait_s must be >= 0";
  return "";
}

Eigen::Vector2d disturbance_vector(const Eigen::Vector2d& delta_com_m,
                                   const Eigen::Vector2d& delta_com_rate_mps, double k_s) {
  return delta_com_m + k_s * delta_com_rate_mps;
}

const char* to_string(BalanceState s) {
  switch (s) {
    case BalanceState::kStanding:
      return "standing";
    case BalanceState::kStepping:
      return "stepping";
    case BalanceState::kWaiting:
      return "waiting";
  }
  return "?";
}

DisturbanceMonitor::DisturbanceMonitor(const DisturbanceParams& params) : params_(params) {}

void DisturbanceMonitor::reset() {
  state_ = BalanceState::kStanding;
  planned_end_s_ = 0.0;
  wait_end_s_ = 0.0;
}

DisturbanceOutput DisturbanceMonitor::update(const DisturbanceInput& in) {
  DisturbanceOutput out;
  out.d_m = disturbance_vector(in.delta_com_m, in.delta_com_rate_mps, params_.k_s);
  if (state_ == BalanceState::kStepping && in.steps_done && in.t_s >= planned_end_s_) {
    state_ = BalanceState::kWaiting;
    wait_end_s_ = in.t_s + params_.t_wait_s;
  }
  if (state_ == BalanceState::kWaiting && in.t_s >= wait_end_s_) state_ = BalanceState::kStanding;
  out.trigger = params_.enabled && state_ == BalanceState::kStanding && in.standing &&
                out.d_m.norm() > params_.d_max_m;
  out.state = state_;
  return out;
}

void DisturbanceMonitor::begin_stepping(double t_s, double duration_s) {
  state_ = BalanceState::kStepping;
  planned_end_s_ = t_s + duration_s;
  ++triggers_;
}

}  // namespace stride::control
