#include "stride/control/pose_history.hpp"

#include <cmath>

namespace stride::control {

Pose2 interpolate(const Pose2& a, const Pose2& b, double s) {
  return {a.x_m + s * (b.x_m - a.x_m), a.y_m + s * (b.y_m - a.y_m),
          wrap_angle(a.yaw_rad + s * wrap_angle(b.yaw_rad - a.yaw_rad))};
}

const PoseSample& PoseHistory::get(std::size_t i) const { return ring_[(head_ + i) % kCapacity]; }

double PoseHistory::oldest_s() const { return size_ > 0 ? get(0).t_s : 0.0; }

double PoseHistory::newest_s() const { return size_ > 0 ? get(size_ - 1).t_s : 0.0; }

void PoseHistory::push(const PoseSample& sample) {
  if (!std::isfinite(sample.t_s)) return;
  if (size_ > 0 && !(sample.t_s > newest_s())) return;
  if (size_ == kCapacity) {
    ring_[head_] = sample;
    head_ = (head_ + 1) % kCapacity;
    return;
  }
  ring_[(head_ + size_) % kCapacity] = sample;
  ++size_;
}

std::optional<PoseSample> PoseHistory::at(double t_s) const {
  if (size_ == 0 || !std::isfinite(t_s) || t_s < oldest_s() || t_s > newest_s()) {
    return std::nullopt;
  }
  // Binary search for the last sample at or before t_s.
  std::size_t lo = 0, hi = size_ - 1;
  while (lo < hi) {
    const std::size_t mid = (lo + hi + 1) / 2;
    if (get(mid).t_s <= t_s) {
      lo = mid;
    } else {
      hi = mid - 1;
    }
  }
  const PoseSample& a = get(lo);
  if (lo + 1 >= size_ || a.t_s == t_s) return a;
  const PoseSample& b = get(lo + 1);
  const double s = (t_s - a.t_s) / (b.t_s - a.t_s);
  return PoseSample{t_s, interpolate(a.world_T_reference, b.world_T_reference, s),
                    interpolate(a.world_T_frame, b.world_T_frame, s)};
}

}  // namespace stride::control
