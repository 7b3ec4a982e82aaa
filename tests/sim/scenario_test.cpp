// Scenario files: every key parsed and validated, unknown keys and bad values named, events within
// the run; the walk section turned into controller commands; the stride-sim exit status for a bad
// file and for a walk command the controller rejects.
#include "stride/sim/scenario.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <variant>

#include "sim_test_util.hpp"
#include "stride/firmware/yaml_reader.hpp"
#include "stride/sim/sim_time.hpp"

namespace stride::sim {
namespace {

const char* kFull = R"(
name: everything
duration_s: 12.5
seed: 42
start: gantry
walk:
  footsteps:
    - {side: left, x: 0.1, y: 0.1, yaw: 0.0}
    - {side: right, x: 0.2, y: -0.1}
  step_duration_s: 0.8
  double_support_s: 0.2
pushes:
  - {t_s: 2.0, body: torso, force_N: [0, 60, 0], duration_s: 0.1}
localization:
  rate_hz: 16
  noise_m: 0.02
  noise_rad: 0.01
  outlier_rate: 0.05
  latency_s: 0.1
  dropouts: [[3.0, 4.0], [6.0, 6.5]]
drift: {per_step_m: [0.01, -0.005], per_step_rad: 0.01}
terrain: {friction: 0.6, softness: 0.3}
mismatch:
  mass_scale: {torso: 1.1}
  com_offset_m: {torso: [0.01, 0.0, 0.0]}
  joint_zero_offset_rad: {l_knee: 0.02}
gantry: {release_s: 1.5, catch_height_m: 0.4}
faults:
  - {t_s: 5.0, kind: silent, joint: r_knee}
sensors:
  imu: {gyro_noise_radps: 0.0, gyro_bias_radps: [0, 0, 0.01]}
drives:
  default: {latency_steps: 1}
  l_knee: {encoder_noise_rad: 0.001}
ground_truth: {decimation: 5}
)";

TEST(Scenario, ParsesEveryKey) {
  const Scenario s = test::scenario(kFull);
  EXPECT_EQ(s.name, "everything");
  EXPECT_DOUBLE_EQ(s.duration_s, 12.5);
  EXPECT_EQ(s.seed, 42u);
  EXPECT_EQ(s.start, StartMode::kGantry);
  EXPECT_EQ(s.robot_config_path, test::robot_yaml_path());
  ASSERT_EQ(s.walk.kind, WalkSpec::Kind::kFootsteps);
  ASSERT_EQ(s.walk.footsteps.size(), 2u);
  EXPECT_EQ(s.walk.footsteps[1].side, firmware::Side::kRight);
  EXPECT_DOUBLE_EQ(s.walk.footsteps[1].world_sole.x_m, 0.2);
  ASSERT_EQ(s.pushes.size(), 1u);
  EXPECT_EQ(s.pushes[0].body, "torso");
  EXPECT_DOUBLE_EQ(s.pushes[0].force_N[1], 60.0);
  EXPECT_TRUE(s.localization.enabled);
  EXPECT_DOUBLE_EQ(s.localization.rate_hz, 16.0);
  ASSERT_EQ(s.localization.dropouts.size(), 2u);
  EXPECT_DOUBLE_EQ(s.localization.dropouts[1][1], 6.5);
  EXPECT_DOUBLE_EQ(s.drift.per_step_m[1], -0.005);
  EXPECT_DOUBLE_EQ(s.terrain.friction, 0.6);
  EXPECT_DOUBLE_EQ(s.mismatch.mass_scale.at("torso"), 1.1);
  EXPECT_DOUBLE_EQ(s.mismatch.joint_zero_offset_rad.at("l_knee"), 0.02);
  EXPECT_TRUE(s.gantry.enabled);
  EXPECT_DOUBLE_EQ(s.gantry.release_s, 1.5);
  EXPECT_DOUBLE_EQ(*s.gantry.catch_height_m, 0.4);
  ASSERT_EQ(s.faults.size(), 1u);
  EXPECT_EQ(s.faults[0].kind, FaultKind::kSilent);
  EXPECT_DOUBLE_EQ(s.sim.imu.gyro_noise_radps, 0.0);
  EXPECT_DOUBLE_EQ(s.sim.imu.gyro_bias_radps[2], 0.01);
  EXPECT_GT(s.sim.imu.accel_noise_mps2, 0.0);  // not overridden: sim.yaml's
  EXPECT_EQ(s.sim.drive.latency_steps, 1);
  EXPECT_EQ(s.drives.at("l_knee").latency_steps, 1);  // inherits the scenario default
  EXPECT_DOUBLE_EQ(s.drives.at("l_knee").encoder_noise_rad, 0.001);
  EXPECT_EQ(s.ground_truth_decimation, 5);

  const auto cmd = walk_command(s.walk);
  ASSERT_TRUE(cmd.has_value());
  const auto* plan = std::get_if<firmware::FootstepPlanCommand>(&*cmd);
  ASSERT_NE(plan, nullptr);
  EXPECT_EQ(plan->num_steps, 2u);
  EXPECT_DOUBLE_EQ(plan->step_duration_s, 0.8);
  EXPECT_DOUBLE_EQ(plan->double_support_s, 0.2);
}

TEST(Scenario, DefaultsAreAStandingRunWithoutGantry) {
  const Scenario s = test::scenario("duration_s: 1.0\n");
  EXPECT_EQ(s.start, StartMode::kStanding);
  EXPECT_FALSE(s.gantry.enabled);
  EXPECT_FALSE(s.localization.enabled);
  EXPECT_EQ(s.walk.kind, WalkSpec::Kind::kNone);
  EXPECT_FALSE(walk_command(s.walk).has_value());
  EXPECT_EQ(s.sim_config_path, test::sim_yaml_path());
}

TEST(Scenario, VelocityAndGoalBecomeCommands) {
  auto v = walk_command(
      test::scenario("duration_s: 1\nwalk: {velocity: {vx: 0.2, wz: 0.1, duration_s: 3}}\n").walk);
  ASSERT_TRUE(v && std::holds_alternative<firmware::WalkVelocityCommand>(*v));
  EXPECT_DOUBLE_EQ(std::get<firmware::WalkVelocityCommand>(*v).vx_mps, 0.2);
  auto g = walk_command(test::scenario("duration_s: 1\nwalk: {goal: {x: 2.5, y: 0.0}}\n").walk);
  ASSERT_TRUE(g && std::holds_alternative<firmware::GoalCommand>(*g));
  EXPECT_DOUBLE_EQ(std::get<firmware::GoalCommand>(*g).world_goal.x_m, 2.5);
}

// The error must name the key (path) that is wrong.
void expect_error_at(const std::string& yaml, const std::string& path) {
  try {
    test::scenario(yaml);
    ADD_FAILURE() << "no error for:\n" << yaml;
  } catch (const firmware::ConfigError& e) {
    EXPECT_EQ(e.path(), path) << e.what();
  }
}

TEST(Scenario, UnknownKeysAndBadValuesAreNamed) {
  expect_error_at("duration_s: 1\npushs: []\n", "pushs");
  expect_error_at(
      "duration_s: 1\npushes: [{t_s: 0.5, forc_N: [0,0,0], force_N: [0,0,1], duration_s: 1}]\n",
      "pushes[0].forc_N");
  expect_error_at("duration_s: -1\n", "duration_s");
  expect_error_at("duration_s: 1\nstart: sitting\n", "start");
  expect_error_at("duration_s: 1\npushes: [{t_s: 0.5, force_N: [0, 1], duration_s: 1}]\n",
                  "pushes[0].force_N");
  expect_error_at("duration_s: 1\nlocalization: {rate_hz: 0}\n", "localization.rate_hz");
  expect_error_at("duration_s: 1\nlocalization: {outlier_rate: 1.5}\n",
                  "localization.outlier_rate");
  expect_error_at("duration_s: 1\nfaults: [{t_s: 0.5, kind: melted, joint: l_knee}]\n",
                  "faults[0].kind");
  expect_error_at("duration_s: 1\nfaults: [{t_s: 0.5, kind: silent, joint: l_knee, sensor: imu}]\n",
                  "faults[0].joint");
  expect_error_at("duration_s: 1\nfaults: [{t_s: 0.5, kind: silent}]\n", "faults[0].joint");
  expect_error_at("duration_s: 1\nfaults: [{t_s: 0.5, kind: limp, sensor: imu}]\n",
                  "faults[0].kind");
  expect_error_at("duration_s: 1\nterrain: {softness: 2}\n", "terrain.softness");
  expect_error_at("duration_s: 1\nwalk: {step_duration_s: 1}\n", "walk");
  expect_error_at("duration_s: 1\nwalk: {goal: {x: 1, y: 0}, velocity: {vx: 0.1, duration_s: 1}}\n",
                  "walk");
  expect_error_at("duration_s: 1\nwalk: {footsteps: [{side: up, x: 0, y: 0}]}\n",
                  "walk.footsteps[0].side");
  expect_error_at("duration_s: 1\ndrives: {l_knee: {latency_step: 2}}\n",
                  "drives.l_knee.latency_step");
  expect_error_at("duration_s: 1\nsensors: {imu: {gyro_bias_radps: [0, 0]}}\n",
                  "sensors.imu.gyro_bias_radps");
  expect_error_at("duration_s: 1\nmismatch: {mass_scale: {torso: 0}}\n",
                  "mismatch.mass_scale.torso");
  expect_error_at("duration_s: 1\ngantry: {release_s: 0.5, catch_height: 0.4}\n",
                  "gantry.catch_height");
}

// The error names the key and says why, in words a scenario author can act on.
void expect_error_text(const std::string& yaml, const std::string& path, const std::string& text) {
  try {
    test::scenario(yaml);
    ADD_FAILURE() << "no error for:\n" << yaml;
  } catch (const firmware::ConfigError& e) {
    EXPECT_EQ(e.path(), path) << e.what();
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

TEST(Scenario, FrictionlessTerrainIsRefused) {
  // MuJoCo diverges at friction 0 (NaN accelerations) and the run used to "pass" on garbage.
  expect_error_text("duration_s: 1\nterrain: {friction: 0}\n", "terrain.friction",
                    "must be in [0.05, 5]");
  expect_error_at("duration_s: 1\nterrain: {friction: 0.04}\n", "terrain.friction");
  EXPECT_DOUBLE_EQ(test::scenario("duration_s: 1\nterrain: {friction: 0.05}\n").terrain.friction,
                   kMinTerrainFriction);
}

TEST(Scenario, EventsOutsideTheRunAreNamed) {
  const std::string run = "duration_s: 7\n";
  expect_error_text(run + "pushes: [{t_s: 9, force_N: [1, 0, 0], duration_s: 0.1}]\n",
                    "pushes[0].t_s", "9 s is at or after the end of the run (duration_s 7)");
  expect_error_at(run + "pushes: [{t_s: 7, force_N: [1, 0, 0], duration_s: 0.1}]\n",
                  "pushes[0].t_s");
  expect_error_at(run + "pushes: [{t_s: 1e300, force_N: [1, 0, 0], duration_s: 0.1}]\n",
                  "pushes[0].t_s");
  // 1e10 s overflowed the nanosecond conversion and the push was silently dropped.
  expect_error_text(run + "pushes: [{t_s: 0.2, force_N: [1, 0, 0], duration_s: 1e10}]\n",
                    "pushes[0].duration_s", "is longer than the run (duration_s 7)");
  expect_error_at(run + "faults: [{t_s: 100, kind: limp, joint: l_knee}]\n", "faults[0].t_s");
  expect_error_at(run + "walk: {goal: {x: 1, y: 0}, start_s: 7}\n", "walk.start_s");
  expect_error_at(run + "gantry: {release_s: 100}\n", "gantry.release_s");
  expect_error_at(run + "start: gantry\ngantry: {release_s: 7.5}\n", "gantry.release_s");
  expect_error_text(run + "localization: {dropouts: [[1, 2], [6, 8]]}\n",
                    "localization.dropouts[1]", "ends after the end of the run (duration_s 7)");
  expect_error_at(run + "drives: {default: {timeout_s: 1e300}}\n", "drives.default.timeout_s");
}

TEST(Scenario, EventsJustInsideTheRunAreAccepted) {
  const Scenario s = test::scenario(R"(
duration_s: 7
walk: {goal: {x: 1, y: 0}, start_s: 6.99}
pushes: [{t_s: 6.99, force_N: [1, 0, 0], duration_s: 7}]
faults: [{t_s: 0, kind: limp, joint: l_knee}]
gantry: {release_s: 6.5}
localization: {dropouts: [[0, 7]]}
)");
  EXPECT_DOUBLE_EQ(s.walk.start_s, 6.99);
  EXPECT_DOUBLE_EQ(s.pushes[0].duration_s, 7.0);
  EXPECT_DOUBLE_EQ(s.gantry.release_s, 6.5);
  EXPECT_DOUBLE_EQ(s.localization.dropouts[0][1], 7.0);
  // Without release_s a gantry start never lets go on its own (an internal time past the end).
  EXPECT_GT(test::scenario("duration_s: 7\nstart: gantry\n").gantry.release_s, 7.0);
}

TEST(SecondsToNs, SaturatesInsteadOfOverflowing) {
  EXPECT_EQ(seconds_to_ns(1.5), 1'500'000'000);
  EXPECT_EQ(seconds_to_ns(-0.25), -250'000'000);
  EXPECT_EQ(seconds_to_ns(1e10), std::numeric_limits<std::int64_t>::max());  // 1e19 ns
  EXPECT_EQ(seconds_to_ns(1e300), std::numeric_limits<std::int64_t>::max());
  EXPECT_EQ(seconds_to_ns(std::numeric_limits<double>::infinity()),
            std::numeric_limits<std::int64_t>::max());
  EXPECT_EQ(seconds_to_ns(-1e300), std::numeric_limits<std::int64_t>::min());
  EXPECT_EQ(seconds_to_ns(9.2e9), 9'200'000'000'000'000'000);  // still in range: exact
  EXPECT_THROW(seconds_to_ns(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
}

std::string write_temp(const std::string& name, const std::string& text) {
  std::string path = std::string(::testing::TempDir()) + name;
  std::ofstream(path) << text;
  return path;
}

// `stride-sim` exits 2 and names the key; the names it can only check against the model
// (bodies, joints) are reported the same way.
void expect_cli_error(const std::string& yaml, const std::string& key_text) {
  const std::string scen = write_temp("stride_sim_bad.yaml", yaml);
  const std::string err = std::string(::testing::TempDir()) + "stride_sim_bad.err";
  const std::string cmd = std::string(STRIDE_SIM_EXE) + " scenario " + scen + " --report " +
                          ::testing::TempDir() + "bad.json --no-csv 2>" + err;
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 2) << yaml;
  std::ifstream in(err);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find(key_text), std::string::npos) << text;
}

TEST(Scenario, CommandLineExitsTwoNamingTheKey) {
  expect_cli_error("duration_s: 1\nrobot: " + test::robot_yaml_path() + "\nbogus: 1\n", "bogus");
  expect_cli_error(
      "duration_s: 1\npushes: [{t_s: 0, body: tosro, force_N: [1,0,0], duration_s: 1}]\n",
      "pushes[0].body");
  expect_cli_error("duration_s: 1\nfaults: [{t_s: 0, kind: silent, joint: l_kne}]\n",
                   "faults[0].joint");
  expect_cli_error("duration_s: 1\nfaults: [{t_s: 0, kind: silent, sensor: l_fot}]\n",
                   "faults[0].sensor");
  expect_cli_error("duration_s: 1\nmismatch: {mass_scale: {tosro: 1.1}}\n",
                   "mismatch.mass_scale.tosro");
  expect_cli_error("duration_s: 1\nlocalization: {frame: nowhere}\n", "localization.frame");
  expect_cli_error("duration_s: 1\nterrain: {friction: 0}\n", "terrain.friction");
  expect_cli_error("duration_s: 2\npushes: [{t_s: 0.2, force_N: [300, 0, 0], duration_s: 1e10}]\n",
                   "pushes[0].duration_s");
}

// A walk command the walking controller refuses: the run happens (the report says so), but the
// exit status is 3 and stderr says why, so a script checking only the status does not pass it.
void expect_cli_walk_rejected(const std::string& yaml, const std::string& reason) {
  const std::string scen = write_temp("stride_sim_walk.yaml", yaml);
  const std::string err = std::string(::testing::TempDir()) + "stride_sim_walk.err";
  const std::string report = std::string(::testing::TempDir()) + "walk.json";
  std::remove(report.c_str());
  const std::string cmd = std::string(STRIDE_SIM_EXE) + " scenario " + scen + " --report " +
                          report + " --no-csv --no-trace 2>" + err;
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 3) << yaml;
  std::ifstream in(err);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("the controller rejected the walk command: " + reason), std::string::npos)
      << text;
  std::ifstream rep(report);
  const std::string json((std::istreambuf_iterator<char>(rep)), std::istreambuf_iterator<char>());
  EXPECT_NE(json.find("\"walk_command_rejected\": \"" + reason), std::string::npos) << json;
}

TEST(Scenario, CommandLineExitsThreeWhenTheWalkCommandIsRejected) {
  expect_cli_walk_rejected("duration_s: 0.2\nwalk: {goal: {x: 1e300, y: 0}}\n", "goal:");
  expect_cli_walk_rejected("duration_s: 0.2\nwalk: {footsteps: [{side: left, x: 10, y: 0.1}]}\n",
                           "infeasible plan");
}

}  // namespace
}  // namespace stride::sim
