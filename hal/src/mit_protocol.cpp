#include "stride/hal/mit_protocol.hpp"

#include <algorithm>
#include <cmath>

namespace stride::hal {

namespace {

constexpr std::uint8_t kSpecialFill = 0xFF;
constexpr std::uint8_t kEnterByte = 0xFC;
constexpr std::uint8_t kExitByte = 0xFD;
constexpr std::uint8_t kZeroByte = 0xFE;
// τ_ff code used instead of 0xFFC..0xFFE when every other field is at its maximum, so that the
// frame cannot read FF FF FF FF FF FF FF FC/FD/FE. 0xFFF (FF×8) is not special and stays.
constexpr std::uint32_t kTauBelowSpecial = 0xFFB;

bool range_ok(double lo, double hi) { return std::isfinite(lo) && std::isfinite(hi) && hi > lo; }

bool ranges_ok(const MitRanges& r) {
  return range_ok(r.p_min_rad, r.p_max_rad) && range_ok(r.v_min_radps, r.v_max_radps) &&
         range_ok(r.kp_min, r.kp_max) && range_ok(r.kd_min, r.kd_max) &&
         range_ok(r.tau_min_Nm, r.tau_max_Nm);
}

bool is_classic_data(const CanFrame& f) { return !f.remote && !f.extended && !f.fd; }

// Packs with clamping and tells whether clamping happened.
std::uint32_t pack(double x, double lo, double hi, unsigned bits, bool& clamped) {
  if (x < lo || x > hi) clamped = true;
  return mit_float_to_uint(x, lo, hi, bits);
}

// For the drive side: saturate, NaN to the minimum (an extreme value the host's plausibility checks
// notice, rather than a believable mid-range one).
std::uint32_t pack_saturating(double x, double lo, double hi, unsigned bits) {
  return mit_float_to_uint(std::isnan(x) ? lo : x, lo, hi, bits);
}

}  // namespace

std::uint32_t mit_float_to_uint(double x, double min, double max, unsigned bits) {
  const double full = static_cast<double>((std::uint32_t{1} << bits) - 1);
  if (!(x > min)) return 0;  // also NaN
  if (x >= max) return static_cast<std::uint32_t>(full);
  // The original MIT code truncates; rounding halves the worst-case quantisation error.
  const double code = std::floor((x - min) * full / (max - min) + 0.5);
  return static_cast<std::uint32_t>(std::clamp(code, 0.0, full));
}

double mit_uint_to_float(std::uint32_t x_int, double min, double max, unsigned bits) {
  const std::uint32_t full = (std::uint32_t{1} << bits) - 1;
  return static_cast<double>(x_int & full) * (max - min) / static_cast<double>(full) + min;
}

std::uint8_t mit_temperature_raw(double temperature_C) {
  if (std::isnan(temperature_C)) return 0;
  const double raw = std::floor(temperature_C + kMitTemperatureOffsetC + 0.5);
  return static_cast<std::uint8_t>(std::clamp(raw, 0.0, 255.0));
}

MitEncodeStatus mit_encode_command(std::uint32_t drive_id, const MitCommand& cmd,
                                   const MitRanges& ranges, CanFrame& out) {
  if (!ranges_ok(ranges)) return MitEncodeStatus::kBadRanges;
  if (!std::isfinite(cmd.p_rad) || !std::isfinite(cmd.v_radps) || !std::isfinite(cmd.kp) ||
      !std::isfinite(cmd.kd) || !std::isfinite(cmd.tau_ff_Nm)) {
    return MitEncodeStatus::kNonFinite;
  }
  bool clamped = false;
  const std::uint32_t p = pack(cmd.p_rad, ranges.p_min_rad, ranges.p_max_rad, 16, clamped);
  const std::uint32_t v = pack(cmd.v_radps, ranges.v_min_radps, ranges.v_max_radps, 12, clamped);
  const std::uint32_t kp = pack(cmd.kp, ranges.kp_min, ranges.kp_max, 12, clamped);
  const std::uint32_t kd = pack(cmd.kd, ranges.kd_min, ranges.kd_max, 12, clamped);
  std::uint32_t t = pack(cmd.tau_ff_Nm, ranges.tau_min_Nm, ranges.tau_max_Nm, 12, clamped);
  if (p == 0xFFFF && v == 0xFFF && kp == 0xFFF && kd == 0xFFF && t >= 0xFFC && t <= 0xFFE) {
    t = kTauBelowSpecial;
    clamped = true;
  }

  CanFrame f{};
  f.id = drive_id;
  f.len = 8;
  f.data[0] = static_cast<std::uint8_t>(p >> 8);
  f.data[1] = static_cast<std::uint8_t>(p & 0xFF);
  f.data[2] = static_cast<std::uint8_t>(v >> 4);
  f.data[3] = static_cast<std::uint8_t>(((v & 0xF) << 4) | (kp >> 8));
  f.data[4] = static_cast<std::uint8_t>(kp & 0xFF);
  f.data[5] = static_cast<std::uint8_t>(kd >> 4);
  f.data[6] = static_cast<std::uint8_t>(((kd & 0xF) << 4) | (t >> 8));
  f.data[7] = static_cast<std::uint8_t>(t & 0xFF);
  out = f;
  return clamped ? MitEncodeStatus::kClamped : MitEncodeStatus::kOk;
}

CanFrame mit_special_frame(std::uint32_t drive_id, MitSpecial which) {
  CanFrame f{};
  f.id = drive_id;
  f.len = 8;
  for (std::size_t i = 0; i < 7; ++i) f.data[i] = kSpecialFill;
  switch (which) {
    case MitSpecial::kEnterMotorMode:
      f.data[7] = kEnterByte;
      break;
    case MitSpecial::kExitMotorMode:
      f.data[7] = kExitByte;
      break;
    case MitSpecial::kSetZero:
      f.data[7] = kZeroByte;
      break;
    case MitSpecial::kNone:
      // Not a special frame: FF×8 is ignored by the classifier (and is a valid, if extreme,
      // setpoint). Callers should not ask for it.
      f.data[7] = kSpecialFill;
      break;
  }
  return f;
}

std::optional<std::uint8_t> mit_reply_drive_id(const CanFrame& frame) {
  if (frame.remote || frame.len == 0) return std::nullopt;
  return frame.data[0];
}

std::optional<MitReply> mit_decode_reply(const CanFrame& frame, const MitRanges& ranges) {
  if (!is_classic_data(frame) || frame.len < 6 || frame.len > 8 || !ranges_ok(ranges)) {
    return std::nullopt;
  }
  const auto& d = frame.data;
  const std::uint32_t p = (std::uint32_t{d[1]} << 8) | d[2];
  const std::uint32_t v = (std::uint32_t{d[3]} << 4) | (d[4] >> 4);
  const std::uint32_t t = (std::uint32_t{d[4] & 0xFu} << 8) | d[5];
  MitReply r;
  r.drive_id = d[0];
  r.p_rad = mit_uint_to_float(p, ranges.p_min_rad, ranges.p_max_rad, 16);
  r.v_radps = mit_uint_to_float(v, ranges.v_min_radps, ranges.v_max_radps, 12);
  r.tau_Nm = mit_uint_to_float(t, ranges.tau_min_Nm, ranges.tau_max_Nm, 12);
  r.has_temperature = frame.len >= 7;
  r.temperature_raw = r.has_temperature ? d[6] : 0;
  r.has_error = frame.len == 8;
  r.error_code = r.has_error ? d[7] : 0;
  return r;
}

MitSpecial mit_classify_special(const CanFrame& frame) {
  if (!is_classic_data(frame) || frame.len != 8) return MitSpecial::kNone;
  for (std::size_t i = 0; i < 7; ++i) {
    if (frame.data[i] != kSpecialFill) return MitSpecial::kNone;
  }
  switch (frame.data[7]) {
    case kEnterByte:
      return MitSpecial::kEnterMotorMode;
    case kExitByte:
      return MitSpecial::kExitMotorMode;
    case kZeroByte:
      return MitSpecial::kSetZero;
    default:
      return MitSpecial::kNone;
  }
}

std::optional<MitCommand> mit_decode_command(const CanFrame& frame, const MitRanges& ranges) {
  if (!is_classic_data(frame) || frame.len != 8 || !ranges_ok(ranges)) return std::nullopt;
  if (mit_classify_special(frame) != MitSpecial::kNone) return std::nullopt;
  const auto& d = frame.data;
  const std::uint32_t p = (std::uint32_t{d[0]} << 8) | d[1];
  const std::uint32_t v = (std::uint32_t{d[2]} << 4) | (d[3] >> 4);
  const std::uint32_t kp = (std::uint32_t{d[3] & 0xFu} << 8) | d[4];
  const std::uint32_t kd = (std::uint32_t{d[5]} << 4) | (d[6] >> 4);
  const std::uint32_t t = (std::uint32_t{d[6] & 0xFu} << 8) | d[7];
  MitCommand c;
  c.p_rad = mit_uint_to_float(p, ranges.p_min_rad, ranges.p_max_rad, 16);
  c.v_radps = mit_uint_to_float(v, ranges.v_min_radps, ranges.v_max_radps, 12);
  c.kp = mit_uint_to_float(kp, ranges.kp_min, ranges.kp_max, 12);
  c.kd = mit_uint_to_float(kd, ranges.kd_min, ranges.kd_max, 12);
  c.tau_ff_Nm = mit_uint_to_float(t, ranges.tau_min_Nm, ranges.tau_max_Nm, 12);
  return c;
}

CanFrame mit_encode_reply(std::uint32_t host_id, const MitReply& reply, const MitRanges& ranges) {
  const std::uint32_t p = pack_saturating(reply.p_rad, ranges.p_min_rad, ranges.p_max_rad, 16);
  const std::uint32_t v =
      pack_saturating(reply.v_radps, ranges.v_min_radps, ranges.v_max_radps, 12);
  const std::uint32_t t = pack_saturating(reply.tau_Nm, ranges.tau_min_Nm, ranges.tau_max_Nm, 12);
  CanFrame f{};
  f.id = host_id;
  f.data[0] = reply.drive_id;
  f.data[1] = static_cast<std::uint8_t>(p >> 8);
  f.data[2] = static_cast<std::uint8_t>(p & 0xFF);
  f.data[3] = static_cast<std::uint8_t>(v >> 4);
  f.data[4] = static_cast<std::uint8_t>(((v & 0xF) << 4) | (t >> 8));
  f.data[5] = static_cast<std::uint8_t>(t & 0xFF);
  f.len = 6;
  if (reply.has_temperature || reply.has_error) {
    f.data[6] = reply.has_temperature ? reply.temperature_raw : 0;
    f.len = 7;
  }
  if (reply.has_error) {
    f.data[7] = reply.error_code;
    f.len = 8;
  }
  return f;
}

}  // namespace stride::hal
