// The one interface through which the firmware sees a robot, real, on vcan or simulated in-process
// (in the spirit of ros2_control's read()/write() hardware interface). States carry their age so
// that the supervisor can tell a live sensor from a dead one; nothing here blocks.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "stride/hal/can_bus.hpp"

namespace stride::hal {

inline constexpr std::size_t kMaxJoints = 24;
inline constexpr std::size_t kMaxFtSensors = 4;
inline constexpr std::size_t kMaxBuses = 8;

// Joint-side values: the drive's direction and zero offset are already applied.
struct JointState {
  double q_rad = 0.0;
  double dq_radps = 0.0;
  double tau_Nm = 0.0;
  bool has_temperature = false;
  double temperature_C = 0.0;
  std::uint8_t drive_error = 0;    // the drive's own error byte, 0 = none
  bool valid = false;              // at least one reply has ever arrived
  bool fresh = false;              // a reply arrived during the last read()
  std::int64_t age_ns = 0;         // since the newest reply (meaningless while !valid)
  std::uint32_t missed_reads = 0;  // consecutive read() calls without a reply
  // Frames with this drive's id that were malformed or implausible.
  std::uint64_t rejected_frames = 0;
};

struct ImuState {
  std::array<double, 4> world_q_imu_wxyz{1.0, 0.0, 0.0, 0.0};
  std::array<double, 3> gyro_radps{};
  std::array<double, 3> accel_mps2{};
  // The newest sample's rate or specific force was clipped at the sensor's full scale.
  bool gyro_saturated = false;
  bool accel_saturated = false;
  bool valid = false;
  bool fresh = false;
  std::int64_t age_ns = 0;
  std::uint32_t missed_reads = 0;
  std::uint64_t rejected_frames = 0;
};

struct FtState {
  std::array<double, 3> force_N{};
  std::array<double, 3> torque_Nm{};
  bool valid = false;
  bool fresh = false;
  std::int64_t age_ns = 0;
  std::uint32_t missed_reads = 0;
  std::uint64_t rejected_frames = 0;
};

struct BusStatus {
  CanBusState state = CanBusState::kActive;
  CanBusCounters counters{};
  std::uint64_t unknown_id_frames = 0;  // frames nobody on this bus claimed
};

struct RobotState {
  std::int64_t stamp_ns = 0;  // time passed to read()
  std::size_t num_joints = 0;
  std::array<JointState, kMaxJoints> joints{};
  ImuState imu{};
  std::size_t num_ft = 0;
  std::array<FtState, kMaxFtSensors> ft{};
  std::size_t num_buses = 0;
  std::array<BusStatus, kMaxBuses> buses{};
};

// What to send a drive this cycle: exactly one frame per joint, or none.
enum class DriveRequest : std::uint8_t {
  kNone,  // send nothing (disarmed: the drive times out and stays limp)
  kEnterMotorMode,
  kExitMotorMode,
  kSetZero,
  kCommand,  // an impedance setpoint
};

// Joint-side setpoint: tau = kp (q - q_meas) + kd (dq - dq_meas) + tau_ff.
struct JointCommand {
  DriveRequest request = DriveRequest::kNone;
  double q_rad = 0.0;
  double dq_radps = 0.0;
  double kp_Nm_per_rad = 0.0;
  double kd_Nm_s_per_rad = 0.0;
  double tau_ff_Nm = 0.0;
};

// A test rig's gantry hoist (where the robot has one): hold the robot, or release it.
enum class GantryRequest : std::uint8_t { kNone = 0, kHold = 1, kRelease = 2 };

struct RobotCommand {
  std::size_t num_joints = 0;
  std::array<JointCommand, kMaxJoints> joints{};
  GantryRequest gantry = GantryRequest::kNone;  // kNone: nothing to the hoist this cycle
};

struct HalIoStats {
  std::size_t frames_sent = 0;
  std::size_t frames_dropped = 0;  // not sent: queue full, interface down, refused
  std::size_t frames_received = 0;
};

class RobotHal {
 public:
  virtual ~RobotHal() = default;
  virtual std::size_t num_joints() const = 0;
  // Drains every bus without blocking and updates `state` (which persists between calls: stale
  // entries keep their last value and grow older). `now_ns` is the caller's clock (monotonic on
  // the robot, simulated time in lockstep).
  virtual HalIoStats read(std::int64_t now_ns, RobotState& state) = 0;
  // Sends this cycle's frames, batched per bus. Never blocks; what cannot be sent is dropped and
  // counted.
  virtual HalIoStats write(const RobotCommand& command) = 0;
};

}  // namespace stride::hal
