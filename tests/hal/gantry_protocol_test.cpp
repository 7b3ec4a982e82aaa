// The gantry hoist's frame (hal/PROTOCOLS.md, "Rig devices: the gantry hoist").
#include "stride/hal/gantry_protocol.hpp"

#include <gtest/gtest.h>

namespace stride::hal {
namespace {

TEST(GantryProtocol, ReleaseAndHoldFramesAreTwoBytesMagicThenRequest) {
  const CanFrame r = gantry_frame(0x060, GantryRequest::kRelease);
  EXPECT_EQ(r.id, 0x060u);
  EXPECT_FALSE(r.extended);
  ASSERT_EQ(r.len, 2);
  EXPECT_EQ(r.data[0], 0xA5);
  EXPECT_EQ(r.data[1], 0x02);
  const CanFrame h = gantry_frame(0x061, GantryRequest::kHold);
  EXPECT_EQ(h.data[1], 0x01);
  EXPECT_EQ(decode_gantry_frame(0x060, r), GantryRequest::kRelease);
  EXPECT_EQ(decode_gantry_frame(0x061, h), GantryRequest::kHold);
}

TEST(GantryProtocol, AnythingElseIsNotAGantryRequest) {
  const CanFrame good = gantry_frame(0x060, GantryRequest::kRelease);
  EXPECT_FALSE(decode_gantry_frame(0x061, good));  // another id
  CanFrame f = good;
  f.len = 3;
  EXPECT_FALSE(decode_gantry_frame(0x060, f));  // wrong length
  f = good;
  f.data[0] = 0x5A;
  EXPECT_FALSE(decode_gantry_frame(0x060, f));  // no magic: some other node's frame
  f = good;
  f.data[1] = 0x03;
  EXPECT_FALSE(decode_gantry_frame(0x060, f));  // unknown request
  f = good;
  f.data[1] = 0x00;
  EXPECT_FALSE(decode_gantry_frame(0x060, f));  // "none" is never sent
  f = good;
  f.extended = true;
  EXPECT_FALSE(decode_gantry_frame(0x060, f));
  f = good;
  f.remote = true;
  EXPECT_FALSE(decode_gantry_frame(0x060, f));
  EXPECT_EQ(gantry_frame(0x060, GantryRequest::kNone).len, 0);
}

}  // namespace
}  // namespace stride::hal
