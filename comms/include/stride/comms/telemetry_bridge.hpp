// Telemetry from the real-time thread to Fast DDS.
//
//   real-time thread                      publisher thread (normal priority)
//   push(snapshot) / claim()+commit()     pops snapshots, decimates per topic, converts to
//       |  wait-free, drop on full        stride_msgs, DataWriter::write() (which allocates and
//       v                                 may stall: here only)
//   SpscRing<TelemetrySnapshot> (preallocated, dds.ring_capacity)
//
// Topics written (rt/stride/...): robot_info (once, latched), joint_states, imu, estimator,
// controller, cycle_timing, supervisor (each every dds.rates_hz-derived Nth cycle), footsteps
// (when the queue changes), step_corrections and faults (every event), comms_status (wall clock,
// dds.rates_hz.comms_status: the ring's pushes, drops and high water, each topic's writes).
// Every message carries the snapshot's stamp (the cycle's time) and cycle index.
//
// Lifetime: construct (creates the writers: allocates), start(), push() every cycle from the
// real-time thread, stop() (drains what is in the ring, joins). The participant outlives it.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stride/comms/telemetry_snapshot.hpp"
#include "stride/control/footstep.hpp"
#include "stride/firmware/config.hpp"
#include "stride/firmware/dds_config.hpp"

namespace stride::comms {

class Participant;

struct TelemetryBridgeOptions {
  std::string robot = "robot";
  double loop_rate_hz = 500.0;
  std::vector<std::string> joint_names;  // in snapshot order
  double foot_length_m = 0.22;
  double foot_width_m = 0.11;
  // Text of a fault for the faults topic (e.g. firmware::describe()); called on the publisher
  // thread. Empty: the name.
  std::function<std::string(const FaultSnapshot&)> describe_fault;
  // Tests only: runs on the publisher thread before every DataWriter::write() (to make the
  // publisher as slow as a stalled transport).
  std::function<void()> before_write;
  // How long the publisher sleeps when the ring is empty; 0: one period of the fastest periodic
  // topic, between one control period and 20 ms (events). Every wake-up is a system call (100 us
  // and more inside user-mode Linux, where the simulator and the real-time loop share one CPU),
  // and telemetry needs no better than its own period of latency.
  std::chrono::microseconds idle_sleep{0};
  // stop(): how long to wait, for all topics together, for reliable readers (a recorder) to
  // acknowledge what was written before the writers go away with it.
  std::chrono::milliseconds ack_timeout{2000};
};

// Robot name, loop rate, joint names and foot size from the robot config.
TelemetryBridgeOptions bridge_options(const firmware::RobotConfig& config);

struct TopicStats {
  std::string topic;
  double rate_hz = 0.0;
  std::uint64_t published = 0;
  std::uint64_t write_failures = 0;
  std::uint32_t subscribers = 0;  // readers matched now
};

struct BridgeStats {
  std::uint64_t pushed = 0;      // snapshots the real-time side put into the ring
  std::uint64_t dropped = 0;     // refused because the ring was full (pushed + dropped: offered)
  std::uint64_t processed = 0;   // taken off the ring by the publisher
  std::uint64_t high_water = 0;  // most snapshots waiting at once
  std::size_t capacity = 0;
  std::int64_t latency_mean_ns = 0;  // push -> write() returned, over processed snapshots
  std::int64_t latency_max_ns = 0;
  std::vector<TopicStats> topics;
};

class TelemetryBridge {
 public:
  TelemetryBridge(Participant& participant, const firmware::DdsConfig& config,
                  TelemetryBridgeOptions options);
  ~TelemetryBridge();
  TelemetryBridge(const TelemetryBridge&) = delete;
  TelemetryBridge& operator=(const TelemetryBridge&) = delete;

  // ---- real-time thread (one producer): wait-free, allocation free, never blocks.
  // Copies the snapshot into the ring; false when the ring is full (the snapshot is dropped and
  // counted, and the drop is published in comms_status).
  bool push(const TelemetrySnapshot& snapshot) noexcept;
  // In place: a slot to fill, or nullptr (dropped, counted) when full; then commit().
  TelemetrySnapshot* claim() noexcept;
  void commit() noexcept;

  // ---- any other thread.
  void start();
  // Publishes what is still in the ring, then stops the publisher thread. Idempotent.
  void stop();
  // True once everything pushed so far has been written (tests).
  bool wait_idle(std::chrono::milliseconds timeout);
  // Everything pushed so far written and acknowledged by every reliable reader (a recorder), or
  // false at the timeout. A lockstep producer that runs faster than real time paces itself on it
  // so that it never gets a writer's history ahead of a slow reader (keep-last writers replace
  // their oldest sample when full; the real-time loop never waits for a reader).
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout);
  // Snapshots in the ring not yet published (any thread; a lockstep producer that runs faster
  // than real time may pace itself on it).
  std::size_t backlog() const noexcept;
  // Until every telemetry topic has at least `n` subscribers (a recorder), or the timeout.
  bool wait_for_subscribers(std::uint32_t n, std::chrono::milliseconds timeout) const;
  BridgeStats stats() const;
  // Where the soles are while the robot stands (from the estimator telemetry), for checking the
  // first steps of a footstep plan; empty while walking or before the first estimate.
  std::optional<control::StanceFeet> standing_feet() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stride::comms
