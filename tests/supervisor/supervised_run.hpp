// A supervised firmware in lockstep with the simulator: the `stride` executable's stack
// (CommandBuffer -> Supervisor -> inner controller, inside the CycleCore) with the simulated robot
// on in-process buses instead of SocketCAN and simulated time instead of the real-time loop.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "stride/firmware/black_box.hpp"
#include "stride/firmware/command_buffer.hpp"
#include "stride/firmware/config.hpp"
#include "stride/firmware/inner_controller.hpp"
#include "stride/firmware/supervisor.hpp"
#include "stride/sim/lockstep_runner.hpp"
#include "stride/sim/scenario.hpp"

namespace stride::test {

inline std::string robots_dir() { return std::string(STRIDE_ROBOTS_DIR) + "/stride_biped"; }

inline sim::Scenario scenario(const std::string& yaml) {
  return sim::load_scenario_text(yaml, "supervisor_test.yaml", robots_dir());
}

// Hanging in the gantry, drives off, released at 3 s (the firmware has armed and ramped by then);
// the rope catches a robot whose pelvis drops below catch_height_m (0.40 m on the HIL rig; 5 cm
// above the ground leaves the robot on open ground).
inline std::string gantry_yaml(double duration_s, int seed, double catch_height_m,
                               const std::string& extra = "") {
  return "duration_s: " + std::to_string(duration_s) + "\nseed: " + std::to_string(seed) +
         "\nstart: gantry\ngantry: {release_s: 3.0, catch_height_m: " +
         std::to_string(catch_height_m) + ", hang_height_m: 0.59}\n" + extra;
}

struct SupervisedRun {
  using Edit = std::function<void(firmware::RobotConfig&)>;
  // `edit` (optional) changes the robot's config before anything is built from it.
  explicit SupervisedRun(const sim::Scenario& s, const std::string& controller = "posture_hold",
                         const Edit& edit = {})
      : robot(edited(firmware::load_robot_config(s.robot_config_path), edit)),
        inner(firmware::make_inner_controller(controller, robot)),
        supervisor(robot, *inner.controller, inner.sink, inner.hooks, commands),
        runner(s, robot, supervisor, &commands),
        black_box(2.0, robot.period_ns()) {
    supervisor.attach_timing(&runner.core().timing());
  }

  static firmware::RobotConfig edited(firmware::RobotConfig c, const Edit& edit) {
    if (edit) edit(c);
    return c;
  }

  std::int64_t now_ns() const { return runner.simulator().now_ns(); }
  double now_s() const { return 1e-9 * static_cast<double>(now_ns()); }

  bool submit(const firmware::Command& c) {
    const char* reason = nullptr;
    return commands.submit(now_ns(), c, &reason);
  }

  // One period; false at the scenario's end.
  bool step() {
    const bool more = runner.step();
    black_box.record(runner.core().state().stamp_ns, static_cast<std::uint8_t>(supervisor.state()),
                     static_cast<std::uint8_t>(supervisor.active_issue()), {},
                     runner.core().state(), runner.core().command());
    return more;
  }
  // Runs until simulated time t_s (or the end).
  void run_until(double t_s) {
    while (now_s() < t_s - 1e-9 && step()) {
    }
  }
  void run_to_end() {
    while (step()) {
    }
  }

  firmware::RobotConfig robot;
  firmware::CommandBuffer commands;
  firmware::InnerController inner;
  firmware::Supervisor supervisor;
  sim::LockstepRunner runner;
  firmware::BlackBox black_box;
};

// Arms at 0.5 s and runs until 5 s: released from the gantry at 3 s, standing since.
inline void arm_and_stand(SupervisedRun& r) {
  r.run_until(0.5);
  ASSERT_EQ(r.supervisor.state(), firmware::SupervisorState::kDisarmed);
  ASSERT_TRUE(r.submit(firmware::ArmCommand{}));
  r.run_until(5.0);
  ASSERT_EQ(r.supervisor.state(), firmware::SupervisorState::kActive);
}

}  // namespace stride::test
