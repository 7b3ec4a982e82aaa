// The validated latest-value buffer through which operator and planner commands reach the
// real-time cycle: from a script (`stride --script`), the command line (`--arm`), tests, and later
// Fast DDS. Producers are ordinary threads; the consumer is the control cycle, which must never
// block, so each command kind has its own wait-free triple buffer (one slot being written, one
// being read, one holding the newest complete value; an index exchange hands values over, and
// neither side ever waits for the other).
//
// Semantics: per kind, the newest value wins (a second walk_velocity before the cycle runs
// replaces the first; an e-stop is never displaced by anything else because it has a slot of its
// own). Across kinds, submission order is kept: every accepted command carries a sequence number,
// and poll() hands the cycle what arrived since its last call oldest first, so "e-stop, then arm"
// is not replayed as "arm, then e-stop".
//
// Validation happens in submit(), on the producer's thread, before anything reaches the buffer
// (finite numbers, sizes, positive durations): a rejected command changes nothing and its reason
// names what was wrong. What depends on the robot's state (is it armed? does the walking
// controller accept this plan?) is decided later in the cycle by the supervisor.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <mutex>

#include "stride/firmware/commands.hpp"

namespace stride::firmware {

enum class CommandKind : std::uint8_t {
  kArm,
  kStand,
  kDamp,
  kEStop,
  kWalkVelocity,
  kGoal,
  kFootsteps,
  kLocalization,
};
inline constexpr std::size_t kNumCommandKinds = 8;

CommandKind kind_of(const Command& command) noexcept;
// Script and report name: arm, stand, damp, estop, walk_velocity, goal, footsteps, localization.
const char* to_string(CommandKind kind) noexcept;

// nullptr when the command is well formed, else a static text saying what is wrong. Checks values
// on their own (finite, sizes, signs); the robot's limits are the controller's business.
const char* validate_command(const Command& command) noexcept;

// Single producer, single consumer, latest value; wait-free on both sides. T must be copyable.
template <class T>
class TripleBuffer {
 public:
  // Producer: publish a copy of `value`, replacing any value not yet taken.
  void write(const T& value) {
    slots_[back_] = value;
    const std::uint8_t old =
        middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = old & kIndexMask;
  }
  // Consumer: the newest value if one was published since the last call, else nullptr. The
  // pointer stays valid until the next take().
  const T* take() noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return nullptr;
    const std::uint8_t old = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = old & kIndexMask;
    return &slots_[front_];
  }

 private:
  static constexpr std::uint8_t kFresh = 0x4;
  static constexpr std::uint8_t kIndexMask = 0x3;
  std::array<T, 3> slots_{};
  std::uint8_t back_ = 0;                // producer's slot
  std::atomic<std::uint8_t> middle_{1};  // newest complete slot (+ fresh flag)
  std::uint8_t front_ = 2;               // consumer's slot
  static_assert(std::atomic<std::uint8_t>::is_always_lock_free);
};

struct StampedCommand {
  std::uint64_t seq = 0;       // submission order over all kinds, from 1
  std::int64_t submit_ns = 0;  // producer's clock at submit()
  Command command{};
};

// What poll() hands out: pointers into the buffer, valid until the next poll().
struct CommandBatch {
  std::size_t size = 0;
  std::array<const StampedCommand*, kNumCommandKinds> items{};
};

class CommandBuffer final : public CommandSink {
 public:
  // Any thread but the cycle's. Producers are serialised among themselves by a mutex (the cycle
  // never takes it). Returns false with `reason` set when validate_command() refuses.
  bool submit(std::int64_t now_ns, const Command& command, const char** reason) override;

  // The cycle's thread: what arrived since the last call, at most one per kind, oldest first.
  // Never blocks, never allocates.
  void poll(CommandBatch& out) noexcept;

  std::uint64_t accepted(CommandKind kind) const {
    return accepted_[static_cast<std::size_t>(kind)].load(std::memory_order_relaxed);
  }
  std::uint64_t rejected(CommandKind kind) const {
    return rejected_[static_cast<std::size_t>(kind)].load(std::memory_order_relaxed);
  }

 private:
  std::mutex producers_;
  std::uint64_t next_seq_ = 1;  // guarded by producers_
  std::array<TripleBuffer<StampedCommand>, kNumCommandKinds> slots_{};
  std::array<std::atomic<std::uint64_t>, kNumCommandKinds> accepted_{};
  std::array<std::atomic<std::uint64_t>, kNumCommandKinds> rejected_{};
};

}  // namespace stride::firmware
