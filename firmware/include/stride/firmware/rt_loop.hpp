// The real-time loop of the `stride` executable: the thread that runs CycleCore::run_once() on an
// absolute CLOCK_MONOTONIC schedule, and the process set-up it needs.
//
//   lock_memory()        mlockall(MCL_CURRENT | MCL_FUTURE): no page faults later (call after the
//                        big allocations, before the loop starts);
//   RtThread             a pthread created with SCHED_FIFO at the configured priority and pinned
//                        to the configured CPU; where that is not permitted (no CAP_SYS_NICE, a
//                        container, a CPU that does not exist) it warns and runs without;
//   RtLoop::run()        prefaults its stack, then: sleep until the deadline, run one cycle at the
//                        scheduled time, record it in the black box. A cycle that overruns by more
//                        than a period does not trigger a burst of catch-up cycles (which would
//                        flood the buses with back-to-back commands): the schedule skips the lost
//                        periods, counts them, and stays on the original grid.
// The loop ends when the supervisor is finished (after a shutdown).
#pragma once

#include <pthread.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "stride/firmware/black_box.hpp"
#include "stride/firmware/cycle_core.hpp"
#include "stride/firmware/supervisor.hpp"

namespace stride::firmware {

struct RealtimeReport {
  bool memory_locked = false;
  bool sched_fifo = false;
  int priority = 0;
  bool pinned = false;
  int cpu = -1;
  std::vector<std::string> warnings;
};

// mlockall; false (and a warning in `report`) when not permitted.
bool lock_memory(RealtimeReport& report);

class RtThread {
 public:
  // Starts `body` on a new thread with SCHED_FIFO `priority` (1..99) and, for cpu >= 0, pinned to
  // that CPU, falling back (with a warning in report()) to what is permitted. Throws
  // std::runtime_error when no thread can be created at all.
  RtThread(int priority, int cpu, std::function<void()> body);
  ~RtThread();
  RtThread(const RtThread&) = delete;
  RtThread& operator=(const RtThread&) = delete;

  void join();
  const RealtimeReport& report() const { return report_; }

 private:
  static void* trampoline(void* self);
  std::function<void()> body_;
  pthread_t thread_{};
  bool joinable_ = false;
  RealtimeReport report_;
};

struct RtLoopStats {
  std::uint64_t cycles = 0;
  std::uint64_t skipped_periods = 0;  // periods that never ran (overruns)
  std::int64_t first_wake_ns = 0;
  std::int64_t last_wake_ns = 0;
};

// Called on the real-time thread after every cycle, e.g. to hand telemetry off (comms'
// FirmwareTelemetry). Must not allocate, lock or block.
class CycleObserver {
 public:
  virtual ~CycleObserver() = default;
  virtual void after_cycle(std::int64_t wake_ns, const CycleReport& report) noexcept = 0;
};

class RtLoop {
 public:
  // `stop` (set from a signal handler, --duration, the script) asks the supervisor to shut down.
  RtLoop(CycleCore& core, Supervisor& supervisor, BlackBox* black_box, std::int64_t period_ns,
         const std::atomic<bool>& stop);

  // On the real-time thread. Returns once the supervisor is finished.
  void run();
  // Before run(); may be null.
  void set_observer(CycleObserver* observer) { observer_ = observer; }

  // Bytes of stack touched before the loop starts.
  static constexpr std::size_t kStackPrefaultBytes = 256 * 1024;

  // Consistent once run() returned; roughly current while it runs (for status lines).
  RtLoopStats stats() const;
  std::int64_t start_ns() const { return start_ns_.load(); }

 private:
  CycleCore& core_;
  Supervisor& supervisor_;
  BlackBox* black_box_;
  std::int64_t period_ns_;
  const std::atomic<bool>& stop_;
  CycleObserver* observer_ = nullptr;
  std::atomic<std::uint64_t> cycles_{0}, skipped_{0};
  std::atomic<std::int64_t> start_ns_{0}, last_wake_ns_{0};
};

}  // namespace stride::firmware
