// An in-process CAN wire for unit tests and lockstep simulation. Like a real bus, every frame one
// endpoint sends is seen by every other endpoint (not by the sender). Each endpoint has a bounded,
// preallocated receive queue; overflow drops the frame and counts it, as a socket would.
// Single-threaded by design: lockstep simulation runs firmware and simulator in one thread.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "stride/hal/can_bus.hpp"

namespace stride::hal {

class InProcessCanWire;

class InProcessCanBus final : public CanBus {
 public:
  std::size_t send(std::span<const CanFrame> frames) override;
  std::size_t receive(std::span<CanFrame> out) override;
  const CanBusCounters& counters() const override { return counters_; }
  CanBusState state() const override;
  std::string_view name() const override { return name_; }

  std::size_t pending() const { return count_; }

 private:
  friend class InProcessCanWire;
  InProcessCanBus(InProcessCanWire& wire, std::string name, std::size_t capacity);
  void deliver(const CanFrame& frame);

  InProcessCanWire& wire_;
  std::string name_;
  std::vector<CanFrame> ring_;
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  CanBusCounters counters_{};
};

class InProcessCanWire {
 public:
  explicit InProcessCanWire(std::string name, std::size_t queue_capacity = 1024);
  InProcessCanWire(const InProcessCanWire&) = delete;
  InProcessCanWire& operator=(const InProcessCanWire&) = delete;

  // Endpoints live as long as the wire. Open them all before traffic starts.
  InProcessCanBus& open_endpoint(std::string endpoint_name);

  // A downed wire refuses every send (counted as tx_dropped_netdown), like ENETDOWN.
  void set_down(bool down) { down_ = down; }
  bool down() const { return down_; }
  // What the CAN controller reports while the interface is up (a real one learns it from error
  // frames): error-active, warning, error-passive or bus-off. Frames still flow; the firmware's
  // supervisor decides what the state means.
  void set_controller_state(CanBusState s) { controller_state_ = s; }
  const std::string& name() const { return name_; }

 private:
  friend class InProcessCanBus;
  void broadcast(const InProcessCanBus& from, const CanFrame& frame);

  std::string name_;
  std::size_t capacity_;
  bool down_ = false;
  CanBusState controller_state_ = CanBusState::kActive;
  std::vector<std::unique_ptr<InProcessCanBus>> endpoints_;
};

}  // namespace stride::hal
