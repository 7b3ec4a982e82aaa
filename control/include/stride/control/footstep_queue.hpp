// The footstep queue: the steps the robot has still to take, in order, validated by the stepping
// limits. ESCHER's step controller reads foothold poses and durations from "a footstep queue that
// is continuously populated by a high-level planner" (Hopkins et al., Humanoids 2015, Sec. IV-B).
//
// Fed by
// - an explicit footstep list (replace / append),
// - a velocity command (vx, vy, wz in the frame between the feet, for a duration),
// - an SE(2) goal for the frame between the feet: turn-walk-turn, or a direct (holonomic) path
//   that turns while it walks; both end with the feet side by side at the goal.
// Every change is validated against the stepping limits from the feet the queue starts from; a
// rejected change says which step failed and why, and leaves the queue as it was.
//
// The steps in the queue are the ones not yet completed: front() is the step being executed
// (swing in progress) or the next one. pop() removes it when it has landed and makes its pose the
// new start for that foot. Future steps can be modified:
// - transform_pending(dx, first): s <- dx * s for every step from `first` on: the trajectory
//   following correction of Moulard, Lamiraux, Stasse, "Trajectory following for legged robots"
//   (BioRob 2012), "footstep sequence modification": for all s not yet played, s <- dx.s.
// - move_step(i, pose): the step adjustment of ESCHER Eq. 5 moves the swing target.
//
// Real-time contract: fixed capacity, nothing allocates; every member function may run in the
// control cycle (generation of a 64-step plan is a few hundred microseconds at most).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "stride/control/footstep.hpp"
#include "stride/control/stepping_limits.hpp"

namespace stride::control {

// How generated plans walk. The reach actually used is planning_fraction of the stepping limits,
// which leaves room for step adjustment to move a step without leaving the feasible region.
struct GaitParams {
  double nominal_width_m = 0.20;  // sole centres apart when standing (hips are 0.20 m apart)
  StepTiming default_timing{};
  double planning_fraction = 0.9;
  // A goal whose position is closer than this is reached by the direct path even when
  // turn-walk-turn is asked for: turning to face a point 5 cm away makes no sense.
  double direct_below_m = 0.10;
  std::size_t max_closing_steps = 8;  // steps allowed to bring the feet side by side at the end
};

struct VelocityCommand {
  double vx_mps = 0.0;    // forward, in the frame between the feet
  double vy_mps = 0.0;    // left
  double wz_radps = 0.0;  // turn rate
  double duration_s = 0.0;
};

enum class GoalPath : std::uint8_t {
  kTurnWalkTurn,  // face the goal, walk straight, turn to the goal heading
  kDirect,        // walk and turn at once along the straight line (short distances)
};

enum class QueueStatus : std::uint8_t {
  kOk = 0,
  kInfeasibleStep,  // `index` and `step` say which step and why
  kTooManySteps,    // more than kCapacity steps would be needed
  kBadCommand,      // non-finite or negative command, or an index out of range
  kGoalNotReached,  // the closing steps could not bring the feet to the goal
  kFootSwinging,    // a plan given in single support starts with the foot that is swinging
};

const char* to_string(QueueStatus status);

struct QueueResult {
  QueueStatus status = QueueStatus::kOk;
  std::size_t index = 0;  // for kInfeasibleStep: index in the queue of the first bad step
  Feasibility step{};
  std::size_t steps = 0;  // steps in the queue afterwards

  bool ok() const { return status == QueueStatus::kOk; }
  // "step 3: too narrow (feet cross): 0.100 m, limit 0.140 m" or the status text.
  std::size_t format(std::span<char> out) const;
};

class FootstepQueue {
 public:
  static constexpr std::size_t kCapacity = 64;

  FootstepQueue(const SteppingLimits& limits, const GaitParams& gait, const StanceFeet& start);

  const SteppingLimits& limits() const { return limits_; }
  const GaitParams& gait() const { return gait_; }

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const Footstep& front() const { return steps_[0]; }
  const Footstep& operator[](std::size_t i) const { return steps_[i]; }
  std::span<const Footstep> steps() const { return {steps_.data(), size_}; }

  // The feet before the first queued step (updated by pop and set_start).
  const StanceFeet& start() const { return start_; }
  // The feet after the last queued step.
  StanceFeet final_feet() const;
  // The timing of step i (its own, or the gait default).
  StepTiming timing(std::size_t i) const;

  // Replaces the steps from index `keep` on with `steps` (keep = 1 while the front step is being
  // swung). Validated from the feet after the kept steps; rejected: nothing changes.
  QueueResult replace(std::span<const Footstep> steps, std::size_t keep = 0);
  QueueResult append(std::span<const Footstep> steps);

  // Steps that walk the commanded velocity for the duration (rounded up to whole steps, each
  // component clamped to what the limits allow per step), then bring the feet side by side.
  // `lead`: the foot that must step first (a double support already shifting the weight for its
  // liftoff); otherwise the foot on the side the robot moves or turns to.
  QueueResult plan_velocity(const VelocityCommand& command, std::size_t keep = 0,
                            std::optional<Side> lead = std::nullopt);

  // Steps that bring the frame between the feet to world_T_goal, feet side by side there. `lead`
  // as for plan_velocity.
  QueueResult plan_goal(const Pose2& world_T_goal, GoalPath path = GoalPath::kTurnWalkTurn,
                        std::size_t keep = 0, std::optional<Side> lead = std::nullopt);

  // Removes the front step once it has landed. `landed` is where it actually landed (the
  // estimate); empty: as planned. Returns false when the queue was empty.
  bool pop(const Pose2* landed = nullptr);

  void clear() { size_ = 0; }

  // s <- dx * s for steps [first, size). Rejected (nothing changes) if a step becomes infeasible.
  QueueResult transform_pending(const Pose2& world_dx, std::size_t first = 0);

  // Moves step i. Checked against its stance and the next step standing on it.
  QueueResult move_step(std::size_t i, const Pose2& world_T_sole);

  // Where the feet are (from the estimator), e.g. after a slip. The queued steps are kept; the
  // returned result says whether they are still feasible from there (nothing is changed).
  QueueResult set_start(const StanceFeet& feet);

 private:
  // The feet before queued step i.
  StanceFeet feet_before(std::size_t i) const;
  // Generated steps go to scratch_[0, scratch_size_); commit validates and copies them in.
  bool push_scratch(const Footstep& step);
  QueueResult commit_scratch(std::size_t keep);
  // Appends a step toward `target` (projected onto the feasible region) to the scratch plan.
  bool push_toward(StanceFeet* feet, Side side, const Pose2& target);
  // Closing steps that put the feet side by side about world_T_mid; `last` is the side that
  // stepped last (the other one moves first).
  QueueResult close_at(StanceFeet* feet, Side last, const Pose2& world_T_mid);

  SteppingLimits limits_;
  GaitParams gait_;
  StanceFeet start_;
  std::array<Footstep, kCapacity> steps_{};
  std::size_t size_ = 0;
  std::array<Footstep, kCapacity> scratch_{};
  std::size_t scratch_size_ = 0;
  bool scratch_overflow_ = false;
};

}  // namespace stride::control
