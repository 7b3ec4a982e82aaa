#include "stride/firmware/supervisor.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <limits>
#include <span>
#include <stdexcept>

#include "stride/control/weight_support.hpp"
#include "stride/firmware/time_ns.hpp"

namespace stride::firmware {
namespace {

// Below this rotation rate, with every joint slower than kRestJointSpeed_radps, a robot being let
// down is at rest: its pelvis's velocity is 0 (the descent monitor's zero-velocity update). Looser
// than shutdown's stillness: the lowering's tracking keeps the joints creeping for seconds, while
// the vertical channel drifts (measured on open ground: with 0.1 rad/s on both, the estimate read
// up to 0.55 m/s high after a slow tip-over; with these, 0.38).
constexpr double kRestRate_radps = 0.2;
constexpr double kRestJointSpeed_radps = 0.3;

using hal::CanBusState;
using hal::DriveRequest;

PostureHoldConfig ramp_config(const RobotConfig& c) {
  PostureHoldConfig p = posture_hold_config(c);
  p.ramp_time_s = c.supervisor.ramp_time_s;
  p.enter_motor_mode = false;  // the supervisor enables the drives itself, one by one
  return p;
}

bool finite3(const std::array<double, 3>& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

// Fresh by the thresholds, and finite: the sensor checks that fault (sensors_ok) and that decide
// what the weight support may read (trusted_sensors).
bool imu_fresh(const hal::ImuState& imu, const Thresholds& th) {
  return imu.valid && imu.missed_reads <= th.imu_missed_reads_max;
}
bool imu_finite(const hal::ImuState& imu) {
  const auto& q = imu.world_q_imu_wxyz;
  return finite3(imu.gyro_radps) && finite3(imu.accel_mps2) && std::isfinite(q[0]) &&
         std::isfinite(q[1]) && std::isfinite(q[2]) && std::isfinite(q[3]);
}
// Fresh and finite: an IMU reading the weight support and the descent monitor may use.
bool imu_trusted(const hal::ImuState& imu, const Thresholds& th) {
  return imu_fresh(imu, th) && imu_finite(imu);
}
bool ft_fresh(const hal::FtState& ft, const Thresholds& th) {
  return ft.valid && ft.missed_reads <= th.ft_missed_reads_max;
}
bool ft_finite(const hal::FtState& ft) { return finite3(ft.force_N) && finite3(ft.torque_Nm); }

bool bus_failed(CanBusState s) {
  // Error-warning is the controller's early notice and still delivers frames; passive, bus-off and
  // down mean commands may not reach the drives.
  return s == CanBusState::kErrorPassive || s == CanBusState::kBusOff || s == CanBusState::kDown;
}

std::string fmt(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

}  // namespace

const char* to_string(SupervisorState s) noexcept {
  switch (s) {
    case SupervisorState::kDisarmed:
      return "disarmed";
    case SupervisorState::kProbing:
      return "probing";
    case SupervisorState::kEnabling:
      return "enabling";
    case SupervisorState::kRamping:
      return "ramping";
    case SupervisorState::kActive:
      return "active";
    case SupervisorState::kDamping:
      return "damping";
    case SupervisorState::kFault:
      return "fault";
    case SupervisorState::kShutdownDamping:
      return "shutdown_damping";
    case SupervisorState::kShutdownExit:
      return "shutdown_exit";
    case SupervisorState::kOff:
      return "off";
  }
  return "?";
}

const char* to_string(Issue issue) noexcept {
  switch (issue) {
    case Issue::kNone:
      return "none";
    case Issue::kEStop:
      return "estop";
    case Issue::kJointSilent:
      return "joint_silent";
    case Issue::kDriveError:
      return "drive_error";
    case Issue::kOverTemperature:
      return "over_temperature";
    case Issue::kImuStale:
      return "imu_stale";
    case Issue::kFtStale:
      return "ft_stale";
    case Issue::kImplausibleReplies:
      return "implausible_replies";
    case Issue::kPositionLimit:
      return "position_limit";
    case Issue::kVelocityLimit:
      return "velocity_limit";
    case Issue::kTorqueLimit:
      return "torque_limit";
    case Issue::kFall:
      return "fall";
    case Issue::kTilt:
      return "tilt";
    case Issue::kNonFiniteState:
      return "non_finite_state";
    case Issue::kNonFiniteEstimate:
      return "non_finite_estimate";
    case Issue::kNonFiniteCommand:
      return "non_finite_command";
    case Issue::kBusError:
      return "bus_error";
    case Issue::kTxDropped:
      return "tx_dropped";
    case Issue::kDeadlineMisses:
      return "deadline_misses";
    case Issue::kNoReply:
      return "no_reply";
    case Issue::kOutOfLimits:
      return "out_of_limits";
    case Issue::kShuttingDown:
      return "shutting_down";
  }
  return "?";
}

std::string describe(const Finding& f, const RobotConfig& c) {
  const bool has_joint = f.joint >= 0 && static_cast<std::size_t>(f.joint) < c.joints.size();
  const std::string joint = has_joint ? c.joints[static_cast<std::size_t>(f.joint)].name : "?";
  auto bus_name = [&]() -> std::string {
    if (f.device < 0 || static_cast<std::size_t>(f.device) >= c.buses.size()) return "bus ?";
    const BusConfig& b = c.buses[static_cast<std::size_t>(f.device)];
    return "bus " + b.name + " (" + b.interface + ")";
  };
  auto ft_name = [&]() -> std::string {
    if (f.device < 0 || static_cast<std::size_t>(f.device) >= c.ft_sensors.size()) return "ft ?";
    return "ft " + c.ft_sensors[static_cast<std::size_t>(f.device)].name;
  };
  switch (f.issue) {
    case Issue::kNone:
      return "none";
    case Issue::kEStop:
      return "e-stop";
    case Issue::kJointSilent:
      return joint + fmt(": no reply for %.0f cycles (limit %.0f)", f.value, f.limit);
    case Issue::kDriveError: {
      char code[16];
      std::snprintf(code, sizeof code, "0x%02X", static_cast<unsigned>(f.value));
      return joint + ": drive error code " + code;
    }
    case Issue::kOverTemperature:
      return joint + fmt(": %.0f degC (limit %.0f degC)", f.value, f.limit);
    case Issue::kImuStale:
      return fmt("imu: no sample for %.0f cycles (limit %.0f)", f.value, f.limit);
    case Issue::kFtStale:
      return ft_name() + fmt(": no sample for %.0f cycles (limit %.0f)", f.value, f.limit);
    case Issue::kImplausibleReplies:
      if (f.limit <= 0.0) {
        return joint + fmt(": %.0f replies rejected as implausible while arming (position outside "
                           "the calibrated range or jumping): check zero_offset_rad and direction",
                           f.value);
      }
      return joint + fmt(": %.1f implausible replies (limit %.0f within the window): malformed or "
                         "spoofed frames with its id",
                         f.value, f.limit);
    case Issue::kPositionLimit:
      return joint + fmt(": position %.3f rad beyond its limit %.3f rad", f.value, f.limit);
    case Issue::kVelocityLimit:
      return joint + fmt(": speed %.2f rad/s above its limit %.2f rad/s", f.value, f.limit);
    case Issue::kTorqueLimit:
      return joint + fmt(": torque %.1f N m above its limit %.1f N m", f.value, f.limit);
    case Issue::kFall:
      return "fall detected by the controller";
    case Issue::kTilt:
      return fmt("pelvis tilt %.2f rad (limit %.2f rad)", f.value, f.limit);
    case Issue::kNonFiniteState:
      if (has_joint) return joint + ": non-finite measurement";
      return (f.device >= 0 ? ft_name() : std::string("imu")) + ": non-finite measurement";
    case Issue::kNonFiniteEstimate:
      return "non-finite state estimate";
    case Issue::kNonFiniteCommand:
      return joint + ": non-finite setpoint from the controller";
    case Issue::kBusError:
      return bus_name() + ": " +
             hal::to_string(static_cast<CanBusState>(static_cast<int>(f.value)));
    case Issue::kTxDropped:
      return bus_name() + fmt(": commands dropped in %.0f consecutive cycles", f.value);
    case Issue::kDeadlineMisses:
      return fmt("%.0f consecutive deadline misses (limit %.0f)", f.value, f.limit);
    case Issue::kNoReply:
      return joint + fmt(": no reply within %.0f ms", f.limit * 1e3);
    case Issue::kOutOfLimits: {
      const JointLimits& l = c.joints[static_cast<std::size_t>(has_joint ? f.joint : 0)].limits;
      return joint + fmt(": measured %.3f rad, outside its limits [%.3f, %.3f] rad: check its "
                         "calibration (zero_offset_rad, direction) or move it by hand",
                         f.value, l.position_min_rad, l.position_max_rad);
    }
    case Issue::kShuttingDown:
      return "shutting down";
  }
  return "?";
}

Supervisor::Supervisor(const RobotConfig& config, Controller& inner, CommandSink* inner_sink,
                       SupervisedController* hooks, CommandBuffer& commands)
    : config_(config),
      inner_(inner),
      inner_sink_(inner_sink),
      hooks_(hooks),
      commands_(commands),
      ramp_(ramp_config(config)),
      lowering_(control::Quintic::rest_to_rest(0.0, 1.0, config.supervisor.lower_time_s)),
      support_fade_(control::Quintic::rest_to_rest(1.0, 0.0, config.supervisor.support_fade_s)) {
  n_ = config_.joints.size();
  if (n_ > hal::kMaxJoints) throw std::invalid_argument("Supervisor: too many joints");
  if (config_.buses.size() > hal::kMaxBuses)
    throw std::invalid_argument("Supervisor: too many buses");
  period_ns_ = config_.period_ns();
  const SupervisorSettings& s = config_.supervisor;
  if (s.damping_kd_Nm_s_per_rad.size() != n_) {
    throw std::invalid_argument("Supervisor: supervisor.damping_kd needs one value per joint");
  }
  for (std::size_t j = 0; j < n_; ++j) {
    const JointConfig& jc = config_.joints[j];
    const double kd = s.damping_kd_Nm_s_per_rad[j];
    // A zero damping gain would make a fault drop the robot instead of lowering it.
    if (!(kd > 0.0) || !std::isfinite(kd)) {
      throw std::invalid_argument("supervisor.damping_kd." + jc.name +
                                  ": must be > 0 (the default is joints[].gains.kd, which is " +
                                  std::to_string(jc.gains.kd_Nm_s_per_rad) + " here)");
    }
    // Speeds and torques are compared with the limits plus two steps of the reply's 12-bit
    // encoding: a drive saturating exactly at its limit reads up to one step above it.
    const hal::MitRanges& r = jc.ranges;
    limits_[j] = {jc.limits.position_min_rad, jc.limits.position_max_rad,
                  jc.limits.velocity_max_radps + 2.0 * (r.v_max_radps - r.v_min_radps) / 4095.0,
                  jc.limits.effort_max_Nm + 2.0 * (r.tau_max_Nm - r.tau_min_Nm) / 4095.0, kd};
    effort_max_[j] = jc.limits.effort_max_Nm;
  }
  bus_state_.fill(CanBusState::kActive);
  faults_.reserve(kHistoryCapacity);
  refusals_.reserve(kHistoryCapacity);
  states_.reserve(kHistoryCapacity);
  lowerings_.reserve(kHistoryCapacity);
}

bool Supervisor::monitoring() const {
  return state_ == SupervisorState::kEnabling || state_ == SupervisorState::kRamping ||
         state_ == SupervisorState::kActive || state_ == SupervisorState::kDamping;
}

void Supervisor::set_state(std::int64_t now_ns, SupervisorState s) {
  if (s == state_) return;
  if (states_.size() < states_.capacity()) states_.push_back({now_ns, state_, s});
  SupervisorEvent e;
  e.t_ns = now_ns;
  e.type = EventType::kState;
  e.from = state_;
  e.to = s;
  emit(e);
  const bool was_damping = damping_since_ns_ >= 0;
  const bool damping = s == SupervisorState::kDamping || s == SupervisorState::kFault ||
                       s == SupervisorState::kShutdownDamping;
  if (damping && !was_damping) {
    damping_since_ns_ = now_ns;
    // Only a robot the firmware was holding up is let down; damping that resumes after an arm
    // attempt (probing, enabling) finds it already down and stays damping alone.
    support_allowed_ = state_ == SupervisorState::kActive || state_ == SupervisorState::kRamping;
    watching_lowering_ = support_allowed_ && lowerings_.size() < lowerings_.capacity();
    if (watching_lowering_) {
      LoweringRecord lr;
      lr.start_ns = now_ns;
      lr.state = s;
      lr.cause = s == SupervisorState::kFault ? active_issue_.load() : Issue::kNone;
      lowerings_.push_back(lr);
      descent_.begin_episode();
    }
    lost_joints_ = 0;
    support_held_s_ = 0.0;
    support_lapsed_ = false;
    support_retaken_ = false;
    lower_from_pending_ = true;
  } else if (!damping) {
    damping_since_ns_ = -1;
    watching_lowering_ = false;
  }
  state_ = s;
  published_state_.store(s);
}

void Supervisor::track_descent(std::int64_t now_ns, const hal::RobotState& st) {
  if (!config_.imu || !imu_trusted(st.imu, config_.thresholds) || !st.imu.fresh) return;
  // A gap longer than this (a stale IMU, a stalled loop) is not integrated across.
  constexpr std::int64_t kMaxGap_ns = 100'000'000;
  const std::int64_t gap_ns = descent_last_ns_ >= 0 ? now_ns - descent_last_ns_ : 0;
  descent_last_ns_ = now_ns;
  if (gap_ns <= 0 || gap_ns > kMaxGap_ns) return;
  const bool down = damping_since_ns_ >= 0;
  bool at_rest = down;
  if (down) {
    const auto& g = st.imu.gyro_radps;
    at_rest = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]) < kRestRate_radps;
    const std::size_t n = std::min(n_, st.num_joints);
    for (std::size_t j = 0; at_rest && j < n; ++j) {
      const hal::JointState& js = st.joints[j];
      // A silent joint cannot be judged: the others and the IMU's rate decide.
      if (!js.valid || js.missed_reads > config_.thresholds.joint_missed_reads_max) continue;
      at_rest = std::abs(js.dq_radps) < kRestJointSpeed_radps;
    }
  }
  descent_.update({.dt_s = 1e-9 * static_cast<double>(gap_ns),
                   .world_q_imu_wxyz = st.imu.world_q_imu_wxyz,
                   .accel_mps2 = st.imu.accel_mps2,
                   .accel_saturated = st.imu.accel_saturated,
                   .up = !down,
                   .at_rest = at_rest});
}

void Supervisor::watch_lowering(std::int64_t now_ns, const hal::RobotState& st) {
  if (!watching_lowering_ || !config_.imu) return;
  LoweringRecord& lr = lowerings_.back();
  if (!imu_trusted(st.imu, config_.thresholds)) {
    lr.imu_lost = true;
    return;
  }
  if (lr.imu_lost) return;  // the velocity integrated across the gap is unknown
  ++lr.imu_cycles;
  const double tilt = tilt_rad(st);
  const auto& a = st.imu.accel_mps2;
  lr.max_tilt_rad = std::max(lr.max_tilt_rad, tilt);
  lr.peak_accel_mps2 =
      std::max(lr.peak_accel_mps2, std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]));
  lr.max_descent_mps = std::max(lr.max_descent_mps, descent_.max_descent_mps());
  // Each said once per episode; the finding carries the episode's start and cause.
  auto report = [&](EventType type, double value, double limit) {
    SupervisorEvent e;
    e.t_ns = now_ns;
    e.type = type;
    e.finding.t_ns = lr.start_ns;
    e.finding.issue = lr.cause;
    e.finding.value = value;
    e.finding.limit = limit;
    e.from = lr.state;
    e.to = state_;
    emit(e);
  };
  const SupervisorSettings& s = config_.supervisor;
  if (!lr.dropped && lr.max_descent_mps > s.lowered_descent_max_mps) {
    lr.dropped = true;
    lr.dropped_ns = now_ns;
    report(EventType::kDropped, lr.max_descent_mps, s.lowered_descent_max_mps);
  }
  if (!lr.tipped_over && tilt > s.tilt_max_rad) {
    lr.tipped_over = true;
    lr.tipped_ns = now_ns;
    report(EventType::kTippedOver, tilt, s.tilt_max_rad);
  }
}

bool Supervisor::fill_damping(std::int64_t now_ns, const hal::RobotState& st,
                              hal::RobotCommand& cmd, bool supported) {
  watch_lowering(now_ns, st);
  const std::size_t n = std::min(n_, cmd.num_joints);
  const SupervisorSettings& ss = config_.supervisor;
  // Into damping: the lowering's time and the support's, which starts fading after it and the hold.
  const double t_s =
      damping_since_ns_ >= 0 ? 1e-9 * static_cast<double>(now_ns - damping_since_ns_) : 0.0;
  double fade_t_s = t_s - ss.lower_time_s - ss.support_hold_s - support_held_s_;
  // Without one of its drives the folded robot need not rest on its joint stops (a dead hip lets
  // it fold on once the support has gone, faster than damping alone lets it down): the support
  // is held while the fault lasts, and a shutdown fades it.
  if (lost_joints_ != 0 && state_ == SupervisorState::kFault && fade_t_s > 0.0) {
    support_held_s_ += fade_t_s;
    fade_t_s = 0.0;
  }
  // Exactly 0 once faded (the polynomial's end value need not be): shutdown waits for it.
  const double share = supported && support_allowed_ && hooks_ && damping_since_ns_ >= 0 &&
                               fade_t_s < ss.support_fade_s
                           ? support_fade_.at(fade_t_s).position
                           : 0.0;
  const bool support =
      share > 0.0 && hooks_->weight_support(st, trusted_sensors(st),
                                            std::span<double>(support_tau_Nm_.data(), n_));
  if (support) ++counters_.supported_damping_cycles;
  // Support that could not be computed once (a joint stopped answering, neither the IMU nor the F/T
  // sensors trusted) is not taken up again in this episode: the robot has been let go meanwhile.
  // Once, though, with one drive lost in this fault: a silent joint of the leg that carries on one
  // foot has no position until the other foot lands, and the ground that foot lands on gives it
  // back (walking_controller_adapter.cpp). Measured over the long sweep's silent drives: 33 -> 23
  // of 108 cases over 1 m/s, mean 0.85 -> 0.75 m/s. Taken up as often as it comes back: 22 and
  // 0.72, but a support that comes and goes shakes some robots off their feet (0.75 -> 1.69 m/s, a
  // hip pitch at the end of a step). With a bus's three drives lost, taken up again it lapsed
  // within a fraction of a second in most cases, and did worse (each bus down at 9 walking
  // phases: 17 -> 18 of 36 over 1 m/s, mean 1.02 -> 1.05 m/s).
  if (share > 0.0 && !support) {
    if (std::popcount(lost_joints_) != 1 || support_retaken_) support_allowed_ = false;
    support_lapsed_ = true;
  } else if (support && support_lapsed_) {
    support_retaken_ = true;
  }
  if (lower_from_pending_ && damping_since_ns_ >= 0) {
    lower_from_pending_ = false;
    for (std::size_t j = 0; j < n; ++j) {
      const hal::JointState& js = st.joints[j];
      lower_from_rad_[j] =
          js.valid && std::isfinite(js.q_rad) ? js.q_rad : std::numeric_limits<double>::quiet_NaN();
    }
  }
  // The lowering path's rate (minimum jerk from where the joints were to the lowered posture, 1/s):
  // only while the weight is carried, so that the damping lowers the robot rather than fights it.
  const double rate = support && t_s < ss.lower_time_s ? lowering_.at(t_s).velocity : 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    hal::JointCommand& jc = cmd.joints[j];
    jc = {};
    jc.request = DriveRequest::kCommand;
    // kp is 0, so q only matters to a drive that ignores kp: send where the joint is.
    jc.q_rad = st.joints[j].valid && std::isfinite(st.joints[j].q_rad) ? st.joints[j].q_rad : 0.0;
    jc.kd_Nm_s_per_rad = limits_[j].damping_kd;
    const bool lost = (lost_joints_ & control::joint_bit(static_cast<int>(j))) != 0;
    if (support && !lost && std::isfinite(support_tau_Nm_[j])) {
      jc.tau_ff_Nm = std::clamp(share * support_tau_Nm_[j], -effort_max_[j], effort_max_[j]);
    }
    const double to = j < ss.lowered_posture_rad.size() ? ss.lowered_posture_rad[j]
                                                        : std::numeric_limits<double>::quiet_NaN();
    if (!support || !std::isfinite(to) || !std::isfinite(lower_from_rad_[j])) continue;
    jc.dq_radps = (to - lower_from_rad_[j]) * rate;
    // The path's velocity alone leaves what the model's statics got wrong as a posture error that
    // nothing takes back. Closing on the path's position brings the joints to the lowered posture,
    // whose joint stops hold the robot once the support has gone.
    // Bounded, so that a joint held back (an obstacle, a leg caught) is not pushed harder and
    // harder: at most kd x kMaxTracking_radps beyond the path's own velocity.
    const hal::JointState& js = st.joints[j];
    if (ss.lowering_tracking_per_s > 0.0 && js.valid && std::isfinite(js.q_rad)) {
      constexpr double kMaxTracking_radps = 0.5;
      const double progress = t_s < ss.lower_time_s ? lowering_.at(t_s).position : 1.0;
      const double q_path = lower_from_rad_[j] + (to - lower_from_rad_[j]) * progress;
      const double track = std::clamp(ss.lowering_tracking_per_s * (q_path - js.q_rad),
                                      -kMaxTracking_radps, kMaxTracking_radps);
      jc.dq_radps = std::clamp(jc.dq_radps + track, -limits_[j].dq_max, limits_[j].dq_max);
    }
  }
  return support;
}

void Supervisor::track_buses(std::int64_t now_ns, const hal::RobotState& st) {
  const std::size_t nb = std::min(st.num_buses, hal::kMaxBuses);
  for (std::size_t b = 0; b < nb; ++b) {
    const hal::BusStatus& bs = st.buses[b];
    if (bs.state != bus_state_[b]) {
      SupervisorEvent e;
      e.t_ns = now_ns;
      e.type = EventType::kBusState;
      e.finding = {now_ns,
                   Issue::kBusError,
                   -1,
                   static_cast<std::int16_t>(b),
                   static_cast<double>(bs.state),
                   static_cast<double>(bus_state_[b])};
      emit(e);
      bus_state_[b] = bs.state;
    }
    if (bs.counters.tx_dropped > tx_dropped_seen_[b]) {
      ++tx_drop_cycles_[b];
    } else {
      tx_drop_cycles_[b] = 0;
    }
    tx_dropped_seen_[b] = bs.counters.tx_dropped;
    const std::uint64_t rx_dropped = bs.counters.rx_dropped_overflow;
    const bool motor_mode =
        state_ >= SupervisorState::kEnabling && state_ <= SupervisorState::kShutdownDamping;
    if (motor_mode && rx_dropped > rx_dropped_seen_[b]) {
      rx_dropped_in_motor_mode_[b] += rx_dropped - rx_dropped_seen_[b];
    }
    rx_dropped_seen_[b] = rx_dropped;
  }
}

void Supervisor::track_rejections(std::int64_t now_ns, const hal::RobotState& st) {
  const SupervisorSettings& s = config_.supervisor;
  // Leaky bucket per drive: every rejected reply adds one, the bucket drains at
  // implausible_replies_max per implausible_window_s. Above the maximum = more than that many
  // within the window; a lone bad frame is counted and ignored.
  const double dt_s = rejections_primed_ ? 1e-9 * static_cast<double>(now_ns - last_step_ns_) : 0.0;
  const double leak =
      static_cast<double>(s.implausible_replies_max) / s.implausible_window_s * std::max(dt_s, 0.0);
  const std::size_t n = std::min(n_, st.num_joints);
  for (std::size_t j = 0; j < n; ++j) {
    const std::uint64_t r = st.joints[j].rejected_frames;
    const std::uint64_t delta =
        rejections_primed_ && r >= rejected_seen_[j] ? r - rejected_seen_[j] : 0;
    rejected_seen_[j] = r;
    implausible_bucket_[j] =
        std::max(0.0, implausible_bucket_[j] - leak) + static_cast<double>(delta);
  }
  rejections_primed_ = true;
}

bool Supervisor::sensors_ok(const hal::RobotState& st, Finding& f) const {
  const Thresholds& th = config_.thresholds;
  const std::size_t nb = std::min(st.num_buses, hal::kMaxBuses);
  for (std::size_t b = 0; b < nb; ++b) {
    if (bus_failed(st.buses[b].state)) {
      f.issue = Issue::kBusError;
      f.device = static_cast<std::int16_t>(b);
      f.value = static_cast<double>(st.buses[b].state);
      return false;
    }
  }
  if (config_.imu) {
    if (!imu_fresh(st.imu, th)) {
      f.issue = Issue::kImuStale;
      f.value = st.imu.missed_reads;
      f.limit = th.imu_missed_reads_max;
      return false;
    }
    if (!imu_finite(st.imu)) {
      f.issue = Issue::kNonFiniteState;
      return false;
    }
  }
  const std::size_t nft = std::min(st.num_ft, hal::kMaxFtSensors);
  for (std::size_t i = 0; i < nft; ++i) {
    const hal::FtState& ft = st.ft[i];
    if (!ft_fresh(ft, th)) {
      f.issue = Issue::kFtStale;
      f.device = static_cast<std::int16_t>(i);
      f.value = ft.missed_reads;
      f.limit = th.ft_missed_reads_max;
      return false;
    }
    if (!ft_finite(ft)) {
      f.issue = Issue::kNonFiniteState;
      f.device = static_cast<std::int16_t>(i);
      return false;
    }
  }
  return true;
}

SupervisedController::SensorTrust Supervisor::trusted_sensors(const hal::RobotState& st) const {
  const Thresholds& th = config_.thresholds;
  SupervisedController::SensorTrust t;
  t.imu = config_.imu && imu_trusted(st.imu, th);
  t.lost_joints = lost_joints_;
  const std::size_t nft = std::min(st.num_ft, hal::kMaxFtSensors);
  t.ft = 0;
  for (std::size_t i = 0; i < nft; ++i) {
    if (ft_fresh(st.ft[i], th) && ft_finite(st.ft[i])) t.ft |= std::uint32_t{1} << i;
  }
  return t;
}

double Supervisor::tilt_rad(const hal::RobotState& st) const {
  // Angle between the IMU's z axis and the world's: R_zz = 1 - 2 (x^2 + y^2) for q = (w, x, y, z).
  const auto& q = st.imu.world_q_imu_wxyz;
  const double n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  if (!(n2 > 0.0)) return 0.0;
  const double rzz = 1.0 - 2.0 * (q[1] * q[1] + q[2] * q[2]) / n2;
  return std::acos(std::clamp(rzz, -1.0, 1.0));
}

bool Supervisor::check_faults(std::int64_t now_ns, const hal::RobotState& st, Finding& f) {
  const Thresholds& th = config_.thresholds;
  const SupervisorSettings& s = config_.supervisor;
  f = {};
  f.t_ns = now_ns;
  const std::size_t nb = std::min(st.num_buses, hal::kMaxBuses);
  for (std::size_t b = 0; b < nb; ++b) {
    if (tx_drop_cycles_[b] > th.joint_missed_reads_max) {
      f.issue = Issue::kTxDropped;
      f.device = static_cast<std::int16_t>(b);
      f.value = tx_drop_cycles_[b];
      f.limit = th.joint_missed_reads_max;
      return true;
    }
  }
  if (!sensors_ok(st, f)) return true;

  const std::size_t n = std::min(n_, st.num_joints);
  for (std::size_t j = 0; j < n; ++j) {
    const hal::JointState& js = st.joints[j];
    const JointLimitsRt& l = limits_[j];
    f.joint = static_cast<std::int16_t>(j);
    if (!std::isfinite(js.q_rad) || !std::isfinite(js.dq_radps) || !std::isfinite(js.tau_Nm)) {
      f.issue = Issue::kNonFiniteState;
      return true;
    }
    if (js.missed_reads > th.joint_missed_reads_max) {
      f.issue = Issue::kJointSilent;
      f.value = js.missed_reads;
      f.limit = th.joint_missed_reads_max;
      return true;
    }
    if (js.drive_error != 0) {
      f.issue = Issue::kDriveError;
      f.value = js.drive_error;
      return true;
    }
    if (js.has_temperature && js.temperature_C > s.temperature_max_C) {
      f.issue = Issue::kOverTemperature;
      f.value = js.temperature_C;
      f.limit = s.temperature_max_C;
      return true;
    }
    if (implausible_bucket_[j] > static_cast<double>(s.implausible_replies_max)) {
      f.issue = Issue::kImplausibleReplies;
      f.value = implausible_bucket_[j];
      f.limit = s.implausible_replies_max;
      return true;
    }
    const double lo = l.q_min - s.position_limit_margin_rad;
    const double hi = l.q_max + s.position_limit_margin_rad;
    q_over_[j] = (js.q_rad < lo || js.q_rad > hi) ? q_over_[j] + 1 : 0;
    dq_over_[j] = std::abs(js.dq_radps) > l.dq_max ? dq_over_[j] + 1 : 0;
    tau_over_[j] = std::abs(js.tau_Nm) > l.tau_max ? tau_over_[j] + 1 : 0;
    if (q_over_[j] >= s.limit_violation_cycles) {
      f.issue = Issue::kPositionLimit;
      f.value = js.q_rad;
      f.limit = js.q_rad < lo ? l.q_min : l.q_max;
      return true;
    }
    if (dq_over_[j] >= s.limit_violation_cycles) {
      f.issue = Issue::kVelocityLimit;
      f.value = js.dq_radps;
      f.limit = config_.joints[j].limits.velocity_max_radps;
      return true;
    }
    if (tau_over_[j] >= s.limit_violation_cycles) {
      f.issue = Issue::kTorqueLimit;
      f.value = js.tau_Nm;
      f.limit = effort_max_[j];
      return true;
    }
  }
  f.joint = -1;
  // A robot being lowered by an operator's damp command tilts as it folds; only a robot that is
  // meant to stand has fallen when it tilts.
  if (config_.imu && state_ != SupervisorState::kDamping) {
    const double tilt = tilt_rad(st);
    if (tilt > s.tilt_max_rad) {
      f.issue = Issue::kTilt;
      f.value = tilt;
      f.limit = s.tilt_max_rad;
      return true;
    }
  }
  if (timing_ && timing_->consecutive_misses() >= th.deadline_misses_consecutive_max) {
    f.issue = Issue::kDeadlineMisses;
    f.value = timing_->consecutive_misses();
    f.limit = th.deadline_misses_consecutive_max;
    return true;
  }
  return false;
}

bool Supervisor::check_arming(const hal::RobotState& st, Finding& f) const {
  const SupervisorSettings& s = config_.supervisor;
  if (!sensors_ok(st, f)) return true;
  const std::size_t n = std::min(n_, st.num_joints);
  for (std::size_t j = 0; j < n; ++j) {
    const hal::JointState& js = st.joints[j];
    const JointLimitsRt& l = limits_[j];
    f.joint = static_cast<std::int16_t>(j);
    if (!std::isfinite(js.q_rad) || !std::isfinite(js.dq_radps) || !std::isfinite(js.tau_Nm)) {
      f.issue = Issue::kNonFiniteState;
      return true;
    }
    if (js.drive_error != 0) {
      f.issue = Issue::kDriveError;
      f.value = js.drive_error;
      return true;
    }
    if (js.has_temperature && js.temperature_C > s.temperature_max_C) {
      f.issue = Issue::kOverTemperature;
      f.value = js.temperature_C;
      f.limit = s.temperature_max_C;
      return true;
    }
    if (js.rejected_frames > probe_rejected_base_[j]) {
      f.issue = Issue::kImplausibleReplies;
      f.value = static_cast<double>(js.rejected_frames - probe_rejected_base_[j]);
      f.limit = 0.0;  // marks "while arming" for describe()
      return true;
    }
    if (js.q_rad < l.q_min - s.arm_position_margin_rad ||
        js.q_rad > l.q_max + s.arm_position_margin_rad) {
      f.issue = Issue::kOutOfLimits;
      f.value = js.q_rad;
      f.limit = js.q_rad < l.q_min ? l.q_min : l.q_max;
      return true;
    }
  }
  f.joint = -1;
  if (config_.imu) {
    // The ramp to standing moves joint by joint and does not balance: from a robot folded on
    // open ground it tips the robot over. Hanging in the gantry or held upright, the pelvis is
    // level.
    const double tilt = tilt_rad(st);
    const double limit = std::min(s.tilt_max_rad, s.arm_tilt_max_rad);
    if (tilt > limit) {
      f.issue = Issue::kTilt;
      f.value = tilt;
      f.limit = limit;
      return true;
    }
  }
  return false;
}

bool Supervisor::check_inner(const hal::RobotState& st, hal::RobotCommand& cmd, Finding& f) {
  f.joint = -1;
  if (hooks_) {
    if (hooks_->fallen()) {
      f.issue = Issue::kFall;
      return true;
    }
    if (!hooks_->estimate_finite()) {
      f.issue = Issue::kNonFiniteEstimate;
      return true;
    }
  }
  const std::size_t n = std::min(n_, cmd.num_joints);
  for (std::size_t j = 0; j < n; ++j) {
    hal::JointCommand& jc = cmd.joints[j];
    const JointLimitsRt& l = limits_[j];
    if (jc.request != DriveRequest::kCommand) {
      // Only setpoints come from the inner controller: a forgotten joint (kNone) would go limp and
      // motor-mode or set-zero frames are the supervisor's business. Damp that joint instead.
      if (counters_.drive_gaps++ == 0) {
        SupervisorEvent e;
        e.t_ns = st.stamp_ns;
        e.type = EventType::kDriveGap;
        e.finding.joint = static_cast<std::int16_t>(j);
        emit(e);
      }
      jc = {};
      jc.request = DriveRequest::kCommand;
      jc.q_rad = st.joints[j].q_rad;
      jc.kd_Nm_s_per_rad = l.damping_kd;
      continue;
    }
    if (!std::isfinite(jc.q_rad) || !std::isfinite(jc.dq_radps) ||
        !std::isfinite(jc.kp_Nm_per_rad) || !std::isfinite(jc.kd_Nm_s_per_rad) ||
        !std::isfinite(jc.tau_ff_Nm)) {
      f.issue = Issue::kNonFiniteCommand;
      f.joint = static_cast<std::int16_t>(j);
      return true;
    }
    const double q = std::clamp(jc.q_rad, l.q_min, l.q_max);
    const double tau = std::clamp(jc.tau_ff_Nm, -effort_max_[j], effort_max_[j]);
    if (q != jc.q_rad || tau != jc.tau_ff_Nm || jc.kp_Nm_per_rad < 0.0 ||
        jc.kd_Nm_s_per_rad < 0.0) {
      ++counters_.setpoints_clamped;
    }
    jc.q_rad = q;
    jc.tau_ff_Nm = tau;
    jc.kp_Nm_per_rad = std::max(jc.kp_Nm_per_rad, 0.0);
    jc.kd_Nm_s_per_rad = std::max(jc.kd_Nm_s_per_rad, 0.0);
  }
  return false;
}

bool Supervisor::forward(std::int64_t now_ns, const Command& c, CommandKind kind) {
  SupervisorEvent e;
  e.t_ns = now_ns;
  e.command = kind;
  const char* reason = nullptr;
  const bool ok = inner_sink_->submit(now_ns, c, &reason);
  if (ok) {
    ++counters_.commands_forwarded;
    e.type = EventType::kCommand;
  } else {
    ++counters_.commands_rejected;
    e.type = EventType::kCommandRejected;
    e.reason = reason ? reason : "refused by the controller";
  }
  // Localization arrives at 10 Hz or more: counted, never logged one by one.
  if (kind != CommandKind::kLocalization) emit(e);
  return ok;
}

void Supervisor::start_arming(std::int64_t now_ns) {
  before_arming_ = state_;
  probe_start_ns_ = now_ns;
  answered_.fill(false);
  probe_rejected_base_ = rejected_seen_;
  set_state(now_ns, SupervisorState::kProbing);
}

void Supervisor::refuse_arming(std::int64_t now_ns, const Finding& f) {
  ++counters_.arms_refused;
  Finding r = f;
  r.t_ns = now_ns;
  if (refusals_.size() < refusals_.capacity()) refusals_.push_back(r);
  SupervisorEvent e;
  e.t_ns = now_ns;
  e.type = EventType::kArmRefused;
  e.finding = r;
  emit(e);
  SupervisorState back = before_arming_;
  if (back == SupervisorState::kDisarmed && motors_enabled_) back = SupervisorState::kDamping;
  set_state(now_ns, back);
}

void Supervisor::enter_fault(std::int64_t now_ns, const Finding& f) {
  ++counters_.faults;
  Finding r = f;
  r.t_ns = now_ns;
  if (faults_.size() < faults_.capacity()) faults_.push_back(r);
  active_issue_.store(r.issue);
  SupervisorEvent e;
  e.t_ns = now_ns;
  e.type = EventType::kFault;
  e.finding = r;
  emit(e);
  set_state(now_ns, SupervisorState::kFault);
  // A drive that cannot deliver (silent, in error, overheating, out of reach on its bus) is spared
  // by the weight support: the other joints and the ground forces take its share. A stale or
  // corrupt sensor is left out of it each cycle instead (trusted_sensors()), and a working joint's
  // corrupt measurement makes the support refuse.
  switch (r.issue) {
    case Issue::kJointSilent:
    case Issue::kDriveError:
    case Issue::kOverTemperature:
      lost_joints_ |= control::joint_bit(r.joint);
      break;
    case Issue::kBusError:  // the drives on that bus are out of reach
    case Issue::kTxDropped:
      for (std::size_t j = 0; j < n_; ++j) {
        if (static_cast<int>(config_.joints[j].bus) == r.device)
          lost_joints_ |= control::joint_bit(static_cast<int>(j));
      }
      break;
    default:
      break;
  }
  watchdog_armed_ = false;
  fault_count_.fetch_add(1);
}

void Supervisor::begin_shutdown(std::int64_t now_ns) {
  if (!motors_enabled_) {
    set_state(now_ns, SupervisorState::kOff);
    return;
  }
  shutdown_start_ns_ = now_ns;
  still_since_ns_ = -1;
  set_state(now_ns, SupervisorState::kShutdownDamping);
}

void Supervisor::handle_command(std::int64_t now_ns, const hal::RobotState& st,
                                const StampedCommand& sc) {
  (void)st;
  const CommandKind kind = kind_of(sc.command);
  SupervisorEvent e;
  e.t_ns = now_ns;
  e.command = kind;
  auto reject = [&](const char* why) {
    ++counters_.commands_rejected;
    e.type = EventType::kCommandRejected;
    e.reason = why;
    emit(e);
  };
  auto accept = [&](const char* note) {
    e.type = EventType::kCommand;
    e.reason = note;
    emit(e);
  };
  const bool shutting_down = state_ == SupervisorState::kShutdownDamping ||
                             state_ == SupervisorState::kShutdownExit ||
                             state_ == SupervisorState::kOff;
  switch (kind) {
    case CommandKind::kEStop: {
      if (shutting_down) return reject("shutting down: already damping");
      if (state_ == SupervisorState::kDisarmed && !motors_enabled_) {
        return accept("disarmed: nothing to stop");
      }
      // A repeated e-stop (an operator's tool resends one until it hears back) changes nothing:
      // the robot is already being lowered. Recorded again, each copy cost a black-box dump.
      if (state_ == SupervisorState::kFault && active_issue_.load() == Issue::kEStop) {
        return accept("already e-stopped: damping");
      }
      Finding f;
      f.issue = Issue::kEStop;
      enter_fault(now_ns, f);
      return;
    }
    case CommandKind::kDamp:
      switch (state_) {
        case SupervisorState::kEnabling:
        case SupervisorState::kRamping:
        case SupervisorState::kActive:
          accept(nullptr);
          set_state(now_ns, SupervisorState::kDamping);
          return;
        case SupervisorState::kProbing:
          accept("arming aborted");
          set_state(now_ns, motors_enabled_ && before_arming_ == SupervisorState::kDisarmed
                                ? SupervisorState::kDamping
                                : before_arming_);
          return;
        case SupervisorState::kDamping:
        case SupervisorState::kFault:
          return accept("already damping");
        default:
          return reject(shutting_down ? "shutting down" : "disarmed: nothing to damp");
      }
    case CommandKind::kArm:
      ++counters_.arm_requests;
      if (shutting_down || shutdown_requested_.load(std::memory_order_relaxed)) {
        Finding f;
        f.issue = Issue::kShuttingDown;
        refuse_arming(now_ns, f);
        return;
      }
      if (state_ == SupervisorState::kDisarmed || state_ == SupervisorState::kDamping ||
          state_ == SupervisorState::kFault) {
        accept(state_ == SupervisorState::kFault ? "clearing the fault" : nullptr);
        start_arming(now_ns);
        return;
      }
      return reject("already armed or arming");
    case CommandKind::kStand:
      if (state_ != SupervisorState::kActive) return reject("not armed");
      watchdog_armed_ = false;
      if (!inner_sink_) return accept("standing");
      forward(now_ns, sc.command, kind);
      return;
    case CommandKind::kWalkVelocity:
    case CommandKind::kGoal:
    case CommandKind::kFootsteps: {
      if (state_ != SupervisorState::kActive) return reject("not armed and standing");
      if (!inner_sink_) return reject("the inner controller takes no walking commands");
      if (!forward(now_ns, sc.command, kind)) return;
      // Only an open-ended velocity command is a stream the operator must keep renewing; a plan or
      // a velocity with a duration ends by itself.
      const auto* v = std::get_if<WalkVelocityCommand>(&sc.command);
      watchdog_armed_ = v != nullptr && v->duration_s == 0.0;
      last_walk_ns_ = now_ns;
      return;
    }
    case CommandKind::kLocalization:
      if (inner_sink_) forward(now_ns, sc.command, kind);
      return;
  }
}

void Supervisor::step(std::int64_t now_ns, const hal::RobotState& st, hal::RobotCommand& cmd) {
  const SupervisorSettings& s = config_.supervisor;
  const Thresholds& th = config_.thresholds;
  const std::size_t n = std::min(n_, cmd.num_joints);

  track_buses(now_ns, st);
  track_rejections(now_ns, st);
  track_descent(now_ns, st);

  commands_.poll(batch_);
  for (std::size_t i = 0; i < batch_.size; ++i) handle_command(now_ns, st, *batch_.items[i]);
  if (shutdown_requested_.load(std::memory_order_relaxed) &&
      state_ != SupervisorState::kShutdownDamping && state_ != SupervisorState::kShutdownExit &&
      state_ != SupervisorState::kOff) {
    begin_shutdown(now_ns);
  }

  if (monitoring()) {
    Finding f;
    if (check_faults(now_ns, st, f)) enter_fault(now_ns, f);
  }

  switch (state_) {
    case SupervisorState::kDisarmed:
    case SupervisorState::kOff:
      break;  // the core reset every request to kNone: nothing is sent

    case SupervisorState::kProbing: {
      fill_damping(now_ns, st, cmd, false);
      bool all = n == n_;
      for (std::size_t j = 0; j < n; ++j) {
        answered_[j] = answered_[j] || st.joints[j].fresh;
        all = all && answered_[j];
      }
      Finding f;
      f.t_ns = now_ns;
      if (all) {
        if (check_arming(st, f)) {
          refuse_arming(now_ns, f);
        } else {
          enable_next_ = 0;
          set_state(now_ns, SupervisorState::kEnabling);
        }
      } else if (now_ns - probe_start_ns_ > seconds_to_ns(s.arm_probe_timeout_s)) {
        if (sensors_ok(st, f)) {
          for (std::size_t j = 0; j < n; ++j) {
            if (answered_[j]) continue;
            f.joint = static_cast<std::int16_t>(j);
            if (st.joints[j].rejected_frames > probe_rejected_base_[j]) {
              f.issue = Issue::kImplausibleReplies;
              f.value = static_cast<double>(st.joints[j].rejected_frames - probe_rejected_base_[j]);
              f.limit = 0.0;
            } else {
              f.issue = Issue::kNoReply;
              f.value = st.joints[j].missed_reads;
              f.limit = s.arm_probe_timeout_s;
            }
            break;
          }
        }
        refuse_arming(now_ns, f);
      }
      break;
    }

    case SupervisorState::kEnabling:
      fill_damping(now_ns, st, cmd, false);
      if (enable_next_ < n) {
        hal::JointCommand& jc = cmd.joints[enable_next_++];
        jc = {};
        jc.request = DriveRequest::kEnterMotorMode;
        motors_enabled_ = true;
        break;
      }
      ramp_.restart_ramp();
      set_state(now_ns, SupervisorState::kRamping);
      [[fallthrough]];

    case SupervisorState::kRamping:
      ramp_.step(now_ns, st, cmd);
      if (ramp_.phase() == PostureHold::Phase::kHolding) {
        ++counters_.arms_completed;
        watchdog_armed_ = false;
        active_issue_.store(Issue::kNone);
        if (hooks_) hooks_->engage(now_ns, st);
        set_state(now_ns, SupervisorState::kActive);
        if (config_.gantry) {
          // Standing on its own legs at full stiffness: let the hoist go. The controller then
          // waits for the feet to carry the weight before it balances.
          gantry_release_cycles_ = kGantryReleaseCycles;
          ++counters_.gantry_releases;
          counters_.gantry_release_ns = now_ns;
        }
      }
      break;

    case SupervisorState::kActive: {
      if (watchdog_armed_ && now_ns - last_walk_ns_ > seconds_to_ns(s.command_timeout_s)) {
        watchdog_armed_ = false;
        ++counters_.watchdog_stops;
        SupervisorEvent e;
        e.t_ns = now_ns;
        e.type = EventType::kWatchdogStop;
        e.command = CommandKind::kWalkVelocity;
        emit(e);
        if (inner_sink_) forward(now_ns, Command{StandCommand{}}, CommandKind::kStand);
      }
      inner_.step(now_ns, st, cmd);
      if (gantry_release_cycles_ > 0) {
        --gantry_release_cycles_;
        cmd.gantry = hal::GantryRequest::kRelease;
      }
      Finding f;
      f.t_ns = now_ns;
      if (check_inner(st, cmd, f)) {
        enter_fault(now_ns, f);
        fill_damping(now_ns, st, cmd, true);
      }
      break;
    }

    case SupervisorState::kDamping:
    case SupervisorState::kFault:
      fill_damping(now_ns, st, cmd, true);
      break;

    case SupervisorState::kShutdownDamping: {
      // While the support lasts the robot is being let down: stillness and the time-out count
      // from its end.
      const bool supporting = fill_damping(now_ns, st, cmd, true);
      if (supporting) shutdown_start_ns_ = now_ns;
      bool still = !supporting;
      for (std::size_t j = 0; j < n; ++j) {
        // A silent joint cannot be judged; the time-out bounds the wait.
        const hal::JointState& js = st.joints[j];
        if (js.missed_reads <= th.joint_missed_reads_max &&
            !(std::abs(js.dq_radps) < s.still_velocity_radps)) {
          still = false;
        }
      }
      if (!still) {
        still_since_ns_ = -1;
      } else if (still_since_ns_ < 0) {
        still_since_ns_ = now_ns;
      }
      const bool settled =
          still_since_ns_ >= 0 && now_ns - still_since_ns_ >= seconds_to_ns(s.still_time_s);
      if (settled || now_ns - shutdown_start_ns_ >= seconds_to_ns(s.shutdown_timeout_s)) {
        exit_cycles_ = 0;
        set_state(now_ns, SupervisorState::kShutdownExit);
      }
      break;
    }

    case SupervisorState::kShutdownExit:
      for (std::size_t j = 0; j < n; ++j) {
        cmd.joints[j] = {};
        cmd.joints[j].request = DriveRequest::kExitMotorMode;
      }
      if (++exit_cycles_ >= kExitCycles) {
        motors_enabled_ = false;
        set_state(now_ns, SupervisorState::kOff);
      }
      break;
  }
  last_step_ns_ = now_ns;
}

void Supervisor::fill_report(ControllerReport& report) const {
  inner_.fill_report(report);
  report.faults = counters_.faults;
}

}  // namespace stride::firmware
