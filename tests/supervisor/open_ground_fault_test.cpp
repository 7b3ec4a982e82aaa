// Faults on open ground (label `scenario`): the robot stands or walks on its own feet, with no
// gantry rope to catch it, when a fault damps every drive. Judged by the simulator's ground truth:
// the pelvis never descends faster than 1 m/s (lowered, not dropped; issue 5).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "supervised_run.hpp"

namespace stride::firmware {
namespace {

using test::SupervisedRun;

// Released from the gantry at 3 s as on the rig; its rope would only catch the pelvis 5 cm above
// the ground: the robot stands on open ground.
std::string open_ground(double duration_s, const std::string& extra = "") {
  return "duration_s: " + std::to_string(duration_s + 4) +
         "\nseed: 5\nstart: gantry\n"
         "gantry: {release_s: 3.0, catch_height_m: 0.05, hang_height_m: 0.59}\n" +
         extra;
}

struct Outcome {
  double descent_mps = 0.0;
  double min_height_m = 0.0;
  bool fell = false;
};

Outcome judge(SupervisedRun& r, const char* what) {
  const sim::ScenarioReport rep = r.runner.report();
  for (const Finding& f : r.supervisor.fault_history()) {
    std::printf("fault %.3f s: %s\n", 1e-9 * static_cast<double>(f.t_ns),
                describe(f, r.robot).c_str());
  }
  std::printf(
      "%s: max pelvis descent %.3f m/s, min pelvis height %.3f m, fell %s, final pelvis %.3f m, "
      "supported cycles %llu\n",
      what, rep.max_pelvis_descent_speed_mps, rep.min_pelvis_height_m, rep.fell ? "yes" : "no",
      r.runner.simulator().truth().base_pos_m[2],
      static_cast<unsigned long long>(r.supervisor.counters().supported_damping_cycles));
  return {rep.max_pelvis_descent_speed_mps, rep.min_pelvis_height_m, rep.fell};
}

void arm_and_stand(SupervisedRun& r) {
  r.run_until(0.5);
  ASSERT_TRUE(r.submit(ArmCommand{}));
  r.run_until(5.0);
  ASSERT_EQ(r.supervisor.state(), SupervisorState::kActive);
}

struct FaultCase {
  const char* name;
  const char* fault_yaml;  // scenario fault at 5.5 s, or "" for a command
  int command;             // 0 none, 1 e-stop, 2 damp, 3 shutdown
};

class OpenGroundFault : public ::testing::TestWithParam<FaultCase> {};

TEST_P(OpenGroundFault, StandingRobotIsLoweredNotDropped) {
  const FaultCase& c = GetParam();
  SupervisedRun r(test::scenario(open_ground(12.0, c.fault_yaml)), "walking");
  arm_and_stand(r);
  r.run_until(5.5);
  if (c.command == 1) {
    ASSERT_TRUE(r.submit(EStopCommand{}));
  } else if (c.command == 2) {
    ASSERT_TRUE(r.submit(DampCommand{}));
  } else if (c.command == 3) {
    r.supervisor.request_shutdown();
  }
  const bool trace = std::getenv("STRIDE_TRACE") != nullptr;
  int k = 0;
  while (r.step()) {
    if (trace && ((k++ % 25) == 0 || r.runner.simulator().truth().pelvis_vel_mps[2] < -0.6)) {
      const sim::GroundTruthSample& t = r.runner.simulator().truth();
      const hal::RobotState& st = r.runner.core().state();
      std::printf("t %.2f z %.3f vz %+.2f pitch %+.2f roll %+.2f com %+.3f %+.3f q(lk %.2f rk %.2f lhp %.2f lap %.2f) fz %.0f %.0f\n",
                  t.t_s, t.base_pos_m[2], t.pelvis_vel_mps[2], t.pitch_rad, t.roll_rad,
                  t.com_m[0], t.com_m[1], st.joints[3].q_rad, st.joints[9].q_rad,
                  st.joints[2].q_rad, st.joints[4].q_rad, st.ft[0].force_N[2], st.ft[1].force_N[2]);
    }
  }
  const Outcome o = judge(r, c.name);
  EXPECT_LE(o.descent_mps, 1.0);
}

FootstepPlanCommand forward_steps(int n) {
  FootstepPlanCommand p;
  for (int i = 0; i < n; ++i) {
    const double x = std::min(0.1 * (i + 1), 0.1 * (n - 1));
    p.steps[static_cast<std::size_t>(i)].side = i % 2 == 0 ? Side::kLeft : Side::kRight;
    p.steps[static_cast<std::size_t>(i)].world_sole = {x, i % 2 == 0 ? 0.10 : -0.10, 0.0};
  }
  p.num_steps = static_cast<std::size_t>(n);
  p.step_duration_s = 0.8;
  p.double_support_s = 0.2;
  return p;
}

class OpenGroundWalkingEStop : public ::testing::TestWithParam<double> {};

TEST_P(OpenGroundWalkingEStop, WalkingRobotIsLoweredNotDropped) {
  SupervisedRun r(test::scenario(open_ground(16.0)), "walking");
  arm_and_stand(r);
  r.run_until(5.5);
  ASSERT_TRUE(r.submit(forward_steps(8)));
  r.run_until(5.5 + GetParam());
  ASSERT_TRUE(r.submit(EStopCommand{}));
  const bool trace = std::getenv("STRIDE_TRACE") != nullptr;
  int k = 0;
  while (r.step()) {
    if (trace && (k++ % 25) == 0) {
      const sim::GroundTruthSample& t = r.runner.simulator().truth();
      const hal::RobotState& st = r.runner.core().state();
      std::printf("t %.2f z %.3f vz %+.2f pitch %+.2f roll %+.2f com %+.3f %+.3f fz %.0f %.0f\n",
                  t.t_s, t.base_pos_m[2], t.pelvis_vel_mps[2], t.pitch_rad, t.roll_rad,
                  t.com_m[0], t.com_m[1], st.ft[0].force_N[2], st.ft[1].force_N[2]);
    }
  }
  char what[64];
  std::snprintf(what, sizeof what, "e-stop %.2f s into the walk", GetParam());
  const Outcome o = judge(r, what);
  EXPECT_LE(o.descent_mps, 1.0);
}

INSTANTIATE_TEST_SUITE_P(Phases, OpenGroundWalkingEStop,
                         ::testing::Values(1.0, 1.2, 1.4, 1.6, 1.8, 2.0, 2.2, 2.4, 2.6, 2.8));

INSTANTIATE_TEST_SUITE_P(
    Faults, OpenGroundFault,
    ::testing::Values(FaultCase{"estop", "", 1}, FaultCase{"damp", "", 2},
                      FaultCase{"shutdown", "", 3},
                      FaultCase{"silent_l_knee",
                                "faults: [{t_s: 5.5, kind: silent, joint: l_knee}]\n", 0},
                      FaultCase{"limp_r_hip_pitch",
                                "faults: [{t_s: 5.5, kind: limp, joint: r_hip_pitch}]\n", 0}),
    [](const ::testing::TestParamInfo<FaultCase>& i) { return std::string(i.param.name); });

}  // namespace
}  // namespace stride::firmware
