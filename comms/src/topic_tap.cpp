#include "stride/comms/topic_tap.hpp"

#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <stdexcept>
#include <string>

#include "stride/comms/conversions.hpp"
#include "stride/comms/participant.hpp"
#include "stride_msgsPubSubTypes.h"

namespace stride::comms {
namespace {

namespace msg = stride_msgs::msg;

// Column names are built by concatenation; a prefix object keeps that readable.
struct P {
  std::string p;
  std::string operator()(std::string_view name) const { return p + std::string(name); }
};

constexpr std::array<const char*, 3> kXyz = {"x", "y", "z"};
constexpr std::array<const char*, 4> kWxyz = {"w", "x", "y", "z"};

template <std::size_t N>
void vec(RowWriter& w, const std::string& name, const std::array<double, N>& a) {
  for (std::size_t i = 0; i < N; ++i) {
    const std::string suffix = N == 4 ? kWxyz[i] : N <= 3 ? kXyz[i] : std::to_string(i);
    w.col(name + "." + suffix, a[i]);
  }
}

void pose(RowWriter& w, const std::string& name, const msg::Pose2D& p) {
  w.col(name + ".x_m", p.x_m());
  w.col(name + ".y_m", p.y_m());
  w.col(name + ".yaw_rad", p.yaw_rad());
}

void rows(const msg::RobotInfo& m, RowWriter& w) {
  w.begin_row();
  w.col("robot", m.robot());
  w.col("loop_rate_hz", m.loop_rate_hz());
  std::string names;
  for (const std::string& n : m.joint_names()) names += (names.empty() ? "" : ";") + n;
  w.col("joint_names", names);
  w.col("foot_length_m", m.foot_length_m());
  w.col("foot_width_m", m.foot_width_m());
  w.end_row();
}

void rows(const msg::JointStates& m, RowWriter& w) {
  w.begin_row();
  w.col("cycle", m.cycle());
  for (const msg::JointDriveState& j : m.joints()) {
    const P p{j.name() + "."};
    w.col(p("valid"), j.valid());
    w.col(p("fresh"), j.fresh());
    w.col(p("position_rad"), j.position_rad());
    w.col(p("velocity_radps"), j.velocity_radps());
    w.col(p("torque_nm"), j.torque_nm());
    w.col(p("has_temperature"), j.has_temperature());
    w.col(p("temperature_degc"), j.temperature_degc());
    w.col(p("drive_error"), j.drive_error());
    w.col(p("age_ns"), j.age_ns());
    w.col(p("missed_reads"), j.missed_reads());
    w.col(p("rejected_frames"), j.rejected_frames());
    w.col(p("request"), j.request());
    w.col(p("position_cmd_rad"), j.position_cmd_rad());
    w.col(p("velocity_cmd_radps"), j.velocity_cmd_radps());
    w.col(p("kp_nm_per_rad"), j.kp_nm_per_rad());
    w.col(p("kd_nm_s_per_rad"), j.kd_nm_s_per_rad());
    w.col(p("torque_ff_nm"), j.torque_ff_nm());
  }
  w.end_row();
}

void rows(const msg::Imu& m, RowWriter& w) {
  w.begin_row();
  w.col("cycle", m.cycle());
  w.col("valid", m.valid());
  w.col("fresh", m.fresh());
  vec(w, "orientation", m.orientation_wxyz());
  vec(w, "angular_velocity_radps", m.angular_velocity_radps());
  vec(w, "linear_acceleration_mps2", m.linear_acceleration_mps2());
  w.col("age_ns", m.age_ns());
  w.col("missed_reads", m.missed_reads());
  w.col("rejected_frames", m.rejected_frames());
  w.end_row();
}

void rows(const msg::EstimatorState& m, RowWriter& w) {
  w.begin_row();
  w.col("cycle", m.cycle());
  w.col("valid", m.valid());
  vec(w, "base_position_m", m.base_position_m());
  vec(w, "base_orientation", m.base_orientation_wxyz());
  pose(w, "base_ground", m.base_ground());
  vec(w, "base_velocity_mps", m.base_velocity_mps());
  vec(w, "base_angular_velocity_radps", m.base_angular_velocity_radps());
  vec(w, "com_m", m.com_m());
  vec(w, "com_velocity_mps", m.com_velocity_mps());
  w.col("omega_radps", m.omega_radps());
  vec(w, "dcm_m", m.dcm_m());
  w.col("zmp_valid", m.zmp_valid());
  vec(w, "zmp_m", m.zmp_m());
  w.col("total_fz_n", m.total_fz_n());
  w.col("tilt_rad", m.tilt_rad());
  w.col("yaw_correction_rad", m.yaw_correction_rad());
  for (std::size_t i = 0; i < 2; ++i) {
    const msg::FootState& f = m.feet()[i];
    const std::string p = i == 0 ? "left." : "right.";
    w.col(p + "contact", f.contact());
    w.col(p + "anchored", f.anchored());
    vec(w, p + "sole_position_m", f.sole_position_m());
    w.col(p + "sole_yaw_rad", f.sole_yaw_rad());
    w.col(p + "weight", f.weight());
    w.col(p + "fz_n", f.fz_n());
    vec(w, p + "force_n", f.force_n());
    vec(w, p + "torque_nm", f.torque_nm());
    w.col(p + "cop_valid", f.cop_valid());
    vec(w, p + "cop_m", f.cop_m());
  }
  w.end_row();
}

void rows(const msg::ControllerState& m, RowWriter& w) {
  w.begin_row();
  w.col("cycle", m.cycle());
  w.col("mode", m.mode());
  w.col("state", m.state());
  w.col("state_name", walking_state_name(m.state()));
  w.col("previous_state", m.previous_state());
  w.col("transitioned", m.transitioned());
  w.col("transitions", m.transitions());
  w.col("phase_start_s", m.phase_start_s());
  w.col("phase_end_s", m.phase_end_s());
  w.col("steps_taken", m.steps_taken());
  w.col("steps_queued", m.steps_queued());
  w.col("step_adjustments", m.step_adjustments());
  w.col("corrections", m.corrections());
  w.col("replans", m.replans());
  w.col("output_valid", m.output_valid());
  w.col("falling", m.falling());
  vec(w, "dcm_ref_m", m.dcm_ref_m());
  vec(w, "dcm_ref_velocity_mps", m.dcm_ref_velocity_mps());
  vec(w, "cop_ref_m", m.cop_ref_m());
  vec(w, "com_ref_m", m.com_ref_m());
  vec(w, "zmp_desired_m", m.zmp_desired_m());
  w.col("zmp_saturated", m.zmp_saturated());
  vec(w, "dcm_error_m", m.dcm_error_m());
  vec(w, "com_command_m", m.com_command_m());
  w.end_row();
}

void rows(const msg::FootstepQueue& m, RowWriter& w) {
  // One row per queued step, so the file keeps one header whatever the queue's length; an
  // empty queue is one row with number -1 (the queue was cleared).
  auto row = [&](const msg::QueuedFootstep* q) {
    w.begin_row();
    w.col("cycle", m.cycle());
    w.col("revision", m.revision());
    w.col("steps_taken", m.steps_taken());
    w.col("queued", static_cast<std::uint64_t>(m.steps().size()));
    w.col("number", q ? static_cast<std::int64_t>(q->number()) : std::int64_t{-1});
    w.col("side", q ? q->side() : std::uint8_t{0});
    w.col("x_m", q ? q->x_m() : 0.0);
    w.col("y_m", q ? q->y_m() : 0.0);
    w.col("yaw_rad", q ? q->yaw_rad() : 0.0);
    w.col("double_support_s", q ? q->double_support_s() : 0.0);
    w.col("single_support_s", q ? q->single_support_s() : 0.0);
    w.end_row();
  };
  if (m.steps().empty()) row(nullptr);
  for (const msg::QueuedFootstep& q : m.steps()) row(&q);
}

void rows(const msg::StepCorrection& m, RowWriter& w) {
  w.begin_row();
  w.col("cycle", m.cycle());
  w.col("kind", m.kind());
  w.col("step_number", m.step_number());
  w.col("side", m.side());
  w.col("steps_changed", m.steps_changed());
  pose(w, "before", m.before());
  pose(w, "after", m.after());
  w.col("shift_m", m.shift_m());
  w.col("turn_rad", m.turn_rad());
  w.col("reason", m.reason());
  w.end_row();
}

void rows(const msg::CycleTiming& m, RowWriter& w) {
  w.begin_row();
  w.col("cycle", m.cycle());
  w.col("period_ns", m.period_ns());
  w.col("compute_ns", m.compute_ns());
  w.col("wake_latency_ns", m.wake_latency_ns());
  w.col("deadline_missed", m.deadline_missed());
  w.col("deadline_misses", m.deadline_misses());
  w.col("consecutive_misses", m.consecutive_misses());
  w.col("compute_max_ns", m.compute_max_ns());
  w.col("wake_latency_max_ns", m.wake_latency_max_ns());
  w.col("frames_sent", m.frames_sent());
  w.col("frames_dropped", m.frames_dropped());
  w.col("frames_received", m.frames_received());
  w.end_row();
}

void rows(const msg::Fault& m, RowWriter& w) {
  w.begin_row();
  w.col("cycle", m.cycle());
  w.col("arm_refusal", m.arm_refusal());
  w.col("issue", m.issue());
  w.col("issue_name", issue_name(m.issue()));
  w.col("joint", m.joint());
  w.col("device", m.device());
  w.col("value", m.value());
  w.col("limit", m.limit());
  w.col("description", m.description());
  w.end_row();
}

void rows(const msg::SupervisorState& m, RowWriter& w) {
  w.begin_row();
  w.col("cycle", m.cycle());
  w.col("state", m.state());
  w.col("state_name", supervisor_state_name(m.state()));
  w.col("active_issue", m.active_issue());
  w.col("fault_count", m.fault_count());
  w.col("arm_requests", m.arm_requests());
  w.col("arms_refused", m.arms_refused());
  w.col("arms_completed", m.arms_completed());
  w.col("commands_forwarded", m.commands_forwarded());
  w.col("commands_rejected", m.commands_rejected());
  w.col("watchdog_stops", m.watchdog_stops());
  w.col("setpoints_clamped", m.setpoints_clamped());
  w.col("drive_gaps", m.drive_gaps());
  w.col("supported_damping_cycles", m.supported_damping_cycles());
  w.end_row();
}

void rows(const msg::CommsStatus& m, RowWriter& w) {
  w.begin_row();
  w.col("cycle", m.cycle());
  w.col("snapshots_pushed", m.snapshots_pushed());
  w.col("ring_drops", m.ring_drops());
  w.col("ring_capacity", m.ring_capacity());
  w.col("ring_high_water", m.ring_high_water());
  w.col("publish_latency_mean_ns", m.publish_latency_mean_ns());
  w.col("publish_latency_max_ns", m.publish_latency_max_ns());
  for (const msg::TopicStatus& t : m.topics()) {
    const std::string p = short_name(t.topic()) + ".";
    w.col(p + "rate_hz", t.rate_hz());
    w.col(p + "published", t.published());
    w.col(p + "write_failures", t.write_failures());
    w.col(p + "subscribers", t.subscribers());
  }
  w.end_row();
}

void rows(const msg::CommandResult& m, RowWriter& w) {
  w.begin_row();
  w.col("command", m.command());
  w.col("command_stamp_ns", to_ns(m.command_stamp()));
  w.col("accepted", m.accepted());
  w.col("reason", m.reason());
  w.col("received", m.received());
  w.col("rejected", m.rejected());
  w.end_row();
}

void rows(const msg::ArmCommand& /*m*/, RowWriter& w) {
  w.begin_row();
  w.col("arm", true);
  w.end_row();
}

void rows(const msg::ModeCommand& m, RowWriter& w) {
  w.begin_row();
  w.col("mode", m.mode());
  w.col("mode_name", mode_name(m.mode()));
  w.end_row();
}

void rows(const msg::WalkVelocityCommand& m, RowWriter& w) {
  w.begin_row();
  w.col("vx_mps", m.vx_mps());
  w.col("vy_mps", m.vy_mps());
  w.col("wz_radps", m.wz_radps());
  w.col("duration_s", m.duration_s());
  w.end_row();
}

void rows(const msg::GoalCommand& m, RowWriter& w) {
  w.begin_row();
  pose(w, "goal", m.goal());
  w.end_row();
}

void rows(const msg::FootstepPlanCommand& m, RowWriter& w) {
  for (std::size_t i = 0; i < m.steps().size(); ++i) {
    const msg::Footstep& s = m.steps()[i];
    w.begin_row();
    w.col("index", static_cast<std::uint64_t>(i));
    w.col("side", s.side());
    w.col("x_m", s.x_m());
    w.col("y_m", s.y_m());
    w.col("yaw_rad", s.yaw_rad());
    w.col("step_duration_s", m.step_duration_s());
    w.col("double_support_s", m.double_support_s());
    w.end_row();
  }
}

void rows(const msg::LocalizationPoseCommand& m, RowWriter& w) {
  w.begin_row();
  pose(w, "pose", m.pose());
  for (std::size_t i = 0; i < 9; ++i) w.col("covariance." + std::to_string(i), m.covariance()[i]);
  w.end_row();
}

template <class M>
std::int64_t header_stamp(const M& m) {
  return to_ns(m.header().stamp());
}

template <class M, class PubSubType>
class Tap final : public TopicTap {
 public:
  Tap(Participant& p, const TopicInfo& info, bool best_effort, int depth)
      : participant_(p), info_(info) {
    reader_ = &p.reader<PubSubType>(info.dds_name, info.qos, depth, best_effort);
  }
  ~Tap() override { participant_.subscriber().delete_datareader(reader_); }

  std::size_t drain(
      const std::function<void(const SampleMeta&, const EmitRows&)>& on_sample) override {
    std::size_t n = 0;
    dds::SampleInfo si;
    while (reader_->take_next_sample(&m_, &si) == ReturnCode_t::RETCODE_OK) {
      if (!si.valid_data) continue;
      ++n;
      SampleMeta meta;
      const auto& guid = si.sample_identity.writer_guid();
      std::copy(guid.guidPrefix.value, guid.guidPrefix.value + 12, meta.writer.begin());
      std::copy(guid.entityId.value, guid.entityId.value + 4, meta.writer.begin() + 12);
      meta.sequence = si.sample_identity.sequence_number().to64long();
      meta.source_timestamp_ns =
          static_cast<std::int64_t>(si.source_timestamp.seconds()) * 1'000'000'000 +
          si.source_timestamp.nanosec();
      meta.stamp_ns = header_stamp(m_);
      on_sample(meta, [this](RowWriter& w) { rows(m_, w); });
    }
    return n;
  }
  dds::DataReader& reader() override { return *reader_; }
  const TopicInfo& info() const override { return info_; }

 private:
  Participant& participant_;
  TopicInfo info_;
  dds::DataReader* reader_ = nullptr;
  M m_;
};

template <class M, class PubSubType>
std::unique_ptr<TopicTap> tap(Participant& p, const TopicInfo& info, bool best_effort, int depth) {
  return std::make_unique<Tap<M, PubSubType>>(p, info, best_effort, depth);
}

}  // namespace

std::unique_ptr<TopicTap> make_tap(Participant& p, const TopicInfo& t, bool best_effort,
                                   int depth) {
  const std::string_view n = t.name;
  if (n == "robot_info")
    return tap<msg::RobotInfo, msg::RobotInfoPubSubType>(p, t, best_effort, depth);
  if (n == "joint_states")
    return tap<msg::JointStates, msg::JointStatesPubSubType>(p, t, best_effort, depth);
  if (n == "imu") return tap<msg::Imu, msg::ImuPubSubType>(p, t, best_effort, depth);
  if (n == "estimator")
    return tap<msg::EstimatorState, msg::EstimatorStatePubSubType>(p, t, best_effort, depth);
  if (n == "controller")
    return tap<msg::ControllerState, msg::ControllerStatePubSubType>(p, t, best_effort, depth);
  if (n == "footsteps")
    return tap<msg::FootstepQueue, msg::FootstepQueuePubSubType>(p, t, best_effort, depth);
  if (n == "step_corrections")
    return tap<msg::StepCorrection, msg::StepCorrectionPubSubType>(p, t, best_effort, depth);
  if (n == "cycle_timing")
    return tap<msg::CycleTiming, msg::CycleTimingPubSubType>(p, t, best_effort, depth);
  if (n == "faults") return tap<msg::Fault, msg::FaultPubSubType>(p, t, best_effort, depth);
  if (n == "supervisor")
    return tap<msg::SupervisorState, msg::SupervisorStatePubSubType>(p, t, best_effort, depth);
  if (n == "comms_status")
    return tap<msg::CommsStatus, msg::CommsStatusPubSubType>(p, t, best_effort, depth);
  if (n == "command_results")
    return tap<msg::CommandResult, msg::CommandResultPubSubType>(p, t, best_effort, depth);
  if (n == "cmd/arm")
    return tap<msg::ArmCommand, msg::ArmCommandPubSubType>(p, t, best_effort, depth);
  if (n == "cmd/mode")
    return tap<msg::ModeCommand, msg::ModeCommandPubSubType>(p, t, best_effort, depth);
  if (n == "cmd/walk_velocity")
    return tap<msg::WalkVelocityCommand, msg::WalkVelocityCommandPubSubType>(p, t, best_effort,
                                                                             depth);
  if (n == "cmd/goal")
    return tap<msg::GoalCommand, msg::GoalCommandPubSubType>(p, t, best_effort, depth);
  if (n == "cmd/footstep_plan")
    return tap<msg::FootstepPlanCommand, msg::FootstepPlanCommandPubSubType>(p, t, best_effort,
                                                                             depth);
  if (n == "cmd/localization_pose")
    return tap<msg::LocalizationPoseCommand, msg::LocalizationPoseCommandPubSubType>(
        p, t, best_effort, depth);
  throw std::invalid_argument("no tap for topic " + std::string(n));
}

}  // namespace stride::comms
