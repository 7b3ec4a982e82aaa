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

struct CanBusCounters {
  std::uint64_t tx_frames = 0;           // accepted by the kernel / wire
  std::uint64_t tx_dropped = 0;          // every frame not sent, whatever the reason
  std::uint64_t tx_dropped_nobufs = 0;   // ENOBUFS: tx queue full
  std::uint64_t tx_dropped_netdown = 0;  // ENETDOWN / ENXIO: interface down
  std::uint64_t tx_dropped_invalid = 0;  // refused before sending (bad length, non-finite value...)
  std::uint64_t tx_errors_other = 0;     // any other send error
  std::uint64_t rx_frames = 0;           // data frames delivered to the caller
  std::uint64_t rx_dropped_overflow = 0; // socket receive queue overflow (SO_RXQ_OVFL)
  std::uint64_t rx_error_frames = 0;     // error frames seen
  std::uint64_t rx_errors_other = 0;     // receive errors other than EAGAIN
  std::uint64_t bus_off = 0;             // bus-off events
  std::uint64_t error_passive = 0;       // error-passive events
  std::uint64_t ack_errors = 0;          // no ACK on transmission (nobody listening)
  std::uint64_t controller_errors = 0;   // controller problems (overflow, warnings)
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
