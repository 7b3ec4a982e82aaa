// Walking state machine: which contact phase the robot is in, driven by the plan timing and the
// contact inputs.
//
// ESCHER (Hopkins et al., Humanoids 2015, Sec. IV-A, Fig. 3): double support -> (toe-off when the
// swing leg would hit an ankle or knee pitch limit) -> single support -> heel-strike (after the
// predetermined duration; the foot is lowered at constant velocity until loaded) -> double
// support. Around it: Standing (nothing to do), Stopping (the final weight transfer after the
// last step) and Fault (a detected fall; left only by an explicit reset while not falling).
//
//   Standing --steps queued--> DoubleSupport (initial transfer)
//   DoubleSupport --t >= end--> SingleSupport          (event: liftoff)
//   DoubleSupport --toe_off_required--> ToeOff --t >= end of the DS--> SingleSupport
//   DoubleSupport / ToeOff --queue empty or stop requested--> Stopping --t >= end--> Standing
//   SingleSupport --t >= swing motion end--> HeelStrike  (event: heel_strike)
//   SingleSupport --loaded after early_touchdown_fraction of the swing--> DoubleSupport (early)
//   HeelStrike --swing foot loaded, or timeout--> DoubleSupport  (event: touchdown [timeout])
//   any --fall_detected--> Fault --fault_reset and no fall--> Standing
// At most one transition per call: the sequence is the same whatever the cycle rate.
//
// Contract with the caller (the walking controller): steps_queued counts the steps not yet
// landed, the one being swung included; on `touchdown` the caller pops that step and replans the
// DCM from the new double support (phase_end_s - t is the time left in the phase). front_timing
// is the timing of the front step (the one about to be or being swung), next_timing that of the
// step after it (its double support follows the front step's touchdown). Each phase's duration
// is latched when the phase is entered, so phase_end_s is valid on the transition itself.
//
// Deterministic, allocation free, no clocks: time comes in the input.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "stride/control/footstep.hpp"

namespace stride::control {

enum class WalkingState : std::uint8_t {
  kStanding = 0,
  kDoubleSupport,
  kToeOff,
  kSingleSupport,
  kHeelStrike,
  kStopping,
  kFault,
};
inline constexpr std::size_t kWalkingStateCount = 7;

const char* to_string(WalkingState s);

// Double support, toe-off, single support and heel-strike: the robot is stepping.
constexpr bool is_walking(WalkingState s) {
  return s == WalkingState::kDoubleSupport || s == WalkingState::kToeOff ||
         s == WalkingState::kSingleSupport || s == WalkingState::kHeelStrike;
}

struct WalkingFsmParams {
  double initial_transfer_s = 0.6;  // the first double support, from standing
  double final_transfer_s = 0.6;    // Stopping
  // The end of the single support spent lowering the foot at constant velocity (the swing
  // trajectory's lowering_height / lowering_speed); 0: heel-strike starts at nominal touchdown.
  double heel_strike_nominal_s = 0.0;
  double heel_strike_timeout_s = 0.15;  // beyond the nominal touchdown
  double touchdown_force_N = 60.0;      // swing foot load that ends the step (~20 % of weight)
  double early_touchdown_fraction = 0.7;
};

struct WalkingFsmInput {
  double t_s = 0.0;
  std::size_t steps_queued = 0;
  StepTiming front_timing{};
  StepTiming next_timing{};
  double swing_foot_fz_N = 0.0;   // vertical load on the swinging foot (F/T)
  bool toe_off_required = false;  // the swing leg's ankle/knee would hit a limit
  bool fall_detected = false;
  bool stop_requested = false;  // finish the step in progress, then stop
  bool fault_reset = false;
  // The first double support from standing; < 0: initial_transfer_s (recovery steps start faster).
  double initial_transfer_s = -1.0;
};

struct WalkingFsmEvents {
  bool started = false;            // Standing -> DoubleSupport
  bool liftoff = false;            // -> SingleSupport
  bool heel_strike = false;        // -> HeelStrike
  bool touchdown = false;          // -> DoubleSupport after a swing: pop the step, replan
  bool touchdown_timeout = false;  // touchdown declared by the heel-strike timeout, not the load
  bool early_touchdown = false;    // loaded before the swing motion ended
  bool stopped = false;            // -> Standing
  bool fault = false;              // -> Fault
};

struct WalkingFsmOutput {
  WalkingState state = WalkingState::kStanding;
  WalkingState previous = WalkingState::kStanding;
  bool transitioned = false;
  double phase_start_s = 0.0;
  double phase_end_s = 0.0;  // nominal end (heel-strike: its timeout); +inf when open-ended
  bool first_step = false;   // this double support is the initial transfer from standing
  WalkingFsmEvents events{};
  std::uint64_t transitions = 0;
};

class WalkingFsm {
 public:
  explicit WalkingFsm(const WalkingFsmParams& params = {});

  const WalkingFsmParams& params() const { return params_; }

  WalkingFsmOutput step(const WalkingFsmInput& in);

  // Back to Standing at t with the counters cleared.
  void reset(double t_s);

  WalkingState state() const { return state_; }
  // The current phase's latched end (as in the last output), e.g. to predict the pose at
  // liftoff before the next step().
  double phase_end_s() const { return phase_end_; }
  bool first_step() const { return first_step_; }
  std::uint64_t transition_count() const { return transitions_; }
  std::uint32_t entries(WalkingState s) const { return entries_[static_cast<std::size_t>(s)]; }
  std::uint32_t transitions(WalkingState from, WalkingState to) const {
    return matrix_[static_cast<std::size_t>(from)][static_cast<std::size_t>(to)];
  }

 private:
  void enter(WalkingState next, double t_s, double duration_s);

  WalkingFsmParams params_;
  WalkingState state_ = WalkingState::kStanding;
  double phase_start_ = 0.0;
  double phase_end_ = 0.0;  // latched on entry; toe-off keeps the double support's end
  bool first_step_ = false;
  std::uint64_t transitions_ = 0;
  std::array<std::uint32_t, kWalkingStateCount> entries_{};
  std::array<std::array<std::uint32_t, kWalkingStateCount>, kWalkingStateCount> matrix_{};
};

}  // namespace stride::control
