#include "stride/control/fall_detector.hpp"

#include <cmath>

namespace stride::control {

const char* to_string(FallReason r) {
  switch (r) {
    case FallReason::kNone:
      return "none";
    case FallReason::kTilt:
      return "tilt beyond the limit";
    case FallReason::kDcmOutside:
      return "DCM beyond the capture margin";
  }
  return "unknown";
}

FallDetector::FallDetector(const FallDetectorParams& params) : params_(params) {}

void FallDetector::reset() {
  status_ = {};
  tilt_time_s_ = 0.0;
  dcm_time_s_ = 0.0;
}

const FallStatus& FallDetector::update(double dt_s, double tilt_rad, const Eigen::Vector2d& dcm_m,
                                       const ConvexPolygon& support) {
  const double dt = std::isfinite(dt_s) && dt_s > 0.0 ? dt_s : 0.0;
  status_.tilt_rad = tilt_rad;
  status_.dcm_distance_m = support.empty() ? 0.0 : support.signed_distance(dcm_m);
  // A non-finite estimate is treated as the worst case: nothing can be trusted any more.
  const bool tilted = !(std::abs(tilt_rad) <= params_.max_tilt_rad);
  const bool outside = !support.empty() && !(status_.dcm_distance_m <= params_.max_dcm_distance_m);
  tilt_time_s_ = tilted ? tilt_time_s_ + dt : 0.0;
  dcm_time_s_ = outside ? dcm_time_s_ + dt : 0.0;
  if (!status_.falling) {
    if (tilted && tilt_time_s_ >= params_.min_duration_s) {
      status_.falling = true;
      status_.reason = FallReason::kTilt;
    } else if (outside && dcm_time_s_ >= params_.min_duration_s) {
      status_.falling = true;
      status_.reason = FallReason::kDcmOutside;
    }
  }
  return status_;
}

}  // namespace stride::control
