#include "stride/hal/gantry_protocol.hpp"

namespace stride::hal {

CanFrame gantry_frame(std::uint32_t id, GantryRequest request) {
  CanFrame f;
  f.id = id;
  if (request == GantryRequest::kNone) return f;
  f.len = kGantryFrameBytes;
  f.data[0] = kGantryMagic;
  f.data[1] = static_cast<std::uint8_t>(request);
  return f;
}

std::optional<GantryRequest> decode_gantry_frame(std::uint32_t id, const CanFrame& frame) {
  if (frame.extended || frame.remote || frame.fd || frame.id != id) return std::nullopt;
  if (frame.len != kGantryFrameBytes || frame.data[0] != kGantryMagic) return std::nullopt;
  const auto r = static_cast<GantryRequest>(frame.data[1]);
  if (r != GantryRequest::kHold && r != GantryRequest::kRelease) return std::nullopt;
  return r;
}

}  // namespace stride::hal
