// CanBus helpers and the SocketCanBus failure path, which runs anywhere: on a kernel without CAN
// the socket cannot be created, on one with CAN the interface does not exist. Either way the
// error names the interface and the step.
#include "stride/hal/can_bus.hpp"

#include <gtest/gtest.h>

#include <string>

#include "stride/hal/socketcan_bus.hpp"

namespace stride::hal {
namespace {

TEST(CanBus, StateNames) {
  EXPECT_STREQ(to_string(CanBusState::kActive), "active");
  EXPECT_STREQ(to_string(CanBusState::kErrorWarning), "error-warning");
  EXPECT_STREQ(to_string(CanBusState::kErrorPassive), "error-passive");
  EXPECT_STREQ(to_string(CanBusState::kBusOff), "bus-off");
  EXPECT_STREQ(to_string(CanBusState::kDown), "down");
}

TEST(CanBus, FrameValidity) {
  CanFrame f;
  f.len = 8;
  f.id = 0x7FF;
  EXPECT_TRUE(can_frame_valid(f));
  f.id = 0x800;
  EXPECT_FALSE(can_frame_valid(f));
  f.extended = true;
  EXPECT_TRUE(can_frame_valid(f));
  f.id = 0x1FFF'FFFF;
  EXPECT_TRUE(can_frame_valid(f));
  f.id = 0x2000'0000;
  EXPECT_FALSE(can_frame_valid(f));
  f = CanFrame{};
  f.len = 9;
  EXPECT_FALSE(can_frame_valid(f));
  f.remote = true;
  f.len = 8;
  EXPECT_TRUE(can_frame_valid(f));
  f = CanFrame{};
  f.fd = true;
  for (std::uint8_t len : {0, 8, 12, 16, 20, 24, 32, 48, 64}) {
    f.len = len;
    EXPECT_TRUE(can_frame_valid(f)) << int{len};
  }
  for (std::uint8_t len : {9, 13, 63}) {
    f.len = len;
    EXPECT_FALSE(can_frame_valid(f)) << int{len};
  }
  f.len = 8;
  f.remote = true;
  EXPECT_FALSE(can_frame_valid(f));  // no remote frames in CAN FD
}

TEST(SocketCanBus, OpenFailureNamesInterfaceAndStep) {
  SocketCanOptions o;
  o.interface = "nocan9";
  try {
    SocketCanBus bus(o);
    FAIL() << "opened a CAN interface that does not exist";
  } catch (const SocketCanError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("SocketCanBus: nocan9: "), std::string::npos) << what;
    EXPECT_EQ(e.interface(), "nocan9");
    // No CAN in the kernel (this project's CI) or no such interface (a CAN-capable kernel).
    const int err = e.code().value();
    EXPECT_TRUE(err == EAFNOSUPPORT || err == ENODEV) << what;
  }
  std::string error;
  EXPECT_EQ(SocketCanBus::try_open(o, &error), nullptr);
  EXPECT_NE(error.find("nocan9"), std::string::npos) << error;
}

TEST(SocketCanBus, BadInterfaceNames) {
  std::string error;
  SocketCanOptions o;
  o.interface = "a-name-far-too-long-for-ifnamsiz";
  EXPECT_EQ(SocketCanBus::try_open(o, &error), nullptr);
  EXPECT_NE(error.find("interface name"), std::string::npos) << error;
  o.interface = "";
  EXPECT_EQ(SocketCanBus::try_open(o, &error), nullptr);
  EXPECT_NE(error.find("interface name"), std::string::npos) << error;
}

}  // namespace
}  // namespace stride::hal
