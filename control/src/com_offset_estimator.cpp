// The model's CoM error from the measured ZMP of a static robot: see com_offset_estimator.hpp.
#include "stride/control/com_offset_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace stride::control {

ComOffsetEstimator::ComOffsetEstimator(const ComOffsetParams& params) : params_(params) {
  if (!(params_.time_constant_s > 0.0) || !(params_.still_speed_max_mps > 0.0) ||
      !(params_.offset_max_m >= 0.0)) {
    throw std::invalid_argument(
        "CoM offset estimator: time_constant_s and still_speed_max_mps must be > 0, "
        "offset_max_m >= 0");
  }
}

void ComOffsetEstimator::update(const Eigen::Vector2d& zmp_m, const Eigen::Vector2d& com_m,
                                const Eigen::Vector2d& com_velocity_mps, double heading_rad,
                                bool both_feet_loaded, double dt_s) {
  if (!both_feet_loaded || !(dt_s > 0.0) || !zmp_m.allFinite() || !com_m.allFinite() ||
      !com_velocity_mps.allFinite() || !std::isfinite(heading_rad) ||
      com_velocity_mps.norm() > params_.still_speed_max_mps) {
    return;
  }
  // World to heading frame: rotate by -heading.
  const double c = std::cos(heading_rad), s = std::sin(heading_rad);
  const Eigen::Vector2d d = zmp_m - com_m;
  const Eigen::Vector2d sample(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
  const double a = std::min(dt_s / params_.time_constant_s, 1.0);
  offset_ += a * (sample - offset_);
  const double norm = offset_.norm();
  if (norm > params_.offset_max_m) offset_ *= params_.offset_max_m / norm;
}

}  // namespace stride::control
