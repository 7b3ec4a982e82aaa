// The `stride` executable's telemetry: after every cycle, on the real-time thread, fills a
// snapshot in place in the bridge's ring (joints, IMU, timing, the supervisor's state, counters
// and new faults, and, when the inner controller is the walking controller, its estimate, state
// machine and footstep queue) and commits it. Allocation free, lock free, bounded: a copy of a
// few kilobytes. When the ring is full the cycle's snapshot is dropped and counted; the cycle
// goes on.
//
//   comms::FirmwareTelemetry telemetry(bridge, core, supervisor, adapter /* or nullptr */);
//   loop.set_observer(&telemetry);   // RtLoop calls after_cycle() after every cycle
#pragma once

#include <cstdint>

#include "stride/comms/snapshot_fill.hpp"
#include "stride/comms/telemetry_bridge.hpp"
#include "stride/firmware/cycle_core.hpp"
#include "stride/firmware/rt_loop.hpp"
#include "stride/firmware/supervisor.hpp"
#include "stride/firmware/walking_controller_adapter.hpp"

namespace stride::comms {

// The supervisor's state, counters and the faults and arm refusals it recorded since the last
// call. Call on the cycle's thread (its histories are read without a lock).
class SupervisorTelemetry {
 public:
  void fill(const firmware::Supervisor& supervisor, TelemetrySnapshot& s) noexcept;

 private:
  std::size_t faults_seen_ = 0;
  std::size_t refusals_seen_ = 0;
};

class FirmwareTelemetry final : public firmware::CycleObserver {
 public:
  // `walking` may be null (another inner controller: no estimator or controller topics).
  FirmwareTelemetry(TelemetryBridge& bridge, const firmware::CycleCore& core,
                    const firmware::Supervisor& supervisor,
                    const firmware::WalkingControllerAdapter* walking);

  void after_cycle(std::int64_t wake_ns, const firmware::CycleReport& report) noexcept override;

 private:
  TelemetryBridge& bridge_;
  const firmware::CycleCore& core_;
  const firmware::Supervisor& supervisor_;
  const firmware::WalkingControllerAdapter* walking_;
  std::int64_t period_ns_;
  std::uint64_t cycle_ = 0;
  ControllerTelemetry controller_;
  SupervisorTelemetry supervisor_telemetry_;
};

// A fault's text for the faults topic (firmware::describe, with the config's names).
std::string describe_fault(const FaultSnapshot& f, const firmware::RobotConfig& config);

}  // namespace stride::comms
