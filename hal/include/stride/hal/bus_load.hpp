// CAN bus load of a robot configuration, counted worst case, so that a configuration that cannot
// keep its cycle rate is refused before the robot ever moves.
//
// Frame length: K. W. Tindell's response-time analysis as corrected in R. I. Davis, A. Burns,
// R. J. Bril, J. J. Lukkien, "Controller Area Network (CAN) schedulability analysis: Refuted,
// revisited and revised", Real-Time Systems 35(3), 2007, section 3: the longest transmission time
// of a classic frame with s data bytes is
//     C = (g + 8 s + 13 + floor((g + 8 s - 1) / 4)) bit times,
// g = 34 for an 11-bit identifier, 54 for a 29-bit one. The 13 are the bits not exposed to stuffing
// (CRC delimiter, ACK, end of frame, 3-bit interframe space); floor(...) is the worst-case number
// of stuff bits. An 8-byte frame with an 11-bit id is 111 bits nominal, 135 worst case.
//
// Load = sum over every periodic frame stream on the bus of (frames/s x worst-case bits/frame),
// divided by the bitrate. Every frame on the wire counts: commands, replies and sensor frames.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace stride::hal {

struct CanRobotConfig;

// Headroom kept on every bus: error frames, retransmissions and the occasional late cycle (which
// sends two cycles' frames back to back) must fit in the rest.
inline constexpr double kDefaultBusLoadBudget = 0.70;

// Nominal length of a classic frame on the wire (no stuff bits), interframe space included.
constexpr std::uint32_t can_frame_nominal_bits(std::uint32_t data_bytes, bool extended_id = false) {
  const std::uint32_t g = extended_id ? 54u : 34u;
  return g + 8u * data_bytes + 13u;
}

// Worst-case length of a classic frame (maximum bit stuffing), Davis et al. 2007 (see above).
constexpr std::uint32_t can_frame_worst_case_bits(std::uint32_t data_bytes,
                                                  bool extended_id = false) {
  const std::uint32_t g = extended_id ? 54u : 34u;
  return g + 8u * data_bytes + 13u + (g + 8u * data_bytes - 1u) / 4u;
}

static_assert(can_frame_nominal_bits(8) == 111);
static_assert(can_frame_worst_case_bits(8) == 135);
static_assert(can_frame_worst_case_bits(6) == 47 + 48 + (34 + 48 - 1) / 4);  // = 115

// One periodic source of frames on a bus ("6 joint commands", "IMU", ...).
struct FrameStream {
  std::string label;
  double frames_per_s = 0.0;
  std::uint32_t data_bytes = 8;
  bool extended_id = false;

  std::uint32_t bits_per_frame() const {
    return can_frame_worst_case_bits(data_bytes, extended_id);
  }
  double bits_per_s() const { return frames_per_s * bits_per_frame(); }
};

struct BusLoad {
  std::string bus_name;
  std::uint32_t bitrate_bps = 0;
  double cycle_rate_hz = 0.0;  // the control loop rate, to express the numbers per cycle
  std::vector<FrameStream> streams;

  double frames_per_s() const;
  double bits_per_s() const;
  double frames_per_cycle() const { return frames_per_s() / cycle_rate_hz; }
  double bits_per_cycle() const { return bits_per_s() / cycle_rate_hz; }
  // Fraction of the bus's capacity, 0..1 (may exceed 1 for an impossible configuration).
  double load() const { return bits_per_s() / static_cast<double>(bitrate_bps); }

  // One line with every number that went into the load, e.g.
  // "left_leg: 14 frames/cycle (6 joint commands x 135 bits, ...) = 1890 bits/cycle x 500 Hz =
  //  945000 bits/s on 1000000 bit/s = 94.5 %".
  std::string describe() const;
};

// The traffic of every bus of `config` (in config.buses order): per joint one 8-byte command and
// one reply of the configured length per cycle; per IMU 3 and per F/T sensor 2 frames of 8 bytes
// per sample, at the sensor's configured rate or, when none is configured, at the loop rate.
std::vector<BusLoad> compute_bus_loads(const CanRobotConfig& config);

// nullopt when the bus is within `budget` (fraction), otherwise the message saying so with the
// numbers: "bus 'left_leg': load 94.5 % over the 70 % budget: <describe()>".
std::optional<std::string> check_bus_load(const BusLoad& load, double budget);

}  // namespace stride::hal
