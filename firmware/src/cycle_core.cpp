#include "stride/firmware/cycle_core.hpp"

#include <time.h>

#include <cerrno>
#include <stdexcept>

namespace stride::firmware {

std::int64_t monotonic_now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void sleep_until_ns(std::int64_t t_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t_ns % 1'000'000'000);
  // Absolute time: an interrupted sleep resumes towards the same deadline, with no drift.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

CycleCore::CycleCore(hal::RobotHal& hal, Controller& controller, CycleCoreOptions options)
    : hal_(hal), controller_(controller), options_(options) {
  if (options_.period_ns <= 0) throw std::invalid_argument("CycleCore: period_ns must be > 0");
  if (options_.deadline_ns < 0) throw std::invalid_argument("CycleCore: deadline_ns must be >= 0");
  if (options_.deadline_ns == 0) options_.deadline_ns = options_.period_ns;
  if (hal_.num_joints() > hal::kMaxJoints) {
    throw std::invalid_argument("CycleCore: the HAL has more joints than hal::kMaxJoints");
  }
}

CycleReport CycleCore::run_once(std::int64_t now_ns) {
  CycleReport report;
  const std::int64_t start_ns = monotonic_now_ns();

  report.read = hal_.read(now_ns, state_);

  command_.num_joints = hal_.num_joints();
  for (std::size_t i = 0; i < command_.num_joints; ++i) {
    command_.joints[i].request = hal::DriveRequest::kNone;
  }
  command_.gantry = hal::GantryRequest::kNone;
  controller_.step(now_ns, state_, command_);

  report.write = hal_.write(command_);
  const std::int64_t end_ns = monotonic_now_ns();

  report.timing.compute_ns = end_ns - start_ns;
  report.timing.scheduled_ns = now_ns;
  if (options_.time_source == TimeSource::kMonotonic) {
    report.timing.wake_latency_ns = start_ns - now_ns;
    report.timing.deadline_missed = end_ns - now_ns > options_.deadline_ns;
  } else {
    report.timing.wake_latency_ns = -1;
    report.timing.deadline_missed = report.timing.compute_ns > options_.deadline_ns;
  }
  timing_.record(report.timing);
  return report;
}

}  // namespace stride::firmware
