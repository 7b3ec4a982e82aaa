#include "stride/sim/vcan_runner.hpp"

#include <sched.h>

#include <memory>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include "stride/firmware/cycle_core.hpp"
#include "stride/hal/socketcan_bus.hpp"
#include "stride/sim/lockstep_runner.hpp"
#include "stride/sim/simulator.hpp"

namespace stride::sim {

ScenarioReport run_vcan(const Scenario& scenario, const VcanOptions& options) {
  const firmware::RobotConfig robot = firmware::load_robot_config(scenario.robot_config_path);
  const SimulatorSetup setup = simulator_setup(robot);
  const std::size_t nbus = setup.robot.buses.size();
  const std::size_t nif = options.interfaces.size();
  if (nif > nbus) {
    throw std::runtime_error("--buses names " + std::to_string(nif) +
                             " interfaces, the robot config has only " + std::to_string(nbus) +
                             " buses");
  }
  // Interface of each bus: the config's own, one --buses entry per bus, or, with fewer entries
  // than buses, consecutive buses sharing an interface (4 buses on vcan0,vcan1: the first two on
  // vcan0, the last two on vcan1), which HIL rigs with fewer CAN interfaces than the robot need.
  std::vector<std::string> iface(nbus);
  for (std::size_t i = 0; i < nbus; ++i) {
    iface[i] = nif == 0 ? setup.robot.buses[i].interface : options.interfaces[i * nif / nbus];
  }
  // One socket per interface, shared by the buses on it (the Simulator checks that their drive
  // ids differ). It only takes the drives' ids: the simulator must not spend its socket calls on
  // its own sensor traffic or the other devices' replies, which the kernel would otherwise loop
  // back to it from sibling sockets and candump.
  std::vector<std::unique_ptr<hal::SocketCanBus>> sockets;
  std::vector<std::string> socket_iface;
  std::vector<hal::CanBus*> buses(nbus, nullptr);
  for (std::size_t i = 0; i < nbus; ++i) {
    std::size_t k = 0;
    while (k < socket_iface.size() && socket_iface[k] != iface[i]) ++k;
    if (k == socket_iface.size()) {
      hal::SocketCanOptions o;
      o.interface = iface[i];
      for (const auto& j : setup.robot.joints) {
        if (iface[j.bus] == iface[i]) o.filters.push_back(hal::SocketCanFilter{j.drive_id, 0x7FF});
      }
      // The rig's hoist is simulated too: it hears its own id.
      if (setup.robot.has_gantry && iface[setup.robot.gantry.bus] == iface[i]) {
        o.filters.push_back(hal::SocketCanFilter{setup.robot.gantry.id, 0x7FF});
      }
      if (o.filters.empty()) o.filters.push_back(hal::SocketCanFilter{0, 0x7FF, false, true});
      sockets.push_back(std::make_unique<hal::SocketCanBus>(o));
      socket_iface.push_back(iface[i]);
    }
    buses[i] = sockets[k].get();
  }

  Simulator sim(scenario, setup, buses);
  if (!options.ground_truth_csv.empty()) sim.open_ground_truth_csv(options.ground_truth_csv);

  // Absolute schedule: period k starts at t0 + k·T whatever the previous one cost, so wake-up
  // jitter never accumulates into drift of simulated against wall time (a late period is made up
  // by starting the next one at once).
  const std::int64_t period = sim.period_ns();
  const std::int64_t t0 = firmware::monotonic_now_ns() + period;
  std::uint64_t late = 0;
  std::int64_t k = 0;
  // Long periods are listed for the rig (hil_check.py): a firmware deadline missed while the
  // simulated hardware held the CPU is the rig's, not the firmware's. Two clock reads per period,
  // as before: at ~40 us per system call inside user-mode Linux a third would cost 1 % of a CPU.
  constexpr std::size_t kMaxLongPeriods = 20000;
  std::vector<ScenarioReport::BusySpan> long_periods;
  long_periods.reserve(kMaxLongPeriods);
  std::uint64_t long_unlisted = 0;
  std::int64_t now = firmware::monotonic_now_ns();
  while (!sim.done() && !(options.stop && options.stop->load())) {
    const std::int64_t wake = t0 + k * period;
    if (now >= wake) {
      // Behind (the platform stalled): the periods are made up back to back, but each one after
      // whatever else is ready at this priority. The simulated drives are hardware on a robot;
      // catching up at equal SCHED_FIFO priority on user-mode Linux's one CPU, they held the
      // firmware off its deadline for as long as the catching up took.
      sched_yield();
    } else {
      firmware::sleep_until_ns(wake);
    }
    const std::int64_t start = firmware::monotonic_now_ns();
    sim.step_period();
    while (std::optional<firmware::LocalizationPoseCommand> est = sim.poll_localization()) {
      if (options.localization) {
        est->stamp_ns += t0;  // simulated time 0 is wall (monotonic) time t0
        options.localization(*est);
      }
    }
    ++k;
    now = firmware::monotonic_now_ns();
    if (now > wake + period) ++late;  // this period overran the next
    if (2 * (now - start) > period) {
      if (long_periods.size() < kMaxLongPeriods) {
        long_periods.push_back(
            {1e-9 * static_cast<double>(start), 1e-9 * static_cast<double>(now)});
      } else {
        ++long_unlisted;
      }
    }
  }
  const double wall_s = static_cast<double>(firmware::monotonic_now_ns() - t0) * 1e-9;

  ScenarioReport r;
  r.scenario = scenario.name;
  r.mode = "vcan";
  r.seed = scenario.seed;
  fill_from_simulator(sim, r);
  fill_plan_errors(r);
  r.deadline_misses = late;
  r.wall_time_s = wall_s;
  r.long_periods = std::move(long_periods);
  r.long_periods_unlisted = long_unlisted;
  r.real_time_factor = wall_s > 0.0 ? r.time_s / wall_s : 0.0;
  r.ground_truth_csv = options.ground_truth_csv;
  return r;
}

}  // namespace stride::sim
