// Robot config loading: the shipped configs validate, and each kind of mistake is refused with
// the offending key's path in the message.
#include "stride/firmware/config.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <sstream>

namespace stride::firmware {
namespace {

const std::filesystem::path kRobotDir = std::filesystem::path(STRIDE_ROBOTS_DIR) / "stride_biped";

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

RobotConfig parse_text(const std::string& text) {
  return parse_robot_config(text, "robot.yaml", kRobotDir);
}

TEST(RobotConfig, ShippedConfigsValidate) {
  for (const char* name : {"robot.yaml", "robot_1khz.yaml"}) {
    SCOPED_TRACE(name);
    RobotConfig c;
    ASSERT_NO_THROW(c = load_robot_config(kRobotDir / name));
    EXPECT_EQ(c.robot, "stride_biped");
    EXPECT_EQ(c.joints.size(), 12u);
    EXPECT_EQ(c.urdf, kRobotDir / "robot.urdf");
    EXPECT_TRUE(std::filesystem::exists(c.urdf));
    ASSERT_TRUE(c.imu.has_value());
    ASSERT_EQ(c.ft_sensors.size(), 2u);
    EXPECT_EQ(c.ft_sensors[0].name, "l_foot");
    EXPECT_EQ(c.ft_sensors[1].name, "r_foot");
    // Canonical joint order (control's RobotModel::kCanonicalJointNames).
    const char* canonical[] = {"l_hip_yaw",     "l_hip_roll",   "l_hip_pitch",   "l_knee",
                               "l_ankle_pitch", "l_ankle_roll", "r_hip_yaw",     "r_hip_roll",
                               "r_hip_pitch",   "r_knee",       "r_ankle_pitch", "r_ankle_roll"};
    for (std::size_t i = 0; i < 12; ++i) EXPECT_EQ(c.joints[i].name, canonical[i]);
    for (const hal::BusLoad& load : bus_loads(c)) {
      EXPECT_LE(load.load(), 0.70) << load.describe();
    }
    EXPECT_EQ(c.posture_hold.q_rad.size(), 12u);
  }
}

TEST(RobotConfig, ShippedConfigValues) {
  const RobotConfig c = load_robot_config(kRobotDir / "robot.yaml");
  EXPECT_DOUBLE_EQ(c.loop_rate_hz, 500.0);
  EXPECT_EQ(c.period_ns(), 2'000'000);
  EXPECT_EQ(c.buses.size(), 4u);
  EXPECT_EQ(c.buses[0].bitrate_bps, 1'000'000u);
  // Anchored ranges: the AK70-10 (hip yaw) and AK80-64 (knee) MIT defaults.
  const JointConfig& yaw = c.joints[*c.joint_index("l_hip_yaw")];
  EXPECT_DOUBLE_EQ(yaw.ranges.tau_max_Nm, 25.0);
  EXPECT_DOUBLE_EQ(yaw.ranges.v_max_radps, 50.0);
  const JointConfig& knee = c.joints[*c.joint_index("r_knee")];
  EXPECT_DOUBLE_EQ(knee.ranges.tau_max_Nm, 144.0);
  EXPECT_DOUBLE_EQ(knee.ranges.p_min_rad, -12.5);
  EXPECT_DOUBLE_EQ(knee.limits.position_max_rad, 2.2);
  EXPECT_EQ(knee.direction, -1);
  EXPECT_EQ(knee.bus, *c.bus_index("right_lower"));
  EXPECT_DOUBLE_EQ(c.posture_hold.q_rad[*c.joint_index("l_knee")], 0.6);
  EXPECT_EQ(c.thresholds.joint_missed_reads_max, 5u);
  EXPECT_EQ(c.realtime.priority, 80);

  // The HAL's view keeps order, ids and limits.
  const hal::CanRobotConfig h = to_can_robot_config(c);
  ASSERT_EQ(h.joints.size(), 12u);
  EXPECT_EQ(h.joints[3].name, "l_knee");
  EXPECT_EQ(h.joints[3].drive_id, c.joints[3].drive_id);
  EXPECT_DOUBLE_EQ(h.joints[3].velocity_max_radps, 5.7);
  EXPECT_TRUE(h.has_imu);
  EXPECT_TRUE(hal::validate(h).empty());
}

// A mutation of the shipped robot.yaml and what the error must say.
struct BadCase {
  const char* what;
  const char* from;  // text in robot.yaml (must exist)
  const char* to;
  bool all;             // replace every occurrence (else the first)
  const char* path;     // expected in the message: the key's full path
  const char* message;  // and this
};

std::ostream& operator<<(std::ostream& os, const BadCase& c) { return os << c.what; }

class BadConfig : public ::testing::TestWithParam<BadCase> {};

std::string mutate(std::string text, const BadCase& c) {
  const std::string from = c.from;
  std::size_t at = text.find(from);
  if (at == std::string::npos) return {};
  do {
    text.replace(at, from.size(), c.to);
    at = text.find(from, at + std::string(c.to).size());
  } while (c.all && at != std::string::npos);
  return text;
}

TEST_P(BadConfig, IsRefusedNamingTheKey) {
  const BadCase& c = GetParam();
  const std::string text = mutate(read_text(kRobotDir / "robot.yaml"), c);
  ASSERT_FALSE(text.empty()) << "robot.yaml no longer contains: " << c.from;
  try {
    parse_text(text);
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(std::string(c.path) + ":"), std::string::npos) << what;
    EXPECT_NE(what.find(c.message), std::string::npos) << what;
    EXPECT_EQ(e.path(), c.path) << what;
    EXPECT_EQ(what.rfind("robot.yaml", 0), 0u) << what;  // starts with the source name
  }
}

// The two layouts the first plan had, recomputed worst case (135 bits per 8-byte frame):
//   500 Hz, two buses of 6 joints: left_hip would carry 6 commands + 6 replies + 3 IMU + 2 F/T =
//   17 frames x 135 bits = 2295 bits/cycle x 500 Hz = 1 147 500 bit/s = 114.75 % of 1 Mbit/s.
INSTANTIATE_TEST_SUITE_P(
    Table, BadConfig,
    ::testing::Values(
        BadCase{"missing top-level key", "loop_rate_hz: 500\n", "", false, "loop_rate_hz",
                "missing key"},
        BadCase{
            "missing nested key (in the AK80-64 anchor, first used by joints[1])",
            "      kp_max: 500.0\n      kd_min: 0.0\n      kd_max: 5.0\n      tau_min_Nm: -144.0",
            "      kd_min: 0.0\n      kd_max: 5.0\n      tau_min_Nm: -144.0", false,
            "joints[1].ranges.kp_max", "missing key"},
        BadCase{"missing section", "realtime:\n  priority: 80\n  cpu: 1\n", "", false, "realtime",
                "missing key"},
        BadCase{"wrong type: text for a number", "loop_rate_hz: 500", "loop_rate_hz: fast", false,
                "loop_rate_hz", "expected a number (got 'fast')"},
        BadCase{"wrong type: quoted number", "loop_rate_hz: 500", "loop_rate_hz: \"500\"", false,
                "loop_rate_hz", "expected a number"},
        BadCase{"wrong type: fraction for an integer", "    drive_id: 3\n", "    drive_id: 3.5\n",
                false, "joints[2].drive_id", "expected a non-negative integer"},
        BadCase{"wrong type: map for a sequence",
                "ft_sensors:\n  - {name: l_foot, bus: left_lower, base_id: 0x050}\n"
                "  - {name: r_foot, bus: right_lower, base_id: 0x052}\n",
                "ft_sensors: {name: l_foot}\n", false, "ft_sensors", "expected a sequence"},
        BadCase{"wrong type: scalar for a map", "    gains: {kp: 40.0, kd: 1.0}", "    gains: 40",
                false, "joints[0].gains", "expected a map"},
        BadCase{"unknown key in a joint", "    gains: {kp: 40.0, kd: 1.0}",
                "    gains: {kp: 40.0, kd: 1.0, ki: 0.1}", false, "joints[0].gains.ki",
                "unknown key"},
        BadCase{"unknown top-level key", "loop_rate_hz: 500\n",
                "loop_rate_hz: 500\ntelemetry_rate_hz: 50\n", false, "telemetry_rate_hz",
                "unknown key"},
        BadCase{"misspelt optional key", "  position_margin_rad: 0.2", "  position_margn_rad: 0.2",
                false, "plausibility.position_margn_rad", "unknown key"},
        BadCase{"duplicate key", "loop_rate_hz: 500\n", "loop_rate_hz: 500\nloop_rate_hz: 1000\n",
                false, "loop_rate_hz", "duplicate key"},
        BadCase{"unknown joint in the posture", "    l_knee: 0.6", "    l_kne: 0.6", false,
                "posture_hold.posture.l_kne", "unknown joint 'l_kne'"},
        BadCase{"joint missing from the posture", "    r_ankle_roll: 0.0\n", "", false,
                "posture_hold.posture", "missing joint 'r_ankle_roll'"},
        BadCase{"posture outside the joint limits", "    l_knee: 0.6", "    l_knee: 2.5", false,
                "posture_hold.posture.l_knee", "must be in [0, 2.2] (got 2.5)"},
        BadCase{"unknown bus", "    bus: left_hip\n", "    bus: left_hipp\n", false,
                "joints[0].bus", "unknown bus 'left_hipp'"},
        BadCase{"duplicate drive id on a bus", "    drive_id: 2\n", "    drive_id: 1\n", false,
                "joints[1].drive_id", "already used by joints[0].drive_id"},
        BadCase{"sensor id colliding with a drive", "imu: {bus: left_hip, base_id: 0x040}",
                "imu: {bus: left_hip, base_id: 0x002}", false, "imu.base_id",
                "id 0x002 on bus 'left_hip' is already used by joints[1].drive_id"},
        BadCase{
            "range max not above min (AK70-10 anchor, joints[0])",
            "      kp_max: 500.0\n      kd_min: 0.0\n      kd_max: 5.0\n      tau_min_Nm: -25.0",
            "      kp_max: 0\n      kd_min: 0.0\n      kd_max: 5.0\n      tau_min_Nm: -25.0", false,
            "joints[0].ranges.kp_max", "must be > kp_min (got 0"},
        BadCase{"gain outside the drive's range", "    gains: {kp: 40.0, kd: 1.0}",
                "    gains: {kp: 600.0, kd: 1.0}", false, "joints[0].gains.kp",
                "must be in [0, 500] (got 600)"},
        BadCase{"drive id out of range", "    drive_id: 1\n", "    drive_id: 300\n", false,
                "joints[0].drive_id", "must be in [1, 255] (got 300)"},
        BadCase{"direction not +-1", "    direction: 1\n", "    direction: 2\n", false,
                "joints[0].direction", "must be 1 or -1 (got 2)"},
        BadCase{"loop rate out of range", "loop_rate_hz: 500", "loop_rate_hz: 0", false,
                "loop_rate_hz", "must be in (0, 10000] (got 0)"},
        BadCase{"bitrate above classic CAN", "bitrate_bps: 1000000", "bitrate_bps: 2000000", false,
                "buses[0].bitrate_bps", "must be in [1, 1000000]"},
        BadCase{"host id beyond 11 bits", "host_id: 0x000", "host_id: 0x800", false,
                "buses[0].host_id", "must be <= 2047 (got 2048)"},
        BadCase{"limits the drive cannot report", "    zero_offset_rad: 0.0\n",
                "    zero_offset_rad: 12.0\n", false, "joints[0].limits",
                "outside the drive's range"},
        BadCase{"velocity limit beyond the drive's range", "velocity_max_radps: 5.7",
                "velocity_max_radps: 9.0", false, "joints[1].limits.velocity_max_radps",
                "within the drive's velocity range"},
        BadCase{"threshold zero", "  joint_missed_reads_max: 5", "  joint_missed_reads_max: 0",
                false, "thresholds.joint_missed_reads_max", "must be >= 1 (got 0)"},
        BadCase{"realtime priority", "  priority: 80", "  priority: 100", false,
                "realtime.priority", "must be in [1, 99] (got 100)"},
        BadCase{"negative for unsigned", "  ft_missed_reads_max: 10", "  ft_missed_reads_max: -1",
                false, "thresholds.ft_missed_reads_max", "must be >= 0 (got -1)"},
        BadCase{"missing urdf file", "urdf: robot.urdf", "urdf: nothere.urdf", false, "urdf",
                "file not found"},
        BadCase{"trajectory following: ZMP halvings out of range", "    pool_s: 0.8\n",
                "    pool_s: 0.8\n    zmp_halvings: 9\n", false,
                "control.trajectory_following.zmp_halvings", "must be in [0, 8] (got 9)"},
        BadCase{"trajectory following: CoM cubic not a boolean", "    pool_s: 0.8\n",
                "    pool_s: 0.8\n    com_cubic: maybe\n", false,
                "control.trajectory_following.com_cubic", "expected"},
        BadCase{"a time-out past what the clock arithmetic can hold", "  command_timeout_s: 0.5",
                "  command_timeout_s: 1e10", false, "supervisor.command_timeout_s",
                "must be in (0, 60] (got 1e+10)"},
        BadCase{"a lowering that closes on its path too hard", "  lowering_tracking_per_s: 3.0",
                "  lowering_tracking_per_s: 50", false, "supervisor.lowering_tracking_per_s",
                "must be in [0, 20] (got 50)"},
        BadCase{"a weight support on frictionless ground", "friction_coefficient: 0.5",
                "friction_coefficient: 0", false, "control.weight_support.friction_coefficient",
                "must be in [0.05, 2] (got 0)"},
        BadCase{"a foot that touches only when it carries more than a carrying one",
                "contact_touch_N: 5.0", "contact_touch_N: 30", false,
                "control.weight_support.contact_touch_N", "must be in [0, 20] (got 30)"},
        BadCase{"a lowering that no drop could fail", "  lowered_descent_max_mps: 1.0",
                "  lowered_descent_max_mps: 0", false, "supervisor.lowered_descent_max_mps",
                "must be in (0, 10] (got 0)"},
        BadCase{"an arming margin that accepts any posture", "  arm_position_margin_rad: 0.05",
                "  arm_position_margin_rad: 4", false, "supervisor.arm_position_margin_rad",
                "must be in [0, 0.5] (got 4)"},
        BadCase{"the controller's damping beyond the drives' kd", "  com_height_m: 0.50\n",
                "  com_height_m: 0.50\n  damping_kd_Nm_s_per_rad: 50\n", false,
                "control.damping_kd_Nm_s_per_rad", "must be in (0, 5] (got 50)"},
        BadCase{"a walking height that straightens the legs of the longest step",
                "  com_height_m: 0.50\n", "  com_height_m: 0.55\n", false, "control.com_height_m",
                "leaves a knee bent only 0.000 rad (at least 0.60 needed) with the feet at the "
                "stepping limits' corner 0.25 m forward"},
        BadCase{"stepping limits no walking height can reach",
                "  planner: {cop_inward_shift_m: 0.02}\n",
                "  planner: {cop_inward_shift_m: 0.02}\n  stepping_limits: {max_forward_m: 1.2}\n",
                false, "control.com_height_m",
                "no walking height down to 0.20 m will do: narrow control.stepping_limits"},
        BadCase{"a walking height just above what the stepping limits allow",
                "  com_height_m: 0.50\n", "  com_height_m: 0.52\n", false, "control.com_height_m",
                "at most 0.513 m with these stepping limits"},
        BadCase{"a CoM velocity filter above the Nyquist rate", "  com_height_m: 0.50\n",
                "  com_height_m: 0.50\n  estimator: {com_velocity_cutoff_hz: 300}\n", false,
                "control.estimator.com_velocity_cutoff_hz", "must be below half the loop rate"},
        BadCase{"a drive range beyond float", "      p_min_rad: -12.5", "      p_min_rad: -1e300",
                false, "joints[0].ranges.p_min_rad", "must be in [-1000, 1000]"},
        BadCase{"two buses on one interface", "interface: can1", "interface: can0", false,
                "buses[1].interface", "'can0' is already the interface of buses[0]"},
        BadCase{"an interface name Linux cannot have", "interface: can1",
                "interface: can1_with_a_long_name", false, "buses[1].interface",
                "1 to 15 characters"},
        BadCase{"a drive id used on another bus", "    drive_id: 4\n", "    drive_id: 1\n", false,
                "joints[3].drive_id", "unique on the whole robot"},
        BadCase{"a URDF that is not one", "urdf: robot.urdf", "urdf: robot.yaml", false, "urdf",
                "is not a usable URDF"},
        BadCase{"a localization frame the URDF does not have", "    frame: pelvis\n",
                "    frame: moon\n", false, "control.trajectory_following.frame",
                "no frame (link) named 'moon'"},
        // 500 Hz on two buses (every left joint and sensor on left_hip, every right one on
        // right_hip): 17 x 135 x 500 = 1 147 500 bit/s on left_hip = 114.75 %.
        BadCase{"bus over budget: left side on one bus", "bus: left_lower", "bus: left_hip", true,
                "buses[0]",
                "bus 'left_hip': load 114.8 % over the 70 % budget: left_hip: 17 frames/cycle"},
        // Same numbers in the message: bits per frame, bits/s, bitrate. Right side on right_hip:
        // 6 commands + 6 replies + 2 F/T = 14 x 135 = 1890 bits/cycle x 500 Hz = 945 000 bit/s.
        BadCase{"bus over budget: numbers", "bus: right_lower", "bus: right_hip", true, "buses[2]",
                "x 135 bits) = 1890 bits/cycle x 500 Hz = 945000 bits/s on 1000000 bit/s = "
                "94.5 %"}));

TEST(RobotConfig, BudgetIsConfigurable) {
  // Right side on one bus: 6 joints + r_foot = (12 + 2) x 135 x 500 = 945 000 bit/s = 94.5 %:
  // refused at the default 70 %, accepted with a 95 % budget.
  std::string text = read_text(kRobotDir / "robot.yaml");
  text = mutate(text, {"", "bus: right_lower", "bus: right_hip", true, "", ""});
  EXPECT_THROW(parse_text(text), ConfigError);
  text = mutate(text, {"", "bus_load_budget: 0.70", "bus_load_budget: 0.95", false, "", ""});
  const RobotConfig c = parse_text(text);
  EXPECT_NEAR(bus_loads(c)[2].load(), 0.945, 1e-12);
}

TEST(RobotConfig, ThreeJointsPerBusAtOneKilohertzAreRefused) {
  // 3 joints at 1 kHz: 6 x 135 x 1000 = 810 000 bit/s = 81 % > 70 %, without any sensor.
  std::string text = read_text(kRobotDir / "robot_1khz.yaml");
  text = mutate(text, {"", "bus: left_thigh", "bus: left_hip", true, "", ""});
  ASSERT_FALSE(text.empty());
  try {
    parse_text(text);
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    // left_hip now has l_hip_yaw, l_hip_roll, l_hip_pitch, l_knee: 8 x 135 x 1000 = 108 %.
    EXPECT_NE(std::string(e.what()).find("buses[0]: bus 'left_hip': load 108.0 %"),
              std::string::npos)
        << e.what();
  }
}

TEST(RobotConfig, ErrorsCarryTheLine) {
  std::string text = read_text(kRobotDir / "robot.yaml");
  text = mutate(text, {"", "    gains: {kp: 40.0, kd: 1.0}", "    gains: {kp: 600.0, kd: 1.0}",
                       false, "", ""});
  try {
    parse_text(text);
    FAIL();
  } catch (const ConfigError& e) {
    // The line of the first joint's gains in robot.yaml.
    std::istringstream in(text);
    std::string line;
    int n = 0, expected = 0;
    while (std::getline(in, line)) {
      ++n;
      if (line.find("gains: {kp: 600.0") != std::string::npos) {
        expected = n;
        break;
      }
    }
    EXPECT_EQ(e.line(), expected) << e.what();
    EXPECT_NE(std::string(e.what()).find("robot.yaml:" + std::to_string(expected) + ": "),
              std::string::npos)
        << e.what();
  }
}

TEST(RobotConfig, MissingFileAndSyntaxErrors) {
  try {
    load_robot_config(kRobotDir / "no_such.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open file"), std::string::npos);
  }
  try {
    parse_text("robot: x\nbuses: [\n");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("YAML syntax error"), std::string::npos) << e.what();
  }
  try {
    parse_text("- 1\n- 2\n");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("must be a map"), std::string::npos) << e.what();
  }
}

// Files that are not one config: each refused with what is wrong, nothing read without bound.
TEST(RobotConfig, WhatIsNotOneConfigIsRefused) {
  const std::string text = read_text(kRobotDir / "robot.yaml");
  const auto refused = [](const std::function<void()>& load, const std::string& message) {
    try {
      load();
      ADD_FAILURE() << "accepted; expected: " << message;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  };
  refused([&] { parse_text(text + "---\nrobot: other\n"); }, "more than one YAML document");
  EXPECT_NO_THROW(parse_text(text + "---\n# nothing after the end marker\n"));
  refused([&] { parse_text(std::string("robot: a\0b\n", 11) + text); }, "contains a NUL byte");
  refused([] { load_robot_config(kRobotDir); }, "is a directory");
  refused([] { load_robot_config("/dev/zero"); }, "larger than 4 MiB");
}

TEST(RobotConfig, SummaryNamesBusesAndLoads) {
  const std::string s = summary(load_robot_config(kRobotDir / "robot.yaml"));
  EXPECT_NE(s.find("bus left_hip: 9 frames/cycle"), std::string::npos) << s;
  EXPECT_NE(s.find("interface can0, host id 0x000; joints l_hip_yaw@0x001"), std::string::npos)
      << s;
  EXPECT_NE(s.find("60.8 %"), std::string::npos) << s;
  EXPECT_NE(s.find("l_knee@0x004"), std::string::npos) << s;
}

}  // namespace
}  // namespace stride::firmware
