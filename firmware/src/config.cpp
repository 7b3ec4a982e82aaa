#include "stride/firmware/config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <set>
#include <stdexcept>

#include "stride/control/robot_model.hpp"
#include "stride/control/stance_reach.hpp"

namespace stride::firmware {
namespace {

std::string num(double x) { return yaml_detail::format_number(x); }

std::string hex_id(std::uint32_t id) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%03X", id);
  return buf;
}

std::string names_of(const std::vector<BusConfig>& buses) {
  std::string out;
  for (const BusConfig& b : buses) out += (out.empty() ? "" : ", ") + b.name;
  return out;
}

std::size_t resolve_bus(const YamlReader& r, std::string_view key,
                        const std::vector<BusConfig>& buses) {
  const std::string name = r.get<std::string>(key);
  for (std::size_t b = 0; b < buses.size(); ++b) {
    if (buses[b].name == name) return b;
  }
  throw r.error(key, "unknown bus '" + name + "' (buses: " + names_of(buses) + ")");
}

BusConfig parse_bus(const YamlReader& r) {
  BusConfig b;
  b.name = r.get<std::string>("name");
  if (b.name.empty()) throw r.error("name", "must not be empty");
  b.interface = r.get<std::string>("interface");
  if (!valid_interface_name(b.interface)) {
    throw r.error("interface", "must be a network interface name of 1 to 15 characters (got '" +
                                   b.interface + "')");
  }
  b.bitrate_bps = r.get<std::uint32_t>("bitrate_bps", in_range<std::uint32_t>(1, 1'000'000));
  b.host_id = r.get<std::uint32_t>("host_id", at_most<std::uint32_t>(0x7FF));
  return b;
}

hal::MitRanges parse_ranges(const YamlReader& r) {
  // Every field required: the ranges are the drive firmware's, and a default that happens to
  // match one drive model silently mis-scales every other one.
  // The codec scales them into 12- and 16-bit fields through float arithmetic: magnitudes beyond
  // any drive's (and float's range) would turn every command into garbage.
  const auto position = in_range(-1000.0, 1000.0);
  const auto gain = in_range(0.0, 10'000.0);
  hal::MitRanges m;
  m.p_min_rad = r.get<double>("p_min_rad", position);
  m.p_max_rad = r.get<double>("p_max_rad", position);
  m.v_min_radps = r.get<double>("v_min_radps", position);
  m.v_max_radps = r.get<double>("v_max_radps", position);
  m.kp_min = r.get<double>("kp_min", gain);
  m.kp_max = r.get<double>("kp_max", gain);
  m.kd_min = r.get<double>("kd_min", gain);
  m.kd_max = r.get<double>("kd_max", gain);
  m.tau_min_Nm = r.get<double>("tau_min_Nm", in_range(-10'000.0, 10'000.0));
  m.tau_max_Nm = r.get<double>("tau_max_Nm", in_range(-10'000.0, 10'000.0));
  // Checked here (hal::validate() checks it again) so that the gains below are never compared with
  // a range that is itself wrong.
  auto ordered = [&r](const char* lo_key, double lo, const char* hi_key, double hi) {
    if (!(lo < hi)) {
      throw r.error(hi_key, std::string("must be > ") + lo_key + " (got " + num(hi) + "; " +
                                lo_key + " is " + num(lo) + ")");
    }
  };
  ordered("p_min_rad", m.p_min_rad, "p_max_rad", m.p_max_rad);
  ordered("v_min_radps", m.v_min_radps, "v_max_radps", m.v_max_radps);
  ordered("kp_min", m.kp_min, "kp_max", m.kp_max);
  ordered("kd_min", m.kd_min, "kd_max", m.kd_max);
  ordered("tau_min_Nm", m.tau_min_Nm, "tau_max_Nm", m.tau_max_Nm);
  return m;
}

JointConfig parse_joint(const YamlReader& r, const std::vector<BusConfig>& buses) {
  JointConfig j;
  j.name = r.get<std::string>("name");
  if (j.name.empty()) throw r.error("name", "must not be empty");
  j.bus = resolve_bus(r, "bus", buses);
  j.drive_id = r.get<std::uint32_t>("drive_id", in_range<std::uint32_t>(1, 255));
  j.direction = r.get<int>("direction");
  if (j.direction != 1 && j.direction != -1) {
    throw r.error("direction", "must be 1 or -1 (got " + std::to_string(j.direction) + ")");
  }
  j.zero_offset_rad = r.get<double>("zero_offset_rad");
  j.reply_bytes = r.get_or<std::uint32_t>("reply_bytes", 8, in_range<std::uint32_t>(6, 8));
  j.ranges = parse_ranges(r.map("ranges"));

  const YamlReader lim = r.map("limits");
  j.limits.position_min_rad = lim.get<double>("position_min_rad");
  j.limits.position_max_rad = lim.get<double>("position_max_rad");
  if (!(j.limits.position_min_rad < j.limits.position_max_rad)) {
    throw lim.error("position_max_rad",
                    "must be > position_min_rad (got " + num(j.limits.position_max_rad) +
                        "; position_min_rad is " + num(j.limits.position_min_rad) + ")");
  }
  j.limits.velocity_max_radps = lim.get<double>("velocity_max_radps", greater_than(0.0));
  j.limits.effort_max_Nm = lim.get<double>("effort_max_Nm", greater_than(0.0));
  const double tau_span = std::max(std::abs(j.ranges.tau_min_Nm), std::abs(j.ranges.tau_max_Nm));
  if (j.limits.effort_max_Nm > tau_span) {
    throw lim.error("effort_max_Nm", "must be within the drive's torque range (got " +
                                         num(j.limits.effort_max_Nm) + ", range [" +
                                         num(j.ranges.tau_min_Nm) + ", " +
                                         num(j.ranges.tau_max_Nm) + "])");
  }

  const YamlReader g = r.map("gains");
  // The drive clamps gains into its range; a configured gain it cannot honour is a config error.
  j.gains.kp_Nm_per_rad = g.get<double>("kp", in_range(j.ranges.kp_min, j.ranges.kp_max));
  j.gains.kd_Nm_s_per_rad = g.get<double>("kd", in_range(j.ranges.kd_min, j.ranges.kd_max));
  return j;
}

ImuConfig parse_imu(const YamlReader& r, const std::vector<BusConfig>& buses) {
  ImuConfig imu;
  imu.bus = resolve_bus(r, "bus", buses);
  imu.base_id = r.get<std::uint32_t>("base_id", at_most<std::uint32_t>(0x7FF));
  imu.rate_hz = r.get_or<double>("rate_hz", 0.0, at_least(0.0));
  return imu;
}

FtSensorConfig parse_ft(const YamlReader& r, const std::vector<BusConfig>& buses) {
  FtSensorConfig ft;
  ft.name = r.get<std::string>("name");
  if (ft.name.empty()) throw r.error("name", "must not be empty");
  ft.bus = resolve_bus(r, "bus", buses);
  ft.base_id = r.get<std::uint32_t>("base_id", at_most<std::uint32_t>(0x7FF));
  ft.rate_hz = r.get_or<double>("rate_hz", 0.0, at_least(0.0));
  return ft;
}

PostureHoldSettings parse_posture_hold(const YamlReader& r, const RobotConfig& c) {
  PostureHoldSettings p;
  p.ramp_time_s = r.get<double>("ramp_time_s", in_range(0.0, 60.0));
  p.enter_motor_mode = r.get_or<bool>("enter_motor_mode", true);
  const YamlReader posture = r.map("posture");
  p.q_rad.assign(c.joints.size(), 0.0);
  std::vector<bool> seen(c.joints.size(), false);
  for (const std::string& name : posture.keys()) {
    const std::optional<std::size_t> j = c.joint_index(name);
    if (!j) throw posture.error(name, "unknown joint '" + name + "'");
    const JointLimits& lim = c.joints[*j].limits;
    p.q_rad[*j] = posture.get<double>(name, in_range(lim.position_min_rad, lim.position_max_rad));
    seen[*j] = true;
  }
  // Every joint explicitly: a forgotten joint must not silently be held at zero.
  for (std::size_t j = 0; j < c.joints.size(); ++j) {
    if (!seen[j]) throw posture.error("missing joint '" + c.joints[j].name + "'");
  }
  return p;
}

Thresholds parse_thresholds(const YamlReader& r) {
  Thresholds t;
  const auto positive = at_least<std::uint32_t>(1);
  t.joint_missed_reads_max = r.get<std::uint32_t>("joint_missed_reads_max", positive);
  t.imu_missed_reads_max = r.get<std::uint32_t>("imu_missed_reads_max", positive);
  t.ft_missed_reads_max = r.get<std::uint32_t>("ft_missed_reads_max", positive);
  t.deadline_misses_consecutive_max =
      r.get<std::uint32_t>("deadline_misses_consecutive_max", positive);
  return t;
}

RealtimeConfig parse_realtime(const YamlReader& r) {
  RealtimeConfig rt;
  rt.priority = r.get<int>("priority", in_range(1, 99));
  rt.cpu = r.get<int>("cpu", in_range(-1, 1023));
  return rt;
}

// Damping gains default to the posture-hold kd of each joint; the section may override any of
// them by joint name (a partial map is fine: unlike a posture, every joint has a usable default).
SupervisorSettings parse_supervisor(const std::optional<YamlReader>& r, const RobotConfig& c) {
  SupervisorSettings s;
  for (const JointConfig& j : c.joints)
    s.damping_kd_Nm_s_per_rad.push_back(j.gains.kd_Nm_s_per_rad);
  s.lowered_posture_rad.assign(c.joints.size(), std::numeric_limits<double>::quiet_NaN());
  if (!r) return s;
  // Margins beyond half a radian would let any posture arm or none stand.
  const auto margin = in_range(0.0, 0.5);
  const auto cycles = at_least<std::uint32_t>(1);
  // Time-outs and windows up to a minute: beyond that they are a typo, and the supervisor's
  // nanosecond clock arithmetic stays far from overflow.
  const auto seconds = above_up_to(0.0, 60.0);
  s.ramp_time_s = r->get_or<double>("ramp_time_s", s.ramp_time_s, in_range(0.1, 60.0));
  s.arm_probe_timeout_s = r->get_or<double>("arm_probe_timeout_s", s.arm_probe_timeout_s, seconds);
  s.arm_position_margin_rad =
      r->get_or<double>("arm_position_margin_rad", s.arm_position_margin_rad, margin);
  s.position_limit_margin_rad =
      r->get_or<double>("position_limit_margin_rad", s.position_limit_margin_rad, margin);
  s.limit_violation_cycles =
      r->get_or<std::uint32_t>("limit_violation_cycles", s.limit_violation_cycles, cycles);
  s.temperature_max_C =
      r->get_or<double>("temperature_max_C", s.temperature_max_C, above_up_to(0.0, 200.0));
  s.implausible_replies_max =
      r->get_or<std::uint32_t>("implausible_replies_max", s.implausible_replies_max, cycles);
  s.implausible_window_s =
      r->get_or<double>("implausible_window_s", s.implausible_window_s, seconds);
  s.tilt_max_rad = r->get_or<double>("tilt_max_rad", s.tilt_max_rad, in_range(0.05, 3.14));
  s.arm_tilt_max_rad =
      r->get_or<double>("arm_tilt_max_rad", s.arm_tilt_max_rad, in_range(0.01, 3.14));
  s.lowered_descent_max_mps = r->get_or<double>("lowered_descent_max_mps",
                                                s.lowered_descent_max_mps, above_up_to(0.0, 10.0));
  s.command_timeout_s = r->get_or<double>("command_timeout_s", s.command_timeout_s, seconds);
  s.still_velocity_radps =
      r->get_or<double>("still_velocity_radps", s.still_velocity_radps, above_up_to(0.0, 10.0));
  s.still_time_s = r->get_or<double>("still_time_s", s.still_time_s, in_range(0.0, 60.0));
  s.shutdown_timeout_s = r->get_or<double>("shutdown_timeout_s", s.shutdown_timeout_s, seconds);
  s.black_box_s = r->get_or<double>("black_box_s", s.black_box_s, in_range(0.1, 60.0));
  s.lower_time_s = r->get_or<double>("lower_time_s", s.lower_time_s, in_range(0.1, 30.0));
  s.lowering_tracking_per_s =
      r->get_or<double>("lowering_tracking_per_s", s.lowering_tracking_per_s, in_range(0.0, 20.0));
  s.support_hold_s = r->get_or<double>("support_hold_s", s.support_hold_s, in_range(0.0, 30.0));
  s.support_fade_s = r->get_or<double>("support_fade_s", s.support_fade_s, in_range(0.0, 30.0));
  if (auto low = r->optional_map("lowered_posture")) {
    for (const std::string& name : low->keys()) {
      const std::optional<std::size_t> j = c.joint_index(name);
      if (!j) throw low->error(name, "unknown joint '" + name + "'");
      const JointLimits& lim = c.joints[*j].limits;
      s.lowered_posture_rad[*j] = low->get<double>(
          name, Bounds<double>{lim.position_min_rad, lim.position_max_rad, false, false});
    }
  }
  if (auto kd = r->optional_map("damping_kd")) {
    for (const std::string& name : kd->keys()) {
      const std::optional<std::size_t> j = c.joint_index(name);
      if (!j) throw kd->error(name, "unknown joint '" + name + "'");
      const hal::MitRanges& range = c.joints[*j].ranges;
      // kp is 0 while damping, so kd is all that lowers the robot: it must be > 0 and within what
      // the drive can honour (it clamps silently otherwise).
      s.damping_kd_Nm_s_per_rad[*j] = kd->get<double>(
          name, Bounds<double>{std::max(range.kd_min, 0.0), range.kd_max, true, false});
    }
  }
  return s;
}

// The least knee bend the walking CoM height may leave when the feet stand at the stepping
// limits' farthest corners (control/stance_reach.hpp). Measured with random gaits and commands on
// the simulated robot: com_height_m 0.50 leaves 0.79 rad there and walked every random command
// sequence; from 0.519 m (below 0.5 rad) walks of 0.6-1.0 s steps ended in knee speed-limit
// faults (4 of 32), 0.54 m puts the longest step out of reach in double support.
constexpr double kMinKneeAtSteppingLimits_rad = 0.6;

void check_walking_height(const control::RobotModel& model, const ControlConfig& control,
                          const YamlReader& root) {
  const control::WalkingControllerParams& w = control.walking;
  constexpr double kLowest_m = 0.2;  // the lowest com_height_m parsing accepts
  control::StanceReach reach;
  std::optional<double> highest;
  try {
    reach = control::stance_reach(model, w.limits, w.com_height_m);
    if (reach.min_knee_rad >= kMinKneeAtSteppingLimits_rad) return;
    highest = control::highest_com_for_knee(model, w.limits, kMinKneeAtSteppingLimits_rad,
                                            kLowest_m, w.com_height_m);
  } catch (const std::exception& e) {  // the legs' joints and frames, as the controller needs them
    throw root.error("urdf", std::string("the walking controller cannot set up its legs from the "
                                         "URDF: ") +
                                 e.what());
  }
  char msg[480];
  const int n = std::snprintf(
      msg, sizeof msg,
      "%.4g m leaves a knee bent only %.3f rad (at least %.2f needed) with the feet at the "
      "stepping limits' corner %.2f m %s and %.2f m wide: a swing reaching further straightens it "
      "at full speed and the knee overruns its speed limit; ",
      w.com_height_m, reach.min_knee_rad, kMinKneeAtSteppingLimits_rad, std::abs(reach.forward_m),
      reach.forward_m >= 0.0 ? "forward" : "back", reach.width_m);
  const std::size_t used = n > 0 ? std::min(static_cast<std::size_t>(n), sizeof msg - 1) : 0;
  if (highest) {
    std::snprintf(msg + used, sizeof msg - used,
                  "at most %.3f m with these stepping limits, or narrow control.stepping_limits",
                  std::floor(*highest * 1e3) / 1e3);
  } else {
    std::snprintf(msg + used, sizeof msg - used,
                  "no walking height down to %.2f m will do: narrow control.stepping_limits",
                  kLowest_m);
  }
  throw root.map("control").error("com_height_m", msg);
}

// The URDF is the model every controller computes with: it must parse, and name every joint and
// frame the config refers to, before anything reaches a drive.
void check_against_urdf(const RobotConfig& c, const YamlReader& root) {
  control::RobotModel model = [&] {
    try {
      return control::RobotModel::from_urdf_file(c.urdf.string());
    } catch (const std::exception& e) {
      throw root.error("urdf", c.urdf.string() + " is not a usable URDF: " + e.what());
    }
  }();
  const YamlReader joints = root.seq("joints");
  for (std::size_t i = 0; i < c.joints.size(); ++i) {
    if (model.joint_index(c.joints[i].name) < 0) {
      throw joints.at(i).error(
          "name", "the URDF " + c.urdf.string() + " has no joint named '" + c.joints[i].name + "'");
    }
  }
  if (!c.control) return;
  const std::string& frame = c.control->walking.localization_frame;
  if (model.frame_index(frame) < 0) {
    const YamlReader control = root.map("control");
    if (auto f = control.optional_map("trajectory_following")) {
      throw f->error("frame", "the URDF has no frame (link) named '" + frame + "'");
    }
    throw control.error("trajectory_following", "the URDF has no frame (link) named '" + frame +
                                                    "' (the default localization frame)");
  }
  check_walking_height(model, *c.control, root);
}

RobotConfig parse(const YamlDocument& doc, const LoadOptions& options) {
  const YamlReader root = doc.root();
  RobotConfig c;
  c.robot = root.get<std::string>("robot");
  if (c.robot.empty()) throw root.error("robot", "must not be empty");
  c.urdf = root.get_path("urdf");
  if (options.require_urdf_file && !std::filesystem::is_regular_file(c.urdf)) {
    throw root.error("urdf", "file not found: " + c.urdf.string());
  }
  c.loop_rate_hz = root.get<double>("loop_rate_hz", Bounds<double>{0.0, 10'000.0, true, false});
  c.bus_load_budget = root.get_or<double>("bus_load_budget", hal::kDefaultBusLoadBudget,
                                          Bounds<double>{0.0, 1.0, true, false});

  const YamlReader buses = root.seq("buses");
  if (buses.size() == 0) throw root.error("buses", "at least one bus is required");
  for (std::size_t i = 0; i < buses.size(); ++i) {
    c.buses.push_back(parse_bus(buses.at(i)));
    for (std::size_t k = 0; k < i; ++k) {
      if (c.buses[k].name == c.buses[i].name) {
        throw buses.at(i).error("name", "'" + c.buses[i].name + "' is already the name of buses[" +
                                            std::to_string(k) + "]");
      }
      // Two logical buses on one wire would share its bandwidth while each passes the load budget.
      if (c.buses[k].interface == c.buses[i].interface) {
        throw buses.at(i).error("interface", "'" + c.buses[i].interface +
                                                 "' is already the interface of buses[" +
                                                 std::to_string(k) + "]");
      }
    }
  }

  const YamlReader joints = root.seq("joints");
  if (joints.size() == 0) throw root.error("joints", "at least one joint is required");
  for (std::size_t i = 0; i < joints.size(); ++i) {
    c.joints.push_back(parse_joint(joints.at(i), c.buses));
    for (std::size_t k = 0; k < i; ++k) {
      if (c.joints[k].name == c.joints[i].name) {
        throw joints.at(i).error(
            "name",
            "'" + c.joints[i].name + "' is already the name of joints[" + std::to_string(k) + "]");
      }
      // Unique on the whole robot: a drive plugged into the wrong bus then shows up as unknown
      // frames instead of driving another joint. (One bus: hal::validate's id check says it.)
      if (c.joints[k].bus != c.joints[i].bus && c.joints[k].drive_id == c.joints[i].drive_id) {
        throw joints.at(i).error("drive_id", "id " + std::to_string(c.joints[i].drive_id) +
                                                 " is already the drive_id of joints[" +
                                                 std::to_string(k) + "] (" + c.joints[k].name +
                                                 "); drive ids are unique on the whole robot");
      }
    }
  }

  if (auto imu = root.optional_map("imu")) c.imu = parse_imu(*imu, c.buses);
  if (auto g = root.optional_map("gantry")) {
    GantryConfig gantry;
    gantry.bus = resolve_bus(*g, "bus", c.buses);
    gantry.id = g->get<std::uint32_t>("id", at_most<std::uint32_t>(0x7FF));
    c.gantry = gantry;
  }
  if (auto fts = root.optional_seq("ft_sensors")) {
    std::set<std::string> names;
    for (std::size_t i = 0; i < fts->size(); ++i) {
      c.ft_sensors.push_back(parse_ft(fts->at(i), c.buses));
      if (!names.insert(c.ft_sensors.back().name).second) {
        throw fts->at(i).error("name", "duplicate sensor name '" + c.ft_sensors.back().name + "'");
      }
    }
  }
  if (auto p = root.optional_map("plausibility")) {
    c.plausibility.position_margin_rad =
        p->get_or<double>("position_margin_rad", c.plausibility.position_margin_rad, at_least(0.0));
    c.plausibility.jump_slack_rad =
        p->get_or<double>("jump_slack_rad", c.plausibility.jump_slack_rad, at_least(0.0));
  }
  c.posture_hold = parse_posture_hold(root.map("posture_hold"), c);
  c.thresholds = parse_thresholds(root.map("thresholds"));
  c.realtime = parse_realtime(root.map("realtime"));
  c.supervisor = parse_supervisor(root.optional_map("supervisor"), c);
  if (auto control = root.optional_map("control")) {
    c.control = parse_control_config(*control, c.joints);
    // A low-pass at or above the loop's Nyquist rate is no filter at all.
    const double cutoff_hz = c.control->walking.estimator.com_velocity_cutoff_hz;
    if (cutoff_hz >= 0.5 * c.loop_rate_hz) {
      const std::string why = "must be below half the loop rate, " + num(0.5 * c.loop_rate_hz) +
                              " Hz (got " + num(cutoff_hz) + ")";
      if (auto e = control->optional_map("estimator"))
        throw e->error("com_velocity_cutoff_hz", why);
      throw control->error("estimator", "com_velocity_cutoff_hz (default) " + why);
    }
  }
  c.dds = parse_dds_config(root.optional_map("dds"), c.loop_rate_hz);

  doc.check_unknown_keys();

  // CAN-level consistency: ids, ranges, limits vs the drive's range, bus load.
  const std::vector<hal::CanConfigIssue> issues = hal::validate(to_can_robot_config(c));
  if (!issues.empty()) throw doc.error_at(issues.front().path, issues.front().message);
  if (options.require_urdf_file) check_against_urdf(c, root);
  return c;
}

}  // namespace

std::int64_t RobotConfig::period_ns() const {
  return static_cast<std::int64_t>(std::llround(1e9 / loop_rate_hz));
}

std::optional<std::size_t> RobotConfig::joint_index(std::string_view name) const {
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == name) return i;
  }
  return std::nullopt;
}

std::optional<std::size_t> RobotConfig::bus_index(std::string_view name) const {
  for (std::size_t i = 0; i < buses.size(); ++i) {
    if (buses[i].name == name) return i;
  }
  return std::nullopt;
}

RobotConfig load_robot_config(const std::filesystem::path& yaml_file, LoadOptions options) {
  const YamlDocument doc = YamlDocument::from_file(yaml_file);
  RobotConfig c = parse(doc, options);
  c.source = yaml_file;
  return c;
}

RobotConfig parse_robot_config(std::string_view yaml_text, std::string source_name,
                               std::filesystem::path base_dir, LoadOptions options) {
  const YamlDocument doc =
      YamlDocument::from_string(yaml_text, std::move(source_name), std::move(base_dir));
  return parse(doc, options);
}

hal::CanRobotConfig to_can_robot_config(const RobotConfig& c) {
  hal::CanRobotConfig h;
  for (const BusConfig& b : c.buses)
    h.buses.push_back({b.name, b.interface, b.bitrate_bps, b.host_id});
  for (const JointConfig& j : c.joints) {
    hal::CanJointConfig hj;
    hj.name = j.name;
    hj.bus = j.bus;
    hj.drive_id = j.drive_id;
    hj.direction = j.direction;
    hj.zero_offset_rad = j.zero_offset_rad;
    hj.reply_bytes = j.reply_bytes;
    hj.ranges = j.ranges;
    hj.position_min_rad = j.limits.position_min_rad;
    hj.position_max_rad = j.limits.position_max_rad;
    hj.velocity_max_radps = j.limits.velocity_max_radps;
    h.joints.push_back(hj);
  }
  h.has_imu = c.imu.has_value();
  if (c.imu) h.imu = {c.imu->bus, c.imu->base_id, c.imu->rate_hz};
  h.has_gantry = c.gantry.has_value();
  if (c.gantry) h.gantry = {c.gantry->bus, c.gantry->id};
  for (const FtSensorConfig& ft : c.ft_sensors) {
    h.ft_sensors.push_back({ft.name, ft.bus, ft.base_id, ft.rate_hz});
  }
  h.loop_rate_hz = c.loop_rate_hz;
  h.bus_load_budget = c.bus_load_budget;
  h.position_margin_rad = c.plausibility.position_margin_rad;
  h.jump_slack_rad = c.plausibility.jump_slack_rad;
  return h;
}

std::vector<hal::BusLoad> bus_loads(const RobotConfig& c) {
  return hal::compute_bus_loads(to_can_robot_config(c));
}

std::string summary(const RobotConfig& c) {
  std::string out = "robot " + c.robot + ": " + std::to_string(c.joints.size()) + " joints at " +
                    num(c.loop_rate_hz) + " Hz, bus budget " + num(100.0 * c.bus_load_budget) +
                    " %, urdf " + c.urdf.string() + "\n";
  const std::vector<hal::BusLoad> loads = bus_loads(c);
  for (std::size_t b = 0; b < c.buses.size(); ++b) {
    const BusConfig& bus = c.buses[b];
    out += "bus " + loads[b].describe() + "\n";
    out += "  interface " + bus.interface + ", host id " + hex_id(bus.host_id);
    std::string joints;
    for (const JointConfig& j : c.joints) {
      if (j.bus == b) joints += " " + j.name + "@" + hex_id(j.drive_id);
    }
    if (!joints.empty()) out += "; joints" + joints;
    if (c.imu && c.imu->bus == b) out += "; imu @" + hex_id(c.imu->base_id);
    for (const FtSensorConfig& ft : c.ft_sensors) {
      if (ft.bus == b) out += "; ft " + ft.name + " @" + hex_id(ft.base_id);
    }
    if (c.gantry && c.gantry->bus == b) out += "; gantry @" + hex_id(c.gantry->id);
    out += "\n";
  }
  out += "posture hold: ramp " + num(c.posture_hold.ramp_time_s) + " s; realtime: priority " +
         std::to_string(c.realtime.priority) + ", cpu " + std::to_string(c.realtime.cpu) + "\n";
  return out;
}

}  // namespace stride::firmware
