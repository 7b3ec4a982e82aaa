// A lockstep walk (the walking controller through the firmware's cycle core and CAN HAL, the
// MuJoCo simulator) hosting the telemetry bridge, and a separate process (stride-record)
// subscribing to it. The recording is then checked against the run:
//   - rates: every full-rate topic has one sample per control cycle, the decimated ones every Nth;
//   - nothing missing: no sequence gap on any topic, as many samples as the bridge published;
//   - contents: the walking state machine's transitions in an order the state machine allows,
//     as many single supports as steps, every transition seen (the counter agrees); the CoM
//     telemetry against the simulator's ground truth within tolerance; the planned footsteps.
// Then stride-plot draws the recording with the ground truth beside it (the README's picture).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "csv_rows.hpp"
#include "stride/comms/participant.hpp"
#include "stride/comms/snapshot_fill.hpp"
#include "stride/comms/telemetry_bridge.hpp"
#include "stride/firmware/config.hpp"
#include "stride/firmware/walking_controller_adapter.hpp"
#include "stride/sim/lockstep_runner.hpp"
#include "stride/sim/scenario.hpp"
#include "stride/sim/walking_controller_factory.hpp"

namespace stride::comms {
namespace {

namespace fs = std::filesystem;

using Row = test::CsvRow;

std::vector<Row> read_csv(const fs::path& path) { return test::read_csv(path.string()); }

double d(const Row& r, const char* key) { return std::stod(r.at(key)); }

pid_t spawn(const std::string& cmd, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", ("exec " + cmd + " >" + log.string() + " 2>&1").c_str(), nullptr);
    _exit(127);
  }
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// The transitions the walking state machine may make (control/walking_fsm.hpp).
const std::set<std::pair<int, int>>& allowed_transitions() {
  enum { kStanding, kDouble, kToeOff, kSingle, kHeel, kStopping, kFault };
  static const std::set<std::pair<int, int>> a = {
      {kStanding, kDouble}, {kDouble, kSingle},   {kDouble, kToeOff},     {kToeOff, kSingle},
      {kDouble, kStopping}, {kToeOff, kStopping}, {kStopping, kStanding}, {kSingle, kHeel},
      {kSingle, kDouble},   {kHeel, kDouble},     {kStanding, kFault},    {kDouble, kFault},
      {kToeOff, kFault},    {kSingle, kFault},    {kHeel, kFault},        {kStopping, kFault},
      {kFault, kStanding}};
  return a;
}

TEST(LockstepTelemetry, ASeparateProcessRecordsAWalkCompletelyAndCorrectly) {
  const std::uint32_t domain = test_domain_id();
  // STRIDE_COMMS_KEEP=DIR: record into DIR and keep it (the recording and walk.png).
  const char* keep = std::getenv("STRIDE_COMMS_KEEP");
  const fs::path dir =
      keep ? fs::path(keep)
           : fs::temp_directory_path() / ("stride_lockstep_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path rec = dir / "recording";

  const sim::Scenario scenario = sim::load_scenario(STRIDE_COMMS_SCENARIO);
  const firmware::RobotConfig robot = firmware::load_robot_config(scenario.robot_config_path);
  sim::ControllerBundle bundle = sim::make_walking_controller(robot, scenario);
  auto* adapter = dynamic_cast<firmware::WalkingControllerAdapter*>(bundle.controller.get());
  ASSERT_NE(adapter, nullptr);
  sim::LockstepOptions lo;
  lo.ground_truth_csv = (rec / "ground_truth.csv").string();
  fs::create_directories(rec);
  auto runner =
      std::make_unique<sim::LockstepRunner>(scenario, robot, *bundle.controller, bundle.sink, lo);

  firmware::DdsConfig dds = robot.dds;
  dds.domain_id = domain;
  Participant participant(dds, "lockstep_robot");
  TelemetryBridge bridge(participant, dds, bridge_options(robot));
  bridge.start();

  const pid_t recorder =
      spawn(std::string(STRIDE_COMMS_BIN_DIR) + "/stride-record --domain " +
                std::to_string(domain) + " --out " + rec.string() + " --fail-on-gap",
            dir / "record.log");
  // The recorder hears everything from the first cycle on: lockstep runs faster than real time,
  // so it must be listening before the run starts.
  ASSERT_TRUE(bridge.wait_for_subscribers(1, std::chrono::seconds(30)))
      << slurp(dir / "record.log");

  ControllerTelemetry controller_telemetry;
  TelemetrySnapshot s;
  std::uint64_t cycle = 0, paced = 0;
  const std::size_t half = robot.dds.ring_capacity / 2;
  const auto acked_every = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(0.5 * robot.dds.history_s * robot.loop_rate_hz));
  while (runner->step()) {
    firmware::CycleReport report;  // lockstep: CycleCore's per-cycle report is not exposed
    fill_cycle(cycle, runner->core().state(), runner->core().command(), report,
               runner->core().timing(), robot.period_ns(), s);
    controller_telemetry.fill(*adapter, s);
    ASSERT_TRUE(bridge.push(s)) << "ring full at cycle " << cycle;
    ++cycle;
    // Simulated time runs faster than the publisher may: wait for it (the real-time loop never
    // would; here there is no real time to keep).
    while (bridge.backlog() > half) {
      ++paced;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    // Nor ahead of the recorder by more than half the writers' history (a loaded machine may
    // starve it): what the writers replace unacknowledged is lost to it.
    if (cycle % acked_every == 0) {
      ASSERT_TRUE(bridge.wait_for_acknowledgments(std::chrono::seconds(30)))
          << "the recorder stopped acknowledging at cycle " << cycle;
    }
  }
  runner.reset();  // closes the ground-truth CSV
  bridge.stop();   // everything published and acknowledged
  const BridgeStats st = bridge.stats();
  kill(recorder, SIGINT);
  const int rc = wait_exit(recorder);
  const std::string log = slurp(dir / "record.log");
  EXPECT_EQ(rc, 0) << log;  // --fail-on-gap
  EXPECT_EQ(st.dropped, 0u);
  EXPECT_EQ(st.pushed, cycle);

  // ---- Nothing missing, at the configured rates.
  std::map<std::string, Row> summary;
  for (Row& r : read_csv(rec / "summary.csv")) summary[r["topic"]] = r;
  for (const auto& [topic, r] : summary) {
    EXPECT_EQ(r.at("gaps"), "0") << topic;
    EXPECT_EQ(r.at("lost"), "0") << topic;
  }
  const std::string n = std::to_string(cycle);
  EXPECT_EQ(summary["estimator"]["samples"], n);
  EXPECT_EQ(summary["joint_states"]["samples"], n);
  EXPECT_EQ(summary["imu"]["samples"], n);
  EXPECT_EQ(summary["cycle_timing"]["samples"], n);
  const std::uint32_t every = robot.dds.controller.decimation;
  EXPECT_EQ(summary["controller"]["samples"], std::to_string((cycle + every - 1) / every));
  EXPECT_EQ(summary["robot_info"]["samples"], "1");

  const std::vector<Row> est = read_csv(rec / "estimator.csv");
  ASSERT_EQ(est.size(), cycle);
  for (std::size_t i = 1; i < est.size(); ++i) {
    // Stamped with the cycle's (simulated) time: one period apart.
    ASSERT_EQ(std::stoll(est[i].at("stamp_ns")) - std::stoll(est[i - 1].at("stamp_ns")),
              robot.period_ns());
  }

  // ---- The state machine's transitions, in order.
  const std::vector<Row> ctl = read_csv(rec / "controller.csv");
  ASSERT_FALSE(ctl.empty());
  std::vector<int> states;
  for (const Row& r : ctl) {
    const int state = std::stoi(r.at("state"));
    if (states.empty() || states.back() != state) states.push_back(state);
  }
  std::size_t singles = 0;
  for (std::size_t i = 1; i < states.size(); ++i) {
    EXPECT_TRUE(allowed_transitions().count({states[i - 1], states[i]}))
        << "transition " << states[i - 1] << " -> " << states[i];
    if (states[i] == 3) ++singles;
  }
  ASSERT_GE(states.size(), 3u);
  EXPECT_EQ(states.front(), 0);  // standing
  EXPECT_EQ(states[1], 1);       // the initial double support
  EXPECT_EQ(states.back(), 0);   // standing again at the end
  EXPECT_EQ(singles, scenario.walk.footsteps.size());
  // Every transition is in the recording: at full rate none can fall between two samples.
  EXPECT_EQ(std::stoull(ctl.back().at("transitions")) - std::stoull(ctl.front().at("transitions")),
            static_cast<unsigned long long>(states.size() - 1));

  // ---- CoM telemetry against the simulator's truth (same simulated clock).
  const std::vector<Row> gt = read_csv(rec / "ground_truth.csv");
  ASSERT_GT(gt.size(), 100u);
  std::vector<double> gt_t, gt_x, gt_y;
  for (const Row& r : gt) {
    gt_t.push_back(d(r, "t_s"));
    gt_x.push_back(d(r, "com_x_m"));
    gt_y.push_back(d(r, "com_y_m"));
  }
  double err_max = 0.0, err_sq = 0.0;
  std::size_t compared = 0;
  for (const Row& r : est) {
    if (r.at("valid") != "1") continue;
    const double t = 1e-9 * std::stod(r.at("stamp_ns"));
    const auto it = std::lower_bound(gt_t.begin(), gt_t.end(), t);
    if (it == gt_t.begin() || it == gt_t.end()) continue;
    const std::size_t k = static_cast<std::size_t>(it - gt_t.begin());
    const double a = (t - gt_t[k - 1]) / (gt_t[k] - gt_t[k - 1]);
    const double x = gt_x[k - 1] + a * (gt_x[k] - gt_x[k - 1]);
    const double y = gt_y[k - 1] + a * (gt_y[k] - gt_y[k - 1]);
    const double e = std::hypot(d(r, "com_m.x") - x, d(r, "com_m.y") - y);
    err_max = std::max(err_max, e);
    err_sq += e * e;
    ++compared;
  }
  ASSERT_GT(compared, cycle / 2);
  const double err_rms = std::sqrt(err_sq / static_cast<double>(compared));
  std::printf(
      "CoM telemetry vs simulator: RMS %.4f m, max %.4f m over %zu samples; %llu "
      "cycles, paced %llu ms; publish latency mean %.2f ms\n",
      err_rms, err_max, compared, static_cast<unsigned long long>(cycle),
      static_cast<unsigned long long>(paced), 1e-6 * static_cast<double>(st.latency_mean_ns));
  EXPECT_LT(err_rms, 0.02);
  EXPECT_LT(err_max, 0.05);

  // ---- The plan: every commanded step was in the queue, where it was commanded.
  std::map<long, Row> first_seen;
  for (const Row& r : read_csv(rec / "footsteps.csv")) {
    const long number = std::stol(r.at("number"));
    if (number >= 0) first_seen.emplace(number, r);
  }
  ASSERT_EQ(first_seen.size(), scenario.walk.footsteps.size());
  for (std::size_t i = 0; i < scenario.walk.footsteps.size(); ++i) {
    const Row& r = first_seen.at(static_cast<long>(i));
    EXPECT_NEAR(d(r, "x_m"), scenario.walk.footsteps[i].world_sole.x_m, 1e-9);
    EXPECT_NEAR(d(r, "y_m"), scenario.walk.footsteps[i].world_sole.y_m, 1e-9);
  }

  // ---- The picture.
  const fs::path png = dir / "walk.png";
  const std::string plot = std::string(STRIDE_COMMS_BIN_DIR) + "/stride-plot " + rec.string() +
                           " --out " + png.string() + " >" + (dir / "plot.log").string() + " 2>&1";
  EXPECT_EQ(std::system(plot.c_str()), 0) << slurp(dir / "plot.log");
  EXPECT_GT(fs::exists(png) ? fs::file_size(png) : 0u, 10000u);
  if (!::testing::Test::HasFailure() && !keep) fs::remove_all(dir);
}

}  // namespace
}  // namespace stride::comms
