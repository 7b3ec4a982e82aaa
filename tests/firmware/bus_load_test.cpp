// Bus load arithmetic against hand computation.
#include "stride/hal/bus_load.hpp"

#include <gtest/gtest.h>

#include "stride/hal/can_robot_hal.hpp"

namespace stride::hal {
namespace {

TEST(BusLoad, FrameLengthsMatchDavis2007) {
  // C = g + 8n + 13 + floor((g + 8n - 1) / 4), g = 34 (11-bit id), g = 54 (29-bit id).
  EXPECT_EQ(can_frame_worst_case_bits(0), 34u + 0 + 13 + 33 / 4);  // 47 + 8 = 55
  EXPECT_EQ(can_frame_worst_case_bits(0), 55u);
  EXPECT_EQ(can_frame_worst_case_bits(6), 34u + 48 + 13 + 81 / 4);  // 95 + 20 = 115
  EXPECT_EQ(can_frame_worst_case_bits(6), 115u);
  EXPECT_EQ(can_frame_worst_case_bits(8), 135u);                           // 111 + floor(97/4) = 24
  EXPECT_EQ(can_frame_worst_case_bits(8, true), 54u + 64 + 13 + 117 / 4);  // 131 + 29 = 160
  EXPECT_EQ(can_frame_nominal_bits(8), 111u);
  for (std::uint32_t n = 0; n <= 8; ++n) {
    // The brief's form: 47 + 8n + floor((34 + 8n - 1) / 4).
    EXPECT_EQ(can_frame_worst_case_bits(n), 47 + 8 * n + (34 + 8 * n - 1) / 4) << n;
  }
}

CanRobotConfig one_bus(std::size_t joints, double rate_hz) {
  CanRobotConfig c;
  c.buses = {{"b", "can0", 1'000'000, 0}};
  for (std::size_t i = 0; i < joints; ++i) {
    CanJointConfig j;
    j.name = "j";  // (not "j" + to_string: gcc 12 -Wrestrict false positive, PR105329)
    j.name += std::to_string(i);
    j.drive_id = static_cast<std::uint32_t>(i + 1);
    c.joints.push_back(j);
  }
  c.loop_rate_hz = rate_hz;
  return c;
}

TEST(BusLoad, JointsAndSensors) {
  // 3 joints + IMU + one F/T at 500 Hz: (3 + 3 + 3 + 2) frames x 135 bits = 1485 bits/cycle,
  // x 500 = 742 500 bit/s = 74.25 % of 1 Mbit/s.
  CanRobotConfig c = one_bus(3, 500.0);
  c.has_imu = true;
  c.imu = {0, 0x40, 0.0};
  c.ft_sensors = {{"l_foot", 0, 0x50, 0.0}};
  const std::vector<BusLoad> loads = compute_bus_loads(c);
  ASSERT_EQ(loads.size(), 1u);
  EXPECT_DOUBLE_EQ(loads[0].frames_per_cycle(), 11.0);
  EXPECT_DOUBLE_EQ(loads[0].bits_per_cycle(), 1485.0);
  EXPECT_DOUBLE_EQ(loads[0].bits_per_s(), 742'500.0);
  EXPECT_DOUBLE_EQ(loads[0].load(), 0.7425);
  const auto msg = check_bus_load(loads[0], 0.70);
  ASSERT_TRUE(msg.has_value());
  EXPECT_NE(msg->find("load 74.2 % over the 70 % budget"), std::string::npos) << *msg;
  EXPECT_NE(msg->find("11 frames/cycle"), std::string::npos) << *msg;
  EXPECT_NE(msg->find("3 IMU frames x 135 bits"), std::string::npos) << *msg;
  EXPECT_NE(msg->find("742500 bits/s on 1000000 bit/s"), std::string::npos) << *msg;
  EXPECT_FALSE(check_bus_load(loads[0], 0.75).has_value());

  // The same bus with the sensors at 250 Hz: 1485 - (5 x 135) / 2 = 1147.5 bits/cycle = 57.4 %.
  c.imu.rate_hz = 250.0;
  c.ft_sensors[0].rate_hz = 250.0;
  EXPECT_DOUBLE_EQ(compute_bus_loads(c)[0].bits_per_cycle(), 1147.5);
}

TEST(BusLoad, ShortRepliesCountWithTheirLength) {
  // 6-byte replies: 135 + 115 = 250 bits per joint and cycle; 5 joints at 500 Hz =
  // 5 x 250 x 500 = 625 000 bit/s = 62.5 %.
  CanRobotConfig c = one_bus(5, 500.0);
  for (CanJointConfig& j : c.joints) j.reply_bytes = 6;
  EXPECT_DOUBLE_EQ(compute_bus_loads(c)[0].load(), 0.625);
}

TEST(BusLoad, JointsPerBusLimits) {
  // 8-byte replies: 270 bits per joint and cycle.
  //  500 Hz: 5 joints = 675 000 bit/s = 67.5 % (fits 70 %), 6 joints = 81 % (does not).
  //  1 kHz:  2 joints = 54 %, 3 joints = 81 %.
  EXPECT_DOUBLE_EQ(compute_bus_loads(one_bus(5, 500.0))[0].load(), 0.675);
  EXPECT_DOUBLE_EQ(compute_bus_loads(one_bus(6, 500.0))[0].load(), 0.81);
  EXPECT_DOUBLE_EQ(compute_bus_loads(one_bus(2, 1000.0))[0].load(), 0.54);
  EXPECT_DOUBLE_EQ(compute_bus_loads(one_bus(3, 1000.0))[0].load(), 0.81);
  EXPECT_TRUE(validate(one_bus(5, 500.0)).empty());
  const std::vector<CanConfigIssue> issues = validate(one_bus(3, 1000.0));
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].path, "buses[0]");
  EXPECT_NE(issues[0].message.find("81.0 % over the 70 % budget"), std::string::npos)
      << issues[0].message;
}

TEST(BusLoad, SlowerBitrate) {
  // 2 joints at 500 Hz on 500 kbit/s: 4 x 135 x 500 = 270 000 bit/s = 54 %.
  CanRobotConfig c = one_bus(2, 500.0);
  c.buses[0].bitrate_bps = 500'000;
  EXPECT_DOUBLE_EQ(compute_bus_loads(c)[0].load(), 0.54);
}

}  // namespace
}  // namespace stride::hal
