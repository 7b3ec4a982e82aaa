// vcan mode: the simulator as its own process on SocketCAN interfaces (vcan for hardware-in-the-
// loop tests, or any CAN interface), paced to real time with absolute clock_nanosleep deadlines.
// Same Simulator as lockstep (same drives, sensors, perturbations and ground-truth report); the
// firmware is a separate process that drives it over the buses. Localization estimates are
// produced and counted, and handed to VcanOptions::localization when set (stride-sim vcan --dds
// publishes them over Fast DDS).
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "stride/firmware/config.hpp"
#include "stride/sim/report.hpp"
#include "stride/sim/scenario.hpp"

namespace stride::sim {

struct VcanOptions {
  // Interfaces for the robot's buses, in config order: one per bus, or fewer (then consecutive
  // buses share one: 4 buses on {vcan0, vcan1} put the first two on vcan0); empty: the config's
  // own interface names.
  std::vector<std::string> interfaces;
  std::string ground_truth_csv;
  // Set (from a signal handler, another thread) to end the run early; the report is still written.
  const std::atomic<bool>* stop = nullptr;
  // Each localization estimate when it is delivered, stamped on CLOCK_MONOTONIC (the firmware's
  // cycle clock) with the instant it describes. Called on the simulation's thread.
  std::function<void(const firmware::LocalizationPoseCommand&)> localization;
};

// Throws std::runtime_error (e.g. SocketCanError when an interface is missing).
ScenarioReport run_vcan(const Scenario& scenario, const VcanOptions& options);

}  // namespace stride::sim
