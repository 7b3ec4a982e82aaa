#include "stride/comms/snapshot_fill.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace stride::comms {
namespace {

static_assert(kMaxSnapshotJoints == hal::kMaxJoints);
static_assert(kMaxSnapshotSteps == control::FootstepQueue::kCapacity);

template <class V>
std::array<double, 3> arr3(const V& v) {
  return {v.x(), v.y(), v.z()};
}
template <class V>
std::array<double, 2> arr2(const V& v) {
  return {v.x(), v.y()};
}

double yaw_of(const Eigen::Matrix3d& r) { return std::atan2(r(1, 0), r(0, 0)); }

bool same_pose(const Pose2Snapshot& a, const Pose2Snapshot& b) {
  // Exact: the queue stores what it was given, so an unchanged step compares equal bit for bit.
  return a.x_m == b.x_m && a.y_m == b.y_m && a.yaw_rad == b.yaw_rad;
}

bool same_step(const StepSnapshot& a, const StepSnapshot& b) {
  return a.side == b.side && same_pose(a.pose, b.pose) &&
         a.double_support_s == b.double_support_s && a.single_support_s == b.single_support_s;
}

void fill_estimate(const control::EstimatedState& e, EstimatorSnapshot& o) {
  o.valid = e.valid;
  const Eigen::Vector3d p = e.world_T_pelvis.translation();
  const Eigen::Quaterniond q(e.world_T_pelvis.linear());
  o.base_position_m = arr3(p);
  o.base_orientation_wxyz = {q.w(), q.x(), q.y(), q.z()};
  const control::Pose2 g = e.base_pose();
  o.base_ground = {g.x_m, g.y_m, g.yaw_rad};
  o.base_velocity_mps = arr3(e.pelvis_velocity_mps);
  o.base_angular_velocity_radps = arr3(e.pelvis_angular_velocity_radps);
  o.com_m = arr3(e.com_m);
  o.com_velocity_mps = arr3(e.com_velocity_mps);
  o.omega_radps = e.omega_radps;
  o.dcm_m = arr2(e.dcm_m);
  o.zmp_valid = e.zmp_valid;
  o.zmp_m = arr2(e.zmp_m);
  o.total_fz_N = e.total_fz_N;
  o.tilt_rad = e.tilt_rad;
  o.yaw_correction_rad = e.yaw_correction_rad;
  for (std::size_t i = 0; i < 2; ++i) {
    const control::FootEstimate& f = e.feet[i];
    FootSnapshot& fo = o.feet[i];
    fo.contact = f.contact();
    fo.anchored = f.anchored;
    fo.sole_position_m = arr3(f.world_T_sole.translation());
    fo.sole_yaw_rad = yaw_of(f.world_T_sole.linear());
    fo.weight = f.weight;
    fo.fz_N = f.wrench.fz_N;
    fo.force_N = arr3(f.wrench.force_sole_N);
    fo.torque_Nm = arr3(f.wrench.torque_sole_Nm);
    fo.cop_valid = f.wrench.cop_valid;
    fo.cop_m = arr2(f.cop_world_m);
  }
}

}  // namespace

void fill_cycle(std::uint64_t cycle, const hal::RobotState& state, const hal::RobotCommand& command,
                const firmware::CycleReport& report, const firmware::CycleTiming& timing,
                std::int64_t period_ns, TelemetrySnapshot& s) noexcept {
  s.stamp_ns = state.stamp_ns;
  s.cycle = cycle;
  s.num_joints = static_cast<std::uint32_t>(std::min(state.num_joints, kMaxSnapshotJoints));
  for (std::size_t i = 0; i < s.num_joints; ++i) {
    const hal::JointState& j = state.joints[i];
    JointSnapshot& o = s.joints[i];
    o.valid = j.valid;
    o.fresh = j.fresh;
    o.position_rad = j.q_rad;
    o.velocity_radps = j.dq_radps;
    o.torque_Nm = j.tau_Nm;
    o.has_temperature = j.has_temperature;
    o.temperature_C = j.temperature_C;
    o.drive_error = j.drive_error;
    o.age_ns = j.age_ns;
    o.missed_reads = j.missed_reads;
    o.rejected_frames = j.rejected_frames;
    const hal::JointCommand& c = i < command.num_joints ? command.joints[i] : hal::JointCommand{};
    o.request = static_cast<std::uint8_t>(c.request);
    o.position_cmd_rad = c.q_rad;
    o.velocity_cmd_radps = c.dq_radps;
    o.kp_Nm_per_rad = c.kp_Nm_per_rad;
    o.kd_Nm_s_per_rad = c.kd_Nm_s_per_rad;
    o.torque_ff_Nm = c.tau_ff_Nm;
  }
  s.has_imu = true;
  const hal::ImuState& imu = state.imu;
  s.imu.valid = imu.valid;
  s.imu.fresh = imu.fresh;
  s.imu.orientation_wxyz = imu.world_q_imu_wxyz;
  s.imu.angular_velocity_radps = imu.gyro_radps;
  s.imu.linear_acceleration_mps2 = imu.accel_mps2;
  s.imu.age_ns = imu.age_ns;
  s.imu.missed_reads = imu.missed_reads;
  s.imu.rejected_frames = imu.rejected_frames;

  s.has_timing = true;
  TimingSnapshot& t = s.timing;
  t.period_ns = period_ns;
  t.compute_ns = report.timing.compute_ns;
  t.wake_latency_ns = report.timing.wake_latency_ns;
  t.deadline_missed = report.timing.deadline_missed;
  t.deadline_misses = timing.deadline_misses();
  t.consecutive_misses = timing.consecutive_misses();
  t.frames_sent = static_cast<std::uint32_t>(report.write.frames_sent);
  t.frames_dropped = static_cast<std::uint32_t>(report.write.frames_dropped);
  t.frames_received = static_cast<std::uint32_t>(report.read.frames_received);

  s.has_estimator = false;
  s.has_controller = false;
  s.has_supervisor = false;
}

std::uint8_t mode_code(firmware::WalkingControllerAdapter::Mode mode) noexcept {
  using M = firmware::WalkingControllerAdapter::Mode;
  switch (mode) {
    case M::kStartup:
      return 0;
    case M::kBlend:
      return 1;
    case M::kWalking:
      return 2;
    case M::kDamping:
      return 3;
  }
  return 255;
}

void ControllerTelemetry::fill(const firmware::WalkingControllerAdapter& adapter,
                               TelemetrySnapshot& s) noexcept {
  fill(adapter.walking(), mode_code(adapter.mode()), s);
}

void ControllerTelemetry::fill(const control::WalkingController& walking, std::uint8_t mode,
                               TelemetrySnapshot& s) noexcept {
  s.has_estimator = true;
  fill_estimate(walking.estimate(), s.estimator);

  s.has_controller = true;
  ControllerSnapshot& c = s.controller;
  const control::WalkingOutput& out = walking.output();
  const control::WalkingStats stats = walking.stats();
  c.mode = mode;
  c.state = static_cast<std::uint8_t>(walking.state());
  c.previous_state = primed_ ? last_state_ : c.state;
  c.transitioned = primed_ && c.state != last_state_;
  c.transitions = stats.fsm_transitions;
  c.steps_taken = stats.steps_taken;
  c.step_adjustments = stats.step_adjustments;
  c.corrections = stats.corrections;  // trajectory-following corrections applied
  c.replans = stats.replans;
  c.output_valid = out.valid;
  c.falling = out.fall.falling;
  c.dcm_ref_m = arr2(out.reference.xi_m);
  c.dcm_ref_velocity_mps = arr2(out.reference.xi_dot_mps);
  c.cop_ref_m = arr2(out.reference.cop_m);
  c.com_ref_m = arr2(out.reference.com_m);
  c.zmp_desired_m = arr2(out.stabilizer.zmp_m);
  c.zmp_saturated = out.stabilizer.saturated;
  c.dcm_error_m = arr2(out.stabilizer.dcm_error_m);
  c.com_command_m = arr3(out.com_command_m);

  const control::FootstepQueue& q = walking.queue();
  c.num_steps = static_cast<std::uint32_t>(std::min(q.size(), kMaxSnapshotSteps));
  for (std::size_t i = 0; i < c.num_steps; ++i) {
    const control::Footstep& f = q[i];
    const control::StepTiming t = q.timing(i);
    c.steps[i] = {static_cast<std::uint8_t>(f.side),
                  {f.world_T_sole.x_m, f.world_T_sole.y_m, f.world_T_sole.yaw_rad},
                  t.double_support_s,
                  t.single_support_s};
  }
  track_queue(stats, c);
  last_state_ = c.state;
  primed_ = true;
}

void ControllerTelemetry::track_queue(const control::WalkingStats& stats,
                                      ControllerSnapshot& c) noexcept {
  c.num_corrections = 0;
  const std::uint64_t popped = primed_ ? c.steps_taken - last_steps_taken_ : 0;
  // The steps that were queued last cycle and still are: previous[i + popped] == current[i].
  const std::size_t kept =
      last_num_steps_ > popped ? std::min<std::size_t>(c.num_steps, last_num_steps_ - popped) : 0;
  std::size_t moved = 0, first_moved = 0;
  for (std::size_t i = 0; i < kept; ++i) {
    if (!same_step(c.steps[i], last_steps_[i + popped])) {
      if (moved++ == 0) first_moved = i;
    }
  }
  const bool resized = primed_ && c.num_steps != kept;  // steps added or removed, not landed
  if (!primed_ || popped > 0 || moved > 0 || resized) ++revision_;
  c.queue_revision = revision_;

  if (primed_ && (moved > 0 || resized)) {
    CorrectionSnapshot& e = c.corrections_this_cycle[c.num_corrections++];
    if (resized) {
      e.kind = CorrectionKind::kReplan;
      e.reason = c.num_steps == 0 ? "plan cleared (stand or stop)" : "new plan from a command";
      e.steps_changed = c.num_steps;
      const std::size_t i = moved > 0 ? first_moved : kept;
      e.step_number = c.steps_taken + i;
      if (i < c.num_steps) {
        e.side = c.steps[i].side;
        e.after = c.steps[i].pose;
      }
      if (i + popped < last_num_steps_) e.before = last_steps_[i + popped].pose;
      if (i >= c.num_steps) e.after = e.before;
    } else {
      // Same steps, moved: step adjustment moves the swing target (one step); the
      // trajectory-following correction moves every pending step by one transform.
      const bool adjusted = stats.step_adjustments > last_adjustments_;
      const bool corrected = stats.corrections > last_corrections_;
      const char* const following =
          "trajectory following: pending steps moved by the localization correction";
      e.kind = !corrected && (adjusted || moved == 1) ? CorrectionKind::kAdjustment
                                                      : CorrectionKind::kCorrection;
      e.reason = corrected    ? following
                 : adjusted   ? "step adjustment: the DCM left its expected region"
                 : moved == 1 ? "step moved"
                              : following;
      e.steps_changed = static_cast<std::uint32_t>(moved);
      e.step_number = c.steps_taken + first_moved;
      e.side = c.steps[first_moved].side;
      e.before = last_steps_[first_moved + popped].pose;
      e.after = c.steps[first_moved].pose;
    }
  }
  last_steps_taken_ = c.steps_taken;
  last_adjustments_ = stats.step_adjustments;
  last_corrections_ = stats.corrections;
  last_num_steps_ = c.num_steps;
  std::copy_n(c.steps.begin(), c.num_steps, last_steps_.begin());
}

}  // namespace stride::comms
