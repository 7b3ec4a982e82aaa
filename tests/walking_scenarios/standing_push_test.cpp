// Push recovery while standing (issue 7 line 5, COMAN Moro et al. Sec. VI): pushes on the pelvis
// for 0.1 s in 8 directions, judged by the simulator's ground truth (fell? standing at rest at
// the end?), never by the controller's belief.
//
// Label scenario (CI): every direction survives 0.35 N*s/kg of the model's mass, and the robot
// stands again, at rest, before the end; plus the pushes that each mechanism is needed for
// (attitude compliance vs mu = 0, two steps vs single steps only), when one was measured.
// Label long: the limit per direction, the largest impulse such that every impulse below it in
// steps of 0.05 N*s/kg was survived (not fallen), for the shipped config and without each
// mechanism. Measured (lockstep, seed 17, model mass 30.5 kg; re-run after the joint targets were
// held within 0.9 of the joints' speed limits), N*s/kg by direction 0/45/90/135/180/225/270/315
// deg (0 = forward, 90 = left):
//   shipped (mu 0.25, one or two steps)  0.55 0.80 0.75 0.80 0.55 0.85 0.75 0.80
//   mu = 0                               0.55 0.75 0.75 0.85 0.55 0.85 0.75 0.80
//   single steps only                    0.55 0.80 0.75 0.80 0.55 0.85 0.75 0.80
//   no stepping (ankle/DCM stabilizer)   0.55 0.80 0.75 0.80 0.55 0.80 0.75 0.80
// (without the speed limit mu = 0 read 0.45 at 45 deg and 0.75 at 315 deg, the rest the same.)
// Beyond these the fall detector trips (DCM 0.25 m outside the feet) before or during the
// first recovery step: the trigger from Delta_com comes ~0.27 s after a push's onset.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <numbers>
#include <string>

#include "walking_scenario_util.hpp"

namespace stride::walking_test {
namespace {

constexpr double kPushDuration_s = 0.1;
constexpr double kRequired_Nspkg = 0.35;
constexpr double kSweepStep_Nspkg = 0.05;

using Edit = std::function<void(firmware::RobotConfig&)>;

struct PushResult {
  bool fell = false;
  bool at_rest = false;  // standing again at the end: CoM slow, no step in progress
  double impulse_Ns = 0.0;
  double mass_kg = 0.0;
  double min_pelvis_height_m = 0.0;
  std::uint64_t steps = 0;
  std::uint64_t triggers = 0;
  std::uint64_t faults = 0;
  std::array<std::uint64_t, 4> actions{};
  bool damping = false;          // the adapter ended in its damping mode (fault)
  double max_descent_mps = 0.0;  // fastest downward pelvis speed (ground truth)
  double wall_s = 0.0;
};

double model_mass_kg() {
  static const double m = [] {
    WalkRun probe(load("push_stand"));
    return probe.runner->simulator().model().total_mass_kg();
  }();
  return m;
}

// One push of `impulse_Nspkg` (per kg of the model's mass) toward direction_rad (0: forward, +x;
// pi/2: left, +y).
// A second push `second_Nspkg` toward second_direction_rad at second_t_s (0: none): the paper's
// Fig. 2 situation when the first one left the feet l_max apart.
struct SecondPush {
  double t_s = 0.0;
  double direction_rad = 0.0;
  double impulse_Nspkg = 0.0;
};

PushResult push(double direction_rad, double impulse_Nspkg, const Edit& edit = {},
                const SecondPush& second = {}) {
  const auto t0 = std::chrono::steady_clock::now();
  sim::Scenario s = load("push_stand");
  PushResult res;
  res.mass_kg = model_mass_kg();
  res.impulse_Ns = impulse_Nspkg * res.mass_kg;
  const double f = res.impulse_Ns / kPushDuration_s;
  s.pushes.at(0).force_N = {f * std::cos(direction_rad), f * std::sin(direction_rad), 0.0};
  s.pushes.at(0).duration_s = kPushDuration_s;
  if (second.t_s > 0.0) {
    sim::PushSpec p2 = s.pushes.at(0);
    const double f2 = second.impulse_Nspkg * res.mass_kg / kPushDuration_s;
    p2.t_s = second.t_s;
    p2.force_N = {f2 * std::cos(second.direction_rad), f2 * std::sin(second.direction_rad), 0.0};
    s.pushes.push_back(p2);
    s.duration_s = std::max(s.duration_s, second.t_s + 3.5);
  }
  WalkRun run(s, edit);
  // STRIDE_PUSH_VERBOSE=1: the controller's state changes and the recovery decisions.
  static const bool verbose = std::getenv("STRIDE_PUSH_VERBOSE") != nullptr;
  control::WalkingState last_state = control::WalkingState::kStanding;
  std::uint64_t last_triggers = 0;
  const sim::ScenarioReport r = run.run([&](WalkRun& w) {
    if (!verbose) return;
    const control::WalkingController& c = w.walking();
    const std::uint64_t tr = c.stats().recovery_triggers;
    if (tr != last_triggers) {
      const control::SteppingDecision& d = c.last_recovery();
      std::printf("  %.3f s: |d| %.4f m -> %s, P (%.2f, %.2f)\n", w.truth().t_s,
                  c.disturbance_m().norm(), control::to_string(d.action), d.p_m.x(), d.p_m.y());
      last_triggers = tr;
    }
    if (c.state() != last_state) {
      std::printf("  %.3f s: %s, CoM speed %.3f m/s\n", w.truth().t_s,
                  control::to_string(c.state()),
                  std::hypot(w.truth().com_vel_mps[0], w.truth().com_vel_mps[1]));
      last_state = c.state();
    }
  });
  const sim::GroundTruthSample& g = run.truth();
  res.fell = r.fell;
  res.min_pelvis_height_m = r.min_pelvis_height_m;
  res.at_rest = !r.fell && std::hypot(g.com_vel_mps[0], g.com_vel_mps[1]) < 0.05 &&
                g.left.in_contact && g.right.in_contact;
  const control::WalkingStats st = run.walking().stats();
  res.steps = st.steps_taken;
  res.triggers = st.recovery_triggers;
  res.actions = st.recovery_actions;
  res.faults = st.faults;
  res.damping = run.adapter->mode() == firmware::WalkingControllerAdapter::Mode::kDamping;
  res.max_descent_mps = r.max_pelvis_descent_speed_mps;
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "[ push ] dir %5.1f deg, %.2f N*s/kg = %5.2f N*s: fell %s, at rest %s, triggers %llu "
      "(c1 %llu c2 %llu c3 %llu c4 %llu), steps %llu, faults %llu, min pelvis %.3f m, wall %.1f "
      "s, damping %s, max pelvis descent %.2f m/s\n",
      direction_rad * 180.0 / std::numbers::pi, impulse_Nspkg, res.impulse_Ns,
      res.fell ? "yes" : "no", res.at_rest ? "yes" : "no",
      static_cast<unsigned long long>(res.triggers),
      static_cast<unsigned long long>(res.actions[0]),
      static_cast<unsigned long long>(res.actions[1]),
      static_cast<unsigned long long>(res.actions[2]),
      static_cast<unsigned long long>(res.actions[3]), static_cast<unsigned long long>(res.steps),
      static_cast<unsigned long long>(res.faults), res.min_pelvis_height_m, res.wall_s,
      res.damping ? "yes" : "no", res.max_descent_mps);
  return res;
}

double direction(int k) { return k * std::numbers::pi / 4.0; }

class StandingPush : public ::testing::TestWithParam<int> {};

// CI: 0.35 N*s/kg in every direction, survived and standing again at rest.
TEST_P(StandingPush, SurvivesTheRequiredImpulseAndStandsAgain) {
  const PushResult r = push(direction(GetParam()), kRequired_Nspkg);
  EXPECT_FALSE(r.fell);
  EXPECT_TRUE(r.at_rest);
  EXPECT_EQ(r.faults, 0u);
  EXPECT_GT(r.min_pelvis_height_m, 0.4);
}

INSTANTIATE_TEST_SUITE_P(EightDirections, StandingPush, ::testing::Range(0, 8),
                         [](const ::testing::TestParamInfo<int>& i) {
                           return "deg" + std::to_string(i.param * 45);
                         });

// The paper's Fig. 2: a lateral push leaves the feet l_max apart (one step of the left foot
// out), a second push the same way finds the left foot unable to step further out: two steps
// (right foot in, then left foot out) recover it, single steps only do not. Measured (seed 17),
// with the joint targets held within 0.9 of the joints' speed limits (walking_controller_adapter):
// first push 0.5 N*s/kg, the second 1 s later: two steps survive 0.8 and 0.9 N*s/kg (c1 then
// c4), single steps only fall in both; at 0.7 both survive, at 0.85 and 1.0 both fall (the
// margin is thin: one impulse between two survived ones is not). After a first push
// of 0.35 N*s/kg single steps survive every second push that two steps survive (0.7-0.9, 0.3,
// 0.7 or 1.0 s later). Before the speed limit the single steps' fall at 0.75 N*s/kg after 0.35
// was a swing knee whipping past its 5.7 rad/s.
TEST(StandingPushMechanism, SecondLateralPushWithFeetLmaxApartNeedsTwoSteps) {
  const double left = std::numbers::pi / 2.0;
  constexpr double kFirst_Nspkg = 0.5;
  const SecondPush second{7.0, left, 0.80};
  const PushResult two = push(left, kFirst_Nspkg, {}, second);
  EXPECT_FALSE(two.fell);
  EXPECT_TRUE(two.at_rest);
  EXPECT_EQ(two.actions[0], 1u);  // c1: the left foot out to l_max
  EXPECT_EQ(two.actions[3], 1u);  // c4: right in, left out
  const PushResult single = push(
      left, kFirst_Nspkg,
      [](firmware::RobotConfig& c) {
        c.control->walking.stepping_strategy.two_steps_enabled = false;
      },
      second);
  EXPECT_TRUE(single.fell);
  EXPECT_EQ(single.actions[2] + single.actions[3], 0u);
}

// Compliant attitude control (COMAN A3) earns its place: a diagonal push of 0.80 N*s/kg toward
// the front left is survived with the shipped mu (one left step) and not with mu = 0 (the same
// step, and the robot falls). Measured (seed 17): both survive 0.75. Before the joint targets
// were held within the speed limits, mu = 0 fell from 0.50 (two steps, a knee past its limit).
TEST(StandingPushMechanism, DiagonalPushNeedsAttitudeCompliance) {
  const double dir = std::numbers::pi / 4.0;
  const PushResult on = push(dir, 0.80);
  EXPECT_FALSE(on.fell);
  EXPECT_TRUE(on.at_rest);
  const PushResult off = push(
      dir, 0.80, [](firmware::RobotConfig& c) { c.control->walking.attitude_compliance.mu = 0.0; });
  EXPECT_TRUE(off.fell);
}

// Safety (issue 7 line 6): a push far beyond recovery ends in the controller's fault state and
// the firmware's damping mode, judged by the ground truth (fell) and the adapter's mode; the
// pelvis comes down slower than in free fall from its height (measured ~2 m/s against 3.2 m/s).
TEST(StandingPushMechanism, TooLargeAPushEndsInTheFaultStateDamped) {
  const PushResult r = push(0.0, 1.5);
  EXPECT_TRUE(r.fell);
  EXPECT_GE(r.faults, 1u);
  EXPECT_TRUE(r.damping);
  EXPECT_LT(r.max_descent_mps, std::sqrt(2.0 * 9.81 * 0.52));
}

// The limit of one direction: the largest impulse with every impulse below it (0.05 N*s/kg
// steps) survived.
double limit_Nspkg(int k, const Edit& edit, const char* label) {
  // Survived = did not fall (ground truth); still stepping at the end is printed, not judged.
  const double last = survived_limit(kSweepStep_Nspkg, 3.0,
                                     [&](double j) { return !push(direction(k), j, edit).fell; });
  std::printf("[ limit ] %s: dir %d deg: %.2f N*s/kg = %.2f N*s\n", label, k * 45, last,
              last * model_mass_kg());
  return last;
}

class StandingPushLimit : public ::testing::TestWithParam<int> {};

TEST_P(StandingPushLimit, Shipped) {
  EXPECT_GE(limit_Nspkg(GetParam(), {}, "shipped"), kRequired_Nspkg);
}

TEST_P(StandingPushLimit, WithoutAttitudeCompliance) {
  limit_Nspkg(
      GetParam(), [](firmware::RobotConfig& c) { c.control->walking.attitude_compliance.mu = 0.0; },
      "mu 0");
}

TEST_P(StandingPushLimit, SingleStepsOnly) {
  limit_Nspkg(
      GetParam(),
      [](firmware::RobotConfig& c) {
        c.control->walking.stepping_strategy.two_steps_enabled = false;
      },
      "single steps only");
}

TEST_P(StandingPushLimit, WithoutStepping) {
  limit_Nspkg(
      GetParam(), [](firmware::RobotConfig& c) { c.control->walking.disturbance.enabled = false; },
      "no stepping");
}

INSTANTIATE_TEST_SUITE_P(EightDirections, StandingPushLimit, ::testing::Range(0, 8),
                         [](const ::testing::TestParamInfo<int>& i) {
                           return "deg" + std::to_string(i.param * 45);
                         });

// Developer probe (disabled; --gtest_also_run_disabled_tests): one push from the environment,
// STRIDE_PUSH_DIR_DEG, STRIDE_PUSH_NSPKG, STRIDE_PUSH_MU, STRIDE_PUSH_STEPPING (0/1),
// STRIDE_PUSH_TWO_STEPS (0/1); a second push STRIDE_PUSH2_T_S, STRIDE_PUSH2_DIR_DEG,
// STRIDE_PUSH2_NSPKG.
TEST(StandingPushProbe, DISABLED_OnePushFromTheEnvironment) {
  const auto env = [](const char* k, double def) {
    const char* v = std::getenv(k);
    return v ? std::atof(v) : def;
  };
  const double mu = env("STRIDE_PUSH_MU", -1.0);
  const bool stepping = env("STRIDE_PUSH_STEPPING", 1.0) != 0.0;
  const bool two = env("STRIDE_PUSH_TWO_STEPS", 1.0) != 0.0;
  const double deg = std::numbers::pi / 180.0;
  push(env("STRIDE_PUSH_DIR_DEG", 0.0) * deg, env("STRIDE_PUSH_NSPKG", kRequired_Nspkg),
       [&](firmware::RobotConfig& c) {
         if (mu >= 0.0) c.control->walking.attitude_compliance.mu = mu;
         c.control->walking.disturbance.enabled = stepping;
         c.control->walking.stepping_strategy.two_steps_enabled = two;
       },
       {env("STRIDE_PUSH2_T_S", 0.0), env("STRIDE_PUSH2_DIR_DEG", 0.0) * deg,
        env("STRIDE_PUSH2_NSPKG", 0.0)});
}

// Developer probe (disabled): a walking scenario (STRIDE_WALK_SCENARIO, default brisk_walk) with
// mu from STRIDE_PUSH_MU: does attitude compliance change the walk? Prints the report line.
TEST(StandingPushProbe, DISABLED_WalkWithMu) {
  const char* name = std::getenv("STRIDE_WALK_SCENARIO");
  const char* mu = std::getenv("STRIDE_PUSH_MU");
  WalkRun run(load(name ? name : "brisk_walk"), [&](firmware::RobotConfig& c) {
    if (mu) c.control->walking.attitude_compliance.mu = std::atof(mu);
  });
  const sim::ScenarioReport r = run.run();
  print(r);
  const control::WalkingStats st = run.walking().stats();
  std::printf("[ walk ] mu %.2f: DCM error RMS %.4f m max %.4f m, recovery triggers %llu\n",
              run.walking().params().attitude_compliance.mu, st.dcm_error_rms_m, st.dcm_error_max_m,
              static_cast<unsigned long long>(st.recovery_triggers));
}

}  // namespace
}  // namespace stride::walking_test
