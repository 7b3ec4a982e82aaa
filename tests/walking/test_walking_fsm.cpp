#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "stride/control/walking_fsm.hpp"

namespace stride::control {
namespace {

using S = WalkingState;
constexpr double kDt = 0.002;

// A minimal walking controller around the FSM: a step counter as the queue, the swing foot
// loaded `load_delay_s` after heel-strike begins (never if negative), pops on touchdown.
struct Walk {
  WalkingFsm fsm;
  std::size_t queued = 0;
  double load_delay_s = 0.02;
  double t = 0.0;
  double heel_strike_at = -1.0;
  std::vector<S> sequence{S::kStanding};
  std::vector<WalkingFsmOutput> outputs;
  std::function<void(WalkingFsmInput&)> tweak;  // per-cycle changes of the input

  explicit Walk(const WalkingFsmParams& p = {}) : fsm(p) {}

  WalkingFsmOutput cycle() {
    WalkingFsmInput in;
    in.t_s = t;
    in.steps_queued = queued;
    in.front_timing = {0.2, 0.6};
    in.next_timing = {0.2, 0.6};
    if (fsm.state() == S::kHeelStrike && load_delay_s >= 0.0 &&
        t - heel_strike_at >= load_delay_s) {
      in.swing_foot_fz_N = 150.0;
    }
    if (tweak) tweak(in);
    const WalkingFsmOutput out = fsm.step(in);
    if (out.events.heel_strike) heel_strike_at = t;
    if (out.events.touchdown && queued > 0) --queued;
    if (out.events.fault) queued = 0;  // a fall abandons the plan
    if (out.transitioned) sequence.push_back(out.state);
    outputs.push_back(out);
    t += kDt;
    return out;
  }
  void run_for(double seconds) {
    const int n = static_cast<int>(std::lround(seconds / kDt));
    for (int i = 0; i < n; ++i) cycle();
  }
};

TEST(WalkingFsm, FourStepWalkGoesThroughEveryPhaseAndStops) {
  Walk w;
  w.run_for(0.1);
  EXPECT_EQ(w.fsm.state(), S::kStanding);
  w.queued = 4;
  w.run_for(6.0);
  const std::vector<S> expected = {
      S::kStanding,      S::kDoubleSupport, S::kSingleSupport, S::kHeelStrike,
      S::kDoubleSupport, S::kSingleSupport, S::kHeelStrike,    S::kDoubleSupport,
      S::kSingleSupport, S::kHeelStrike,    S::kDoubleSupport, S::kSingleSupport,
      S::kHeelStrike,    S::kDoubleSupport, S::kStopping,      S::kStanding};
  EXPECT_EQ(w.sequence, expected);
  EXPECT_EQ(w.fsm.transition_count(), expected.size() - 1);
  EXPECT_EQ(w.fsm.entries(S::kSingleSupport), 4u);
  EXPECT_EQ(w.fsm.transitions(S::kHeelStrike, S::kDoubleSupport), 4u);
  EXPECT_EQ(w.fsm.transitions(S::kDoubleSupport, S::kStopping), 1u);
  EXPECT_EQ(w.queued, 0u);
  // Timing: liftoff after the initial transfer, heel-strike at the end of the single support.
  bool first = true;
  int touchdowns = 0;
  for (const WalkingFsmOutput& o : w.outputs) {
    if (o.events.started) {
      EXPECT_TRUE(o.first_step);
    }
    if (o.events.liftoff && first) {
      EXPECT_NEAR(o.phase_start_s, 0.1 + 0.6, kDt * 1.01);
      EXPECT_NEAR(o.phase_end_s - o.phase_start_s, 0.6, 1e-12);
      first = false;
    }
    if (o.events.touchdown) {
      ++touchdowns;
      EXPECT_FALSE(o.events.touchdown_timeout);
      EXPECT_NEAR(o.phase_end_s - o.phase_start_s, touchdowns < 4 ? 0.2 : 0.0, 1e-12);
    }
  }
  EXPECT_EQ(touchdowns, 4);
}

TEST(WalkingFsm, HeelStrikeTimesOutWithoutLoad) {
  WalkingFsmParams p;
  p.heel_strike_timeout_s = 0.1;
  Walk w(p);
  w.queued = 1;
  w.load_delay_s = -1.0;  // the ground is lower than planned: no load
  w.run_for(3.0);
  const std::vector<S> expected = {S::kStanding,   S::kDoubleSupport, S::kSingleSupport,
                                   S::kHeelStrike, S::kDoubleSupport, S::kStopping,
                                   S::kStanding};
  EXPECT_EQ(w.sequence, expected);
  double heel_strike = -1.0;
  int touchdowns = 0;
  for (std::size_t i = 0; i < w.outputs.size(); ++i) {
    const WalkingFsmOutput& o = w.outputs[i];
    if (o.events.heel_strike) heel_strike = o.phase_start_s;
    if (o.events.touchdown) {
      ++touchdowns;
      EXPECT_TRUE(o.events.touchdown_timeout);
      EXPECT_NEAR(o.phase_start_s - heel_strike, 0.1, kDt * 1.01);
    }
  }
  EXPECT_EQ(touchdowns, 1);
}

TEST(WalkingFsm, LoadEndsHeelStrikeBeforeTheTimeout) {
  Walk w;
  w.queued = 1;
  w.load_delay_s = 0.03;
  w.run_for(3.0);
  double heel_strike = -1.0;
  for (const WalkingFsmOutput& o : w.outputs) {
    if (o.events.heel_strike) heel_strike = o.phase_start_s;
    if (o.events.touchdown) {
      EXPECT_FALSE(o.events.touchdown_timeout);
      EXPECT_NEAR(o.phase_start_s - heel_strike, 0.03, kDt * 1.01);
    }
  }
}

TEST(WalkingFsm, EarlyContactEndsTheSwing) {
  Walk w;
  w.queued = 1;
  w.tweak = [&](WalkingFsmInput& in) {
    // The swing foot meets the ground 0.5 s into a 0.6 s swing (beyond 70 %).
    if (w.fsm.state() == S::kSingleSupport && in.t_s >= 0.6 + 0.5) in.swing_foot_fz_N = 200.0;
  };
  w.run_for(3.0);
  const std::vector<S> expected = {S::kStanding,      S::kDoubleSupport, S::kSingleSupport,
                                   S::kDoubleSupport, S::kStopping,      S::kStanding};
  EXPECT_EQ(w.sequence, expected);
  bool seen = false;
  for (const WalkingFsmOutput& o : w.outputs) {
    if (o.events.touchdown) {
      seen = true;
      EXPECT_TRUE(o.events.early_touchdown);
    }
  }
  EXPECT_TRUE(seen);
  // Load early in the swing (a stumble, before 70 %) does not end it.
  Walk v;
  v.queued = 1;
  v.tweak = [&](WalkingFsmInput& in) {
    if (v.fsm.state() == S::kSingleSupport && in.t_s < 0.6 + 0.2) in.swing_foot_fz_N = 200.0;
  };
  v.run_for(3.0);
  EXPECT_EQ(v.fsm.transitions(S::kSingleSupport, S::kHeelStrike), 1u);
}

TEST(WalkingFsm, ToeOffIsPartOfTheDoubleSupport) {
  Walk w;
  w.queued = 2;
  w.tweak = [&](WalkingFsmInput& in) {
    // The swing leg reaches its ankle limit late in the second double support.
    in.toe_off_required = w.fsm.entries(S::kDoubleSupport) == 2 &&
                          (w.fsm.state() == S::kDoubleSupport || w.fsm.state() == S::kToeOff);
  };
  w.run_for(4.0);
  const std::vector<S> expected = {S::kStanding,      S::kDoubleSupport, S::kSingleSupport,
                                   S::kHeelStrike,    S::kDoubleSupport, S::kToeOff,
                                   S::kSingleSupport, S::kHeelStrike,    S::kDoubleSupport,
                                   S::kStopping,      S::kStanding};
  EXPECT_EQ(w.sequence, expected);
  // Liftoff from toe-off happens when the double support would have ended.
  double ds_start = -1.0;
  for (const WalkingFsmOutput& o : w.outputs) {
    if (o.events.touchdown) ds_start = o.phase_start_s;
    if (o.events.liftoff && o.previous == S::kToeOff) {
      EXPECT_NEAR(o.phase_start_s - ds_start, 0.2, kDt * 1.01);
    }
    if (o.state == S::kToeOff) {
      EXPECT_NEAR(o.phase_end_s - ds_start, 0.2, 1e-9);
    }
  }
}

TEST(WalkingFsm, StopRequestFinishesTheStepThenStops) {
  Walk w;
  w.queued = 6;
  w.tweak = [&](WalkingFsmInput& in) { in.stop_requested = in.t_s >= 1.0; };  // mid first swing
  w.run_for(3.0);
  const std::vector<S> expected = {S::kStanding,   S::kDoubleSupport, S::kSingleSupport,
                                   S::kHeelStrike, S::kDoubleSupport, S::kStopping,
                                   S::kStanding};
  EXPECT_EQ(w.sequence, expected);
  EXPECT_EQ(w.queued, 5u);                 // the caller clears the rest of the queue
  EXPECT_EQ(w.fsm.state(), S::kStanding);  // and it does not start again while stopping is asked
}

TEST(WalkingFsm, FallGoesToFaultFromAnyStateAndStaysThere) {
  for (int when = 0; when < 4; ++when) {
    Walk w;
    w.queued = 4;
    const double fall_at = 0.3 + 0.5 * when;  // DS, SS, SS/HS, ...
    w.tweak = [&](WalkingFsmInput& in) {
      in.fall_detected = in.t_s >= fall_at && in.t_s < fall_at + 0.5;
      in.fault_reset = in.t_s >= fall_at + 0.2;  // ignored while still falling
    };
    w.run_for(fall_at + 0.45);
    EXPECT_EQ(w.fsm.state(), S::kFault);
    EXPECT_EQ(w.fsm.entries(S::kFault), 1u);
    w.run_for(0.2);  // fall over, reset held: back to standing
    EXPECT_EQ(w.fsm.state(), S::kStanding);
    std::size_t faults = 0;
    for (const WalkingFsmOutput& o : w.outputs) faults += o.events.fault ? 1 : 0;
    EXPECT_EQ(faults, 1u);
  }
}

TEST(WalkingFsm, DeterministicAcrossRuns) {
  auto run = [] {
    Walk w;
    w.queued = 3;
    w.load_delay_s = 0.01;
    w.run_for(4.0);
    return w.outputs;
  };
  const std::vector<WalkingFsmOutput> a = run(), b = run();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].state, b[i].state);
    EXPECT_EQ(a[i].phase_start_s, b[i].phase_start_s);
    EXPECT_EQ(a[i].transitions, b[i].transitions);
  }
}

}  // namespace
}  // namespace stride::control
