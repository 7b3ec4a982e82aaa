#include "stride/comms/firmware_telemetry.hpp"

#include <algorithm>
#include <string>

#include "stride_msgs.h"

namespace stride::comms {
namespace {

namespace msg = stride_msgs::msg;
using firmware::Issue;
using firmware::SupervisorState;

// The wire values are the firmware's enums: a reordering on either side must break the build.
static_assert(static_cast<int>(SupervisorState::kDisarmed) ==
              msg::SupervisorState_Constants::STATE_DISARMED);
static_assert(static_cast<int>(SupervisorState::kActive) ==
              msg::SupervisorState_Constants::STATE_ACTIVE);
static_assert(static_cast<int>(SupervisorState::kFault) ==
              msg::SupervisorState_Constants::STATE_FAULT);
static_assert(static_cast<int>(SupervisorState::kOff) == msg::SupervisorState_Constants::STATE_OFF);
static_assert(static_cast<int>(Issue::kEStop) == msg::Fault_Constants::ISSUE_ESTOP);
static_assert(static_cast<int>(Issue::kFall) == msg::Fault_Constants::ISSUE_FALL);
static_assert(static_cast<int>(Issue::kDeadlineMisses) ==
              msg::Fault_Constants::ISSUE_DEADLINE_MISSES);
static_assert(static_cast<int>(Issue::kShuttingDown) == msg::Fault_Constants::ISSUE_SHUTTING_DOWN);

FaultSnapshot snapshot_of(const firmware::Finding& f, bool arm_refusal) {
  FaultSnapshot s;
  s.arm_refusal = arm_refusal;
  s.t_ns = f.t_ns;
  s.issue = static_cast<std::uint8_t>(f.issue);
  s.joint = f.joint;
  s.device = f.device;
  s.value = f.value;
  s.limit = f.limit;
  return s;
}

}  // namespace

void SupervisorTelemetry::fill(const firmware::Supervisor& sup, TelemetrySnapshot& s) noexcept {
  s.has_supervisor = true;
  SupervisorSnapshot& o = s.supervisor;
  const firmware::SupervisorCounters& c = sup.counters();
  o.state = static_cast<std::uint8_t>(sup.state());
  o.active_issue = static_cast<std::uint8_t>(sup.active_issue());
  o.fault_count = sup.fault_count();
  o.arm_requests = c.arm_requests;
  o.arms_refused = c.arms_refused;
  o.arms_completed = c.arms_completed;
  o.commands_forwarded = c.commands_forwarded;
  o.commands_rejected = c.commands_rejected;
  o.watchdog_stops = c.watchdog_stops;
  o.setpoints_clamped = c.setpoints_clamped;
  o.drive_gaps = c.drive_gaps;
  o.supported_damping_cycles = c.supported_damping_cycles;
  // New entries of the histories (written by the supervisor on this same thread).
  o.num_faults = 0;
  const auto& faults = sup.fault_history();
  while (faults_seen_ < faults.size() && o.num_faults < kMaxCycleFaults) {
    o.faults[o.num_faults++] = snapshot_of(faults[faults_seen_++], false);
  }
  const auto& refusals = sup.arm_refusals();
  while (refusals_seen_ < refusals.size() && o.num_faults < kMaxCycleFaults) {
    o.faults[o.num_faults++] = snapshot_of(refusals[refusals_seen_++], true);
  }
}

FirmwareTelemetry::FirmwareTelemetry(TelemetryBridge& bridge, const firmware::CycleCore& core,
                                     const firmware::Supervisor& supervisor,
                                     const firmware::WalkingControllerAdapter* walking)
    : bridge_(bridge),
      core_(core),
      supervisor_(supervisor),
      walking_(walking),
      period_ns_(core.options().period_ns) {}

void FirmwareTelemetry::after_cycle(std::int64_t /*wake_ns*/,
                                    const firmware::CycleReport& report) noexcept {
  const std::uint64_t cycle = cycle_++;
  TelemetrySnapshot* s = bridge_.claim();
  if (s == nullptr) return;  // full: dropped and counted by the ring
  fill_cycle(cycle, core_.state(), core_.command(), report, core_.timing(), period_ns_, *s);
  supervisor_telemetry_.fill(supervisor_, *s);
  if (walking_ != nullptr) controller_.fill(*walking_, *s);
  bridge_.commit();
}

std::string describe_fault(const FaultSnapshot& f, const firmware::RobotConfig& config) {
  firmware::Finding finding;
  finding.t_ns = f.t_ns;
  finding.issue = static_cast<Issue>(f.issue);
  finding.joint = f.joint;
  finding.device = f.device;
  finding.value = f.value;
  finding.limit = f.limit;
  return (f.arm_refusal ? "arm refused: " : "") + firmware::describe(finding, config);
}

}  // namespace stride::comms
