// A CAN frame as the HAL moves it: classic CAN 2.0 today, sized for CAN FD (64 data bytes) so that
// FD drives can be added without changing the interface.
#pragma once

#include <array>
#include <cstdint>
#include <span>

namespace stride::hal {

struct CanFrame {
  static constexpr std::uint8_t kMaxClassicLen = 8;
  static constexpr std::uint8_t kMaxFdLen = 64;

  std::uint32_t id = 0;   // 11-bit (or 29-bit when `extended`), without flag bits
  bool extended = false;  // 29-bit identifier
  bool remote = false;    // remote transmission request (classic only)
  bool fd = false;        // CAN FD frame
  std::uint8_t len = 0;   // data length in bytes
  std::array<std::uint8_t, kMaxFdLen> data{};
  std::int64_t stamp_ns = 0;  // receive time on CLOCK_MONOTONIC (0 when unknown)
  // An FD frame's flags as the kernel has them (canfd_frame.flags, low nibble: BRS 0x1, ESI 0x2,
  // and FDF 0x4 on frames received); sent with BRS/ESI as given. 0 on classic frames.
  std::uint8_t fd_flags = 0;

  std::span<const std::uint8_t> payload() const { return {data.data(), len}; }
};

}  // namespace stride::hal
