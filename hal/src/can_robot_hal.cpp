#include "stride/hal/can_robot_hal.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <span>
#include <stdexcept>
#include <utility>

#include "stride/hal/gantry_protocol.hpp"

namespace stride::hal {
namespace {

constexpr std::uint32_t kMaxStandardId = 0x7FF;

std::string num(double x) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return buf;
}

std::string hex_id(std::uint32_t id) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%03X", id);
  return buf;
}

std::string joint_path(std::size_t i) { return "joints[" + std::to_string(i) + "]"; }

class IssueList {
 public:
  void add(std::string path, std::string message) {
    issues_.push_back({std::move(path), std::move(message)});
  }
  // Fails unless lo < hi, reported on the `hi` key as the one that must move.
  void check_order(const std::string& base, const char* lo_key, double lo, const char* hi_key,
                   double hi) {
    if (!std::isfinite(lo)) add(base + lo_key, "must be finite (got " + num(lo) + ")");
    if (!std::isfinite(hi)) add(base + hi_key, "must be finite (got " + num(hi) + ")");
    if (std::isfinite(lo) && std::isfinite(hi) && !(lo < hi)) {
      add(base + hi_key, std::string("must be > ") + lo_key + " (got " + num(hi) + "; " + lo_key +
                             " is " + num(lo) + ")");
    }
  }
  std::vector<CanConfigIssue> take() { return std::move(issues_); }

 private:
  std::vector<CanConfigIssue> issues_;
};

// Who uses which 11-bit id on one bus: every id must have exactly one meaning.
class IdMap {
 public:
  // Returns the previous user's path when `id` is taken.
  std::optional<std::string> claim(std::uint32_t id, const std::string& path) {
    auto [it, inserted] = users_.emplace(id, path);
    if (inserted) return std::nullopt;
    return it->second;
  }

 private:
  std::map<std::uint32_t, std::string> users_;
};

void check_ranges(IssueList& issues, const std::string& base, const MitRanges& r) {
  issues.check_order(base, "p_min_rad", r.p_min_rad, "p_max_rad", r.p_max_rad);
  issues.check_order(base, "v_min_radps", r.v_min_radps, "v_max_radps", r.v_max_radps);
  issues.check_order(base, "kp_min", r.kp_min, "kp_max", r.kp_max);
  issues.check_order(base, "kd_min", r.kd_min, "kd_max", r.kd_max);
  issues.check_order(base, "tau_min_Nm", r.tau_min_Nm, "tau_max_Nm", r.tau_max_Nm);
  // Gains are magnitudes: a drive with a negative gain range is misconfigured, not exotic.
  if (r.kp_min < 0.0) issues.add(base + "kp_min", "must be >= 0 (got " + num(r.kp_min) + ")");
  if (r.kd_min < 0.0) issues.add(base + "kd_min", "must be >= 0 (got " + num(r.kd_min) + ")");
}

}  // namespace

std::vector<CanConfigIssue> validate(const CanRobotConfig& c) {
  IssueList issues;
  if (!(c.loop_rate_hz > 0.0) || !std::isfinite(c.loop_rate_hz)) {
    issues.add("loop_rate_hz", "must be > 0 (got " + num(c.loop_rate_hz) + ")");
  }
  if (!(c.bus_load_budget > 0.0 && c.bus_load_budget <= 1.0)) {
    issues.add("bus_load_budget", "must be in (0, 1] (got " + num(c.bus_load_budget) + ")");
  }
  if (!(c.position_margin_rad >= 0.0) || !std::isfinite(c.position_margin_rad)) {
    issues.add("plausibility.position_margin_rad",
               "must be >= 0 (got " + num(c.position_margin_rad) + ")");
  }
  if (!(c.jump_slack_rad >= 0.0) || !std::isfinite(c.jump_slack_rad)) {
    issues.add("plausibility.jump_slack_rad", "must be >= 0 (got " + num(c.jump_slack_rad) + ")");
  }
  if (c.max_rx_frames_per_bus == 0) issues.add("max_rx_frames_per_bus", "must be > 0");

  if (c.buses.empty()) issues.add("buses", "at least one bus is required");
  if (c.buses.size() > kMaxBuses) {
    issues.add("buses", "at most " + std::to_string(kMaxBuses) + " buses (got " +
                            std::to_string(c.buses.size()) + ")");
  }
  std::vector<IdMap> ids(c.buses.size());
  std::map<std::string, std::size_t> bus_names;
  for (std::size_t b = 0; b < c.buses.size(); ++b) {
    const CanBusConfig& bus = c.buses[b];
    const std::string base = "buses[" + std::to_string(b) + "]";
    if (bus.name.empty()) issues.add(base + ".name", "must not be empty");
    if (auto [it, inserted] = bus_names.emplace(bus.name, b); !inserted) {
      issues.add(base + ".name", "'" + bus.name + "' is already the name of buses[" +
                                     std::to_string(it->second) + "]");
    }
    // Classic CAN stops at 1 Mbit/s; CAN FD data phases are not modelled by the load computation.
    if (bus.bitrate_bps == 0 || bus.bitrate_bps > 1'000'000) {
      issues.add(base + ".bitrate_bps",
                 "must be in [1, 1000000] (got " + std::to_string(bus.bitrate_bps) + ")");
    }
    if (bus.host_id > kMaxStandardId) {
      issues.add(base + ".host_id",
                 "must be an 11-bit id <= 0x7FF (got " + hex_id(bus.host_id) + ")");
    } else {
      ids[b].claim(bus.host_id, base + ".host_id");
    }
  }

  if (c.joints.empty()) issues.add("joints", "at least one joint is required");
  if (c.joints.size() > kMaxJoints) {
    issues.add("joints", "at most " + std::to_string(kMaxJoints) + " joints (got " +
                             std::to_string(c.joints.size()) + ")");
  }
  std::map<std::string, std::size_t> joint_names;
  for (std::size_t i = 0; i < c.joints.size(); ++i) {
    const CanJointConfig& j = c.joints[i];
    const std::string base = joint_path(i);
    if (j.name.empty()) issues.add(base + ".name", "must not be empty");
    if (auto [it, inserted] = joint_names.emplace(j.name, i); !inserted) {
      issues.add(base + ".name",
                 "'" + j.name + "' is already the name of " + joint_path(it->second));
    }
    const bool bus_ok = j.bus < c.buses.size();
    if (!bus_ok) {
      issues.add(base + ".bus", "no such bus (index " + std::to_string(j.bus) + ", " +
                                    std::to_string(c.buses.size()) + " buses)");
    }
    // Byte 0 of a reply carries the drive id: one byte. 0 is left to the host by convention.
    if (j.drive_id < 1 || j.drive_id > 255) {
      issues.add(base + ".drive_id",
                 "must be in [1, 255] (got " + std::to_string(j.drive_id) + ")");
    } else if (bus_ok) {
      if (auto prev = ids[j.bus].claim(j.drive_id, base + ".drive_id")) {
        issues.add(base + ".drive_id", "id " + hex_id(j.drive_id) + " on bus '" +
                                           c.buses[j.bus].name + "' is already used by " + *prev);
      }
    }
    if (j.direction != 1 && j.direction != -1) {
      issues.add(base + ".direction", "must be 1 or -1 (got " + std::to_string(j.direction) + ")");
    }
    if (!std::isfinite(j.zero_offset_rad)) issues.add(base + ".zero_offset_rad", "must be finite");
    if (j.reply_bytes < 6 || j.reply_bytes > 8) {
      issues.add(base + ".reply_bytes",
                 "must be in [6, 8] (got " + std::to_string(j.reply_bytes) + ")");
    }
    check_ranges(issues, base + ".ranges.", j.ranges);
    issues.check_order(base + ".limits.", "position_min_rad", j.position_min_rad,
                       "position_max_rad", j.position_max_rad);
    if (!(j.velocity_max_radps > 0.0) || !std::isfinite(j.velocity_max_radps)) {
      issues.add(base + ".limits.velocity_max_radps",
                 "must be > 0 (got " + num(j.velocity_max_radps) + ")");
    }
    // The drive must be able to report every position the joint can reach, with the plausibility
    // margin: otherwise a legal pose reads as a saturated (rejected) position.
    if (std::isfinite(j.position_min_rad) && std::isfinite(j.position_max_rad) &&
        std::isfinite(j.zero_offset_rad)) {
      const double a = drive_position_from_joint(j, j.position_min_rad - c.position_margin_rad);
      const double b = drive_position_from_joint(j, j.position_max_rad + c.position_margin_rad);
      const double lo = std::min(a, b), hi = std::max(a, b);
      if (lo <= j.ranges.p_min_rad || hi >= j.ranges.p_max_rad) {
        issues.add(base + ".limits",
                   "position limits plus margin map to drive positions [" + num(lo) + ", " +
                       num(hi) + "] rad, outside the drive's range (" + num(j.ranges.p_min_rad) +
                       ", " + num(j.ranges.p_max_rad) + "); check zero_offset_rad and ranges");
      }
    }
    if (j.velocity_max_radps >
        std::max(std::abs(j.ranges.v_min_radps), std::abs(j.ranges.v_max_radps))) {
      issues.add(base + ".limits.velocity_max_radps",
                 "must be within the drive's velocity range (got " + num(j.velocity_max_radps) +
                     ", range [" + num(j.ranges.v_min_radps) + ", " + num(j.ranges.v_max_radps) +
                     "])");
    }
  }

  // Sensors: an id range each, all on one bus, none overlapping any other id on that bus.
  auto check_sensor = [&](const std::string& base, std::size_t bus, std::uint32_t base_id,
                          std::size_t frames, double rate_hz) {
    if (!(rate_hz >= 0.0) || !std::isfinite(rate_hz)) {
      issues.add(base + ".rate_hz", "must be >= 0 (got " + num(rate_hz) + "; 0 = loop rate)");
    }
    if (bus >= c.buses.size()) {
      issues.add(base + ".bus", "no such bus (index " + std::to_string(bus) + ")");
      return;
    }
    if (base_id + frames - 1 > kMaxStandardId) {
      issues.add(base + ".base_id", "ids " + hex_id(base_id) + ".. do not fit in 11 bits");
      return;
    }
    for (std::size_t k = 0; k < frames; ++k) {
      const auto id = static_cast<std::uint32_t>(base_id + k);
      if (auto prev = ids[bus].claim(id, base + ".base_id")) {
        issues.add(base + ".base_id", "id " + hex_id(id) + " on bus '" + c.buses[bus].name +
                                          "' is already used by " + *prev);
        return;
      }
    }
  };
  if (c.has_imu) check_sensor("imu", c.imu.bus, c.imu.base_id, kImuFrameCount, c.imu.rate_hz);
  if (c.ft_sensors.size() > kMaxFtSensors) {
    issues.add("ft_sensors", "at most " + std::to_string(kMaxFtSensors) + " sensors (got " +
                                 std::to_string(c.ft_sensors.size()) + ")");
  }
  for (std::size_t i = 0; i < c.ft_sensors.size(); ++i) {
    const CanFtConfig& ft = c.ft_sensors[i];
    check_sensor("ft_sensors[" + std::to_string(i) + "]", ft.bus, ft.base_id, kFtFrameCount,
                 ft.rate_hz);
  }
  if (c.has_gantry) {
    if (c.gantry.bus >= c.buses.size()) {
      issues.add("gantry.bus", "no such bus (index " + std::to_string(c.gantry.bus) + ")");
    } else if (c.gantry.id > kMaxStandardId) {
      issues.add("gantry.id", "id " + hex_id(c.gantry.id) + " does not fit in 11 bits");
    } else if (auto prev = ids[c.gantry.bus].claim(c.gantry.id, "gantry.id")) {
      issues.add("gantry.id", "id " + hex_id(c.gantry.id) + " on bus '" +
                                  c.buses[c.gantry.bus].name + "' is already used by " + *prev);
    }
  }

  // The load is only meaningful once rates and bitrates are sane.
  if (c.loop_rate_hz > 0.0) {
    const std::vector<BusLoad> loads = compute_bus_loads(c);
    for (std::size_t b = 0; b < loads.size(); ++b) {
      if (loads[b].bitrate_bps == 0) continue;
      if (auto msg = check_bus_load(loads[b], c.bus_load_budget)) {
        issues.add("buses[" + std::to_string(b) + "]", *msg);
      }
    }
  }
  return issues.take();
}

CanRobotHal::CanRobotHal(CanRobotConfig config, std::vector<CanBus*> buses)
    : config_(std::move(config)) {
  if (const auto issues = validate(config_); !issues.empty()) {
    throw std::invalid_argument("CanRobotHal: invalid config: " + issues.front().path + ": " +
                                issues.front().message);
  }
  if (buses.size() != config_.buses.size()) {
    throw std::invalid_argument("CanRobotHal: " + std::to_string(config_.buses.size()) +
                                " buses configured but " + std::to_string(buses.size()) + " given");
  }
  period_ns_ = static_cast<std::int64_t>(std::llround(1e9 / config_.loop_rate_hz));

  buses_.resize(buses.size());
  for (std::size_t b = 0; b < buses.size(); ++b) {
    if (buses[b] == nullptr) {
      throw std::invalid_argument("CanRobotHal: bus " + std::to_string(b) + " is null");
    }
    buses_[b].bus = buses[b];
    buses_[b].host_id = config_.buses[b].host_id;
    buses_[b].joint_of_drive.fill(-1);
  }
  for (std::size_t i = 0; i < config_.joints.size(); ++i) {
    const CanJointConfig& j = config_.joints[i];
    buses_[j.bus].joint_of_drive[j.drive_id] = static_cast<std::int16_t>(i);
  }
  for (BusRuntime& b : buses_) {
    std::size_t n = 0;
    for (std::int16_t j : b.joint_of_drive) n += j >= 0 ? 1 : 0;
    b.tx.resize(n + 1);  // + the gantry's frame, whichever bus it is on
  }
  if (config_.has_imu) {
    imu_.emplace_back(config_.imu.base_id);
    buses_[config_.imu.bus].has_imu = true;
  }
  ft_.reserve(config_.ft_sensors.size());
  for (std::size_t i = 0; i < config_.ft_sensors.size(); ++i) {
    ft_.emplace_back(config_.ft_sensors[i].base_id);
    buses_[config_.ft_sensors[i].bus].ft_indices.push_back(i);
  }
  rx_.resize(kRxBatch);
  tracks_.resize(config_.joints.size());
  ft_last_ns_.resize(config_.ft_sensors.size());
  tx_stats_.resize(config_.joints.size());

  state_.num_joints = config_.joints.size();
  state_.num_ft = config_.ft_sensors.size();
  state_.num_buses = buses_.size();
}

bool CanRobotHal::plausible(std::size_t joint, double q_rad, std::int64_t now_ns) const {
  const CanJointConfig& j = config_.joints[joint];
  if (q_rad < j.position_min_rad - config_.position_margin_rad ||
      q_rad > j.position_max_rad + config_.position_margin_rad) {
    return false;
  }
  const JointTrack& t = tracks_[joint];
  if (!t.trusted) return true;
  // One extra period: the reply was sampled when the drive received the previous command, which
  // may be up to about a period away from this read()'s time stamp.
  const double dt_s =
      1e-9 * static_cast<double>(std::max<std::int64_t>(now_ns - t.stamp_ns, 0) + period_ns_);
  return std::abs(q_rad - t.q_rad) <= j.velocity_max_radps * dt_s + config_.jump_slack_rad;
}

void CanRobotHal::handle_reply(std::size_t joint, const CanFrame& frame, std::int64_t now_ns) {
  const CanJointConfig& j = config_.joints[joint];
  JointState& s = state_.joints[joint];
  if (frame.len != j.reply_bytes) {
    ++s.rejected_frames;
    return;
  }
  const std::optional<MitReply> reply = mit_decode_reply(frame, j.ranges);
  if (!reply) {
    ++s.rejected_frames;
    return;
  }
  // A saturated 16-bit position field says only "somewhere beyond the range end".
  const double half_lsb = 0.5 * (j.ranges.p_max_rad - j.ranges.p_min_rad) / 65535.0;
  if (reply->p_rad <= j.ranges.p_min_rad + half_lsb ||
      reply->p_rad >= j.ranges.p_max_rad - half_lsb) {
    ++s.rejected_frames;
    return;
  }
  const double q = joint_position_from_drive(j, reply->p_rad);
  if (!plausible(joint, q, now_ns)) {
    ++s.rejected_frames;
    return;
  }
  s.q_rad = q;
  s.dq_radps = joint_signed_from_drive(j, reply->v_radps);
  s.tau_Nm = joint_signed_from_drive(j, reply->tau_Nm);
  s.has_temperature = reply->has_temperature;
  if (reply->has_temperature) s.temperature_C = mit_temperature_C(reply->temperature_raw);
  s.drive_error = reply->has_error ? reply->error_code : 0;
  s.valid = true;
  s.fresh = true;
  tracks_[joint] = {true, q, now_ns};
}

void CanRobotHal::handle_frame(BusRuntime& bus, const CanFrame& frame, std::int64_t now_ns) {
  const bool classic_data = !frame.extended && !frame.remote && !frame.fd;
  if (classic_data && frame.id == bus.host_id) {
    const std::optional<std::uint8_t> drive = mit_reply_drive_id(frame);
    const std::int16_t joint = drive ? bus.joint_of_drive[*drive] : std::int16_t{-1};
    if (joint < 0) {
      ++bus.unknown_id_frames;
      return;
    }
    handle_reply(static_cast<std::size_t>(joint), frame, now_ns);
    return;
  }
  if (bus.has_imu && imu_[0].accept(frame)) return;
  for (std::size_t i : bus.ft_indices) {
    if (ft_[i].accept(frame)) return;
  }
  ++bus.unknown_id_frames;
}

HalIoStats CanRobotHal::read(std::int64_t now_ns, RobotState& state) {
  HalIoStats io;
  state_.stamp_ns = now_ns;
  for (std::size_t i = 0; i < config_.joints.size(); ++i) state_.joints[i].fresh = false;

  for (BusRuntime& bus : buses_) {
    std::size_t drained = 0;
    while (drained < config_.max_rx_frames_per_bus) {
      const std::size_t want = std::min(rx_.size(), config_.max_rx_frames_per_bus - drained);
      const std::size_t n = bus.bus->receive(std::span<CanFrame>(rx_.data(), want));
      for (std::size_t k = 0; k < n; ++k) handle_frame(bus, rx_[k], now_ns);
      drained += n;
      if (n < want) break;  // the bus is empty
    }
    io.frames_received += drained;
  }

  for (std::size_t i = 0; i < config_.joints.size(); ++i) {
    JointState& s = state_.joints[i];
    if (s.fresh) {
      s.missed_reads = 0;
      s.age_ns = 0;
    } else {
      ++s.missed_reads;
      s.age_ns = s.valid ? now_ns - tracks_[i].stamp_ns : 0;
    }
  }

  // Sensors: each decoder hands out at most its newest complete sample.
  auto update_sensor = [now_ns](auto& s, std::int64_t& last_ns, bool got, std::uint64_t malformed) {
    s.rejected_frames = malformed;
    s.fresh = got;
    if (got) {
      s.valid = true;
      s.missed_reads = 0;
      last_ns = now_ns;
    } else {
      ++s.missed_reads;
    }
    s.age_ns = s.valid ? now_ns - last_ns : 0;
  };
  if (config_.has_imu) {
    const std::optional<ImuSample> sample = imu_[0].take();
    if (sample) {
      state_.imu.world_q_imu_wxyz = sample->world_q_imu_wxyz;
      state_.imu.gyro_radps = sample->gyro_radps;
      state_.imu.accel_mps2 = sample->accel_mps2;
      state_.imu.gyro_saturated = sample->gyro_saturated;
      state_.imu.accel_saturated = sample->accel_saturated;
    }
    update_sensor(state_.imu, imu_last_ns_, sample.has_value(), imu_[0].malformed());
  }
  for (std::size_t i = 0; i < ft_.size(); ++i) {
    const std::optional<FtSample> sample = ft_[i].take();
    if (sample) {
      state_.ft[i].force_N = sample->force_N;
      state_.ft[i].torque_Nm = sample->torque_Nm;
    }
    update_sensor(state_.ft[i], ft_last_ns_[i], sample.has_value(), ft_[i].malformed());
  }

  for (std::size_t b = 0; b < buses_.size(); ++b) {
    BusStatus& st = state_.buses[b];
    st.state = buses_[b].bus->state();
    st.counters = buses_[b].bus->counters();
    // Frames refused before reaching the bus belong in the same counters the supervisor watches.
    st.counters.tx_dropped += buses_[b].refused_frames;
    st.counters.tx_dropped_invalid += buses_[b].refused_frames;
    st.unknown_id_frames = buses_[b].unknown_id_frames;
  }
  state = state_;
  return io;
}

HalIoStats CanRobotHal::write(const RobotCommand& command) {
  HalIoStats io;
  for (BusRuntime& b : buses_) b.tx_count = 0;

  for (std::size_t i = 0; i < config_.joints.size(); ++i) {
    const DriveRequest request =
        i < command.num_joints ? command.joints[i].request : DriveRequest::kNone;
    if (request == DriveRequest::kNone) continue;
    const CanJointConfig& j = config_.joints[i];
    BusRuntime& bus = buses_[j.bus];
    CanFrame& frame = bus.tx[bus.tx_count];
    switch (request) {
      case DriveRequest::kEnterMotorMode:
        frame = mit_special_frame(j.drive_id, MitSpecial::kEnterMotorMode);
        break;
      case DriveRequest::kExitMotorMode:
        frame = mit_special_frame(j.drive_id, MitSpecial::kExitMotorMode);
        break;
      case DriveRequest::kSetZero:
        frame = mit_special_frame(j.drive_id, MitSpecial::kSetZero);
        break;
      case DriveRequest::kCommand: {
        const JointCommand& jc = command.joints[i];
        const MitCommand mit{drive_position_from_joint(j, jc.q_rad),
                             drive_signed_from_joint(j, jc.dq_radps), jc.kp_Nm_per_rad,
                             jc.kd_Nm_s_per_rad, drive_signed_from_joint(j, jc.tau_ff_Nm)};
        const MitEncodeStatus status = mit_encode_command(j.drive_id, mit, j.ranges, frame);
        if (status == MitEncodeStatus::kNonFinite || status == MitEncodeStatus::kBadRanges) {
          // Sending anything else instead (a zero command, the last one) would be a decision for
          // the supervisor; the HAL just refuses and the drive times out if this persists.
          ++tx_stats_[i].refused_non_finite;
          ++bus.refused_frames;
          ++io.frames_dropped;
          continue;
        }
        if (status == MitEncodeStatus::kClamped) ++tx_stats_[i].clamped;
        break;
      }
      case DriveRequest::kNone:
        break;
    }
    ++tx_stats_[i].sent;
    ++bus.tx_count;
  }

  if (config_.has_gantry && command.gantry != GantryRequest::kNone) {
    BusRuntime& bus = buses_[config_.gantry.bus];
    bus.tx[bus.tx_count++] = gantry_frame(config_.gantry.id, command.gantry);
  }

  for (BusRuntime& b : buses_) {
    if (b.tx_count == 0) continue;
    const std::size_t sent = b.bus->send(std::span<const CanFrame>(b.tx.data(), b.tx_count));
    io.frames_sent += sent;
    io.frames_dropped += b.tx_count - sent;
  }
  return io;
}

}  // namespace stride::hal
