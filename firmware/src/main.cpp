// stride: the robot's firmware executable.
//
//   stride --config robot.yaml [--script FILE] [--arm] [--controller NAME] [--report OUT.json]
//          [--black-box DIR] [--buses if0,if1,...] [--duration S] [--status-period S] [--check]
//
// Loads and validates the robot config (and the script) before anything touches a bus; a bad file
// exits 2 with a message naming the key. Then: memory locked, buses opened (SocketCAN), the
// supervisor (disarmed) around the inner controller, the real-time loop on its SCHED_FIFO thread,
// the reporter thread, and on the main thread the script feeder. It arms only when told (a script
// `arm`, --arm). SIGINT/SIGTERM, a script `shutdown` or --duration: damping until the joints are
// still, exit motor mode, the black box and the report written, exit 0. Under systemd
// (Type=notify, WatchdogSec=) it reports READY=1 once the loop runs and feeds the watchdog from the
// main thread while the real-time loop keeps cycling; nothing arms on start, so a restart after a
// crash or a missed watchdog comes back disarmed.
//
// Exit status: 0 clean shutdown (whatever faults happened: the report says), 1 a run-time failure
// (a bus that cannot be opened, ...), 2 bad usage, config or script.
#include <signal.h>
#include <time.h>

#include <atomic>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "stride/comms/command_listener.hpp"
#include "stride/comms/firmware_telemetry.hpp"
#include "stride/comms/participant.hpp"
#include "stride/comms/telemetry_bridge.hpp"
#include "stride/firmware/black_box.hpp"
#include "stride/firmware/command_buffer.hpp"
#include "stride/firmware/command_validation.hpp"
#include "stride/firmware/config.hpp"
#include "stride/firmware/cycle_core.hpp"
#include "stride/firmware/inner_controller.hpp"
#include "stride/firmware/json_text.hpp"
#include "stride/firmware/reporter.hpp"
#include "stride/firmware/rt_loop.hpp"
#include "stride/firmware/script.hpp"
#include "stride/firmware/sd_notify.hpp"
#include "stride/firmware/supervisor.hpp"
#include "stride/hal/can_robot_hal.hpp"
#include "stride/hal/socketcan_bus.hpp"

namespace {

using namespace stride;
using namespace stride::firmware;

std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);

void on_signal(int sig) { g_signal.store(sig); }

struct Options {
  std::string config;
  std::string script;
  bool arm = false;
  std::string controller;
  std::string report;
  std::string black_box_dir = "stride_blackbox";
  std::vector<std::string> buses;
  double duration_s = 0.0;
  double status_period_s = 0.0;
  bool check = false;
};

int usage(const char* why) {
  if (why) std::fprintf(stderr, "stride: %s\n", why);
  std::fprintf(
      stderr,
      "usage: stride --config robot.yaml [--script FILE] [--arm] [--controller NAME]\n"
      "              [--report OUT.json] [--black-box DIR] [--buses if0,if1,...]\n"
      "              [--duration S] [--status-period S] [--check]\n"
      "  --script FILE      timed commands (firmware/scripts/*.yaml; format in script.hpp)\n"
      "  --arm              arm at start (otherwise only a command arms)\n"
      "  --controller NAME  inner controller (default %s)\n"
      "  --report OUT.json  the run's report (faults, timing, counters) at exit\n"
      "  --black-box DIR    where the black-box CSVs go (default ./stride_blackbox)\n"
      "  --buses LIST       OS interfaces for the config's buses, one per bus, in order\n"
      "  --duration S       shut down after S seconds\n"
      "  --status-period S  a status line every S seconds\n"
      "  --check            validate config and script, print the summary, exit\n",
      inner_controller_names().front().c_str());
  return 2;
}

std::vector<std::string> split_commas(std::string_view s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t comma = s.find(',', start);
    const std::size_t end = comma == std::string_view::npos ? s.size() : comma;
    if (end > start) out.emplace_back(s.substr(start, end - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

std::optional<double> parse_seconds(const char* s) {
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (end == s || *end != '\0' || !(v >= 0.0) || v > 1e7) return std::nullopt;
  return v;
}

std::optional<int> parse_options(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    if (a == "-h" || a == "--help") {
      usage(nullptr);
      return 0;
    } else if (a == "--config") {
      const char* v = next();
      if (!v) return usage("--config needs a file");
      o.config = v;
    } else if (a == "--script") {
      const char* v = next();
      if (!v) return usage("--script needs a file");
      o.script = v;
    } else if (a == "--arm") {
      o.arm = true;
    } else if (a == "--controller") {
      const char* v = next();
      if (!v) return usage("--controller needs a name");
      o.controller = v;
    } else if (a == "--report") {
      const char* v = next();
      if (!v) return usage("--report needs a path");
      o.report = v;
    } else if (a == "--black-box") {
      const char* v = next();
      if (!v) return usage("--black-box needs a directory");
      o.black_box_dir = v;
    } else if (a == "--buses") {
      const char* v = next();
      if (!v) return usage("--buses needs a comma-separated list");
      o.buses = split_commas(v);
    } else if (a == "--duration" || a == "--status-period") {
      const char* v = next();
      const std::optional<double> s = v ? parse_seconds(v) : std::nullopt;
      if (!s) return usage((a + " needs a number of seconds >= 0").c_str());
      (a == "--duration" ? o.duration_s : o.status_period_s) = *s;
    } else if (a == "--check") {
      o.check = true;
    } else {
      return usage(("unknown argument '" + a + "'").c_str());
    }
  }
  if (o.config.empty()) return usage("--config robot.yaml is required");
  if (o.controller.empty()) o.controller = inner_controller_names().front();
  return std::nullopt;
}

std::int64_t realtime_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void timing_json(JsonText& j, const char* key, const TimingStats& s) {
  j.begin_object(key);
  j.value("count", s.count);
  j.value("mean", s.mean_ns * 1e-3);
  j.value("p50", static_cast<double>(s.p50_ns) * 1e-3);
  j.value("p99", static_cast<double>(s.p99_ns) * 1e-3);
  j.value("max", static_cast<double>(s.max_ns) * 1e-3);
  j.end_object();
}

struct RunContext {
  const Options* options = nullptr;
  const RobotConfig* config = nullptr;
  const InnerController* inner = nullptr;
  const Supervisor* supervisor = nullptr;
  const CycleCore* core = nullptr;
  const hal::CanRobotHal* hal = nullptr;
  const CommandBuffer* commands = nullptr;
  const RtLoop* loop = nullptr;
  const Reporter* reporter = nullptr;
  const comms::TelemetryBridge* telemetry = nullptr;  // null: no Fast DDS
  const comms::CommandListener* listener = nullptr;
  RealtimeReport realtime;
  std::string exit_reason;
  std::int64_t mono_to_real_ns = 0;  // CLOCK_REALTIME - CLOCK_MONOTONIC at start
};

void finding_json(JsonText& j, const Finding& f, const RunContext& c, double origin_s) {
  const RobotConfig& cfg = *c.config;
  j.begin_object();
  j.value("t_s", 1e-9 * static_cast<double>(f.t_ns) - origin_s);
  j.value("t_realtime_s", 1e-9 * static_cast<double>(f.t_ns + c.mono_to_real_ns));
  j.value("kind", to_string(f.issue));
  if (f.joint >= 0 && static_cast<std::size_t>(f.joint) < cfg.joints.size()) {
    j.value("joint", cfg.joints[static_cast<std::size_t>(f.joint)].name);
  } else {
    j.null("joint");
  }
  const bool bus_issue = f.issue == Issue::kBusError || f.issue == Issue::kTxDropped;
  if (bus_issue && f.device >= 0 && static_cast<std::size_t>(f.device) < cfg.buses.size()) {
    j.value("bus", cfg.buses[static_cast<std::size_t>(f.device)].name);
  } else {
    j.null("bus");
  }
  j.value("value", f.value);
  j.value("limit", f.limit);
  j.value("detail", describe(f, cfg));
  j.end_object();
}

std::string run_report(const RunContext& c) {
  const RobotConfig& cfg = *c.config;
  const RtLoopStats ls = c.loop->stats();
  const double origin_s = 1e-9 * static_cast<double>(ls.first_wake_ns);
  const CycleTiming& timing = c.core->timing();
  JsonText j;
  j.begin_object();
  j.value("program", "stride");
  j.value("config", cfg.source.string());
  j.value("robot", cfg.robot);
  j.value("controller", c.inner->name);
  j.value("loop_rate_hz", cfg.loop_rate_hz);
  j.value("exit_reason", c.exit_reason);
  j.value("final_state", to_string(c.supervisor->state()));
  j.value("start_monotonic_ns", ls.first_wake_ns);
  j.value("start_realtime_s", 1e-9 * static_cast<double>(ls.first_wake_ns + c.mono_to_real_ns));
  const double span_s = 1e-9 * static_cast<double>(ls.last_wake_ns - ls.first_wake_ns);
  j.value("run_time_s", span_s);

  j.begin_object("realtime");
  j.value("memory_locked", c.realtime.memory_locked);
  j.value("sched_fifo", c.realtime.sched_fifo);
  j.value("priority", c.realtime.priority);
  j.value("pinned", c.realtime.pinned);
  j.value("cpu", c.realtime.cpu);
  j.begin_array("warnings");
  for (const std::string& w : c.realtime.warnings) j.value("", w);
  j.end_array();
  j.end_object();

  j.begin_object("timing");
  j.value("cycles", ls.cycles);
  j.value("period_us", 1e-3 * static_cast<double>(cfg.period_ns()));
  j.value("measured_rate_hz", span_s > 0.0 ? static_cast<double>(ls.cycles - 1) / span_s : 0.0);
  j.value("deadline_misses", timing.deadline_misses());
  j.value("max_consecutive_misses", static_cast<std::uint64_t>(timing.max_consecutive_misses()));
  if (timing.deadline_misses() > 0) {
    j.value("first_miss_cycle", timing.first_miss_cycle());
    j.value("last_miss_cycle", timing.last_miss_cycle());
  }
  // The first misses one by one, their times on CLOCK_MONOTONIC (what a rig's latency monitor
  // stamps with): the HIL verdict lays them beside the platform's own stalls.
  j.begin_array("misses");
  for (std::size_t k = 0; k < timing.logged_misses(); ++k) {
    const DeadlineMiss& m = timing.logged_miss(k);
    j.begin_object();
    j.value("cycle", m.cycle);
    j.value("scheduled_monotonic_s", 1e-9 * static_cast<double>(m.scheduled_ns));
    j.value("wake_latency_us", 1e-3 * static_cast<double>(m.wake_latency_ns));
    j.value("compute_us", 1e-3 * static_cast<double>(m.compute_ns));
    j.end_object();
  }
  j.end_array();
  j.value("skipped_periods", ls.skipped_periods);
  timing_json(j, "wake_latency_us", timing.wake_latency_stats());
  timing_json(j, "compute_us", timing.compute_stats());
  j.end_object();

  const SupervisorCounters& sc = c.supervisor->counters();
  j.begin_object("supervisor");
  j.value("arm_requests", sc.arm_requests);
  j.value("arms_refused", sc.arms_refused);
  j.value("arms_completed", sc.arms_completed);
  j.value("gantry_releases", sc.gantry_releases);
  if (sc.gantry_release_ns >= 0) {
    j.value("gantry_release_realtime_s",
            1e-9 * static_cast<double>(sc.gantry_release_ns + c.mono_to_real_ns));
  }
  j.value("faults", sc.faults);
  j.value("commands_forwarded", sc.commands_forwarded);
  j.value("commands_rejected", sc.commands_rejected);
  j.value("watchdog_stops", sc.watchdog_stops);
  j.value("setpoints_clamped", sc.setpoints_clamped);
  j.value("drive_gaps", sc.drive_gaps);
  j.value("supported_damping_cycles", sc.supported_damping_cycles);
  j.end_object();

  j.begin_array("faults");
  for (const Finding& f : c.supervisor->fault_history()) finding_json(j, f, c, origin_s);
  j.end_array();
  // Each let-down of a standing robot: lowered or dropped (the pelvis's descent estimated from the
  // IMU, past lowered_descent_max_mps), and whether it tipped over (tilt past tilt_max_rad).
  auto when = [&](const char* key, bool happened, std::int64_t t_ns) {
    if (happened) {
      j.value(key, 1e-9 * static_cast<double>(t_ns) - origin_s);
    } else {
      j.null(key);
    }
  };
  j.begin_array("lowerings");
  for (const LoweringRecord& lr : c.supervisor->lowerings()) {
    j.begin_object();
    j.value("t_s", 1e-9 * static_cast<double>(lr.start_ns) - origin_s);
    j.value("state", to_string(lr.state));
    j.value("cause", to_string(lr.cause));
    j.value("imu_cycles", lr.imu_cycles);
    j.value("imu_lost", lr.imu_lost);
    j.value("max_descent_mps", lr.max_descent_mps);
    j.value("dropped", lr.dropped);
    when("dropped_t_s", lr.dropped, lr.dropped_ns);
    j.value("max_tilt_rad", lr.max_tilt_rad);
    j.value("tipped_over", lr.tipped_over);
    when("tipped_t_s", lr.tipped_over, lr.tipped_ns);
    j.value("peak_accel_mps2", lr.peak_accel_mps2);
    j.end_object();
  }
  j.end_array();
  j.begin_array("arm_refusals");
  for (const Finding& f : c.supervisor->arm_refusals()) finding_json(j, f, c, origin_s);
  j.end_array();
  j.begin_array("states");
  for (const StateChange& s : c.supervisor->state_history()) {
    j.begin_object();
    j.value("t_s", 1e-9 * static_cast<double>(s.t_ns) - origin_s);
    j.value("t_realtime_s", 1e-9 * static_cast<double>(s.t_ns + c.mono_to_real_ns));
    j.value("from", to_string(s.from));
    j.value("to", to_string(s.to));
    j.end_object();
  }
  j.end_array();

  j.begin_object("commands");
  j.begin_object("buffer_accepted");
  for (std::size_t k = 0; k < kNumCommandKinds; ++k) {
    j.value(to_string(static_cast<CommandKind>(k)),
            c.commands->accepted(static_cast<CommandKind>(k)));
  }
  j.end_object();
  j.begin_array("log");
  for (const CommandLogEntry& e : c.reporter->command_log()) {
    j.begin_object();
    j.value("t_s", e.t_s);
    j.value("command", e.command);
    j.value("accepted", e.accepted);
    j.value("note", e.note);
    j.end_object();
  }
  j.end_array();
  j.end_object();

  ControllerReport cr;
  c.supervisor->fill_report(cr);
  j.begin_object("controller_report");
  j.optional("steps_taken", cr.steps_taken);
  j.optional("dcm_error_rms_m", cr.dcm_error_rms_m);
  j.optional("fsm_transitions", cr.fsm_transitions);
  j.optional("faults", cr.faults);
  if (cr.planned_final_base) {
    j.begin_object("planned_final_base");
    j.value("x", cr.planned_final_base->x_m);
    j.value("y", cr.planned_final_base->y_m);
    j.value("yaw", cr.planned_final_base->yaw_rad);
    j.end_object();
  } else {
    j.null("planned_final_base");
  }
  j.end_object();

  const hal::RobotState& st = c.core->state();
  j.begin_array("joints");
  for (std::size_t i = 0; i < cfg.joints.size(); ++i) {
    const hal::JointTxStats& tx = c.hal->tx_stats(i);
    j.begin_object();
    j.value("name", cfg.joints[i].name);
    j.value("drive_id", static_cast<std::uint64_t>(cfg.joints[i].drive_id));
    j.value("bus", cfg.buses[cfg.joints[i].bus].name);
    j.value("rejected_frames", st.joints[i].rejected_frames);
    j.value("tx_sent", tx.sent);
    j.value("tx_clamped", tx.clamped);
    j.value("tx_refused_non_finite", tx.refused_non_finite);
    j.value("last_q_rad", st.joints[i].q_rad);
    j.end_object();
  }
  j.end_array();
  j.begin_array("buses");
  for (std::size_t b = 0; b < cfg.buses.size(); ++b) {
    const hal::BusStatus& bs = st.buses[b];
    j.begin_object();
    j.value("name", cfg.buses[b].name);
    j.value("interface", cfg.buses[b].interface);
    j.value("state", hal::to_string(bs.state));
    j.value("tx_frames", bs.counters.tx_frames);
    j.value("tx_dropped", bs.counters.tx_dropped);
    j.value("tx_dropped_nobufs", bs.counters.tx_dropped_nobufs);
    j.value("tx_dropped_netdown", bs.counters.tx_dropped_netdown);
    j.value("rx_frames", bs.counters.rx_frames);
    j.value("rx_dropped_overflow", bs.counters.rx_dropped_overflow);
    j.value("rx_dropped_in_motor_mode", c.supervisor->rx_dropped_in_motor_mode(b));
    j.value("rx_error_frames", bs.counters.rx_error_frames);
    j.value("unknown_id_frames", bs.unknown_id_frames);
    j.value("bus_off", bs.counters.bus_off);
    j.value("error_passive", bs.counters.error_passive);
    j.end_object();
  }
  j.end_array();
  j.begin_object("sensors");
  j.value("imu_rejected_frames", st.imu.rejected_frames);
  j.begin_array("ft_rejected_frames");
  for (std::size_t i = 0; i < st.num_ft; ++i) j.value("", st.ft[i].rejected_frames);
  j.end_array();
  j.end_object();

  // What went out over Fast DDS and what came in: a snapshot the ring refused, a write that
  // failed, a command rejected, each counted (null without DDS).
  if (c.telemetry != nullptr) {
    const comms::BridgeStats bs = c.telemetry->stats();
    j.begin_object("dds");
    j.value("snapshots_pushed", bs.pushed);
    j.value("snapshots_dropped", bs.dropped);
    j.value("snapshots_published", bs.processed);
    j.value("ring_capacity", static_cast<std::uint64_t>(bs.capacity));
    j.value("ring_high_water", bs.high_water);
    j.value("publish_latency_mean_s", 1e-9 * static_cast<double>(bs.latency_mean_ns));
    j.value("publish_latency_max_s", 1e-9 * static_cast<double>(bs.latency_max_ns));
    j.begin_array("topics");
    for (const comms::TopicStats& t : bs.topics) {
      j.begin_object();
      j.value("topic", t.topic);
      j.value("rate_hz", t.rate_hz);
      j.value("published", t.published);
      j.value("write_failures", t.write_failures);
      j.end_object();
    }
    j.end_array();
    if (c.listener != nullptr) {
      const comms::ListenerStats ls = c.listener->stats();
      j.value("commands_received", ls.total_received);
      j.value("commands_rejected", ls.total_rejected);
    }
    j.end_object();
  } else {
    j.null("dds");
  }

  j.begin_array("black_box_files");
  for (const std::string& f : c.reporter->dump_files()) j.value("", f);
  j.end_array();
  j.end_object();
  return j.str() + "\n";
}

std::string status_line(const Supervisor& sup, const CycleCore& core, const RtLoop& loop) {
  const TimingStats ct = core.timing().compute_stats();
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "status: %s, %" PRIu64 " cycles, %" PRIu64 " deadline misses, %" PRIu64
                " skipped, compute p99 %.0f us, %" PRIu64 " faults",
                to_string(sup.state()), loop.stats().cycles, core.timing().deadline_misses(),
                loop.stats().skipped_periods, static_cast<double>(ct.p99_ns) * 1e-3,
                sup.fault_count());
  return buf;
}

int run(const Options& o) {
  // ---- Everything that can be wrong with the inputs, before any bus is touched.
  RobotConfig config;
  try {
    config = load_robot_config(o.config);
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "stride: %s\n", e.what());
    return 2;
  }
  if (!o.buses.empty()) {
    if (o.buses.size() != config.buses.size()) {
      std::fprintf(stderr, "stride: --buses names %zu interfaces, the config has %zu buses\n",
                   o.buses.size(), config.buses.size());
      return 2;
    }
    for (std::size_t b = 0; b < o.buses.size(); ++b) {
      // The checks the config's own interfaces pass (config.cpp parse_bus).
      const std::string& name = o.buses[b];
      if (!valid_interface_name(name)) {
        std::fprintf(stderr,
                     "stride: --buses: '%s' is not an interface name of 1 to 15 characters\n",
                     name.c_str());
        return 2;
      }
      for (std::size_t k = 0; k < b; ++k) {
        if (o.buses[k] == name) {
          std::fprintf(stderr, "stride: --buses: '%s' is named twice: one interface per bus\n",
                       name.c_str());
          return 2;
        }
      }
      config.buses[b].interface = name;
    }
  }
  Script script;
  if (!o.script.empty()) {
    try {
      const CommandLimits limits = command_limits(config);
      script = load_script(o.script, &limits);
    } catch (const ConfigError& e) {
      std::fprintf(stderr, "stride: %s\n", e.what());
      return 2;
    }
  }
  InnerController inner;
  try {
    inner = make_inner_controller(o.controller, config);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stride: %s\n", e.what());
    return 2;
  }
  CommandBuffer commands;
  std::unique_ptr<Supervisor> supervisor;
  try {
    supervisor =
        std::make_unique<Supervisor>(config, *inner.controller, inner.sink, inner.hooks, commands);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "stride: %s: %s\n", o.config.c_str(), e.what());
    return 2;
  }
  std::printf("stride: %s", summary(config).c_str());
  std::printf("stride: controller %s%s%s; script %s (%zu commands)\n", inner.name.c_str(),
              inner.sink ? ", takes walking commands" : "", inner.hooks ? ", reports falls" : "",
              o.script.empty() ? "none" : o.script.c_str(), script.entries.size());
  if (o.check) return 0;

  // ---- Buses, HAL, cycle.
  std::vector<std::unique_ptr<hal::SocketCanBus>> sockets;
  std::vector<hal::CanBus*> buses;
  for (const BusConfig& b : config.buses) {
    hal::SocketCanOptions so;
    so.interface = b.interface;
    // No receive filter: frames nobody claims are counted (unknown_id_frames) rather than hidden
    // by the kernel, and the HAL bounds how many it drains per cycle.
    std::string error;
    auto bus = hal::SocketCanBus::try_open(so, &error);
    if (!bus) {
      std::fprintf(stderr, "stride: bus %s: %s\n", b.name.c_str(), error.c_str());
      return 1;
    }
    buses.push_back(bus.get());
    sockets.push_back(std::move(bus));
  }
  hal::CanRobotHal hal(to_can_robot_config(config), buses);
  CycleCoreOptions co;
  co.period_ns = config.period_ns();
  co.time_source = TimeSource::kMonotonic;
  CycleCore core(hal, *supervisor, co);
  supervisor->attach_timing(&core.timing());
  BlackBox black_box(config.supervisor.black_box_s, config.period_ns());
  std::atomic<bool> stop{false};
  RtLoop loop(core, *supervisor, &black_box, config.period_ns(), stop);

  // Telemetry out and commands in over Fast DDS (the config's dds: section; loopback only unless
  // it names other interfaces). The real-time thread only pushes into the bridge's ring.
  std::unique_ptr<comms::Participant> dds;
  std::unique_ptr<comms::TelemetryBridge> telemetry;
  std::unique_ptr<comms::CommandListener> listener;
  std::unique_ptr<comms::FirmwareTelemetry> telemetry_feed;
  try {
    if (config.dds.enabled) {
      dds = std::make_unique<comms::Participant>(config.dds, "stride");
      comms::TelemetryBridgeOptions bo = comms::bridge_options(config);
      bo.describe_fault = [&config](const comms::FaultSnapshot& f) {
        return comms::describe_fault(f, config);
      };
      telemetry = std::make_unique<comms::TelemetryBridge>(*dds, config.dds, bo);
      comms::CommandListenerOptions lo;
      lo.standing_feet = [t = telemetry.get()] { return t->standing_feet(); };
      listener =
          std::make_unique<comms::CommandListener>(*dds, commands, command_limits(config), lo);
      telemetry_feed =
          std::make_unique<comms::FirmwareTelemetry>(*telemetry, core, *supervisor, inner.walking);
      loop.set_observer(telemetry_feed.get());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stride: dds: %s\n", e.what());
    return 1;
  }

  RunContext ctx;
  ctx.options = &o;
  ctx.config = &config;
  ctx.inner = &inner;
  ctx.supervisor = supervisor.get();
  ctx.core = &core;
  ctx.hal = &hal;
  ctx.commands = &commands;
  ctx.loop = &loop;
  {
    const std::int64_t m0 = monotonic_now_ns();
    const std::int64_t r = realtime_now_ns();
    const std::int64_t m1 = monotonic_now_ns();
    ctx.mono_to_real_ns = r - (m0 + (m1 - m0) / 2);
  }

  ReporterOptions ro;
  ro.black_box_dir = o.black_box_dir;
  ro.status_period_s = o.status_period_s;
  ro.origin_ns = [&loop] { return loop.start_ns(); };
  ro.status = [&] { return status_line(*supervisor, core, loop); };
  Reporter reporter(*supervisor, config, &black_box, ro);
  ctx.reporter = &reporter;
  ctx.telemetry = telemetry.get();
  ctx.listener = listener.get();

  // Everything is allocated: lock it in memory before the loop starts.
  lock_memory(ctx.realtime);

  // Signals go to this thread only: the others start with them blocked.
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sigset_t block;
  sigemptyset(&block);
  sigaddset(&block, SIGINT);
  sigaddset(&block, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &block, nullptr);

  if (o.arm) {
    const char* reason = nullptr;
    commands.submit(monotonic_now_ns(), Command{ArmCommand{}}, &reason);
  }
  reporter.start();
  if (telemetry) telemetry->start();
  if (listener) listener->start();
  std::unique_ptr<RtThread> rt;
  try {
    rt = std::make_unique<RtThread>(config.realtime.priority, config.realtime.cpu,
                                    [&loop] { loop.run(); });
  } catch (const std::exception& e) {
    pthread_sigmask(SIG_UNBLOCK, &block, nullptr);
    reporter.stop();
    std::fprintf(stderr, "stride: %s\n", e.what());
    return 1;
  }
  pthread_sigmask(SIG_UNBLOCK, &block, nullptr);
  for (const std::string& w : rt->report().warnings) ctx.realtime.warnings.push_back(w);
  ctx.realtime.sched_fifo = rt->report().sched_fifo;
  ctx.realtime.priority = rt->report().priority;
  ctx.realtime.pinned = rt->report().pinned;
  ctx.realtime.cpu = rt->report().cpu;
  for (const std::string& w : ctx.realtime.warnings) reporter.log("warning: " + w);
  reporter.log("running at " + std::to_string(config.loop_rate_hz) + " Hz, disarmed" +
               (o.arm ? " (--arm: arming)" : ""));

  // ---- The main thread: script feeder and stop conditions.
  while (loop.start_ns() == 0) sleep_until_ns(monotonic_now_ns() + 1'000'000);
  const std::int64_t origin = loop.start_ns();
  const std::vector<ScriptEvent> timeline = expand(script);
  std::size_t next = 0;
  // Fed only while the cycle count advances: a stalled real-time loop stops the feeding and
  // systemd restarts the process, which is all that can still be done for it from here.
  const SystemdNotifier systemd;
  systemd.notify("READY=1\nSTATUS=running at " + std::to_string(config.loop_rate_hz) + " Hz");
  const std::int64_t watchdog_ns = systemd.watchdog_interval_ns();
  std::int64_t next_watchdog_ns = origin;
  std::uint64_t watchdog_cycles = 0;
  bool stopping_sent = false;
  while (!supervisor->finished()) {
    const std::int64_t now = monotonic_now_ns();
    if (watchdog_ns > 0 && now >= next_watchdog_ns) {
      const std::uint64_t cycles = loop.stats().cycles;
      if (cycles != watchdog_cycles) systemd.notify("WATCHDOG=1");
      watchdog_cycles = cycles;
      next_watchdog_ns = now + watchdog_ns;
    }
    const double t = 1e-9 * static_cast<double>(now - origin);
    if (!stop.load()) {
      if (const int sig = g_signal.load()) {
        ctx.exit_reason = sig == SIGINT ? "SIGINT" : "SIGTERM";
        stop.store(true);
      } else if (o.duration_s > 0.0 && t >= o.duration_s) {
        ctx.exit_reason = "duration";
        stop.store(true);
      }
    }
    while (!stop.load() && next < timeline.size() && timeline[next].t_s <= t) {
      const ScriptEntry& e = script.entries[timeline[next].index];
      ++next;
      if (e.shutdown) {
        ctx.exit_reason = "script shutdown";
        reporter.log("script: shutdown");
        stop.store(true);
        break;
      }
      Command c = e.command;
      if (auto* l = std::get_if<LocalizationPoseCommand>(&c)) l->stamp_ns = now;
      const char* reason = nullptr;
      if (!commands.submit(now, c, &reason)) {
        reporter.log("script: " + e.path + " " + e.name + " refused: " + reason);
      }
    }
    // Shutdown damping can take seconds: systemd should show it as stopping, not running.
    if (stop.load() && !stopping_sent) {
      systemd.notify("STOPPING=1");
      stopping_sent = true;
    }
    // Next script command, or 20 ms for the stop conditions (signal, --duration).
    std::int64_t wake = now + 20'000'000;
    if (next < timeline.size()) {
      const auto due = origin + static_cast<std::int64_t>(std::llround(timeline[next].t_s * 1e9));
      if (due < wake) wake = due;
    }
    if (watchdog_ns > 0 && next_watchdog_ns < wake) wake = next_watchdog_ns;
    sleep_until_ns(wake);
  }
  rt->join();
  if (listener) listener->stop();
  if (telemetry) telemetry->stop();  // publishes what the last cycles pushed
  if (ctx.exit_reason.empty()) ctx.exit_reason = "finished";
  reporter.stop();
  reporter.dump("exit");

  std::printf("stride: exit (%s), final state %s, %" PRIu64 " faults\n", ctx.exit_reason.c_str(),
              to_string(supervisor->state()), supervisor->counters().faults);
  for (const Finding& f : supervisor->fault_history()) {
    std::printf("  fault at %.3f s: %s: %s\n", 1e-9 * static_cast<double>(f.t_ns - origin),
                to_string(f.issue), describe(f, config).c_str());
  }
  for (const LoweringRecord& lr : supervisor->lowerings()) {
    if (lr.imu_cycles == 0) continue;
    std::printf(
        "  %s from %.3f s: %s, pelvis descent up to %.2f m/s (IMU), tilt up to %.2f rad%s, "
        "peak acceleration %.0f m/s^2\n",
        to_string(lr.state), 1e-9 * static_cast<double>(lr.start_ns - origin),
        lr.dropped ? "DROPPED" : (lr.imu_lost ? "IMU lost" : "lowered"), lr.max_descent_mps,
        lr.max_tilt_rad, lr.tipped_over ? " (tipped over)" : "", lr.peak_accel_mps2);
  }
  const RtLoopStats ls = loop.stats();
  const double span_s = 1e-9 * static_cast<double>(ls.last_wake_ns - ls.first_wake_ns);
  std::printf("stride: cycle timing (%" PRIu64 " cycles, %.1f Hz measured, %" PRIu64
              " skipped periods)\n%s",
              ls.cycles, span_s > 0.0 ? static_cast<double>(ls.cycles - 1) / span_s : 0.0,
              ls.skipped_periods, core.timing().summary().c_str());
  if (!o.report.empty()) {
    std::ofstream out(o.report);
    out << run_report(ctx);
    if (!out) {
      std::fprintf(stderr, "stride: cannot write the report %s\n", o.report.c_str());
      return 1;
    }
    std::printf("stride: report %s\n", o.report.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  Options o;
  if (const std::optional<int> rc = parse_options(argc, argv, o)) return *rc;
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stride: %s\n", e.what());
    return 1;
  }
}
