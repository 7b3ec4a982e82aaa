#include "stride/sim/lockstep_runner.hpp"

#include <chrono>

#include "stride/firmware/posture_hold.hpp"

namespace stride::sim {

ControllerBundle make_posture_hold(const firmware::RobotConfig& robot, const Scenario& scenario) {
  firmware::PostureHoldConfig pc = firmware::posture_hold_config(robot);
  if (scenario.start == StartMode::kStanding) pc.ramp_time_s = 0.0;
  ControllerBundle b;
  b.controller = std::make_unique<firmware::PostureHold>(pc);
  return b;
}

SimulatorSetup simulator_setup(const firmware::RobotConfig& robot) {
  SimulatorSetup s;
  s.urdf_path = robot.urdf.string();
  s.robot = firmware::to_can_robot_config(robot);
  s.standing_posture_rad = robot.posture_hold.q_rad;
  for (const auto& j : robot.joints) {
    s.standing_kp_Nm_per_rad.push_back(j.gains.kp_Nm_per_rad);
    s.standing_kd_Nm_s_per_rad.push_back(j.gains.kd_Nm_s_per_rad);
  }
  return s;
}

LockstepRunner::LockstepRunner(const Scenario& scenario, const firmware::RobotConfig& robot,
                               firmware::Controller& controller, firmware::CommandSink* sink,
                               const LockstepOptions& options)
    : scenario_(scenario),
      controller_(controller),
      sink_(sink),
      csv_path_(options.ground_truth_csv) {
  const SimulatorSetup setup = simulator_setup(robot);
  std::vector<hal::CanBus*> firmware_side, sim_side;
  for (const auto& b : setup.robot.buses) {
    wires_.push_back(std::make_unique<hal::InProcessCanWire>(b.name));
    firmware_side.push_back(&wires_.back()->open_endpoint("firmware"));
    sim_side.push_back(&wires_.back()->open_endpoint("sim"));
  }
  hal_ = std::make_unique<hal::CanRobotHal>(setup.robot, firmware_side);
  firmware::CycleCoreOptions co;
  co.period_ns = robot.period_ns();
  co.time_source = firmware::TimeSource::kSimulated;
  core_ = std::make_unique<firmware::CycleCore>(*hal_, controller_, co);
  sim_ = std::make_unique<Simulator>(scenario_, setup, sim_side);
  if (sim_->period_ns() != co.period_ns) {
    throw std::runtime_error("simulator and firmware disagree on the control period");
  }
  if (!csv_path_.empty()) sim_->open_ground_truth_csv(csv_path_);
  walk_ = walk_command(scenario_.walk);
}

LockstepRunner::~LockstepRunner() = default;

void LockstepRunner::deliver_commands(std::int64_t now_ns) {
  // Estimates are stamped with the instant they describe; they arrive here once their latency
  // has passed. Without a sink they are produced (and counted) but go nowhere.
  while (auto est = sim_->poll_localization()) {
    if (!sink_) continue;
    const char* reason = nullptr;
    if (sink_->submit(now_ns, firmware::Command{*est}, &reason)) {
      ++loc_delivered_;
    } else {
      ++loc_rejected_;
      if (!loc_first_rejection_) loc_first_rejection_ = reason ? reason : "rejected";
    }
  }
  if (walk_ && !walk_sent_ && sink_ &&
      now_ns >= static_cast<std::int64_t>(scenario_.walk.start_s * 1e9)) {
    walk_sent_ = true;
    const char* reason = nullptr;
    if (!sink_->submit(now_ns, *walk_, &reason)) {
      walk_rejected_ = reason ? reason : "rejected";
    }
  }
}

bool LockstepRunner::step() {
  if (sim_->done()) return false;
  const std::int64_t now = sim_->now_ns();
  const auto t0 = std::chrono::steady_clock::now();
  deliver_commands(now);
  core_->run_once(now);
  sim_->step_period();
  wall_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return !sim_->done();
}

ScenarioReport LockstepRunner::run() {
  while (step()) {
  }
  return report();
}

ScenarioReport LockstepRunner::report() const {
  ScenarioReport r;
  r.scenario = scenario_.name;
  r.mode = "lockstep";
  r.seed = scenario_.seed;
  fill_from_simulator(*sim_, r);
  controller_.fill_report(r.controller);
  fill_plan_errors(r);
  r.walk_command_delivered = walk_sent_ && !walk_rejected_;
  r.walk_command_rejected = walk_rejected_;
  r.localization_delivered = loc_delivered_;
  r.localization_rejected = loc_rejected_;
  r.localization_first_rejection = loc_first_rejection_;
  const auto& timing = core_->timing();
  if (timing.cycles() > 0) {
    const firmware::TimingStats st = timing.compute_stats();
    r.cycle_time_us =
        LatencyStatsUs{static_cast<double>(st.p50_ns) * 1e-3, static_cast<double>(st.p99_ns) * 1e-3,
                       static_cast<double>(st.max_ns) * 1e-3};
    r.deadline_misses = timing.deadline_misses();
  }
  r.wall_time_s = wall_s_;
  r.real_time_factor = wall_s_ > 0.0 ? r.time_s / wall_s_ : 0.0;
  r.ground_truth_csv = csv_path_;
  return r;
}

ScenarioReport run_lockstep(const Scenario& scenario, const ControllerFactory& factory,
                            const LockstepOptions& options) {
  const firmware::RobotConfig robot = firmware::load_robot_config(scenario.robot_config_path);
  ControllerBundle bundle = factory(robot, scenario);
  LockstepRunner runner(scenario, robot, *bundle.controller, bundle.sink, options);
  return runner.run();
}

}  // namespace stride::sim
