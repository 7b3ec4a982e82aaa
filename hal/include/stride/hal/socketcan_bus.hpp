// A CanBus over a Linux SocketCAN raw socket (PF_CAN, SOCK_RAW, CAN_RAW), one socket per bus.
// Behaviour and the reasons for it: hal/PROTOCOLS.md, "SocketCAN bus". In short:
//  - non-blocking: send() and receive() never wait; batched with sendmmsg/recvmmsg because each
//    socket call is expensive (tens of µs inside user-mode Linux);
//  - no allocation after construction: every buffer is sized from SocketCanOptions::batch_frames;
//  - a frame the kernel will not take (ENOBUFS, EAGAIN, ENETDOWN, ENXIO...) is dropped and
//    counted, together with the rest of that send() call: never a retry, never a wait;
//  - error frames (CAN_RAW_ERR_FILTER) update counters() and state() and are not returned;
//  - SO_RXQ_OVFL keeps counters().rx_dropped_overflow up to date;
//  - stamp_ns is the kernel's receive time (SO_TIMESTAMPNS, CLOCK_REALTIME) converted to
//    CLOCK_MONOTONIC with an offset re-read every 256 receive() calls: after a wall-clock step,
//    stamps are off by the step for at most that long;
//  - if the interface disappears (USB adapter unplugged, vcan deleted) the socket is re-opened on
//    the same name, at most once per reopen_interval_ns.
// Not thread-safe: one thread (the real-time loop) owns a bus.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "stride/hal/can_bus.hpp"

namespace stride::hal {

// One receive filter. A data frame is delivered when (frame id & mask) == (id & mask), or when it
// does not match if `invert`. Standard filters never match extended frames and vice versa; remote
// frames never match.
struct SocketCanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0x7FF;  // bits that must match: 0x7FF (0x1FFFFFFF extended) = this id only
  bool extended = false;
  bool invert = false;
};

struct SocketCanOptions {
  // CAN_ERR_* classes subscribed to by default: the ones that change what the firmware should do
  // (bus-off, error-passive and warnings, no ACK, protocol errors, driver tx timeouts, restarts).
  // CAN_ERR_BUSERROR is left out on purpose: it can flood at one frame per bit error.
  static constexpr std::uint32_t kDefaultErrorMask = 0x0000'0001u     // CAN_ERR_TX_TIMEOUT
                                                     | 0x0000'0004u   // CAN_ERR_CRTL
                                                     | 0x0000'0008u   // CAN_ERR_PROT
                                                     | 0x0000'0020u   // CAN_ERR_ACK
                                                     | 0x0000'0040u   // CAN_ERR_BUSOFF
                                                     | 0x0000'0100u;  // CAN_ERR_RESTARTED

  std::string interface = "can0";
  std::vector<SocketCanFilter> filters;  // empty: every data frame
  bool error_frames = true;
  std::uint32_t error_mask = kDefaultErrorMask;
  // Enables CAN_RAW_FD_FRAMES so FD frames can be sent and received. Off: classic frames only
  // (FD frames offered to send() are refused as invalid).
  bool fd = false;
  // CAN_RAW_LOOPBACK. Must stay on for vcan: other sockets on the host (the simulator, candump)
  // only see our frames through it.
  bool loopback = true;
  // SO_SNDBUF / SO_RCVBUF in bytes (the kernel doubles the value and applies its minimum);
  // 0 keeps the kernel default (about 200 kB, i.e. a few hundred frames).
  int sndbuf_bytes = 0;
  int rcvbuf_bytes = 0;
  // Frames per sendmmsg/recvmmsg call; sizes the preallocated buffers. send()/receive() with more
  // frames than this simply make several calls.
  std::size_t batch_frames = 64;
  // Least time between two attempts to re-open the socket, or to poll the link while down.
  std::int64_t reopen_interval_ns = 100'000'000;
};

// Thrown by the constructor. what(): "SocketCanBus: <interface>: <step>: <strerror>", e.g.
// "SocketCanBus: vcan7: SIOCGIFINDEX: No such device" or
// "SocketCanBus: can0: socket(PF_CAN): Address family not supported by protocol" (no CAN in the
// kernel).
class SocketCanError : public std::system_error {
 public:
  SocketCanError(int err, const std::string& interface, const std::string& step);
  const std::string& interface() const { return interface_; }

 private:
  std::string interface_;
};

class SocketCanBus final : public CanBus {
 public:
  // Opens and binds the socket; throws SocketCanError on any failure.
  explicit SocketCanBus(SocketCanOptions options);
  // The same without exceptions: nullptr and `error` set to the message above on failure.
  static std::unique_ptr<SocketCanBus> try_open(SocketCanOptions options, std::string* error);

  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  std::size_t send(std::span<const CanFrame> frames) override;
  std::size_t receive(std::span<CanFrame> out) override;
  const CanBusCounters& counters() const override { return counters_; }
  CanBusState state() const override { return state_; }
  std::string_view name() const override { return options_.interface; }

  // The socket, for poll()/epoll() by callers that want to sleep until a frame arrives (tests,
  // tools). It changes after a re-open.
  int fd() const { return fd_; }
  int ifindex() const { return ifindex_; }
  const SocketCanOptions& options() const { return options_; }

  // Asks the kernel whether the interface is up (one ioctl) and updates state() from kDown to
  // kActive when it is back; re-opens the socket if the interface was re-created. Not needed in
  // the loop (receive() does it while down, rate-limited), handy outside it.
  bool poll_link();

 private:
  struct Buffers;

  void count_send_failure(int err, std::size_t frames);
  void handle_error_frame(std::uint32_t can_id, const std::uint8_t* data);
  void maybe_recover(bool force);
  bool reopen();

  SocketCanOptions options_;
  int fd_ = -1;
  int ifindex_ = 0;
  CanBusState state_ = CanBusState::kActive;
  CanBusCounters counters_{};
  bool need_reopen_ = false;
  std::int64_t last_recovery_attempt_ns_ = 0;
  std::uint64_t overflow_base_ = 0;    // drops counted by sockets closed by re-opens
  std::uint32_t overflow_socket_ = 0;  // SO_RXQ_OVFL of the current socket
  // CLOCK_REALTIME -> CLOCK_MONOTONIC for kernel receive stamps, refreshed every so many calls.
  static constexpr std::uint32_t kClockOffsetRefreshCalls = 256;
  std::int64_t real_to_mono_ns_ = 0;
  std::uint32_t clock_offset_age_ = kClockOffsetRefreshCalls;
  std::unique_ptr<Buffers> buf_;
};

}  // namespace stride::hal
