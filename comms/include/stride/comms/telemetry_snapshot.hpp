// One control cycle's telemetry as plain data: what the real-time thread copies into the hand-off
// ring (TelemetryBridge::push) and the publisher thread turns into the stride_msgs messages. No
// pointers, no strings, no Eigen: trivially copyable, fixed size (a few kilobytes), so a push is a
// bounded memcpy. Names (joints, faults' descriptions) are added on the publisher side.
//
// Fields mirror comms/idl/stride_msgs.idl (see there for meanings); `has_*` flags say which parts
// the firmware filled this cycle (a posture-hold controller has no estimator, the lockstep runner
// no supervisor).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace stride::comms {

inline constexpr std::size_t kMaxSnapshotJoints = 24;  // hal::kMaxJoints
inline constexpr std::size_t kMaxSnapshotSteps = 64;   // control::FootstepQueue::kCapacity
inline constexpr std::size_t kMaxCycleCorrections = 4;
inline constexpr std::size_t kMaxCycleFaults = 4;

struct Pose2Snapshot {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

struct JointSnapshot {
  bool valid = false;
  bool fresh = false;
  double position_rad = 0.0;
  double velocity_radps = 0.0;
  double torque_Nm = 0.0;
  bool has_temperature = false;
  double temperature_C = 0.0;
  std::uint8_t drive_error = 0;
  std::int64_t age_ns = 0;
  std::uint32_t missed_reads = 0;
  std::uint64_t rejected_frames = 0;
  std::uint8_t request = 0;  // hal::DriveRequest
  double position_cmd_rad = 0.0;
  double velocity_cmd_radps = 0.0;
  double kp_Nm_per_rad = 0.0;
  double kd_Nm_s_per_rad = 0.0;
  double torque_ff_Nm = 0.0;
};

struct ImuSnapshot {
  bool valid = false;
  bool fresh = false;
  std::array<double, 4> orientation_wxyz{1.0, 0.0, 0.0, 0.0};
  std::array<double, 3> angular_velocity_radps{};
  std::array<double, 3> linear_acceleration_mps2{};
  std::int64_t age_ns = 0;
  std::uint32_t missed_reads = 0;
  std::uint64_t rejected_frames = 0;
};

struct FootSnapshot {
  bool contact = false;
  bool anchored = false;
  std::array<double, 3> sole_position_m{};
  double sole_yaw_rad = 0.0;
  double weight = 0.0;
  double fz_N = 0.0;
  std::array<double, 3> force_N{};    // ground on foot, sole frame
  std::array<double, 3> torque_Nm{};  // about the sole origin, sole frame
  bool cop_valid = false;
  std::array<double, 2> cop_m{};  // world
};

struct EstimatorSnapshot {
  bool valid = false;
  std::array<double, 3> base_position_m{};
  std::array<double, 4> base_orientation_wxyz{1.0, 0.0, 0.0, 0.0};
  Pose2Snapshot base_ground{};
  std::array<double, 3> base_velocity_mps{};
  std::array<double, 3> base_angular_velocity_radps{};
  std::array<double, 3> com_m{};
  std::array<double, 3> com_velocity_mps{};
  double omega_radps = 0.0;
  std::array<double, 2> dcm_m{};
  bool zmp_valid = false;
  std::array<double, 2> zmp_m{};
  double total_fz_N = 0.0;
  double tilt_rad = 0.0;
  double yaw_correction_rad = 0.0;
  std::array<FootSnapshot, 2> feet{};  // left, right
};

struct StepSnapshot {
  std::uint8_t side = 0;  // 0 left, 1 right
  Pose2Snapshot pose{};
  double double_support_s = 0.0;
  double single_support_s = 0.0;
};

enum class CorrectionKind : std::uint8_t { kAdjustment = 1, kCorrection = 2, kReplan = 3 };

// A queued step that changed this cycle. `reason` is a static string (never freed, safe to
// read from the publisher thread).
struct CorrectionSnapshot {
  CorrectionKind kind = CorrectionKind::kReplan;
  std::uint64_t step_number = 0;
  std::uint8_t side = 0;
  std::uint32_t steps_changed = 0;
  Pose2Snapshot before{};
  Pose2Snapshot after{};
  const char* reason = "";
};

struct ControllerSnapshot {
  std::uint8_t mode = 255;  // ControllerState_Constants::MODE_*
  std::uint8_t state = 0;   // control::WalkingState
  std::uint8_t previous_state = 0;
  bool transitioned = false;
  std::uint64_t transitions = 0;
  double phase_start_s = 0.0;
  double phase_end_s = 0.0;
  std::uint64_t steps_taken = 0;
  std::uint64_t step_adjustments = 0;
  std::uint64_t corrections = 0;
  std::uint64_t replans = 0;
  bool output_valid = false;
  bool falling = false;
  std::array<double, 2> dcm_ref_m{};
  std::array<double, 2> dcm_ref_velocity_mps{};
  std::array<double, 2> cop_ref_m{};
  std::array<double, 2> com_ref_m{};
  std::array<double, 2> zmp_desired_m{};
  bool zmp_saturated = false;
  std::array<double, 2> dcm_error_m{};
  std::array<double, 3> com_command_m{};
  // The footstep queue: front() first. queue_revision changes whenever its contents do, so the
  // publisher sends the (large) queue message only then.
  std::uint64_t queue_revision = 0;
  std::uint32_t num_steps = 0;
  std::array<StepSnapshot, kMaxSnapshotSteps> steps{};
  std::uint32_t num_corrections = 0;
  std::array<CorrectionSnapshot, kMaxCycleCorrections> corrections_this_cycle{};
};

struct TimingSnapshot {
  std::int64_t period_ns = 0;
  std::int64_t compute_ns = 0;
  std::int64_t wake_latency_ns = -1;  // < 0: not measured (simulated time)
  bool deadline_missed = false;
  std::uint64_t deadline_misses = 0;
  std::uint32_t consecutive_misses = 0;
  std::uint32_t frames_sent = 0;
  std::uint32_t frames_dropped = 0;
  std::uint32_t frames_received = 0;
};

// A fault the supervisor latched this cycle, or an arm request it refused (firmware::Finding).
struct FaultSnapshot {
  bool arm_refusal = false;
  std::int64_t t_ns = 0;
  std::uint8_t issue = 0;  // firmware::Issue
  std::int16_t joint = -1;
  std::int16_t device = -1;
  double value = 0.0;
  double limit = 0.0;
};

struct SupervisorSnapshot {
  std::uint8_t state = 0;  // firmware::SupervisorState
  std::uint8_t active_issue = 0;
  std::uint64_t fault_count = 0;
  std::uint64_t arm_requests = 0;
  std::uint64_t arms_refused = 0;
  std::uint64_t arms_completed = 0;
  std::uint64_t commands_forwarded = 0;
  std::uint64_t commands_rejected = 0;
  std::uint64_t watchdog_stops = 0;
  std::uint64_t setpoints_clamped = 0;
  std::uint64_t drive_gaps = 0;
  std::uint64_t supported_damping_cycles = 0;
  std::uint32_t num_faults = 0;
  std::array<FaultSnapshot, kMaxCycleFaults> faults{};
};

struct TelemetrySnapshot {
  std::int64_t stamp_ns = 0;  // the cycle's time: what every message is stamped with
  std::uint64_t cycle = 0;
  std::uint32_t num_joints = 0;
  std::array<JointSnapshot, kMaxSnapshotJoints> joints{};
  bool has_imu = false;
  ImuSnapshot imu{};
  bool has_estimator = false;
  EstimatorSnapshot estimator{};
  bool has_controller = false;
  ControllerSnapshot controller{};
  bool has_timing = false;
  TimingSnapshot timing{};
  bool has_supervisor = false;
  SupervisorSnapshot supervisor{};
};

static_assert(std::is_trivially_copyable_v<TelemetrySnapshot>);

}  // namespace stride::comms
