// Quintic polynomial through given position, velocity and acceleration at both ends: the
// minimum-jerk trajectory between two states (Flash and Hogan, "The coordination of arm
// movements", J. Neuroscience 5(7), 1985; with rest at both ends it is
// p0 + (p1 - p0)(10 s^3 - 15 s^4 + 6 s^5), s = t / T).
// ESCHER builds its swing foot and pelvis references from "piecewise minimum jerk trajectories"
// (Hopkins et al., Humanoids 2015, Sec. IV-B); this is the piece.
#pragma once

#include <array>

namespace stride::control {

struct ScalarState {
  double position = 0.0;
  double velocity = 0.0;
  double acceleration = 0.0;
};

class Quintic {
 public:
  Quintic() = default;
  // From `from` at t = 0 to `to` at t = duration_s (> 0; otherwise it holds `to`).
  Quintic(const ScalarState& from, const ScalarState& to, double duration_s);

  // Rest to rest.
  static Quintic rest_to_rest(double p0, double p1, double duration_s) {
    return Quintic({p0, 0.0, 0.0}, {p1, 0.0, 0.0}, duration_s);
  }

  double duration_s() const { return duration_; }
  // The state at t clamped to [0, duration]: before the start the start state, after the end
  // the end state.
  ScalarState at(double t_s) const;

 private:
  std::array<double, 6> c_{};  // p(t) = sum c_i t^i
  double duration_ = 0.0;
};

}  // namespace stride::control
