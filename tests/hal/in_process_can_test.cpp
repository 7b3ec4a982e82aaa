// The in-process wire: broadcast to every endpoint but the sender, bounded queues that count
// overflow, a wire that can be taken down.
#include "stride/hal/in_process_can.hpp"

#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "alloc_counter.hpp"

namespace stride::hal {
namespace {

CanFrame frame(std::uint32_t id, std::uint8_t b0 = 0) {
  CanFrame f;
  f.id = id;
  f.len = 1;
  f.data[0] = b0;
  return f;
}

TEST(InProcessCan, BroadcastReachesEveryoneButTheSender) {
  InProcessCanWire wire("bus0", 16);
  InProcessCanBus& host = wire.open_endpoint("host");
  InProcessCanBus& drive1 = wire.open_endpoint("drive1");
  InProcessCanBus& drive2 = wire.open_endpoint("drive2");
  EXPECT_EQ(host.name(), "host");
  EXPECT_EQ(wire.name(), "bus0");

  const CanFrame out[] = {frame(1, 0xA), frame(2, 0xB)};
  EXPECT_EQ(host.send(out), 2u);
  EXPECT_EQ(host.pending(), 0u);
  EXPECT_EQ(drive1.pending(), 2u);
  EXPECT_EQ(drive2.pending(), 2u);

  std::array<CanFrame, 8> in;
  ASSERT_EQ(drive1.receive(in), 2u);
  EXPECT_EQ(in[0].id, 1u);  // order kept
  EXPECT_EQ(in[0].data[0], 0xA);
  EXPECT_EQ(in[1].id, 2u);
  // A reply from drive 1 reaches the host and drive 2, not drive 1 itself.
  EXPECT_EQ(drive1.send(std::span<const CanFrame>(&out[0], 1)), 1u);
  EXPECT_EQ(host.receive(in), 1u);
  EXPECT_EQ(drive1.receive(in), 0u);
  EXPECT_EQ(drive2.receive(in), 3u);

  EXPECT_EQ(host.counters().tx_frames, 2u);
  EXPECT_EQ(host.counters().rx_frames, 1u);
  EXPECT_EQ(drive2.counters().rx_frames, 3u);
  EXPECT_EQ(host.state(), CanBusState::kActive);
}

TEST(InProcessCan, PartialReceiveKeepsTheRest) {
  InProcessCanWire wire("bus0", 8);
  InProcessCanBus& a = wire.open_endpoint("a");
  InProcessCanBus& b = wire.open_endpoint("b");
  const CanFrame out[] = {frame(1), frame(2), frame(3)};
  a.send(out);
  std::array<CanFrame, 2> in;
  ASSERT_EQ(b.receive(in), 2u);
  EXPECT_EQ(in[1].id, 2u);
  ASSERT_EQ(b.receive(in), 1u);
  EXPECT_EQ(in[0].id, 3u);
}

TEST(InProcessCan, OverflowDropsNewestAndCounts) {
  InProcessCanWire wire("bus0", 4);
  InProcessCanBus& a = wire.open_endpoint("a");
  InProcessCanBus& b = wire.open_endpoint("b");
  std::vector<CanFrame> out;
  for (std::uint32_t i = 0; i < 6; ++i) out.push_back(frame(i));
  EXPECT_EQ(a.send(out), 6u);  // the wire took them; the receiver's queue is what overflows
  EXPECT_EQ(a.counters().tx_frames, 6u);
  EXPECT_EQ(b.pending(), 4u);
  EXPECT_EQ(b.counters().rx_dropped_overflow, 2u);
  std::array<CanFrame, 8> in;
  ASSERT_EQ(b.receive(in), 4u);
  EXPECT_EQ(in[0].id, 0u);  // like a socket: the oldest stay, the newest are dropped
  EXPECT_EQ(in[3].id, 3u);
}

TEST(InProcessCan, RingWrapsOverManyCycles) {
  InProcessCanWire wire("bus0", 5);
  InProcessCanBus& a = wire.open_endpoint("a");
  InProcessCanBus& b = wire.open_endpoint("b");
  std::array<CanFrame, 5> in;
  std::uint32_t next = 0;
  for (int cycle = 0; cycle < 100; ++cycle) {
    const CanFrame out[] = {frame(next % 0x7FF), frame((next + 1) % 0x7FF),
                            frame((next + 2) % 0x7FF)};
    a.send(out);
    ASSERT_EQ(b.receive(in), 3u);
    for (std::size_t i = 0; i < 3; ++i) ASSERT_EQ(in[i].id, (next + i) % 0x7FF);
    next += 3;
  }
  EXPECT_EQ(b.counters().rx_dropped_overflow, 0u);
}

TEST(InProcessCan, DownWireRefusesAndRecovers) {
  InProcessCanWire wire("bus0", 8);
  InProcessCanBus& a = wire.open_endpoint("a");
  InProcessCanBus& b = wire.open_endpoint("b");
  const CanFrame one[] = {frame(1)};
  a.send(one);  // queued at b before the wire goes down
  wire.set_down(true);
  EXPECT_TRUE(wire.down());
  EXPECT_EQ(a.state(), CanBusState::kDown);
  EXPECT_EQ(b.state(), CanBusState::kDown);
  const CanFrame three[] = {frame(2), frame(3), frame(4)};
  EXPECT_EQ(a.send(three), 0u);
  EXPECT_EQ(a.counters().tx_dropped, 3u);
  EXPECT_EQ(a.counters().tx_dropped_netdown, 3u);
  std::array<CanFrame, 8> in;
  EXPECT_EQ(b.receive(in), 1u);  // what was already queued is still readable
  wire.set_down(false);
  EXPECT_EQ(a.state(), CanBusState::kActive);
  EXPECT_EQ(a.send(three), 3u);
  EXPECT_EQ(b.receive(in), 3u);
}

TEST(InProcessCan, InvalidFramesRefusedOthersSent) {
  InProcessCanWire wire("bus0", 8);
  InProcessCanBus& a = wire.open_endpoint("a");
  InProcessCanBus& b = wire.open_endpoint("b");
  CanFrame too_long = frame(1);
  too_long.len = 9;
  CanFrame bad_id = frame(0x800);
  const CanFrame out[] = {frame(1), too_long, bad_id, frame(2)};
  EXPECT_EQ(a.send(out), 2u);
  EXPECT_EQ(a.counters().tx_dropped_invalid, 2u);
  EXPECT_EQ(a.counters().tx_dropped, 2u);
  EXPECT_EQ(b.pending(), 2u);
}

TEST(InProcessCan, ZeroCapacityDropsEverything) {
  InProcessCanWire wire("bus0", 0);
  InProcessCanBus& a = wire.open_endpoint("a");
  InProcessCanBus& b = wire.open_endpoint("b");
  const CanFrame out[] = {frame(1)};
  a.send(out);
  std::array<CanFrame, 1> in;
  EXPECT_EQ(b.receive(in), 0u);
  EXPECT_EQ(b.counters().rx_dropped_overflow, 1u);
}

TEST(InProcessCan, SendAndReceiveDoNotAllocate) {
  InProcessCanWire wire("bus0", 64);
  InProcessCanBus& a = wire.open_endpoint("a");
  InProcessCanBus& b = wire.open_endpoint("b");
  std::array<CanFrame, 12> out;
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = frame(static_cast<std::uint32_t>(i + 1));
  std::array<CanFrame, 64> in;
  std::size_t n = 0;
  std::size_t got = 0;
  {
    test::AllocationCount count;
    for (int cycle = 0; cycle < 1000; ++cycle) {
      a.send(out);
      got += b.receive(in);
      b.send(std::span<const CanFrame>(in.data(), 12));
      got += a.receive(in);
    }
    n = count.count();
  }
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(got, 24000u);
}

}  // namespace
}  // namespace stride::hal
