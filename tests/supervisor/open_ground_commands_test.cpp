// Walking commands that replace the plan mid-walk (label `scenario`): an operator or planner renews
// or changes the walk at any moment, and the robot walks on. The supervisor in lockstep with MuJoCo
// and the walking controller, as `stride` runs them, on open ground; judged by the simulator's
// ground truth (did it fall, did it walk the new command), not by the controller.
//
// What protects it (WalkingController::committed_lead): in double support the weight is already
// shifting onto the stance foot for the front step's liftoff, so a new velocity or goal plan lifts
// that same foot first, and an explicit plan that starts with the other foot follows the step
// about to lift; in single support the new plan starts with the foot not swinging. Before, a plan
// led with the foot on the side of the motion whatever the phase: the same velocity command sent
// again in the double support before a right step lifted the left foot, loaded, and the robot
// fell (walking 0.1 m/s, resent every 0.02-0.05 s over two strides: 14 of 69 phases fell, all in
// those double supports; random walks of velocity and goal commands, 16 seeds: 5 fell, each
// within 0.5 s of a command).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "random_commands.hpp"
#include "stride/control/robot_model.hpp"
#include "supervised_run.hpp"

namespace stride::firmware {
namespace {

using test::arm_and_stand;
using test::SupervisedRun;

constexpr double kWalkStart_s = 5.5;
constexpr double kDuration_s = 14.0;

enum class Renewal { kSameVelocity, kTurning, kGoal, kFootsteps };

const char* to_string(Renewal k) {
  switch (k) {
    case Renewal::kSameVelocity:
      return "the same velocity";
    case Renewal::kTurning:
      return "a turning, sideways velocity";
    case Renewal::kGoal:
      return "a goal";
    case Renewal::kFootsteps:
      return "a footstep plan";
  }
  return "?";
}

struct RenewalCase {
  Renewal kind;
  double after_s;  // after the first command, which starts the walk at kWalkStart_s
};

// Forward from wherever the pelvis stands now: four steps of 0.1 m, `first` foot first, then
// together.
FootstepPlanCommand steps_ahead_of(const sim::GroundTruthSample& t, Side first) {
  FootstepPlanCommand p;
  const double x0 = t.base_pos_m[0];
  const double y0 = t.base_pos_m[1];
  for (std::size_t i = 0; i < 5; ++i) {
    const bool left = (i % 2 == 0) == (first == Side::kLeft);
    p.steps[i].side = left ? Side::kLeft : Side::kRight;
    p.steps[i].world_sole = {x0 + 0.1 * static_cast<double>(std::min<std::size_t>(i + 1, 4)),
                             y0 + (left ? 0.10 : -0.10), 0.0};
  }
  p.num_steps = 5;
  return p;
}

class OpenGroundRenewedCommand : public ::testing::TestWithParam<RenewalCase> {};

TEST_P(OpenGroundRenewedCommand, AtAnyPhaseTheRobotWalksOn) {
  const auto [kind, after_s] = GetParam();
  SupervisedRun r(test::scenario(test::gantry_yaml(kDuration_s, 5, 0.05)), "walking");
  arm_and_stand(r);
  r.run_until(kWalkStart_s);
  const WalkVelocityCommand first{0.1, 0.0, 0.0, 2.0};
  ASSERT_TRUE(r.submit(first));
  r.run_until(kWalkStart_s + after_s);
  const sim::GroundTruthSample at = r.runner.simulator().truth();
  // What the second command asks for: how far the pelvis must have gone from where it was.
  double want_x_m = 0.0;
  double want_y_m = 0.0;
  switch (kind) {
    case Renewal::kSameVelocity:
      ASSERT_TRUE(r.submit(first));
      want_x_m = 0.1;
      break;
    case Renewal::kTurning:
      ASSERT_TRUE(r.submit(WalkVelocityCommand{0.0, 0.08, 0.4, 2.0}));
      want_y_m = 0.08;
      break;
    case Renewal::kGoal: {
      GoalCommand g;
      g.world_goal = {at.base_pos_m[0] + 0.5, at.base_pos_m[1] - 0.2, -0.3};
      ASSERT_TRUE(r.submit(g));
      want_x_m = 0.35;
      want_y_m = -0.1;
      break;
    }
    case Renewal::kFootsteps: {
      // Refused while the left foot swings (its step is kept, and it cannot lift again as it
      // lands), with the reason; the operator then starts with the right foot.
      ASSERT_TRUE(r.submit(steps_ahead_of(at, Side::kLeft)));
      const std::uint64_t rejected = r.supervisor.counters().commands_rejected;
      SupervisorEvent e;
      while (r.supervisor.events().pop(e)) {
      }
      r.step();  // the cycle hands the plan to the walking controller
      if (r.supervisor.counters().commands_rejected > rejected) {
        std::string reason;
        while (r.supervisor.events().pop(e)) {
          if (e.type == EventType::kCommandRejected && e.reason != nullptr) reason = e.reason;
        }
        EXPECT_NE(reason.find("swinging"), std::string::npos) << reason;
        ASSERT_TRUE(r.submit(steps_ahead_of(at, Side::kRight)));
      }
      want_x_m = 0.25;
      break;
    }
  }
  r.run_to_end();
  const sim::ScenarioReport rep = r.runner.report();
  const sim::GroundTruthSample& end = r.runner.simulator().truth();
  std::printf("%s %.2f s into the walk: fell %s, %zu faults, pelvis moved (%+.3f, %+.3f) m\n",
              to_string(kind), after_s, rep.fell ? "yes" : "no",
              r.supervisor.fault_history().size(), end.base_pos_m[0] - at.base_pos_m[0],
              end.base_pos_m[1] - at.base_pos_m[1]);
  EXPECT_FALSE(rep.fell);
  for (const Finding& f : r.supervisor.fault_history()) {
    ADD_FAILURE() << "fault at " << 1e-9 * static_cast<double>(f.t_ns)
                  << " s: " << describe(f, r.robot);
  }
  EXPECT_EQ(r.supervisor.state(), SupervisorState::kActive);
  EXPECT_GT(end.base_pos_m[2], 0.45);  // standing
  // It walked the new command (in the direction asked, at least half as far).
  if (want_x_m != 0.0) {
    EXPECT_GT((end.base_pos_m[0] - at.base_pos_m[0]) / want_x_m, 0.5);
  }
  if (want_y_m != 0.0) {
    EXPECT_GT((end.base_pos_m[1] - at.base_pos_m[1]) / want_y_m, 0.5);
  }
}

// Two strides of 0.8 s steps from the walk's second step on (its double support begins 1.2 s in):
// single and double support before either foot's liftoff. The same velocity every 0.1 s, the
// other commands every 0.2 s (each double support is 0.2 s long, and is hit once per stride).
std::vector<RenewalCase> renewal_cases() {
  std::vector<RenewalCase> v;
  v.reserve(16 + 3 * 8);
  for (int k = 0; k < 16; ++k) v.push_back({Renewal::kSameVelocity, 1.15 + 0.1 * k});
  for (Renewal kind : {Renewal::kTurning, Renewal::kGoal, Renewal::kFootsteps}) {
    for (int k = 0; k < 8; ++k) v.push_back({kind, 1.25 + 0.2 * k});
  }
  return v;
}

INSTANTIATE_TEST_SUITE_P(Phases, OpenGroundRenewedCommand, ::testing::ValuesIn(renewal_cases()));

// Walks no test wrote by hand: per seed, a sequence of velocity commands (forward, backward,
// sideways, turning, for 1.5-4 s each) and goals (up to 1.5 m and 1.5 rad away), each sent when
// the previous one's time is up, whatever the phase of the walk, and one push of 0.25 N*s/kg on
// the pelvis at a random moment and direction; then stand. Judged by the ground truth.
class OpenGroundRandomCommands : public ::testing::TestWithParam<int> {};

TEST_P(OpenGroundRandomCommands, TheRobotWalksThemAllWithoutFalling) {
  std::mt19937 rng(static_cast<std::mt19937::result_type>(GetParam()));
  auto uniform = [&rng](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  constexpr double kPush_Nspkg = 0.25;
  constexpr double kEnd_s = 17.0;
  const double push_t_s = uniform(7.0, 16.0);
  const double push_rad = uniform(0.0, 2.0 * std::numbers::pi);
  static const double mass_kg =
      control::RobotModel::from_urdf_file(test::robots_dir() + "/robot.urdf").total_mass();
  const double f_N = kPush_Nspkg * mass_kg / 0.1;  // over the push's 0.1 s
  char push[160];
  std::snprintf(
      push, sizeof push,
      "pushes: [{t_s: %.3f, body: pelvis, force_N: [%.1f, %.1f, 0.0], duration_s: 0.1}]\n",
      push_t_s, f_N * std::cos(push_rad), f_N * std::sin(push_rad));
  SupervisedRun r(test::scenario(test::gantry_yaml(kEnd_s + 5.0, 5, 0.05, push)), "walking");
  arm_and_stand(r);
  const std::string sent = test::send_random_commands(r, rng, kWalkStart_s, kEnd_s);
  ASSERT_TRUE(r.submit(StandCommand{}));
  r.run_to_end();
  const sim::ScenarioReport rep = r.runner.report();
  std::printf("seed %d, push toward %.0f deg at %.2f s:%s fell %s, %llu touchdowns\n", GetParam(),
              push_rad * 180.0 / std::numbers::pi, push_t_s, sent.c_str(), rep.fell ? "yes" : "no",
              static_cast<unsigned long long>(rep.touchdowns));
  EXPECT_FALSE(rep.fell) << sent;
  for (const Finding& f : r.supervisor.fault_history()) {
    ADD_FAILURE() << "fault at " << 1e-9 * static_cast<double>(f.t_ns)
                  << " s: " << describe(f, r.robot) << " after" << sent;
  }
  EXPECT_EQ(r.supervisor.state(), SupervisorState::kActive);
  EXPECT_GT(r.runner.simulator().truth().base_pos_m[2], 0.45);  // standing at the end
  EXPECT_GE(rep.touchdowns, 8u);                                // it walked
}

INSTANTIATE_TEST_SUITE_P(Seeds, OpenGroundRandomCommands, ::testing::Range(1, 13));

// Goals no test wrote by hand, each from standing: 0.3-2.5 m away in any direction, any final
// heading, with a drift of up to 1 cm a step forward and sideways and 0.006 rad a step in yaw,
// the localization of paper 001 (16 Hz, 1 cm / 0.01 rad noise, 5 % outliers, 50 ms latency).
// By the ground truth the pelvis ends within 3 cm and 0.03 rad of the goal. Measured, these 8
// seeds: 0.002-0.012 m (mean 0.007). Before the final corrective pairs were sized by the stepping
// limits instead of the walking bound per two steps, and before a walking correction that moved a
// step out of those limits was halved instead of refused: 0.006-0.133 m (mean 0.029), seeds 5
// and 6 beyond 3 cm (the bound let each pair undo only what its own drift did not take back).
class OpenGroundRandomGoals : public ::testing::TestWithParam<int> {};

TEST_P(OpenGroundRandomGoals, TheRobotArrivesWhereItWasSent) {
  std::mt19937 rng(static_cast<std::mt19937::result_type>(GetParam()));
  auto uniform = [&rng](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  const double distance_m = uniform(0.3, 2.5);
  const double direction_rad = uniform(-std::numbers::pi, std::numbers::pi);
  const double heading_rad = uniform(-3.1, 3.1);
  char extra[320];
  std::snprintf(extra, sizeof extra,
                "localization: {frame: pelvis, rate_hz: 16, noise_m: 0.01, noise_rad: 0.01, "
                "outlier_rate: 0.05, latency_s: 0.05}\n"
                "drift: {per_step_m: [%.4f, %.4f], per_step_rad: %.4f}\n",
                uniform(0.0, 0.01), uniform(-0.01, 0.01), uniform(-0.006, 0.006));
  SupervisedRun r(test::scenario(test::gantry_yaml(60.0, 5, 0.05, extra)), "walking");
  arm_and_stand(r);
  r.run_until(kWalkStart_s);
  const auto& p = r.runner.simulator().truth().base_pos_m;
  GoalCommand g;
  g.world_goal = {p[0] + distance_m * std::cos(direction_rad),
                  p[1] + distance_m * std::sin(direction_rad), heading_rad};
  ASSERT_TRUE(r.submit(g));
  r.run_to_end();
  const sim::ScenarioReport rep = r.runner.report();
  const sim::GroundTruthSample& end = r.runner.simulator().truth();
  const double error_m =
      std::hypot(end.base_pos_m[0] - g.world_goal.x_m, end.base_pos_m[1] - g.world_goal.y_m);
  const double yaw_error_rad = std::remainder(end.yaw_rad - heading_rad, 2.0 * std::numbers::pi);
  std::printf(
      "seed %d: goal %.2f m toward %+.2f rad, heading %+.2f rad: %s, error %.3f m, %+.3f "
      "rad, %llu touchdowns\n",
      GetParam(), distance_m, direction_rad, heading_rad, rep.fell ? "fell" : "standing", error_m,
      yaw_error_rad, static_cast<unsigned long long>(rep.touchdowns));
  EXPECT_FALSE(rep.fell);
  EXPECT_TRUE(r.supervisor.fault_history().empty());
  EXPECT_LT(error_m, 0.03);
  EXPECT_LT(std::abs(yaw_error_rad), 0.03);
}

INSTANTIATE_TEST_SUITE_P(Seeds, OpenGroundRandomGoals, ::testing::Range(1, 9));

}  // namespace
}  // namespace stride::firmware
