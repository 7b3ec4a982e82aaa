// The test rig's gantry hoist on CAN (PROTOCOLS.md, "Rig devices: the gantry hoist"): the
// firmware tells it to release the robot once the robot stands on its own, and to hold it again
// (a rig that can re-engage). One classic frame of 2 bytes from the host; the hoist never replies
// on the bus (an operator watches it).
#pragma once

#include <cstdint>
#include <optional>

#include "stride/hal/can_frame.hpp"
#include "stride/hal/robot_hal.hpp"

namespace stride::hal {

// Byte 0 of every gantry frame: a frame with this id but another first byte is not ours.
inline constexpr std::uint8_t kGantryMagic = 0xA5;
inline constexpr std::uint8_t kGantryFrameBytes = 2;

// kNone gives an empty frame (nothing to send); callers check the request first.
CanFrame gantry_frame(std::uint32_t id, GantryRequest request);
// The request a frame carries: nullopt unless id matches, the length is 2, byte 0 is the magic
// and byte 1 is kHold or kRelease.
std::optional<GantryRequest> decode_gantry_frame(std::uint32_t id, const CanFrame& frame);

}  // namespace stride::hal
