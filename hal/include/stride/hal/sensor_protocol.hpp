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
  std::array<double, 3> gyro_radps{};                           // angular rate, IMU frame
  std::array<double, 3> accel_mps2{};                           // specific force, IMU frame
};

struct FtSample {
  std::array<double, 3> force_N{};    // sensor frame
  std::array<double, 3> torque_Nm{};  // sensor frame, about the sensor origin
};

inline constexpr std::size_t kImuFrameCount = 3;  // ids base, base+1, base+2
inline constexpr std::size_t kFtFrameCount = 2;   // ids base, base+1

// Sensor side (simulated sensors). Values outside the representable range are saturated.
void imu_encode(std::uint32_t base_id, std::uint8_t seq, const ImuSample& sample,
                std::span<CanFrame, kImuFrameCount> out);
void ft_encode(std::uint32_t base_id, std::uint8_t seq, const FtSample& sample,
               std::span<CanFrame, kFtFrameCount> out);

// Receive side: feed it every frame; it claims the ones in its id range, assembles a sample when
// all parts of one sequence number have arrived, and counts malformed parts.
class ImuDecoder {
 public:
  explicit ImuDecoder(std::uint32_t base_id) : base_id_(base_id) {}
  // True when the frame's id belongs to this sensor (whether or not it was well formed).
  bool accept(const CanFrame& frame);
  // The newest complete sample since the last call, if any.
  std::optional<ImuSample> take();
  std::uint64_t malformed() const { return malformed_; }

 private:
  std::uint32_t base_id_;
  ImuSample partial_{};
  std::uint8_t seq_[kImuFrameCount]{};
  bool have_[kImuFrameCount]{};
  std::optional<ImuSample> complete_;
  std::uint64_t malformed_ = 0;
};

class FtDecoder {
 public:
  explicit FtDecoder(std::uint32_t base_id) : base_id_(base_id) {}
  bool accept(const CanFrame& frame);
  std::optional<FtSample> take();
  std::uint64_t malformed() const { return malformed_; }

 private:
  std::uint32_t base_id_;
  FtSample partial_{};
  std::uint8_t seq_[kFtFrameCount]{};
  bool have_[kFtFrameCount]{};
  std::optional<FtSample> complete_;
  std::uint64_t malformed_ = 0;
};

}  // namespace stride::hal
