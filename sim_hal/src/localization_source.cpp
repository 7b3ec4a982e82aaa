#include "stride/sim/localization_source.hpp"

#include <cmath>

#include "stride/sim/sim_time.hpp"

namespace stride::sim {

LocalizationSource::LocalizationSource(const LocalizationSpec& spec, Rng rng)
    : spec_(spec),
      rng_(rng),
      period_ns_(seconds_to_ns(1.0 / spec.rate_hz)),
      latency_ns_(seconds_to_ns(spec.latency_s)) {}

bool LocalizationSource::in_dropout(double t_s) const {
  for (const auto& d : spec_.dropouts) {
    if (t_s >= d[0] && t_s < d[1]) return true;
  }
  return false;
}

void LocalizationSource::observe(std::int64_t now_ns, const firmware::Pose2d& truth) {
  if (!spec_.enabled || now_ns < next_ns_) return;
  next_ns_ += period_ns_;
  if (next_ns_ <= now_ns) next_ns_ = now_ns + period_ns_;  // never a burst after a gap
  if (in_dropout(static_cast<double>(now_ns) * 1e-9)) return;

  firmware::LocalizationPoseCommand c;
  c.stamp_ns = now_ns;
  c.world_frame_pose = truth;
  // Draw every random number for every estimate, so that the outlier rate does not shift the
  // noise sequence.
  const double nx = rng_.gaussian(spec_.noise_m);
  const double ny = rng_.gaussian(spec_.noise_m);
  const double nyaw = rng_.gaussian(spec_.noise_rad);
  const bool outlier = rng_.uniform() < spec_.outlier_rate;
  const double ox = rng_.uniform(-spec_.outlier_m, spec_.outlier_m);
  const double oy = rng_.uniform(-spec_.outlier_m, spec_.outlier_m);
  const double oyaw = rng_.uniform(-spec_.outlier_rad, spec_.outlier_rad);
  c.world_frame_pose.x_m += outlier ? ox : nx;
  c.world_frame_pose.y_m += outlier ? oy : ny;
  c.world_frame_pose.yaw_rad =
      std::remainder(c.world_frame_pose.yaw_rad + (outlier ? oyaw : nyaw), 2.0 * M_PI);
  // What the source claims: its nominal noise (it does not know which estimates are outliers).
  const double var_xy = spec_.noise_m * spec_.noise_m;
  const double var_yaw = spec_.noise_rad * spec_.noise_rad;
  c.covariance = {var_xy, 0.0, 0.0, 0.0, var_xy, 0.0, 0.0, 0.0, var_yaw};
  ++produced_;
  if (outlier) ++outliers_;

  if (count_ == kRing) {
    ++dropped_;  // more than kRing estimates in flight: the oldest is lost
    head_ = (head_ + 1) % kRing;
    --count_;
  }
  ring_[(head_ + count_) % kRing] = InFlight{now_ns + latency_ns_, c};
  ++count_;
}

std::optional<firmware::LocalizationPoseCommand> LocalizationSource::poll(std::int64_t now_ns) {
  if (count_ == 0 || ring_[head_].deliver_ns > now_ns) return std::nullopt;
  const auto c = ring_[head_].cmd;
  head_ = (head_ + 1) % kRing;
  --count_;
  return c;
}

}  // namespace stride::sim
