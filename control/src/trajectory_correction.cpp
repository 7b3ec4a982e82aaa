#include "stride/control/trajectory_correction.hpp"

#include <algorithm>
#include <cmath>

namespace stride::control {
namespace {

// Mean of pose errors, the yaws averaged about the first one so that a set straddling +-pi does
// not average to about 0.
struct PoseMean {
  double sx = 0.0, sy = 0.0, syaw = 0.0, yaw0 = 0.0;
  int n = 0;
  void add(const Pose2& e) {
    if (n == 0) yaw0 = e.yaw_rad;
    sx += e.x_m;
    sy += e.y_m;
    syaw += wrap_angle(e.yaw_rad - yaw0);
    ++n;
  }
  Pose2 mean() const {
    const double k = static_cast<double>(n);
    return {sx / k, sy / k, wrap_angle(yaw0 + syaw / k)};
  }
};

}  // namespace

const char* validate(const TrajectoryCorrectionParams& p) {
  const CorrectionBound& b = p.bound;
  if (!(std::isfinite(b.forward_m) && b.forward_m >= 0.0 && b.forward_m <= 0.2 &&
        std::isfinite(b.lateral_m) && b.lateral_m >= 0.0 && b.lateral_m <= 0.2)) {
    return "trajectory following: bound forward_m and lateral_m must be in [0, 0.2] m";
  }
  if (!(std::isfinite(b.yaw_rad) && b.yaw_rad >= 0.0 && b.yaw_rad <= 0.5)) {
    return "trajectory following: bound yaw_rad must be in [0, 0.5] rad";
  }
  if (p.target_samples < 1 || p.target_samples > static_cast<int>(TrajectoryCorrection::kWindow)) {
    return "trajectory following: target_samples must be in [1, 64]";
  }
  if (!(std::isfinite(p.decide_lead_s) && p.decide_lead_s >= 0.0 && p.decide_lead_s <= 1.0)) {
    return "trajectory following: decide_lead_s must be in [0, 1] s";
  }
  if (!(std::isfinite(p.window_max_s) && p.window_max_s > 0.0 && p.window_max_s <= 10.0)) {
    return "trajectory following: window_max_s must be in (0, 10] s";
  }
  if (!(std::isfinite(p.outward_tolerance_m) && p.outward_tolerance_m >= 0.0 &&
        p.outward_tolerance_m <= 0.05)) {
    return "trajectory following: outward_tolerance_m must be in [0, 0.05] m";
  }
  if (!(std::isfinite(p.deadband_m) && p.deadband_m >= 0.0 && std::isfinite(p.deadband_rad) &&
        p.deadband_rad >= 0.0)) {
    return "trajectory following: deadband_m and deadband_rad must be >= 0";
  }
  if (!(std::isfinite(p.zmp_margin_m) && p.zmp_margin_m >= 0.0 && p.zmp_margin_m <= 0.05)) {
    return "trajectory following: zmp_margin_m must be in [0, 0.05] m";
  }
  if (!(std::isfinite(p.com_min_window_s) && p.com_min_window_s >= 0.0 &&
        p.com_min_window_s <= 5.0)) {
    return "trajectory following: com_min_window_s must be in [0, 5] s";
  }
  if (p.zmp_halvings < 0 || p.zmp_halvings > 4) {
    return "trajectory following: zmp_halvings must be in [0, 4]";
  }
  if (!(std::isfinite(p.drift_gain) && p.drift_gain >= 0.0 && p.drift_gain <= 1.0)) {
    return "trajectory following: drift_gain must be in [0, 1]";
  }
  if (!(std::isfinite(p.pool_s) && p.pool_s >= 0.0 && p.pool_s <= 10.0)) {
    return "trajectory following: pool_s must be in [0, 10] s";
  }
  if (p.final_max_corrections < 0 || p.final_max_corrections > 10) {
    return "trajectory following: final_max_corrections must be in [0, 10]";
  }
  if (!(std::isfinite(p.final_settle_s) && p.final_settle_s >= 0.0 && p.final_settle_s <= 10.0 &&
        std::isfinite(p.final_pool_s) && p.final_pool_s > 0.0 && p.final_pool_s <= 3.0)) {
    return "trajectory following: final_settle_s must be in [0, 10] s, final_pool_s in (0, 3] s";
  }
  if (!(std::isfinite(p.final_threshold_m) && p.final_threshold_m >= 0.0 &&
        p.final_threshold_m <= 0.05 && std::isfinite(p.final_threshold_rad) &&
        p.final_threshold_rad >= 0.0 && p.final_threshold_rad <= 0.05)) {
    return "trajectory following: final_threshold_m and final_threshold_rad must be in [0, 0.05]";
  }
  return "";
}

Pose2 bound_error(const Pose2& e, const CorrectionBound& b, bool* bounded) {
  const Pose2 c{std::clamp(e.x_m, -b.forward_m, b.forward_m),
                std::clamp(e.y_m, -b.lateral_m, b.lateral_m),
                std::clamp(wrap_angle(e.yaw_rad), -b.yaw_rad, b.yaw_rad)};
  if (bounded) {
    *bounded = c.x_m != e.x_m || c.y_m != e.y_m || c.yaw_rad != wrap_angle(e.yaw_rad);
  }
  return c;
}

double correction_profile(double t, double t1, double t2) {
  if (!(t2 > t1)) return t >= t2 ? 1.0 : 0.0;
  const double u = std::clamp((t - t1) / (t2 - t1), 0.0, 1.0);
  return u * u * (3.0 - 2.0 * u);
}

double correction_profile_rate(double t, double t1, double t2) {
  if (!(t2 > t1)) return 0.0;
  const double u = std::clamp((t - t1) / (t2 - t1), 0.0, 1.0);
  return 6.0 * u * (1.0 - u) / (t2 - t1);
}

bool moves_outward(Side side, const Pose2& original, const Pose2& corrected, double tol) {
  return outward_sign(side) * relative(original, corrected).y_m >= -tol;
}

Pose2 world_correction(const Pose2& x, const Pose2& e) {
  return compose(compose(x, e), inverse(x));
}

const char* to_string(CorrectionOutcome o) {
  switch (o) {
    case CorrectionOutcome::kApplied:
      return "applied";
    case CorrectionOutcome::kNoEstimate:
      return "no estimate";
    case CorrectionOutcome::kWithinDeadband:
      return "within deadband";
    case CorrectionOutcome::kInfeasible:
      return "infeasible step";
    case CorrectionOutcome::kInward:
      return "first corrected step inward";
    case CorrectionOutcome::kZmpOutside:
      return "ZMP outside the support polygon";
  }
  return "unknown";
}

TrajectoryCorrection::TrajectoryCorrection(const TrajectoryCorrectionParams& params)
    : params_(params) {}

void TrajectoryCorrection::reset() {
  t_next_s_ = -1e300;
  window_start_s_ = -1e300;
  decided_at_s_ = -1e300;
  sample_size_ = 0;
  drift_integral_ = {};
  pair_drift_ = {};
  pair_halved_ = false;
}

void TrajectoryCorrection::add_error(double t_s, const Pose2& e) {
  const std::size_t i = (sample_head_ + sample_size_) % kWindow;
  sample_t_[i] = t_s;
  sample_error_[i] = e;
  sample_touchdowns_[i] = touchdowns_;
  if (sample_size_ < kWindow) {
    ++sample_size_;
  } else {
    sample_head_ = (sample_head_ + 1) % kWindow;
  }
}

void TrajectoryCorrection::restart_window(double t_s) {
  window_start_s_ = t_s;
  ++touchdowns_;
}

int TrajectoryCorrection::samples_in_window(double t_s) const {
  const double from = std::max(window_start_s_, t_s - params_.window_max_s);
  int n = 0;
  for (std::size_t k = 0; k < sample_size_; ++k) {
    if (sample_t_[(sample_head_ + k) % kWindow] >= from) ++n;
  }
  return n;
}

bool TrajectoryCorrection::due(double t, bool double_support, double ds_end_s,
                               bool steps_pending) const {
  if (!params_.enabled || !double_support || !steps_pending || t < t_next_s_) return false;
  if (decided_at_s_ >= window_start_s_) return false;  // decided in this double support already
  if (samples_in_window(t) >= params_.target_samples) return true;
  return std::isfinite(ds_end_s) ? t >= ds_end_s - params_.decide_lead_s : true;
}

CorrectionRecord TrajectoryCorrection::decide(double t) const {
  CorrectionRecord r;
  r.t_s = t;
  const double from = params_.pool_s > 0.0 ? t - std::min(params_.pool_s, params_.window_max_s)
                                           : std::max(window_start_s_, t - params_.window_max_s);
  // The drift integral anticipates the drift of a correction period: two steps.
  const Pose2 per_step{0.5 * drift_integral_.x_m, 0.5 * drift_integral_.y_m,
                       0.5 * drift_integral_.yaw_rad};
  // Mean of the errors (robot frame: the lever arm of the world origin does not enter).
  PoseMean mean;
  for (std::size_t k = 0; k < sample_size_; ++k) {
    const std::size_t i = (sample_head_ + k) % kWindow;
    if (sample_t_[i] < from) continue;
    // An estimate from before a touchdown misses the drift of that touchdown: the expected one.
    const double n = static_cast<double>(touchdowns_ - sample_touchdowns_[i]);
    mean.add({sample_error_[i].x_m + n * per_step.x_m, sample_error_[i].y_m + n * per_step.y_m,
              sample_error_[i].yaw_rad + n * per_step.yaw_rad});
  }
  r.samples = mean.n;
  if (r.samples == 0) {
    r.outcome = CorrectionOutcome::kNoEstimate;
    return r;
  }
  r.error = mean.mean();
  r.anticipated = drift_integral_;
  const Pose2 total{r.error.x_m + r.anticipated.x_m, r.error.y_m + r.anticipated.y_m,
                    wrap_angle(r.error.yaw_rad + r.anticipated.yaw_rad)};
  if (std::hypot(total.x_m, total.y_m) < params_.deadband_m &&
      std::abs(total.yaw_rad) < params_.deadband_rad) {
    r.outcome = CorrectionOutcome::kWithinDeadband;
    return r;
  }
  r.applied = bound_error(total, params_.bound, &r.bounded);
  r.outcome = CorrectionOutcome::kApplied;
  return r;
}

CorrectionRecord TrajectoryCorrection::decide_final(double t, double from_s,
                                                    bool after_pair) const {
  CorrectionRecord r;
  r.t_s = t;
  PoseMean mean;
  for (std::size_t k = 0; k < sample_size_; ++k) {
    const std::size_t i = (sample_head_ + k) % kWindow;
    if (sample_t_[i] < from_s || sample_t_[i] > t) continue;
    mean.add(sample_error_[i]);
  }
  r.samples = mean.n;
  if (r.samples == 0) {
    r.outcome = CorrectionOutcome::kNoEstimate;
    return r;
  }
  r.error = mean.mean();
  if (std::hypot(r.error.x_m, r.error.y_m) < params_.final_threshold_m &&
      std::abs(r.error.yaw_rad) < params_.final_threshold_rad) {
    r.outcome = CorrectionOutcome::kWithinDeadband;
    return r;
  }
  // The first pair aims at the error alone: the drift integral was learnt from walking strides
  // and turns, not from steps in place (measured over 16 goals walked with drift: anticipating it
  // overshot, up to 0.025 m left after three pairs). What a pair leaves is then taken for its own
  // drift, anticipated for the next one in full (an integral of gain 1).
  r.anticipated = {};
  if (after_pair && pair_halved_) {
    // Part of that pair's aim was cut to fit the stepping limits: what is left is not its drift.
    r.anticipated = pair_drift_;
  } else if (after_pair) {
    r.anticipated = bound_error({pair_drift_.x_m + r.error.x_m, pair_drift_.y_m + r.error.y_m,
                                 pair_drift_.yaw_rad + r.error.yaw_rad},
                                params_.bound, nullptr);
  }
  // Not the bound per two steps of a walk, which keeps a moving CoM's reshaped reference within
  // reach: a pair from standing is planned afresh, and the caller halves it until both steps are
  // within the stepping limits (with the bound, 1 cm of lateral drift a step ate half of each
  // pair: 0.1 m left after three).
  r.applied = {r.error.x_m + r.anticipated.x_m, r.error.y_m + r.anticipated.y_m,
               wrap_angle(r.error.yaw_rad + r.anticipated.yaw_rad)};
  r.outcome = CorrectionOutcome::kApplied;
  return r;
}

void TrajectoryCorrection::commit_final(const CorrectionRecord& r, double step_period_s) {
  record(r);
  pair_drift_ = r.anticipated;
  pair_halved_ = r.bounded;
  t_next_s_ = r.t_s + 2.0 * step_period_s;
  window_start_s_ = r.t_s;
  decided_at_s_ = r.t_s;
}

void TrajectoryCorrection::record(const CorrectionRecord& r) {
  ++stats_.decisions;
  switch (r.outcome) {
    case CorrectionOutcome::kApplied:
      ++stats_.applied;
      if (r.bounded) ++stats_.bounded;
      if (r.zmp_halvings > 0) ++stats_.zmp_halved;
      break;
    case CorrectionOutcome::kNoEstimate:
      ++stats_.no_estimate;
      break;
    case CorrectionOutcome::kWithinDeadband:
      ++stats_.within_deadband;
      break;
    case CorrectionOutcome::kInfeasible:
      ++stats_.infeasible;
      break;
    case CorrectionOutcome::kInward:
      ++stats_.inward;
      break;
    case CorrectionOutcome::kZmpOutside:
      ++stats_.zmp_outside;
      break;
  }
  log_[(log_head_ + log_size_) % kLog] = r;
  if (log_size_ < kLog) {
    ++log_size_;
  } else {
    log_head_ = (log_head_ + 1) % kLog;
  }
}

const CorrectionRecord& TrajectoryCorrection::log(std::size_t i) const {
  return log_[(log_head_ + i) % kLog];
}

void TrajectoryCorrection::commit(const CorrectionRecord& r, double step_period_s) {
  CorrectionRecord c = r;
  c.outcome = CorrectionOutcome::kApplied;
  record(c);
  decided_at_s_ = r.t_s;
  t_next_s_ = r.t_s + 2.0 * step_period_s;
  // The plan in force now includes the correction: the errors seen so far are reduced by it.
  for (std::size_t k = 0; k < sample_size_; ++k) {
    Pose2& e = sample_error_[(sample_head_ + k) % kWindow];
    e = {e.x_m - r.applied.x_m, e.y_m - r.applied.y_m, wrap_angle(e.yaw_rad - r.applied.yaw_rad)};
  }
  // The drift integral, itself within the bound (it anticipates at most one correction).
  const double g = params_.drift_gain;
  drift_integral_ =
      bound_error({drift_integral_.x_m + g * r.error.x_m, drift_integral_.y_m + g * r.error.y_m,
                   drift_integral_.yaw_rad + g * r.error.yaw_rad},
                  params_.bound, nullptr);
  // The estimates so far describe the robot before the correction.
  window_start_s_ = r.t_s;
  decided_at_s_ = r.t_s;
}

void TrajectoryCorrection::reject(const CorrectionRecord& r) {
  CorrectionRecord c = r;
  c.applied = {};
  c.world_delta = {};
  record(c);
  decided_at_s_ = r.t_s;
}

}  // namespace stride::control
