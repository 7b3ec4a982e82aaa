// Push recovery while walking (issue 7 line 5): pushes on the pelvis for 0.1 s during a straight
// walk at 0.8 s steps (0.2 s double support, 0.6 s single support; scenarios/push_walk.yaml),
// judged by the simulator's ground truth (fell? standing at rest at the end?), never by the
// controller's belief. The recovery is the walking controller's: DCM tracking (dcm_stabilizer)
// and step adjustment of the swing foot (ESCHER, Hopkins et al. 2015, Sec. IV-D, Eq. 5).
//
// A case is a direction (left +y, right -y, forward +x, backward -x), a phase and a swing foot:
// - mid-swing: the push is centred on the middle of swing kSwingIndex (left foot swinging, right
//   stance) or kSwingIndex + 1 (right foot swinging, left stance), between the ground-truth
//   liftoff and touchdown of that foot;
// - double support: centred on the middle of the double support before that swing (the foot named
//   is the trailing one, about to lift off).
// Towards / away from the stance foot: in a left swing (right stance) a push to the right is
// towards the stance foot, one to the left away from it (toward the swing foot's side); in a
// right swing the reverse. The phase instants come from the ground truth of the same walk without
// a push (deterministic for the seed: the pushed run is that walk up to the push).
//
// Label scenario (CI): every case survives 0.3 N*s/kg of the model's mass and the robot stands
// again, at rest, by the end, without a fault; plus a push that only step adjustment survives.
// Label long: the limit per case, the largest impulse such that every impulse below it in steps
// of 0.05 N*s/kg was survived (not fallen), shipped and without step adjustment. Measured
// (lockstep, seed 13, model mass 30.5 kg; re-run after the standing attitude hand-over of
// 8ee5941: push onsets 7.969 s (left swing) / 8.825 s (right) in mid-swing, 7.541 s / 8.397 s in
// double support), N*s/kg (N*s), shipped | step adjustment off:
//   case (swinging / trailing foot)            mid-swing                double support
//   left,  left foot  (away from stance)   0.35 (10.7) | 0.30 (9.2)   0.55 (16.8) | 0.55 (16.8)
//   left,  right foot (towards stance)     0.35 (10.7) | 0.35 (10.7)  0.35 (10.7) | 0.35 (10.7)
//   right, left foot  (towards stance)     0.35 (10.7) | 0.35 (10.7)  0.35 (10.7) | 0.35 (10.7)
//   right, right foot (away from stance)   0.35 (10.7) | 0.30 (9.2)   0.55 (16.8) | 0.55 (16.8)
//   forward,  left foot                    0.55 (16.8) | 0.60 (18.3)  0.60 (18.3) | 0.60 (18.3)
//   forward,  right foot                   0.55 (16.8) | 0.55 (16.8)  0.60 (18.3) | 0.60 (18.3)
//   backward, left foot                    0.75 (22.9) | 0.60 (18.3)  0.80 (24.4) | 0.80 (24.4)
//   backward, right foot                   0.75 (22.9) | 0.60 (18.3)  0.80 (24.4) | 0.80 (24.4)
// Step adjustment earns its place in mid-swing (away from the stance foot, backward); in double
// support it no longer changes a limit (before the hand-over it added 0.05 in five cases).
// (In double support "towards / away" names the foot that stands in the single support after
// it.) Why lateral pushes in mid-swing end at 0.35-0.40: with 0.6 s of single support the lateral
// DCM offset grows by exp(omega T) ~ 14 per step (omega = 4.4 /s). Away from the stance foot,
// the DCM error leaves the 0.05 m deadband ~0.08 s after the push's onset and the swing foot,
// pushed toward the ground by the roll, lands early (the FSM's early touchdown after 70 % of
// the swing) ~0.15 s later, moved out by 2 cm of the 5 cm asked for; the next steps cannot
// catch up (probe: with the early touchdown at 95 % of the swing 0.40 is survived, 0.50 not;
// a 0.03 m deadband also survives 0.40 but adjusts the undisturbed walk's steps). Towards the
// stance foot the swing foot can only come in to min_width_m, and the DCM then runs away over the
// old stance foot during the next single support. A later fall detector (max_dcm_distance_m 0.35)
// saves none of them. Forward, the adjustment is clamped by max_forward_m (0.25 m, the nominal step
// is 0.20 m) at 5 cm.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "walking_scenario_util.hpp"

namespace stride::walking_test {
namespace {

constexpr double kPushDuration_s = 0.1;
constexpr double kRequired_Nspkg = 0.3;
constexpr double kSweepStep_Nspkg = 0.05;
// The 7th swing of the walk (0-based 6: a left one, the gait long settled; 8 steps remain).
constexpr int kSwingIndex = 6;

using Edit = std::function<void(firmware::RobotConfig&)>;

enum class Dir { kLeft, kRight, kForward, kBackward };
enum class Phase { kMidSwing, kDoubleSupport };
enum class Foot { kLeft, kRight };  // the swinging (mid-swing) or trailing (double support) foot

struct Case {
  Dir dir;
  Phase phase;
  Foot swing;
};

const char* name(Dir d) {
  switch (d) {
    case Dir::kLeft:
      return "left";
    case Dir::kRight:
      return "right";
    case Dir::kForward:
      return "forward";
    case Dir::kBackward:
      return "backward";
  }
  return "?";
}

std::string name(const Case& c) {
  return std::string(name(c.dir)) + (c.phase == Phase::kMidSwing ? "_midswing_" : "_double_") +
         (c.swing == Foot::kLeft ? "leftswing" : "rightswing");
}

// gtest prints the parameter by name, not as bytes.
void PrintTo(const Case& c, std::ostream* os) { *os << name(c); }

// What a lateral push is relative to the stance foot (the foot not swinging).
const char* relation(const Case& c) {
  if (c.dir != Dir::kLeft && c.dir != Dir::kRight) return "";
  const bool towards_swing_side = (c.dir == Dir::kLeft) == (c.swing == Foot::kLeft);
  return towards_swing_side ? " (away from the stance foot)" : " (towards the stance foot)";
}

std::array<double, 2> unit(Dir d) {
  switch (d) {
    case Dir::kLeft:
      return {0.0, 1.0};
    case Dir::kRight:
      return {0.0, -1.0};
    case Dir::kForward:
      return {1.0, 0.0};
    case Dir::kBackward:
      return {-1.0, 0.0};
  }
  return {0.0, 0.0};
}

// One swing of the undisturbed walk, by the ground truth's contact (with its hysteresis).
struct Swing {
  Foot foot;
  double liftoff_s;
  double touchdown_s;
};

struct Reference {
  double mass_kg = 0.0;
  std::vector<Swing> swings;
};

// The undisturbed walk once per process: the model's mass and the swings' instants.
const Reference& reference() {
  static const Reference ref = [] {
    sim::Scenario s = load("push_walk");
    s.pushes.clear();
    WalkRun run(s);
    Reference r;
    r.mass_kg = run.runner->simulator().model().total_mass_kg();
    std::array<bool, 2> contact{true, true};
    std::array<double, 2> liftoff{};
    run.run([&](WalkRun& w) {
      const sim::GroundTruthSample& g = w.truth();
      const std::array<bool, 2> now{g.left.in_contact, g.right.in_contact};
      for (int i = 0; i < 2; ++i) {
        if (contact[i] && !now[i]) liftoff[i] = g.t_s;
        if (!contact[i] && now[i]) {
          r.swings.push_back({i == 0 ? Foot::kLeft : Foot::kRight, liftoff[i], g.t_s});
        }
      }
      contact = now;
    });
    // Contact flickers for a few ms at a liftoff or touchdown (the contact hysteresis is in
    // force, not time): airborne spells of one foot less than kBounce_s apart are one swing.
    constexpr double kBounce_s = 0.05;
    std::vector<Swing> merged;
    for (const Swing& sw : r.swings) {
      auto last = std::find_if(merged.rbegin(), merged.rend(),
                               [&](const Swing& m) { return m.foot == sw.foot; });
      if (last != merged.rend() && sw.liftoff_s - last->touchdown_s < kBounce_s) {
        last->touchdown_s = sw.touchdown_s;
      } else {
        merged.push_back(sw);
      }
    }
    r.swings = merged;
    std::printf("[ reference ] mass %.2f kg, %zu swings:", r.mass_kg, r.swings.size());
    for (const Swing& sw : r.swings) {
      std::printf(" %c %.3f-%.3f", sw.foot == Foot::kLeft ? 'L' : 'R', sw.liftoff_s,
                  sw.touchdown_s);
    }
    std::printf("\n");
    return r;
  }();
  return ref;
}

// The centre of the case's phase (s): mid-swing, or the middle of the double support before it.
double phase_centre_s(const Case& c) {
  const Reference& ref = reference();
  const int i = kSwingIndex + (c.swing == Foot::kLeft ? 0 : 1);
  EXPECT_LT(i, static_cast<int>(ref.swings.size()));
  const Swing& sw = ref.swings.at(i);
  EXPECT_TRUE(sw.foot == c.swing) << "the walk's swings do not alternate as planned";
  if (c.phase == Phase::kMidSwing) return 0.5 * (sw.liftoff_s + sw.touchdown_s);
  return 0.5 * (ref.swings.at(i - 1).touchdown_s + sw.liftoff_s);
}

struct PushResult {
  bool fell = false;
  bool at_rest = false;  // standing again at the end: CoM slow, both feet down, standing state
  double impulse_Ns = 0.0;
  double t_s = 0.0;  // push onset
  double min_pelvis_height_m = 0.0;
  std::uint64_t steps = 0;
  std::uint64_t adjustments = 0;
  std::uint64_t faults = 0;
  double max_adjustment_m = 0.0;
  double dcm_error_max_m = 0.0;
  double wall_s = 0.0;
};

PushResult push(const Case& c, double impulse_Nspkg, const Edit& edit = {}) {
  const auto t0 = std::chrono::steady_clock::now();
  const Reference& ref = reference();
  sim::Scenario s = load("push_walk");
  PushResult res;
  res.impulse_Ns = impulse_Nspkg * ref.mass_kg;
  res.t_s = phase_centre_s(c) - 0.5 * kPushDuration_s;
  const double f_N = res.impulse_Ns / kPushDuration_s;
  const std::array<double, 2> u = unit(c.dir);
  s.pushes = {{res.t_s, "pelvis", {f_N * u[0], f_N * u[1], 0.0}, kPushDuration_s}};
  WalkRun run(s, edit);
  // STRIDE_PUSH_VERBOSE=1: the controller's state changes after the push.
  static const bool verbose = std::getenv("STRIDE_PUSH_VERBOSE") != nullptr;
  control::WalkingState last_state = control::WalkingState::kStanding;
  std::uint64_t last_adjustments = 0;
  const sim::ScenarioReport r = run.run([&](WalkRun& w) {
    if (!verbose || w.truth().t_s < res.t_s - 0.5) return;
    const control::WalkingController& wc = w.walking();
    const control::WalkingStats st = wc.stats();
    if (wc.state() != last_state || st.step_adjustments != last_adjustments) {
      const sim::GroundTruthSample& g = w.truth();
      std::printf(
          "  %.3f s: %s, adjustments %llu (largest %.3f m), DCM error max %.3f m, truth DCM "
          "(%.3f, %.3f), L (%.3f, %.3f)%s R (%.3f, %.3f)%s\n",
          g.t_s, control::to_string(wc.state()),
          static_cast<unsigned long long>(st.step_adjustments), st.step_adjustment_max_m,
          st.dcm_error_max_m, g.dcm_m[0], g.dcm_m[1], g.left.sole_pos_m[0], g.left.sole_pos_m[1],
          g.left.in_contact ? "*" : "", g.right.sole_pos_m[0], g.right.sole_pos_m[1],
          g.right.in_contact ? "*" : "");
      last_state = wc.state();
      last_adjustments = st.step_adjustments;
    }
  });
  const sim::GroundTruthSample& g = run.truth();
  res.fell = r.fell;
  res.min_pelvis_height_m = r.min_pelvis_height_m;
  res.at_rest = !r.fell && std::hypot(g.com_vel_mps[0], g.com_vel_mps[1]) < 0.05 &&
                g.left.in_contact && g.right.in_contact &&
                run.walking().state() == control::WalkingState::kStanding;
  const control::WalkingStats st = run.walking().stats();
  res.steps = st.steps_taken;
  res.adjustments = st.step_adjustments;
  res.faults = st.faults;
  res.max_adjustment_m = st.step_adjustment_max_m;
  res.dcm_error_max_m = st.dcm_error_max_m;
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "[ push ] %s%s at %.3f s, %.2f N*s/kg = %5.2f N*s: fell %s%s, at rest %s, steps %llu, "
      "adjusted swings %llu (largest %.3f m), DCM error max %.3f m, faults %llu, min pelvis "
      "%.3f m, wall %.1f s\n",
      name(c).c_str(), relation(c), res.t_s, impulse_Nspkg, res.impulse_Ns, res.fell ? "yes" : "no",
      r.fell ? (" at " + std::to_string(r.fell_at_s.value_or(-1.0)) + " s").c_str() : "",
      res.at_rest ? "yes" : "no", static_cast<unsigned long long>(res.steps),
      static_cast<unsigned long long>(res.adjustments), res.max_adjustment_m, res.dcm_error_max_m,
      static_cast<unsigned long long>(res.faults), res.min_pelvis_height_m, res.wall_s);
  return res;
}

std::vector<Case> all_cases() {
  std::vector<Case> v;
  for (Phase p : {Phase::kMidSwing, Phase::kDoubleSupport}) {
    for (Dir d : {Dir::kLeft, Dir::kRight, Dir::kForward, Dir::kBackward}) {
      for (Foot f : {Foot::kLeft, Foot::kRight}) v.push_back({d, p, f});
    }
  }
  return v;
}

std::string case_name(const ::testing::TestParamInfo<Case>& i) { return name(i.param); }

class WalkingPush : public ::testing::TestWithParam<Case> {};

// CI: 0.3 N*s/kg in every case, survived, and standing again at rest without a fault.
TEST_P(WalkingPush, SurvivesTheRequiredImpulseAndStandsAgain) {
  const PushResult r = push(GetParam(), kRequired_Nspkg);
  EXPECT_FALSE(r.fell);
  EXPECT_TRUE(r.at_rest);
  EXPECT_EQ(r.faults, 0u);
  EXPECT_GT(r.min_pelvis_height_m, 0.4);
}

INSTANTIATE_TEST_SUITE_P(Cases, WalkingPush, ::testing::ValuesIn(all_cases()), case_name);

// Step adjustment (ESCHER Eq. 5) earns its place at 0.8 s steps: a push of 0.35 N*s/kg to the
// left in the middle of a left swing (away from the stance foot) is survived with it (the swing
// moves out) and not without it (measured, seed 13: the limits are 0.35 and 0.30 N*s/kg).
TEST(WalkingPushMechanism, AwayPushMidSwingNeedsStepAdjustment) {
  const Case c{Dir::kLeft, Phase::kMidSwing, Foot::kLeft};
  const PushResult on = push(c, 0.35);
  EXPECT_FALSE(on.fell);
  EXPECT_TRUE(on.at_rest);
  EXPECT_GT(on.adjustments, 0u);
  const PushResult off = push(c, 0.35, [](firmware::RobotConfig& rc) {
    rc.control->walking.step_adjustment.enabled = false;
  });
  EXPECT_TRUE(off.fell);
  EXPECT_EQ(off.adjustments, 0u);
}

// The limit of one case: the largest impulse with every impulse below it (0.05 N*s/kg steps)
// survived.
double limit_Nspkg(const Case& c, const Edit& edit, const char* label) {
  // Survived = did not fall (ground truth); not at rest at the end is printed, not judged.
  const double last =
      survived_limit(kSweepStep_Nspkg, 3.0, [&](double j) { return !push(c, j, edit).fell; });
  std::printf("[ limit ] %s: %s%s: %.2f N*s/kg = %.2f N*s\n", label, name(c).c_str(), relation(c),
              last, last * reference().mass_kg);
  return last;
}

class WalkingPushLimit : public ::testing::TestWithParam<Case> {};

TEST_P(WalkingPushLimit, Shipped) {
  EXPECT_GE(limit_Nspkg(GetParam(), {}, "shipped"), kRequired_Nspkg);
}

TEST_P(WalkingPushLimit, WithoutStepAdjustment) {
  limit_Nspkg(
      GetParam(),
      [](firmware::RobotConfig& c) { c.control->walking.step_adjustment.enabled = false; },
      "no step adjustment");
}

INSTANTIATE_TEST_SUITE_P(Cases, WalkingPushLimit, ::testing::ValuesIn(all_cases()), case_name);

// Developer probe (disabled; --gtest_also_run_disabled_tests): one push from the environment,
// STRIDE_PUSH_CASE (a case name, e.g. right_midswing_leftswing), STRIDE_PUSH_NSPKG,
// STRIDE_PUSH_ADJUST (0/1), STRIDE_PUSH_DEADBAND_M (step adjustment deadband),
// STRIDE_PUSH_EARLY_TD (the FSM's early touchdown fraction of the swing), STRIDE_PUSH_FALL_DCM_M
// (the fall detector's DCM distance outside the support polygon).
TEST(WalkingPushProbe, DISABLED_OnePushFromTheEnvironment) {
  const char* cn = std::getenv("STRIDE_PUSH_CASE");
  const char* j = std::getenv("STRIDE_PUSH_NSPKG");
  const char* adj = std::getenv("STRIDE_PUSH_ADJUST");
  const char* db = std::getenv("STRIDE_PUSH_DEADBAND_M");
  const char* td = std::getenv("STRIDE_PUSH_EARLY_TD");
  const char* fd = std::getenv("STRIDE_PUSH_FALL_DCM_M");
  for (const Case& c : all_cases()) {
    if (cn && name(c) != cn) continue;
    push(c, j ? std::atof(j) : kRequired_Nspkg, [&](firmware::RobotConfig& rc) {
      control::WalkingControllerParams& w = rc.control->walking;
      if (adj) w.step_adjustment.enabled = std::atoi(adj) != 0;
      if (db) w.step_adjustment.deadband_m = std::atof(db);
      if (td) w.fsm.early_touchdown_fraction = std::atof(td);
      if (fd) w.fall.max_dcm_distance_m = std::atof(fd);
    });
  }
}

}  // namespace
}  // namespace stride::walking_test
