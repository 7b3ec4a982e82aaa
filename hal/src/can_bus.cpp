#include "stride/hal/can_bus.hpp"

namespace stride::hal {

const char* to_string(CanBusState s) {
  switch (s) {
    case CanBusState::kActive:
      return "active";
    case CanBusState::kErrorWarning:
      return "error-warning";
    case CanBusState::kErrorPassive:
      return "error-passive";
    case CanBusState::kBusOff:
      return "bus-off";
    case CanBusState::kDown:
      return "down";
  }
  return "unknown";
}

bool can_frame_valid(const CanFrame& frame) {
  const std::uint32_t max_id = frame.extended ? 0x1FFF'FFFFu : 0x7FFu;
  if (frame.id > max_id) return false;
  if (!frame.fd) return frame.len <= CanFrame::kMaxClassicLen;
  // CAN FD has no remote frames, and above 8 bytes only the lengths a DLC can express exist.
  if (frame.remote) return false;
  switch (frame.len) {
    case 12:
    case 16:
    case 20:
    case 24:
    case 32:
    case 48:
    case 64:
      return true;
    default:
      return frame.len <= CanFrame::kMaxClassicLen;
  }
}

}  // namespace stride::hal
