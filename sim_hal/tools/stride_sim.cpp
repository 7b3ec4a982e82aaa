// stride-sim: runs a scenario against the simulated robot.
//
//   stride-sim scenario FILE.yaml --report OUT.json [--csv PATH | --no-csv]
//              [--controller walking|posture-hold] [--trace PREFIX | --no-trace]
//       lockstep: firmware cycle core + a controller in-process, as fast as possible. The
//       default controller is the walking controller (firmware WalkingControllerAdapter), whose
//       trajectory-following trace goes beside the report (OUT.footsteps.csv,
//       OUT.corrections.csv, OUT.path.csv; `stride-plot OUT.json` draws it) unless told otherwise.
//   stride-sim stepping-map --out MAP.png [--delta M] [--width M] [--coman] ...
//       the decision map of the COMAN stepping strategy (tools/stepping_map.cpp) as a PNG.
//   stride-sim vcan --scenario FILE.yaml --report OUT.json [--buses vcan0,vcan1] [--csv PATH]
//                   [--dds]
//       the simulated robot alone on SocketCAN interfaces, in real time; the firmware is another
//       process. SIGINT/SIGTERM end the run early; the report is still written. --dds: the
//       scenario's localization estimates go to the firmware over Fast DDS
//       (rt/stride/cmd/localization_pose; the robot config's dds: section, STRIDE_DDS_DOMAIN).
//
// The ground-truth CSV goes beside the report (OUT.ground_truth.csv) unless told otherwise.
// Exit status: 0 done (the report says how the robot fared), 2 bad usage or a bad scenario/config
// (the message names the key), 3 the controller rejected the scenario's walk command (`scenario`
// mode; the reason is printed, the report is written), 4 the physics diverged (the report is
// written, its `error` says where), 1 any other failure.
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "stepping_map.hpp"
#include "stride/comms/localization_publisher.hpp"
#include "stride/comms/participant.hpp"
#include "stride/comms/spsc_ring.hpp"
#include "stride/firmware/yaml_reader.hpp"
#include "stride/sim/lockstep_runner.hpp"
#include "stride/sim/report.hpp"
#include "stride/sim/scenario.hpp"
#include "stride/sim/vcan_runner.hpp"
#include "stride/sim/walking_controller_factory.hpp"

namespace {

constexpr int kExitWalkRejected = 3;
constexpr int kExitDiverged = 4;

std::atomic<bool> g_stop{false};

void on_signal(int) { g_stop.store(true); }

int usage(const char* why) {
  if (why) std::fprintf(stderr, "stride-sim: %s\n", why);
  std::fprintf(
      stderr,
      "usage: stride-sim scenario FILE.yaml --report OUT.json [--csv PATH | --no-csv]\n"
      "                  [--controller walking|posture-hold] [--trace PREFIX | --no-trace]\n"
      "       stride-sim vcan --scenario FILE.yaml --report OUT.json "
      "[--buses vcan0,vcan1] [--csv PATH | --no-csv] [--dds]\n"
      "exit status: 0 done, 1 failure, 2 bad usage or scenario/config, 3 walk command rejected,\n"
      "             4 physics diverged\n");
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

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage(nullptr);
  const std::string mode = argv[1];
  if (mode == "-h" || mode == "--help") {
    usage(nullptr);
    return 0;
  }
  if (mode == "stepping-map") return stepping_map_main(argc, argv);
  if (mode != "scenario" && mode != "vcan")
    return usage("the first argument must be scenario or vcan");

  std::string scenario_path, report_path, csv_path, buses, controller = "walking", trace_prefix;
  bool no_csv = false, dds = false, no_trace = false;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&](const char* what) -> const char* {
      if (i + 1 >= argc) return nullptr;
      (void)what;
      return argv[++i];
    };
    if (a == "--report") {
      const char* v = next("--report");
      if (!v) return usage("--report needs a path");
      report_path = v;
    } else if (a == "--scenario") {
      const char* v = next("--scenario");
      if (!v) return usage("--scenario needs a path");
      scenario_path = v;
    } else if (a == "--csv") {
      const char* v = next("--csv");
      if (!v) return usage("--csv needs a path");
      csv_path = v;
    } else if (a == "--controller" && mode == "scenario") {
      const char* v = next("--controller");
      if (!v || (std::string(v) != "walking" && std::string(v) != "posture-hold")) {
        return usage("--controller needs walking or posture-hold");
      }
      controller = v;
    } else if (a == "--trace" && mode == "scenario") {
      const char* v = next("--trace");
      if (!v) return usage("--trace needs a path prefix");
      trace_prefix = v;
    } else if (a == "--no-trace" && mode == "scenario") {
      no_trace = true;
    } else if (a == "--no-csv") {
      no_csv = true;
    } else if (a == "--dds" && mode == "vcan") {
      dds = true;
    } else if (a == "--buses" && mode == "vcan") {
      const char* v = next("--buses");
      if (!v) return usage("--buses needs a comma-separated list");
      buses = v;
    } else if (mode == "scenario" && scenario_path.empty() && !a.empty() && a[0] != '-') {
      scenario_path = a;
    } else {
      return usage(("unknown argument '" + a + "'").c_str());
    }
  }
  if (scenario_path.empty()) return usage("no scenario file given");
  if (report_path.empty()) return usage("--report OUT.json is required");
  if (!no_csv && csv_path.empty()) csv_path = stride::sim::ground_truth_csv_path(report_path);
  if (no_csv) csv_path.clear();
  if (!no_trace && trace_prefix.empty()) trace_prefix = stride::sim::trace_prefix_of(report_path);
  if (no_trace) trace_prefix.clear();

  try {
    const stride::sim::Scenario scenario = stride::sim::load_scenario(scenario_path);
    stride::sim::ScenarioReport report;
    if (mode == "scenario") {
      stride::sim::LockstepOptions o;
      o.ground_truth_csv = csv_path;
      o.trace_prefix = trace_prefix;
      report = stride::sim::run_lockstep(
          scenario,
          controller == "walking"
              ? stride::sim::ControllerFactory(stride::sim::make_walking_controller)
              : stride::sim::ControllerFactory(stride::sim::make_posture_hold),
          o);
    } else {
      std::signal(SIGINT, on_signal);
      std::signal(SIGTERM, on_signal);
      stride::sim::VcanOptions o;
      o.interfaces = split_commas(buses);
      o.ground_truth_csv = csv_path;
      o.stop = &g_stop;
      std::unique_ptr<stride::comms::Participant> participant;
      std::unique_ptr<stride::comms::LocalizationPublisher> localization;
      // The physics loop is the robot's hardware: it must never wait for Fast DDS, whose write()
      // allocates and can stall for milliseconds (ARCHITECTURE.md). Estimates go through a ring
      // to a publisher thread of their own; one that finds the ring full is dropped and counted.
      stride::comms::SpscRing<stride::firmware::LocalizationPoseCommand> ring(64);
      std::atomic<bool> publishing{true};
      std::thread publisher;
      if (dds) {
        // Started under chrt (tests/hil/hil_run.sh), every thread would inherit the real-time
        // priority: Fast DDS's own threads and the publisher run at normal priority instead,
        // created while this thread is at normal priority, which it then gets back.
        int policy = SCHED_OTHER;
        sched_param rt{};
        pthread_getschedparam(pthread_self(), &policy, &rt);
        const sched_param normal{};
        pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
        struct Restore {
          int policy;
          sched_param param;
          ~Restore() { pthread_setschedparam(pthread_self(), policy, &param); }
        } restore{policy, rt};
        const stride::firmware::RobotConfig robot =
            stride::firmware::load_robot_config(scenario.robot_config_path);
        participant = std::make_unique<stride::comms::Participant>(robot.dds, "stride-sim");
        localization = std::make_unique<stride::comms::LocalizationPublisher>(*participant);
        o.localization = [&ring](const stride::firmware::LocalizationPoseCommand& e) {
          ring.try_push(e);
        };
        publisher = std::thread([&] {
          for (;;) {
            bool any = false;
            while (const stride::firmware::LocalizationPoseCommand* e = ring.front()) {
              localization->publish(*e);
              ring.pop();
              any = true;
            }
            if (!any && !publishing.load()) break;
            if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(5));
          }
        });
      }
      std::fprintf(stderr, "stride-sim: vcan: running '%s' for %.3f s%s\n", scenario.name.c_str(),
                   scenario.duration_s, dds ? ", localization over Fast DDS" : "");
      struct JoinPublisher {  // also when run_vcan throws: a joinable std::thread terminates
        std::atomic<bool>& on;
        std::thread& t;
        ~JoinPublisher() {
          on.store(false);
          if (t.joinable()) t.join();
        }
      };
      {
        const JoinPublisher join{publishing, publisher};
        report = stride::sim::run_vcan(scenario, o);
      }
      if (localization) {
        if (ring.dropped() > 0) {
          std::fprintf(stderr, "stride-sim: %llu localization estimates dropped (ring full)\n",
                       static_cast<unsigned long long>(ring.dropped()));
        }
        std::fprintf(stderr, "stride-sim: %llu localization estimates published\n",
                     static_cast<unsigned long long>(localization->published()));
      }
    }
    stride::sim::write_report(report_path, report);
    std::fprintf(stderr,
                 "stride-sim: %s: %.3f s simulated in %.3f s (real-time factor %.1f), fell: %s\n",
                 scenario.name.c_str(), report.time_s, report.wall_time_s, report.real_time_factor,
                 report.fell ? "yes" : "no");
    // A run that looks finished but is not what the scenario asked for must not pass a script
    // that only checks the exit status.
    if (report.error) {
      std::fprintf(stderr, "stride-sim: %s: error: %s\n", scenario.name.c_str(),
                   report.error->c_str());
      return kExitDiverged;
    }
    if (report.walk_command_rejected) {
      std::fprintf(stderr, "stride-sim: %s: error: the controller rejected the walk command: %s\n",
                   scenario.name.c_str(), report.walk_command_rejected->c_str());
      return kExitWalkRejected;
    }
    return 0;
  } catch (const stride::firmware::ConfigError& e) {
    std::fprintf(stderr, "stride-sim: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stride-sim: %s\n", e.what());
    return 1;
  }
}
