// Faults on open ground (label `scenario`): the robot stands or walks on its own feet, with no
// gantry rope to catch it, when the supervisor damps every drive (issue 5 line 4, issue 7 line 6).
// The supervisor in lockstep with MuJoCo and the walking controller, as `stride` runs them;
// judged by the simulator's ground truth: the pelvis never descends faster than 1 m/s.
//
// What carries it: damping (kp 0) with the walking controller's weight support as feed-forward
// (control/weight_support.hpp: the measured posture's statics, the CoP on the DCM), the damping's
// velocity reference folding the legs into robot.yaml's lowered_posture and closing on that path's
// position (lowering_tracking_per_s), then the support fading out. The fold ends with hip pitch,
// knee and ankle pitch just inside their stops and the CoM over the feet: gravity presses each
// joint into its stop, so a standing robot rests folded on its feet with no support at all; the
// knees spread apart (hip roll) so that the legs do not sway sideways together. A robot e-stopped
// mid-step (feet staggered) mostly ends tipped forward onto its knees. Measured (robot.yaml, seed
// 5), max pelvis descent:
//
//   case                                         damping alone   upright crouch   folded (now)
//   standing: e-stop, damp, shutdown, IMU/F-T    0.86-1.03 m/s   0.90-0.92 m/s    0.51 m/s
//   walking: e-stop at 10 phases of 2 strides    0.86-1.27 m/s   0.70-0.90 m/s    0.51-0.81 m/s
//   IMU or F/T silent at 8 walking phases        -               0.73-0.89 m/s    0.51-0.91 m/s
//   torso CoM 2-4 cm off / torso 20 % heavier    -               0.49-1.07 m/s    0.47-0.53 m/s
//   (standing; walking 0.76-0.86)
//   dead drive standing, limp or silent          0.81-1.01 m/s   (damping alone)  0.51-0.87 m/s
//   (7 joints; the support spares it, held)
//   hip bus down (3 drives limp, with the IMU)   0.83 m/s        (damping alone)  0.51 m/s
//   lower-leg bus down (3 drives, the foot F/T)  1.11 m/s        (damping alone)  0.52-0.55 m/s
//   limp while walking (5 joints x 4 phases)     0.78-1.32 m/s   (damping alone)  0.51-1.16 m/s
//   silent while walking (5 joints x 4 phases)   0.80-1.32 m/s   (damping alone)  0.51-1.45 m/s
//   pushes of 1.0-1.5 N*s/kg (falls)             -               1.8-2.5 m/s      2.0-2.5 m/s
//
// (damping kd 5 N*m*s/rad on every joint, the drives' largest.)
//
// A silent IMU or F/T sensor is left out of the support: the attitude that puts the loaded sole
// level stands in for the IMU, the soles' heights for the foot loads (weight_support.hpp).
//
// A drive that falls silent, reports an error or overheats is spared by the support: the feet's
// ground forces change until its joint needs no torque (weight_support.hpp), a silent one's
// position comes back from the closed chain through the ground, and the support is held while the
// fault lasts: with a dead hip drive the fold does not rest on its stops once the support has
// gone (measured: 1.06-1.09 m/s when it faded, the dead joint the only one free and undamped).
// A silent joint's position is trusted from the chain closed through both feet (down since it
// last answered; a foot counts while it touches, above contact_touch_N), or, for a foot that
// landed since, from the ground the other sole stands on. While its leg carries nothing (it was
// swinging) the robot is carried on the other leg alone. Otherwise, and when sparing it unloads
// its foot (a silent knee standing), the support refuses and the robot gets damping alone.
// A support that lapsed for a single lost drive is taken up again once it can be computed again:
// a silent joint of the leg that carries on one foot has its position back as the other foot
// lands.
// Known limits, printed and not held to 1 m/s: a drive dying while walking, every leg joint at 9
// phases across two strides (long test supervisor_open_ground_dead_drive_sweep): limp, 9 of 108
// over 1 m/s, worst 1.60 (an ankle roll in single support); silent, 23 of 108 (33 before the
// support was taken up again), worst 1.40, mostly a dead joint in the leg that carries in single
// support, where sparing it needs the other foot down; a bus going down while walking (the same
// sweep: 18 of 36), for the same reason. A shutdown after a dead hip drive (1.08 m/s, the support
// then fades). A push far beyond recovery has the robot
// falling at well over 1 m/s before the fall is detected, and damping does not stop a fall in
// progress (that needs a falling strategy).
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "stride/control/robot_model.hpp"
#include "supervised_run.hpp"

namespace stride::firmware {
namespace {

using test::arm_and_stand;
using test::SupervisedRun;

// Released from the gantry at 3 s as on the rig; its rope would only catch the pelvis 5 cm above
// the ground: the robot stands on open ground.
std::string open_ground(double duration_s, const std::string& extra = "") {
  return test::gantry_yaml(duration_s, 5, 0.05, extra);
}

// Lowering (2 s), hold (0.5 s) and fade (6 s) after a fault at ~6 s, and time to settle.
constexpr double kDuration_s = 18.0;
// When the walking cases submit their footstep plan, the robot standing since its gantry release.
constexpr double kWalkStart_s = 5.5;

// Runs to the end; `each` (optional) sees every period. STRIDE_TRACE=1 prints the ground truth
// every 50 ms.
// The ground truth's largest pelvis descent since the supervisor began letting the robot down (the
// run's max_pelvis_descent_speed_mps also has the drop onto the feet at the gantry's release):
// what the firmware's own estimate is checked against. Set by run_to_end.
double lowering_truth_mps = 0.0;
// The same at the IMU's mount, the point whose descent the firmware estimates: 3.6 cm from the
// pelvis origin, so up to a few tenths of a m/s apart while the robot tips over fast.
double lowering_truth_at_imu_mps = 0.0;

double imu_descent_mps(SupervisedRun& r) {
  sim::SimModel& model = r.runner.simulator().model();
  static const int body = mj_name2id(model.model(), mjOBJ_BODY, "imu_link");
  if (body < 0) return 0.0;
  mjtNum vel[6];
  mj_objectVelocity(model.model(), model.data(), mjOBJ_BODY, body, vel, 0);
  return -vel[5];
}

void run_to_end(SupervisedRun& r, const std::function<void()>& each = {}) {
  lowering_truth_mps = 0.0;
  lowering_truth_at_imu_mps = 0.0;
  static const bool trace = std::getenv("STRIDE_TRACE") != nullptr;
  int k = 0;
  while (r.step()) {
    if (each) each();
    if (!r.supervisor.lowerings().empty()) {
      lowering_truth_mps =
          std::max(lowering_truth_mps, -r.runner.simulator().truth().pelvis_vel_mps[2]);
      lowering_truth_at_imu_mps = std::max(lowering_truth_at_imu_mps, imu_descent_mps(r));
    }
    if (!trace || (k++ % 25) != 0) continue;
    const sim::GroundTruthSample& t = r.runner.simulator().truth();
    std::printf(
        "t %.2f pelvis z %.3f vz %+.2f pitch %+.2f roll %+.2f com (%+.3f, %+.3f) %s supported "
        "%llu\n",
        t.t_s, t.base_pos_m[2], t.pelvis_vel_mps[2], t.pitch_rad, t.roll_rad, t.com_m[0],
        t.com_m[1], to_string(r.supervisor.state()),
        static_cast<unsigned long long>(r.supervisor.counters().supported_damping_cycles));
  }
}

double max_descent(SupervisedRun& r, const char* what) {
  const sim::ScenarioReport rep = r.runner.report();
  for (const Finding& f : r.supervisor.fault_history()) {
    std::printf("fault %.3f s: %s\n", 1e-9 * static_cast<double>(f.t_ns),
                describe(f, r.robot).c_str());
  }
  for (const LoweringRecord& lr : r.supervisor.lowerings()) {
    std::printf(
        "lowering from %.3f s: IMU descent %.3f m/s%s, tilt up to %.2f rad%s, peak "
        "acceleration %.0f m/s^2\n",
        1e-9 * static_cast<double>(lr.start_ns), lr.max_descent_mps, lr.dropped ? " (dropped)" : "",
        lr.max_tilt_rad, lr.tipped_over ? " (tipped over)" : "", lr.peak_accel_mps2);
  }
  // The firmware's own account of the lowering, from the IMU alone (descent_monitor.hpp), against
  // the ground truth at the IMU's mount since the lowering began. Measured over these cases and
  // the long sweeps of drives dying and buses going down while walking (300 in all): at most 0.16
  // m/s low and 0.14 m/s high (0.17 and 0.17 with the support taken up again after every lapse),
  // the worst in robots that tipped over (onto the knees or flat), a brief peak at the impact. At
  // the pelvis origin, 3.6 cm away, the same estimate reads up to 0.16 low and 0.40 high: the body
  // turns fast then. A drop by more than the estimate's low error is never missed; a lowering
  // that never came near 1 m/s is never called one.
  constexpr double kEstimateLowMax_mps = 0.2;
  constexpr double kEstimateHighMax_mps = 0.25;
  if (!r.supervisor.lowerings().empty() && r.supervisor.lowerings().back().imu_cycles > 0 &&
      !r.supervisor.lowerings().back().imu_lost) {
    const LoweringRecord& lr = r.supervisor.lowerings().back();
    std::printf("  ground truth since the lowering began: %.3f m/s (at the IMU %.3f m/s)\n",
                lowering_truth_mps, lowering_truth_at_imu_mps);
    EXPECT_GE(lr.max_descent_mps, lowering_truth_at_imu_mps - kEstimateLowMax_mps) << what;
    EXPECT_LE(lr.max_descent_mps, lowering_truth_at_imu_mps + kEstimateHighMax_mps) << what;
    if (lowering_truth_at_imu_mps >
        r.robot.supervisor.lowered_descent_max_mps + kEstimateLowMax_mps) {
      EXPECT_TRUE(lr.dropped) << what;
    }
    if (lowering_truth_at_imu_mps < 0.6) {
      EXPECT_FALSE(lr.dropped) << what;
    }
  }
  std::printf(
      "%s: max pelvis descent %.3f m/s, min pelvis height %.3f m, final pelvis height %.3f m, "
      "supported damping cycles %llu\n",
      what, rep.max_pelvis_descent_speed_mps, rep.min_pelvis_height_m,
      r.runner.simulator().truth().base_pos_m[2],
      static_cast<unsigned long long>(r.supervisor.counters().supported_damping_cycles));
  return rep.max_pelvis_descent_speed_mps;
}

// Every drive damped (kp 0, kd > 0) and still carrying the weight: a fault that lost a drive
// holds the support while it lasts.
void expect_damped_and_held(SupervisedRun& r) {
  EXPECT_EQ(r.supervisor.state(), SupervisorState::kFault);
  double ff = 0.0;
  for (const hal::JointCommand& jc : r.runner.core().command().joints) {
    if (jc.request == hal::DriveRequest::kNone) continue;
    EXPECT_EQ(jc.kp_Nm_per_rad, 0.0);
    EXPECT_GT(jc.kd_Nm_s_per_rad, 0.0);
    ff = std::max(ff, std::abs(jc.tau_ff_Nm));
  }
  EXPECT_GT(ff, 1.0);
}

// Every drive damped at the end, kp 0, the support gone.
void expect_damped(SupervisedRun& r) {
  for (const hal::JointCommand& jc : r.runner.core().command().joints) {
    if (jc.request == hal::DriveRequest::kNone) continue;
    EXPECT_EQ(jc.kp_Nm_per_rad, 0.0);
    EXPECT_GT(jc.kd_Nm_s_per_rad, 0.0);
    EXPECT_EQ(jc.tau_ff_Nm, 0.0);
  }
}

struct StandingCase {
  const char* name;
  const char* fault_yaml;  // a scenario fault at 6 s, or "" for a command then
  int command;             // 0 none, 1 e-stop, 2 damp, 3 shutdown
};

class OpenGroundStanding : public ::testing::TestWithParam<StandingCase> {};

TEST_P(OpenGroundStanding, TheRobotFoldsOntoItsFeetNotDropped) {
  const StandingCase& c = GetParam();
  SupervisedRun r(test::scenario(open_ground(kDuration_s, c.fault_yaml)), "walking");
  arm_and_stand(r);
  r.run_until(6.0);
  if (c.command == 1) {
    ASSERT_TRUE(r.submit(EStopCommand{}));
  } else if (c.command == 2) {
    ASSERT_TRUE(r.submit(DampCommand{}));
  } else if (c.command == 3) {
    r.supervisor.request_shutdown();
  }
  // Half-way through the hold: crouched, on its feet, still.
  const SupervisorSettings& s = r.robot.supervisor;
  const double hold_mid_s = 6.0 + s.lower_time_s + 0.5 * s.support_hold_s;
  bool seen = false;
  run_to_end(r, [&] {
    if (seen || r.now_s() < hold_mid_s) return;
    seen = true;
    const sim::GroundTruthSample& t = r.runner.simulator().truth();
    std::printf("crouched at %.2f s: pelvis %.3f m, descending %.3f m/s\n", t.t_s, t.base_pos_m[2],
                -t.pelvis_vel_mps[2]);
    EXPECT_FALSE(r.runner.report().fell);
    EXPECT_LT(t.base_pos_m[2], 0.50);  // standing: 0.54 m
    EXPECT_GT(t.base_pos_m[2], 0.30);
    EXPECT_LT(std::abs(t.pelvis_vel_mps[2]), 0.05);
  });
  EXPECT_TRUE(seen);
  EXPECT_LE(max_descent(r, c.name), 1.0);
  // Folded on its feet with no support left (standing, folded: 0.33 m; tipped over: < 0.25 m).
  EXPECT_GT(r.runner.simulator().truth().base_pos_m[2], 0.28);
  EXPECT_FALSE(r.runner.report().fell);
  EXPECT_GT(r.supervisor.counters().supported_damping_cycles, 0u);
  if (c.command == 3) {
    EXPECT_TRUE(r.supervisor.finished());
  } else {
    expect_damped(r);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Faults, OpenGroundStanding,
    ::testing::Values(
        StandingCase{"estop", "", 1}, StandingCase{"damp", "", 2}, StandingCase{"shutdown", "", 3},
        StandingCase{"imu_silent", "faults: [{t_s: 6.0, kind: silent, sensor: imu}]\n", 0},
        StandingCase{"ft_silent", "faults: [{t_s: 6.0, kind: silent, sensor: l_foot}]\n", 0}),
    [](const ::testing::TestParamInfo<StandingCase>& i) { return std::string(i.param.name); });

// A drive that falls silent or reports an error delivers nothing: the weight support spares it
// (the other joints and the ground forces take its share; a silent one's position comes from the
// closed chain through the ground), and the robot is lowered onto its feet like any other. A
// silent knee is the exception measured: sparing it unloads its foot, the closed chain is then
// not trusted, and it gets damping alone.
struct DeadDriveCase {
  const char* kind;
  const char* joint;
  bool held;  // the support carries it to the end; false: damping alone
};

class OpenGroundDeadDrive : public ::testing::TestWithParam<DeadDriveCase> {};

TEST_P(OpenGroundDeadDrive, IsSparedAndTheRobotLoweredNotDropped) {
  const auto [kind, joint, held] = GetParam();
  const std::string fault =
      std::string("faults: [{t_s: 6.0, kind: ") + kind + ", joint: " + joint + "}]\n";
  SupervisedRun r(test::scenario(open_ground(kDuration_s, fault)), "walking");
  arm_and_stand(r);
  run_to_end(r);
  ASSERT_FALSE(r.supervisor.fault_history().empty());
  const Issue issue = r.supervisor.fault_history().front().issue;
  EXPECT_TRUE(issue == Issue::kJointSilent || issue == Issue::kDriveError) << to_string(issue);
  EXPECT_GT(r.supervisor.counters().supported_damping_cycles, 0u);
  EXPECT_LT(max_descent(r, (std::string(kind) + " " + joint).c_str()), 1.0);
  if (held) {
    expect_damped_and_held(r);
  } else {
    expect_damped(r);
  }
}

// Known limit: a shutdown then fades the support, and a robot without a hip drive does not rest
// on its joint stops: it folds on (measured 1.08 m/s, a silent hip roll).
TEST(OpenGroundDeadDrive, AShutdownThenFadesTheSupportAndEndsOff) {
  SupervisedRun r(
      test::scenario(open_ground(30.0, "faults: [{t_s: 6.0, kind: silent, joint: l_hip_roll}]\n")),
      "walking");
  arm_and_stand(r);
  r.run_until(16.0);
  expect_damped_and_held(r);
  r.supervisor.request_shutdown();
  run_to_end(r);
  EXPECT_EQ(r.supervisor.state(), SupervisorState::kOff);
  EXPECT_LT(max_descent(r, "silent l_hip_roll, then shutdown"), std::sqrt(2.0 * 9.81 * 0.54));
}

INSTANTIATE_TEST_SUITE_P(Drives, OpenGroundDeadDrive,
                         ::testing::Values(DeadDriveCase{"silent", "l_knee", false},
                                           DeadDriveCase{"limp", "r_hip_pitch", true},
                                           DeadDriveCase{"limp", "l_ankle_pitch", true},
                                           DeadDriveCase{"silent", "r_ankle_pitch", true},
                                           DeadDriveCase{"silent", "l_hip_roll", true},
                                           DeadDriveCase{"limp", "r_knee", true},
                                           DeadDriveCase{"silent", "r_ankle_roll", true}),
                         [](const ::testing::TestParamInfo<DeadDriveCase>& i) {
                           return std::string(i.param.kind) + "_" + i.param.joint;
                         });

// A bus that goes down takes its drives out of reach (and a sensor with them); they go limp by
// their own watchdog (hal/PROTOCOLS.md), half a leg, which the support spares, held: a hip's three
// drives (0.51 m/s), or a lower leg's with its foot's F/T sensor (0.52-0.55 m/s), whose load is
// then what the other foot does not carry of the weight (1.08-1.09 m/s when both F/T sensors were
// left out for one, the support refusing half a second in).
class OpenGroundBusDown : public ::testing::TestWithParam<int> {};

TEST_P(OpenGroundBusDown, HalfALegIsSpared) {
  const auto bus = static_cast<std::size_t>(GetParam());
  SupervisedRun r(test::scenario(open_ground(kDuration_s)), "walking");
  arm_and_stand(r);
  r.run_until(6.0);
  r.runner.wire(bus).set_down(true);
  run_to_end(r);
  ASSERT_FALSE(r.supervisor.fault_history().empty());
  EXPECT_EQ(r.supervisor.fault_history().front().issue, Issue::kBusError);
  EXPECT_GT(r.supervisor.counters().supported_damping_cycles, 0u);
  EXPECT_LT(max_descent(r, ("bus " + r.robot.buses[bus].name + " down").c_str()), 1.0);
  EXPECT_EQ(r.supervisor.state(), SupervisorState::kFault);
  expect_damped_and_held(r);
}

INSTANTIATE_TEST_SUITE_P(Buses, OpenGroundBusDown, ::testing::Values(0, 1, 2, 3));

FootstepPlanCommand forward_steps(int n) {
  FootstepPlanCommand p;
  for (int i = 0; i < n; ++i) {
    const double x = 0.1 * std::min(i + 1, n - 1);
    p.steps[static_cast<std::size_t>(i)].side = i % 2 == 0 ? Side::kLeft : Side::kRight;
    p.steps[static_cast<std::size_t>(i)].world_sole = {x, i % 2 == 0 ? 0.10 : -0.10, 0.0};
  }
  p.num_steps = static_cast<std::size_t>(n);
  p.step_duration_s = 0.8;
  p.double_support_s = 0.2;
  return p;
}

// An e-stop while walking 0.8 s steps, at phases across two strides (single and double support,
// either foot): the CoP on the DCM brings the moving CoM to rest over the feet before the lowering.
class OpenGroundWalkingEStop : public ::testing::TestWithParam<double> {};

TEST_P(OpenGroundWalkingEStop, TheWalkingRobotIsLoweredNotDropped) {
  SupervisedRun r(test::scenario(open_ground(kDuration_s)), "walking");
  arm_and_stand(r);
  r.run_until(kWalkStart_s);
  ASSERT_TRUE(r.submit(forward_steps(8)));
  r.run_until(kWalkStart_s + GetParam());
  ASSERT_GT(r.runner.report().touchdowns, 0u);  // walking
  ASSERT_TRUE(r.submit(EStopCommand{}));
  run_to_end(r);
  char what[64];
  std::snprintf(what, sizeof what, "e-stop %.1f s into the walk", GetParam());
  EXPECT_LE(max_descent(r, what), 1.0);
  EXPECT_EQ(r.supervisor.state(), SupervisorState::kFault);
  expect_damped(r);
}

INSTANTIATE_TEST_SUITE_P(Phases, OpenGroundWalkingEStop,
                         ::testing::Values(1.0, 1.2, 1.4, 1.6, 1.8, 2.0, 2.2, 2.4, 2.6, 2.8));

// A sensor falls silent while walking (the IMU, or the F/T of the foot that is about to land or
// carries the robot): the support leaves it out, the leg kinematics standing in for it.
class OpenGroundWalkingSensorSilent
    : public ::testing::TestWithParam<std::pair<const char*, double>> {};

// A scenario fault `walk_s` into the walk of walk_to_end(): kind, and "joint: name" or
// "sensor: name".
std::string fault_into_walk(double walk_s, const char* kind, const std::string& what) {
  char fault[128];
  std::snprintf(fault, sizeof fault, "faults: [{t_s: %.2f, kind: %s, %s}]\n", kWalkStart_s + walk_s,
                kind, what.c_str());
  return fault;
}

// Arms, stands, walks 0.8 s steps from kWalkStart_s and runs to the end.
void walk_to_end(SupervisedRun& r) {
  arm_and_stand(r);
  r.run_until(kWalkStart_s);
  ASSERT_TRUE(r.submit(forward_steps(8)));
  run_to_end(r);
}

// A scenario in which `joint` falls silent `walk_s` into the walk of walk_to_end().
std::string silent_joint_into_walk(const char* joint, double walk_s) {
  return fault_into_walk(walk_s, "silent", std::string("joint: ") + joint);
}

// Walks to the end; the first fault is the silent joint's.
void walk_with_a_silent_joint(SupervisedRun& r) {
  walk_to_end(r);
  ASSERT_FALSE(r.supervisor.fault_history().empty());
  EXPECT_EQ(r.supervisor.fault_history().front().issue, Issue::kJointSilent);
}

TEST_P(OpenGroundWalkingSensorSilent, TheWalkingRobotIsLoweredNotDropped) {
  const auto [sensor, walk_s] = GetParam();
  SupervisedRun r(
      test::scenario(open_ground(
          kDuration_s, fault_into_walk(walk_s, "silent", std::string("sensor: ") + sensor))),
      "walking");
  walk_to_end(r);
  ASSERT_FALSE(r.supervisor.fault_history().empty());
  const Issue issue = r.supervisor.fault_history().front().issue;
  EXPECT_TRUE(issue == Issue::kImuStale || issue == Issue::kFtStale) << to_string(issue);
  char what[64];
  std::snprintf(what, sizeof what, "%s silent %.1f s into the walk", sensor, walk_s);
  EXPECT_LE(max_descent(r, what), 1.0);
  EXPECT_GT(r.supervisor.counters().supported_damping_cycles, 0u);
  expect_damped(r);
}

INSTANTIATE_TEST_SUITE_P(Phases, OpenGroundWalkingSensorSilent,
                         ::testing::Values(std::pair{"imu", 1.0}, std::pair{"imu", 1.4},
                                           std::pair{"imu", 1.8}, std::pair{"imu", 2.2},
                                           std::pair{"l_foot", 1.0}, std::pair{"l_foot", 1.4},
                                           std::pair{"r_foot", 1.8}, std::pair{"r_foot", 2.2}));

// Known limit: a drive going limp while walking, spared by the support, at the phases where it
// was worst with damping alone (1.24-1.28 m/s then).
class OpenGroundWalkingDeadDrive : public ::testing::TestWithParam<std::pair<const char*, double>> {
};

TEST_P(OpenGroundWalkingDeadDrive, IsSpared) {
  const auto [joint, walk_s] = GetParam();
  SupervisedRun r(
      test::scenario(open_ground(kDuration_s,
                                 fault_into_walk(walk_s, "limp", std::string("joint: ") + joint))),
      "walking");
  walk_to_end(r);
  ASSERT_FALSE(r.supervisor.fault_history().empty());
  EXPECT_EQ(r.supervisor.fault_history().front().issue, Issue::kDriveError);
  EXPECT_GT(r.supervisor.counters().supported_damping_cycles, 0u);
  char what[64];
  std::snprintf(what, sizeof what, "limp %s %.1f s into the walk", joint, walk_s);
  EXPECT_LT(max_descent(r, what), std::sqrt(2.0 * 9.81 * 0.54));
  expect_damped_and_held(r);
}

INSTANTIATE_TEST_SUITE_P(Phases, OpenGroundWalkingDeadDrive,
                         ::testing::Values(std::pair{"l_ankle_pitch", 1.4},
                                           std::pair{"l_knee", 1.4}, std::pair{"r_hip_roll", 2.2}));

// A drive that falls silent just after its foot landed, while the CoM moves onto that foot: its
// position comes from the chain closed through both feet, which holds while the other foot still
// touches the ground below the load that counts as carrying (weight_support.hpp's
// contact_touch_N), and that foot is loaded again to spare the dead joint.
class OpenGroundWalkingSilentAfterTouchdown : public ::testing::TestWithParam<const char*> {};

TEST_P(OpenGroundWalkingSilentAfterTouchdown, IsSparedThroughTheFeet) {
  const char* joint = GetParam();
  SupervisedRun r(test::scenario(open_ground(kDuration_s, silent_joint_into_walk(joint, 1.4))),
                  "walking");
  walk_with_a_silent_joint(r);
  EXPECT_LE(max_descent(r, (std::string("silent ") + joint + " after a touchdown").c_str()), 1.0);
  EXPECT_FALSE(r.runner.report().fell);
  expect_damped_and_held(r);
}

INSTANTIATE_TEST_SUITE_P(Joints, OpenGroundWalkingSilentAfterTouchdown,
                         ::testing::Values("l_hip_pitch", "l_ankle_pitch", "l_ankle_roll"));

// A drive that falls silent in the swing leg: the robot is carried on the other leg, every joint
// of which answers, until the foot lands; then the dead joint's position comes from the ground
// both soles stand on, and the support spares it through both feet (damping alone: 1.21 and
// 0.87 m/s).
class OpenGroundWalkingSilentInTheSwingLeg
    : public ::testing::TestWithParam<std::pair<const char*, double>> {};

TEST_P(OpenGroundWalkingSilentInTheSwingLeg, IsCarriedOnTheOtherLegThenSpared) {
  const auto [joint, walk_s] = GetParam();
  SupervisedRun r(test::scenario(open_ground(kDuration_s, silent_joint_into_walk(joint, walk_s))),
                  "walking");
  walk_with_a_silent_joint(r);
  char what[64];
  std::snprintf(what, sizeof what, "silent %s %.1f s into the walk, in the swing leg", joint,
                walk_s);
  EXPECT_LE(max_descent(r, what), 1.0);
  EXPECT_FALSE(r.runner.report().fell);
  expect_damped_and_held(r);
}

INSTANTIATE_TEST_SUITE_P(Phases, OpenGroundWalkingSilentInTheSwingLeg,
                         ::testing::Values(std::pair{"r_ankle_roll", 1.6},
                                           std::pair{"r_hip_pitch", 2.0}));

// The mechanism earns its place: a foot counted as touching only when it carries (contact_touch_N
// = contact_min_N) ends the support as the CoM comes to rest over the other foot, and the robot
// drops (measured 1.31 m/s).
TEST(OpenGroundWalkingSilentAfterTouchdown, WithoutTouchingFeetTheSupportEndsAndTheRobotDrops) {
  SupervisedRun r(test::scenario(open_ground(kDuration_s,
                                             fault_into_walk(1.4, "silent", "joint: l_hip_pitch"))),
                  "walking", [](RobotConfig& c) {
                    c.control->weight_support.contact_touch_N =
                        c.control->weight_support.contact_min_N;
                  });
  walk_to_end(r);
  EXPECT_GT(max_descent(r, "silent l_hip_pitch after a touchdown, no touching feet"), 1.0);
  EXPECT_LT(r.supervisor.counters().supported_damping_cycles, 1000u);
}

// A silent drive whose position could not be found for a while (its leg carried alone, or a foot
// had not come down flat): the support lapses, and is taken up again once the feet give the
// position back. Measured: 1.20 / 1.35 / 1.14 m/s when a lapse ended it, now 0.51 and 0.51 m/s
// held to the end, 0.65 m/s lapsing once more as the robot tipped onto its knees. (The hip yaw
// case lapsed again at 0.64 m/s before the walking adapter held its joint targets within the
// joints' speed limits: a slightly different walk into the same fault.)
struct SupportLapseCase {
  const char* joint;
  double walk_s;
  bool held;  // to the end; false: it lapsed again, damping alone
};

class OpenGroundWalkingSupportLapses : public ::testing::TestWithParam<SupportLapseCase> {};

TEST_P(OpenGroundWalkingSupportLapses, IsTakenUpAgain) {
  const auto [joint, walk_s, held] = GetParam();
  SupervisedRun r(test::scenario(open_ground(kDuration_s, silent_joint_into_walk(joint, walk_s))),
                  "walking");
  walk_with_a_silent_joint(r);
  char what[80];
  std::snprintf(what, sizeof what, "silent %s %.1f s into the walk, support taken up again", joint,
                walk_s);
  EXPECT_LE(max_descent(r, what), 1.0);
  if (held) {
    expect_damped_and_held(r);
  } else {
    expect_damped(r);
  }
}

INSTANTIATE_TEST_SUITE_P(Phases, OpenGroundWalkingSupportLapses,
                         ::testing::Values(SupportLapseCase{"l_ankle_roll", 2.4, true},
                                           SupportLapseCase{"r_hip_yaw", 2.4, true},
                                           SupportLapseCase{"r_ankle_pitch", 1.2, false}));

// The known limit, measured (label long, supervisor_open_ground_dead_drive_sweep): every joint of
// both legs going limp or silent at phases across two strides of the walk. Each case prints its
// descent; each must only be slower than a free fall from standing height.
struct WalkingDeadDriveCase {
  const char* kind;
  std::string joint;
  double walk_s;
};

class OpenGroundDeadDriveWhileWalking : public ::testing::TestWithParam<WalkingDeadDriveCase> {};

TEST_P(OpenGroundDeadDriveWhileWalking, IsNoFreeFall) {
  const WalkingDeadDriveCase& c = GetParam();
  SupervisedRun r(test::scenario(open_ground(
                      kDuration_s, fault_into_walk(c.walk_s, c.kind, "joint: " + c.joint))),
                  "walking");
  walk_to_end(r);
  ASSERT_FALSE(r.supervisor.fault_history().empty());
  char what[96];
  std::snprintf(what, sizeof what, "sweep: %s %s %.1f s into the walk", c.kind, c.joint.c_str(),
                c.walk_s);
  EXPECT_LT(max_descent(r, what), std::sqrt(2.0 * 9.81 * 0.54));
}

std::vector<WalkingDeadDriveCase> walking_dead_drive_cases() {
  std::vector<WalkingDeadDriveCase> v;
  for (const char* kind : {"limp", "silent"}) {
    for (const char* side : {"l_", "r_"}) {
      for (const char* joint :
           {"hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll"}) {
        for (int k = 0; k < 9; ++k) v.push_back({kind, std::string(side) + joint, 1.0 + 0.2 * k});
      }
    }
  }
  return v;
}

// DISABLED_: run only by the long test (--gtest_also_run_disabled_tests).
INSTANTIATE_TEST_SUITE_P(DISABLED_Sweep, OpenGroundDeadDriveWhileWalking,
                         ::testing::ValuesIn(walking_dead_drive_cases()),
                         [](const ::testing::TestParamInfo<WalkingDeadDriveCase>& i) {
                           return std::string(i.param.kind) + "_" + i.param.joint + "_" +
                                  std::to_string(std::lround(10.0 * i.param.walk_s));
                         });

// The same for a bus going down while walking: each bus at the sweep's phases.
class OpenGroundBusDownWhileWalking : public ::testing::TestWithParam<std::pair<int, double>> {};

TEST_P(OpenGroundBusDownWhileWalking, IsNoFreeFall) {
  const auto [bus, walk_s] = GetParam();
  SupervisedRun r(test::scenario(open_ground(kDuration_s)), "walking");
  arm_and_stand(r);
  r.run_until(kWalkStart_s);
  ASSERT_TRUE(r.submit(forward_steps(8)));
  r.run_until(kWalkStart_s + walk_s);
  r.runner.wire(static_cast<std::size_t>(bus)).set_down(true);
  run_to_end(r);
  ASSERT_FALSE(r.supervisor.fault_history().empty());
  char what[96];
  std::snprintf(what, sizeof what, "sweep: bus %s down %.1f s into the walk",
                r.robot.buses[static_cast<std::size_t>(bus)].name.c_str(), walk_s);
  EXPECT_LT(max_descent(r, what), std::sqrt(2.0 * 9.81 * 0.54));
}

std::vector<std::pair<int, double>> bus_down_while_walking_cases() {
  std::vector<std::pair<int, double>> v;
  for (int bus = 0; bus < 4; ++bus) {
    for (int k = 0; k < 9; ++k) v.emplace_back(bus, 1.0 + 0.2 * k);
  }
  return v;
}

INSTANTIATE_TEST_SUITE_P(DISABLED_Sweep, OpenGroundBusDownWhileWalking,
                         ::testing::ValuesIn(bus_down_while_walking_cases()),
                         [](const ::testing::TestParamInfo<std::pair<int, double>>& i) {
                           return "bus" + std::to_string(i.param.first) + "_" +
                                  std::to_string(std::lround(10.0 * i.param.second));
                         });

// A model that is wrong about the CoM (the true torso CoM moved, as by a battery): the weight
// support places its CoP by the CoM corrected with the offset learnt while standing
// (com_offset_estimator.hpp), or the robot drifts off its feet while it is lowered.
struct ModelErrorCase {
  const char* name;
  const char* mismatch;
  double walk_s;  // 0: e-stop standing
};

class OpenGroundModelError : public ::testing::TestWithParam<ModelErrorCase> {};

SupervisedRun::Edit learn_offset(bool on) {
  return [on](RobotConfig& c) {
    if (!on && c.control) c.control->com_offset.offset_max_m = 0.0;
  };
}

double estop_with_model_error(const ModelErrorCase& c, bool learn) {
  SupervisedRun r(test::scenario(open_ground(kDuration_s, c.mismatch)), "walking",
                  learn_offset(learn));
  arm_and_stand(r);
  r.run_until(kWalkStart_s);
  if (c.walk_s > 0.0) {
    EXPECT_TRUE(r.submit(forward_steps(8)));
  }
  r.run_until(kWalkStart_s + std::max(c.walk_s, 0.5));
  EXPECT_TRUE(r.submit(EStopCommand{}));
  run_to_end(r);
  EXPECT_GT(r.supervisor.counters().supported_damping_cycles, 0u);
  return max_descent(r, (std::string(c.name) + (learn ? "" : ", nothing learnt")).c_str());
}

TEST_P(OpenGroundModelError, TheRobotIsLoweredNotDropped) {
  EXPECT_LE(estop_with_model_error(GetParam(), true), 1.0);
}

INSTANTIATE_TEST_SUITE_P(
    Mismatch, OpenGroundModelError,
    ::testing::Values(
        ModelErrorCase{"torso_2cm_forward", "mismatch: {com_offset_m: {torso: [0.02, 0, 0]}}\n",
                       0.0},
        ModelErrorCase{"torso_3cm_back", "mismatch: {com_offset_m: {torso: [-0.03, 0, 0]}}\n", 0.0},
        ModelErrorCase{"torso_3cm_left", "mismatch: {com_offset_m: {torso: [0, 0.03, 0]}}\n", 0.0},
        ModelErrorCase{"torso_4cm_forward", "mismatch: {com_offset_m: {torso: [0.04, 0, 0]}}\n",
                       0.0},
        ModelErrorCase{"torso_20pct_heavier", "mismatch: {mass_scale: {torso: 1.2}}\n", 0.0},
        ModelErrorCase{"torso_2cm_forward_walking",
                       "mismatch: {com_offset_m: {torso: [0.02, 0, 0]}}\n", 1.4},
        ModelErrorCase{"torso_2cm_forward_2cm_right_walking",
                       "mismatch: {com_offset_m: {torso: [0.02, -0.02, 0]}}\n", 2.0}),
    [](const ::testing::TestParamInfo<ModelErrorCase>& i) { return std::string(i.param.name); });

// It earns its place: without the learnt offset the robot with the torso CoM 4 cm forward of the
// model's drifts forward while being lowered and topples (measured 1.17 m/s; 0.49 m/s with it).
TEST(OpenGroundModelError, WithoutTheLearntOffsetTheRobotTopples) {
  EXPECT_GT(
      estop_with_model_error(
          {"torso_4cm_forward", "mismatch: {com_offset_m: {torso: [0.04, 0, 0]}}\n", 0.0}, false),
      1.0);
}

// Each part of the fold earns its place, standing, e-stopped: without closing on the path's
// position the joints stop short of their stops and the robot topples forward once the support
// has gone (measured 0.91 m/s, ending at 0.23 m, against resting folded at 0.33 m); with the
// knees not spread, a torso CoM 3 cm to the left tips it over sideways (1.12 m/s, against 0.47).
TEST(OpenGroundFold, WithoutTrackingTheRobotTopples) {
  SupervisedRun r(test::scenario(open_ground(kDuration_s)), "walking",
                  [](RobotConfig& c) { c.supervisor.lowering_tracking_per_s = 0.0; });
  arm_and_stand(r);
  r.run_until(6.0);
  ASSERT_TRUE(r.submit(EStopCommand{}));
  run_to_end(r);
  EXPECT_GT(max_descent(r, "e-stop standing, no position tracking"), 0.8);
  EXPECT_LT(r.runner.simulator().truth().base_pos_m[2], 0.25);
}

TEST(OpenGroundFold, WithoutSpreadKneesTheRobotTipsSideways) {
  SupervisedRun r(
      test::scenario(open_ground(kDuration_s, "mismatch: {com_offset_m: {torso: [0, 0.03, 0]}}\n")),
      "walking", [](RobotConfig& c) {
        for (const char* j : {"l_hip_roll", "r_hip_roll"}) {
          c.supervisor.lowered_posture_rad[*c.joint_index(j)] =
              std::numeric_limits<double>::quiet_NaN();
        }
      });
  arm_and_stand(r);
  r.run_until(6.0);
  ASSERT_TRUE(r.submit(EStopCommand{}));
  run_to_end(r);
  EXPECT_GT(max_descent(r, "e-stop standing, torso 3 cm left, knees not spread"), 1.0);
}

// The mechanism earns its place: with damping alone (support_fade_s 0) an e-stop 1.4 s into the
// same walk drops the robot (measured 1.27 m/s).
TEST(OpenGroundWalkingEStop, DampingAloneDropsTheWalkingRobot) {
  SupervisedRun r(test::scenario(open_ground(kDuration_s)), "walking",
                  [](RobotConfig& c) { c.supervisor.support_fade_s = 0.0; });
  arm_and_stand(r);
  r.run_until(kWalkStart_s);
  ASSERT_TRUE(r.submit(forward_steps(8)));
  r.run_until(6.9);
  ASSERT_TRUE(r.submit(EStopCommand{}));
  run_to_end(r);
  EXPECT_GT(max_descent(r, "e-stop 1.4 s into the walk, damping alone"), 1.0);
  EXPECT_EQ(r.supervisor.counters().supported_damping_cycles, 0u);
}

// The same lowering at the HIL rig's 250 Hz (robot_hil.yaml) and at 1 kHz on eight buses
// (robot_1khz.yaml): an e-stop standing and one 1.8 s into the walk (measured 0.51 / 0.51 m/s at
// 250 Hz, 0.51 / 0.66 m/s at 1 kHz).
class OpenGroundRates : public ::testing::TestWithParam<const char*> {};

TEST_P(OpenGroundRates, EStopsStandingAndWalkingAreLoweredNotDropped) {
  const std::string robot = std::string("robot: ") + GetParam() + "\n";
  for (const double walk_s : {0.0, 1.8}) {
    SupervisedRun r(test::scenario(open_ground(kDuration_s, robot)), "walking");
    arm_and_stand(r);
    r.run_until(kWalkStart_s);
    if (walk_s > 0.0) {
      ASSERT_TRUE(r.submit(forward_steps(8)));
    }
    r.run_until(kWalkStart_s + std::max(walk_s, 0.5));
    ASSERT_TRUE(r.submit(EStopCommand{}));
    run_to_end(r);
    const std::string what = std::string(GetParam()) + (walk_s > 0.0 ? ", walking" : ", standing");
    EXPECT_LE(max_descent(r, what.c_str()), 1.0);
    EXPECT_GT(r.supervisor.counters().supported_damping_cycles, 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(Configs, OpenGroundRates,
                         ::testing::Values("robot_hil.yaml", "robot_1khz.yaml"));

// The scenario's pushes: one of `impulse_Nspkg` per kg of the model's mass on the pelvis at t_s,
// for 0.1 s, toward dir_deg (0: forward, 90: left).
std::string pelvis_push(double dir_deg, double impulse_Nspkg, double t_s = 6.0) {
  const double mass_kg =
      control::RobotModel::from_urdf_file(test::robots_dir() + "/robot.urdf").total_mass();
  const double f_N = impulse_Nspkg * mass_kg / 0.1;
  const double a = dir_deg * std::numbers::pi / 180.0;
  char push[160];
  std::snprintf(
      push, sizeof push,
      "pushes: [{t_s: %.3f, body: pelvis, force_N: [%.1f, %.1f, 0.0], duration_s: 0.1}]\n", t_s,
      f_N * std::cos(a), f_N * std::sin(a));
  return push;
}

// Known limit (issue 7 line 6): a push far beyond what the balance controller recovers from, 0.1 s
// on the pelvis. The walking controller detects the fall (or a joint whips past its speed limit
// first), the supervisor faults and damps, and its report says the robot was dropped; the robot is
// already falling fast by then.
class OpenGroundPush : public ::testing::TestWithParam<std::pair<double, double>> {};

TEST_P(OpenGroundPush, AFallFromATooLargePushEndsDamped) {
  const auto [dir_deg, impulse_Nspkg] = GetParam();
  SupervisedRun r(test::scenario(open_ground(kDuration_s, pelvis_push(dir_deg, impulse_Nspkg))),
                  "walking");
  arm_and_stand(r);
  run_to_end(r);
  char what[64];
  std::snprintf(what, sizeof what, "push toward %.0f deg, %.2f N*s/kg", dir_deg, impulse_Nspkg);
  const double v = max_descent(r, what);
  EXPECT_TRUE(r.runner.report().fell);
  ASSERT_FALSE(r.supervisor.fault_history().empty());
  EXPECT_EQ(r.supervisor.state(), SupervisorState::kFault);
  EXPECT_LT(v, std::sqrt(2.0 * 9.81 * 0.54));  // slower than a free fall from its height
  expect_damped(r);
  // The firmware's report says the robot was dropped, whatever fault caught the fall first (a
  // knee whipping past its speed limit, as often as the fall detector).
  ASSERT_FALSE(r.supervisor.lowerings().empty());
  const LoweringRecord& lr = r.supervisor.lowerings().back();
  EXPECT_TRUE(lr.dropped);
  EXPECT_TRUE(lr.tipped_over);
  EXPECT_EQ(lr.cause, r.supervisor.fault_history().front().issue);
}

INSTANTIATE_TEST_SUITE_P(Pushes, OpenGroundPush,
                         ::testing::Values(std::pair{0.0, 1.5}, std::pair{180.0, 1.5},
                                           std::pair{90.0, 1.5}, std::pair{45.0, 1.0}));

// No fault, still active, and by the ground truth not fallen and standing at the end.
sim::ScenarioReport expect_recovered(SupervisedRun& r) {
  for (const Finding& f : r.supervisor.fault_history()) {
    ADD_FAILURE() << "fault at " << 1e-9 * static_cast<double>(f.t_ns)
                  << " s: " << describe(f, r.robot);
  }
  EXPECT_EQ(r.supervisor.state(), SupervisorState::kActive);
  sim::ScenarioReport rep = r.runner.report();
  EXPECT_FALSE(rep.fell);
  EXPECT_GT(r.runner.simulator().truth().base_pos_m[2], 0.45);
  return rep;
}

// A push the balance controller recovers from is recovered with the supervisor watching too: no
// fault cuts the recovery short. Each direction at or just under the standing limit the lockstep
// sweep measures without the supervisor (standing_push_test.cpp). Before the walking adapter held
// its joint targets within the joints' speed limits, 7 of these 8 ended in a velocity-limit fault
// (a swing knee past 5.7 rad/s as the recovery step reached out) and the robot was let down.
class OpenGroundPushRecovered : public ::testing::TestWithParam<std::pair<double, double>> {};

TEST_P(OpenGroundPushRecovered, NoFaultCutsTheRecoveryShort) {
  const auto [dir_deg, impulse_Nspkg] = GetParam();
  SupervisedRun r(test::scenario(open_ground(10.0, pelvis_push(dir_deg, impulse_Nspkg))),
                  "walking");
  arm_and_stand(r);
  run_to_end(r);
  const sim::ScenarioReport rep = expect_recovered(r);
  std::printf("push toward %.0f deg, %.2f N*s/kg: fell %s, %zu faults, final pelvis %.3f m\n",
              dir_deg, impulse_Nspkg, rep.fell ? "yes" : "no", r.supervisor.fault_history().size(),
              r.runner.simulator().truth().base_pos_m[2]);
}

INSTANTIATE_TEST_SUITE_P(Pushes, OpenGroundPushRecovered,
                         ::testing::Values(std::pair{0.0, 0.45}, std::pair{45.0, 0.75},
                                           std::pair{90.0, 0.7}, std::pair{135.0, 0.75},
                                           std::pair{180.0, 0.5}, std::pair{225.0, 0.8},
                                           std::pair{270.0, 0.7}, std::pair{315.0, 0.75}));

// The same while walking 0.8 s steps (walk_to_end), with the issue's walking impulse: pushes
// forward, left, back and right at phases across a stride (single and double support). Measured:
// 16 of 16 without a fault; at 0.4 N*s/kg 2 of the 16 fall (the fall detector; before the joint
// speed limit a velocity-limit fault caught the same two first).
struct WalkingPushCase {
  double dir_deg;
  double walk_s;
};

class OpenGroundWalkingPushRecovered : public ::testing::TestWithParam<WalkingPushCase> {};

TEST_P(OpenGroundWalkingPushRecovered, NoFaultCutsTheRecoveryShort) {
  constexpr double kImpulse_Nspkg = 0.3;
  const auto [dir_deg, walk_s] = GetParam();
  SupervisedRun r(test::scenario(open_ground(
                      kDuration_s, pelvis_push(dir_deg, kImpulse_Nspkg, kWalkStart_s + walk_s))),
                  "walking");
  walk_to_end(r);
  const sim::ScenarioReport rep = expect_recovered(r);
  EXPECT_GE(rep.touchdowns, 8u);  // walked on after the push
  std::printf("push toward %.0f deg %.1f s into the walk: fell %s, %zu faults, %llu touchdowns\n",
              dir_deg, walk_s, rep.fell ? "yes" : "no", r.supervisor.fault_history().size(),
              static_cast<unsigned long long>(rep.touchdowns));
}

std::vector<WalkingPushCase> walking_push_cases() {
  std::vector<WalkingPushCase> v;
  for (double dir : {0.0, 90.0, 180.0, 270.0}) {
    for (double ws : {1.0, 1.4, 1.8, 2.2}) v.push_back({dir, ws});
  }
  return v;
}

INSTANTIATE_TEST_SUITE_P(Phases, OpenGroundWalkingPushRecovered,
                         ::testing::ValuesIn(walking_push_cases()));

// Arming a robot folded on open ground is refused, naming the tilt: the ramp to standing goes
// joint by joint and does not balance. Measured before the refusal: damped mid-walk at 6 random
// moments, folded onto its feet (pelvis 0.33-0.36 m, tilted 0.45-0.7 rad), then re-armed: the
// ramp tipped it over every time (the tilt fault 0.4-1.6 s into the ramp, then a fall). Refused,
// it stays damped with no fault, and a re-arm from the gantry (level pelvis) still works
// (SupervisorLockstep.ReArmAfterAFaultRampsToThePostureAgain, the HIL drills). Folded after a
// walking damp the robot later tips forward onto the ground by itself, armed or not (pelvis
// 0.33 -> 0.23 m, about 6 s after the damp): lowered, not dropped.
TEST(OpenGroundReArm, AFoldedRobotIsNotArmed) {
  SupervisedRun r(test::scenario(open_ground(16.0)), "walking");
  arm_and_stand(r);
  r.run_until(5.5);
  ASSERT_TRUE(r.submit(WalkVelocityCommand{0.1, 0.0, 0.0, 4.0}));
  r.run_until(7.0);
  ASSERT_TRUE(r.submit(DampCommand{}));
  r.run_until(12.0);
  ASSERT_EQ(r.supervisor.state(), SupervisorState::kDamping);
  const sim::GroundTruthSample folded = r.runner.simulator().truth();
  ASSERT_TRUE(r.submit(ArmCommand{}));
  r.run_until(13.0);
  EXPECT_EQ(r.supervisor.counters().arms_refused, 1u);
  ASSERT_FALSE(r.supervisor.arm_refusals().empty());
  const Finding& why = r.supervisor.arm_refusals().back();
  EXPECT_EQ(why.issue, Issue::kTilt);
  EXPECT_NEAR(why.limit, r.robot.supervisor.arm_tilt_max_rad, 1e-12);
  EXPECT_GT(why.value, why.limit);
  std::printf("folded: pelvis %.3f m; arming refused: %s\n", folded.base_pos_m[2],
              describe(why, r.robot).c_str());
  EXPECT_EQ(r.supervisor.counters().arms_completed, 1u);
  r.run_to_end();
  EXPECT_EQ(r.supervisor.state(), SupervisorState::kDamping);
  EXPECT_TRUE(r.supervisor.fault_history().empty());
  EXPECT_LE(max_descent(r, "re-arm refused"), 1.0);
}

}  // namespace
}  // namespace stride::firmware
