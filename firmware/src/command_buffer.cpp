#include "stride/firmware/command_buffer.hpp"

#include <cmath>
#include <type_traits>

namespace stride::firmware {
namespace {

bool finite(double x) { return std::isfinite(x); }
bool finite(const Pose2d& p) { return finite(p.x_m) && finite(p.y_m) && finite(p.yaw_rad); }

}  // namespace

CommandKind kind_of(const Command& command) noexcept {
  // The variant's alternatives are in CommandKind's order; checked below so a reordering of
  // either breaks the build instead of mislabelling commands.
  static_assert(std::is_same_v<std::variant_alternative_t<0, Command>, ArmCommand>);
  static_assert(std::is_same_v<std::variant_alternative_t<1, Command>, StandCommand>);
  static_assert(std::is_same_v<std::variant_alternative_t<2, Command>, DampCommand>);
  static_assert(std::is_same_v<std::variant_alternative_t<3, Command>, EStopCommand>);
  static_assert(std::is_same_v<std::variant_alternative_t<4, Command>, WalkVelocityCommand>);
  static_assert(std::is_same_v<std::variant_alternative_t<5, Command>, GoalCommand>);
  static_assert(std::is_same_v<std::variant_alternative_t<6, Command>, FootstepPlanCommand>);
  static_assert(std::is_same_v<std::variant_alternative_t<7, Command>, LocalizationPoseCommand>);
  static_assert(std::variant_size_v<Command> == kNumCommandKinds);
  return static_cast<CommandKind>(command.index());
}

const char* to_string(CommandKind kind) noexcept {
  switch (kind) {
    case CommandKind::kArm:
      return "arm";
    case CommandKind::kStand:
      return "stand";
    case CommandKind::kDamp:
      return "damp";
    case CommandKind::kEStop:
      return "estop";
    case CommandKind::kWalkVelocity:
      return "walk_velocity";
    case CommandKind::kGoal:
      return "goal";
    case CommandKind::kFootsteps:
      return "footsteps";
    case CommandKind::kLocalization:
      return "localization";
  }
  return "?";
}

const char* validate_command(const Command& command) noexcept {
  if (const auto* v = std::get_if<WalkVelocityCommand>(&command)) {
    if (!finite(v->vx_mps) || !finite(v->vy_mps) || !finite(v->wz_radps))
      return "walk_velocity: non-finite velocity";
    if (!finite(v->duration_s) || v->duration_s < 0.0)
      return "walk_velocity: duration_s must be >= 0";
    return nullptr;
  }
  if (const auto* g = std::get_if<GoalCommand>(&command)) {
    return finite(g->world_goal) ? nullptr : "goal: non-finite pose";
  }
  if (const auto* f = std::get_if<FootstepPlanCommand>(&command)) {
    if (f->num_steps == 0) return "footsteps: empty plan";
    if (f->num_steps > kMaxPlanSteps) return "footsteps: more than kMaxPlanSteps (64) steps";
    for (std::size_t i = 0; i < f->num_steps; ++i) {
      if (!finite(f->steps[i].world_sole)) return "footsteps: non-finite step pose";
      if (f->steps[i].side != Side::kLeft && f->steps[i].side != Side::kRight)
        return "footsteps: bad side";
    }
    if (!finite(f->step_duration_s) || f->step_duration_s < 0.0)
      return "footsteps: step_duration_s must be >= 0";
    if (!finite(f->double_support_s) || f->double_support_s < 0.0)
      return "footsteps: double_support_s must be >= 0";
    return nullptr;
  }
  if (const auto* l = std::get_if<LocalizationPoseCommand>(&command)) {
    if (!finite(l->world_frame_pose)) return "localization: non-finite pose";
    for (double c : l->covariance) {
      if (!finite(c)) return "localization: non-finite covariance";
    }
    for (int i = 0; i < 3; ++i) {
      if (l->covariance[static_cast<std::size_t>(4 * i)] < 0.0)
        return "localization: negative variance";
    }
    return nullptr;
  }
  return nullptr;  // arm, stand, damp, estop carry nothing to check
}

bool CommandBuffer::submit(std::int64_t now_ns, const Command& command, const char** reason) {
  const auto k = static_cast<std::size_t>(kind_of(command));
  if (const char* why = validate_command(command)) {
    if (reason) *reason = why;
    rejected_[k].fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  {
    // One producer at a time per triple buffer, and sequence numbers in submission order.
    const std::lock_guard<std::mutex> lock(producers_);
    StampedCommand s;
    s.seq = next_seq_++;
    s.submit_ns = now_ns;
    s.command = command;
    slots_[k].write(s);
  }
  accepted_[k].fetch_add(1, std::memory_order_relaxed);
  if (reason) *reason = nullptr;
  return true;
}

void CommandBuffer::poll(CommandBatch& out) noexcept {
  out.size = 0;
  for (auto& slot : slots_) {
    if (const StampedCommand* s = slot.take()) out.items[out.size++] = s;
  }
  // Insertion sort of at most eight pointers by sequence number.
  for (std::size_t i = 1; i < out.size; ++i) {
    const StampedCommand* x = out.items[i];
    std::size_t j = i;
    while (j > 0 && out.items[j - 1]->seq > x->seq) {
      out.items[j] = out.items[j - 1];
      --j;
    }
    out.items[j] = x;
  }
}

}  // namespace stride::firmware
