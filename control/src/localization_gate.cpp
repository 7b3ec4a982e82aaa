#include "stride/control/localization_gate.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>

namespace stride::control {
namespace {

bool finite(const Pose2& p) {
  return std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.yaw_rad);
}

// The innovation nu (x, y, yaw) of `measured` seen from `predicted`, and its Mahalanobis distance
// with the measurement covariance (world frame) rotated into the predicted frame plus `extra`.
double mahalanobis_sq(const Pose2& predicted, const Pose2& measured, const Eigen::Matrix3d& cov,
                      const Eigen::Matrix3d& extra) {
  const Pose2 nu = relative(predicted, measured);
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  const double c = std::cos(predicted.yaw_rad), s = std::sin(predicted.yaw_rad);
  R(0, 0) = c;
  R(0, 1) = -s;
  R(1, 0) = s;
  R(1, 1) = c;
  const Eigen::Matrix3d S = R.transpose() * cov * R + extra;
  const Eigen::LLT<Eigen::Matrix3d> llt(S);
  if (llt.info() != Eigen::Success) return INFINITY;
  const Eigen::Vector3d v(nu.x_m, nu.y_m, nu.yaw_rad);
  return v.dot(llt.solve(v));
}

// `from` moved by the share `gain` of the transform to `to` (in from's frame).
Pose2 toward(const Pose2& from, const Pose2& to, double gain) {
  const Pose2 d = relative(from, to);
  return compose(from, {gain * d.x_m, gain * d.y_m, gain * d.yaw_rad});
}

}  // namespace

const char* validate(const LocalizationGateParams& p) {
  if (!(std::isfinite(p.max_age_s) && p.max_age_s > 0.0 && p.max_age_s <= 1.0)) {
    return "localization gate: max_age_s must be in (0, 1] s (the pose history's span)";
  }
  if (!(std::isfinite(p.max_future_s) && p.max_future_s >= 0.0 && p.max_future_s <= 0.1)) {
    return "localization gate: max_future_s must be in [0, 0.1] s";
  }
  if (!(std::isfinite(p.chi2_gate) && p.chi2_gate > 0.0)) {
    return "localization gate: chi2_gate must be > 0";
  }
  if (!(std::isfinite(p.prior_m) && p.prior_m > 0.0 && std::isfinite(p.prior_rad) &&
        p.prior_rad > 0.0)) {
    return "localization gate: prior_m and prior_rad must be > 0";
  }
  if (!(std::isfinite(p.slip_accept_s) && p.slip_accept_s > 0.0 && p.slip_accept_s <= 10.0)) {
    return "localization gate: slip_accept_s must be in (0, 10] s";
  }
  if (p.slip_min_samples < 1) return "localization gate: slip_min_samples must be >= 1";
  if (!(std::isfinite(p.filter_gain) && p.filter_gain > 0.0 && p.filter_gain <= 1.0)) {
    return "localization gate: filter_gain must be in (0, 1]";
  }
  return "";
}

const char* to_string(LocalizationVerdict v) {
  switch (v) {
    case LocalizationVerdict::kAccepted:
      return "accepted";
    case LocalizationVerdict::kAcceptedSlip:
      return "accepted (a consistent offset: slip)";
    case LocalizationVerdict::kNotFinite:
      return "localization: pose, stamp or covariance not finite";
    case LocalizationVerdict::kBadCovariance:
      return "localization: covariance not symmetric positive definite";
    case LocalizationVerdict::kStale:
      return "localization: stale (older than max_age_s, outside the pose history, or future)";
    case LocalizationVerdict::kOutlier:
      return "localization: outlier (outside the covariance gate)";
  }
  return "unknown";
}

LocalizationGate::LocalizationGate(const LocalizationGateParams& params) : params_(params) {}

void LocalizationGate::reset() {
  world_T_estimator_ = {};
  candidate_ = false;
  candidate_samples_ = 0;
}

GateResult LocalizationGate::count(GateResult r) {
  switch (r.verdict) {
    case LocalizationVerdict::kAccepted:
      ++stats_.accepted;
      break;
    case LocalizationVerdict::kAcceptedSlip:
      ++stats_.accepted;
      ++stats_.slips_accepted;
      break;
    case LocalizationVerdict::kNotFinite:
      ++stats_.not_finite;
      break;
    case LocalizationVerdict::kBadCovariance:
      ++stats_.bad_covariance;
      break;
    case LocalizationVerdict::kStale:
      ++stats_.stale;
      break;
    case LocalizationVerdict::kOutlier:
      ++stats_.outliers;
      break;
  }
  return r;
}

GateResult LocalizationGate::check(const LocalizationEstimate& e, double now_s,
                                   const PoseHistory& history) {
  ++stats_.received;
  GateResult r;
  bool cov_finite = true;
  for (const double c : e.covariance) cov_finite = cov_finite && std::isfinite(c);
  if (!std::isfinite(e.t_s) || !finite(e.world_T_frame) || !cov_finite) {
    r.verdict = LocalizationVerdict::kNotFinite;
    return count(r);
  }
  Eigen::Matrix3d cov;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) cov(i, j) = e.covariance[static_cast<std::size_t>(3 * i + j)];
  }
  if ((cov - cov.transpose()).cwiseAbs().maxCoeff() > 1e-9 * (1.0 + cov.cwiseAbs().maxCoeff()) ||
      Eigen::LLT<Eigen::Matrix3d>(cov).info() != Eigen::Success) {
    r.verdict = LocalizationVerdict::kBadCovariance;
    return count(r);
  }
  if (now_s - e.t_s > params_.max_age_s || history.size() == 0) {
    r.verdict = LocalizationVerdict::kStale;
    return count(r);
  }
  double t = e.t_s;
  if (t > history.newest_s() && t <= history.newest_s() + params_.max_future_s) {
    t = history.newest_s();
  }
  const std::optional<PoseSample> at = history.at(t);
  if (!at) {
    r.verdict = LocalizationVerdict::kStale;
    return count(r);
  }
  // The estimate carried to the reference body by the kinematics of its stamp.
  r.world_T_reference =
      compose(e.world_T_frame, relative(at->world_T_frame, at->world_T_reference));
  r.estimator_T_reference = at->world_T_reference;
  const Pose2 measured_offset = compose(r.world_T_reference, inverse(at->world_T_reference));

  const Eigen::Matrix3d prior =
      Eigen::Vector3d(params_.prior_m * params_.prior_m, params_.prior_m * params_.prior_m,
                      params_.prior_rad * params_.prior_rad)
          .asDiagonal();
  const Pose2 predicted = compose(world_T_estimator_, at->world_T_reference);
  r.mahalanobis_sq = mahalanobis_sq(predicted, r.world_T_reference, cov, prior);
  if (r.mahalanobis_sq <= params_.chi2_gate) {
    world_T_estimator_ = toward(world_T_estimator_, measured_offset, params_.filter_gain);
    candidate_ = false;
    r.verdict = LocalizationVerdict::kAccepted;
    return count(r);
  }

  // Outside the gate: an outlier, or the first sight of a real slip. A run of estimates that
  // agree with each other (on twice their own covariance: two noisy samples) is a slip.
  const bool expired = candidate_ && t - candidate_last_s_ > 2.0 * params_.slip_accept_s;
  bool consistent = false;
  if (candidate_ && !expired) {
    const Pose2 candidate_pose = compose(candidate_world_T_estimator_, at->world_T_reference);
    consistent = mahalanobis_sq(candidate_pose, r.world_T_reference, 2.0 * cov,
                                Eigen::Matrix3d::Identity() * 1e-12) <= params_.chi2_gate;
  }
  if (consistent) {
    ++candidate_samples_;
    candidate_last_s_ = t;
    // Running mean of the run's offsets.
    candidate_world_T_estimator_ = toward(candidate_world_T_estimator_, measured_offset,
                                          1.0 / static_cast<double>(candidate_samples_));
    if (candidate_samples_ >= params_.slip_min_samples &&
        t - candidate_first_s_ >= params_.slip_accept_s) {
      world_T_estimator_ = candidate_world_T_estimator_;
      candidate_ = false;
      r.verdict = LocalizationVerdict::kAcceptedSlip;
      return count(r);
    }
  } else if (!candidate_ || expired || candidate_samples_ <= 1) {
    // A lone candidate that the next estimate disagrees with was an outlier itself: start over.
    candidate_ = true;
    candidate_world_T_estimator_ = measured_offset;
    candidate_first_s_ = candidate_last_s_ = t;
    candidate_samples_ = 1;
  }
  r.verdict = LocalizationVerdict::kOutlier;
  return count(r);
}

}  // namespace stride::control
