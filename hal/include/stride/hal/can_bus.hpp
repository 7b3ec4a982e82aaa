// The one interface every CAN bus implementation offers: real SocketCAN, or an in-process wire for
// unit tests and lockstep simulation. Non-blocking in both directions; nothing here ever waits.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "stride/hal/can_frame.hpp"

namespace stride::hal {

// Controller state as reported by CAN error frames (or the interface being down).
enum class CanBusState : std::uint8_t { kActive, kErrorWarning, kErrorPassive, kBusOff, kDown };

const char* to_string(CanBusState s);

// True when a frame can go on the wire: classic frames carry at most 8 bytes (FD: a valid FD
// length, 0-8, 12, 16, 20, 24, 32, 48 or 64, and no remote request); standard ids fit 11 bits,
// extended ids 29 bits. Every CanBus refuses other frames and counts them as tx_dropped_invalid.
bool can_frame_valid(const CanFrame& frame);

struct CanBusCounters {
  std::uint64_t tx_frames = 0;           // accepted by the kernel / wire
  std::uint64_t tx_dropped = 0;          // every frame not sent, whatever the reason
  std::uint64_t tx_dropped_nobufs = 0;   // ENOBUFS: tx queue full
  std::uint64_t tx_dropped_netdown = 0;  // ENETDOWN / ENXIO: interface down
  std::uint64_t tx_dropped_invalid = 0;  // refused before sending (bad length, non-finite value...)
  std::uint64_t tx_errors_other = 0;     // any other send error
  std::uint64_t rx_frames = 0;           // data frames delivered to the caller
  std::uint64_t rx_dropped_overflow = 0;  // socket receive queue overflow (SO_RXQ_OVFL)
  std::uint64_t rx_error_frames = 0;      // error frames seen
  std::uint64_t rx_errors_other = 0;      // receive errors other than EAGAIN
  std::uint64_t bus_off = 0;              // bus-off events
  std::uint64_t error_passive = 0;        // error-passive events
  std::uint64_t ack_errors = 0;           // no ACK on transmission (nobody listening)
  std::uint64_t controller_errors = 0;    // controller problems (overflow, warnings)
  // Added with the SocketCAN implementation (appended so existing aggregate uses stay valid).
  std::uint64_t protocol_errors = 0;  // CAN_ERR_PROT: bit, form, stuff errors...
  std::uint64_t tx_timeouts = 0;      // CAN_ERR_TX_TIMEOUT: the driver gave up on a frame
  std::uint64_t restarts = 0;         // CAN_ERR_RESTARTED: controller restarted after bus-off
  std::uint64_t reopens = 0;          // socket re-opened after its interface vanished
};

class CanBus {
 public:
  virtual ~CanBus() = default;

  // Queues frames for transmission without blocking and returns how many were accepted. Frames
  // that could not be sent are dropped and counted (never retried, never waited for).
  virtual std::size_t send(std::span<const CanFrame> frames) = 0;

  // Copies up to out.size() received data frames into `out` without blocking and returns how many.
  // Error frames are consumed here too: they update counters() and state(), and are not returned.
  virtual std::size_t receive(std::span<CanFrame> out) = 0;

  virtual const CanBusCounters& counters() const = 0;
  virtual CanBusState state() const = 0;
  virtual std::string_view name() const = 0;
};

}  // namespace stride::hal
