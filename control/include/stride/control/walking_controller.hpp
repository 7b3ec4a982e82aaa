// The walking controller of a position-controlled biped: one call per control cycle from the
// measured sensors to joint position, velocity, impedance and feed-forward torque targets.
//
// Structure (ESCHER, Hopkins et al., "Design of a Compliant Bipedal Walking Controller for the
// DARPA Robotics Challenge", Humanoids 2015, Sec. IV, Fig. 2, with the position-controlled
// realisation of Kajita et al., "Biped walking stabilization based on linear inverted pendulum
// tracking", IROS 2010):
//   state estimate (state_estimator) -> fall detection (fall_detector)
//   -> walking state machine (walking_fsm) driven by the footstep queue (footstep_queue)
//   -> DCM reference (dcm_planner: reverse-time integration, replanned at each touchdown)
//   -> DCM PI tracking (dcm_stabilizer): desired ZMP, clamped to the support polygon, split
//      between the feet
//   -> CoM command: the LIPM integrated under the desired ZMP, c_ddot = omega^2 (c - r_zmp)
//      (HRP-2 papers' Eq. 3 solved for the CoM; exact solution over the cycle), so that a robot
//      that tracks the CoM command produces the desired ZMP. Its state is pulled toward the
//      measured CoM (com_command_pull_s): the position-controlled legs lag their command, and an
//      open-loop LIPM would run away from the robot. Plus the COMAN-style CoM admittance offset
//      (cop_admittance)
//   -> per-foot CoP damping: ankle roll/pitch offsets (cop_admittance)
//   -> toe-off (ESCHER Sec. IV-A, Fig. 3: "toe-off when the swing leg would hit an ankle or knee
//      pitch limit"): in double support the trailing leg's IK is evaluated at its pose at the
//      end of the double support (pelvis over the planned CoM, foot flat on its anchor); when its
//      knee or ankle pitch would come within toe_off.limit_margin_rad of a limit (or the reach is
//      clamped) the state machine enters toe-off and the foot pitches about its toe line (heel
//      up) to the smallest pitch that keeps the leg off its limits at liftoff; the swing then
//      returns the foot flat, still pivoting about the toe, over toe_off.release_s
//   -> swing foot (swing_trajectory: minimum jerk, apex, constant-velocity lowering; in
//      heel-strike the foot goes on down at the lowering speed until loaded, ESCHER Sec. IV-A)
//   -> step adjustment (step_adjustment, ESCHER Eq. 5): in single support the swing target is
//      the planned step moved by the deadbanded horizontal DCM error, projected onto the sector
//      around the stance foot and the stepping limits; the swing is retargeted from its current
//      position, velocity and acceleration (SwingTrajectory::retarget). The DCM reference is not
//      replanned mid-swing (the error stays measured against the plan). At the touchdown of an
//      adjusted step the steps still queued move with it (ESCHER: "the future foothold positions
//      are specified relative to the current support foot position"; the drift is left to the
//      footstep planner) and the DCM is replanned from the estimate, so the tracking error the
//      push left is not fought back toward the old plan
//   -> compliant attitude control (attitude_compliance, COMAN A3): the pelvis reference follows mu
//      times the measured pitch and roll, the CoM target moves with the triple so that the feet
//      keep their heights and relative position
//   -> pelvis attitude feedback (the IK's pelvis orientation leans against the measured error)
//   -> whole-body reference (whole_body_reference): pelvis from the CoM by fixed-point iteration,
//      leg IK, joint velocities, gravity/contact and swing-leg inertia feed-forward torques
//   -> per-phase joint impedance (stance or swing gains, blended over gain_blend_s).
// Trajectory following from a localization estimate (Moulard et al., BioRob 2012, Algorithm 1;
// issue 8): each cycle the reference body (pelvis) and the localized frame, placed by the
// kinematics on the most loaded settled foot anchor, go into a pose history (pose_history); an
// estimate (command_localization) is carried to the reference body through the kinematics of its
// stamp and gated (localization_gate); its error x_hat^-1 . x_planned enters the error window
// (trajectory_correction). x_planned is the reference body where the plan in force puts it,
// brought back into the original plan's frame by the corrections applied so far
// (estimator_T_plan_): stance feet are commanded at their anchors, so the kinematic pose over
// them is the plan's, and what the localization sees beyond it is the drift of the anchors' world
// (slips), which the estimator cannot see. In double support, when Algorithm 1 allows, the
// bounded mean error becomes dx; every queued step moves (s <- dx . s, through the footstep
// queue's feasibility check plus the paper's outward rule); the CoM reference becomes the
// original one plus the cubic of Eq. 7 (Eq. 6, com_correction) during the ZMP's shift onto the
// corrected swing foot (the double support ending at the other foot's liftoff, lengthened back
// into the swing to correction.com_min_window_s): the DCM is replanned over the corrected
// footholds from a start moved by the whole correction, a plan that is the original one moved
// by it, and the reference is that plan less what of the cubic is still to come; the ZMP of that
// reference (Eq. 3: plus Delta - Delta'' / omega^2) is checked inside the support polygon of
// each phase, else the correction is halved (correction.zmp_halvings times at most, each
// checked) and at last undone. With one step left (no other foot to carry it) the DCM is
// replanned over the corrected footholds instead. The
// next two swings (the swing foot, then the other foot in the following step) reach their
// corrected targets along the cubic of Eq. 7 added to the swing planned to the original target,
// so the order is the paper's: swing foot, CoM during the ZMP shift, other foot. A rejected
// correction is
// retried at the next double support. Standing after the plan (final_max_corrections > 0,
// trajectory_correction.hpp), the estimates are compared with the original plan's final pose
// itself and, pooled, may queue two corrective steps in place (footstep queue, outward foot
// first); a stop command or a fault disarms it.
// Balance recovery while standing (COMAN A1, A2): the disturbance vector from the admittance's
// CoM offset (disturbance_monitor) triggers one or two steps chosen by stepping_strategy, queued
// through the footstep queue (stepping limits) with their own timing; the first double support
// is the step's own and the DCM is replanned from the estimate; S2 blocks new triggers until the
// steps are done plus t_wait.
// Stance feet are commanded where the estimator holds them (their anchors), so the legs move the
// body over the feet rather than dragging the feet toward the plan.
//
// Commands (footsteps, velocity, goal, stop) are applied between cycles from the cycle's thread;
// each is validated by the footstep queue against the stepping limits, and a rejection changes
// nothing.
//
// Real-time contract: step() and the command calls are allocation free after construction.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <span>

#include "stride/control/attitude_compliance.hpp"
#include "stride/control/com_correction.hpp"
#include "stride/control/cop_admittance.hpp"
#include "stride/control/dcm_planner.hpp"
#include "stride/control/dcm_stabilizer.hpp"
#include "stride/control/disturbance_monitor.hpp"
#include "stride/control/fall_detector.hpp"
#include "stride/control/footstep_queue.hpp"
#include "stride/control/localization_gate.hpp"
#include "stride/control/pose_history.hpp"
#include "stride/control/robot_model.hpp"
#include "stride/control/state_estimator.hpp"
#include "stride/control/step_adjustment.hpp"
#include "stride/control/stepping_limits.hpp"
#include "stride/control/stepping_strategy.hpp"
#include "stride/control/swing_trajectory.hpp"
#include "stride/control/trajectory_correction.hpp"
#include "stride/control/waist_sway.hpp"
#include "stride/control/walking_fsm.hpp"
#include "stride/control/whole_body_reference.hpp"

namespace stride::control {

// Impedance of one leg's joints: hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll.
struct LegGains {
  std::array<double, 6> kp_Nm_per_rad{200.0, 400.0, 400.0, 400.0, 400.0, 150.0};
  std::array<double, 6> kd_Nm_s_per_rad{2.0, 5.0, 5.0, 5.0, 5.0, 1.5};
};

// Toe-off of the trailing foot (see the header comment).
struct ToeOffParams {
  bool enabled = true;
  // Knee or ankle pitch this close to a limit at the end of the double support asks for toe-off.
  // Above joint_limit_margin_rad, where the commands are clamped.
  double limit_margin_rad = 0.05;
  double max_pitch_rad = 0.4;  // the heel lifts by at most foot_length / 2 * sin of this
  double release_s = 0.15;     // the swing returns the foot flat over this (at most half a swing)
};

struct WalkingControllerParams {
  // z_c of the LIPM above the ground; copied into the planner and the estimator.
  double com_height_m = 0.50;
  // The first standing reference moves the CoM from where it is to the feet centre in this time.
  double standing_recentre_s = 1.5;
  double gain_blend_s = 0.05;       // stance <-> swing gains
  double touchdown_blend_s = 0.15;  // a landed foot's target moves from its swing end to its anchor
  double joint_limit_margin_rad = 0.02;
  // The LIPM command state is pulled toward the measured CoM with this time constant (0: never):
  // it keeps the command from running away from a robot that lags it.
  double com_command_pull_s = 0.2;
  // Pelvis attitude feedback: the IK is given the desired pelvis orientation rotated further by
  // kp e + ki integral(e) (e: rotation from the measured to the desired orientation), which
  // stiffens the attitude against the joints' compliance (swing-leg reactions, weight shifts).
  double pelvis_attitude_kp = 1.0;
  double pelvis_attitude_ki_per_s = 2.0;
  double pelvis_attitude_leak_s = 2.0;
  double pelvis_attitude_max_rad = 0.15;
  bool swing_inertia_feed_forward = true;
  ToeOffParams toe_off{};
  LegGains stance_gains{{200.0, 400.0, 400.0, 400.0, 400.0, 150.0}, {2.0, 5.0, 5.0, 5.0, 5.0, 1.5}};
  LegGains swing_gains{{150.0, 150.0, 150.0, 150.0, 80.0, 30.0}, {1.5, 3.0, 3.0, 3.0, 2.0, 0.8}};
  StateEstimatorParams estimator{};
  FallDetectorParams fall{};
  GaitParams gait{};
  SteppingLimitsParams limits{};
  DcmPlannerParams planner{};
  DcmStabilizerParams stabilizer{};
  CopAdmittanceParams admittance{};
  SwingParams swing{};
  StepAdjustmentParams step_adjustment{};
  WalkingFsmParams fsm{};
  WholeBodyParams whole_body{};
  // Trajectory following (issue 8): the frame the localization measures (a frame of the model;
  // the reference body is the pelvis, whose ground pose is the base pose), the gate, and the
  // correction (Algorithm 1, the bound per two steps).
  std::string localization_frame = "pelvis";
  LocalizationGateParams localization{};
  TrajectoryCorrectionParams correction{};
  AttitudeComplianceParams attitude_compliance{};
  DisturbanceParams disturbance{};
  SteppingStrategyParams stepping_strategy{};
};

// Empty string when usable, else what is wrong (a static string).
const char* validate(const WalkingControllerParams& params);

struct JointTargets {
  Eigen::VectorXd q_rad;
  Eigen::VectorXd dq_radps;
  Eigen::VectorXd tau_ff_Nm;
  Eigen::VectorXd kp_Nm_per_rad;
  Eigen::VectorXd kd_Nm_s_per_rad;
};

struct WalkingOutput {
  bool valid = false;    // false: no valid estimate this cycle (the targets are the last ones)
  bool damping = false;  // a fall was detected: the caller should switch to damping
  WalkingState state = WalkingState::kStanding;
  JointTargets joints;
  // Diagnostics.
  DcmReference reference{};
  StabilizerOutput stabilizer{};
  Eigen::Vector3d com_command_m = Eigen::Vector3d::Zero();
  FallStatus fall{};
};

struct WalkingStats {
  std::uint64_t steps_taken = 0;
  std::uint64_t fsm_transitions = 0;
  std::uint64_t step_adjustments = 0;  // swings retargeted by step adjustment (ESCHER Eq. 5)
  std::uint64_t step_adjustments_refused = 0;  // swings with an adjustment the limits refused
  std::uint64_t corrections = 0;  // localization corrections applied (trajectory following)
  std::uint64_t toe_offs = 0;     // double supports that went through toe-off
  std::uint64_t faults = 0;
  std::uint64_t replans = 0;
  std::uint64_t replan_failures = 0;
  std::uint64_t dcm_samples = 0;
  double dcm_error_rms_m = 0.0;  // while stepping (walking states and stopping)
  double dcm_error_max_m = 0.0;
  double step_adjustment_max_m = 0.0;   // largest target offset from the planned step
  std::uint64_t recovery_triggers = 0;  // COMAN A1/A2 stepping actions started while standing
  std::array<std::uint64_t, 4> recovery_actions{};  // by SteppingAction (c1..c4)
  std::uint64_t recovery_rejected = 0;              // triggers whose steps the queue refused
  double disturbance_max_m = 0.0;                   // largest |d| seen while standing
};

class WalkingController {
 public:
  // Throws std::invalid_argument when validate(params) fails, std::runtime_error when the model
  // lacks a frame the controller needs.
  WalkingController(const RobotModel& model, const WalkingControllerParams& params);

  // One control cycle. in.t_s is the cycle time (monotonic).
  const WalkingOutput& step(const SensorInput& in);

  // ---- commands (between cycles) ----
  // Mid-walk, each replaces the queue from the first step that may still change: the swing step
  // is kept, and in double support the foot about to lift stays the next to lift (the weight is
  // already leaving it); see committed_lead().
  // Steps to take from now on, in the world frame of the estimate. Refused (kFootSwinging,
  // nothing changes) when it starts with the foot being swung; in double support, one that
  // starts with the other foot follows the step about to lift.
  QueueResult command_footsteps(std::span<const Footstep> steps);
  QueueResult command_velocity(const VelocityCommand& command);
  // world_T_goal: the pelvis ground pose to reach (the queue plans the frame between the feet).
  QueueResult command_goal(const Pose2& world_T_goal, GoalPath path = GoalPath::kTurnWalkTurn);
  // Finish the step in progress, then stand.
  void command_stop();
  // A localization estimate (trajectory following): gated now, used at the next double support
  // Algorithm 1 allows. The verdict says whether it was accepted and, if not, why.
  LocalizationVerdict command_localization(const LocalizationEstimate& estimate);
  // Leave the fault state (only while not falling); the next cycle restarts standing.
  void reset_fault();
  // Forget the walk and the estimate: the next step() initialises again, with the base where it
  // was last estimated (e.g. after the robot was damped and brought up again). Stats are kept.
  void restart();
  // COMAN's swaying experiment (paper 002 Sec. V, waist_sway): the standing CoM / DCM / ZMP
  // reference plus the sway along the stance frame's y axis (offset_reference). Accepted only
  // standing still (empty queue, no recovery, start-up recentring over, no sway running); a
  // start_s before the next cycle starts it then. "" when accepted, else why not (a static
  // string; nothing changes). A replan (footsteps commanded, a recovery step) ends it there,
  // from the swayed reference.
  const char* command_sway(const WaistSway& sway);

  // ---- state ----
  bool initialised() const { return initialised_; }
  WalkingState state() const { return fsm_.state(); }
  const EstimatedState& estimate() const { return estimator_.state(); }
  const FootstepQueue& queue() const { return queue_; }
  const DcmPlanner& planner() const { return planner_; }
  const WalkingControllerParams& params() const { return params_; }
  const WalkingOutput& output() const { return out_; }
  // The task-space targets of the last cycle (CoM, pelvis orientation, soles, contact forces).
  const WholeBodyTarget& target() const { return target_; }
  // The whole-body solution behind the last joint targets (the commanded pelvis pose).
  const WholeBodySolution& whole_body_solution() const { return whole_body_.solution(); }
  // COMAN balance recovery: S1/S2 and the last disturbance vector and decision.
  BalanceState balance_state() const { return balance_.state(); }
  const Eigen::Vector2d& disturbance_m() const { return disturbance_m_; }
  const SteppingDecision& last_recovery() const { return last_recovery_; }
  bool swaying() const { return sway_active_ && last_t_s_ < sway_end_s(sway_); }
  WalkingStats stats() const;
  // Trajectory following: the gate's counters, the corrections' counters and their log.
  const LocalizationGate& localization_gate() const { return gate_; }
  const TrajectoryCorrection& trajectory_correction() const { return correction_; }
  // The accumulated correction: the original plan's frame seen from the estimator's world.
  const Pose2& estimator_T_plan() const { return estimator_T_plan_; }
  // Where the feet are (the estimator's anchors, or the commanded pose of a foot in the air).
  StanceFeet current_feet() const;
  // The pelvis ground pose at which the robot will stand when the queue is done, predicted from
  // the final feet (CoM over their centre). The first value after a command from standing is
  // kept as the "original plan" of that walk.
  Pose2 predicted_final_base() const;
  const std::optional<Pose2>& planned_final_base() const { return planned_final_base_; }
  // The pelvis ground pose relative to the frame between the feet when standing.
  Pose2 mid_T_base() const;

 private:
  void initialise(double t_s);
  // COMAN A1/A2 while standing: queues the recovery steps when the disturbance asks for them.
  void balance_recovery(double t_s);
  // from_estimate: the plan starts from the estimated DCM and CoM (after an adjusted step), else
  // from the previous reference at t_s (seamless), or from `from` when given. While a CoM
  // correction runs, the plan is made in its moved coordinates (see com_shift_).
  void replan(double t_s, const WalkingFsmOutput& fo, bool from_estimate = false,
              const DcmReference* from = nullptr);
  // The reference at t_s: the plan, plus the CoM correction in progress (Eq. 6).
  DcmReference reference_at(double t_s) const;
  bool com_shift_running(double t_s) const { return com_shift_.active && t_s < com_shift_.t2_s; }
  void start_swing(double t_s);
  bool swinging(Side s) const;
  // The foot a new velocity or goal plan lifts first. In double support (and toe-off) the front
  // step's: the weight is already shifting onto the other foot for its liftoff. In single
  // support the one not swinging (the swing step is kept): the feet alternate. Empty when
  // standing or stopping.
  std::optional<Side> committed_lead() const;
  // A final correction's pair of steps is halved at most this often to fit the stepping limits.
  static constexpr int kFinalHalvings = 4;
  QueueResult accept(const QueueResult& r);
  Pose2 stance_target(int i, double t_s, double* z_m) const;
  // Toe-off. The pelvis at t_s predicted from the plan (end of a double support).
  Eigen::Isometry3d predicted_pelvis(double t_s) const;
  // Whether leg `side` would be within the margin of a knee / ankle pitch limit (or out of reach)
  // with the pelvis at world_T_pelvis and its foot on its anchor (at t_s) pitched by pitch_rad
  // about the toe line.
  bool leg_at_limit(Side side, const Eigen::Isometry3d& world_T_pelvis, double t_s,
                    double pitch_rad) const;
  // Smallest pitch in [0, max_pitch_rad] that keeps the leg off its limits there.
  double toe_off_pitch(Side side, const Eigen::Isometry3d& world_T_pelvis, double t_s) const;
  // The commanded toe pitch of foot i at t (0: flat) and its rate.
  double toe_pitch(int i, double t_s, double* rate_radps) const;
  // Trajectory following at a double support (Algorithm 1).
  void correct_trajectory(double t_s, const WalkingFsmOutput& fo);
  // Trajectory following standing after the plan: the final correction (two steps in place).
  void final_correction(double t_s);
  // Whether the reference's ZMP stays in the support polygon of each planned phase over
  // [t_s, t_end_s]: both current feet before the front step's liftoff, the stance foot during
  // its swing, the stance foot and the front step's target after its touchdown.
  bool reference_zmp_supported(double t_s, double t_end_s) const;

  WalkingControllerParams params_;
  int n_;
  double mass_kg_;
  double gravity_mps2_;
  StateEstimator estimator_;
  FallDetector fall_;
  FootstepQueue queue_;
  DcmPlanner planner_;
  DcmStabilizer stabilizer_;
  CopAdmittance admittance_;
  SwingTrajectory swing_;
  WalkingFsm fsm_;
  WholeBodyReference whole_body_;
  PoseHistory history_;
  LocalizationGate gate_;
  TrajectoryCorrection correction_;
  int localization_frame_ = -1;      // in the estimator's model
  std::array<int, 2> sole_frame_{};  // in the estimator's model
  // queued = estimator_T_plan_ . original plan (the corrections applied since the last command).
  Pose2 estimator_T_plan_{};
  // Eq. 7 offsets (corrected - original target: x, y, yaw) of the next two queued steps, and of
  // the swing in progress.
  std::array<Pose2, 2> pending_offset_{};
  Pose2 swing_offset_{};
  // The CoM share of the correction in progress (Eq. 6, 7): reference = plan + Delta(t) -
  // delta_m, Delta rising from 0 at t1 to delta_m at t2, the plan made over the corrected steps
  // from a start moved by delta_m and with the feet not yet corrected moved by dx (so that it is
  // the original plan moved by the correction). Over once t >= t2 (the offset is then zero).
  struct ComShift {
    bool active = false;
    double t1_s = 0.0, t2_s = 0.0;
    Eigen::Vector2d delta_m = Eigen::Vector2d::Zero();
    Pose2 dx{};
    std::array<bool, 2> uncorrected{};  // by Side: the foot has not landed corrected yet
  };
  ComShift com_shift_{};
  bool com_shift_cancel_ = false;  // a new plan: the next replan ends the shift seamlessly
  DisturbanceMonitor balance_;

  bool initialised_ = false;
  double last_t_s_ = 0.0;
  bool stop_requested_ = false;
  bool fault_reset_requested_ = false;
  bool replan_requested_ = false;
  Side swing_side_ = Side::kLeft;
  double swing_t0_s_ = 0.0;
  Footstep nominal_swing_{};     // the swing's step as planned (step adjustment moves from it)
  bool swing_adjusted_ = false;  // this swing was retargeted (counted once)
  bool swing_refused_ = false;   // an adjustment of this swing was refused (counted once)
  Eigen::Vector2d com_cmd_ = Eigen::Vector2d::Zero();  // LIPM command state
  Eigen::Vector2d com_cmd_vel_ = Eigen::Vector2d::Zero();
  std::array<Eigen::Vector3d, 2> last_sole_p_{};  // last commanded sole positions (world)
  std::array<double, 2> last_sole_yaw_{};
  std::array<Eigen::Vector3d, 2> td_offset_p_{};  // touchdown blend: commanded - anchor
  std::array<double, 2> td_offset_yaw_{};
  std::array<double, 2> td_time_s_{};
  std::array<double, 2> swing_weight_{};  // 0 stance gains .. 1 swing gains
  std::array<bool, 2> landing_{};  // step ended by the heel-strike timeout, not yet in contact
  Eigen::Vector3d attitude_integral_ = Eigen::Vector3d::Zero();
  // Toe-off: the foot's pitch rises on [toe_t0_s_, toe_t1_s_] to toe_pitch_end_rad_ (while
  // toe_off_), then falls from toe_release_pitch_rad_ over toe_release_s_ from toe_release_t0_s_.
  bool toe_off_ = false;
  int toe_foot_ = 0;
  double toe_t0_s_ = 0.0;
  double toe_t1_s_ = 0.0;
  double toe_pitch_end_rad_ = 0.0;
  double toe_pitch_floor_rad_ = 0.0;  // needed at the last commanded pelvis
  double toe_release_t0_s_ = 0.0;
  double toe_release_s_ = 0.0;
  double toe_release_pitch_rad_ = 0.0;
  double init_t_s_ = 0.0;
  double init_com_height_m_ = 0.5;
  std::optional<Pose2> planned_final_base_;
  bool recovering_ = false;  // the queued steps are recovery steps (until standing again)
  // The final correction: armed by a new plan, the corrective pairs taken since, and since when
  // the robot stands (the estimates after it describe a standing robot).
  bool final_armed_ = false;
  int final_corrections_ = 0;
  double standing_since_s_ = 0.0;
  double recovery_transfer_s_ = 0.0;
  Eigen::Vector2d disturbance_m_ = Eigen::Vector2d::Zero();
  SteppingDecision last_recovery_{};
  // The commanded waist sway and its axis (the stance frame's y at the command, world).
  bool sway_active_ = false;
  WaistSway sway_{};
  Eigen::Vector2d sway_axis_ = Eigen::Vector2d::UnitY();
  PitchRoll attitude_filtered_{};  // the IMU pitch and roll, averaged (COMAN A3)
  WalkingStats stats_{};
  double dcm_sq_sum_ = 0.0;
  WholeBodyTarget target_{};
  WalkingOutput out_{};
};

}  // namespace stride::control
