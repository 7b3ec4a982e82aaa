#include "stride/hal/sensor_protocol.hpp"

#include <algorithm>
#include <cmath>

namespace stride::hal {

namespace {

constexpr std::uint8_t kFrameLen = 8;
constexpr double kCodeMax = 32767.0;
constexpr std::uint8_t kFlagSaturated = 0x01;
constexpr std::uint8_t kVectorReservedBits = 0xFE;
constexpr std::uint8_t kQuatIndexMask = 0x03;
constexpr std::uint8_t kQuatReservedBits = 0xFC;
// Smallest-three: the three smaller quaternion components lie in [-1/√2, 1/√2], so they are scaled
// by √2 to use the whole int16 range (resolution 2.2e-5 per component).
constexpr double kQuatScale = 1.4142135623730951 * kCodeMax;
// Slack for quantisation when checking that a received quaternion is possible (4 codes ≈ 1e-4 on
// each component; 1e-3 leaves room and still catches garbage).
constexpr double kQuatTolerance = 1e-3;

std::int16_t to_code(double x, double full_scale, bool& saturated) {
  if (!std::isfinite(x)) return kSensorInvalidCode;
  if (std::abs(x) > full_scale) saturated = true;
  const double c = std::clamp(std::round(x / full_scale * kCodeMax), -kCodeMax, kCodeMax);
  return static_cast<std::int16_t>(c);
}

void put_i16(CanFrame& f, std::size_t at, std::int16_t v) {
  const auto u = static_cast<std::uint16_t>(v);
  f.data[at] = static_cast<std::uint8_t>(u >> 8);
  f.data[at + 1] = static_cast<std::uint8_t>(u & 0xFF);
}

std::int16_t get_i16(const CanFrame& f, std::size_t at) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>((f.data[at] << 8) | f.data[at + 1]));
}

// Layout shared by every sensor frame: B0 sequence number, B1 flags, B2..B7 three big-endian int16.
CanFrame make_frame(std::uint32_t id, std::uint8_t seq, std::uint8_t flags,
                    const std::array<std::int16_t, 3>& codes) {
  CanFrame f{};
  f.id = id;
  f.len = kFrameLen;
  f.data[0] = seq;
  f.data[1] = flags;
  for (std::size_t i = 0; i < 3; ++i) put_i16(f, 2 + 2 * i, codes[i]);
  return f;
}

CanFrame vector_frame(std::uint32_t id, std::uint8_t seq, const std::array<double, 3>& v,
                      double full_scale) {
  bool saturated = false;
  std::array<std::int16_t, 3> codes{};
  for (std::size_t i = 0; i < 3; ++i) codes[i] = to_code(v[i], full_scale, saturated);
  return make_frame(id, seq, saturated ? kFlagSaturated : 0, codes);
}

CanFrame quaternion_frame(std::uint32_t id, std::uint8_t seq, const std::array<double, 4>& q_wxyz) {
  const double norm = std::sqrt(q_wxyz[0] * q_wxyz[0] + q_wxyz[1] * q_wxyz[1] +
                                q_wxyz[2] * q_wxyz[2] + q_wxyz[3] * q_wxyz[3]);
  if (!std::isfinite(norm) || norm < 1e-9) {
    return make_frame(id, seq, 0, {kSensorInvalidCode, kSensorInvalidCode, kSensorInvalidCode});
  }
  std::size_t largest = 0;
  for (std::size_t i = 1; i < 4; ++i) {
    if (std::abs(q_wxyz[i]) > std::abs(q_wxyz[largest])) largest = i;
  }
  // q and -q are the same rotation: make the dropped component positive so that the receiver can
  // rebuild it as +sqrt(1 - sum of squares).
  const double sign = q_wxyz[largest] < 0.0 ? -1.0 : 1.0;
  std::array<std::int16_t, 3> codes{};
  for (std::size_t i = 0, k = 0; i < 4; ++i) {
    if (i == largest) continue;
    const double c = sign * q_wxyz[i] / norm;
    codes[k++] =
        static_cast<std::int16_t>(std::clamp(std::round(c * kQuatScale), -kCodeMax, kCodeMax));
  }
  return make_frame(id, seq, static_cast<std::uint8_t>(largest), codes);
}

bool frame_shape_ok(const CanFrame& f) { return f.len == kFrameLen && !f.remote && !f.fd; }

// Three codes of a vector frame, or false when one is reserved.
bool read_codes(const CanFrame& f, std::array<std::int16_t, 3>& codes) {
  for (std::size_t i = 0; i < 3; ++i) {
    codes[i] = get_i16(f, 2 + 2 * i);
    if (codes[i] == kSensorInvalidCode) return false;
  }
  return true;
}

bool decode_vector(const CanFrame& f, double full_scale, std::array<double, 3>& out,
                   bool& saturated) {
  if ((f.data[1] & kVectorReservedBits) != 0) return false;
  std::array<std::int16_t, 3> codes{};
  if (!read_codes(f, codes)) return false;
  for (std::size_t i = 0; i < 3; ++i) out[i] = codes[i] / kCodeMax * full_scale;
  saturated = (f.data[1] & kFlagSaturated) != 0;
  return true;
}

bool decode_quaternion(const CanFrame& f, std::array<double, 4>& q_wxyz) {
  if ((f.data[1] & kQuatReservedBits) != 0) return false;
  const std::size_t largest = f.data[1] & kQuatIndexMask;
  std::array<std::int16_t, 3> codes{};
  if (!read_codes(f, codes)) return false;
  std::array<double, 4> q{};
  double sum = 0.0;
  double biggest_small = 0.0;
  for (std::size_t i = 0, k = 0; i < 4; ++i) {
    if (i == largest) continue;
    q[i] = codes[k++] / kQuatScale;
    sum += q[i] * q[i];
    biggest_small = std::max(biggest_small, std::abs(q[i]));
  }
  if (sum > 1.0 + kQuatTolerance) return false;
  q[largest] = std::sqrt(std::max(0.0, 1.0 - sum));
  // The dropped component was the largest: anything else is corruption or a foreign frame.
  if (q[largest] + kQuatTolerance < biggest_small) return false;
  const double norm = std::sqrt(sum + q[largest] * q[largest]);
  for (double& c : q) c /= norm;
  q_wxyz = q;
  return true;
}

// Records part `i` of sample `seq` and reports whether all parts of that sample are in. Parts of
// another sequence number belong to a sample that can no longer complete: drop them, count once.
template <std::size_t N>
bool record_part(std::size_t i, std::uint8_t seq, bool saturated, std::uint8_t (&seqs)[N],
                 bool (&have)[N], bool (&sat)[N], std::uint64_t& incomplete) {
  bool abandoned = false;
  for (std::size_t j = 0; j < N; ++j) {
    if (have[j] && seqs[j] != seq) {
      have[j] = false;
      abandoned = true;
    }
  }
  if (abandoned) ++incomplete;
  seqs[i] = seq;
  have[i] = true;
  sat[i] = saturated;
  return std::all_of(have, have + N, [](bool h) { return h; });
}

template <std::size_t N>
bool any_of(const bool (&flags)[N]) {
  return std::any_of(flags, flags + N, [](bool f) { return f; });
}

bool in_range(const CanFrame& f, std::uint32_t base, std::size_t count) {
  return !f.extended && f.id >= base && f.id - base < count;
}

}  // namespace

void imu_encode(std::uint32_t base_id, std::uint8_t seq, const ImuSample& sample,
                std::span<CanFrame, kImuFrameCount> out) {
  out[0] = quaternion_frame(base_id, seq, sample.world_q_imu_wxyz);
  out[1] = vector_frame(base_id + 1, seq, sample.gyro_radps, kImuGyroFullScale_radps);
  out[2] = vector_frame(base_id + 2, seq, sample.accel_mps2, kImuAccelFullScale_mps2);
}

void ft_encode(std::uint32_t base_id, std::uint8_t seq, const FtSample& sample,
               std::span<CanFrame, kFtFrameCount> out) {
  out[0] = vector_frame(base_id, seq, sample.force_N, kFtForceFullScale_N);
  out[1] = vector_frame(base_id + 1, seq, sample.torque_Nm, kFtTorqueFullScale_Nm);
}

bool ImuDecoder::accept(const CanFrame& frame) {
  if (!in_range(frame, base_id_, kImuFrameCount)) return false;
  if (!frame_shape_ok(frame)) {
    ++malformed_;
    return true;
  }
  const std::size_t part = frame.id - base_id_;
  // Decode into a scratch copy so that a malformed part leaves the partial sample as it was.
  ImuSample next = partial_;
  bool saturated = false;
  bool ok = false;
  switch (part) {
    case 0:
      ok = decode_quaternion(frame, next.world_q_imu_wxyz);
      break;
    case 1:
      ok = decode_vector(frame, kImuGyroFullScale_radps, next.gyro_radps, saturated);
      break;
    default:
      ok = decode_vector(frame, kImuAccelFullScale_mps2, next.accel_mps2, saturated);
      break;
  }
  if (!ok) {
    ++malformed_;
    return true;
  }
  partial_ = next;
  const std::uint8_t seq = frame.data[0];
  if (record_part(part, seq, saturated, seq_, have_, saturated_, incomplete_)) {
    partial_.gyro_saturated = saturated_[1];
    partial_.accel_saturated = saturated_[2];
    complete_ = partial_;
    last_seq_ = seq;
    std::fill(std::begin(have_), std::end(have_), false);
  }
  return true;
}

std::optional<ImuSample> ImuDecoder::take() {
  std::optional<ImuSample> s = complete_;
  complete_.reset();
  return s;
}

bool FtDecoder::accept(const CanFrame& frame) {
  if (!in_range(frame, base_id_, kFtFrameCount)) return false;
  if (!frame_shape_ok(frame)) {
    ++malformed_;
    return true;
  }
  const std::size_t part = frame.id - base_id_;
  FtSample next = partial_;
  bool saturated = false;
  const bool ok = part == 0
                      ? decode_vector(frame, kFtForceFullScale_N, next.force_N, saturated)
                      : decode_vector(frame, kFtTorqueFullScale_Nm, next.torque_Nm, saturated);
  if (!ok) {
    ++malformed_;
    return true;
  }
  partial_ = next;
  const std::uint8_t seq = frame.data[0];
  if (record_part(part, seq, saturated, seq_, have_, saturated_, incomplete_)) {
    partial_.saturated = any_of(saturated_);
    complete_ = partial_;
    last_seq_ = seq;
    std::fill(std::begin(have_), std::end(have_), false);
  }
  return true;
}

std::optional<FtSample> FtDecoder::take() {
  std::optional<FtSample> s = complete_;
  complete_.reset();
  return s;
}

}  // namespace stride::hal
