// The supervisor: the safety layer between the cycle core and the controller that makes the robot
// do something. It is the Controller the CycleCore calls; it calls the inner controller (posture
// hold, the walking controller) only while the robot is armed and standing, and it alone decides
// what the drives get otherwise.
//
// States (one control cycle per transition at most):
//   disarmed    the start, always (also after a restart): reads and reports, sends nothing
//               (DriveRequest::kNone: the drives time out and stay limp). Never leaves by itself.
//   probing     an arm command came in: every drive gets a damping setpoint (kp 0, which a drive
//               out of motor mode ignores and answers) until each has answered, for at most
//               supervisor.arm_probe_timeout_s. Then the arming checks: every bus up, IMU and F/T
//               fresh, every drive answering without an error byte or over-temperature, every
//               measured position within its limits (plus arm_position_margin_rad) and plausible
//               for its calibration (replies the HAL rejects, e.g. from a wrong zero offset, refuse
//               arming naming the joint), the pelvis not tilted over. A failed check refuses the
//               arm command, naming the joint/bus/sensor, and goes back to where it came from.
//   enabling    "enter motor mode" drive by drive, one per cycle (the others get damping, which
//               also feeds the drive watchdog of those already enabled).
//   ramping     minimum-jerk from the posture measured now to the configured standing posture
//               over supervisor.ramp_time_s (PostureHold does the profile): no jump.
//   active      the inner controller runs (SupervisedController::engage() first). Walking commands
//               are forwarded to it; an open-ended walk_velocity not renewed within
//               supervisor.command_timeout_s becomes a stand command (finish the step, stand).
//   damping     an operator's damp command: every drive kp 0, kd = supervisor.damping_kd. Coming
//               from active or ramping, the robot is let down: the inner controller's
//               weight_support() rides on the damping as feed-forward while the damping's
//               velocity reference follows a minimum-jerk path to supervisor.lowered_posture
//               (lower_time_s) and closes on its position (lowering_tracking_per_s, bounded),
//               is held (support_hold_s), then fades out (support_fade_s).
//               A drive that cannot deliver (a fault: silent, in error, overheated, on a bus
//               out of reach) is named to the support, which spares it (SensorTrust::
//               lost_joints), and gets no share of it; the support is then held rather than
//               faded while the fault lasts. Damping alone after a failed arm attempt, or once
//               the support could not be computed (a working joint's measurement missing or
//               corrupt, neither IMU nor F/T trusted); with a single drive lost it is taken up
//               again once, when it can be computed again (a silent joint's position found
//               again as the other foot lands). A stale or corrupt IMU or F/T sensor is left
//               out of the support, each on its own (the other sensors and the leg kinematics
//               stand in for it).
//   fault       the same damping (and lowering), latched, with the reason recorded. An arm
//               command clears it by arming again (probing re-checks everything, e.g. that a bus
//               is back).
//   shutdown    SIGINT/SIGTERM/script: damping (and lowering) until every joint is still after
//               the support has faded (or a time-out counted from there), then "exit motor mode"
//               to every drive for kExitCycles cycles, then off (finished()).
//   off         nothing is sent any more; the executable exits.
//
// Faults (armed states, checked every cycle): a drive silent for more than
// thresholds.joint_missed_reads_max cycles; a drive's error byte; a drive over temperature_max_C;
// IMU or F/T stale for more than their thresholds; implausible replies (the HAL's rejected_frames
// of one drive rising by more than implausible_replies_max within implausible_window_s: spoofed or
// malformed frames with a valid id); joint position beyond the limits by position_limit_margin_rad,
// speed above velocity_max_radps, torque above effort_max_Nm (for limit_violation_cycles
// consecutive cycles); a fall (the inner controller's fallen(), or the IMU tilt above
// tilt_max_rad); NaN or infinity in the measurements, the estimate or the commands; a bus error
// (error passive, bus off, interface down) or commands dropped on a bus cycle after cycle;
// thresholds.deadline_misses_consecutive_max consecutive deadline misses. E-stop is a fault too.
//
// Real-time: step() allocates nothing, takes no lock, never blocks. Everything another thread needs
// leaves through wait-free structures: state() (an atomic), events() (an SPSC ring the reporter
// thread drains), and the histories (fixed capacity, read once the cycle has stopped).
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "stride/control/minimum_jerk.hpp"
#include "stride/firmware/command_buffer.hpp"
#include "stride/firmware/config.hpp"
#include "stride/firmware/controller.hpp"
#include "stride/firmware/cycle_timing.hpp"
#include "stride/firmware/descent_monitor.hpp"
#include "stride/firmware/posture_hold.hpp"
#include "stride/firmware/spsc_ring.hpp"
#include "stride/firmware/supervised_controller.hpp"

namespace stride::firmware {

enum class SupervisorState : std::uint8_t {
  kDisarmed,
  kProbing,
  kEnabling,
  kRamping,
  kActive,
  kDamping,
  kFault,
  kShutdownDamping,
  kShutdownExit,
  kOff,
};
const char* to_string(SupervisorState s) noexcept;

// Why the supervisor faulted, or refused to arm.
enum class Issue : std::uint8_t {
  kNone,
  kEStop,
  kJointSilent,
  kDriveError,
  kOverTemperature,
  kImuStale,
  kFtStale,
  kImplausibleReplies,
  kPositionLimit,
  kVelocityLimit,
  kTorqueLimit,
  kFall,
  kTilt,
  kNonFiniteState,
  kNonFiniteEstimate,
  kNonFiniteCommand,
  kBusError,
  kTxDropped,
  kDeadlineMisses,
  // Arming refusals only.
  kNoReply,
  kOutOfLimits,
  kShuttingDown,
};
const char* to_string(Issue issue) noexcept;

struct Finding {
  std::int64_t t_ns = 0;
  Issue issue = Issue::kNone;
  std::int16_t joint = -1;   // joint index, -1: none
  std::int16_t device = -1;  // bus index (bus issues) or F/T sensor index, -1: none
  double value = 0.0;        // what was measured (cycles, rad, °C, error code, bus state...)
  double limit = 0.0;        // what it was compared with
};

// "l_knee: no reply for 6 cycles (limit 5)": names from the config; not real-time.
std::string describe(const Finding& f, const RobotConfig& config);

enum class EventType : std::uint8_t {
  kState,            // from -> to
  kFault,            // finding
  kArmRefused,       // finding
  kCommand,          // command accepted by the supervisor (and the inner controller)
  kCommandRejected,  // command refused: reason
  kWatchdogStop,     // walk_velocity timed out: stand
  kBusState,         // finding.device = bus, value = new hal::CanBusState
  kDriveGap,         // the inner controller left a joint without a setpoint (finding.joint)
  kTippedOver,       // a robot being let down tilted past tilt_max_rad: finding.value = tilt
  kDropped,          // ... its pelvis descended faster than lowered_descent_max_mps: value = speed
};

struct SupervisorEvent {
  std::int64_t t_ns = 0;
  EventType type = EventType::kState;
  SupervisorState from = SupervisorState::kDisarmed;
  SupervisorState to = SupervisorState::kDisarmed;
  Finding finding{};
  CommandKind command = CommandKind::kArm;
  const char* reason = nullptr;  // static text
};

// How a robot that was up (ramping or active) went down in one damping episode (a fault, a damp
// command or a shutdown), as the IMU saw it: lowered or dropped, and whether it tipped over. The
// fault's own reason need not say so: a fall from a push too large to recover from is often first
// caught as a joint whipping past its speed limit.
struct LoweringRecord {
  std::int64_t start_ns = 0;
  SupervisorState state = SupervisorState::kFault;  // the damping state it began in
  Issue cause = Issue::kNone;                       // the fault, kNone for damp or shutdown
  double max_tilt_rad = 0.0;                        // the pelvis IMU's, while it was trusted
  double peak_accel_mps2 = 0.0;                     // |specific force|: the hardest landing
  bool tipped_over = false;                         // tilted past tilt_max_rad
  std::int64_t tipped_ns = -1;
  double max_descent_mps = 0.0;  // the pelvis's, estimated from the IMU (DescentMonitor)
  bool dropped = false;          // faster than lowered_descent_max_mps
  std::int64_t dropped_ns = -1;
  std::uint64_t imu_cycles = 0;  // cycles with a trusted IMU reading (0: nothing is known)
  bool imu_lost = false;  // stale or corrupt during it: the descent covers only the time before
};

struct StateChange {
  std::int64_t t_ns = 0;
  SupervisorState from = SupervisorState::kDisarmed;
  SupervisorState to = SupervisorState::kDisarmed;
};

struct SupervisorCounters {
  std::uint64_t arm_requests = 0;
  std::uint64_t arms_refused = 0;
  std::uint64_t arms_completed = 0;  // reached active
  std::uint64_t faults = 0;
  std::uint64_t commands_forwarded = 0;  // to the inner controller
  std::uint64_t commands_rejected = 0;
  std::uint64_t watchdog_stops = 0;
  std::uint64_t setpoints_clamped = 0;  // inner controller's q/tau_ff clamped into the limits
  std::uint64_t drive_gaps = 0;         // inner controller sent no setpoint to an armed joint
  std::uint64_t supported_damping_cycles = 0;  // damping cycles that carried weight support
  // With a gantry hoist in the config: arms that ended by releasing the robot, and when the last
  // release was sent (monotonic; -1 never).
  std::uint64_t gantry_releases = 0;
  std::int64_t gantry_release_ns = -1;
};

class Supervisor final : public Controller {
 public:
  static constexpr int kExitCycles = 3;  // "exit motor mode" is sent this many times
  // The gantry's release is sent on this many cycles: a lost frame must not leave the robot
  // hanging (the hoist treats repeats as one).
  static constexpr int kGantryReleaseCycles = 5;
  static constexpr std::size_t kHistoryCapacity = 256;

  // `inner` is called while active; `inner_sink` (may be null) takes walking, stand and
  // localization commands; `hooks` (may be null) reports falls and estimate health. All must
  // outlive the supervisor. Throws std::invalid_argument for a config it cannot supervise (e.g. a
  // damping kd <= 0).
  Supervisor(const RobotConfig& config, Controller& inner, CommandSink* inner_sink,
             SupervisedController* hooks, CommandBuffer& commands);

  void step(std::int64_t now_ns, const hal::RobotState& state, hal::RobotCommand& command) override;
  void fill_report(ControllerReport& report) const override;

  // The cycle core's timing, for the deadline-miss fault (optional).
  void attach_timing(const CycleTiming* timing) { timing_ = timing; }

  // Any thread (signal handler's flag, script): shut down at the next cycle.
  void request_shutdown() noexcept { shutdown_requested_.store(true, std::memory_order_relaxed); }
  bool finished() const noexcept { return published_state_.load() == SupervisorState::kOff; }
  SupervisorState state() const noexcept { return published_state_.load(); }
  Issue active_issue() const noexcept { return active_issue_.load(); }
  // Received frames a bus's socket lost (receive-queue overflow) while the drives were in motor
  // mode; the rest of the bus's count is start-up (the sensors stream before the first cycle
  // reads) or after shutdown. Read once the loop has stopped.
  std::uint64_t rx_dropped_in_motor_mode(std::size_t bus) const noexcept {
    return bus < hal::kMaxBuses ? rx_dropped_in_motor_mode_[bus] : 0;
  }
  std::uint64_t fault_count() const noexcept { return fault_count_.load(); }

  // Reporter thread.
  SpscRing<SupervisorEvent>& events() { return events_; }

  // Read when the cycle is not running (after the real-time thread stopped, or between lockstep
  // cycles).
  const std::vector<Finding>& fault_history() const { return faults_; }
  const std::vector<Finding>& arm_refusals() const { return refusals_; }
  const std::vector<StateChange>& state_history() const { return states_; }
  const std::vector<LoweringRecord>& lowerings() const { return lowerings_; }
  const SupervisorCounters& counters() const { return counters_; }
  const RobotConfig& config() const { return config_; }

 private:
  void handle_command(std::int64_t now_ns, const hal::RobotState& st, const StampedCommand& c);
  bool forward(std::int64_t now_ns, const Command& c, CommandKind kind);
  void set_state(std::int64_t now_ns, SupervisorState s);
  void start_arming(std::int64_t now_ns);
  void refuse_arming(std::int64_t now_ns, const Finding& f);
  void enter_fault(std::int64_t now_ns, const Finding& f);
  void begin_shutdown(std::int64_t now_ns);
  void track_buses(std::int64_t now_ns, const hal::RobotState& st);
  void track_rejections(std::int64_t now_ns, const hal::RobotState& st);
  bool check_faults(std::int64_t now_ns, const hal::RobotState& st, Finding& f);
  bool check_arming(const hal::RobotState& st, Finding& f) const;
  bool sensors_ok(const hal::RobotState& st, Finding& f) const;
  bool check_inner(const hal::RobotState& st, hal::RobotCommand& cmd, Finding& f);
  // Damping on every joint; `supported`: with the weight support's feed-forward and the lowering
  // path while they last. True when this cycle carried the support.
  bool fill_damping(std::int64_t now_ns, const hal::RobotState& st, hal::RobotCommand& cmd,
                    bool supported);
  void emit(const SupervisorEvent& e) { events_.push(e); }
  double tilt_rad(const hal::RobotState& st) const;
  void watch_lowering(std::int64_t now_ns, const hal::RobotState& st);
  void track_descent(std::int64_t now_ns, const hal::RobotState& st);
  // The sensors fresh and finite by the thresholds' measure, what the weight support may read.
  SupervisedController::SensorTrust trusted_sensors(const hal::RobotState& st) const;
  bool monitoring() const;

  RobotConfig config_;
  Controller& inner_;
  CommandSink* inner_sink_;
  SupervisedController* hooks_;
  CommandBuffer& commands_;
  const CycleTiming* timing_ = nullptr;
  PostureHold ramp_;
  // Minimum-jerk profiles of the lowering: the path's progress 0 -> 1 over lower_time_s, the
  // support's share 1 -> 0 over support_fade_s.
  control::Quintic lowering_;
  control::Quintic support_fade_;
  std::size_t n_ = 0;
  std::int64_t period_ns_ = 0;

  struct JointLimitsRt {
    double q_min = 0.0, q_max = 0.0, dq_max = 0.0, tau_max = 0.0, damping_kd = 0.0;
  };
  std::array<JointLimitsRt, hal::kMaxJoints> limits_{};  // dq_max, tau_max: + encoding steps
  std::array<double, hal::kMaxJoints> effort_max_{};     // as configured (setpoint clamp)

  SupervisorState state_ = SupervisorState::kDisarmed;
  SupervisorState before_arming_ = SupervisorState::kDisarmed;  // where a refused arm returns to
  std::atomic<SupervisorState> published_state_{SupervisorState::kDisarmed};
  std::atomic<Issue> active_issue_{Issue::kNone};
  std::atomic<std::uint64_t> fault_count_{0};
  std::atomic<bool> shutdown_requested_{false};
  bool motors_enabled_ = false;  // some drive may be in motor mode

  // Arming.
  std::int64_t probe_start_ns_ = 0;
  std::array<bool, hal::kMaxJoints> answered_{};
  std::array<std::uint64_t, hal::kMaxJoints> probe_rejected_base_{};
  std::size_t enable_next_ = 0;

  // Monitoring.
  std::array<std::uint64_t, hal::kMaxJoints> rejected_seen_{};
  std::array<double, hal::kMaxJoints> implausible_bucket_{};
  std::array<std::uint32_t, hal::kMaxJoints> q_over_{}, dq_over_{}, tau_over_{};
  std::array<hal::CanBusState, hal::kMaxBuses> bus_state_{};
  std::array<std::uint64_t, hal::kMaxBuses> tx_dropped_seen_{};
  std::array<std::uint32_t, hal::kMaxBuses> tx_drop_cycles_{};
  std::array<std::uint64_t, hal::kMaxBuses> rx_dropped_seen_{}, rx_dropped_in_motor_mode_{};
  bool rejections_primed_ = false;
  std::int64_t last_step_ns_ = 0;

  // Command watchdog (open-ended walk_velocity).
  bool watchdog_armed_ = false;
  std::int64_t last_walk_ns_ = 0;

  // Shutdown.
  std::int64_t shutdown_start_ns_ = 0;
  std::int64_t still_since_ns_ = -1;
  // Weight support while damping: since when the drives are damped (-1: not damping), whether the
  // fault allows it, and the torques of this cycle.
  std::int64_t damping_since_ns_ = -1;
  bool support_allowed_ = true;
  bool support_lapsed_ = false;    // it could not be computed once in this episode
  bool support_retaken_ = false;   // and came back since (once only: fill_damping)
  std::uint64_t lost_joints_ = 0;  // drives that cannot deliver, this damping episode (bit: joint)
  double support_held_s_ = 0.0;    // how long the fade was put off for them
  std::array<double, hal::kMaxJoints> support_tau_Nm_{};
  std::array<double, hal::kMaxJoints> lower_from_rad_{};  // NaN: no velocity reference
  bool lower_from_pending_ = false;                       // taken at the first damping cycle
  int exit_cycles_ = 0;
  int gantry_release_cycles_ = 0;

  SpscRing<SupervisorEvent> events_{1024};
  std::vector<Finding> faults_, refusals_;
  std::vector<StateChange> states_;
  std::vector<LoweringRecord> lowerings_;
  bool watching_lowering_ = false;  // lowerings_.back() is this damping episode's
  DescentMonitor descent_;
  std::int64_t descent_last_ns_ = -1;  // the last IMU sample it integrated
  SupervisorCounters counters_{};
  CommandBatch batch_{};
};

}  // namespace stride::firmware
