// The robot HAL over CAN: MIT-protocol joint drives plus the project's IMU and foot F/T sensors,
// spread over one or more buses. The same class drives the real robot (SocketCanBus), the HIL rig
// (SocketCanBus on vcan) and the lockstep simulator (InProcessCanBus): only the buses differ.
//
// Joint side vs drive side. A drive measures its own rotor-side angle p_drive (after its gear) with
// its own sign and zero. With `direction` d = +1 or -1 and `zero_offset_rad` o (the drive's
// reading, in drive units, when the joint is at its zero):
//     q   = d (p_drive - o)        p_drive = d q + o
//     dq  = d v_drive              v_drive = d dq
//     tau = d tau_drive            tau_drive = d tau      (kp, kd are sign-free)
// Calibration: put the joint at its URDF zero, read p_drive, that is `o`. The helper functions
// below implement exactly this; the simulated drives must use them too.
//
// Plausibility: a reply whose position is at either end of the drive's range (the 16-bit field
// saturated: the true position is unknown), outside the joint's calibrated range by more than
// `position_margin_rad`, or further from the last trusted position than the joint's velocity limit
// allows in the time since (plus one period and `jump_slack_rad` for timing jitter and encoder
// noise) is counted in JointState::rejected_frames and not applied. A real jump that persists
// is accepted once enough time has passed for the velocity limit to allow it, so a joint is never
// locked out forever; until then it goes stale, which the supervisor sees.
//
// Freshness: ages and "fresh" are measured on read()'s clock (now_ns), not on the frames' receive
// stamps, so that lockstep (simulated time, stamps 0) and real time behave the same. A sensor
// slower than the loop rate (rate_hz) is not fresh in every cycle; judge it by age_ns.
//
// Real-time: read() and write() neither allocate, lock nor block; every buffer is sized in the
// constructor.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "stride/hal/bus_load.hpp"
#include "stride/hal/can_bus.hpp"
#include "stride/hal/can_frame.hpp"
#include "stride/hal/mit_protocol.hpp"
#include "stride/hal/robot_hal.hpp"
#include "stride/hal/sensor_protocol.hpp"

namespace stride::hal {

struct CanBusConfig {
  std::string name;       // logical name, referenced by joints and sensors ("left_leg")
  std::string interface;  // OS interface ("can0", "vcan0"); informational for in-process buses
  std::uint32_t bitrate_bps = 1'000'000;
  std::uint32_t host_id = 0;  // every drive on this bus replies on this id; demultiplexed on byte 0
};

struct CanJointConfig {
  std::string name;
  std::size_t bus = 0;            // index into CanRobotConfig::buses
  std::uint32_t drive_id = 1;     // 1..255: the reply carries it in one byte
  int direction = 1;              // +1 or -1, see the header comment
  double zero_offset_rad = 0.0;   // drive-side reading at joint zero, see the header comment
  std::uint32_t reply_bytes = 8;  // the drive's reply length (6..8); other lengths are rejected
  MitRanges ranges{};
  // Calibrated joint-side limits, used for plausibility only (commands are not clamped here).
  double position_min_rad = -3.14;
  double position_max_rad = 3.14;
  double velocity_max_radps = 8.0;
};

struct CanImuConfig {
  std::size_t bus = 0;
  std::uint32_t base_id = 0x40;  // frames base_id .. base_id + kImuFrameCount - 1
  double rate_hz = 0.0;          // samples per second; 0 = one sample per control cycle
};

struct CanFtConfig {
  std::string name;
  std::size_t bus = 0;
  std::uint32_t base_id = 0x50;  // frames base_id .. base_id + kFtFrameCount - 1
  double rate_hz = 0.0;          // 0 = one sample per control cycle
};

// A rig's gantry hoist on one of the buses (gantry_protocol.hpp): one id, commands only.
struct CanGantryConfig {
  std::size_t bus = 0;
  std::uint32_t id = 0x060;
};

struct CanRobotConfig {
  std::vector<CanBusConfig> buses;
  std::vector<CanJointConfig> joints;  // RobotState::joints uses this order
  bool has_imu = false;
  CanImuConfig imu{};
  std::vector<CanFtConfig> ft_sensors;  // RobotState::ft uses this order
  bool has_gantry = false;
  CanGantryConfig gantry{};
  double loop_rate_hz = 500.0;
  double bus_load_budget = kDefaultBusLoadBudget;
  double position_margin_rad = 0.2;
  double jump_slack_rad = 0.05;
  // A babbling node must not keep read() busy: at most this many frames are drained per bus per
  // read(); the rest wait for the next cycle (and show up as growing latency, not as lost frames).
  std::size_t max_rx_frames_per_bus = 512;
};

// One problem found in a configuration. `path` uses the YAML config's key names
// ("joints[3].ranges.kp_max", "buses[1]") so the firmware's config loader can report it as is.
struct CanConfigIssue {
  std::string path;
  std::string message;
};

// Every problem in `config`: ranges, ids (1..255 for drives, 11-bit for everything, no id used
// twice on one bus), bus indices, joint limits representable in the drive's position range, sizes
// within kMaxJoints/kMaxFtSensors/kMaxBuses, and every bus within the load budget. Empty when
// valid.
std::vector<CanConfigIssue> validate(const CanRobotConfig& config);

// Joint side <-> drive side (see the header comment).
inline double drive_position_from_joint(const CanJointConfig& j, double q_rad) {
  return j.direction * q_rad + j.zero_offset_rad;
}
inline double joint_position_from_drive(const CanJointConfig& j, double p_drive_rad) {
  return j.direction * (p_drive_rad - j.zero_offset_rad);
}
inline double drive_signed_from_joint(const CanJointConfig& j, double x) { return j.direction * x; }
inline double joint_signed_from_drive(const CanJointConfig& j, double x) { return j.direction * x; }

// Counters of write() that JointState does not carry.
struct JointTxStats {
  std::uint64_t sent = 0;                // frames handed to the bus for this joint
  std::uint64_t clamped = 0;             // commands sent with at least one field clamped into range
  std::uint64_t refused_non_finite = 0;  // commands with a NaN/inf field: not sent
};

class CanRobotHal final : public RobotHal {
 public:
  // `buses[i]` carries `config.buses[i]`; the buses are owned by the caller and must outlive the
  // HAL. Throws std::invalid_argument naming the first problem when validate(config) finds any,
  // or when the bus list does not match.
  CanRobotHal(CanRobotConfig config, std::vector<CanBus*> buses);

  std::size_t num_joints() const override { return config_.joints.size(); }
  HalIoStats read(std::int64_t now_ns, RobotState& state) override;
  // Joints with index >= command.num_joints are treated as DriveRequest::kNone.
  HalIoStats write(const RobotCommand& command) override;

  const CanRobotConfig& config() const { return config_; }
  const JointTxStats& tx_stats(std::size_t joint) const { return tx_stats_[joint]; }

  // Frames drained per receive() call. Fixed so that read() needs no allocation.
  static constexpr std::size_t kRxBatch = 32;

 private:
  struct JointTrack {
    bool trusted = false;       // a plausible reply has been applied
    double q_rad = 0.0;         // last trusted joint-side position
    std::int64_t stamp_ns = 0;  // read() time of that reply
  };
  struct BusRuntime {
    CanBus* bus = nullptr;
    std::uint32_t host_id = 0;
    std::array<std::int16_t, 256> joint_of_drive{};  // drive id -> joint index, -1 = none
    std::vector<std::size_t> ft_indices;             // F/T sensors on this bus
    bool has_imu = false;
    std::vector<CanFrame> tx;  // capacity = joints on this bus
    std::size_t tx_count = 0;
    std::uint64_t unknown_id_frames = 0;
    std::uint64_t refused_frames = 0;  // never handed to the bus (non-finite...)
  };

  void handle_frame(BusRuntime& bus, const CanFrame& frame, std::int64_t now_ns);
  void handle_reply(std::size_t joint, const CanFrame& frame, std::int64_t now_ns);
  bool plausible(std::size_t joint, double q_rad, std::int64_t now_ns) const;

  CanRobotConfig config_;
  std::int64_t period_ns_;
  std::vector<BusRuntime> buses_;
  std::vector<CanFrame> rx_;
  std::vector<JointTrack> tracks_;
  std::vector<JointTxStats> tx_stats_;
  std::vector<ImuDecoder> imu_;  // zero or one
  std::vector<FtDecoder> ft_;
  std::int64_t imu_last_ns_ = 0;          // read() time of the newest IMU sample
  std::vector<std::int64_t> ft_last_ns_;  // same, per F/T sensor
  RobotState state_{};                    // authoritative copy; read() hands it out whole
};

}  // namespace stride::hal
