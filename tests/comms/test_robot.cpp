// comms_test_robot: a stand-in robot for the two-process tests. A "real-time" thread runs an
// absolute 500 Hz schedule and pushes a synthetic snapshot each cycle (a CoM moving on a known
// curve, a footstep queue that changes every 100 cycles, a supervisor fault at cycle 100); the
// commands that come in over DDS go through the CommandListener into the firmware's
// CommandBuffer, which the "real-time" thread polls like the supervisor does, printing each one:
//   command <kind> [fields]
// Exits after --duration S, SIGTERM, or once --stop-file PATH exists, printing the bridge's
// counters:
//   stats pushed=N dropped=N processed=N
//
//   comms_test_robot --domain N [--duration S] [--rate HZ] [--history S] [--stop-file PATH]
//                    [--ack-timeout S] [--no-shm]
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "stride/comms/command_listener.hpp"
#include "stride/comms/participant.hpp"
#include "stride/comms/telemetry_bridge.hpp"
#include "stride/firmware/command_buffer.hpp"
#include "stride/firmware/cycle_core.hpp"

namespace {

using namespace stride;

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

void print_command(const firmware::Command& c) {
  if (const auto* v = std::get_if<firmware::WalkVelocityCommand>(&c)) {
    std::printf("command walk_velocity %.3f %.3f %.3f %.3f\n", v->vx_mps, v->vy_mps, v->wz_radps,
                v->duration_s);
  } else if (const auto* g = std::get_if<firmware::GoalCommand>(&c)) {
    std::printf("command goal %.3f %.3f %.3f\n", g->world_goal.x_m, g->world_goal.y_m,
                g->world_goal.yaw_rad);
  } else if (const auto* p = std::get_if<firmware::FootstepPlanCommand>(&c)) {
    std::printf("command footsteps %zu\n", p->num_steps);
  } else if (const auto* l = std::get_if<firmware::LocalizationPoseCommand>(&c)) {
    std::printf("command localization %.3f %.3f %.3f\n", l->world_frame_pose.x_m,
                l->world_frame_pose.y_m, l->world_frame_pose.yaw_rad);
  } else {
    std::printf("command %s\n", firmware::to_string(firmware::kind_of(c)));
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  long domain = -1;
  double duration_s = 5.0, rate_hz = 500.0, history_s = 2.0, ack_timeout_s = 2.0;
  std::string stop_file;
  bool no_shm = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--no-shm") {
      no_shm = true;
      continue;
    }
    if (i + 1 >= argc) break;
    const char* v = argv[++i];
    if (a == "--domain") domain = std::strtol(v, nullptr, 10);
    if (a == "--duration") duration_s = std::strtod(v, nullptr);
    if (a == "--rate") rate_hz = std::strtod(v, nullptr);
    if (a == "--stop-file") stop_file = v;
    if (a == "--history") history_s = std::strtod(v, nullptr);
    if (a == "--ack-timeout") ack_timeout_s = std::strtod(v, nullptr);
  }
  if (domain < 0) {
    std::fprintf(stderr, "usage: comms_test_robot --domain N [--duration S] [--rate HZ]\n");
    return 2;
  }
  signal(SIGTERM, on_signal);
  signal(SIGINT, on_signal);

  firmware::DdsConfig config = firmware::default_dds_config(rate_hz);
  config.domain_id = static_cast<std::uint32_t>(domain);
  config.history_s = history_s;
  config.shared_memory = !no_shm;
  comms::Participant participant(config, "comms_test_robot");
  comms::TelemetryBridgeOptions bo;
  bo.robot = "test_robot";
  bo.loop_rate_hz = rate_hz;
  bo.joint_names = {"j0", "j1", "j2"};
  bo.ack_timeout = std::chrono::milliseconds(static_cast<long>(ack_timeout_s * 1000));
  comms::TelemetryBridge bridge(participant, config, bo);
  firmware::CommandBuffer buffer;
  firmware::CommandLimits limits;
  limits.max_age_s = 2.0;  // generous: user-mode Linux schedules coarsely
  comms::CommandListenerOptions lo;
  lo.standing_feet = [&bridge] { return bridge.standing_feet(); };
  comms::CommandListener listener(participant, buffer, limits, lo);
  bridge.start();
  listener.start();

  const std::int64_t period = static_cast<std::int64_t>(std::llround(1e9 / rate_hz));
  const std::int64_t t0 = firmware::monotonic_now_ns();
  const auto cycles = static_cast<std::uint64_t>(duration_s * rate_hz);
  comms::TelemetrySnapshot s;
  firmware::CommandBatch batch;
  std::thread rt([&] {
    std::int64_t wake = t0;
    for (std::uint64_t k = 0; k < cycles && !g_stop.load(); ++k) {
      // Not real-time code: a file check ten times a second is fine for a test stand-in.
      if (!stop_file.empty() && k % static_cast<std::uint64_t>(rate_hz / 10 + 1) == 0 &&
          access(stop_file.c_str(), F_OK) == 0) {
        break;
      }
      wake += period;
      firmware::sleep_until_ns(wake);
      const double t = 1e-9 * static_cast<double>(wake - t0);
      s.stamp_ns = wake;
      s.cycle = k;
      s.num_joints = 3;
      for (std::size_t j = 0; j < 3; ++j) s.joints[j].position_rad = std::sin(t + j);
      s.has_imu = true;
      s.has_timing = true;
      s.timing.period_ns = period;
      s.timing.compute_ns = 50'000;
      s.has_estimator = true;
      s.estimator.valid = true;
      s.estimator.com_m = {0.1 * t, 0.02 * std::sin(3.0 * t), 0.5};
      s.estimator.feet[0].sole_position_m = {0.0, 0.1, 0.0};
      s.estimator.feet[1].sole_position_m = {0.0, -0.1, 0.0};
      s.has_controller = true;
      s.controller.state = 0;
      s.controller.steps_taken = k / 100;
      s.controller.queue_revision = k / 100;
      s.controller.num_steps = 2;
      s.has_supervisor = true;
      s.supervisor.state = 4;
      s.supervisor.num_faults = k == 100 ? 1 : 0;
      s.supervisor.faults[0].issue = 3;
      bridge.push(s);
      buffer.poll(batch);
      for (std::size_t i = 0; i < batch.size; ++i) print_command(batch.items[i]->command);
    }
  });
  rt.join();
  listener.stop();
  bridge.stop();
  const comms::BridgeStats st = bridge.stats();
  std::printf("stats pushed=%" PRIu64 " dropped=%" PRIu64 " processed=%" PRIu64 "\n", st.pushed,
              st.dropped, st.processed);
  return 0;
}
