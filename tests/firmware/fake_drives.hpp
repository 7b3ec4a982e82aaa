// Test doubles for the drive side of a CAN wire: MIT drives that answer every frame addressed to
// them with their (scripted) state, as real drives do, and a CanBus decorator that counts send()
// calls. Deliberately simpler than sim_hal's simulated drives: no physics, the test sets the
// drive-side position directly.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "stride/hal/can_bus.hpp"
#include "stride/hal/can_robot_hal.hpp"
#include "stride/hal/in_process_can.hpp"
#include "stride/hal/mit_protocol.hpp"

namespace stride::test {

struct FakeDrive {
  std::uint8_t id = 1;
  hal::MitRanges ranges{};
  // Drive-side state reported in replies.
  double p_rad = 0.0, v_radps = 0.0, tau_Nm = 0.0;
  std::uint8_t temperature_raw = 70;  // 30 °C
  std::uint8_t error_code = 0;
  std::uint8_t reply_len = 8;  // 6, 7, 8; anything else sends a malformed frame of that length
  bool respond = true;
  // What it last received.
  std::size_t frames_received = 0;
  std::optional<hal::MitCommand> last_command;
  hal::MitSpecial last_special = hal::MitSpecial::kNone;
};

class FakeDriveBus {
 public:
  FakeDriveBus(hal::InProcessCanBus& endpoint, std::uint32_t host_id)
      : endpoint_(endpoint), host_id_(host_id) {
    rx_.resize(256);
    log_.reserve(4096);
  }

  FakeDrive& add(std::uint8_t id, const hal::MitRanges& ranges = {}) {
    FakeDrive& d = drives_[id];
    d.id = id;
    d.ranges = ranges;
    return d;
  }
  FakeDrive& drive(std::uint8_t id) { return drives_.at(id); }

  // Drains the wire and answers each frame addressed to one of the drives. Returns replies sent.
  std::size_t serve() {
    std::size_t replies = 0;
    for (;;) {
      const std::size_t n = endpoint_.receive(rx_);
      for (std::size_t k = 0; k < n; ++k) {
        const hal::CanFrame& f = rx_[k];
        if (logging_ && log_.size() < log_.capacity()) log_.push_back(f);
        auto it = drives_.find(static_cast<std::uint8_t>(f.id));
        if (f.extended || f.id > 0xFF || it == drives_.end()) continue;
        FakeDrive& d = it->second;
        ++d.frames_received;
        d.last_special = hal::mit_classify_special(f);
        if (d.last_special == hal::MitSpecial::kNone)
          d.last_command = hal::mit_decode_command(f, d.ranges);
        if (!d.respond) continue;
        const hal::CanFrame reply = make_reply(d);
        endpoint_.send({&reply, 1});
        ++replies;
      }
      if (n < rx_.size()) break;
    }
    return replies;
  }

  // A reply as drive `d` would send it now (also used to inject frames without a command).
  hal::CanFrame make_reply(const FakeDrive& d) const {
    hal::MitReply r;
    r.drive_id = d.id;
    r.p_rad = d.p_rad;
    r.v_radps = d.v_radps;
    r.tau_Nm = d.tau_Nm;
    r.has_temperature = d.reply_len >= 7;
    r.temperature_raw = d.temperature_raw;
    r.has_error = d.reply_len >= 8;
    r.error_code = d.error_code;
    hal::CanFrame f = hal::mit_encode_reply(host_id_, r, d.ranges);
    if (d.reply_len < 6 || d.reply_len > 8) f.len = d.reply_len;  // deliberately malformed
    return f;
  }

  void send_raw(const hal::CanFrame& f) { endpoint_.send({&f, 1}); }

  void set_logging(bool on) { logging_ = on; }
  const std::vector<hal::CanFrame>& log() const { return log_; }
  void clear_log() { log_.clear(); }

 private:
  hal::InProcessCanBus& endpoint_;
  std::uint32_t host_id_;
  std::map<std::uint8_t, FakeDrive> drives_;
  std::vector<hal::CanFrame> rx_;
  std::vector<hal::CanFrame> log_;
  bool logging_ = true;
};

// Counts send() calls so that a test can check "one batched send per bus per cycle".
class CountingBus final : public hal::CanBus {
 public:
  explicit CountingBus(hal::CanBus& inner) : inner_(inner) {}
  std::size_t send(std::span<const hal::CanFrame> frames) override {
    ++send_calls;
    last_batch = frames.size();
    return inner_.send(frames);
  }
  std::size_t receive(std::span<hal::CanFrame> out) override { return inner_.receive(out); }
  const hal::CanBusCounters& counters() const override { return inner_.counters(); }
  hal::CanBusState state() const override { return inner_.state(); }
  std::string_view name() const override { return inner_.name(); }

  std::size_t send_calls = 0;
  std::size_t last_batch = 0;

 private:
  hal::CanBus& inner_;
};

// A whole robot's worth of wires and fake drives for a CanRobotConfig: one wire per bus with a
// host endpoint (for the HAL) and a drive endpoint, every drive answering with the joint-side
// position set by set_joint_position() (converted with the HAL's own helpers).
class FakeRobot {
 public:
  explicit FakeRobot(const hal::CanRobotConfig& config) : config_(config) {
    for (std::size_t b = 0; b < config.buses.size(); ++b) {
      wires_.push_back(std::make_unique<hal::InProcessCanWire>(config.buses[b].name));
      host_.push_back(&wires_.back()->open_endpoint("host"));
      counting_.push_back(std::make_unique<CountingBus>(*host_.back()));
      drive_side_.push_back(std::make_unique<FakeDriveBus>(wires_.back()->open_endpoint("drives"),
                                                           config.buses[b].host_id));
    }
    for (const hal::CanJointConfig& j : config.joints) {
      drive_side_[j.bus]->add(static_cast<std::uint8_t>(j.drive_id), j.ranges);
    }
  }

  // The buses to hand to CanRobotHal (counting send() calls).
  std::vector<hal::CanBus*> buses() {
    std::vector<hal::CanBus*> out;
    for (auto& c : counting_) out.push_back(c.get());
    return out;
  }
  CountingBus& counting(std::size_t bus) { return *counting_[bus]; }
  FakeDriveBus& drives(std::size_t bus) { return *drive_side_[bus]; }
  FakeDrive& drive_of(std::size_t joint) {
    const hal::CanJointConfig& j = config_.joints[joint];
    return drive_side_[j.bus]->drive(static_cast<std::uint8_t>(j.drive_id));
  }
  void set_joint_position(std::size_t joint, double q_rad) {
    drive_of(joint).p_rad = hal::drive_position_from_joint(config_.joints[joint], q_rad);
  }
  std::size_t serve() {
    std::size_t n = 0;
    for (auto& d : drive_side_) n += d->serve();
    return n;
  }
  void set_logging(bool on) {
    for (auto& d : drive_side_) d->set_logging(on);
  }

 private:
  hal::CanRobotConfig config_;
  std::vector<std::unique_ptr<hal::InProcessCanWire>> wires_;
  std::vector<hal::InProcessCanBus*> host_;
  std::vector<std::unique_ptr<CountingBus>> counting_;
  std::vector<std::unique_ptr<FakeDriveBus>> drive_side_;
};

}  // namespace stride::test
