#include "stride/control/minimum_jerk.hpp"

#include <algorithm>

namespace stride::control {

Quintic::Quintic(const ScalarState& from, const ScalarState& to, double duration_s) {
  if (!(duration_s > 0.0)) {
    c_ = {to.position, 0.0, 0.0, 0.0, 0.0, 0.0};
    duration_ = 0.0;
    return;
  }
  const double T = duration_s;
  const double T2 = T * T;
  const double a0 = from.acceleration;
  // What the first three terms (fixed by the start state) leave to the last three at t = T.
  const double h = to.position - from.position - from.velocity * T - 0.5 * a0 * T2;
  const double hv = to.velocity - from.velocity - a0 * T;
  const double ha = to.acceleration - a0;
  c_[0] = from.position;
  c_[1] = from.velocity;
  c_[2] = 0.5 * a0;
  c_[3] = (10.0 * h - 4.0 * hv * T + 0.5 * ha * T2) / (T2 * T);
  c_[4] = (-15.0 * h + 7.0 * hv * T - ha * T2) / (T2 * T2);
  c_[5] = (6.0 * h - 3.0 * hv * T + 0.5 * ha * T2) / (T2 * T2 * T);
  duration_ = T;
}

ScalarState Quintic::at(double t_s) const {
  const double t = std::clamp(t_s, 0.0, duration_);
  const auto& c = c_;
  ScalarState s;
  s.position = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
  s.velocity = c[1] + t * (2.0 * c[2] + t * (3.0 * c[3] + t * (4.0 * c[4] + t * 5.0 * c[5])));
  s.acceleration = 2.0 * c[2] + t * (6.0 * c[3] + t * (12.0 * c[4] + t * 20.0 * c[5]));
  return s;
}

}  // namespace stride::control
