#include "stride/hal/in_process_can.hpp"

#include <algorithm>

namespace stride::hal {

InProcessCanBus::InProcessCanBus(InProcessCanWire& wire, std::string name, std::size_t capacity)
    : wire_(wire), name_(std::move(name)), ring_(capacity) {}

CanBusState InProcessCanBus::state() const {
  return wire_.down() ? CanBusState::kDown : wire_.controller_state_;
}

std::size_t InProcessCanBus::send(std::span<const CanFrame> frames) {
  std::size_t accepted = 0;
  for (const CanFrame& f : frames) {
    if (!can_frame_valid(f)) {
      ++counters_.tx_dropped_invalid;
      ++counters_.tx_dropped;
    } else if (wire_.down()) {
      ++counters_.tx_dropped_netdown;
      ++counters_.tx_dropped;
    } else {
      wire_.broadcast(*this, f);
      ++counters_.tx_frames;
      ++accepted;
    }
  }
  return accepted;
}

std::size_t InProcessCanBus::receive(std::span<CanFrame> out) {
  // Frames queued before the wire went down stay readable, as they do in a socket's queue.
  const std::size_t n = std::min(out.size(), count_);
  for (std::size_t i = 0; i < n; ++i) {
    out[i] = ring_[head_];
    head_ = head_ + 1 == ring_.size() ? 0 : head_ + 1;
  }
  count_ -= n;
  counters_.rx_frames += n;
  return n;
}

void InProcessCanBus::deliver(const CanFrame& frame) {
  if (count_ == ring_.size()) {
    ++counters_.rx_dropped_overflow;
    return;
  }
  std::size_t tail = head_ + count_;
  if (tail >= ring_.size()) tail -= ring_.size();
  ring_[tail] = frame;
  ++count_;
}

InProcessCanWire::InProcessCanWire(std::string name, std::size_t queue_capacity)
    : name_(std::move(name)), capacity_(queue_capacity) {}

InProcessCanBus& InProcessCanWire::open_endpoint(std::string endpoint_name) {
  // The constructor is private to keep endpoints owned by their wire, so no make_unique here.
  endpoints_.push_back(std::unique_ptr<InProcessCanBus>(
      new InProcessCanBus(*this, std::move(endpoint_name), capacity_)));
  return *endpoints_.back();
}

void InProcessCanWire::broadcast(const InProcessCanBus& from, const CanFrame& frame) {
  for (const auto& e : endpoints_) {
    if (e.get() != &from) e->deliver(frame);
  }
}

}  // namespace stride::hal
