#include "stride/firmware/walking_controller_adapter.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

namespace stride::firmware {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool finite(const Pose2d& p) {
  return std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.yaw_rad);
}

control::Pose2 to_control(const Pose2d& p) { return {p.x_m, p.y_m, p.yaw_rad}; }

double min_jerk(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
}

std::vector<std::string> joint_names(const RobotConfig& robot) {
  std::vector<std::string> names;
  for (const JointConfig& j : robot.joints) names.push_back(j.name);
  return names;
}

PostureHoldConfig with_ramp(PostureHoldConfig c, double ramp_s) {
  c.ramp_time_s = ramp_s;
  return c;
}

}  // namespace

WalkingControllerAdapter::WalkingControllerAdapter(const RobotConfig& robot,
                                                   const ControlConfig& control,
                                                   const PostureHoldConfig& startup)
    : n_(robot.joints.size()),
      control_(control),
      model_(control::RobotModel::from_urdf_file(robot.urdf.string(), joint_names(robot))),
      com_offset_(control.com_offset),
      startup_(startup),
      // Bringing the robot up again after damping always ramps, from wherever it then is.
      recovery_(with_ramp(startup, std::max(robot.posture_hold.ramp_time_s, 1.0))),
      hold_(&startup_) {
  if (n_ > hal::kMaxJoints) throw std::invalid_argument("walking controller: too many joints");
  for (const JointConfig& j : robot.joints) {
    limits_.push_back(j.limits);
    ranges_.push_back(j.ranges);
  }
  for (std::size_t i = 0; i < robot.ft_sensors.size(); ++i) {
    const std::string& name = robot.ft_sensors[i].name;
    if (name.rfind("l_", 0) == 0) ft_index_[0] = static_cast<int>(i);
    if (name.rfind("r_", 0) == 0) ft_index_[1] = static_cast<int>(i);
  }
  if (ft_index_[0] < 0 || ft_index_[1] < 0) {
    throw std::runtime_error(
        "walking controller: needs two foot F/T sensors named l_* and r_* in ft_sensors");
  }
  if (!robot.imu) throw std::runtime_error("walking controller: needs an imu");
  walking_ = std::make_unique<control::WalkingController>(model_, control_.walking);
  {
    const control::StateEstimatorParams& e = control_.walking.estimator;
    control::WeightSupportParams wp = control_.weight_support;
    wp.foot_length_m = e.foot_length_m;
    wp.foot_width_m = e.foot_width_m;
    support_ = std::make_unique<control::WeightSupport>(
        model_, std::array<std::string_view, 2>{e.frames.sole[0], e.frames.sole[1]}, e.frames.imu,
        wp);
  }
  input_.q_rad.setZero(static_cast<Eigen::Index>(n_));
  input_.dq_radps.setZero(static_cast<Eigen::Index>(n_));
  hold_command_.num_joints = n_;

  // Where the configured standing posture puts the feet (pelvis at the origin, level): what a
  // walking command is checked against before the controller runs.
  control::RobotModel m = model_;
  Eigen::VectorXd q(static_cast<Eigen::Index>(n_));
  for (std::size_t i = 0; i < n_; ++i) {
    q[static_cast<Eigen::Index>(i)] =
        i < startup.target_q_rad.size() ? startup.target_q_rad[i] : 0.0;
  }
  m.update(Eigen::Isometry3d::Identity(), q);
  for (int s = 0; s < 2; ++s) {
    const Eigen::Isometry3d& T = m.world_T_frame(m.require_frame(s == 0 ? "l_sole" : "r_sole"));
    predicted_feet_.of(static_cast<control::Side>(s)) = {
        T.translation().x(), T.translation().y(), std::atan2(T.linear()(1, 0), T.linear()(0, 0))};
  }
}

control::VelocityCommand WalkingControllerAdapter::velocity(const WalkVelocityCommand& v) const {
  // Open-ended (duration 0): walk a horizon of steps; the next command replans it, and the
  // supervisor's command watchdog sends Stand when the stream stops.
  const double d = v.duration_s > 0.0 ? v.duration_s : control_.open_velocity_horizon_s;
  return {v.vx_mps, v.vy_mps, v.wz_radps, d};
}

const char* WalkingControllerAdapter::reject(const char* why, const char** reason) {
  std::snprintf(reason_, sizeof reason_, "%s", why);
  if (reason) *reason = reason_;
  return reason_;
}

const char* WalkingControllerAdapter::reject_queue(const control::QueueResult& r,
                                                   const char** reason) {
  char buf[160];
  r.format(buf);
  std::snprintf(reason_, sizeof reason_, "infeasible plan: %s", buf);
  if (reason) *reason = reason_;
  return reason_;
}

bool WalkingControllerAdapter::validate_walk(const Command& command, const char** reason) {
  const control::SteppingLimitsParams& lim = control_.walking.limits;
  const control::StepTiming def = control_.walking.gait.default_timing;
  if (const auto* p = std::get_if<FootstepPlanCommand>(&command)) {
    if (p->num_steps == 0 || p->num_steps > kMaxPlanSteps) {
      reject("footstep plan: num_steps must be in [1, 64]", reason);
      return false;
    }
    if (!std::isfinite(p->step_duration_s) || !std::isfinite(p->double_support_s) ||
        p->step_duration_s < 0.0 || p->double_support_s < 0.0 || p->step_duration_s > 10.0) {
      reject("footstep plan: step_duration_s and double_support_s must be finite, in [0, 10] s",
             reason);
      return false;
    }
    const double ds = p->double_support_s > 0.0 ? p->double_support_s : def.double_support_s;
    const double step =
        p->step_duration_s > 0.0 ? p->step_duration_s : def.double_support_s + def.single_support_s;
    if (step - ds < lim.min_single_support_s) {
      reject(
          "footstep plan: the single support (step_duration_s - double_support_s) is shorter "
          "than the stepping limits' minimum",
          reason);
      return false;
    }
    for (std::size_t i = 0; i < p->num_steps; ++i) {
      if (!finite(p->steps[i].world_sole) || std::abs(p->steps[i].world_sole.yaw_rad) > kPi) {
        reject("footstep plan: a step pose is not finite or its yaw is outside [-pi, pi]", reason);
        return false;
      }
      steps_[i].side =
          p->steps[i].side == Side::kLeft ? control::Side::kLeft : control::Side::kRight;
      steps_[i].world_T_sole = to_control(p->steps[i].world_sole);
      steps_[i].timing = control::StepTiming{ds, step - ds};
    }
    return true;
  }
  if (const auto* v = std::get_if<WalkVelocityCommand>(&command)) {
    if (!std::isfinite(v->vx_mps) || !std::isfinite(v->vy_mps) || !std::isfinite(v->wz_radps) ||
        !std::isfinite(v->duration_s)) {
      reject("walk velocity: not finite", reason);
      return false;
    }
    if (std::abs(v->vx_mps) > 1.0 || std::abs(v->vy_mps) > 1.0 || std::abs(v->wz_radps) > 2.0) {
      reject("walk velocity: |vx|, |vy| must be <= 1 m/s and |wz| <= 2 rad/s", reason);
      return false;
    }
    if (v->duration_s < 0.0 || v->duration_s > 600.0) {
      reject("walk velocity: duration_s must be in [0, 600] s", reason);
      return false;
    }
    return true;
  }
  if (const auto* g = std::get_if<GoalCommand>(&command)) {
    if (!finite(g->world_goal) || std::abs(g->world_goal.yaw_rad) > kPi) {
      reject("goal: not finite or yaw outside [-pi, pi]", reason);
      return false;
    }
    if (std::hypot(g->world_goal.x_m, g->world_goal.y_m) > 50.0) {
      reject("goal: farther than 50 m from the world origin", reason);
      return false;
    }
    return true;
  }
  reject("not a walking command", reason);
  return false;
}

bool WalkingControllerAdapter::apply_walk(const Command& command, const char** reason) {
  control::QueueResult r{control::QueueStatus::kBadCommand};
  if (const auto* p = std::get_if<FootstepPlanCommand>(&command)) {
    r = walking_->command_footsteps({steps_.data(), p->num_steps});
  } else if (const auto* v = std::get_if<WalkVelocityCommand>(&command)) {
    r = walking_->command_velocity(velocity(*v));
  } else if (const auto* g = std::get_if<GoalCommand>(&command)) {
    r = walking_->command_goal(to_control(g->world_goal), control_.goal_path);
  }
  if (!r.ok()) {
    reject_queue(r, reason);
    return false;
  }
  return true;
}

bool WalkingControllerAdapter::submit(std::int64_t /*now_ns*/, const Command& command,
                                      const char** reason) {
  if (reason) *reason = nullptr;
  if (std::holds_alternative<ArmCommand>(command) ||
      std::holds_alternative<StandCommand>(command)) {
    if (mode_ == Mode::kDamping) {
      if (estop_latched_ && !std::holds_alternative<ArmCommand>(command)) {
        reject("e-stopped: only Arm leaves the e-stop", reason);
        return false;
      }
      estop_latched_ = false;
      left_T_right_valid_ = false;  // the feet may stand elsewhere by now
      recovery_.restart_ramp();
      hold_ = &recovery_;
      walking_->restart();
      mode_ = Mode::kStartup;
    } else if (std::holds_alternative<StandCommand>(command)) {
      pending_.reset();
      walking_->command_stop();
    }
    return true;
  }
  if (std::holds_alternative<DampCommand>(command) ||
      std::holds_alternative<EStopCommand>(command)) {
    if (mode_ != Mode::kDamping) ++damping_entries_;
    mode_ = Mode::kDamping;
    estop_latched_ = estop_latched_ || std::holds_alternative<EStopCommand>(command);
    pending_.reset();
    return true;
  }
  if (const auto* l = std::get_if<LocalizationPoseCommand>(&command)) {
    if (mode_ == Mode::kStartup || mode_ == Mode::kDamping || !walking_->initialised()) {
      reject("localization: the walking controller is not running", reason);
      return false;
    }
    control::LocalizationEstimate est;
    est.t_s = static_cast<double>(l->stamp_ns) * 1e-9;
    est.world_T_frame = to_control(l->world_frame_pose);
    est.covariance = l->covariance;
    const control::LocalizationVerdict v = walking_->command_localization(est);
    if (control::accepted(v)) return true;
    reject(control::to_string(v), reason);
    return false;
  }
  if (mode_ == Mode::kDamping) {
    reject("damping: send Arm (or Stand) first", reason);
    return false;
  }
  if (!validate_walk(command, reason)) return false;
  if (mode_ == Mode::kWalking && walking_->initialised()) return apply_walk(command, reason);

  // Not running yet: check against the feet of the standing posture, apply once it runs.
  control::FootstepQueue check(control::SteppingLimits(control_.walking.limits),
                               control_.walking.gait, predicted_feet_);
  control::QueueResult r;
  if (const auto* p = std::get_if<FootstepPlanCommand>(&command)) {
    r = check.replace({steps_.data(), p->num_steps});
  } else if (const auto* v = std::get_if<WalkVelocityCommand>(&command)) {
    r = check.plan_velocity(velocity(*v));
  } else if (const auto* g = std::get_if<GoalCommand>(&command)) {
    r = check.plan_goal(to_control(g->world_goal), control_.goal_path);
  }
  if (!r.ok()) {
    reject_queue(r, reason);
    return false;
  }
  pending_ = command;
  return true;
}

void WalkingControllerAdapter::fill_input(std::int64_t now_ns, const hal::RobotState& state) {
  input_.t_s = static_cast<double>(now_ns) * 1e-9;
  bool ok = state.num_joints >= n_;
  for (std::size_t i = 0; i < n_ && ok; ++i) {
    const hal::JointState& j = state.joints[i];
    ok = j.valid;
    input_.q_rad[static_cast<Eigen::Index>(i)] = j.q_rad;
    input_.dq_radps[static_cast<Eigen::Index>(i)] = j.dq_radps;
  }
  input_.joints_valid = ok;
  const hal::ImuState& imu = state.imu;
  input_.imu.valid = imu.valid;
  input_.imu.world_q_imu = Eigen::Quaterniond(imu.world_q_imu_wxyz[0], imu.world_q_imu_wxyz[1],
                                              imu.world_q_imu_wxyz[2], imu.world_q_imu_wxyz[3]);
  input_.imu.gyro_imu_radps =
      Eigen::Vector3d(imu.gyro_radps[0], imu.gyro_radps[1], imu.gyro_radps[2]);
  for (int s = 0; s < 2; ++s) {
    const std::size_t k = static_cast<std::size_t>(ft_index_[s]);
    control::FtInput& f = input_.ft[s];
    if (k >= state.num_ft) {
      f.valid = false;
      continue;
    }
    const hal::FtState& ft = state.ft[k];
    f.valid = ft.valid;
    f.force_N = Eigen::Vector3d(ft.force_N[0], ft.force_N[1], ft.force_N[2]);
    f.torque_Nm = Eigen::Vector3d(ft.torque_Nm[0], ft.torque_Nm[1], ft.torque_Nm[2]);
  }
}

void WalkingControllerAdapter::record_feet(bool both_down, bool all_fresh) {
  // A foot that leaves the ground takes the record with it: it lands elsewhere.
  if (!both_down) left_T_right_valid_ = false;
  if (!both_down || !all_fresh || !support_ || !input_.joints_valid) return;
  left_T_right_sole_ = support_->left_T_right_sole(input_.q_rad);
  left_T_right_valid_ = true;
}

bool WalkingControllerAdapter::weight_support(const hal::RobotState& state,
                                              const SupervisedController::SensorTrust& trust,
                                              std::span<double> tau_Nm) {
  if (tau_Nm.size() < n_) return false;
  // The walking controller's own sensor input (it does not step while the supervisor damps).
  fill_input(state.stamp_ns, state);
  const bool imu_ok = trust.imu && input_.imu.valid;
  const std::uint64_t lost = trust.lost_joints;
  std::array<bool, 2> foot_ft_ok{};
  for (int s = 0; s < 2; ++s) foot_ft_ok[s] = trust.ft_trusted(ft_index_[s]) && input_.ft[s].valid;
  bool ft_ok = foot_ft_ok[0] && foot_ft_ok[1];
  if (!input_.joints_valid) return false;
  control::JointSet unknown = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    // A joint whose replies stopped: its position is old and its drive is about to go limp.
    if (state.joints[i].missed_reads <= kSupportMissedReadsMax) continue;
    const control::JointSet bit = control::joint_bit(static_cast<int>(i));
    if ((lost & bit) == 0 || bit == 0) return false;
    unknown |= bit;
    input_.dq_radps[static_cast<Eigen::Index>(i)] = 0.0;
  }
  std::array<double, 2> fz_N{input_.ft[0].force_N.z(), input_.ft[1].force_N.z()};
  if (unknown != 0 && foot_ft_ok[0] != foot_ft_ok[1]) {
    // A bus that goes down takes a lower leg's drives and its foot's F/T sensor together, and the
    // feet's heights need the very positions that stopped coming. What the sound foot does not
    // carry of the weight, the other does (at rest; the loads only decide which feet touch).
    const int sound = foot_ft_ok[0] ? 0 : 1;
    const double weight_N = model_.total_mass() * model_.gravity().norm();
    fz_N[1 - sound] = std::max(0.0, weight_N - fz_N[sound]);
    ft_ok = true;
  }
  // The kinematics stand in for one sensor, using the other.
  if (!imu_ok && !ft_ok) return false;
  Eigen::Map<Eigen::VectorXd> tau(tau_Nm.data(), static_cast<Eigen::Index>(n_));
  control::SoleContacts contacts;
  Eigen::Quaterniond world_q_imu = input_.imu.world_q_imu;
  if (ft_ok) {
    // With positions that stopped coming, a foot counts while it touches: the chain through it
    // holds, and sparing the dead joint may need it to carry again (measured: a silent hip pitch,
    // ankle pitch or roll just after a touchdown, 1.31 m/s when a foot below contact_min_N ended
    // the support, 0.51 m/s held).
    contacts =
        unknown != 0 ? support_->contacts_touching(fz_N) : support_->contacts_from_loads(fz_N);
  } else {
    contacts = support_->contacts_from_kinematics(input_.q_rad, world_q_imu);
  }
  const bool both_down = contacts.loaded[0] && contacts.loaded[1];
  record_feet(both_down, unknown == 0);
  if (unknown != 0 && !find_unknown(unknown, ft_ok, both_down, fz_N, contacts)) return false;
  if (!imu_ok) world_q_imu = support_->attitude_with_sole_level(input_.q_rad, contacts.still);
  return support_
      ->compute_with_contacts(input_.q_rad, input_.dq_radps, world_q_imu, contacts,
                              com_offset_.offset_heading_m(), tau, lost)
      .ok;
}

bool WalkingControllerAdapter::find_unknown(control::JointSet unknown, bool ft_ok, bool both_down,
                                            const std::array<double, 2>& fz_N,
                                            control::SoleContacts& contacts) {
  // Positions that stopped coming, all in one leg. With both feet down: from the closed chain
  // through the ground, the feet where they were since every joint last answered; for a foot
  // that landed since (its load measured: the soles' heights would come from the very positions
  // sought), from the ground the other foot stands on.
  const int dead = support_->leg_of(unknown);
  if (dead < 0) return false;
  if (both_down && left_T_right_valid_) {
    return support_->fit_unknown_by_closure(input_.q_rad, left_T_right_sole_, unknown);
  }
  if (both_down && ft_ok && support_->fit_unknown_by_ground(input_.q_rad, unknown)) return true;
  // Otherwise the robot can be carried only on the other leg, every joint of which answers, while
  // the dead leg carries nothing (a swing leg, or one that landed on an edge): its positions as
  // last measured only place its mass. Measured over a walk's phases (the long sweep
  // supervisor_open_ground_dead_drive_sweep, silent drives): mean descent 0.92 -> 0.85 m/s, 34
  // of 108 cases better and 6 worse. A dead joint in the leg that carries cannot be spared on
  // one foot: the support refuses. The sole lying level (the IMU's attitude) was tried as a
  // stand-in for such a leg's position and dropped robots faster than damping alone (1.71 m/s
  // against 1.19, a silent ankle pitch mid-step).
  if (!ft_ok || !contacts.loaded[1 - dead] || support_->contacts_from_loads(fz_N).loaded[dead]) {
    return false;
  }
  contacts.loaded[dead] = false;
  contacts.still = 1 - dead;
  return true;
}

void WalkingControllerAdapter::learn_com_offset(std::int64_t now_ns, bool standing) {
  const control::EstimatedState& e = walking_->estimate();
  const double dt_s =
      com_offset_last_ns_ >= 0 ? 1e-9 * static_cast<double>(now_ns - com_offset_last_ns_) : 0.0;
  com_offset_last_ns_ = now_ns;
  // Standing only: while walking the ZMP also carries the CoM's accelerations.
  if (!standing || !e.valid || !e.zmp_valid) return;
  com_offset_.update(e.zmp_m, e.com_m.head<2>(), e.com_velocity_mps.head<2>(),
                     e.base_pose().yaw_rad, e.feet[0].contact() && e.feet[1].contact(), dt_s);
}

bool WalkingControllerAdapter::ready_to_walk(const hal::RobotState& /*state*/) const {
  if (!input_.joints_valid || !input_.imu.valid) return false;
  // Both feet carry a good part of the weight: standing on the ground, not hanging.
  const double share_N = 0.25 * model_.total_mass() * model_.gravity().norm();
  for (const control::FtInput& f : input_.ft) {
    if (!f.valid || !(f.force_N.z() > share_N)) return false;
  }
  return true;
}

void WalkingControllerAdapter::damping_command(const hal::RobotState& state,
                                               hal::RobotCommand& command) const {
  for (std::size_t i = 0; i < n_ && i < command.num_joints; ++i) {
    hal::JointCommand& c = command.joints[i];
    c = {};
    c.request = hal::DriveRequest::kCommand;
    c.q_rad = state.joints[i].valid ? state.joints[i].q_rad : 0.0;
    c.kd_Nm_s_per_rad = control_.damping_kd_Nm_s_per_rad;
    clamp_into(i, c);
  }
}

void WalkingControllerAdapter::clamp_into(std::size_t j, hal::JointCommand& c) const {
  const JointLimits& l = limits_[j];
  const hal::MitRanges& r = ranges_[j];
  auto fin = [](double x) { return std::isfinite(x) ? x : 0.0; };
  c.q_rad = std::clamp(fin(c.q_rad), l.position_min_rad, l.position_max_rad);
  c.dq_radps = std::clamp(fin(c.dq_radps), -l.velocity_max_radps, l.velocity_max_radps);
  c.dq_radps = std::clamp(c.dq_radps, r.v_min_radps, r.v_max_radps);
  c.kp_Nm_per_rad = std::clamp(fin(c.kp_Nm_per_rad), r.kp_min, r.kp_max);
  c.kd_Nm_s_per_rad = std::clamp(fin(c.kd_Nm_s_per_rad), r.kd_min, r.kd_max);
  c.tau_ff_Nm = std::clamp(fin(c.tau_ff_Nm), -l.effort_max_Nm, l.effort_max_Nm);
}

void WalkingControllerAdapter::step(std::int64_t now_ns, const hal::RobotState& state,
                                    hal::RobotCommand& command) {
  fill_input(now_ns, state);
  const std::size_t n = std::min(n_, command.num_joints);
  // Set again by limit_speed() when this cycle sends the walking command; every other command
  // (damping, the posture hold) leaves the speed limit nothing to start from.
  const std::int64_t last_q_cmd_ns = std::exchange(last_q_cmd_ns_, -1);

  if (mode_ == Mode::kDamping) {
    damping_command(state, command);
    return;
  }
  if (mode_ == Mode::kStartup) {
    hold_->step(now_ns, state, command);
    if (hold_->phase() == PostureHold::Phase::kHolding && ready_to_walk(state)) {
      mode_ = Mode::kBlend;
      blend_start_ns_ = now_ns;
    }
    return;
  }
  if (mode_ == Mode::kWalking && pending_ && walking_->initialised()) {
    const char* why = nullptr;
    if (!apply_walk(*pending_, &why)) ++late_rejections_;
    pending_.reset();
  }

  hold_->step(now_ns, state, hold_command_);
  const control::WalkingOutput& out = walking_->step(input_);
  learn_com_offset(now_ns, out.state == control::WalkingState::kStanding);
  // Where the feet stand from each other, for a position that may stop coming (weight_support).
  bool all_fresh = true;
  for (std::size_t i = 0; i < n_; ++i) all_fresh = all_fresh && state.joints[i].missed_reads == 0;
  const control::EstimatedState& e = walking_->estimate();
  record_feet(e.valid && e.feet[0].contact() && e.feet[1].contact(), all_fresh);
  if (out.damping) {
    ++damping_entries_;
    mode_ = Mode::kDamping;
    damping_command(state, command);
    return;
  }
  double s = 1.0;
  if (mode_ == Mode::kBlend) {
    s = min_jerk(static_cast<double>(now_ns - blend_start_ns_) * 1e-9 /
                 std::max(control_.startup_blend_s, 1e-3));
    if (s >= 1.0) mode_ = Mode::kWalking;
  }
  if (!out.valid) s = 0.0;  // no estimate this cycle: the posture hold's targets
  const control::JointTargets& jt = out.joints;
  for (std::size_t i = 0; i < n; ++i) {
    const hal::JointCommand& h = hold_command_.joints[i];
    hal::JointCommand& c = command.joints[i];
    const auto k = static_cast<Eigen::Index>(i);
    c.request = hal::DriveRequest::kCommand;
    c.q_rad = (1.0 - s) * h.q_rad + s * jt.q_rad[k];
    c.dq_radps = (1.0 - s) * h.dq_radps + s * jt.dq_radps[k];
    c.kp_Nm_per_rad = (1.0 - s) * h.kp_Nm_per_rad + s * jt.kp_Nm_per_rad[k];
    c.kd_Nm_s_per_rad = (1.0 - s) * h.kd_Nm_s_per_rad + s * jt.kd_Nm_s_per_rad[k];
    c.tau_ff_Nm = (1.0 - s) * h.tau_ff_Nm + s * jt.tau_ff_Nm[k];
    clamp_into(i, c);
  }
  limit_speed(now_ns, last_q_cmd_ns, state, command, n);
}

void WalkingControllerAdapter::limit_speed(std::int64_t now_ns, std::int64_t last_q_cmd_ns,
                                           const hal::RobotState& state, hal::RobotCommand& command,
                                           std::size_t n) {
  // A long gap (the loop stalled) allows as much motion as its length, up to 0.1 s of it: a
  // target held back over a long stall would only lag further.
  constexpr double kMaxGap_s = 0.1;
  const bool have_last = last_q_cmd_ns >= 0;
  const double dt_s =
      have_last ? std::clamp(1e-9 * static_cast<double>(now_ns - last_q_cmd_ns), 0.0, kMaxGap_s)
                : 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    hal::JointCommand& c = command.joints[i];
    if (have_last) {
      const double v = kCommandSpeedFraction * limits_[i].velocity_max_radps;
      const double dq = v * dt_s;
      c.q_rad = std::clamp(c.q_rad, last_q_cmd_rad_[i] - dq, last_q_cmd_rad_[i] + dq);
      c.dq_radps = std::clamp(c.dq_radps, -v, v);
      // A joint already past that speed is driven no faster: no feedforward and no target ahead
      // of it in the direction it moves, so that only the damping towards the limited speed acts.
      // The recovery step's swing knee (kCommandSpeedFraction) was pushed past its limit by its
      // feedforward (13 N m) and by a target still 0.03 rad ahead while both moved at the
      // limited speed.
      const hal::JointState& js = state.joints[i];
      if (js.valid && std::isfinite(js.dq_radps) && std::isfinite(js.q_rad) &&
          std::abs(js.dq_radps) > v) {
        if (c.tau_ff_Nm * js.dq_radps > 0.0) c.tau_ff_Nm = 0.0;
        if ((c.q_rad - js.q_rad) * js.dq_radps > 0.0) c.q_rad = js.q_rad;
      }
    }
    last_q_cmd_rad_[i] = c.q_rad;
  }
  last_q_cmd_ns_ = now_ns;
}

void WalkingControllerAdapter::fill_report(ControllerReport& report) const {
  const control::WalkingStats st = walking_->stats();
  report.steps_taken = st.steps_taken;
  if (const auto& p = walking_->planned_final_base()) {
    report.planned_final_base = Pose2d{p->x_m, p->y_m, p->yaw_rad};
  }
  if (st.dcm_samples > 0) report.dcm_error_rms_m = st.dcm_error_rms_m;
  report.fsm_transitions = st.fsm_transitions;
  report.step_adjustments = st.step_adjustments;
  report.corrections = st.corrections;
  const control::CorrectionStats& cs = walking_->trajectory_correction().stats();
  const control::LocalizationGateStats& gs = walking_->localization_gate().stats();
  ControllerReport::TrajectoryFollowing tf;
  tf.corrections_applied = cs.applied;
  tf.corrections_bounded = cs.bounded;
  tf.rejected_no_estimate = cs.no_estimate;
  tf.rejected_infeasible = cs.infeasible;
  tf.rejected_inward = cs.inward;
  tf.rejected_zmp = cs.zmp_outside;
  tf.within_deadband = cs.within_deadband;
  tf.estimates_accepted = gs.accepted;
  tf.estimates_slip_accepted = gs.slips_accepted;
  tf.estimates_outlier = gs.outliers;
  tf.estimates_stale = gs.stale;
  tf.estimates_not_finite = gs.not_finite;
  tf.estimates_bad_covariance = gs.bad_covariance;
  if (const control::CorrectionRecord* last = walking_->trajectory_correction().last()) {
    tf.last_t_s = last->t_s;
    tf.last_error = Pose2d{last->error.x_m, last->error.y_m, last->error.yaw_rad};
    tf.last_applied = Pose2d{last->applied.x_m, last->applied.y_m, last->applied.yaw_rad};
    tf.last_bounded = last->bounded;
    tf.last_outcome = control::to_string(last->outcome);
  }
  report.trajectory_following = tf;
  report.faults = st.faults + late_rejections_;
}

}  // namespace stride::firmware
