#include "stride/control/walking_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace stride::control {
namespace {

bool finite_positive(double x) { return std::isfinite(x) && x > 0.0; }

bool gains_ok(const LegGains& g) {
  for (int k = 0; k < 6; ++k) {
    if (!(std::isfinite(g.kp_Nm_per_rad[k]) && g.kp_Nm_per_rad[k] >= 0.0)) return false;
    if (!(std::isfinite(g.kd_Nm_s_per_rad[k]) && g.kd_Nm_s_per_rad[k] >= 0.0)) return false;
  }
  return true;
}

// Copies the values several modules must agree on into their parameter structs.
WalkingControllerParams consistent(WalkingControllerParams p, const RobotModel& model) {
  p.planner.com_height_m = p.com_height_m;
  p.planner.gravity_mps2 = model.gravity().norm();
  p.planner.default_timing = p.gait.default_timing;
  p.estimator.com_height_m = p.com_height_m;
  p.fsm.initial_transfer_s = p.planner.initial_transfer_s;
  p.fsm.final_transfer_s = p.planner.final_transfer_s;
  // The FSM's heel-strike starts where the swing trajectory's constant-velocity lowering does.
  p.fsm.heel_strike_nominal_s = p.swing.lowering_height_m > 0.0 && p.swing.lowering_speed_mps > 0.0
                                    ? p.swing.lowering_height_m / p.swing.lowering_speed_mps
                                    : 0.0;
  p.stabilizer.mass_kg = model.total_mass();
  p.stabilizer.gravity_mps2 = model.gravity().norm();
  p.stabilizer.foot_length_m = p.limits.foot_length_m;
  p.stabilizer.foot_width_m = p.limits.foot_width_m;
  return p;
}

Eigen::Isometry3d pose3(const Eigen::Vector3d& p, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = p;
  return T;
}

Pose2 pose2_of(const Eigen::Isometry3d& T) {
  return {T.translation().x(), T.translation().y(), heading_of(T.linear())};
}

double min_jerk(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
}

// d/dx of min_jerk.
double min_jerk_rate(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return 30.0 * x * x * (1.0 - x) * (1.0 - x);
}

// The toe line: the sole's front edge, half a foot length ahead of the sole centre.
Eigen::Vector3d toe_point(const Eigen::Vector3d& p, double yaw, double half_length_m) {
  return p + Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                 Eigen::Vector3d(half_length_m, 0.0, 0.0);
}

// The flat sole pose (p, yaw) pitched by `pitch` (heel up) about its toe line, which stays put.
Eigen::Isometry3d on_toe(const Eigen::Vector3d& p, double yaw, double pitch, double half_length_m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()))
                   .toRotationMatrix();
  T.translation() =
      toe_point(p, yaw, half_length_m) + T.linear() * Eigen::Vector3d(-half_length_m, 0.0, 0.0);
  return T;
}

}  // namespace

const char* validate(const WalkingControllerParams& p) {
  if (!(std::isfinite(p.com_height_m) && p.com_height_m > 0.1 && p.com_height_m < 2.0)) {
    return "com_height_m must be in (0.1, 2.0) m";
  }
  if (!finite_positive(p.standing_recentre_s)) return "standing_recentre_s must be > 0";
  if (!finite_positive(p.gain_blend_s)) return "gain_blend_s must be > 0";
  if (!finite_positive(p.touchdown_blend_s)) return "touchdown_blend_s must be > 0";
  if (!(std::isfinite(p.joint_limit_margin_rad) && p.joint_limit_margin_rad >= 0.0)) {
    return "joint_limit_margin_rad must be >= 0";
  }
  if (!gains_ok(p.stance_gains)) return "stance gains must be finite and >= 0";
  if (!(std::isfinite(p.toe_off.limit_margin_rad) && p.toe_off.limit_margin_rad >= 0.0 &&
        p.toe_off.limit_margin_rad < 0.5)) {
    return "toe_off.limit_margin_rad must be in [0, 0.5) rad";
  }
  if (!(std::isfinite(p.toe_off.max_pitch_rad) && p.toe_off.max_pitch_rad > 0.0 &&
        p.toe_off.max_pitch_rad <= 1.0)) {
    return "toe_off.max_pitch_rad must be in (0, 1] rad";
  }
  if (!finite_positive(p.toe_off.release_s)) return "toe_off.release_s must be > 0";
  if (!gains_ok(p.swing_gains)) return "swing gains must be finite and >= 0";
  if (const char* e = validate(p.step_adjustment); e[0] != '\0') return e;
  if (const char* e = validate(p.limits); e[0] != '\0') return e;
  if (const char* e = validate(p.localization); e[0] != '\0') return e;
  if (const char* e = validate(p.correction); e[0] != '\0') return e;
  if (const char* e = validate(p.attitude_compliance); e[0] != '\0') return e;
  if (const char* e = validate(p.disturbance); e[0] != '\0') return e;
  if (const char* e = validate(p.stepping_strategy); e[0] != '\0') return e;
  if (!finite_positive(p.gait.default_timing.single_support_s) ||
      !(p.gait.default_timing.double_support_s >= 0.0)) {
    return "gait timing must be positive";
  }
  if (!finite_positive(p.planner.initial_transfer_s) ||
      !finite_positive(p.planner.final_transfer_s)) {
    return "planner transfers must be > 0";
  }
  if (!(p.stabilizer.kp_per_s >= 0.0) || !(p.stabilizer.ki_per_s2 >= 0.0)) {
    return "stabilizer gains must be >= 0";
  }
  if (!finite_positive(p.swing.lowering_speed_mps) || !(p.swing.step_height_m >= 0.0)) {
    return "swing step height must be >= 0 and lowering speed > 0";
  }
  if (p.swing.lowering_height_m / p.swing.lowering_speed_mps >=
      0.5 * p.gait.default_timing.single_support_s) {
    return "swing lowering must take less than half of the single support";
  }
  if (!finite_positive(p.fall.max_tilt_rad) || !finite_positive(p.fall.max_dcm_distance_m)) {
    return "fall thresholds must be > 0";
  }
  if (!(p.estimator.contact.contact_on_N > p.estimator.contact.contact_off_N)) {
    return "contact_on_N must be > contact_off_N";
  }
  return "";
}

WalkingController::WalkingController(const RobotModel& model, const WalkingControllerParams& params)
    : params_(consistent(params, model)),
      n_(model.num_joints()),
      mass_kg_(model.total_mass()),
      gravity_mps2_(model.gravity().norm()),
      estimator_(model, params_.estimator),
      fall_(params_.fall),
      queue_(SteppingLimits(params_.limits), params_.gait, StanceFeet{}),
      planner_(params_.planner),
      stabilizer_(params_.stabilizer),
      admittance_(params_.admittance),
      swing_(params_.swing),
      fsm_(params_.fsm),
      whole_body_(model, params_.whole_body),
      gate_(params_.localization),
      correction_(params_.correction),
      balance_(params_.disturbance) {
  if (const char* e = validate(params_); e[0] != '\0') {
    throw std::invalid_argument(std::string("WalkingController: ") + e);
  }
  localization_frame_ = estimator_.model().require_frame(params_.localization_frame);
  for (int i = 0; i < 2; ++i) {
    sole_frame_[i] = estimator_.model().require_frame(params_.estimator.frames.sole[i]);
  }
  JointTargets& j = out_.joints;
  j.q_rad.setZero(n_);
  j.dq_radps.setZero(n_);
  j.tau_ff_Nm.setZero(n_);
  j.kp_Nm_per_rad.setZero(n_);
  j.kd_Nm_s_per_rad.setZero(n_);
}

bool WalkingController::swinging(Side s) const {
  const WalkingState st = fsm_.state();
  return (st == WalkingState::kSingleSupport || st == WalkingState::kHeelStrike) &&
         swing_side_ == s;
}

StanceFeet WalkingController::current_feet() const {
  StanceFeet feet;
  const EstimatedState& e = estimator_.state();
  for (int i = 0; i < 2; ++i) {
    const Side s = static_cast<Side>(i);
    if (e.feet[i].anchored && !swinging(s)) {
      feet.of(s) = e.feet[i].anchor;
    } else {
      feet.of(s) = {last_sole_p_[i].x(), last_sole_p_[i].y(), last_sole_yaw_[i]};
    }
  }
  return feet;
}

Pose2 WalkingController::mid_T_base() const {
  // Standing, the CoM is over the feet centre: the pelvis is the CoM minus its offset.
  const Eigen::Vector3d& c = whole_body_.pelvis_p_com();
  return {-c.x(), -c.y(), 0.0};
}

Pose2 WalkingController::predicted_final_base() const {
  return compose(midpoint(queue_.final_feet()), mid_T_base());
}

WalkingStats WalkingController::stats() const {
  WalkingStats s = stats_;
  s.fsm_transitions = stats_.fsm_transitions + fsm_.transition_count();
  s.dcm_error_rms_m =
      s.dcm_samples > 0 ? std::sqrt(dcm_sq_sum_ / static_cast<double>(s.dcm_samples)) : 0.0;
  s.corrections = correction_.stats().applied;
  return s;
}

void WalkingController::initialise(double t_s) {
  const EstimatedState& e = estimator_.state();
  for (int i = 0; i < 2; ++i) {
    last_sole_p_[i] = e.feet[i].world_T_sole.translation();
    last_sole_yaw_[i] = pose2_of(e.feet[i].world_T_sole).yaw_rad;
    td_time_s_[i] = -1e9;
    swing_weight_[i] = 0.0;
    landing_[i] = false;
  }
  queue_.clear();
  queue_.set_start(current_feet());
  // Standing reference: from where the CoM is (at rest) to the feet centre.
  DcmPlanStart s;
  s.t_s = t_s;
  s.phase = PlanPhase::kStanding;
  s.remaining_s = params_.standing_recentre_s;
  s.xi_m = e.com_m.head<2>();
  s.com_m = e.com_m.head<2>();
  s.feet = queue_.start();
  planner_.plan(s, {});
  com_cmd_ = e.com_m.head<2>();
  com_cmd_vel_.setZero();
  init_t_s_ = t_s;
  init_com_height_m_ = e.com_m.z() - 0.5 * (e.feet[0].world_T_sole.translation().z() +
                                            e.feet[1].world_T_sole.translation().z());
  stabilizer_.reset();
  admittance_.reset();
  whole_body_.reset();
  // A new start: the estimator's world is the plan's again.
  history_.clear();
  gate_.reset();
  correction_.reset();
  estimator_T_plan_ = {};
  pending_offset_ = {};
  swing_offset_ = {};
  com_shift_ = {};
  com_shift_cancel_ = false;
  attitude_integral_.setZero();
  attitude_filtered_ = pitch_roll_of(e.world_T_pelvis.linear());
  balance_.reset();
  recovering_ = false;
  sway_active_ = false;
  toe_off_ = false;
  toe_release_s_ = 0.0;
  stop_requested_ = false;
  replan_requested_ = false;
  last_t_s_ = t_s;
  initialised_ = true;
}

DcmReference WalkingController::reference_at(double t_s) const {
  DcmReference r = planner_.at(t_s);
  // A commanded sway (standing only; zero outside its window).
  if (sway_active_) {
    r = offset_reference(r, sway_offset(sway_, t_s, sway_axis_, planner_.omega()),
                         Eigen::Vector2d::Zero());
  }
  if (!com_shift_running(t_s)) return r;
  return offset_reference(
      r,
      com_correction(t_s, com_shift_.t1_s, com_shift_.t2_s, com_shift_.delta_m, planner_.omega()),
      com_shift_.delta_m);
}

void WalkingController::replan(double t_s, const WalkingFsmOutput& fo, bool from_estimate,
                               const DcmReference* from) {
  DcmPlanStart s;
  s.t_s = t_s;
  // Where the reference starts, then in the coordinates of the plan.
  const DcmReference r = from ? *from : reference_at(t_s);
  sway_active_ = false;  // the new plan starts from the swayed reference: the sway ends there
  s.xi_m = from_estimate ? estimator_.state().dcm_m : r.xi_m;
  s.com_m = from_estimate ? Eigen::Vector2d(estimator_.state().com_m.head<2>()) : r.com_m;
  s.feet = queue_.start();
  if (com_shift_cancel_) {
    com_shift_ = {};  // the plan starts where the reference is: seamless
    com_shift_cancel_ = false;
  }
  if (com_shift_running(t_s)) {
    const ComCorrection c =
        com_correction(t_s, com_shift_.t1_s, com_shift_.t2_s, com_shift_.delta_m, planner_.omega());
    s.xi_m += com_shift_.delta_m - c.xi_m;
    s.com_m += com_shift_.delta_m - c.com_m;
    for (const Side side : {Side::kLeft, Side::kRight}) {
      if (com_shift_.uncorrected[static_cast<int>(side)]) {
        s.feet.of(side) = compose(com_shift_.dx, s.feet.of(side));
      }
    }
  }
  switch (fo.state) {
    case WalkingState::kStanding:
      s.phase = PlanPhase::kStanding;
      s.remaining_s = -1.0;
      break;
    case WalkingState::kDoubleSupport:
    case WalkingState::kToeOff:
    case WalkingState::kStopping:
      s.phase = fo.first_step ? PlanPhase::kStanding : PlanPhase::kDoubleSupport;
      s.remaining_s = std::isfinite(fo.phase_end_s) ? std::max(fo.phase_end_s - t_s, 0.0) : -1.0;
      if (queue_.empty() && fo.state != WalkingState::kStopping) s.remaining_s = -1.0;
      break;
    case WalkingState::kSingleSupport:
    case WalkingState::kHeelStrike:
      s.phase = PlanPhase::kSingleSupport;
      s.remaining_s = std::max(swing_t0_s_ + swing_.duration_s() - t_s, 0.0);
      break;
    case WalkingState::kFault:
      return;
  }
  ++stats_.replans;
  if (planner_.plan(s, queue_.steps()) != PlanStatus::kOk) ++stats_.replan_failures;
}

void WalkingController::start_swing(double t_s) {
  const Footstep& front = queue_.front();
  swing_side_ = front.side;
  const int i = static_cast<int>(front.side);
  const int stance = 1 - i;
  const EstimatedState& e = estimator_.state();
  const StanceFeet feet = current_feet();
  const double liftoff_z = e.feet[i].anchored ? e.feet[i].anchor_z_m : last_sole_p_[i].z();
  const double ground_z =
      e.feet[stance].anchored ? e.feet[stance].anchor_z_m : last_sole_p_[stance].z();
  // A corrected step: the swing is planned to the original target and the correction added
  // along Eq. 7's cubic (see the foot targets in step()).
  swing_offset_ = pending_offset_[0];
  const Pose2 original{front.world_T_sole.x_m - swing_offset_.x_m,
                       front.world_T_sole.y_m - swing_offset_.y_m,
                       wrap_angle(front.world_T_sole.yaw_rad - swing_offset_.yaw_rad)};
  swing_.reset(feet.of(front.side), liftoff_z, original, ground_z,
               queue_.timing(0).single_support_s);
  swing_t0_s_ = t_s;
  nominal_swing_ = front;
  swing_adjusted_ = false;
  swing_refused_ = false;
}

Pose2 WalkingController::stance_target(int i, double t_s, double* z_m) const {
  const FootEstimate& f = estimator_.state().feet[i];
  if (!f.anchored) {
    *z_m = last_sole_p_[i].z();
    return {last_sole_p_[i].x(), last_sole_p_[i].y(), last_sole_yaw_[i]};
  }
  Pose2 p = f.anchor;
  double z = f.anchor_z_m;
  const double x = (t_s - td_time_s_[i]) / params_.touchdown_blend_s;
  if (x < 1.0) {
    const double k = 1.0 - min_jerk(x);
    p.x_m += k * td_offset_p_[i].x();
    p.y_m += k * td_offset_p_[i].y();
    z += k * td_offset_p_[i].z();
    p.yaw_rad = wrap_angle(p.yaw_rad + k * td_offset_yaw_[i]);
  }
  *z_m = z;
  return p;
}

Eigen::Isometry3d WalkingController::predicted_pelvis(double t_s) const {
  // Both feet carry the robot at the end of the double support: the CoM is at the walking height
  // above their mean, over the planned CoM; the pelvis is placed from it as the whole-body
  // reference would (its last CoM offset), with the last commanded orientation.
  std::array<double, 2> z{};
  for (int k = 0; k < 2; ++k) stance_target(k, t_s, &z[k]);
  const Eigen::Vector2d c = reference_at(t_s).com_m;
  const Eigen::Matrix3d& R = target_.world_R_pelvis;
  Eigen::Isometry3d world_T_pelvis = Eigen::Isometry3d::Identity();
  world_T_pelvis.linear() = R;
  world_T_pelvis.translation() =
      Eigen::Vector3d(c.x(), c.y(), 0.5 * (z[0] + z[1]) + params_.com_height_m) -
      R * whole_body_.pelvis_p_com();
  return world_T_pelvis;
}

bool WalkingController::leg_at_limit(Side side, const Eigen::Isometry3d& world_T_pelvis, double t_s,
                                     double pitch_rad) const {
  const int i = static_cast<int>(side);
  double z = 0.0;
  const Pose2 flat = stance_target(i, t_s, &z);
  const Eigen::Isometry3d world_T_sole =
      on_toe(Eigen::Vector3d(flat.x_m, flat.y_m, z), flat.yaw_rad, pitch_rad,
             0.5 * params_.limits.foot_length_m);
  const LegIk& leg = whole_body_.leg(side);
  LegIk::LegJoints q;
  const IkStatus st = leg.solve(world_T_pelvis.inverse() * world_T_sole, q);
  if (st == IkStatus::kInvalidTarget || reach_clamped(st)) return true;
  // The IK clamps into the limits, so a joint that would pass one sits on it: within the margin.
  // Only the limits a lifted heel moves away from: the straight knee and the ankle's
  // dorsiflexion, both the lower limits (the knee bends positive; a foot behind the hip is
  // dorsiflexed negative).
  const double m = params_.toe_off.limit_margin_rad;
  for (const int k : {3, 4}) {  // knee, ankle pitch
    if (q[k] < leg.lower_rad()[k] + m) return true;
  }
  return false;
}

double WalkingController::toe_off_pitch(Side side, const Eigen::Isometry3d& world_T_pelvis,
                                        double t_s) const {
  double lo = 0.0, hi = params_.toe_off.max_pitch_rad;
  if (!leg_at_limit(side, world_T_pelvis, t_s, 0.0)) return 0.0;
  if (leg_at_limit(side, world_T_pelvis, t_s, hi)) return hi;
  // Bisection to ~1e-4 rad: the heel lifts no more than the limits need.
  for (int k = 0; k < 12; ++k) {
    const double mid = 0.5 * (lo + hi);
    (leg_at_limit(side, world_T_pelvis, t_s, mid) ? lo : hi) = mid;
  }
  return hi;
}

double WalkingController::toe_pitch(int i, double t_s, double* rate_radps) const {
  *rate_radps = 0.0;
  if (i != toe_foot_) return 0.0;
  if (toe_off_) {
    const double T = std::max(toe_t1_s_ - toe_t0_s_, 1e-3);
    const double x = (t_s - toe_t0_s_) / T;
    const double ramp = toe_pitch_end_rad_ * min_jerk(x);
    if (toe_pitch_floor_rad_ > ramp) return toe_pitch_floor_rad_;
    if (x < 1.0) *rate_radps = toe_pitch_end_rad_ * min_jerk_rate(x) / T;
    return ramp;
  }
  if (toe_release_s_ > 0.0 && t_s < toe_release_t0_s_ + toe_release_s_) {
    const double x = (t_s - toe_release_t0_s_) / toe_release_s_;
    *rate_radps = -toe_release_pitch_rad_ * min_jerk_rate(x) / toe_release_s_;
    return toe_release_pitch_rad_ * (1.0 - min_jerk(x));
  }
  return 0.0;
}

QueueResult WalkingController::accept(const QueueResult& r) {
  if (!r.ok()) return r;
  planned_final_base_ = predicted_final_base();
  // A new plan: its steps are taken as given; corrections start again from it.
  estimator_T_plan_ = {};
  pending_offset_ = {};
  final_armed_ = true;
  final_corrections_ = 0;
  com_shift_cancel_ = com_shift_.active;
  if (is_walking(fsm_.state())) replan_requested_ = true;
  return r;
}

QueueResult WalkingController::command_footsteps(std::span<const Footstep> steps) {
  const WalkingState st = fsm_.state();
  if (!initialised_ || st == WalkingState::kFault) return {QueueStatus::kBadCommand};
  if (st == WalkingState::kStanding) queue_.set_start(current_feet());
  const bool in_swing = st == WalkingState::kSingleSupport || st == WalkingState::kHeelStrike;
  const std::optional<Side> lead = committed_lead();
  const bool other_first = lead && !steps.empty() && steps.front().side != *lead;
  // The swing step is kept, so that foot would lift again just as the weight comes onto it
  // (measured: a plan given at heel-strike that starts with the landing foot, the robot fell).
  if (in_swing && other_first) return {QueueStatus::kFootSwinging, 0, {}, queue_.size()};
  // In double support, a plan starting with the other foot than the one about to lift follows
  // that step: the weight cannot go back across in what is left of the double support.
  stop_requested_ = false;
  return accept(queue_.replace(steps, in_swing || other_first ? 1 : 0));
}

std::optional<Side> WalkingController::committed_lead() const {
  const WalkingState st = fsm_.state();
  if (queue_.empty()) return std::nullopt;
  if (st == WalkingState::kDoubleSupport || st == WalkingState::kToeOff) {
    return queue_.front().side;
  }
  if (st == WalkingState::kSingleSupport || st == WalkingState::kHeelStrike) {
    return opposite(queue_.front().side);
  }
  return std::nullopt;
}

QueueResult WalkingController::command_velocity(const VelocityCommand& command) {
  const WalkingState st = fsm_.state();
  if (!initialised_ || st == WalkingState::kFault) return {QueueStatus::kBadCommand};
  if (st == WalkingState::kStanding) queue_.set_start(current_feet());
  const bool in_swing = st == WalkingState::kSingleSupport || st == WalkingState::kHeelStrike;
  stop_requested_ = false;
  return accept(queue_.plan_velocity(command, in_swing ? 1 : 0, committed_lead()));
}

QueueResult WalkingController::command_goal(const Pose2& world_T_goal, GoalPath path) {
  const WalkingState st = fsm_.state();
  if (!initialised_ || st == WalkingState::kFault) return {QueueStatus::kBadCommand};
  if (st == WalkingState::kStanding) queue_.set_start(current_feet());
  const bool in_swing = st == WalkingState::kSingleSupport || st == WalkingState::kHeelStrike;
  stop_requested_ = false;
  // The goal is the pelvis's; the queue plans the frame between the feet.
  const Pose2 mid_goal = compose(world_T_goal, inverse(mid_T_base()));
  return accept(queue_.plan_goal(mid_goal, path, in_swing ? 1 : 0, committed_lead()));
}

void WalkingController::command_stop() {
  if (is_walking(fsm_.state())) stop_requested_ = true;
  final_armed_ = false;  // stopped short of the plan on purpose: no final correction toward it
}

void WalkingController::reset_fault() {
  if (fsm_.state() != WalkingState::kFault) return;
  fall_.reset();
  fault_reset_requested_ = true;
}

void WalkingController::restart() {
  estimator_.reset(estimator_.state().world_T_pelvis.translation().head<2>());
  stats_.fsm_transitions += fsm_.transition_count();  // the reset clears the FSM's count
  fsm_.reset(last_t_s_);
  fall_.reset();
  queue_.clear();
  initialised_ = false;
  fault_reset_requested_ = false;
  final_armed_ = false;
}

const char* WalkingController::command_sway(const WaistSway& sway) {
  if (const char* e = validate(sway); e[0] != '\0') return e;
  if (!initialised_ || fsm_.state() != WalkingState::kStanding || !queue_.empty() || recovering_) {
    return "sway: not standing still";
  }
  if (last_t_s_ - init_t_s_ <= params_.standing_recentre_s) return "sway: still recentring";
  if (swaying()) return "sway: a sway is running";
  sway_ = sway;
  sway_.start_s = std::max(sway.start_s, last_t_s_);
  const double yaw = midpoint(current_feet()).yaw_rad;
  sway_axis_ = Eigen::Vector2d(-std::sin(yaw), std::cos(yaw));
  sway_active_ = true;
  return "";
}

void WalkingController::balance_recovery(double t_s) {
  // Judged only standing still after the start-up recentring, on the last cycle's admittance.
  const bool standing = fsm_.state() == WalkingState::kStanding && queue_.empty() &&
                        t_s - init_t_s_ > params_.standing_recentre_s &&
                        !(sway_.hold_feet && swaying());
  DisturbanceInput di;
  di.t_s = t_s;
  di.delta_com_m = admittance_.com_offset_m();
  di.delta_com_rate_mps = admittance_.com_offset_rate_mps();
  di.standing = standing;
  di.steps_done = !recovering_;
  const DisturbanceOutput d = balance_.update(di);
  disturbance_m_ = d.d_m;
  if (standing) stats_.disturbance_max_m = std::max(stats_.disturbance_max_m, d.d_m.norm());
  if (!d.trigger) return;
  const StanceFeet feet = current_feet();
  last_recovery_ = decide_steps(feet, d.d_m, &queue_.limits(), params_.stepping_strategy);
  const SteppingCandidate& c = last_recovery_.chosen();
  queue_.set_start(feet);
  const QueueResult r =
      queue_.replace(std::span<const Footstep>(c.steps.data(), last_recovery_.count()));
  if (!r.ok()) {
    ++stats_.recovery_rejected;  // S1 stays: tried again next cycle
    return;
  }
  balance_.begin_stepping(t_s, last_recovery_.duration_s);
  recovering_ = true;
  recovery_transfer_s_ = c.steps[0].timing ? c.steps[0].timing->double_support_s : 0.0;
  ++stats_.recovery_triggers;
  ++stats_.recovery_actions[static_cast<int>(last_recovery_.action)];
}

LocalizationVerdict WalkingController::command_localization(const LocalizationEstimate& est) {
  const GateResult g = gate_.check(est, last_t_s_, history_);
  if (accepted(g.verdict)) {
    // x_planned: the reference body where the plan puts it, in the original plan's frame.
    const Pose2 planned = compose(inverse(estimator_T_plan_), g.estimator_T_reference);
    // Standing after the plan (the final correction): the error against the original plan's
    // final pose itself, which also holds what the feet missed of their targets.
    const bool final_stand = final_armed_ && planned_final_base_ &&
                             fsm_.state() == WalkingState::kStanding && queue_.empty() &&
                             est.t_s >= standing_since_s_;
    correction_.add_error(
        est.t_s, relative(g.world_T_reference, final_stand ? *planned_final_base_ : planned));
  }
  return g.verdict;
}

bool WalkingController::reference_zmp_supported(double t_s, double t_end_s) const {
  const StanceFeet feet = current_feet();
  const double L = params_.limits.foot_length_m, W = params_.limits.foot_width_m;
  const Side swing = queue_.front().side;
  const ConvexPolygon stance_sole = ConvexPolygon::rectangle(feet.of(opposite(swing)), L, W);
  const ConvexPolygon both_at_start =
      ConvexPolygon::hull(ConvexPolygon::rectangle(feet.of(swing), L, W), stance_sole);
  const ConvexPolygon after =
      ConvexPolygon::hull(stance_sole, ConvexPolygon::rectangle(queue_.front().world_T_sole, L, W));
  // 10 ms: a fraction of the shortest double support the limits allow.
  for (double tau = t_s; tau <= t_end_s; tau += 0.01) {
    const DcmSegment& seg = planner_.segment(planner_.segment_index(tau));
    const bool landed = seg.kind == SegmentKind::kFinalTransfer ||
                        (seg.kind == SegmentKind::kDoubleSupport && seg.step >= 1);
    const ConvexPolygon& support = seg.kind == SegmentKind::kSingleSupport ? stance_sole
                                   : landed                                ? after
                                                                           : both_at_start;
    if (support.signed_distance(reference_at(tau).cop_m) > 1e-6 - params_.correction.zmp_margin_m) {
      return false;
    }
  }
  return true;
}

void WalkingController::correct_trajectory(double t, const WalkingFsmOutput& fo) {
  const bool double_support =
      (fo.state == WalkingState::kDoubleSupport || fo.state == WalkingState::kToeOff) &&
      !stop_requested_;
  if (!correction_.due(t, double_support, fo.phase_end_s, !queue_.empty())) return;
  CorrectionRecord rec = correction_.decide(t);
  if (rec.outcome != CorrectionOutcome::kApplied) {
    correction_.reject(rec);
    return;
  }
  // dx in the estimator's world: the robot moved by the bounded error in its own frame.
  Pose2 dx = world_correction(estimator_.state().base_pose(), rec.applied);
  rec.world_delta = dx;
  const Footstep& front = queue_.front();
  if (!moves_outward(front.side, front.world_T_sole, compose(dx, front.world_T_sole),
                     params_.correction.outward_tolerance_m)) {
    rec.outcome = CorrectionOutcome::kInward;
    correction_.reject(rec);
    return;
  }
  std::array<Pose2, 2> before{};
  for (std::size_t k = 0; k < 2 && k < queue_.size(); ++k) before[k] = queue_[k].world_T_sole;
  // The CoM (Eq. 6, 7): the cubic during the double support that shifts the ZMP onto the
  // corrected front step, ending at the other foot's liftoff, lengthened back into the swing to
  // com_min_window_s (and never starting before now). It needs that other foot's step (the one
  // after the front one) and a plan that knows its liftoff.
  const DcmReference now_ref = reference_at(t);
  const ComShift previous = com_shift_;
  const bool cubic = params_.correction.com_cubic && queue_.size() >= 2 && !com_shift_running(t) &&
                     planner_.step_count() >= 2 && planner_.step_window(1).liftoff_s > t;
  double check_end_s = (std::isfinite(fo.phase_end_s) ? std::max(fo.phase_end_s, t) : t) +
                       queue_.timing(0).single_support_s;
  ComShift shift;
  if (cubic) {
    shift.active = true;
    shift.t2_s = planner_.step_window(1).liftoff_s;
    const double shift_s = shift.t2_s - planner_.step_window(0).touchdown_s;
    shift.t1_s = std::max(t, shift.t2_s - std::max(shift_s, params_.correction.com_min_window_s));
    shift.uncorrected = {true, true};
    check_end_s = shift.t2_s;
  }
  // The cubic moves the ZMP by about the correction while the other foot alone carries the
  // robot: a correction whose ZMP would leave the support polygon is halved (zmp_halvings times
  // at most) before it is rejected, still checked. So is one that moves a step out of the
  // stepping limits: a plan walking near its reach (a goal's straight leg) has room for part of
  // it only, and rejecting it all left the error to grow (measured: a 2.4 m goal with 1 cm of
  // lateral drift a step, 7 corrections in a row refused, 0.09 m off at the end).
  Pose2 applied = rec.applied;
  bool supported = false;
  bool feasible = false;
  std::uint8_t step_rejection = 0;
  int halvings = 0;
  for (int k = 0; k <= params_.correction.zmp_halvings; ++k) {
    if (k > 0) {
      applied = {0.5 * applied.x_m, 0.5 * applied.y_m, 0.5 * applied.yaw_rad};
      dx = world_correction(estimator_.state().base_pose(), applied);
    }
    const QueueResult q = queue_.transform_pending(dx, 0);
    if (!q.ok()) {
      step_rejection = static_cast<std::uint8_t>(q.step.reason);
      continue;
    }
    feasible = true;
    if (cubic) {
      shift.delta_m = transform_point(dx, now_ref.com_m) - now_ref.com_m;
      shift.dx = dx;
      com_shift_ = shift;
    }
    replan(t, fo, false, &now_ref);
    if (reference_zmp_supported(t, check_end_s)) {
      supported = true;
      halvings = k;
      break;
    }
    queue_.transform_pending(inverse(dx), 0);  // back to the steps that were feasible
    com_shift_ = previous;
    replan(t, fo, false, &now_ref);
  }
  if (!supported) {
    rec.outcome = feasible ? CorrectionOutcome::kZmpOutside : CorrectionOutcome::kInfeasible;
    if (!feasible) rec.step_rejection = step_rejection;
    correction_.reject(rec);
    return;
  }
  if (halvings > 0) {
    rec.applied = applied;
    rec.bounded = true;  // cut, by the support polygon or the stepping limits
    rec.zmp_halvings = static_cast<std::uint8_t>(halvings);
  }
  rec.world_delta = dx;
  for (std::size_t k = 0; k < 2 && k < queue_.size(); ++k) {
    const Pose2& a = queue_[k].world_T_sole;
    pending_offset_[k].x_m += a.x_m - before[k].x_m;
    pending_offset_[k].y_m += a.y_m - before[k].y_m;
    pending_offset_[k].yaw_rad =
        wrap_angle(pending_offset_[k].yaw_rad + wrap_angle(a.yaw_rad - before[k].yaw_rad));
  }
  estimator_T_plan_ = compose(dx, estimator_T_plan_);
  const StepTiming st = queue_.timing(0);
  correction_.commit(rec, st.double_support_s + st.single_support_s);
}

void WalkingController::final_correction(double t) {
  const TrajectoryCorrectionParams& p = params_.correction;
  const bool standing = fsm_.state() == WalkingState::kStanding && queue_.empty() && !recovering_;
  if (!standing) {
    standing_since_s_ = t;
    return;
  }
  if (!p.enabled || !final_armed_ || final_corrections_ >= p.final_max_corrections ||
      !planned_final_base_) {
    return;
  }
  const double from = standing_since_s_ + p.final_settle_s;
  if (t < from + p.final_pool_s) return;
  CorrectionRecord rec = correction_.decide_final(t, from, final_corrections_ > 0);
  if (rec.outcome != CorrectionOutcome::kApplied) {
    // At the goal (or nothing to judge it by: never a guess): the walk is done.
    correction_.reject(rec);
    final_armed_ = false;
    return;
  }
  // Each foot to dx . foot (s <- dx . s), the one moved outward first (the paper's rule); halved
  // until both steps are within the stepping limits.
  const StanceFeet feet = current_feet();
  queue_.set_start(feet);
  QueueResult q{QueueStatus::kBadCommand};
  Pose2 dx{};
  for (int k = 0; k <= kFinalHalvings && !q.ok(); ++k) {
    if (k > 0) {
      rec.applied = {0.5 * rec.applied.x_m, 0.5 * rec.applied.y_m, 0.5 * rec.applied.yaw_rad};
      rec.bounded = true;
      rec.zmp_halvings = static_cast<std::uint8_t>(k);
    }
    dx = world_correction(estimator_.state().base_pose(), rec.applied);
    const Pose2 left = compose(dx, feet.left), right = compose(dx, feet.right);
    const double out_left = outward_sign(Side::kLeft) * relative(feet.left, left).y_m;
    const double out_right = outward_sign(Side::kRight) * relative(feet.right, right).y_m;
    const Side first = out_left >= out_right ? Side::kLeft : Side::kRight;
    const std::array<Footstep, 2> steps{
        Footstep{first, first == Side::kLeft ? left : right, std::nullopt},
        Footstep{opposite(first), first == Side::kLeft ? right : left, std::nullopt}};
    q = queue_.replace(std::span<const Footstep>(steps.data(), steps.size()));
  }
  rec.world_delta = dx;
  if (!q.ok()) {
    queue_.clear();
    queue_.set_start(feet);
    rec.outcome = CorrectionOutcome::kInfeasible;
    rec.step_rejection = static_cast<std::uint8_t>(q.step.reason);
    correction_.reject(rec);
    final_armed_ = false;
    return;
  }
  pending_offset_ = {};
  estimator_T_plan_ = compose(dx, estimator_T_plan_);
  ++final_corrections_;
  const StepTiming st = queue_.timing(0);
  correction_.commit_final(rec, st.double_support_s + st.single_support_s);
}

const WalkingOutput& WalkingController::step(const SensorInput& in) {
  const EstimatedState& e = estimator_.update(in);
  out_.valid = e.valid;
  if (!e.valid) return out_;
  const double t = in.t_s;
  if (!initialised_) initialise(t);
  const double dt = std::clamp(t - last_t_s_, 0.0, 0.05);
  last_t_s_ = t;
  {
    // Where the reference body and the localized frame are, for estimates stamped now: through
    // the kinematics from the most loaded settled anchor (its sole flat on the ground), so that
    // what an estimate sees beyond it is the offset of the anchors' world alone, not the
    // transients of the estimator's gyro-integrated attitude.
    int k = -1;
    double fz = 0.0;
    for (int i = 0; i < 2; ++i) {
      const FootEstimate& f = e.feet[i];
      if (f.anchored && f.settled && f.wrench.fz_N > fz) {
        fz = f.wrench.fz_N;
        k = i;
      }
    }
    Eigen::Isometry3d world_T_pelvis = e.world_T_pelvis;
    if (k >= 0) {
      const FootEstimate& f = e.feet[k];
      world_T_pelvis =
          pose3(Eigen::Vector3d(f.anchor.x_m, f.anchor.y_m, f.anchor_z_m), f.anchor.yaw_rad) *
          estimator_.model().world_T_frame(sole_frame_[k]).inverse();
    }
    const Eigen::Isometry3d world_T_frame =
        world_T_pelvis * estimator_.model().world_T_frame(localization_frame_);
    history_.push({t, pose2_of(world_T_pelvis), pose2_of(world_T_frame)});
  }

  // A foot that becomes an anchor while standing on it (not at a swing's touchdown, which sets
  // its own blend) starts from where it was commanded.
  for (int i = 0; i < 2; ++i) {
    const FootEstimate& f = e.feet[i];
    if (!f.anchored || swinging(static_cast<Side>(i))) continue;
    const double gap =
        (last_sole_p_[i] - Eigen::Vector3d(f.anchor.x_m, f.anchor.y_m, f.anchor_z_m)).norm();
    if (t - td_time_s_[i] > params_.touchdown_blend_s && gap > 0.02) {
      // Far from the last command: re-anchored after a lift, blend from the command.
      td_offset_p_[i] = last_sole_p_[i] - Eigen::Vector3d(f.anchor.x_m, f.anchor.y_m, f.anchor_z_m);
      td_offset_yaw_[i] = wrap_angle(last_sole_yaw_[i] - f.anchor.yaw_rad);
      td_time_s_[i] = t;
    }
  }

  // Fall detection on the polygon of the feet in contact.
  std::array<ConvexPolygon, 2> soles;
  int loaded = 0;
  for (int i = 0; i < 2; ++i) {
    if (!e.feet[i].contact()) continue;
    soles[loaded++] =
        ConvexPolygon::rectangle(pose2_of(e.feet[i].world_T_sole), params_.limits.foot_length_m,
                                 params_.limits.foot_width_m);
  }
  const ConvexPolygon contact_polygon = loaded == 2 ? ConvexPolygon::hull(soles[0], soles[1])
                                                    : (loaded == 1 ? soles[0] : ConvexPolygon{});
  out_.fall = fall_.update(dt, e.tilt_rad, e.dcm_m, contact_polygon);

  balance_recovery(t);
  final_correction(t);

  // State machine.
  WalkingFsmInput fi;
  fi.t_s = t;
  fi.steps_queued = queue_.size();
  fi.front_timing = queue_.size() > 0 ? queue_.timing(0) : params_.gait.default_timing;
  fi.next_timing = queue_.size() > 1 ? queue_.timing(1) : params_.gait.default_timing;
  const WalkingState before = fsm_.state();
  if (before == WalkingState::kSingleSupport || before == WalkingState::kHeelStrike) {
    fi.swing_foot_fz_N = e.foot(swing_side_).wrench.fz_N;
  }
  // Toe-off: would the trailing (next swing) leg hit a knee or ankle limit at liftoff?
  if (before == WalkingState::kDoubleSupport && params_.toe_off.enabled && queue_.size() > 0 &&
      !stop_requested_ && std::isfinite(fsm_.phase_end_s())) {
    const double t_end = fsm_.phase_end_s();
    fi.toe_off_required = leg_at_limit(queue_.front().side, predicted_pelvis(t_end), t_end, 0.0);
  }
  fi.fall_detected = out_.fall.falling;
  fi.stop_requested = stop_requested_;
  fi.fault_reset = fault_reset_requested_;
  fault_reset_requested_ = false;
  if (recovering_) fi.initial_transfer_s = recovery_transfer_s_;
  const WalkingFsmOutput fo = fsm_.step(fi);

  if (fo.events.fault) ++stats_.faults;
  if (fo.transitioned && fo.previous == WalkingState::kFault) initialise(t);
  // A recovery step plans from where the push left the DCM, not from the standing reference.
  if (fo.events.started) replan(t, fo, recovering_);
  if (fo.transitioned && fo.state == WalkingState::kToeOff) {
    // The heel rises over the rest of the double support to the pitch the liftoff pose needs.
    toe_foot_ = static_cast<int>(queue_.front().side);
    toe_t0_s_ = t;
    toe_t1_s_ = fo.phase_end_s;
    toe_pitch_end_rad_ =
        toe_off_pitch(queue_.front().side, predicted_pelvis(fo.phase_end_s), fo.phase_end_s);
    toe_pitch_floor_rad_ = 0.0;
    toe_release_s_ = 0.0;
    toe_off_ = true;
    ++stats_.toe_offs;
  }
  if (toe_off_ && fo.state == WalkingState::kToeOff) {
    // The prediction misses what the feedback adds to the CoM: the pitch the leg needs at the
    // last commanded pelvis is a floor under the planned rise (it only grows: the heel does not
    // drop back mid toe-off).
    // Rate limited (the full pitch in release_s at most): one cycle's pelvis is no reason to
    // snap the foot.
    const double need =
        toe_off_pitch(static_cast<Side>(toe_foot_), whole_body_.solution().world_T_pelvis, t);
    const double step = params_.toe_off.max_pitch_rad / params_.toe_off.release_s * dt;
    toe_pitch_floor_rad_ = std::clamp(need, toe_pitch_floor_rad_, toe_pitch_floor_rad_ + step);
  }
  if (fo.events.liftoff) start_swing(t);
  if (toe_off_ && fo.state != WalkingState::kToeOff) {
    // Liftoff (or a stop / fault): the foot goes back flat from where it is, still about its toe
    // (in a swing the toe then follows the swing trajectory, so it never dips below it).
    double rate = 0.0;
    toe_release_pitch_rad_ = toe_pitch(toe_foot_, t, &rate);
    toe_release_t0_s_ = t;
    toe_release_s_ = fo.events.liftoff
                         ? std::min(params_.toe_off.release_s, 0.5 * swing_.duration_s())
                         : params_.toe_off.release_s;
    toe_off_ = false;
  }
  if (fo.events.touchdown) {
    const int i = static_cast<int>(swing_side_);
    const Pose2 landed = pose2_of(e.feet[i].world_T_sole);
    queue_.pop(&landed);
    // Landed on its corrected target: the plan takes this foot as it is.
    com_shift_.uncorrected[i] = false;
    pending_offset_[0] = pending_offset_[1];
    pending_offset_[1] = {};
    // A slip moves the robot at a touchdown: the estimates before it describe another robot.
    correction_.restart_window(t);
    ++stats_.steps_taken;
    if (swing_adjusted_) {
      // The steps still queued move with the adjusted one (rejected by the limits: kept).
      const Pose2 dx{swing_.touchdown().x_m + swing_offset_.x_m - nominal_swing_.world_T_sole.x_m,
                     swing_.touchdown().y_m + swing_offset_.y_m - nominal_swing_.world_T_sole.y_m,
                     0.0};
      if (!queue_.empty()) queue_.transform_pending(dx, 0);
    }
    landing_[i] = !e.feet[i].anchored;
    if (e.feet[i].anchored) {
      td_offset_p_[i] =
          last_sole_p_[i] -
          Eigen::Vector3d(e.feet[i].anchor.x_m, e.feet[i].anchor.y_m, e.feet[i].anchor_z_m);
      td_offset_yaw_[i] = wrap_angle(last_sole_yaw_[i] - e.feet[i].anchor.yaw_rad);
      td_time_s_[i] = t;
    }
    replan(t, fo, swing_adjusted_);
  }
  if (fo.transitioned && fo.state == WalkingState::kStopping) {
    // Stopping on request: the rest of the queue is dropped; the final transfer is replanned,
    // and a CoM correction in progress ends there (the other foot will not be corrected).
    com_shift_cancel_ = com_shift_.active;
    queue_.clear();
    queue_.set_start(current_feet());
    replan(t, fo);
  }
  if (fo.events.stopped) stop_requested_ = false;
  if (fo.events.stopped || fo.state == WalkingState::kFault) recovering_ = false;
  if (fo.state == WalkingState::kFault) final_armed_ = false;  // no final correction after a fault
  correct_trajectory(t, fo);
  if (replan_requested_ && !fo.events.touchdown && !fo.events.started) {
    if (is_walking(fo.state)) replan(t, fo);
  }
  replan_requested_ = false;
  out_.state = fo.state;

  if (fo.state == WalkingState::kFault) {
    out_.damping = true;
    return out_;
  }
  out_.damping = false;

  // Reference and DCM tracking.
  if (com_shift_.active && !com_shift_running(t)) com_shift_ = {};  // done: the offset is zero
  const DcmReference ref = reference_at(t);
  out_.reference = ref;
  const bool single =
      fo.state == WalkingState::kSingleSupport || fo.state == WalkingState::kHeelStrike;
  std::array<bool, 2> support{true, true};
  if (single) support[static_cast<int>(swing_side_)] = false;
  if (is_walking(fo.state) || fo.state == WalkingState::kStopping) {
    const double err = (e.dcm_m - ref.xi_m).norm();
    dcm_sq_sum_ += err * err;
    ++stats_.dcm_samples;
    stats_.dcm_error_max_m = std::max(stats_.dcm_error_max_m, err);
  }

  // Step adjustment (ESCHER Eq. 5): the swing target follows the planned step moved by the
  // deadbanded DCM error; the swing is retargeted from its current state (continuous position,
  // velocity, acceleration), not within min_retarget_s of the end of its motion.
  if (fo.state == WalkingState::kSingleSupport && params_.step_adjustment.enabled) {
    const Side stance_side = opposite(swing_side_);
    const FootEstimate& sf = e.foot(stance_side);
    if (sf.anchored) {
      const Eigen::Vector3d err(e.dcm_m.x() - ref.xi_m.x(), e.dcm_m.y() - ref.xi_m.y(), 0.0);
      const StepAdjustmentResult adj =
          adjust_step(err, nominal_swing_, Footstep{stance_side, sf.anchor, {}}, queue_.limits(),
                      params_.step_adjustment);
      if (adj.infeasible && !swing_refused_) {
        swing_refused_ = true;
        ++stats_.step_adjustments_refused;
      }
      // The swing trajectory runs to the target less the Eq. 7 correction added on top of it.
      const Pose2 swing_target{adj.target.world_T_sole.x_m - swing_offset_.x_m,
                               adj.target.world_T_sole.y_m - swing_offset_.y_m,
                               wrap_angle(adj.target.world_T_sole.yaw_rad - swing_offset_.yaw_rad)};
      if (pose_distance(swing_target, swing_.touchdown()) >
              params_.step_adjustment.retarget_tolerance_m &&
          swing_.retarget(swing_target, t - swing_t0_s_) && adj.adjusted) {
        if (!swing_adjusted_) ++stats_.step_adjustments;
        swing_adjusted_ = true;
        stats_.step_adjustment_max_m = std::max(stats_.step_adjustment_max_m, adj.offset_m.norm());
      }
    }
  }

  std::array<Pose2, 2> stance_pose;
  std::array<double, 2> stance_z{};
  for (int i = 0; i < 2; ++i) {
    stance_pose[i] = stance_target(i, t, &stance_z[i]);
    // A foot whose step ended by the heel-strike timeout, still in the air: keep lowering it at
    // the swing's lowering speed until it touches, down to the overtravel below the other foot.
    if (landing_[i] && e.feet[i].anchored) landing_[i] = false;
    if (landing_[i] && e.feet[1 - i].anchored) {
      stance_z[i] = std::max(stance_z[i] - params_.swing.lowering_speed_mps * dt,
                             e.feet[1 - i].anchor_z_m - params_.swing.max_overtravel_m);
    }
  }

  // Toe pitch of each foot (0 but in toe-off and while the swing returns the foot flat).
  std::array<double, 2> pitch{}, pitch_rate{};
  std::array<bool, 2> on_toe_support{};
  for (int i = 0; i < 2; ++i) {
    pitch[i] = toe_pitch(i, t, &pitch_rate[i]);
    on_toe_support[i] = support[i] && pitch[i] > 0.0;
  }
  const double half_foot_m = 0.5 * params_.limits.foot_length_m;

  StabilizerInput si;
  si.dt_s = dt;
  si.omega_radps = planner_.omega();
  si.xi_ref_m = ref.xi_m;
  si.cop_ref_m = ref.cop_m;
  si.xi_m = e.dcm_m;
  si.phase = fo.state == WalkingState::kSingleSupport ? SupportPhase::kSingleSupport
             : fo.state == WalkingState::kHeelStrike  ? SupportPhase::kHeelStrike
                                                      : SupportPhase::kDoubleSupport;
  si.left_sole = stance_pose[0];
  si.right_sole = stance_pose[1];
  si.left_support = support[0];
  si.right_support = support[1];
  const StabilizerOutput& st = out_.stabilizer = stabilizer_.update(si);

  CopAdmittanceInput ai;
  ai.dt_s = dt;
  ai.left_desired = {st.feet.left.cop_sole_m, st.feet.left.fz_N};
  ai.right_desired = {st.feet.right.cop_sole_m, st.feet.right.fz_N};
  ai.left_measured = {e.feet[0].wrench.cop_sole_m, e.feet[0].wrench.fz_N};
  ai.right_measured = {e.feet[1].wrench.cop_sole_m, e.feet[1].wrench.fz_N};
  // A foot on its toe has no CoP authority left: its ankle damping lets go.
  ai.left_contact = support[0] && e.feet[0].contact() && !on_toe_support[0];
  ai.right_contact = support[1] && e.feet[1].contact() && !on_toe_support[1];
  ai.zmp_desired_m = st.zmp_m;
  ai.zmp_measured_m = e.zmp_m;
  ai.zmp_valid = e.zmp_valid;
  const CopAdmittanceOutput& adm = admittance_.update(ai);

  // CoM command: the LIPM under the desired ZMP, solved exactly over the cycle.
  const double w = planner_.omega();
  const double ch = std::cosh(w * dt), sh = std::sinh(w * dt);
  // The command is pulled toward the measured CoM: a robot that lags its command (joint
  // compliance) would otherwise let the open-loop LIPM run away from it.
  if (params_.com_command_pull_s > 0.0) {
    const double a = 1.0 - std::exp(-dt / params_.com_command_pull_s);
    com_cmd_ += a * (e.com_m.head<2>() - com_cmd_);
    com_cmd_vel_ += a * (e.com_velocity_mps.head<2>() - com_cmd_vel_);
  }
  const Eigen::Vector2d d = com_cmd_ - st.zmp_m;
  com_cmd_ = st.zmp_m + d * ch + com_cmd_vel_ * (sh / w);
  com_cmd_vel_ = d * (w * sh) + com_cmd_vel_ * ch;
  const Eigen::Vector2d com_acc = w * w * (com_cmd_ - st.zmp_m);

  double ground_z = 0.0;
  int ground_n = 0;
  for (int i = 0; i < 2; ++i) {
    if (!support[i]) continue;
    ground_z += stance_z[i];
    ++ground_n;
  }
  ground_z = ground_n > 0 ? ground_z / ground_n : 0.0;
  // Height: from where the CoM started to the walking height over the first recentring.
  const double rise = 1.0 - min_jerk((t - init_t_s_) / params_.standing_recentre_s);
  target_.com_m << com_cmd_ + adm.com_offset_m,
      ground_z + params_.com_height_m + rise * (init_com_height_m_ - params_.com_height_m);
  target_.com_velocity_mps << com_cmd_vel_ + adm.com_offset_rate_mps, 0.0;
  out_.com_command_m = target_.com_m;

  // Feet.
  std::array<double, 2> yaw{}, yaw_rate{};
  for (int i = 0; i < 2; ++i) {
    Eigen::Vector3d p, v = Eigen::Vector3d::Zero();
    if (swinging(static_cast<Side>(i))) {
      const SwingSample sm = swing_.at(t - swing_t0_s_);
      p = sm.position_m;
      v = sm.velocity_mps;
      yaw[i] = sm.yaw_rad;
      yaw_rate[i] = sm.yaw_rate_radps;
      // Eq. 7: the correction of this step, zero at liftoff, reached at rest at touchdown.
      const double t2 = swing_t0_s_ + swing_.duration_s();
      const double k = correction_profile(t, swing_t0_s_, t2);
      const double k_rate = correction_profile_rate(t, swing_t0_s_, t2);
      p.x() += k * swing_offset_.x_m;
      p.y() += k * swing_offset_.y_m;
      v.x() += k_rate * swing_offset_.x_m;
      v.y() += k_rate * swing_offset_.y_m;
      yaw[i] = wrap_angle(yaw[i] + k * swing_offset_.yaw_rad);
      yaw_rate[i] += k_rate * swing_offset_.yaw_rad;
      // Heel-strike without a lowering segment in the swing: the foot arrived at the nominal
      // touchdown height at rest and is not loaded yet (the stance leg sags, the ground is
      // higher): go on down at the lowering speed until it is, at most the overtravel.
      if (fo.state == WalkingState::kHeelStrike && !sm.lowering) {
        const double down = std::min(params_.swing.lowering_speed_mps * (t - fo.phase_start_s),
                                     params_.swing.max_overtravel_m);
        p.z() -= down;
        if (down < params_.swing.max_overtravel_m) v.z() = -params_.swing.lowering_speed_mps;
      }
    } else {
      p << stance_pose[i].x_m, stance_pose[i].y_m, stance_z[i];
      yaw[i] = stance_pose[i].yaw_rad;
    }
    if (pitch[i] != 0.0 || pitch_rate[i] != 0.0) {
      // Pitched about the toe line: the sole centre turns about the toe.
      target_.world_T_sole[i] = on_toe(p, yaw[i], pitch[i], half_foot_m);
      const Eigen::Vector3d w =
          pitch_rate[i] *
          (Eigen::AngleAxisd(yaw[i], Eigen::Vector3d::UnitZ()) * Eigen::Vector3d::UnitY());
      const Eigen::Vector3d lever =
          target_.world_T_sole[i].translation() - toe_point(p, yaw[i], half_foot_m);
      target_.sole_twist_world[i] << v + w.cross(lever), w + Eigen::Vector3d(0.0, 0.0, yaw_rate[i]);
    } else {
      target_.world_T_sole[i] = pose3(p, yaw[i]);
      target_.sole_twist_world[i] << v, 0.0, 0.0, yaw_rate[i];
    }
    // The flat pose: the re-anchoring check and a later liftoff compare against it.
    last_sole_p_[i] = p;
    last_sole_yaw_[i] = yaw[i];
  }
  const double pelvis_yaw = wrap_angle(yaw[0] + 0.5 * wrap_angle(yaw[1] - yaw[0]));
  // Compliant attitude control (COMAN A3): the triple follows mu times the averaged IMU pitch and
  // roll; the feet stay on their targets, so the triple's translation moves the CoM target.
  const AttitudeComplianceParams& ac = params_.attitude_compliance;
  const PitchRoll imu = pitch_roll_of(e.world_T_pelvis.linear());
  const double f = ac.filter_s > 0.0 ? 1.0 - std::exp(-dt / ac.filter_s) : 1.0;
  attitude_filtered_.pitch_rad += f * (imu.pitch_rad - attitude_filtered_.pitch_rad);
  attitude_filtered_.roll_rad += f * (imu.roll_rad - attitude_filtered_.roll_rad);
  Eigen::Matrix3d R_des =
      Eigen::AngleAxisd(pelvis_yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  if (ac.mu > 0.0) {
    ReferenceTriple ref;
    ref.world_T_pelvis = whole_body_.solution().world_T_pelvis;
    ref.world_T_pelvis.linear() = R_des;
    ref.world_T_lfoot = target_.world_T_sole[0];
    ref.world_T_rfoot = target_.world_T_sole[1];
    R_des = compliance_rotation(attitude_filtered_, ac.mu, pelvis_yaw) * R_des;
    target_.com_m.head<2>() += pelvis_shift_m(ref, attitude_filtered_, ac.mu).head<2>();
  }
  {
    // Attitude feedback: lean the commanded orientation against the measured error.
    const Eigen::AngleAxisd aa(R_des * e.world_T_pelvis.linear().transpose());
    const Eigen::Vector3d err = aa.angle() * aa.axis();
    const double leak =
        params_.pelvis_attitude_leak_s > 0.0 ? std::exp(-dt / params_.pelvis_attitude_leak_s) : 1.0;
    attitude_integral_ = attitude_integral_ * leak + err * dt;
    const double lim = params_.pelvis_attitude_max_rad;
    if (params_.pelvis_attitude_ki_per_s > 0.0 &&
        attitude_integral_.norm() * params_.pelvis_attitude_ki_per_s > lim) {
      attitude_integral_ *= lim / (attitude_integral_.norm() * params_.pelvis_attitude_ki_per_s);
    }
    Eigen::Vector3d corr =
        params_.pelvis_attitude_kp * err + params_.pelvis_attitude_ki_per_s * attitude_integral_;
    // The feedback hands the pelvis pitch and roll over to the compliance (yaw stays its own).
    // Both set the same IK target: the compliance yields mu of the measured tilt, the feedback
    // leans against the remaining error, (1 - mu) of the tilt, by kp. Summed, the roll stiffness
    // the joints present is (1 - mu) (1 + kp) of their own, so at kp = 1 the compliance buys
    // back only the stiffness the feedback added: for mu < kp / (1 + kp) the command still leans
    // against the tilt. A lightly loaded foot cannot turn the pelvis upright; it turns with the
    // difference between the measured and the commanded pelvis, (1 - mu) (1 + kp) of the tilt,
    // and rolls onto its edge: the feedback made the swaying robot tip a foot as early with mu =
    // 0.45 as with mu = 0. Its gain therefore falls linearly with mu and is gone at
    // mu = kp / (1 + kp), where the compliance's yield (mu) equals the feedback's counter-lean
    // (kp (1 - mu)); above it the compliance alone sets pitch and roll, and the foot's share of
    // the tilt is the bare (1 - mu). With mu = 0 nothing changes: the feedback keeps its full
    // stiffening. The hand-over holds while standing on both feet, the situation the compliance
    // is for; once stepping, a single stance foot carries the pelvis and the feedback there
    // fights the swing leg's reaction and the weight shifts, the job it was tuned for (handed
    // over while stepping too, the walking scenarios changed: the estimator's contact state
    // disagreed with the truth away from transitions, and the single-step recovery of the Fig. 2
    // double push no longer fell). It blends back over the first transfer from standing, and to
    // the hand-over over kStandingBlend_s after stopping, so the command does not jump.
    // (Low-passing the proportional term instead, 1.6 s, did not help: lagged by ~90 deg at the 1
    // Hz sway it acts as a second integrator; the integral alone already tipped the foot early.)
    constexpr double kStandingBlend_s = 0.5;
    const double kp = params_.pelvis_attitude_kp;
    const double handover_mu = kp > 0.0 ? kp / (1.0 + kp) : 0.0;
    const double standing_share =
        ac.mu <= 0.0 ? 1.0
                     : (handover_mu > 0.0 ? std::clamp(1.0 - ac.mu / handover_mu, 0.0, 1.0) : 0.0);
    double standing_weight = 0.0;  // 1: the standing hand-over in full
    if (fo.state == WalkingState::kStanding) {
      standing_weight = std::clamp((t - fo.phase_start_s) / kStandingBlend_s, 0.0, 1.0);
      if (fo.transitions == 0) standing_weight = 1.0;  // never walked: nothing to blend from
    } else if (fo.state == WalkingState::kDoubleSupport && fo.first_step &&
               std::isfinite(fo.phase_end_s) && fo.phase_end_s > fo.phase_start_s) {
      standing_weight =
          1.0 - std::clamp((t - fo.phase_start_s) / (fo.phase_end_s - fo.phase_start_s), 0.0, 1.0);
    }
    const double tilt_share = 1.0 - standing_weight * (1.0 - standing_share);
    corr.x() *= tilt_share;
    corr.y() *= tilt_share;
    if (corr.norm() > lim) corr *= lim / corr.norm();
    target_.world_R_pelvis =
        (corr.norm() > 0.0 ? Eigen::AngleAxisd(corr.norm(), corr.normalized()).toRotationMatrix()
                           : Eigen::Matrix3d::Identity()) *
        R_des;
  }
  target_.pelvis_angular_velocity_radps << 0.0, 0.0, 0.5 * (yaw_rate[0] + yaw_rate[1]);

  // Contact forces for the feed-forward: the stabilizer's split of the weight, and the share of
  // the horizontal force that accelerates the CoM.
  const std::array<const FootWrenchTarget*, 2> split{&st.feet.left, &st.feet.right};
  for (int i = 0; i < 2; ++i) {
    ContactForce& c = target_.contact[i];
    c.active = support[i] && split[i]->share > 0.0;
    c.force_world_N << split[i]->share * mass_kg_ * com_acc, split[i]->fz_N;
    c.cop_world_m << split[i]->cop_m, stance_z[i];
    if (on_toe_support[i]) {
      // Only the toe line touches: the foot's share of the load acts there.
      c.cop_world_m =
          toe_point(Eigen::Vector3d(stance_pose[i].x_m, stance_pose[i].y_m, stance_z[i]),
                    stance_pose[i].yaw_rad, half_foot_m);
    }
  }

  target_.dt_s = dt;
  for (int i = 0; i < 2; ++i) {
    target_.inertial_feed_forward[i] =
        params_.swing_inertia_feed_forward && swinging(static_cast<Side>(i));
  }
  const WholeBodySolution& sol = whole_body_.solve(target_);

  // Joint targets: IK, ankle damping offsets, limits, per-phase gains.
  JointTargets& jt = out_.joints;
  jt.q_rad = sol.q_rad;
  jt.dq_radps = sol.dq_radps;
  jt.tau_ff_Nm = sol.tau_ff_Nm;
  const std::array<const AnkleOffsets*, 2> ankle{&adm.left, &adm.right};
  const JointLimits& lim = whole_body_.model().joint_limits();
  const double blend = dt / params_.gain_blend_s;
  for (int i = 0; i < 2; ++i) {
    const auto& idx = whole_body_.leg(static_cast<Side>(i)).joint_indices();
    jt.q_rad[idx[4]] += ankle[i]->pitch_rad;
    jt.q_rad[idx[5]] += ankle[i]->roll_rad;
    jt.dq_radps[idx[4]] += ankle[i]->pitch_rate_radps;
    jt.dq_radps[idx[5]] += ankle[i]->roll_rate_radps;
    const double goal = swinging(static_cast<Side>(i)) ? 1.0 : 0.0;
    swing_weight_[i] += std::clamp(goal - swing_weight_[i], -blend, blend);
    const double a = swing_weight_[i];
    for (int k = 0; k < 6; ++k) {
      const int j = idx[k];
      const double m = params_.joint_limit_margin_rad;
      jt.q_rad[j] = std::clamp(jt.q_rad[j], lim.lower_rad[j] + m, lim.upper_rad[j] - m);
      jt.kp_Nm_per_rad[j] = (1.0 - a) * params_.stance_gains.kp_Nm_per_rad[k] +
                            a * params_.swing_gains.kp_Nm_per_rad[k];
      jt.kd_Nm_s_per_rad[j] = (1.0 - a) * params_.stance_gains.kd_Nm_s_per_rad[k] +
                              a * params_.swing_gains.kd_Nm_s_per_rad[k];
    }
  }
  return out_;
}

}  // namespace stride::control
