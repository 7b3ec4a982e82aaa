// COMAN's "fixed frequency swaying waist experiment" (issue 7 line 5; Moro et al., "Compliant
// attitude control and stepping strategy for balance recovery with the humanoid COMAN", Sec. V,
// Table I): the robot stands with its sole centres l_max apart (0.33 m, the stepping strategy's
// scaled l_max: a first sideways step of the left foot), then three cycles of a lateral sinusoidal
// sway of the CoM reference at 1.05 Hz (WalkingController::command_sway, waist_sway.hpp; the
// balance-recovery steps are suspended meanwhile: the feet stay where they are), for the attitude
// compliance gains mu = 0, 0.15, 0.30, 0.45, 0.60, the amplitude raised in steps of 5 mm until
// the robot falls or a foot tips. Judged by the simulator's ground truth only:
//   fell    the report's fall (pelvis low or a non-foot geom on the ground) by the end;
//   tipped  a sole tilted more than 0.05 rad from the horizontal (MuJoCo's sole body) or its
//           centre rose more than 5 mm above where it stood before the sway (a foot rolling onto
//           an edge, or lifting; also a recovery step after the sway).
// Withstood: neither. The limit per mu is the largest amplitude such that it and every smaller
// one (5 mm steps) was withstood. Also reported: the amplitude up to which both feet stayed in
// contact (the simulator's hysteresis, 10 N), and up to which the robot did not fall.
//
// Measured (lockstep, seed 17, model mass 30.5 kg, 1.05 Hz, 3 cycles, half-cycle ramps; label
// long, SwayingLimit), largest amplitude in m:
//   mu                                      0.00   0.15   0.30   0.45   0.60
//   paper, Table I (COMAN, until it falls)  0.062  0.070  0.085  0.099  0.120
//   shipped (pelvis attitude feedback on, its pitch/roll handed over to the compliance standing)
//     withstood (no fall, no tip)           0.035  0.035  0.035  0.040  0.055
//     no fall                               0.090  0.085  0.070  0.080  0.085
//   hand-over also while stepping (not shipped: estimator-contact and Fig. 2 push tests fail)
//     withstood (no fall, no tip)           0.035  0.035  0.040  0.040  0.075
//     no fall                               0.090  0.085  0.075  0.080  0.090
//   before the hand-over (feedback at full gain whatever mu)
//     withstood (no fall, no tip)           0.035  0.035  0.035  0.035  0.040
//     no fall                               0.090  0.085  0.085  0.080  0.080
//   pelvis attitude feedback off (kp = ki = 0)
//     withstood (no fall, no tip)           0.035  0.035  0.040  0.045  0.070
//     no fall                               0.085  0.085  0.080  0.085  0.090
//   both feet in contact (every config)     0.020  0.020  0.020  0.020  0.020
// Every withstood range ended by a foot tip, never by a fall.
// Why the feedback had to yield: the pelvis attitude feedback (walking_controller: the IK's
// pelvis orientation leans against the error to the desired orientation with kp 1, ki 2/s) at
// full gain cancelled most of the compliance: the desired orientation follows mu times the
// measured roll and the feedback adds kp times the error to it, (mu - 1) times the roll: the
// commanded roll is about (2 mu - 1) times the measured one (plus the integral), against the
// roll for mu < 0.5, instead of mu times it. The lightly loaded foot turns with the difference
// between the measured and the commanded pelvis roll, (1 - mu) (1 + kp) of the roll, and tips.
// The controller now scales the feedback's pitch and roll (not yaw) by 1 - mu / (kp / (1 + kp)),
// clamped to [0, 1], while standing (FSM Standing; blended over 0.5 s after a stop and back over
// the first transfer): full at mu = 0 (unchanged), half at the shipped 0.25, none from mu = 0.5
// (kp = 1); while stepping the feedback keeps its full gain. The shipped withstood amplitude then
// rises with mu (+0.020 m at 0.60). The two hand-over rows differ although the sway itself runs
// with the same gains (standing): the robot enters it from the widening step in another state,
// and at mu = 0.60 the sole rise sits at the 5 mm threshold (0.060 m: 5.7 mm; 0.055 m: 4.3 mm).
// Alternatives measured (at every FSM state; SwayingProbe scans from 0.025 m; withstood limit at
// mu 0 / 0.60, m): the feedback scaled by (1 - mu) 0.035 / 0.045, by (1 - mu)^2 0.035 / 0.055
// (0.035 at 0.15-0.45); its proportional term on the error low-passed at 1.6 s (integral
// unchanged) 0.035 / 0.040; kp 1, ki 0 at full gain 0.035 / 0.045; kp 0, ki 2/s 0.035 / 0.050.
// The unloaded foot's tilt at 0.060 m without the feedback is 0.071 rad with mu = 0, 0.031 rad
// with mu = 0.60. The limits at mu = 0.60 are threshold-sensitive: the sole rise sits near the
// 5 mm threshold over a range of amplitudes (without the feedback 4.6-5.1 mm from 0.060 to
// 0.085 m; a 6 mm threshold would give 0.085 m). The fall limit hardly depends on mu:
// past ~0.085 m the reference ZMP (amplitude A (1 + (2 pi f / omega)^2) ~ 3.2 A) leaves the
// feet (0.22 m from the centre) and the robot rolls over the loaded foot's edge. The contact
// limit is the weight split: the unloaded foot goes below 10 N at 0.025 m whatever mu.
// With the recovery steps left on during the sway (hold_feet = false) the disturbance monitor
// triggers steps from 0.030 m for every mu (a step ends the sway); whether the robot then falls
// depends on the phase (mu = 0 falls at 0.040-0.060 and 0.080 m but not 0.070 m; mu = 0.60
// stands up to 0.080 m): hence hold_feet, the paper's "without moving the feet".
//
// Label scenario (CI): the TESTs below (the shipped mu withstands 0.030 m; in the shipped config
// 0.050 m is withstood with mu = 0.60, not with mu = 0, and likewise without the attitude
// feedback; the command's validation). Label long (SwayingLimit): the sweeps, which print the
// table's rows. STRIDE_SWAY="mu amplitude [hold_feet [kp ki]]" runs one sway (SwayingProbe).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <tuple>

#include "walking_scenario_util.hpp"

namespace stride::walking_test {
namespace {

constexpr double kStanceWidth_m = 0.33;  // robot.yaml stepping_strategy.l_max_m
constexpr double kWidenAt_s = 2.0;
constexpr double kSwayAt_s = 5.0;
constexpr double kFrequency_hz = 1.05;
constexpr double kCycles = 3.0;
constexpr double kTipRise_m = 0.005;
constexpr double kTipTilt_rad = 0.05;
constexpr double kSweepStep_m = 0.005;

struct SwayResult {
  bool widened = false;   // the sideways step was accepted and the feet ended ~l_max apart
  bool accepted = false;  // command_sway accepted
  bool fell = false;
  bool tipped = false;
  bool lost_contact = false;
  double max_rise_m = 0.0;    // largest sole-centre rise of either foot during and after the sway
  double max_roll_rad = 0.0;  // largest pelvis roll (ground truth) during and after the sway
  double max_foot_tilt_rad = 0.0;  // largest tilt of either sole from the horizontal (MuJoCo)
  double stance_width_m = 0.0;
  double min_fz_N = 1e9;          // smaller of the two feet's vertical contact forces, lowest
  double max_com_offset_m = 0.0;  // largest CoM distance from the soles' midpoint (horizontal)
  double lost_contact_t_s = -1.0;
  std::uint64_t triggers = 0;
  std::uint64_t steps = 0;
  bool withstood() const { return widened && accepted && !fell && !tipped; }
};

using Edit = std::function<void(firmware::RobotConfig&)>;

SwayResult sway(double mu, double amplitude_m, bool hold_feet = true, const Edit& edit = {}) {
  const auto t0 = std::chrono::steady_clock::now();
  WalkRun run(load("sway_stand"), [mu, &edit](firmware::RobotConfig& c) {
    c.control->walking.attitude_compliance.mu = mu;
    if (edit) edit(c);
  });
  SwayResult res;
  bool widen_sent = false, sway_sent = false;
  std::array<double, 2> rest_z{};
  sim::SimModel& model = run.runner->simulator().model();
  const std::array<int, 2> sole_body{model.body_id("l_sole"), model.body_id("r_sole")};
  const char* reason = "";
  const sim::ScenarioReport r = run.run([&](WalkRun& w) {
    const sim::GroundTruthSample& g = w.truth();
    control::WalkingController& c = w.walking_mut();
    if (!widen_sent && g.t_s >= kWidenAt_s && c.initialised()) {
      widen_sent = true;
      const control::StanceFeet f = c.current_feet();
      const control::Footstep step{
          control::Side::kLeft, control::compose(f.right, {0.0, kStanceWidth_m, 0.0}), {}};
      res.widened = c.command_footsteps(std::span<const control::Footstep>(&step, 1)).ok();
    }
    if (widen_sent && !sway_sent && g.t_s >= kSwayAt_s) {
      sway_sent = true;
      res.stance_width_m = std::hypot(g.left.sole_pos_m[0] - g.right.sole_pos_m[0],
                                      g.left.sole_pos_m[1] - g.right.sole_pos_m[1]);
      res.widened = res.widened && std::abs(res.stance_width_m - kStanceWidth_m) < 0.02;
      rest_z = {g.left.sole_pos_m[2], g.right.sole_pos_m[2]};
      control::WaistSway s;
      s.amplitude_m = amplitude_m;
      s.frequency_hz = kFrequency_hz;
      s.cycles = kCycles;
      s.hold_feet = hold_feet;
      reason = c.command_sway(s);
      res.accepted = reason[0] == '\0';
    }
    if (sway_sent) {
      res.max_rise_m = std::max(
          {res.max_rise_m, g.left.sole_pos_m[2] - rest_z[0], g.right.sole_pos_m[2] - rest_z[1]});
      res.max_roll_rad = std::max(res.max_roll_rad, std::abs(g.roll_rad));
      for (const int b : sole_body) {
        const double zz = model.data()->xmat[9 * b + 8];  // world z of the sole's z axis
        res.max_foot_tilt_rad =
            std::max(res.max_foot_tilt_rad, std::acos(std::clamp(zz, -1.0, 1.0)));
      }
      if ((!g.left.in_contact || !g.right.in_contact) && !res.lost_contact) {
        res.lost_contact = true;
        res.lost_contact_t_s = g.t_s;
      }
      res.min_fz_N =
          std::min({res.min_fz_N, g.left.contact_force_N[2], g.right.contact_force_N[2]});
      res.max_com_offset_m =
          std::max(res.max_com_offset_m,
                   std::hypot(g.com_m[0] - 0.5 * (g.left.sole_pos_m[0] + g.right.sole_pos_m[0]),
                              g.com_m[1] - 0.5 * (g.left.sole_pos_m[1] + g.right.sole_pos_m[1])));
    }
  });
  res.fell = r.fell;
  res.tipped = res.max_rise_m > kTipRise_m || res.max_foot_tilt_rad > kTipTilt_rad;
  const control::WalkingStats st = run.walking().stats();
  res.triggers = st.recovery_triggers;
  res.steps = st.steps_taken;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "[ sway ] mu %.2f, A %.3f m%s: %s (fell %s, tipped %s, lost contact %s), max sole rise "
      "%.4f m, max foot tilt %.3f rad, max pelvis roll %.3f rad, min foot fz %.0f N, max CoM "
      "offset %.3f m, contact lost at "
      "%.2f s, width %.3f m, recovery triggers %llu, steps %llu%s%s, wall %.1f s\n",
      mu, amplitude_m, hold_feet ? "" : " (recovery steps on)",
      res.withstood() ? "withstood" : "NOT withstood", res.fell ? "yes" : "no",
      res.tipped ? "yes" : "no", res.lost_contact ? "yes" : "no", res.max_rise_m,
      res.max_foot_tilt_rad, res.max_roll_rad, res.min_fz_N, res.max_com_offset_m,
      res.lost_contact_t_s, res.stance_width_m, static_cast<unsigned long long>(res.triggers),
      static_cast<unsigned long long>(res.steps),
      res.accepted ? "" : ", rejected: ", res.accepted ? "" : reason, wall);
  return res;
}

// The limits by criterion: the largest amplitude such that it and every smaller one (5 mm steps)
// was withstood (no fall, no tip: the test's criterion), had both feet in contact throughout,
// did not fall. The sweep runs until the first fall.
struct Limits {
  double withstood_m = 0.0;
  double contact_m = 0.0;
  double no_fall_m = 0.0;
  bool first_failure_fell = false;  // what ended the withstood range: a fall (else a tip)
};

Limits sweep(double mu, const Edit& edit = {}) {
  Limits l;
  bool withstood = true, contact = true;
  for (int k = 1; k * kSweepStep_m <= control::kMaxSwayAmplitude_m + 1e-9; ++k) {
    const double a = k * kSweepStep_m;
    const SwayResult r = sway(mu, a, true, edit);
    if (!r.widened || !r.accepted) break;
    if (withstood && !r.withstood()) l.first_failure_fell = r.fell;
    withstood = withstood && r.withstood();
    contact = contact && !r.lost_contact && !r.fell;
    if (withstood) l.withstood_m = a;
    if (contact) l.contact_m = a;
    if (r.fell) break;
    l.no_fall_m = a;
  }
  return l;
}

Edit attitude_feedback_off() {
  return [](firmware::RobotConfig& c) {
    c.control->walking.pelvis_attitude_kp = 0.0;
    c.control->walking.pelvis_attitude_ki_per_s = 0.0;
  };
}

// CI: the shipped mu withstands a moderate sway (no fall, feet flat), with no recovery step.
TEST(Swaying, ShippedMuWithstandsAModerateSway) {
  const SwayResult r = sway(0.25, 0.03);
  EXPECT_TRUE(r.widened);
  EXPECT_TRUE(r.accepted);
  EXPECT_FALSE(r.fell);
  EXPECT_FALSE(r.tipped);
  EXPECT_EQ(r.triggers, 0u);  // suspended during the sway, and nothing left after it
}

// CI: the withstood amplitude rises with mu in the shipped config (the pelvis attitude feedback
// handed over to the compliance while standing; measured: 0.050 m tips a foot with mu = 0, sole
// rise 8.7 mm, tilt 0.065 rad, not with mu = 0.60, 3.5 mm, 0.029 rad; before the hand-over
// mu = 0.60 tipped from 0.045 m, so this fails without it) and without the feedback (0.050 m:
// 9.0 mm against 3.5 mm).
TEST(Swaying, AttitudeComplianceKeepsTheFeetFlat) {
  EXPECT_TRUE(sway(0.60, 0.050).withstood());
  EXPECT_FALSE(sway(0.0, 0.050).withstood());
  EXPECT_TRUE(sway(0.60, 0.050, true, attitude_feedback_off()).withstood());
  EXPECT_FALSE(sway(0.0, 0.050, true, attitude_feedback_off()).withstood());
}

// CI: command_sway's validation: refused with a reason while steps are queued, out of range or
// not finite, and while a sway runs; a refusal changes nothing.
TEST(Swaying, CommandIsValidated) {
  WalkRun run(load("sway_stand"));
  bool stepped = false, swayed = false, checked_running = false;
  run.run([&](WalkRun& w) {
    control::WalkingController& c = w.walking_mut();
    const double t = w.truth().t_s;
    control::WaistSway s;
    s.amplitude_m = 0.01;
    if (!stepped && t >= kWidenAt_s && c.initialised()) {
      stepped = true;
      const control::StanceFeet f = c.current_feet();
      const control::Footstep step{
          control::Side::kLeft, control::compose(f.right, {0.0, kStanceWidth_m, 0.0}), {}};
      ASSERT_TRUE(c.command_footsteps(std::span<const control::Footstep>(&step, 1)).ok());
      EXPECT_STRNE(c.command_sway(s), "");  // steps queued
      EXPECT_FALSE(c.swaying());
    }
    if (stepped && !swayed && t >= kSwayAt_s) {
      swayed = true;
      control::WaistSway bad = s;
      bad.amplitude_m = 0.5;
      EXPECT_STRNE(c.command_sway(bad), "");
      bad.amplitude_m = std::nan("");
      EXPECT_STRNE(c.command_sway(bad), "");
      bad = s;
      bad.frequency_hz = 20.0;
      EXPECT_STRNE(c.command_sway(bad), "");
      EXPECT_FALSE(c.swaying());
      EXPECT_STREQ(c.command_sway(s), "");
      EXPECT_TRUE(c.swaying());
    }
    if (swayed && !checked_running && c.swaying()) {
      checked_running = true;
      EXPECT_STRNE(c.command_sway(s), "");  // one at a time
    }
  });
  EXPECT_TRUE(swayed);
  EXPECT_TRUE(checked_running);
  EXPECT_FALSE(run.walking().swaying());  // over by the end
}

// Developer probe (in no ctest label): STRIDE_SWAY="mu amplitude_m [hold_feet 0|1
// [pelvis_attitude_kp pelvis_attitude_ki_per_s]]".
TEST(SwayingProbe, FromEnvironment) {
  const char* e = std::getenv("STRIDE_SWAY");
  if (e == nullptr) GTEST_SKIP() << "set STRIDE_SWAY=\"mu amplitude_m [hold_feet]\"";
  double mu = 0.25, a = 0.0;
  int hold = 1;
  double kp = -1.0, ki = -1.0;
  std::sscanf(e, "%lf %lf %d %lf %lf", &mu, &a, &hold, &kp, &ki);
  sway(mu, a, hold != 0, [&](firmware::RobotConfig& c) {
    if (kp >= 0.0) c.control->walking.pelvis_attitude_kp = kp;
    if (ki >= 0.0) c.control->walking.pelvis_attitude_ki_per_s = ki;
  });
}

// Long: the sweep per mu (Table I of the paper), with the shipped pelvis attitude feedback and
// without it (pelvis_attitude_kp = ki = 0; see the header comment for why).
class SwayingLimit : public ::testing::TestWithParam<std::tuple<double, bool>> {};

TEST_P(SwayingLimit, LargestWithstoodAmplitude) {
  const auto [mu, feedback] = GetParam();
  const Limits l = sweep(mu, [feedback](firmware::RobotConfig& c) {
    if (!feedback) {
      c.control->walking.pelvis_attitude_kp = 0.0;
      c.control->walking.pelvis_attitude_ki_per_s = 0.0;
    }
  });
  std::printf(
      "[ sway limit ] mu %.2f, pelvis attitude feedback %s: withstood (no fall, no tip) %.3f m, "
      "ended by a %s; both feet in contact %.3f m; no fall %.3f m\n",
      mu, feedback ? "on " : "off", l.withstood_m, l.first_failure_fell ? "fall" : "foot tip",
      l.contact_m, l.no_fall_m);
  EXPECT_GT(l.withstood_m, 0.0);
}

INSTANTIATE_TEST_SUITE_P(
    Mu, SwayingLimit,
    ::testing::Combine(::testing::Values(0.0, 0.15, 0.30, 0.45, 0.60), ::testing::Bool()),
    [](const ::testing::TestParamInfo<std::tuple<double, bool>>& i) {
      return "mu_" + std::to_string(static_cast<int>(std::get<0>(i.param) * 100.0 + 0.5)) +
             (std::get<1>(i.param) ? "_feedback" : "_no_feedback");
    });

}  // namespace
}  // namespace stride::walking_test
