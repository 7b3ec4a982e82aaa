// The real-time hand-off: a bounded single-producer single-consumer ring of plain values. The
// control thread pushes one telemetry snapshot per cycle; the publisher thread, at normal
// priority, pops them and calls Fast DDS (whose write() allocates and can stall for milliseconds,
// so it must never run on the control thread).
//
// Properties the control thread relies on:
//   - wait-free push: a bounded number of instructions, no lock, no system call, no allocation;
//   - drop on full: when the consumer has fallen behind, the new value is refused and counted
//     (dropped()); the producer never waits for, or overwrites under, a reader;
//   - preallocated: all slots are allocated and written once in the constructor, so that no page
//     fault happens on the first pass either (the control thread should still mlockall()).
// Indices are 64-bit counters that never wrap in practice (2^64 cycles at 1 kHz: 584 million
// years), so full/empty need no extra state: used = head - tail.
//
// The classic Lamport ring with cached indices (each side keeps a copy of the other's index and
// re-reads the shared one only when the copy says full/empty), which keeps the two cache lines
// from bouncing between cores on every operation.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <type_traits>

namespace stride::comms {

template <class T>
class SpscRing {
  // Plain data only: a slot is overwritten by assignment and read by copy, never destroyed while
  // in use, and a copy must not allocate.
  static_assert(std::is_trivially_copyable_v<T>, "SpscRing holds plain (trivially copyable) data");

 public:
  // `capacity` is rounded up to a power of two (>= 2) so that an index maps to a slot by masking.
  explicit SpscRing(std::size_t capacity) : mask_(round_up(capacity) - 1) {
    slots_ = std::make_unique<T[]>(mask_ + 1);  // value-initialised: every page touched now
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  std::size_t capacity() const noexcept { return mask_ + 1; }

  // ---- producer (one thread) ----

  // Copies `value` in; false (and counted as dropped) when the ring is full.
  bool try_push(const T& value) noexcept {
    T* slot = claim();
    if (slot == nullptr) return false;
    *slot = value;
    commit();
    return true;
  }

  // Zero-copy push: the free slot to fill in place, or nullptr (counted as dropped) when full.
  // Follow a non-null claim() with commit(); until then the consumer cannot see the slot.
  T* claim() noexcept {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_cache_ > mask_) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head - tail_cache_ > mask_) {
        // Only the producer writes the counter: a plain load + store is enough, and cheaper than
        // an atomic read-modify-write.
        dropped_.store(dropped_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
        return nullptr;
      }
    }
    return &slots_[head & mask_];
  }
  void commit() noexcept {
    const std::uint64_t head = head_.load(std::memory_order_relaxed) + 1;
    head_.store(head, std::memory_order_release);  // the slot's contents become visible
    // Against the consumer's tail as it is now: the cached one is refreshed only when the ring
    // looks full, and measured against it every ring "filled up" after `capacity` pushes (the
    // HIL's telemetry reported a high water of 1024 of 1024 with its largest latency 0.5 s).
    const std::uint64_t used = head - tail_.load(std::memory_order_relaxed);
    if (used > high_water_.load(std::memory_order_relaxed)) {
      high_water_.store(used, std::memory_order_relaxed);
    }
  }

  // ---- consumer (one thread) ----

  // The oldest value, or nullptr when empty. Valid until pop().
  const T* front() noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail == head_cache_) return nullptr;
    }
    return &slots_[tail & mask_];
  }
  void pop() noexcept {
    tail_.store(tail_.load(std::memory_order_relaxed) + 1, std::memory_order_release);
  }
  bool try_pop(T& out) noexcept {
    const T* v = front();
    if (v == nullptr) return false;
    out = *v;
    pop();
    return true;
  }

  // ---- either side, any time (monotonic counters; a snapshot, not a synchronisation) ----
  std::uint64_t pushed() const noexcept { return head_.load(std::memory_order_relaxed); }
  std::uint64_t popped() const noexcept { return tail_.load(std::memory_order_relaxed); }
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  // Most values ever waiting at once, as the producer saw it (an upper bound: its copy of the
  // consumer's index may lag): how close the ring came to full.
  std::uint64_t high_water() const noexcept { return high_water_.load(std::memory_order_relaxed); }

 private:
  static std::size_t round_up(std::size_t n) {
    std::size_t p = 2;
    while (p < n) p *= 2;
    return p;
  }

  // 64 bytes: the cache line of the x86-64 and ARMv8 cores this runs on. Producer-written and
  // consumer-written fields sit on separate lines so that neither side's writes invalidate the
  // other's line on every operation.
  static constexpr std::size_t kLine = 64;

  const std::size_t mask_;
  std::unique_ptr<T[]> slots_;

  alignas(kLine) std::atomic<std::uint64_t> head_{0};  // next slot to write (producer)
  std::uint64_t tail_cache_ = 0;                       // producer's copy of tail_
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> high_water_{0};

  alignas(kLine) std::atomic<std::uint64_t> tail_{0};  // next slot to read (consumer)
  std::uint64_t head_cache_ = 0;                       // consumer's copy of head_
};

}  // namespace stride::comms
