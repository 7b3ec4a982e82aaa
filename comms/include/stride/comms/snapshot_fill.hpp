// Filling a TelemetrySnapshot from the firmware's own state, on the real-time thread, right after
// a cycle: allocation free, no locks, bounded time (a few kilobytes copied). The publisher thread
// turns the snapshot into messages later.
//
//   comms::TelemetrySnapshot& s = *bridge.claim();     // or a member, then bridge.push(s)
//   comms::fill_cycle(cycle_index, core.state(), core.command(), report, core.timing(),
//                     period_ns, s);
//   controller_telemetry.fill(adapter, s);             // when the walking controller runs
//   bridge.commit();
#pragma once

#include <array>
#include <cstdint>

#include "stride/comms/telemetry_snapshot.hpp"
#include "stride/control/walking_controller.hpp"
#include "stride/firmware/cycle_core.hpp"
#include "stride/firmware/walking_controller_adapter.hpp"
#include "stride/hal/robot_hal.hpp"

namespace stride::comms {

// Stamp, cycle index, joints (state and this cycle's setpoints), IMU and the cycle's timing.
// Clears the has_* flags of the parts it does not fill.
void fill_cycle(std::uint64_t cycle, const hal::RobotState& state,
                const hal::RobotCommand& command, const firmware::CycleReport& report,
                const firmware::CycleTiming& timing, std::int64_t period_ns,
                TelemetrySnapshot& s) noexcept;

// The walking controller's estimate, state machine, references and footstep queue. Stateful:
// it compares the queue with the previous cycle's to number the steps, bump the queue revision
// and report which queued steps changed and why (StepCorrection).
class ControllerTelemetry {
 public:
  void fill(const control::WalkingController& walking, std::uint8_t mode,
            TelemetrySnapshot& s) noexcept;
  void fill(const firmware::WalkingControllerAdapter& adapter, TelemetrySnapshot& s) noexcept;

 private:
  void track_queue(const control::WalkingStats& stats, ControllerSnapshot& c) noexcept;

  bool primed_ = false;
  std::uint8_t last_state_ = 0;
  std::uint64_t last_steps_taken_ = 0;
  std::uint64_t last_adjustments_ = 0;
  std::uint64_t last_corrections_ = 0;  // trajectory-following corrections applied
  std::uint64_t revision_ = 0;
  std::uint32_t last_num_steps_ = 0;
  std::array<StepSnapshot, kMaxSnapshotSteps> last_steps_{};
};

// ControllerState_Constants::MODE_* of the adapter's mode.
std::uint8_t mode_code(firmware::WalkingControllerAdapter::Mode mode) noexcept;

}  // namespace stride::comms
