// Fall detection from the state estimate: the robot is falling when the pelvis tilts beyond a
// threshold, or when the DCM has left the region from which a step can still capture it.
//
// The second test follows the capture-point reasoning: with the LIPM the DCM xi diverges from the
// CoP (xi_dot = omega (xi - r), ESCHER Eq. 3 with omega_dot = 0), and the CoP can only be placed
// inside the support polygon; a DCM outside the polygon keeps moving away unless a step places a
// new foot under it. So the distance of xi from the support polygon is bounded by what a step can
// reach (J. Pratt et al., "Capture Point: A Step toward Humanoid Push Recovery", Humanoids 2006,
// the N-step capture regions; here the bound is one configured margin, e.g. the stepping reach).
// Both conditions must hold for min_duration_s so a single bad sample does not trip it; once
// tripped the detector latches until reset().
//
// Real-time contract: update() is allocation free.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "stride/control/convex_polygon.hpp"

namespace stride::control {

struct FallDetectorParams {
  double max_tilt_rad = 0.6;
  double max_dcm_distance_m = 0.25;  // outside the support polygon
  double min_duration_s = 0.01;
};

enum class FallReason : std::uint8_t { kNone = 0, kTilt, kDcmOutside };

const char* to_string(FallReason r);

struct FallStatus {
  bool falling = false;  // latched
  FallReason reason = FallReason::kNone;
  double tilt_rad = 0.0;
  double dcm_distance_m = 0.0;  // signed distance from the polygon: negative inside
};

class FallDetector {
 public:
  explicit FallDetector(const FallDetectorParams& params = {});

  // support: the polygon of the feet in contact (empty: the DCM test is skipped).
  const FallStatus& update(double dt_s, double tilt_rad, const Eigen::Vector2d& dcm_m,
                           const ConvexPolygon& support);
  void reset();

  const FallStatus& status() const { return status_; }
  const FallDetectorParams& params() const { return params_; }

 private:
  FallDetectorParams params_;
  FallStatus status_{};
  double tilt_time_s_ = 0.0;
  double dcm_time_s_ = 0.0;
};

}  // namespace stride::control
