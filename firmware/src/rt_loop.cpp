#include "stride/firmware/rt_loop.hpp"

#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace stride::firmware {
namespace {

std::string errno_text(int err) { return std::strerror(err); }

// Touches the stack the cycle will use so that its pages are resident (and, with mlockall,
// locked) before the first deadline.
__attribute__((noinline)) void prefault_stack() {
  volatile unsigned char buf[RtLoop::kStackPrefaultBytes];
  for (std::size_t i = 0; i < sizeof buf; i += 4096) buf[i] = 0;
  buf[sizeof buf - 1] = 0;
}

}  // namespace

bool lock_memory(RealtimeReport& report) {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    report.memory_locked = true;
    return true;
  }
  report.warnings.push_back("mlockall: " + errno_text(errno) +
                            " (memory not locked: page faults may delay cycles)");
  return false;
}

RtThread::RtThread(int priority, int cpu, std::function<void()> body) : body_(std::move(body)) {
  // The loop's stack: the prefault region plus room for the calls below it.
  constexpr std::size_t kStack = 2 * 1024 * 1024;
  auto try_create = [&](bool fifo, bool pin) -> int {
    pthread_attr_t attr;
    pthread_attr_init(&attr);
    pthread_attr_setstacksize(&attr, kStack);
    if (fifo) {
      pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
      pthread_attr_setschedpolicy(&attr, SCHED_FIFO);
      sched_param sp{};
      sp.sched_priority = priority;
      pthread_attr_setschedparam(&attr, &sp);
    }
    if (pin) {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(cpu, &set);
      pthread_attr_setaffinity_np(&attr, sizeof set, &set);
    }
    const int rc = pthread_create(&thread_, &attr, &RtThread::trampoline, this);
    pthread_attr_destroy(&attr);
    return rc;
  };

  bool fifo = true;
  bool pin = cpu >= 0 && cpu < CPU_SETSIZE;
  if (cpu >= CPU_SETSIZE)
    report_.warnings.push_back("realtime.cpu " + std::to_string(cpu) +
                               ": out of range, not pinned");
  int rc = try_create(fifo, pin);
  if (rc != 0 && pin) {
    // EINVAL: that CPU does not exist here (or is not in our cpuset).
    report_.warnings.push_back("CPU affinity " + std::to_string(cpu) + ": " + errno_text(rc) +
                               " (not pinned)");
    pin = false;
    rc = try_create(fifo, pin);
  }
  if (rc != 0 && fifo) {
    // EPERM: no CAP_SYS_NICE / RLIMIT_RTPRIO (containers, unprivileged users).
    report_.warnings.push_back("SCHED_FIFO priority " + std::to_string(priority) + ": " +
                               errno_text(rc) + " (running with the default scheduler)");
    fifo = false;
    rc = try_create(fifo, pin);
    if (rc != 0 && pin) {
      report_.warnings.push_back("CPU affinity " + std::to_string(cpu) + ": " + errno_text(rc) +
                                 " (not pinned)");
      pin = false;
      rc = try_create(fifo, pin);
    }
  }
  if (rc != 0) throw std::runtime_error("pthread_create: " + errno_text(rc));
  joinable_ = true;
  report_.sched_fifo = fifo;
  report_.priority = fifo ? priority : 0;
  report_.pinned = pin;
  report_.cpu = pin ? cpu : -1;
}

RtThread::~RtThread() { join(); }

void RtThread::join() {
  if (joinable_) {
    pthread_join(thread_, nullptr);
    joinable_ = false;
  }
}

void* RtThread::trampoline(void* self) {
  static_cast<RtThread*>(self)->body_();
  return nullptr;
}

RtLoop::RtLoop(CycleCore& core, Supervisor& supervisor, BlackBox* black_box, std::int64_t period_ns,
               const std::atomic<bool>& stop)
    : core_(core),
      supervisor_(supervisor),
      black_box_(black_box),
      period_ns_(period_ns),
      stop_(stop) {
  if (period_ns_ <= 0) throw std::invalid_argument("RtLoop: period must be > 0");
}

void RtLoop::run() {
  prefault_stack();
  std::int64_t wake = monotonic_now_ns() + period_ns_;
  start_ns_.store(wake);
  bool shutdown_asked = false;
  for (;;) {
    sleep_until_ns(wake);
    if (!shutdown_asked && stop_.load(std::memory_order_relaxed)) {
      supervisor_.request_shutdown();
      shutdown_asked = true;
    }
    const CycleReport r = core_.run_once(wake);
    if (black_box_) {
      black_box_->record(wake, static_cast<std::uint8_t>(supervisor_.state()),
                         static_cast<std::uint8_t>(supervisor_.active_issue()), r.timing,
                         core_.state(), core_.command());
    }
    if (observer_) observer_->after_cycle(wake, r);
    cycles_.fetch_add(1, std::memory_order_relaxed);
    last_wake_ns_.store(wake, std::memory_order_relaxed);
    if (supervisor_.finished()) break;

    wake += period_ns_;
    // When the cycle ended, from what the core measured: one clock read less per cycle (a system
    // call of 40-150 us inside user-mode Linux, where clock_gettime has no vDSO).
    const std::int64_t now =
        r.timing.wake_latency_ns >= 0
            ? wake - period_ns_ + r.timing.wake_latency_ns + r.timing.compute_ns
            : monotonic_now_ns();
    if (now - wake >= period_ns_) {
      // More than a whole period lost (a stall): skip the periods that are gone and stay on the
      // grid; at most one cycle then runs late, at once. A smaller overrun just runs the next
      // cycle late. Either way the late cycle counts as a deadline miss in the cycle timing.
      const std::int64_t lost = (now - wake) / period_ns_;
      wake += lost * period_ns_;
      skipped_.fetch_add(static_cast<std::uint64_t>(lost), std::memory_order_relaxed);
    }
  }
}

RtLoopStats RtLoop::stats() const {
  RtLoopStats s;
  s.cycles = cycles_.load();
  s.skipped_periods = skipped_.load();
  s.first_wake_ns = start_ns_.load();
  s.last_wake_ns = last_wake_ns_.load();
  return s;
}

}  // namespace stride::firmware
