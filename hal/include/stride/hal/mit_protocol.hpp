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
  double kp_min = 0.0, kp_max = 500.0;  // N·m/rad
  double kd_min = 0.0, kd_max = 5.0;    // N·m·s/rad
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
  std::uint8_t error_code = 0;  // byte 7; 0 = no error
};

enum class MitSpecial : std::uint8_t { kNone, kEnterMotorMode, kExitMotorMode, kSetZero };

enum class MitEncodeStatus : std::uint8_t { kOk, kClamped, kNonFinite, kBadRanges };

// The integer code of x on `bits` bits over [min, max]: x is clamped into the range, then
// (x - min)·(2^bits - 1)/(max - min) rounded to the nearest integer (half away from zero).
std::uint32_t mit_float_to_uint(double x, double min, double max, unsigned bits);
// The inverse: x_int·(max - min)/(2^bits - 1) + min (x_int is masked to `bits` bits).
double mit_uint_to_float(std::uint32_t x_int, double min, double max, unsigned bits);

// Temperature byte (reply B6): °C = raw - 40, i.e. -40 °C .. 215 °C in 1 °C steps, as the
// CubeMars AK drives send it. Both directions saturate; NaN encodes as 0 (-40 °C).
inline constexpr int kMitTemperatureOffsetC = 40;
inline double mit_temperature_C(std::uint8_t raw) {
  return static_cast<double>(raw) - kMitTemperatureOffsetC;
}
std::uint8_t mit_temperature_raw(double temperature_C);

// Host side. Clamps each field into its range before packing (the drive does not clamp); refuses
// NaN/inf (frame left untouched, kNonFinite returned: the caller must not send it). Invalid ranges
// (non-finite, or max <= min) give kBadRanges, frame untouched. A setpoint whose packing would
// collide with a special frame (every field at its maximum and τ_ff within 3 codes of it) has its
// τ_ff code lowered to 0xFFB and reports kClamped: it must never read as "set zero". The id is
// written as given; the bus refuses ids above 0x7FF (tx_dropped_invalid).
MitEncodeStatus mit_encode_command(std::uint32_t drive_id, const MitCommand& cmd,
                                   const MitRanges& ranges, CanFrame& out);
// Special frames, 8 bytes: FF FF FF FF FF FF FF {FC enter, FD exit, FE set zero}.
CanFrame mit_special_frame(std::uint32_t drive_id, MitSpecial which);

// Drive id of a reply (byte 0) without decoding the rest; nullopt when the frame has no data byte
// (len 0 or remote). A malformed reply (say 5 bytes) still yields its id, so that the HAL can
// charge the rejection to the drive.
std::optional<std::uint8_t> mit_reply_drive_id(const CanFrame& frame);
// Decodes a reply of 6 to 8 bytes; nullopt for any other length or a remote/extended/FD frame.
std::optional<MitReply> mit_decode_reply(const CanFrame& frame, const MitRanges& ranges);

// Drive side (simulated drives).
// kNone unless the frame is exactly FF FF FF FF FF FF FF {FC, FD, FE} (8 bytes, classic data).
MitSpecial mit_classify_special(const CanFrame& frame);
// An 8-byte classic data frame that is not a special frame; nullopt otherwise (a drive checks for
// special frames first, as the MIT firmware does, so those bit patterns are never setpoints).
std::optional<MitCommand> mit_decode_command(const CanFrame& frame, const MitRanges& ranges);
// 6 bytes, 7 with has_temperature, 8 with has_error (then B6 is sent too, 0 when
// !has_temperature). Values saturate into the ranges; NaN encodes as the range minimum.
CanFrame mit_encode_reply(std::uint32_t host_id, const MitReply& reply, const MitRanges& ranges);

}  // namespace stride::hal
