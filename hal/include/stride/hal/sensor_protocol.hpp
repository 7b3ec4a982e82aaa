// Frame formats of the project's own CAN sensors: a pelvis IMU and a 6-axis force/torque sensor in
// each ankle. Ids, scaling and byte order are written down in hal/PROTOCOLS.md. A sample spans
// several classic frames; each carries a sequence number so the receiver only assembles parts of
// the same sample, and never mixes an old orientation with a new rate.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>

#include "stride/hal/can_frame.hpp"

namespace stride::hal {

struct ImuSample {
  std::array<double, 4> world_q_imu_wxyz{1.0, 0.0, 0.0, 0.0};  // orientation estimate (AHRS)
  std::array<double, 3> gyro_radps{};                          // angular rate, IMU frame
  std::array<double, 3> accel_mps2{};                          // specific force, IMU frame
  // Decoded samples only (the encoder flags by the values): the rate or the specific force hit its
  // full scale at the sensor, the value clipped. A tumbling robot saturates the gyro, a hard
  // landing the accelerometer.
  bool gyro_saturated = false;
  bool accel_saturated = false;
};

struct FtSample {
  std::array<double, 3> force_N{};    // sensor frame
  std::array<double, 3> torque_Nm{};  // sensor frame, about the sensor origin
  // Decoded samples only: a force or torque hit its full scale at the sensor (value clipped).
  bool saturated = false;
};

// Full scales (PROTOCOLS.md, "Sensors"). Each value is an int16 with ±32767 spanning ± full scale;
// -32768 is reserved for "no valid value" and makes the frame malformed.
inline constexpr double kImuGyroFullScale_radps = 34.906585039886591;  // 2000 deg/s
inline constexpr double kImuAccelFullScale_mps2 = 16.0 * 9.80665;      // 16 g
inline constexpr double kFtForceFullScale_N = 2000.0;
inline constexpr double kFtTorqueFullScale_Nm = 200.0;
inline constexpr std::int16_t kSensorInvalidCode = -32768;

inline constexpr std::size_t kImuFrameCount = 3;  // ids base, base+1, base+2
inline constexpr std::size_t kFtFrameCount = 2;   // ids base, base+1

// Sensor side (simulated sensors). Values outside the representable range are saturated (and the
// frame's saturation flag set); non-finite values, or a quaternion that cannot be normalised, are
// sent as kSensorInvalidCode so that the receiver rejects them instead of trusting a made-up
// number. The quaternion is normalised before packing.
void imu_encode(std::uint32_t base_id, std::uint8_t seq, const ImuSample& sample,
                std::span<CanFrame, kImuFrameCount> out);
void ft_encode(std::uint32_t base_id, std::uint8_t seq, const FtSample& sample,
               std::span<CanFrame, kFtFrameCount> out);

// Receive side: feed it every frame; it claims the standard-id data frames in its id range,
// assembles a sample when all parts of one sequence number have arrived, and counts malformed
// parts (wrong length, remote/FD, reserved bits or codes, an impossible quaternion).
class ImuDecoder {
 public:
  explicit ImuDecoder(std::uint32_t base_id) : base_id_(base_id) {}
  // True when the frame's id belongs to this sensor (whether or not it was well formed).
  bool accept(const CanFrame& frame);
  // The newest complete sample since the last call, if any.
  std::optional<ImuSample> take();
  std::uint64_t malformed() const { return malformed_; }
  // Partly assembled samples abandoned because a part with another sequence number arrived.
  std::uint64_t incomplete() const { return incomplete_; }
  // Sequence number of the newest complete sample (meaningful once one was assembled).
  std::uint8_t last_seq() const { return last_seq_; }

 private:
  std::uint32_t base_id_;
  ImuSample partial_{};
  std::uint8_t seq_[kImuFrameCount]{};
  bool have_[kImuFrameCount]{};
  bool saturated_[kImuFrameCount]{};
  std::optional<ImuSample> complete_;
  std::uint64_t malformed_ = 0;
  std::uint64_t incomplete_ = 0;
  std::uint8_t last_seq_ = 0;
};

class FtDecoder {
 public:
  explicit FtDecoder(std::uint32_t base_id) : base_id_(base_id) {}
  bool accept(const CanFrame& frame);
  std::optional<FtSample> take();
  std::uint64_t malformed() const { return malformed_; }
  std::uint64_t incomplete() const { return incomplete_; }
  std::uint8_t last_seq() const { return last_seq_; }

 private:
  std::uint32_t base_id_;
  FtSample partial_{};
  std::uint8_t seq_[kFtFrameCount]{};
  bool have_[kFtFrameCount]{};
  bool saturated_[kFtFrameCount]{};
  std::optional<FtSample> complete_;
  std::uint64_t malformed_ = 0;
  std::uint64_t incomplete_ = 0;
  std::uint8_t last_seq_ = 0;
};

}  // namespace stride::hal
