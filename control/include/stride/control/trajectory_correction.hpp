// Closed-loop trajectory following: when to correct the walk from the localization, by how much,
// whether the corrected steps may be taken, and the smooth profile with which the corrected feet
// are reached.
//
// Moulard, Lamiraux, Stasse, "Trajectory following for legged robots" (BioRob 2012):
// - Algorithm 1: a correction starts only in double support, and only when none is running:
//   t >= t_next, t_next = t + 2 T_step once one has started.
// - Sec. IV-c: dx = x_planned . x_hat^-1, the planned reference body seen from the estimated one.
// - Sec. IV-f: the error is bounded per two steps (forward +-0.05 m, lateral +-0.04 m, yaw
//   +-0.1 rad), which also filters localization noise; the first corrected foot must move
//   outward (y of original^-1 . corrected positive for a left foot, negative for a right one),
//   else the correction is dropped and computed again at the next double support.
// - Sec. IV-d: every step not yet played moves, s <- dx . s.
// - Eq. 7: the cubic Delta(t) with Delta(t1) = 0, Delta'(t1) = Delta'(t2) = 0, Delta(t2) = dx.
// Ortiz et al. (paper 001): error estimation at about 10 Hz from a 16 Hz localization; here the
// error is the mean of the accepted estimates since the last touchdown (a slip moves the robot at
// a touchdown, so older estimates describe a robot that is no longer there), or, with pool_s,
// over a longer window with each older estimate carried across the touchdowns since its stamp by
// the learnt per-step drift.
//
// The bound is applied in the frame of the estimated reference body (forward, lateral, yaw of
// the robot), not the world's: a yaw correction turns the rest of the walk about the robot.
//
// Beyond the paper (a proportional correction): a systematic drift (HRP-2's ~1 cm per step, paper
// 001) leaves each correction a period late, and the drift of the steps after the last one is
// never corrected. With drift_gain > 0 the measured errors are also integrated (in the robot's
// frame, where a systematic slip is constant) and the integral added to the error before the
// bound: the correction then also anticipates the drift of the two steps it is spread over (a PI
// loop closed once per two steps). drift_gain = 0 is the paper's.
//
// Beyond the paper: the final correction. A correction every two steps leaves the drift of the
// last one or two steps uncorrected, and each correction carries the noise of the few estimates
// of its double support. With final_max_corrections > 0, once the plan is done and the robot
// stands, the error is pooled over final_pool_s of standing estimates (after final_settle_s) and,
// when it exceeds final_threshold_m / final_threshold_rad, corrected by two steps in place (each
// foot to dx . foot, the outward one first) aimed at the error, halved until both steps are within
// the stepping limits (not the bound per two steps: that one keeps a walking CoM's reshaped
// reference within reach, and the pair is planned from standing); repeated at most
// final_max_corrections times, each pair after the first also aimed at the drift the one before
// it left (the walking drift integral is not used: it describes strides, not steps in place).
//
// Real-time contract: fixed capacity, nothing allocates.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "stride/control/footstep.hpp"

namespace stride::control {

struct CorrectionBound {
  double forward_m = 0.05;
  double lateral_m = 0.04;
  double yaw_rad = 0.1;
};

struct TrajectoryCorrectionParams {
  bool enabled = true;
  CorrectionBound bound{};
  // Decide as soon as this many accepted estimates describe the robot since the last touchdown,
  // else decide_lead_s before the double support ends with what there is (none: no correction).
  int target_samples = 4;
  double decide_lead_s = 0.03;
  double window_max_s = 1.0;  // estimates older than this are never used
  // The first corrected step may move inward by at most this and still count as outward
  // (numerical zero: a correction without a lateral part is not a collision risk).
  double outward_tolerance_m = 1e-6;
  // Errors below these (all three) need no correction: the walk goes on as planned.
  double deadband_m = 0.002;
  double deadband_rad = 0.002;
  // The ZMP of the corrected reference must stay this far inside the support polygon.
  double zmp_margin_m = 0.0;
  // The CoM reshaping: true, Eq. 6 / 7 literally (the cubic added to the original CoM reference
  // during the ZMP shift onto the corrected swing foot, com_correction.hpp); false, the DCM
  // replanned over the corrected footholds at once (its own CoM response).
  bool com_cubic = true;
  // The cubic ends when that double support does (the other foot's liftoff) and lasts at least
  // this long, reaching back into the swing: its ZMP offset at the ends is 6 dx / (omega T)^2,
  // 8.5 dx over a 0.2 s double support, 0.9 dx over 0.6 s.
  double com_min_window_s = 0.6;
  // A correction whose reference ZMP would leave the support polygon, or that moves a step out of
  // the stepping limits, is halved up to this many times (each checked again) before it is
  // rejected (0: rejected at once).
  int zmp_halvings = 2;
  // Share of each applied correction's measured error added to the drift integral (0: off).
  double drift_gain = 0.0;
  // > 0: the error is the mean over the estimates of the last pool_s, across touchdowns, each
  // carried to now by the drift integral's per-step drift for every touchdown since its stamp
  // and by the corrections applied since (a 16 Hz localization gives two or three estimates per
  // 0.2 s double support; their noise would go straight into the feet). 0: the estimates since
  // the last touchdown only.
  double pool_s = 0.0;
  // The final correction standing after the plan (0: off, the paper's). Below the thresholds a
  // pair would add more (its own drift) than it removes.
  int final_max_corrections = 3;
  double final_settle_s = 0.5;  // after standing, before the estimates are pooled
  double final_pool_s = 1.0;    // standing estimates averaged for the decision
  double final_threshold_m = 0.008;
  double final_threshold_rad = 0.01;
};

const char* validate(const TrajectoryCorrectionParams& params);

// ---- the pieces, each a pure function ----

// The error bounded component-wise in the robot's frame; *bounded says whether it was cut.
Pose2 bound_error(const Pose2& robot_error, const CorrectionBound& bound, bool* bounded);

// Eq. 7 normalised: s(t) = 3 u^2 - 2 u^3, u = (t - t1) / (t2 - t1) clamped to [0, 1]: s(t1) = 0,
// s(t2) = 1, zero rate at both ends. Delta(t) = s(t) dx.
double correction_profile(double t_s, double t1_s, double t2_s);
double correction_profile_rate(double t_s, double t1_s, double t2_s);  // 1/s

// The paper's feasibility rule for the first corrected step of `side`.
bool moves_outward(Side side, const Pose2& original, const Pose2& corrected, double tolerance_m);

// The world transform that moves a robot at world_T_robot by robot_error (in its own frame):
// dx = x . e . x^-1, so that dx . x = x . e.
Pose2 world_correction(const Pose2& world_T_robot, const Pose2& robot_error);

// ---- Algorithm 1 and the error estimation window ----

enum class CorrectionOutcome : std::uint8_t {
  kApplied = 0,
  kNoEstimate,      // no accepted estimate since the last touchdown: no correction, never a guess
  kWithinDeadband,  // nothing to correct
  kInfeasible,      // the stepping limits reject a corrected step
  kInward,          // the paper's rule: the first corrected step would move inward
  kZmpOutside,      // the replanned reference's ZMP would leave the support polygon
};

const char* to_string(CorrectionOutcome outcome);

// One decision, for telemetry and the report.
struct CorrectionRecord {
  double t_s = 0.0;
  CorrectionOutcome outcome = CorrectionOutcome::kNoEstimate;
  Pose2 error{};         // mean error, robot frame (x_hat^-1 . x_planned)
  Pose2 anticipated{};   // the drift integral added to it (robot frame)
  Pose2 applied{};       // the sum as applied (robot frame): bounded, or halved to fit the
                         // support and the stepping limits; zero unless applied
  bool bounded = false;  // cut by the bound or halved by the caller
  int samples = 0;
  Pose2 world_delta{};  // dx in the controller's world (s <- dx . s); identity unless applied
  std::uint8_t step_rejection = 0;  // StepRejection of an infeasible step
  std::uint8_t zmp_halvings = 0;    // times the applied correction was halved (ZMP, limits)
};

struct CorrectionStats {
  std::uint64_t decisions = 0;
  std::uint64_t applied = 0;
  std::uint64_t bounded = 0;     // applied cut: by the bound, or halved by the caller
  std::uint64_t zmp_halved = 0;  // applied halved (once or more) to keep the ZMP supported
  std::uint64_t no_estimate = 0;
  std::uint64_t within_deadband = 0;
  std::uint64_t infeasible = 0;
  std::uint64_t inward = 0;
  std::uint64_t zmp_outside = 0;
};

class TrajectoryCorrection {
 public:
  static constexpr std::size_t kWindow = 64;  // estimates in the error window
  static constexpr std::size_t kLog = 16;     // last decisions kept

  explicit TrajectoryCorrection(const TrajectoryCorrectionParams& params = {});

  const TrajectoryCorrectionParams& params() const { return params_; }
  void reset();

  // An accepted estimate: its stamp and the error it sees (robot frame).
  void add_error(double t_s, const Pose2& robot_error);
  // A touchdown: estimates stamped before t_s describe the robot before it (with pool_s = 0
  // they no longer count).
  void restart_window(double t_s);

  // Algorithm 1's condition and the decision time within the double support (ends at
  // ds_end_s). True: decide now (call decide()).
  bool due(double t_s, bool double_support, double ds_end_s, bool steps_pending) const;

  // The mean error over the window, bounded; outcome kApplied when there is something to apply
  // (the caller then checks feasibility and calls commit() or reject()).
  CorrectionRecord decide(double t_s) const;
  // The final decision standing: the mean error of the estimates stamped in [from_s, t_s] (no
  // touchdown in between), not bounded; kWithinDeadband below final_threshold_m and
  // final_threshold_rad. after_pair (standing after a corrective pair): what is left is taken for
  // that pair's drift and anticipated for the next, added to the last anticipation in full (an
  // integral of gain 1, within the bound per two steps); after a pair the caller had to halve
  // (commit_final with bounded set), the last anticipation is kept as it was.
  CorrectionRecord decide_final(double t_s, double from_s, bool after_pair) const;
  // A final correction was applied: its anticipation is the next pair's starting point.
  void commit_final(const CorrectionRecord& record, double step_period_s);
  // The correction was applied: t_next = t + 2 T_step.
  void commit(const CorrectionRecord& record, double step_period_s);
  // Not applied (any other outcome): retried at the next double support.
  void reject(const CorrectionRecord& record);

  double next_correction_s() const { return t_next_s_; }
  const Pose2& drift_integral() const { return drift_integral_; }
  const CorrectionStats& stats() const { return stats_; }
  // The last decisions, newest last.
  std::size_t log_size() const { return log_size_; }
  const CorrectionRecord& log(std::size_t i) const;  // i = 0: oldest kept
  const CorrectionRecord* last() const { return log_size_ > 0 ? &log(log_size_ - 1) : nullptr; }

 private:
  void record(const CorrectionRecord& r);
  int samples_in_window(double t_s) const;

  TrajectoryCorrectionParams params_;
  double t_next_s_ = -1e300;
  double window_start_s_ = -1e300;
  double decided_at_s_ = -1e300;  // one decision per double support
  Pose2 drift_integral_{};        // robot frame, per correction period
  Pose2 pair_drift_{};            // a final corrective pair's anticipated drift, robot frame
  bool pair_halved_ = false;      // ... and its aim was cut to the stepping limits
  std::array<double, kWindow> sample_t_{};
  std::array<Pose2, kWindow> sample_error_{};
  std::array<std::uint64_t, kWindow> sample_touchdowns_{};
  std::uint64_t touchdowns_ = 0;
  std::size_t sample_head_ = 0, sample_size_ = 0;
  std::array<CorrectionRecord, kLog> log_{};
  std::size_t log_head_ = 0, log_size_ = 0;
  CorrectionStats stats_{};
};

}  // namespace stride::control
