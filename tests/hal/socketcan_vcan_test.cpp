// SocketCanBus on real kernel CAN sockets over vcan0/vcan1, with can-utils and iproute2 as
// independent witnesses. Run through toolchain/vcan-run -n 2 (ctest does: label vcan).
//
// Timing inside user-mode Linux is not the robot's (one CPU, ~50 µs per system call): the
// throughput tests print what they measure and assert only that every frame arrived; the
// non-blocking tests assert bounds far above a non-blocking call and far below a blocking one.
#include <gtest/gtest.h>
#include <linux/can.h>
#include <net/if.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numeric>
#include <set>
#include <vector>

#include "alloc_counter.hpp"
#include "stride/hal/mit_protocol.hpp"
#include "stride/hal/socketcan_bus.hpp"
#include "vcan_tools.hpp"

namespace stride::hal {
namespace {

using test::Candump;
using test::candump_text;
using test::now_ns;
using test::pump_until;
using test::receive_for;
using test::sh;

constexpr std::uint32_t kHostId = 0x000;  // all drives reply on this id (demultiplexed on B0)
constexpr std::size_t kJoints = 12;

SocketCanOptions options(const std::string& iface) {
  SocketCanOptions o;
  o.interface = iface;
  o.reopen_interval_ns = 0;  // recover on the first call after a change: tests need no waiting
  return o;
}

SocketCanOptions host_options(const std::string& iface) {
  SocketCanOptions o = options(iface);
  o.filters = {{.id = kHostId, .mask = 0x7FF}};
  return o;
}

SocketCanOptions drives_options(const std::string& iface) {
  SocketCanOptions o = options(iface);
  for (std::uint32_t id = 1; id <= kJoints; ++id) o.filters.push_back({.id = id, .mask = 0x7FF});
  return o;
}

std::array<CanFrame, kJoints> joint_commands(int cycle) {
  std::array<CanFrame, kJoints> frames;
  for (std::size_t j = 0; j < kJoints; ++j) {
    const MitCommand c{.p_rad = 0.1 * static_cast<double>(j) + 1e-3 * (cycle % 100),
                       .v_radps = 0.0,
                       .kp = 40.0,
                       .kd = 1.0,
                       .tau_ff_Nm = 0.5};
    mit_encode_command(static_cast<std::uint32_t>(j + 1), c, MitRanges{}, frames[j]);
  }
  return frames;
}

std::uint64_t dropped_sum(const CanBusCounters& c) {
  return c.tx_dropped_nobufs + c.tx_dropped_netdown + c.tx_dropped_invalid + c.tx_errors_other;
}

struct Stats {
  double mean_us = 0, p50_us = 0, p99_us = 0, max_us = 0;
};

Stats stats_of(std::vector<double> us) {
  Stats s;
  if (us.empty()) return s;
  std::sort(us.begin(), us.end());
  s.mean_us = std::accumulate(us.begin(), us.end(), 0.0) / static_cast<double>(us.size());
  s.p50_us = us[us.size() / 2];
  s.p99_us = us[std::min(us.size() - 1, us.size() * 99 / 100)];
  s.max_us = us.back();
  return s;
}

std::string format(const Stats& s) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), "mean %.1f us, p50 %.1f us, p99 %.1f us, max %.1f us", s.mean_us,
                s.p50_us, s.p99_us, s.max_us);
  return buf;
}

class Vcan : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_NE(if_nametoindex("vcan0"), 0u) << "no vcan0: run through toolchain/vcan-run -n 2";
    ASSERT_NE(if_nametoindex("vcan1"), 0u) << "no vcan1: run through toolchain/vcan-run -n 2";
    Restore();
  }
  void TearDown() override { Restore(); }
  // Every test leaves the interfaces as vcan-run made them, whatever it did to them.
  static void Restore() {
    sh("tc qdisc del dev vcan0 root 2>/dev/null; tc qdisc del dev vcan1 root 2>/dev/null");
    sh("ip link show vcan1 >/dev/null 2>&1 || ip link add dev vcan1 type vcan");
    sh("ip link set vcan0 up; ip link set vcan1 up");
  }
};

TEST_F(Vcan, CommandsAreCapturedByCandumpByteForByte) {
  Candump dump("vcan0");
  SocketCanBus bus(options("vcan0"));
  std::array<CanFrame, 4> frames;
  frames[0] = mit_special_frame(1, MitSpecial::kEnterMotorMode);
  // The hand-worked example of PROTOCOLS.md / mit_protocol_test: 8A 3D 60 01 9A 3D 78 2A.
  ASSERT_EQ(
      mit_encode_command(1, {.p_rad = 1.0, .v_radps = -2.0, .kp = 50, .kd = 1.2, .tau_ff_Nm = 3},
                         MitRanges{}, frames[1]),
      MitEncodeStatus::kOk);
  ASSERT_EQ(mit_encode_command(2, MitCommand{}, MitRanges{}, frames[2]), MitEncodeStatus::kOk);
  ASSERT_EQ(
      mit_encode_command(3, {.p_rad = 20, .v_radps = -10, .kp = 600, .kd = -1, .tau_ff_Nm = -200},
                         MitRanges{}, frames[3]),
      MitEncodeStatus::kClamped);
  ASSERT_EQ(bus.send(frames), 4u);
  const std::vector<std::string> lines = dump.stop(4);
  const std::vector<std::string> expected = {
      "vcan0 001#FFFFFFFFFFFFFFFC", "vcan0 001#8A3D60019A3D782A", "vcan0 002#8000800000000800",
      "vcan0 003#FFFF000FFF000000"};
  EXPECT_EQ(lines, expected);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ("vcan0 " + candump_text(frames[i]), expected[i]);
  }
  EXPECT_EQ(bus.counters().tx_frames, 4u);
  EXPECT_EQ(bus.counters().tx_dropped, 0u);
}

TEST_F(Vcan, ReplyInjectedWithCansendIsDecoded) {
  SocketCanBus bus(host_options("vcan0"));
  ASSERT_EQ(sh("cansend vcan0 123#0102"), 0);  // not the host id: filtered out by the kernel
  const std::int64_t t0 = now_ns();
  // The reply worked out by hand in mit_protocol_test: drive 3, p 1.0000381 rad,
  // v -0.0019536 rad/s, τ 18.03956 N·m, 25 °C, no error.
  ASSERT_EQ(sh("cansend vcan0 000#038A3D7FF9004100"), 0);
  std::array<CanFrame, 4> in;
  ASSERT_EQ(receive_for(bus, in, 1, 2000), 1u);
  const std::int64_t t1 = now_ns();
  EXPECT_EQ(receive_for(bus, in, 1, 100), 0u);  // nothing else got through the filter
  EXPECT_EQ(in[0].id, kHostId);
  EXPECT_EQ(in[0].len, 8);
  // Kernel receive stamp converted to CLOCK_MONOTONIC: between the cansend and our reading it.
  EXPECT_GE(in[0].stamp_ns, t0 - 2'000'000);
  EXPECT_LE(in[0].stamp_ns, t1);
  const auto r = mit_decode_reply(in[0], MitRanges{});
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->drive_id, 3);
  EXPECT_NEAR(r->p_rad, 1.0000381, 1e-7);
  EXPECT_NEAR(r->v_radps, -0.0019536, 1e-7);
  EXPECT_NEAR(r->tau_Nm, 18.03956, 1e-5);
  EXPECT_DOUBLE_EQ(mit_temperature_C(r->temperature_raw), 25.0);
  EXPECT_EQ(r->error_code, 0);
  EXPECT_EQ(bus.counters().rx_frames, 1u);
}

// What the robot HAL does with every frame on the reply id: demultiplex on B0, decode, count.
struct ReplyDemux {
  std::set<std::uint8_t> known;
  int decoded = 0, unknown = 0, malformed = 0;
  void feed(const CanFrame& f) {
    const auto id = mit_reply_drive_id(f);
    if (id && !known.contains(*id)) {
      ++unknown;
    } else if (id && mit_decode_reply(f, MitRanges{})) {
      ++decoded;
    } else {
      ++malformed;  // no data byte, or a known drive's frame that does not decode
    }
  }
};

TEST_F(Vcan, MalformedUnknownAndErrorFramesAreCountedAndIgnored) {
  SocketCanBus bus(host_options("vcan0"));
  SocketCanOptions quiet_options = host_options("vcan0");
  quiet_options.error_frames = false;
  SocketCanBus quiet(quiet_options);
  SocketCanOptions fd_options = host_options("vcan0");
  fd_options.fd = true;
  SocketCanBus fd_bus(fd_options);

  ASSERT_EQ(sh("cansend vcan0 000#0280008008"), 0);                  // 5 bytes: malformed
  ASSERT_EQ(sh("cansend vcan0 000#2A80008008004100"), 0);            // drive 0x2A: nobody's
  ASSERT_EQ(sh("cansend vcan0 000#0280008008004100"), 0);            // drive 2: good
  ASSERT_EQ(sh("cansend vcan0 00000000#0280008008004100"), 0);       // extended id 0: filtered
  ASSERT_EQ(sh("cansend vcan0 000#R"), 0);                           // remote: filtered
  ASSERT_EQ(sh("cansend vcan0 000##0028000800800410000000000"), 0);  // CAN FD, 12 bytes

  std::array<CanFrame, 8> in;
  const std::size_t n = receive_for(bus, in, 3, 2000);
  ASSERT_EQ(n, 3u);
  EXPECT_EQ(receive_for(bus, std::span<CanFrame>(in).subspan(n), 1, 100), 0u);
  ReplyDemux demux{.known = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}};
  for (std::size_t i = 0; i < n; ++i) demux.feed(in[i]);
  EXPECT_EQ(demux.decoded, 1);
  EXPECT_EQ(demux.unknown, 1);
  EXPECT_EQ(demux.malformed, 1);

  // The FD socket sees the FD frame (and the classic ones); the codec refuses it.
  std::array<CanFrame, 8> fd_in;
  ASSERT_EQ(receive_for(fd_bus, fd_in, 4, 2000), 4u);
  EXPECT_TRUE(fd_in[3].fd);
  EXPECT_EQ(fd_in[3].len, 12);
  EXPECT_EQ(fd_in[3].data[0], 0x02);
  EXPECT_FALSE(mit_decode_reply(fd_in[3], MitRanges{}).has_value());

  // Error frames, one at a time, with the state they must leave behind. vcan passes frames with
  // CAN_ERR_FLAG to sockets whose CAN_RAW_ERR_FILTER matches, so the real decoding path runs.
  struct Step {
    const char* frame;
    CanBusState state;
  };
  const Step steps[] = {
      {"20000004#0004000000000000", CanBusState::kErrorWarning},  // CRTL: rx warning
      {"20000004#0020000000000000", CanBusState::kErrorPassive},  // CRTL: tx passive
      {"20000020#0000000000000000", CanBusState::kErrorPassive},  // no ACK: state unchanged
      {"20000008#0002000000000000", CanBusState::kErrorPassive},  // protocol: form error
      {"20000040#0000000000000000", CanBusState::kBusOff},        // bus-off
      {"20000004#0004000000000000", CanBusState::kBusOff},        // warnings do not undo bus-off
      {"20000100#0000000000000000", CanBusState::kActive},        // restarted
      {"20000004#0040000000000000", CanBusState::kActive},        // CRTL: back to error-active
  };
  std::uint64_t seen = 0;
  for (const Step& s : steps) {
    ASSERT_EQ(sh(std::string("cansend vcan0 ") + s.frame), 0);
    ++seen;
    ASSERT_TRUE(pump_until(
        bus, [&] { return bus.counters().rx_error_frames == seen; }, 2000))
        << s.frame;
    EXPECT_EQ(bus.state(), s.state) << s.frame << ": " << to_string(bus.state());
  }
  const CanBusCounters& c = bus.counters();
  EXPECT_EQ(c.rx_error_frames, 8u);
  EXPECT_EQ(c.controller_errors, 4u);
  EXPECT_EQ(c.error_passive, 1u);
  EXPECT_EQ(c.ack_errors, 1u);
  EXPECT_EQ(c.protocol_errors, 1u);
  EXPECT_EQ(c.bus_off, 1u);
  EXPECT_EQ(c.restarts, 1u);
  EXPECT_EQ(c.rx_frames, 3u);  // error frames are never returned as data
  EXPECT_EQ(c.rx_errors_other, 0u);

  // Without the error filter the kernel delivers none of them.
  std::array<CanFrame, 8> q;
  receive_for(quiet, q, 3, 500);
  EXPECT_EQ(quiet.counters().rx_error_frames, 0u);
  EXPECT_EQ(quiet.state(), CanBusState::kActive);
}

TEST_F(Vcan, FullQdiscGivesEnobufsCountedAndSendNeverWaits) {
  // vcan never queues by itself: a token bucket at 50 kbit/s with ~1 kB of queue fills after a few
  // dozen frames and then refuses with ENOBUFS.
  ASSERT_EQ(sh("tc qdisc add dev vcan0 root tbf rate 50kbit burst 1000 latency 1ms"), 0);
  SocketCanBus bus(options("vcan0"));
  constexpr int kCalls = 100;
  std::vector<double> us;
  us.reserve(kCalls);
  std::size_t accepted = 0;
  for (int i = 0; i < kCalls; ++i) {
    const auto frames = joint_commands(i);
    const std::int64_t t0 = now_ns();
    const std::size_t n = bus.send(frames);
    us.push_back(static_cast<double>(now_ns() - t0) / 1e3);
    EXPECT_LE(n, kJoints);
    accepted += n;
  }
  const CanBusCounters& c = bus.counters();
  const Stats s = stats_of(us);
  std::cout << "[ENOBUFS] " << kCalls << " send() calls of 12 frames: accepted " << accepted
            << ", dropped " << c.tx_dropped << " (nobufs " << c.tx_dropped_nobufs
            << "); send(): " << format(s) << std::endl;
  RecordProperty("enobufs_send_max_us", static_cast<int>(s.max_us));
  EXPECT_GT(c.tx_dropped_nobufs, 0u);
  EXPECT_EQ(c.tx_frames, accepted);
  EXPECT_EQ(c.tx_frames + c.tx_dropped, kCalls * kJoints);
  EXPECT_EQ(c.tx_dropped, dropped_sum(c));
  EXPECT_EQ(c.tx_dropped_netdown, 0u);
  EXPECT_NE(bus.state(), CanBusState::kDown);
  // A full queue costs one extra system call, not a wait: typical calls stay well below 1 ms,
  // and all of them together far below what waiting for the bucket would take (2.6 ms per frame
  // at 50 kbit/s, > 2.5 s for the ~1000 frames refused). Single calls are not bounded: a loaded
  // host deschedules user-mode Linux for tens of ms at times.
  EXPECT_LT(s.p50_us, 1000.0);
  EXPECT_LT(s.mean_us * kCalls, 1e6);

  // Without the qdisc, frames flow again.
  ASSERT_EQ(sh("tc qdisc del dev vcan0 root"), 0);
  EXPECT_EQ(bus.send(joint_commands(0)), kJoints);
}

TEST_F(Vcan, FullSendBufferGivesEagainCountedAndSendNeverWaits) {
  // A queue that holds everything but drains at 1 kbit/s (128 ms per frame), and the smallest
  // socket send buffer: the socket fills after a few frames. A blocking socket would now wait
  // ~128 ms per frame; ours must return at once with EAGAIN, counted as nobufs.
  ASSERT_EQ(sh("tc qdisc add dev vcan0 root tbf rate 1kbit burst 1000 limit 1000000"), 0);
  SocketCanOptions o = options("vcan0");
  o.sndbuf_bytes = 1;  // the kernel raises it to its minimum (a few kB: a handful of frames)
  SocketCanBus bus(o);
  constexpr int kCalls = 50;
  std::vector<double> us;
  us.reserve(kCalls);
  for (int i = 0; i < kCalls; ++i) {
    const auto frames = joint_commands(i);
    const std::int64_t t0 = now_ns();
    bus.send(frames);
    us.push_back(static_cast<double>(now_ns() - t0) / 1e3);
  }
  const CanBusCounters& c = bus.counters();
  const Stats s = stats_of(us);
  std::cout << "[EAGAIN] " << kCalls << " send() calls of 12 frames: accepted " << c.tx_frames
            << ", dropped " << c.tx_dropped << "; send(): " << format(s) << std::endl;
  EXPECT_GT(c.tx_frames, 0u);
  EXPECT_GT(c.tx_dropped_nobufs, kCalls * kJoints / 2);
  EXPECT_EQ(c.tx_frames + c.tx_dropped, kCalls * kJoints);
  EXPECT_EQ(c.tx_dropped, dropped_sum(c));
  // Blocking would cost ≥ 128 ms in nearly every call (> 5 s in all); non-blocking, well below
  // 1 ms each.
  EXPECT_LT(s.p50_us, 1000.0);
  EXPECT_LT(s.mean_us * kCalls, 1e6);
  // The witness: the same socket, asked directly, says EAGAIN (not ENOBUFS).
  can_frame raw{};
  raw.can_id = 1;
  raw.len = 8;
  errno = 0;
  EXPECT_EQ(::send(bus.fd(), &raw, sizeof(raw), MSG_DONTWAIT), -1);
  EXPECT_EQ(errno, EAGAIN);
}

TEST_F(Vcan, InterfaceDownIsCountedThenTheBusRecovers) {
  SocketCanBus bus(options("vcan0"));
  SocketCanBus peer(options("vcan0"));
  std::array<CanFrame, 32> in;
  ASSERT_EQ(sh("ip link set vcan0 down"), 0);

  EXPECT_EQ(bus.send(joint_commands(0)), 0u);
  EXPECT_EQ(bus.counters().tx_dropped_netdown, kJoints);
  EXPECT_EQ(bus.counters().tx_dropped, kJoints);
  EXPECT_EQ(bus.state(), CanBusState::kDown);
  // The listener learns it from receive(): ENETDOWN once, then the link poll keeps it down.
  EXPECT_EQ(peer.receive(in), 0u);
  EXPECT_EQ(peer.state(), CanBusState::kDown);
  EXPECT_GE(peer.counters().rx_errors_other, 1u);
  EXPECT_EQ(peer.receive(in), 0u);
  EXPECT_EQ(peer.state(), CanBusState::kDown);
  EXPECT_FALSE(bus.poll_link());

  ASSERT_EQ(sh("ip link set vcan0 up"), 0);
  // The first send after the link returns may still report the socket's pending ENETDOWN
  // (one cycle lost); from then on frames flow on the same socket, without a re-open.
  std::size_t sent = 0;
  int attempts = 0;
  while (sent == 0 && attempts++ < 3) sent = bus.send(joint_commands(1));
  EXPECT_EQ(sent, kJoints);
  EXPECT_LE(attempts, 2);
  EXPECT_EQ(bus.state(), CanBusState::kActive);
  EXPECT_EQ(bus.counters().reopens, 0u);
  EXPECT_EQ(receive_for(peer, in, kJoints, 2000), kJoints);
  EXPECT_EQ(peer.state(), CanBusState::kActive);
  EXPECT_EQ(in[0].id, 1u);
  // And the other way round.
  EXPECT_EQ(peer.send(joint_commands(2)), kJoints);
  EXPECT_EQ(receive_for(bus, in, kJoints, 2000), kJoints);
  EXPECT_TRUE(bus.poll_link());
}

TEST_F(Vcan, VanishedInterfaceIsReopenedWhenItReturns) {
  // A USB adapter unplugged and plugged back: the interface is unregistered, the kernel unbinds
  // every socket from it, and a new interface with the same name has a new ifindex.
  SocketCanBus bus(options("vcan1"));
  const int old_ifindex = bus.ifindex();
  ASSERT_EQ(sh("ip link del vcan1"), 0);
  EXPECT_EQ(bus.send(joint_commands(0)), 0u);
  EXPECT_EQ(bus.counters().tx_dropped_netdown, kJoints);
  EXPECT_EQ(bus.state(), CanBusState::kDown);
  std::array<CanFrame, 32> in;
  EXPECT_EQ(bus.receive(in), 0u);
  EXPECT_EQ(bus.state(), CanBusState::kDown);

  ASSERT_EQ(sh("ip link add dev vcan1 type vcan && ip link set vcan1 up"), 0);
  SocketCanBus peer(options("vcan1"));
  EXPECT_EQ(bus.send(joint_commands(1)), kJoints);
  EXPECT_EQ(bus.counters().reopens, 1u);
  EXPECT_NE(bus.ifindex(), old_ifindex);
  EXPECT_EQ(bus.state(), CanBusState::kActive);
  EXPECT_EQ(receive_for(peer, in, kJoints, 2000), kJoints);
  EXPECT_EQ(peer.send(joint_commands(2)), kJoints);
  EXPECT_EQ(receive_for(bus, in, kJoints, 2000), kJoints);
}

TEST_F(Vcan, TwoBusesNeverSeeEachOthersFrames) {
  SocketCanBus a(options("vcan0"));
  SocketCanBus b(options("vcan1"));
  SocketCanBus a_peer(options("vcan0"));
  SocketCanBus b_peer(options("vcan1"));
  std::array<CanFrame, 32> in;
  ASSERT_EQ(a.send(joint_commands(0)), kJoints);
  EXPECT_EQ(receive_for(a_peer, in, kJoints, 2000), kJoints);
  EXPECT_EQ(receive_for(b_peer, in, 1, 200), 0u);
  EXPECT_EQ(receive_for(b, in, 1, 0), 0u);

  std::array<CanFrame, 3> marked;
  for (std::size_t i = 0; i < marked.size(); ++i) {
    marked[i].id = 0x100 + static_cast<std::uint32_t>(i);
    marked[i].len = 1;
    marked[i].data[0] = 0xB1;
  }
  ASSERT_EQ(b.send(marked), 3u);
  ASSERT_EQ(receive_for(b_peer, in, 3, 2000), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(in[i].data[0], 0xB1);
  EXPECT_EQ(receive_for(a_peer, in, 1, 200), 0u);
  EXPECT_EQ(receive_for(a, in, 1, 0), 0u);
  EXPECT_EQ(a.counters().rx_frames, 0u);
}

TEST_F(Vcan, ReceiveQueueOverflowIsCounted) {
  SocketCanOptions small = options("vcan0");
  small.rcvbuf_bytes = 1;  // the kernel's minimum: a handful of frames
  SocketCanBus rx(small);
  SocketCanBus tx(options("vcan0"));
  std::vector<CanFrame> burst(200);
  for (std::size_t i = 0; i < burst.size(); ++i) {
    burst[i].id = 0x200;
    burst[i].len = 2;
    burst[i].data[0] = static_cast<std::uint8_t>(i);
  }
  ASSERT_EQ(tx.send(burst), burst.size());
  std::vector<CanFrame> in(256);
  const std::size_t first = receive_for(rx, in, in.size(), 200);
  // The drop count rides on the next frame queued: send one more to learn the total.
  ASSERT_EQ(tx.send(std::span<const CanFrame>(burst.data(), 1)), 1u);
  ASSERT_EQ(receive_for(rx, in, 1, 2000), 1u);
  const CanBusCounters& c = rx.counters();
  std::cout << "[SO_RXQ_OVFL] burst of 200: received " << first << ", overflow "
            << c.rx_dropped_overflow << std::endl;
  EXPECT_LT(first, burst.size());
  EXPECT_GT(c.rx_dropped_overflow, 0u);
  EXPECT_EQ(first + 1 + c.rx_dropped_overflow, burst.size() + 1);
}

TEST_F(Vcan, FiltersAndInvalidFrames) {
  SocketCanBus host(host_options("vcan0"));
  SocketCanBus all(options("vcan0"));
  CanFrame std0;
  std0.id = 0;
  std0.len = 1;
  CanFrame std1 = std0;
  std1.id = 1;
  CanFrame ext0 = std0;
  ext0.extended = true;
  CanFrame rtr0 = std0;
  rtr0.remote = true;
  CanFrame too_long = std0;
  too_long.len = 9;
  CanFrame bad_id = std0;
  bad_id.id = 0x800;
  CanFrame fd_frame = std0;
  fd_frame.fd = true;  // the socket was opened without CAN FD
  const CanFrame out[] = {std0, too_long, std1, bad_id, ext0, fd_frame, rtr0};
  EXPECT_EQ(all.send(out), 4u);
  EXPECT_EQ(all.counters().tx_dropped_invalid, 3u);
  EXPECT_EQ(all.counters().tx_dropped, 3u);
  std::array<CanFrame, 8> in;
  ASSERT_EQ(receive_for(host, in, 1, 2000), 1u);
  EXPECT_EQ(receive_for(host, std::span<CanFrame>(in).subspan(1), 1, 200), 0u);
  EXPECT_EQ(in[0].id, 0u);
  EXPECT_FALSE(in[0].extended);
  EXPECT_FALSE(in[0].remote);

  SocketCanBus listener(options("vcan0"));
  EXPECT_EQ(host.send(out), 4u);
  ASSERT_EQ(receive_for(listener, in, 4, 2000), 4u);
  EXPECT_EQ(in[2].id, 0u);
  EXPECT_TRUE(in[2].extended);
  EXPECT_TRUE(in[3].remote);
}

TEST_F(Vcan, CanFdFramesWhenEnabled) {
  // vcan's MTU is CANFD_MTU, so FD sockets open on it; classic and FD frames mix in one batch.
  SocketCanOptions o = options("vcan0");
  o.fd = true;
  SocketCanBus tx(o);
  SocketCanBus rx(o);
  SocketCanBus classic_only(options("vcan0"));
  CanFrame fd_frame;
  fd_frame.id = 0x321;
  fd_frame.fd = true;
  fd_frame.len = 12;
  for (std::uint8_t i = 0; i < 12; ++i) fd_frame.data[i] = static_cast<std::uint8_t>(0xA0 + i);
  CanFrame classic;
  classic.id = 0x322;
  classic.len = 2;
  fd_frame.fd_flags = 0x1;  // bit rate switch
  CanFrame bad_fd = fd_frame;
  bad_fd.len = 13;  // no DLC for 13 bytes
  const CanFrame out[] = {fd_frame, classic, bad_fd};
  EXPECT_EQ(tx.send(out), 2u);
  EXPECT_EQ(tx.counters().tx_dropped_invalid, 1u);
  std::array<CanFrame, 4> in;
  ASSERT_EQ(receive_for(rx, in, 2, 2000), 2u);
  EXPECT_TRUE(in[0].fd);
  EXPECT_EQ(in[0].len, 12);
  EXPECT_EQ(in[0].data[11], 0xAB);
  EXPECT_EQ(in[0].fd_flags & 0x3, 0x1);  // BRS as sent (the kernel adds FDF, 0x4, on receipt)
  EXPECT_FALSE(in[1].fd);
  EXPECT_EQ(in[1].fd_flags, 0);
  EXPECT_EQ(in[1].id, 0x322u);
  // A classic-only socket is never handed FD frames by the kernel.
  ASSERT_EQ(receive_for(classic_only, in, 2, 300), 1u);
  EXPECT_EQ(in[0].id, 0x322u);
}

TEST_F(Vcan, BatchesLargerThanTheBufferAreSplit) {
  SocketCanOptions o = options("vcan0");
  o.batch_frames = 16;
  SocketCanBus tx(o);
  SocketCanBus rx(o);
  std::vector<CanFrame> out(200);
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i].id = static_cast<std::uint32_t>(i);
    out[i].len = 8;
    out[i].data[7] = static_cast<std::uint8_t>(i);
  }
  EXPECT_EQ(tx.send(out), out.size());
  std::vector<CanFrame> in(256);
  ASSERT_EQ(receive_for(rx, in, out.size(), 2000), out.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    ASSERT_EQ(in[i].id, i);
    ASSERT_EQ(in[i].data[7], static_cast<std::uint8_t>(i));
  }
}

// One control cycle's traffic for 12 joints: 12 commands out, 12 replies back, batched.
struct CycleResult {
  Stats cycle, send, receive;
  std::size_t replies = 0, missing_cycles = 0, allocations = 0;
};

// The simulated drives: answers each command with a reply carrying the commanded position.
void answer(SocketCanBus& drives, std::span<const CanFrame> commands) {
  std::array<CanFrame, 64> replies;
  std::size_t n = 0;
  for (const CanFrame& f : commands) {
    const auto c = mit_decode_command(f, MitRanges{});
    if (!c || n == replies.size()) continue;
    MitReply r{.drive_id = static_cast<std::uint8_t>(f.id),
               .p_rad = c->p_rad,
               .tau_Nm = c->tau_ff_Nm,
               .has_temperature = true,
               .temperature_raw = 65};
    replies[n++] = mit_encode_reply(kHostId, r, MitRanges{});
  }
  drives.send(std::span<const CanFrame>(replies.data(), n));
}

// `cycles` back-to-back cycles with the drives served from this process: the cost of the batched
// socket calls themselves, without another process's scheduling in the figures.
CycleResult run_cycles(SocketCanBus& host, SocketCanBus& drives, int cycles) {
  std::vector<double> cycle_us, send_us, recv_us;
  cycle_us.reserve(static_cast<std::size_t>(cycles));
  send_us.reserve(static_cast<std::size_t>(cycles));
  recv_us.reserve(static_cast<std::size_t>(cycles) * 16);
  CycleResult res;
  std::array<CanFrame, 64> in;
  std::array<CanFrame, 64> cmd_in;
  std::array<CanFrame, kJoints> commands;
  {
    test::AllocationCount count;
    for (int c = 0; c < cycles; ++c) {
      commands = joint_commands(c);
      const std::int64_t t0 = now_ns();
      const std::size_t sent = host.send(commands);
      const std::int64_t t1 = now_ns();
      send_us.push_back(static_cast<double>(t1 - t0) / 1e3);
      std::size_t got = 0;
      const std::int64_t serve_deadline = now_ns() + 200'000'000;
      while (got < sent && now_ns() < serve_deadline) {
        got += drives.receive(std::span<CanFrame>(cmd_in).subspan(got));
        if (got < sent) {
          pollfd p{drives.fd(), POLLIN, 0};
          poll(&p, 1, 50);
        }
      }
      answer(drives, std::span<const CanFrame>(cmd_in.data(), got));
      std::size_t replies = 0;
      std::uint32_t seen_mask = 0;
      const std::int64_t deadline = now_ns() + 200'000'000;
      while (replies < kJoints && now_ns() < deadline) {
        const std::int64_t r0 = now_ns();
        const std::size_t n = host.receive(std::span<CanFrame>(in).subspan(replies));
        if (recv_us.size() < recv_us.capacity()) {
          recv_us.push_back(static_cast<double>(now_ns() - r0) / 1e3);
        }
        for (std::size_t i = replies; i < replies + n; ++i) {
          const auto r = mit_decode_reply(in[i], MitRanges{});
          if (r && r->drive_id >= 1 && r->drive_id <= kJoints) seen_mask |= 1u << r->drive_id;
        }
        replies += n;
        if (replies < kJoints) {
          pollfd p{host.fd(), POLLIN, 0};
          poll(&p, 1, 50);
        }
      }
      cycle_us.push_back(static_cast<double>(now_ns() - t0) / 1e3);
      res.replies += static_cast<std::size_t>(__builtin_popcount(seen_mask));
      if (seen_mask != 0x1FFEu) ++res.missing_cycles;
    }
    res.allocations = count.count();
  }
  res.cycle = stats_of(cycle_us);
  res.send = stats_of(send_us);
  res.receive = stats_of(recv_us);
  return res;
}

void report(const char* name, int cycles, const CycleResult& r) {
  std::cout << "[throughput " << name << "] " << cycles << " cycles x " << kJoints
            << " joints: round trip " << format(r.cycle) << std::endl
            << "    host send() of 12 (one sendmmsg): " << format(r.send) << std::endl
            << "    host receive() per call (one recvmmsg): " << format(r.receive) << std::endl
            << "    replies " << r.replies << "/" << cycles * kJoints << ", cycles missing a reply "
            << r.missing_cycles << ", allocations " << r.allocations << std::endl;
  const std::string prefix = std::string(name) + "_";
  ::testing::Test::RecordProperty(prefix + "cycle_mean_us", static_cast<int>(r.cycle.mean_us));
  ::testing::Test::RecordProperty(prefix + "cycle_p99_us", static_cast<int>(r.cycle.p99_us));
  ::testing::Test::RecordProperty(prefix + "cycle_max_us", static_cast<int>(r.cycle.max_us));
  ::testing::Test::RecordProperty(prefix + "send_mean_us", static_cast<int>(r.send.mean_us));
  ::testing::Test::RecordProperty(prefix + "receive_mean_us", static_cast<int>(r.receive.mean_us));
}

TEST_F(Vcan, ThroughputTwelveJointsSameProcess) {
  SocketCanBus host(host_options("vcan0"));
  SocketCanBus drives(drives_options("vcan0"));
  constexpr int kCycles = 2000;
  // Every figure below includes one clock_gettime, a system call inside user-mode Linux.
  const std::int64_t c0 = now_ns();
  for (int i = 0; i < 100; ++i) now_ns();
  const double clock_us = static_cast<double>(now_ns() - c0) / 101e3;
  std::cout << "[throughput same_process] clock_gettime costs " << clock_us << " us here"
            << std::endl;
  RecordProperty("clock_gettime_us", static_cast<int>(clock_us));
  const CycleResult r = run_cycles(host, drives, kCycles);
  report("same_process", kCycles, r);
  EXPECT_EQ(r.replies, kCycles * kJoints);
  EXPECT_EQ(r.missing_cycles, 0u);
  EXPECT_EQ(r.allocations, 0u);
  EXPECT_EQ(host.counters().tx_dropped, 0u);
}

TEST_F(Vcan, ThroughputTwelveJointsDrivesInAnotherProcessAt500Hz) {
  // Like the firmware in HIL: wake at an absolute 2 ms deadline, drain the replies to the previous
  // cycle's commands without waiting, send this cycle's 12 commands. The simulated drives are
  // another process on the same bus; on waking they give the sender a moment to finish its batch
  // (one CPU: a process woken per frame would preempt the sender after every frame) and then
  // answer the whole cycle with one sendmmsg.
  SocketCanBus host(host_options("vcan0"));
  auto drives = std::make_unique<SocketCanBus>(drives_options("vcan0"));  // bound before we send
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::array<CanFrame, 64> in;
    while (true) {
      pollfd p{drives->fd(), POLLIN, 0};
      poll(&p, 1, 1000);
      usleep(200);
      const std::size_t n = drives->receive(in);
      answer(*drives, std::span<const CanFrame>(in.data(), n));
    }
  }
  drives.reset();

  constexpr int kCycles = 2000;
  constexpr std::int64_t kPeriodNs = 2'000'000;
  std::vector<double> io_us, late_us;
  io_us.reserve(kCycles);
  late_us.reserve(kCycles + 1);
  std::array<CanFrame, 64> in;
  std::size_t replies = 0, stale_cycles = 0, missed_periods = 0, allocations = 0;
  std::int64_t next_ns = now_ns();
  {
    test::AllocationCount count;
    for (int c = 0; c <= kCycles; ++c) {
      next_ns += kPeriodNs;
      const timespec wake{.tv_sec = static_cast<time_t>(next_ns / 1'000'000'000),
                          .tv_nsec = static_cast<long>(next_ns % 1'000'000'000)};
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, nullptr);
      const std::int64_t t0 = now_ns();
      late_us.push_back(static_cast<double>(t0 - next_ns) / 1e3);
      if (t0 > next_ns + kPeriodNs) {
        // Overran a whole period (the host is loaded): re-anchor instead of firing the missed
        // cycles back to back, as the firmware's loop does; a burst would only measure the
        // simulated drives' queue.
        ++missed_periods;
        next_ns = t0;
      }
      const std::size_t n = host.receive(in);  // replies to the previous cycle, never waiting
      if (c > 0 && n < kJoints) ++stale_cycles;
      replies += n;
      if (c == kCycles) break;  // the last wake only collects
      host.send(joint_commands(c));
      io_us.push_back(static_cast<double>(now_ns() - t0) / 1e3);
    }
    allocations = count.count();
  }
  // Late replies (stale cycles) still arrive: collect the stragglers before counting.
  while (replies < kCycles * kJoints) {
    const std::size_t n = receive_for(host, in, in.size(), 3000);
    if (n == 0) break;
    replies += n;
  }
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);

  const Stats io = stats_of(io_us);
  const Stats late = stats_of(late_us);
  std::cout << "[throughput two_processes_500Hz] " << kCycles << " cycles x " << kJoints
            << " joints: receive()+send() per cycle " << format(io) << std::endl
            << "    wake-up lateness " << format(late) << std::endl
            << "    replies " << replies << "/" << kCycles * kJoints
            << ", cycles whose 12 replies were not all in by the next wake-up " << stale_cycles
            << ", missed periods " << missed_periods << ", allocations " << allocations
            << std::endl;
  RecordProperty("two_processes_io_mean_us", static_cast<int>(io.mean_us));
  RecordProperty("two_processes_io_p99_us", static_cast<int>(io.p99_us));
  RecordProperty("two_processes_io_max_us", static_cast<int>(io.max_us));
  RecordProperty("two_processes_stale_cycles", static_cast<int>(stale_cycles));
  RecordProperty("two_processes_missed_periods", static_cast<int>(missed_periods));
  EXPECT_EQ(replies, kCycles * kJoints);
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(host.counters().tx_dropped, 0u);
  EXPECT_EQ(host.counters().rx_dropped_overflow, 0u);
}

}  // namespace
}  // namespace stride::hal
