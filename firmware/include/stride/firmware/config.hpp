// The robot configuration (robot.yaml) as typed structs, and its loader. The schema, key by key,
// with units and defaults, is written in the shipped firmware/robots/stride_biped/robot.yaml.
//
// Growth: one struct and one parse function per top-level section. A new section (control gains,
// supervisor thresholds, telemetry rates, ...) adds a struct here, a member of RobotConfig and a
// parse_<section>() in config.cpp; until then the strict reader refuses it as an unknown key, so a
// config never carries values nothing reads.
//
// Validation happens in two places on purpose: the YAML-level checks (types, presence, per-value
// ranges, names) here, the CAN-level checks (ids, ranges, limits vs drive range, bus load) in
// hal::validate(), which also guards configs built in code (simulator, tests). Both report the
// YAML key path.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "stride/firmware/control_config.hpp"
#include "stride/firmware/dds_config.hpp"
#include "stride/firmware/yaml_reader.hpp"
#include "stride/hal/bus_load.hpp"
#include "stride/hal/can_robot_hal.hpp"
#include "stride/hal/mit_protocol.hpp"

namespace stride::firmware {

struct BusConfig {
  std::string name;       // logical name, referenced by joints/sensors
  std::string interface;  // OS interface name (can0, vcan0)
  std::uint32_t bitrate_bps = 1'000'000;
  std::uint32_t host_id = 0;
};

// Whether `name` can be a Linux network interface: 1 to IFNAMSIZ - 1 = 15 characters (a longer one
// never opens). The config's buses and `stride --buses` are held to it.
inline bool valid_interface_name(std::string_view name) {
  return !name.empty() && name.size() <= 15;
}

struct JointLimits {
  double position_min_rad = 0.0;
  double position_max_rad = 0.0;
  double velocity_max_radps = 0.0;
  double effort_max_Nm = 0.0;
};

struct JointGains {  // posture hold impedance
  double kp_Nm_per_rad = 0.0;
  double kd_Nm_s_per_rad = 0.0;
};

struct JointConfig {
  std::string name;
  std::size_t bus = 0;  // index into RobotConfig::buses (the YAML names the bus)
  std::uint32_t drive_id = 0;
  int direction = 1;
  double zero_offset_rad = 0.0;
  std::uint32_t reply_bytes = 8;
  hal::MitRanges ranges{};
  JointLimits limits{};
  JointGains gains{};
};

// A test rig's gantry hoist on CAN (hal/gantry_protocol.hpp). With one, the supervisor releases
// the robot at the end of arming; without, the operator does and the controller waits for the
// feet to carry the weight.
struct GantryConfig {
  std::size_t bus = 0;
  std::uint32_t id = 0;
};

struct ImuConfig {
  std::size_t bus = 0;
  std::uint32_t base_id = 0;
  double rate_hz = 0.0;  // 0 = loop rate
};

struct FtSensorConfig {
  std::string name;  // l_foot, r_foot
  std::size_t bus = 0;
  std::uint32_t base_id = 0;
  double rate_hz = 0.0;  // 0 = loop rate
};

struct PlausibilityConfig {
  double position_margin_rad = 0.2;
  double jump_slack_rad = 0.05;
};

struct PostureHoldSettings {
  double ramp_time_s = 0.0;      // 0 = hold the target from the first cycle
  bool enter_motor_mode = true;  // send "enter motor mode" once before the first command
  std::vector<double> q_rad;     // per joint, in RobotConfig::joints order
};

struct Thresholds {
  std::uint32_t joint_missed_reads_max = 5;  // consecutive reads without a reply -> fault
  std::uint32_t imu_missed_reads_max = 5;
  std::uint32_t ft_missed_reads_max = 10;
  std::uint32_t deadline_misses_consecutive_max = 3;
};

struct RealtimeConfig {
  int priority = 80;  // SCHED_FIFO priority of the control thread, 1..99
  int cpu = -1;       // CPU to pin the control thread to; -1 = not pinned
};

// The supervisor's settings (section `supervisor`, optional: these defaults when absent). Cycle
// counts for lost replies and deadline misses stay in `thresholds`.
struct SupervisorSettings {
  double ramp_time_s = 2.0;                  // arming: measured posture -> standing posture
  double arm_probe_timeout_s = 0.2;          // every drive must answer within this when arming
  double arm_position_margin_rad = 0.05;     // tolerance beyond the limits accepted at arming
  double position_limit_margin_rad = 0.1;    // beyond the limits by more while armed: fault
  std::uint32_t limit_violation_cycles = 2;  // consecutive cycles over a limit before a fault
  double temperature_max_C = 80.0;
  std::uint32_t implausible_replies_max = 3;  // rejected replies of one drive within the window
  double implausible_window_s = 1.0;
  double tilt_max_rad = 0.8;  // pelvis tilt (IMU) beyond this: fall
  // Arming refused beyond this tilt: the ramp to standing is joint by joint, and from a robot
  // folded on open ground (after a damp, 0.45-0.7 rad) it tipped the robot over every time.
  double arm_tilt_max_rad = 0.3;
  // A robot let down whose pelvis descends faster than this (IMU estimate) was dropped, not
  // lowered: reported, as issue 5 measures a lowering.
  double lowered_descent_max_mps = 1.0;
  double command_timeout_s = 0.5;     // open-ended walk_velocity not renewed: finish step, stand
  double still_velocity_radps = 0.1;  // shutdown: joints count as still below this ...
  double still_time_s = 0.3;          // ... for this long
  double shutdown_timeout_s = 5.0;    // shutdown damping gives up waiting after this
  double black_box_s = 5.0;           // seconds of cycle data kept for the black box
  // Lowering on damping. Every damping state (fault, damp, shutdown) carries the robot's weight at
  // first (the inner controller's weight_support(), when it offers one) while the drives' damping
  // pulls the joints at the velocities of a minimum-jerk path from where they were to
  // lowered_posture_rad over lower_time_s (kp stays 0: a velocity reference, no position servo);
  // it holds the support for support_hold_s more, then fades it out over support_fade_s.
  // support_fade_s 0: damping alone. lowered_posture_rad: per joint, NaN = no velocity reference
  // (the map `lowered_posture` names the joints that have one).
  // While the support lasts, the velocity reference also closes on the path's position at
  // lowering_tracking_per_s (1/s; the drive's kd times it is the stiffness that takes back a
  // posture error; that term is bounded to 0.5 rad/s); 0: the path's velocity alone.
  std::vector<double> lowered_posture_rad;
  double lowering_tracking_per_s = 0.0;
  double lower_time_s = 2.0;
  double support_hold_s = 0.5;
  double support_fade_s = 3.0;
  std::vector<double> damping_kd_Nm_s_per_rad;  // per joint (RobotConfig::joints order)
};

struct RobotConfig {
  std::filesystem::path source;  // the YAML file (empty when parsed from a string)
  std::string robot;
  std::filesystem::path urdf;  // absolute (resolved relative to the YAML file)
  double loop_rate_hz = 500.0;
  double bus_load_budget = hal::kDefaultBusLoadBudget;
  std::vector<BusConfig> buses;
  std::vector<JointConfig> joints;
  std::optional<ImuConfig> imu;
  std::optional<GantryConfig> gantry;
  std::vector<FtSensorConfig> ft_sensors;
  PlausibilityConfig plausibility{};
  PostureHoldSettings posture_hold{};
  Thresholds thresholds{};
  RealtimeConfig realtime{};
  SupervisorSettings supervisor{};
  std::optional<ControlConfig> control;  // the walking controller's section (optional)
  DdsConfig dds{};                       // telemetry and commands over Fast DDS (optional)

  std::int64_t period_ns() const;
  std::optional<std::size_t> joint_index(std::string_view name) const;
  std::optional<std::size_t> bus_index(std::string_view name) const;
};

struct LoadOptions {
  // Check that the URDF file exists (off for configs parsed from strings in tests).
  bool require_urdf_file = true;
};

// Throw ConfigError with the key path (and line) of the first problem.
RobotConfig load_robot_config(const std::filesystem::path& yaml_file, LoadOptions options = {});
RobotConfig parse_robot_config(std::string_view yaml_text, std::string source_name = "<string>",
                               std::filesystem::path base_dir = {}, LoadOptions options = {});

// The HAL's view of the config (same joint, bus and sensor order).
hal::CanRobotConfig to_can_robot_config(const RobotConfig& config);
std::vector<hal::BusLoad> bus_loads(const RobotConfig& config);

// Human-readable summary: robot, rate, buses with their loads, joints per bus, sensors.
std::string summary(const RobotConfig& config);

}  // namespace stride::firmware
