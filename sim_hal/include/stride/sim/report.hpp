// The scenario report (OUT.json): ground truth judged by the simulator, what the controller says
// about itself (ControllerReport: null until a controller fills it) and the run's timing.
// Key by key: sim_hal/README.md, "Report".
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "stride/firmware/commands.hpp"
#include "stride/firmware/controller.hpp"
#include "stride/sim/simulator.hpp"

namespace stride::sim {

struct LatencyStatsUs {
  double p50 = 0.0, p99 = 0.0, max = 0.0;
};

struct ScenarioReport {
  std::string scenario;
  std::string mode;  // lockstep | vcan
  std::uint64_t seed = 0;

  // Why the run's results are not valid (null when they are): the physics diverged (the run
  // ended at time_s). stride-sim exits 4 with it.
  std::optional<std::string> error;

  // Ground truth.
  bool fell = false;
  std::optional<double> fell_at_s;
  double time_s = 0.0;
  firmware::Pose2d final_base{};
  double min_pelvis_height_m = 0.0;
  double max_pelvis_descent_speed_mps = 0.0;
  std::uint64_t touchdowns = 0;
  std::uint64_t drift_events = 0;
  std::uint64_t gantry_catches = 0;
  double gantry_released_at_s = -1.0;
  bool gantry_released_by_command = false;
  // Bodies other than the feet that touched the ground (by MuJoCo body id), and the first one.
  std::vector<std::string> non_foot_contact_bodies;
  struct BodyContact {
    std::string body;
    double t_s = 0.0;
  };
  std::optional<BodyContact> first_non_foot_contact;

  // The controller's own account, and the simulator's judgement of its plan.
  firmware::ControllerReport controller{};
  std::optional<double> final_error_m;        // |ground truth − planned_final_base| (x, y)
  std::optional<double> final_yaw_error_rad;  // wrapped to (−π, π]

  // Commands the simulator offered the controller.
  bool walk_command_delivered = false;
  std::optional<std::string> walk_command_rejected;
  std::uint64_t localization_produced = 0;
  std::uint64_t localization_delivered = 0;
  std::uint64_t localization_rejected = 0;
  std::uint64_t localization_outliers = 0;
  std::optional<std::string> localization_first_rejection;  // the sink's reason, first time

  // Bus traffic as the simulated devices saw it.
  std::uint64_t physics_steps = 0;
  std::uint64_t drive_frames_received = 0;
  std::uint64_t drive_replies_sent = 0;
  std::uint64_t sensor_frames_sent = 0;
  // Each drive at the end of the run, as the drive saw it.
  struct DriveEnd {
    std::string name;
    std::uint32_t id = 0;
    bool motor_mode = false;
    std::uint64_t motor_mode_exits = 0;
    double last_motor_mode_exit_s = -1.0;  // simulated time, -1: never
    std::uint64_t frames_received = 0;
    std::uint64_t frames_dropped = 0;
  };
  std::vector<DriveEnd> drives;

  // Timing (not deterministic; left out of comparisons).
  std::optional<LatencyStatsUs> cycle_time_us;  // CycleCore compute time per control cycle
  std::optional<std::uint64_t> deadline_misses;
  double wall_time_s = 0.0;
  double real_time_factor = 0.0;  // simulated seconds per wall-clock second
  // vcan mode: the periods whose own work (from the simulator's wake to the end of its period, on
  // CLOCK_MONOTONIC) took more than half a period. At the firmware's real-time priority on one CPU
  // nothing else at that priority runs meanwhile: a firmware cycle due then waits for the end.
  struct BusySpan {
    double start_s = 0.0;
    double end_s = 0.0;
  };
  std::vector<BusySpan> long_periods;
  std::uint64_t long_periods_unlisted = 0;  // beyond the list's capacity

  std::string ground_truth_csv;  // path of the CSV time series, "" when none
};

// Fills the ground-truth part from the simulator, and the plan errors from `controller`.
void fill_from_simulator(const Simulator& sim, ScenarioReport& r);
void fill_plan_errors(ScenarioReport& r);

// `with_timing` = false leaves out every wall-clock-dependent key (for determinism checks).
std::string report_to_json(const ScenarioReport& r, bool with_timing = true);
// Throws std::runtime_error when the file cannot be written.
void write_report(const std::string& path, const ScenarioReport& r);

// "OUT.json" → "OUT.ground_truth.csv".
std::string ground_truth_csv_path(const std::string& report_path);

}  // namespace stride::sim
