// Lockstep mode: the firmware's own CycleCore + CanRobotHal and a controller run in the same
// thread as the simulator, talking CAN frames over one InProcessCanWire per bus. The simulator is
// the clock: each control period it (1) delivers due localization estimates and scenario commands
// to the controller's CommandSink, (2) runs one firmware cycle at the simulated time, (3) steps
// the physics for one period (the drives answer, the sensors send). No wall clock enters the
// results, so a scenario and seed always give the same report (timing fields aside), and it runs
// as fast as the CPU allows.
//
// The controller is pluggable: a ControllerFactory builds it from the robot config and scenario
// (default: PostureHold from robot.yaml, standing in until the walking controller exists) and
// says which CommandSink, if any, accepts commands.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stride/firmware/commands.hpp"
#include "stride/firmware/config.hpp"
#include "stride/firmware/controller.hpp"
#include "stride/firmware/cycle_core.hpp"
#include "stride/hal/can_robot_hal.hpp"
#include "stride/hal/in_process_can.hpp"
#include "stride/sim/report.hpp"
#include "stride/sim/scenario.hpp"
#include "stride/sim/simulator.hpp"

namespace stride::sim {

struct ControllerBundle {
  std::unique_ptr<firmware::Controller> controller;
  firmware::CommandSink* sink = nullptr;  // often the controller itself; null: none accepts
};

using ControllerFactory =
    std::function<ControllerBundle(const firmware::RobotConfig&, const Scenario&)>;

// PostureHold from robot.yaml. In a `standing` start the robot is already holding its posture
// at t = 0, so the ramp is skipped; in a `gantry` start the configured start-up (enter motor
// mode, ramp from the measured posture) runs.
ControllerBundle make_posture_hold(const firmware::RobotConfig& robot, const Scenario& scenario);

// The simulator's setup from the firmware's robot config: the URDF it names, its CAN layout, and
// the posture-hold target as the standing posture.
SimulatorSetup simulator_setup(const firmware::RobotConfig& robot);

struct LockstepOptions {
  std::string ground_truth_csv;  // "" = no CSV
  // Trajectory following's trace (issue 8), what stride-plot draws of a lockstep run: with a
  // walking controller, PREFIX.footsteps.csv (every step: the original plan's pose, the pose it
  // was played with after the corrections, where the simulated foot really stood),
  // PREFIX.corrections.csv (every decision of Algorithm 1) and PREFIX.path.csv (the base and
  // reference CoM at 20 Hz, believed and true). "" = none.
  std::string trace_prefix;
};

// "OUT.json" -> "OUT" (the trace files' prefix beside a report).
std::string trace_prefix_of(const std::string& report_path);

class TrajectoryTrace;

class LockstepRunner {
 public:
  // `controller` (and `sink`) must outlive the runner.
  LockstepRunner(const Scenario& scenario, const firmware::RobotConfig& robot,
                 firmware::Controller& controller, firmware::CommandSink* sink,
                 const LockstepOptions& options = {});
  ~LockstepRunner();

  // One control period (firmware cycle, then physics). False once the scenario's time is over.
  bool step();
  // To the end; returns the report.
  ScenarioReport run();
  ScenarioReport report() const;

  // May be set (or changed) between periods: a controller that starts accepting commands later.
  void set_command_sink(firmware::CommandSink* sink) { sink_ = sink; }

  Simulator& simulator() { return *sim_; }
  const Simulator& simulator() const { return *sim_; }
  firmware::CycleCore& core() { return *core_; }
  hal::CanRobotHal& hal() { return *hal_; }
  // The robot config's bus `b` (the firmware's side of it): tests take it down with set_down().
  hal::InProcessCanWire& wire(std::size_t b) { return *wires_.at(b); }
  const Scenario& scenario() const { return scenario_; }

 private:
  void deliver_commands(std::int64_t now_ns);

  Scenario scenario_;
  firmware::Controller& controller_;
  firmware::CommandSink* sink_;
  std::vector<std::unique_ptr<hal::InProcessCanWire>> wires_;
  std::unique_ptr<hal::CanRobotHal> hal_;
  std::unique_ptr<firmware::CycleCore> core_;
  std::unique_ptr<Simulator> sim_;
  std::optional<firmware::Command> walk_;
  bool walk_sent_ = false;
  std::optional<std::string> walk_rejected_;
  std::uint64_t loc_delivered_ = 0, loc_rejected_ = 0;
  std::optional<std::string> loc_first_rejection_;
  double wall_s_ = 0.0;
  std::string csv_path_;
  std::unique_ptr<TrajectoryTrace> trace_;  // null: no trace
};

// Loads the robot config, builds the controller, runs, fills the report (and writes the CSV when
// `options.ground_truth_csv` is set).
ScenarioReport run_lockstep(const Scenario& scenario,
                            const ControllerFactory& factory = make_posture_hold,
                            const LockstepOptions& options = {});

}  // namespace stride::sim
