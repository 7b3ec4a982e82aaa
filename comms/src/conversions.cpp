#include "stride/comms/conversions.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace stride::comms {
namespace {

namespace msg = stride_msgs::msg;

msg::Pose2D to_pose(const Pose2Snapshot& p) {
  msg::Pose2D m;
  m.x_m(p.x_m);
  m.y_m(p.y_m);
  m.yaw_rad(p.yaw_rad);
  return m;
}

firmware::Pose2d from_pose(const msg::Pose2D& p) { return {p.x_m(), p.y_m(), p.yaw_rad()}; }

msg::Pose2D to_pose(const firmware::Pose2d& p) {
  msg::Pose2D m;
  m.x_m(p.x_m);
  m.y_m(p.y_m);
  m.yaw_rad(p.yaw_rad);
  return m;
}

void foot_to_msg(const FootSnapshot& f, msg::FootState& m) {
  m.contact(f.contact);
  m.anchored(f.anchored);
  m.sole_position_m(f.sole_position_m);
  m.sole_yaw_rad(f.sole_yaw_rad);
  m.weight(f.weight);
  m.fz_n(f.fz_N);
  m.force_n(f.force_N);
  m.torque_nm(f.torque_Nm);
  m.cop_valid(f.cop_valid);
  m.cop_m(f.cop_m);
}

}  // namespace

builtin_interfaces::msg::Time to_time(std::int64_t t_ns) {
  // Floor division, so that nanosec stays in [0, 1e9) for negative times too (ROS 2's rule).
  std::int64_t sec = t_ns / 1'000'000'000;
  std::int64_t nsec = t_ns % 1'000'000'000;
  if (nsec < 0) {
    nsec += 1'000'000'000;
    --sec;
  }
  builtin_interfaces::msg::Time t;
  t.sec(static_cast<std::int32_t>(std::clamp<std::int64_t>(sec, INT32_MIN, INT32_MAX)));
  t.nanosec(static_cast<std::uint32_t>(nsec));
  return t;
}

std::int64_t to_ns(const builtin_interfaces::msg::Time& t) {
  return static_cast<std::int64_t>(t.sec()) * 1'000'000'000 +
         static_cast<std::int64_t>(t.nanosec());
}

void set_header(std_msgs::msg::Header& h, std::int64_t stamp_ns, const char* frame_id) {
  h.stamp(to_time(stamp_ns));
  if (h.frame_id() != frame_id) h.frame_id(frame_id);
}

void to_msg(const TelemetrySnapshot& s, std::span<const std::string> joint_names,
            msg::JointStates& m) {
  set_header(m.header(), s.stamp_ns, "");
  m.cycle(s.cycle);
  const std::size_t n = std::min<std::size_t>(s.num_joints, kMaxSnapshotJoints);
  m.joints().resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const JointSnapshot& j = s.joints[i];
    msg::JointDriveState& d = m.joints()[i];
    if (i < joint_names.size()) {
      if (d.name() != joint_names[i]) d.name(joint_names[i]);
    } else {
      d.name("joint" + std::to_string(i));
    }
    d.valid(j.valid);
    d.fresh(j.fresh);
    d.position_rad(j.position_rad);
    d.velocity_radps(j.velocity_radps);
    d.torque_nm(j.torque_Nm);
    d.has_temperature(j.has_temperature);
    d.temperature_degc(j.temperature_C);
    d.drive_error(j.drive_error);
    d.age_ns(j.age_ns);
    d.missed_reads(j.missed_reads);
    d.rejected_frames(j.rejected_frames);
    d.request(j.request);
    d.position_cmd_rad(j.position_cmd_rad);
    d.velocity_cmd_radps(j.velocity_cmd_radps);
    d.kp_nm_per_rad(j.kp_Nm_per_rad);
    d.kd_nm_s_per_rad(j.kd_Nm_s_per_rad);
    d.torque_ff_nm(j.torque_ff_Nm);
  }
}

void to_msg(const TelemetrySnapshot& s, msg::Imu& m) {
  set_header(m.header(), s.stamp_ns, "");
  m.cycle(s.cycle);
  const ImuSnapshot& i = s.imu;
  m.valid(i.valid);
  m.fresh(i.fresh);
  m.orientation_wxyz(i.orientation_wxyz);
  m.angular_velocity_radps(i.angular_velocity_radps);
  m.linear_acceleration_mps2(i.linear_acceleration_mps2);
  m.age_ns(i.age_ns);
  m.missed_reads(i.missed_reads);
  m.rejected_frames(i.rejected_frames);
}

void to_msg(const TelemetrySnapshot& s, msg::EstimatorState& m) {
  set_header(m.header(), s.stamp_ns, "world");
  m.cycle(s.cycle);
  const EstimatorSnapshot& e = s.estimator;
  m.valid(e.valid);
  m.base_position_m(e.base_position_m);
  m.base_orientation_wxyz(e.base_orientation_wxyz);
  m.base_ground(to_pose(e.base_ground));
  m.base_velocity_mps(e.base_velocity_mps);
  m.base_angular_velocity_radps(e.base_angular_velocity_radps);
  m.com_m(e.com_m);
  m.com_velocity_mps(e.com_velocity_mps);
  m.omega_radps(e.omega_radps);
  m.dcm_m(e.dcm_m);
  m.zmp_valid(e.zmp_valid);
  m.zmp_m(e.zmp_m);
  m.total_fz_n(e.total_fz_N);
  m.tilt_rad(e.tilt_rad);
  m.yaw_correction_rad(e.yaw_correction_rad);
  for (std::size_t f = 0; f < 2; ++f) foot_to_msg(e.feet[f], m.feet()[f]);
}

void to_msg(const TelemetrySnapshot& s, msg::ControllerState& m) {
  set_header(m.header(), s.stamp_ns, "world");
  m.cycle(s.cycle);
  const ControllerSnapshot& c = s.controller;
  m.mode(c.mode);
  m.state(c.state);
  m.previous_state(c.previous_state);
  m.transitioned(c.transitioned);
  m.transitions(c.transitions);
  m.phase_start_s(c.phase_start_s);
  m.phase_end_s(c.phase_end_s);
  m.steps_taken(c.steps_taken);
  m.steps_queued(c.num_steps);
  m.step_adjustments(c.step_adjustments);
  m.corrections(c.corrections);
  m.replans(c.replans);
  m.output_valid(c.output_valid);
  m.falling(c.falling);
  m.dcm_ref_m(c.dcm_ref_m);
  m.dcm_ref_velocity_mps(c.dcm_ref_velocity_mps);
  m.cop_ref_m(c.cop_ref_m);
  m.com_ref_m(c.com_ref_m);
  m.zmp_desired_m(c.zmp_desired_m);
  m.zmp_saturated(c.zmp_saturated);
  m.dcm_error_m(c.dcm_error_m);
  m.com_command_m(c.com_command_m);
}

void to_msg(const TelemetrySnapshot& s, msg::FootstepQueue& m) {
  set_header(m.header(), s.stamp_ns, "world");
  m.cycle(s.cycle);
  const ControllerSnapshot& c = s.controller;
  m.revision(c.queue_revision);
  m.steps_taken(c.steps_taken);
  const std::size_t n = std::min<std::size_t>(c.num_steps, kMaxSnapshotSteps);
  m.steps().resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const StepSnapshot& st = c.steps[i];
    msg::QueuedFootstep& q = m.steps()[i];
    q.number(c.steps_taken + i);
    q.side(st.side);
    q.x_m(st.pose.x_m);
    q.y_m(st.pose.y_m);
    q.yaw_rad(st.pose.yaw_rad);
    q.double_support_s(st.double_support_s);
    q.single_support_s(st.single_support_s);
  }
}

void to_msg(const TelemetrySnapshot& s, msg::SupervisorState& m) {
  set_header(m.header(), s.stamp_ns, "");
  m.cycle(s.cycle);
  const SupervisorSnapshot& v = s.supervisor;
  m.state(v.state);
  m.active_issue(v.active_issue);
  m.fault_count(v.fault_count);
  m.arm_requests(v.arm_requests);
  m.arms_refused(v.arms_refused);
  m.arms_completed(v.arms_completed);
  m.commands_forwarded(v.commands_forwarded);
  m.commands_rejected(v.commands_rejected);
  m.watchdog_stops(v.watchdog_stops);
  m.setpoints_clamped(v.setpoints_clamped);
  m.drive_gaps(v.drive_gaps);
  m.supported_damping_cycles(v.supported_damping_cycles);
}

void to_msg(const TelemetrySnapshot& s, std::int64_t compute_max_ns,
            std::int64_t wake_latency_max_ns, msg::CycleTiming& m) {
  set_header(m.header(), s.stamp_ns, "");
  m.cycle(s.cycle);
  const TimingSnapshot& t = s.timing;
  m.period_ns(t.period_ns);
  m.compute_ns(t.compute_ns);
  m.wake_latency_ns(t.wake_latency_ns);
  m.deadline_missed(t.deadline_missed);
  m.deadline_misses(t.deadline_misses);
  m.consecutive_misses(t.consecutive_misses);
  m.compute_max_ns(compute_max_ns);
  m.wake_latency_max_ns(wake_latency_max_ns);
  m.frames_sent(t.frames_sent);
  m.frames_dropped(t.frames_dropped);
  m.frames_received(t.frames_received);
}

void to_msg(const TelemetrySnapshot& s, const CorrectionSnapshot& c, msg::StepCorrection& m) {
  set_header(m.header(), s.stamp_ns, "world");
  m.cycle(s.cycle);
  m.kind(static_cast<std::uint8_t>(c.kind));
  m.step_number(c.step_number);
  m.side(c.side);
  m.steps_changed(c.steps_changed);
  m.before(to_pose(c.before));
  m.after(to_pose(c.after));
  m.shift_m(std::hypot(c.after.x_m - c.before.x_m, c.after.y_m - c.before.y_m));
  m.turn_rad(c.after.yaw_rad - c.before.yaw_rad);
  m.reason(c.reason != nullptr ? c.reason : "");
}

void to_msg(const TelemetrySnapshot& s, const FaultSnapshot& f, const std::string& description,
            msg::Fault& m) {
  set_header(m.header(), f.t_ns != 0 ? f.t_ns : s.stamp_ns, "");
  m.cycle(s.cycle);
  m.arm_refusal(f.arm_refusal);
  m.issue(f.issue);
  m.joint(f.joint);
  m.device(f.device);
  m.value(f.value);
  m.limit(f.limit);
  m.description(description);
}

// ---- commands

const char* to_command(const msg::ArmCommand& /*m*/, firmware::Command& out) {
  out = firmware::ArmCommand{};
  return nullptr;
}

const char* to_command(const msg::ModeCommand& m, firmware::Command& out) {
  namespace k = msg::ModeCommand_Constants;
  switch (m.mode()) {
    case k::STAND:
      out = firmware::StandCommand{};
      return nullptr;
    case k::DAMP:
      out = firmware::DampCommand{};
      return nullptr;
    case k::ESTOP:
      out = firmware::EStopCommand{};
      return nullptr;
    case k::WALK:
      return "mode walk: the firmware has no walk mode; walking starts with a walk_velocity, "
             "goal or footstep_plan command";
    default:
      return "unknown mode (expected STAND 1, WALK 2, DAMP 3 or ESTOP 4)";
  }
}

const char* to_command(const msg::WalkVelocityCommand& m, firmware::Command& out) {
  out = firmware::WalkVelocityCommand{m.vx_mps(), m.vy_mps(), m.wz_radps(), m.duration_s()};
  return nullptr;
}

const char* to_command(const msg::GoalCommand& m, firmware::Command& out) {
  out = firmware::GoalCommand{from_pose(m.goal())};
  return nullptr;
}

const char* to_command(const msg::FootstepPlanCommand& m, firmware::Command& out) {
  // The IDL bounds the sequence, but Fast CDR does not enforce a bound when it deserializes: a
  // sender with another IDL could send more.
  if (m.steps().size() > firmware::kMaxPlanSteps) {
    return "footstep plan: more than 64 steps";
  }
  firmware::FootstepPlanCommand p;
  p.num_steps = m.steps().size();
  for (std::size_t i = 0; i < p.num_steps; ++i) {
    const msg::Footstep& s = m.steps()[i];
    if (s.side() != msg::Footstep_Constants::LEFT && s.side() != msg::Footstep_Constants::RIGHT) {
      return "footstep plan: a step's side is neither LEFT 0 nor RIGHT 1";
    }
    p.steps[i].side =
        s.side() == msg::Footstep_Constants::LEFT ? firmware::Side::kLeft : firmware::Side::kRight;
    p.steps[i].world_sole = {s.x_m(), s.y_m(), s.yaw_rad()};
  }
  p.step_duration_s = m.step_duration_s();
  p.double_support_s = m.double_support_s();
  out = p;
  return nullptr;
}

const char* to_command(const msg::LocalizationPoseCommand& m, firmware::Command& out) {
  firmware::LocalizationPoseCommand l;
  l.stamp_ns = to_ns(m.header().stamp());
  l.world_frame_pose = from_pose(m.pose());
  l.covariance = m.covariance();
  out = l;
  return nullptr;
}

void to_msg(const firmware::WalkVelocityCommand& c, std::int64_t stamp_ns,
            msg::WalkVelocityCommand& m) {
  set_header(m.header(), stamp_ns, "");
  m.vx_mps(c.vx_mps);
  m.vy_mps(c.vy_mps);
  m.wz_radps(c.wz_radps);
  m.duration_s(c.duration_s);
}

void to_msg(const firmware::GoalCommand& c, std::int64_t stamp_ns, msg::GoalCommand& m) {
  set_header(m.header(), stamp_ns, "world");
  m.goal(to_pose(c.world_goal));
}

void to_msg(const firmware::FootstepPlanCommand& c, std::int64_t stamp_ns,
            msg::FootstepPlanCommand& m) {
  set_header(m.header(), stamp_ns, "world");
  const std::size_t n = std::min(c.num_steps, firmware::kMaxPlanSteps);
  m.steps().resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    msg::Footstep& s = m.steps()[i];
    s.side(c.steps[i].side == firmware::Side::kLeft ? msg::Footstep_Constants::LEFT
                                                    : msg::Footstep_Constants::RIGHT);
    s.x_m(c.steps[i].world_sole.x_m);
    s.y_m(c.steps[i].world_sole.y_m);
    s.yaw_rad(c.steps[i].world_sole.yaw_rad);
  }
  m.step_duration_s(c.step_duration_s);
  m.double_support_s(c.double_support_s);
}

void to_msg(const firmware::LocalizationPoseCommand& c, msg::LocalizationPoseCommand& m) {
  set_header(m.header(), c.stamp_ns, "world");
  m.pose(to_pose(c.world_frame_pose));
  m.covariance(c.covariance);
}

// ---- names

const char* mode_name(std::uint8_t mode) {
  namespace k = msg::ModeCommand_Constants;
  switch (mode) {
    case k::STAND:
      return "stand";
    case k::WALK:
      return "walk";
    case k::DAMP:
      return "damp";
    case k::ESTOP:
      return "estop";
    default:
      return "unknown";
  }
}

const char* walking_state_name(std::uint8_t state) {
  static constexpr const char* kNames[] = {"standing",       "double_support", "toe_off",
                                           "single_support", "heel_strike",    "stopping",
                                           "fault"};
  return state < std::size(kNames) ? kNames[state] : "unknown";
}

const char* supervisor_state_name(std::uint8_t state) {
  static constexpr const char* kNames[] = {
      "disarmed", "probing", "enabling",         "ramping",       "active",
      "damping",  "fault",   "shutdown_damping", "shutdown_exit", "off"};
  return state < std::size(kNames) ? kNames[state] : "unknown";
}

const char* issue_name(std::uint8_t issue) {
  static constexpr const char* kNames[] = {"none",
                                           "estop",
                                           "joint_silent",
                                           "drive_error",
                                           "over_temperature",
                                           "imu_stale",
                                           "ft_stale",
                                           "implausible_replies",
                                           "position_limit",
                                           "velocity_limit",
                                           "torque_limit",
                                           "fall",
                                           "tilt",
                                           "non_finite_state",
                                           "non_finite_estimate",
                                           "non_finite_command",
                                           "bus_error",
                                           "tx_dropped",
                                           "deadline_misses",
                                           "no_reply",
                                           "out_of_limits",
                                           "shutting_down"};
  return issue < std::size(kNames) ? kNames[issue] : "unknown";
}

}  // namespace stride::comms
