// A closed-loop test scenario (sim_hal/scenarios/*.yaml): how the run starts, what the robot is
// asked to do, and what the world does to it. Every key is validated; an unknown key or a bad value
// is a ConfigError naming it (the runner exits 2). Schema: sim_hal/README.md.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "stride/firmware/commands.hpp"
#include "stride/sim/sim_config.hpp"
#include "stride/sim/sim_model.hpp"

namespace stride::sim {

enum class StartMode : std::uint8_t { kStanding, kGantry };

struct WalkSpec {
  enum class Kind : std::uint8_t { kNone, kFootsteps, kVelocity, kGoal };
  Kind kind = Kind::kNone;
  std::vector<firmware::Footstep> footsteps;  // kFootsteps
  firmware::WalkVelocityCommand velocity{};   // kVelocity
  firmware::Pose2d goal{};                    // kGoal
  double step_duration_s = 0.0;               // 0: the controller's default
  double double_support_s = 0.0;
  double start_s = 0.0;  // when the command is submitted
};

struct PushSpec {
  double t_s = 0.0;
  std::string body;
  std::array<double, 3> force_N{};  // world frame, at the body's CoM
  double duration_s = 0.0;
};

struct LocalizationSpec {
  bool enabled = false;
  std::string frame = "pelvis";  // body whose pose is measured, projected on the ground
  double rate_hz = 10.0;
  double noise_m = 0.0;
  double noise_rad = 0.0;
  double outlier_rate = 0.0;  // probability that an estimate is an outlier
  double outlier_m = 0.5;     // outlier size: uniform in ±outlier_m, ±outlier_rad
  double outlier_rad = 0.5;
  double latency_s = 0.0;
  std::vector<std::array<double, 2>> dropouts;  // [t0, t1): nothing delivered
};

struct DriftSpec {
  std::array<double, 2> per_step_m{};  // robot heading frame (x forward, y left)
  double per_step_rad = 0.0;           // about the stance foot's vertical axis
};

struct GantrySpec {
  bool enabled = false;
  double release_s = 0.0;
  // The hoist lets go when the firmware says so (a release frame on the robot config's gantry
  // id, hal/gantry_protocol.hpp), and at release_s only if that is given too.
  bool release_on_command = false;
  std::optional<double> catch_height_m;  // re-engage below this pelvis height
  std::optional<double> hang_height_m;   // pelvis height while hanging; default: feet just clear
};

enum class FaultKind : std::uint8_t { kSilent, kLimp };

// A drive's fault (`joint`), or a sensor that falls silent (`sensor`: "imu" or an F/T sensor's
// name in the robot config): exactly one of the two.
struct FaultSpec {
  double t_s = 0.0;
  FaultKind kind = FaultKind::kSilent;
  std::string joint;
  std::string sensor;
};

// The least terrain.friction a scenario may ask for: below it MuJoCo's contact solve is close to
// frictionless, and at 0 it diverges in a standing run (README, "Scenario").
inline constexpr double kMinTerrainFriction = 0.05;

struct Scenario {
  std::string source_path;
  std::string name;
  double duration_s = 10.0;
  std::uint64_t seed = 1;
  std::string robot_config_path;  // robot.yaml (absolute after loading)
  std::string sim_config_path;    // sim.yaml (default: beside robot.yaml)
  StartMode start = StartMode::kStanding;
  WalkSpec walk;
  std::vector<PushSpec> pushes;
  LocalizationSpec localization;
  DriftSpec drift;
  TerrainParams terrain;
  ModelMismatch mismatch;
  GantrySpec gantry;
  std::vector<FaultSpec> faults;
  // sim.yaml with the scenario's overrides (keys `sensors` and `drives`) applied.
  SimConfig sim;
  std::map<std::string, DriveSimParams> drives;  // per joint, where the scenario overrides
  int ground_truth_decimation = 1;               // CSV row every n control periods
};

// Loads a scenario file and the sim.yaml it runs on (key `sim`, default: sim.yaml beside the
// robot config). Throws firmware::ConfigError naming the offending key. Every event (push, fault,
// walk start, gantry release, localization dropout) lies within [0, duration_s).
Scenario load_scenario(const std::string& path);
// The same from text (tests); relative paths resolve against `base_dir`.
Scenario load_scenario_text(const std::string& text, const std::string& source_name,
                            const std::string& base_dir);

// The commands a scenario's `walk` turns into (empty for none).
std::optional<firmware::Command> walk_command(const WalkSpec& walk);

// The repository's default robot config (STRIDE_ROBOTS_DIR/stride_biped/robot.yaml).
std::string default_robot_config_path();

}  // namespace stride::sim
