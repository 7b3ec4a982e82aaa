// The walking controller's full cycle (WalkingControllerAdapter::step: RobotState -> estimator
// -> FSM, planner, stabilizer, whole-body reference, IK -> RobotCommand) on recorded sensor data.
//
// The robot states of a lockstep brisk walk are recorded once (the simulator is not timed); the
// benchmark replays them through a fresh adapter, with the walking command submitted at the same
// time as in the recording, so every phase (standing, double and single support, touchdowns with
// their replanning) is in the mix. Each iteration is one cycle; its time goes into a histogram
// whose p50 / p99 / max are reported as counters (microseconds). Run on an idle machine.
//
// The same run also has the model benchmarks of tests/control/bench_model.cpp (FK + every frame
// Jacobian + CoM, ours vs orocos-KDL on the same URDF, linked in): after the run, a last line
// gives the ratio of KDL's time to ours for that work (> 1: ours is faster).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "stride/firmware/posture_hold.hpp"
#include "walking_scenario_util.hpp"

namespace stride::walking_test {
namespace {

// Records every RobotState the controller sees, then steps the real controller.
class Recorder final : public firmware::Controller {
 public:
  explicit Recorder(firmware::Controller& inner) : inner_(inner) { states.reserve(8000); }
  void step(std::int64_t now_ns, const hal::RobotState& state,
            hal::RobotCommand& command) override {
    states.push_back(state);
    stamps.push_back(now_ns);
    inner_.step(now_ns, state, command);
  }
  std::vector<hal::RobotState> states;
  std::vector<std::int64_t> stamps;

 private:
  firmware::Controller& inner_;
};

struct Recording {
  sim::Scenario scenario;
  firmware::RobotConfig robot;
  std::vector<hal::RobotState> states;
  std::vector<std::int64_t> stamps;
};

const Recording& recording() {
  static const Recording rec = [] {
    Recording r;
    r.scenario = load("brisk_walk");
    r.scenario.duration_s = 12.0;
    r.robot = firmware::load_robot_config(r.scenario.robot_config_path);
    sim::ControllerBundle bundle = sim::make_walking_controller(r.robot, r.scenario);
    Recorder rec(*bundle.controller);
    sim::LockstepRunner runner(r.scenario, r.robot, rec, bundle.sink);
    runner.run();
    r.states = std::move(rec.states);
    r.stamps = std::move(rec.stamps);
    return r;
  }();
  return rec;
}

void BM_WalkingControllerCycle(benchmark::State& state) {
  const Recording& rec = recording();
  const std::optional<firmware::Command> walk = sim::walk_command(rec.scenario.walk);
  const auto walk_ns = static_cast<std::int64_t>(rec.scenario.walk.start_s * 1e9);
  std::unique_ptr<sim::ControllerBundle> bundle;
  std::size_t k = rec.states.size();
  bool walk_sent = false;
  hal::RobotCommand command{};
  command.num_joints = rec.robot.joints.size();
  std::vector<double> us;
  us.reserve(1 << 20);
  for (auto _ : state) {
    if (k >= rec.states.size()) {
      // Start the replay over with a fresh controller (not timed).
      state.PauseTiming();
      bundle = std::make_unique<sim::ControllerBundle>(
          sim::make_walking_controller(rec.robot, rec.scenario));
      k = 0;
      walk_sent = false;
      state.ResumeTiming();
    }
    if (!walk_sent && walk && rec.stamps[k] >= walk_ns) {
      state.PauseTiming();
      const char* why = nullptr;
      bundle->sink->submit(rec.stamps[k], *walk, &why);
      walk_sent = true;
      state.ResumeTiming();
    }
    const auto t0 = std::chrono::steady_clock::now();
    bundle->controller->step(rec.stamps[k], rec.states[k], command);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(command);
    if (us.size() < us.capacity())
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    ++k;
  }
  if (!us.empty()) {
    std::sort(us.begin(), us.end());
    auto pct = [&](double p) {
      return us[std::min(us.size() - 1, static_cast<std::size_t>(p * us.size()))];
    };
    state.counters["p50_us"] = pct(0.50);
    state.counters["p99_us"] = pct(0.99);
    state.counters["max_us"] = us.back();
    state.counters["cycles"] = static_cast<double>(us.size());
  }
}
BENCHMARK(BM_WalkingControllerCycle)->Iterations(30000)->Unit(benchmark::kMicrosecond);

// The console output, plus each benchmark's adjusted real time per iteration (ns) kept for the
// ratio line.
class RatioReporter final : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration) continue;
      const double to_ns = 1e9 / benchmark::GetTimeUnitMultiplier(r.time_unit);
      ns[r.benchmark_name()] = r.GetAdjustedRealTime() * to_ns;
    }
  }
  std::map<std::string, double> ns;
};

}  // namespace
}  // namespace stride::walking_test

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  stride::walking_test::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  const auto& ns = reporter.ns;
  const auto ours = ns.find("BM_Stride_FkAllJacobiansCom");
  if (ours != ns.end() && ours->second > 0.0) {
    for (const char* kdl : {"BM_Kdl_Tree_FkAllJacobiansCom", "BM_Kdl_Chains_FkAllJacobiansCom"}) {
      const auto k = ns.find(kdl);
      if (k == ns.end()) continue;
      std::printf("ratio %s / BM_Stride_FkAllJacobiansCom = %.2f (%.0f ns / %.0f ns)\n", kdl,
                  k->second / ours->second, k->second, ours->second);
    }
  }
  return 0;
}
