// Shared helpers of the walking scenario tests: load a scenario of this directory, run it in
// lockstep with the walking controller (the same factory stride-sim uses), optionally looking at
// every control period.
#pragma once

#include <cstdio>
#include <functional>
#include <memory>
#include <string>

#include "stride/firmware/config.hpp"
#include "stride/firmware/walking_controller_adapter.hpp"
#include "stride/sim/lockstep_runner.hpp"
#include "stride/sim/report.hpp"
#include "stride/sim/scenario.hpp"
#include "stride/sim/walking_controller_factory.hpp"

namespace stride::walking_test {

// The limit of a push sweep (issue 7): the largest impulse such that it and every impulse below
// it, from step_Nspkg up in steps of step_Nspkg (below max_Nspkg), was survived.
inline double survived_limit(double step_Nspkg, double max_Nspkg,
                             const std::function<bool(double)>& survived) {
  double last = 0.0;
  for (double j = step_Nspkg; j < max_Nspkg; j += step_Nspkg) {
    if (!survived(j)) break;
    last = j;
  }
  return last;
}

inline sim::Scenario load(const std::string& name) {
  return sim::load_scenario(std::string(STRIDE_WALKING_SCENARIOS_DIR) + "/" + name + ".yaml");
}

// A lockstep run of the walking controller. `period` is called after every control period.
struct WalkRun {
  explicit WalkRun(const sim::Scenario& s) : WalkRun(s, {}) {}

  // `edit` changes the robot config (e.g. its control section) before the controller is made.
  WalkRun(const sim::Scenario& s, const std::function<void(firmware::RobotConfig&)>& edit)
      : robot(edited(firmware::load_robot_config(s.robot_config_path), edit)),
        bundle(sim::make_walking_controller(robot, s)),
        adapter(dynamic_cast<firmware::WalkingControllerAdapter*>(bundle.controller.get())) {
    runner = std::make_unique<sim::LockstepRunner>(s, robot, *bundle.controller, bundle.sink);
  }

  sim::ScenarioReport run(const std::function<void(WalkRun&)>& period = {}) {
    while (runner->step()) {
      if (period) period(*this);
    }
    return runner->report();
  }

  static firmware::RobotConfig edited(firmware::RobotConfig c,
                                      const std::function<void(firmware::RobotConfig&)>& edit) {
    if (edit) edit(c);
    return c;
  }

  const control::WalkingController& walking() const { return adapter->walking(); }
  // For commands the firmware's command set does not have (e.g. command_sway), given from the
  // period callback: the cycle's thread, between steps.
  control::WalkingController& walking_mut() { return adapter->walking(); }
  const sim::GroundTruthSample& truth() const { return runner->simulator().truth(); }

  firmware::RobotConfig robot;
  sim::ControllerBundle bundle;
  firmware::WalkingControllerAdapter* adapter;
  std::unique_ptr<sim::LockstepRunner> runner;
};

// One line per run for the test log: what the report says.
inline void print(const sim::ScenarioReport& r) {
  std::printf(
      "[ scenario ] %s: fell %s, steps %llu, final error %.4f m, yaw error %.4f rad, DCM RMS "
      "%.4f m, real-time factor %.1f\n",
      r.scenario.c_str(), r.fell ? "yes" : "no",
      static_cast<unsigned long long>(r.controller.steps_taken.value_or(0)),
      r.final_error_m.value_or(-1.0), r.final_yaw_error_rad.value_or(0.0),
      r.controller.dcm_error_rms_m.value_or(-1.0), r.real_time_factor);
}

}  // namespace stride::walking_test
