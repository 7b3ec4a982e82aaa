// The MIT ("mini cheetah", T-Motor/CubeMars AK "MIT mode") joint drive protocol on classic CAN.
// Bit layout and special frames: ../shared/ARCHITECTURE.md, "Joint drives"; written out again in
// hal/PROTOCOLS.md with worked examples. Both directions are here: the host side (firmware) and
// the drive side (the simulated drives in sim_hal) use the same packing code.
#pragma once

#include <cstdint>
#include <optional>

#include "stride/hal/can_frame.hpp"

namespace stride::hal {

// Value ranges a drive maps its integer fields onto. Configured per drive: the drive's firmware
// fixes them, and both ends must agree.
struct MitRanges {
  double p_min_rad = -12.5, p_max_rad = 12.5;
  double v_min_radps = -8.0, v_max_radps = 8.0;
  double kp_min = 0.0, kp_max = 500.0;      // N·m/rad
  double kd_min = 0.0, kd_max = 5.0;        // N·m·s/rad
  double tau_min_Nm = -144.0, tau_max_Nm = 144.0;
};

// Setpoint for one drive: tau = kp (p - q) + kd (v - dq) + tau_ff.
struct MitCommand {
  double p_rad = 0.0;
  double v_radps = 0.0;
  double kp = 0.0;
  double kd = 0.0;
  double tau_ff_Nm = 0.0;
};

struct MitReply {
  std::uint8_t drive_id = 0;
  double p_rad = 0.0;
  double v_radps = 0.0;
  double tau_Nm = 0.0;
  bool has_temperature = false;
  std::uint8_t temperature_raw = 0;  // byte 6 as sent by the drive (see PROTOCOLS.md for scaling)
  bool has_error = false;
  std::uint8_t error_code = 0;       // byte 7; 0 = no error
};

enum class MitSpecial : std::uint8_t { kNone, kEnterMotorMode, kExitMotorMode, kSetZero };

enum class MitEncodeStatus : std::uint8_t { kOk, kClamped, kNonFinite, kBadRanges };

// Host side. Clamps each field into its range before packing (the drive does not clamp); refuses
// NaN/inf (frame left untouched, kNonFinite returned: the caller must not send it).
MitEncodeStatus mit_encode_command(std::uint32_t drive_id, const MitCommand& cmd,
                                   const MitRanges& ranges, CanFrame& out);
// Special frames, 8 bytes: FF FF FF FF FF FF FF {FC enter, FD exit, FE set zero}.
CanFrame mit_special_frame(std::uint32_t drive_id, MitSpecial which);

// Drive id of a reply (byte 0) without decoding the rest; nullopt when the frame is too short.
std::optional<std::uint8_t> mit_reply_drive_id(const CanFrame& frame);
// Decodes a reply of 6 to 8 bytes; nullopt for any other length or a remote/extended/FD frame.
std::optional<MitReply> mit_decode_reply(const CanFrame& frame, const MitRanges& ranges);

// Drive side (simulated drives).
MitSpecial mit_classify_special(const CanFrame& frame);
std::optional<MitCommand> mit_decode_command(const CanFrame& frame, const MitRanges& ranges);
CanFrame mit_encode_reply(std::uint32_t host_id, const MitReply& reply, const MitRanges& ranges);

}  // namespace stride::hal
