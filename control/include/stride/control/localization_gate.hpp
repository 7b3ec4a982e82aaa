// Which external pose estimates the trajectory following may use: stale, non-finite and
// badly-stamped ones are rejected, outliers are gated by their covariance against the pose the
// robot is predicted at, and a persistent, self-consistent offset (a real slip) is accepted after
// a bounded time instead of being rejected forever.
//
// Moulard, Lamiraux, Stasse, "Trajectory following for legged robots" (BioRob 2012), Sec. IV-c:
// "The localization system can also fail to provide an estimation or even sometimes provide
// aberrant values"; the paper relies on its correction bound alone to absorb them. Here the bound
// stays (trajectory_correction) and aberrant values are gated before it, with a Mahalanobis test
// (chi-square, 3 degrees of freedom) of the innovation nu = x_pred^-1 . x_hat, in the predicted
// reference body's frame, with S = R^T Sigma R + Sigma_prior: Sigma the estimate's own
// covariance, Sigma_prior how far the robot may have moved from the prediction.
//
// The prediction: the estimate is carried to the reference body through the kinematics of its
// stamp (PoseHistory), then compared with the estimator's reference pose at that stamp mapped by
// the offset between the estimator's world and the localization's world (world_T_estimator): the
// plan's frame at start (identity), then learnt from the accepted estimates (the estimator's
// world drifts when the feet slip; the localization's does not).
//
// Real-time contract: nothing allocates.
#pragma once

#include <array>
#include <cstdint>

#include "stride/control/footstep.hpp"
#include "stride/control/pose_history.hpp"

namespace stride::control {

// A pose estimate of a frame on the robot in the localization's (the true) world, stamped with
// the instant it describes; covariance row-major over (x, y, yaw).
struct LocalizationEstimate {
  double t_s = 0.0;
  Pose2 world_T_frame{};
  std::array<double, 9> covariance{};
};

struct LocalizationGateParams {
  double max_age_s = 0.5;      // older than this at arrival: stale (and beyond the history)
  double max_future_s = 0.01;  // stamped after the newest cycle by at most this: that cycle
  double chi2_gate = 11.34;    // 99 % of chi-square with 3 degrees of freedom
  double prior_m = 0.03;       // Sigma_prior, position (per axis)
  double prior_rad = 0.03;     // Sigma_prior, yaw
  // An offset outside the gate, seen consistently (each estimate within the gate of the others'
  // mean, on the estimates' own covariance) for slip_accept_s and by slip_min_samples estimates,
  // is accepted as a real slip.
  double slip_accept_s = 0.5;
  int slip_min_samples = 4;
  double filter_gain = 0.5;  // the prediction moves this share of an accepted innovation
};

const char* validate(const LocalizationGateParams& params);

enum class LocalizationVerdict : std::uint8_t {
  kAccepted = 0,
  kAcceptedSlip,   // a consistent offset, accepted after slip_accept_s
  kNotFinite,      // NaN or infinite pose, stamp or covariance
  kBadCovariance,  // not symmetric positive definite
  kStale,          // older than max_age_s, outside the history, or from the future
  kOutlier,        // outside the gate
};

const char* to_string(LocalizationVerdict verdict);

inline bool accepted(LocalizationVerdict v) {
  return v == LocalizationVerdict::kAccepted || v == LocalizationVerdict::kAcceptedSlip;
}

struct GateResult {
  LocalizationVerdict verdict = LocalizationVerdict::kStale;
  Pose2 world_T_reference{};      // the estimate carried to the reference body (true world)
  Pose2 estimator_T_reference{};  // the estimator's reference pose at the stamp
  double mahalanobis_sq = 0.0;
};

struct LocalizationGateStats {
  std::uint64_t received = 0;
  std::uint64_t accepted = 0;  // slips included
  std::uint64_t slips_accepted = 0;
  std::uint64_t not_finite = 0;
  std::uint64_t bad_covariance = 0;
  std::uint64_t stale = 0;
  std::uint64_t outliers = 0;
};

class LocalizationGate {
 public:
  explicit LocalizationGate(const LocalizationGateParams& params = {});

  // Forget what was learnt: the estimator's world is the localization's again (a new start).
  void reset();

  // Judges an estimate that arrived at now_s against the history of the robot's own poses.
  GateResult check(const LocalizationEstimate& estimate, double now_s, const PoseHistory& history);

  // The learnt world_T_estimator (identity until estimates were accepted).
  const Pose2& world_T_estimator() const { return world_T_estimator_; }
  const LocalizationGateStats& stats() const { return stats_; }

 private:
  GateResult count(GateResult r);

  LocalizationGateParams params_;
  Pose2 world_T_estimator_{};
  // The slip candidate: a consistent run of estimates outside the gate.
  bool candidate_ = false;
  Pose2 candidate_world_T_estimator_{};
  double candidate_first_s_ = 0.0;
  double candidate_last_s_ = 0.0;
  int candidate_samples_ = 0;
  LocalizationGateStats stats_{};
};

}  // namespace stride::control
