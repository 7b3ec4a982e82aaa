// The `dds:` section of robot.yaml: how the robot speaks Fast DDS (comms/): domain, transports,
// per-topic telemetry rates, the hand-off ring, and how old a command may be. Optional: absent,
// the defaults below hold, and they speak to nobody else (shared memory and 127.0.0.1 only).
// The schema, key by key, is written in the shipped firmware/robots/stride_biped/robot.yaml.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "stride/firmware/yaml_reader.hpp"

namespace stride::firmware {

// One periodic telemetry topic's rate: published every `decimation` cycles (1: every cycle, the
// full rate for recording; more for dashboards), never when disabled (rate_hz 0 in the YAML).
struct TopicRate {
  double rate_hz = 0.0;
  std::uint32_t decimation = 1;
  bool enabled() const { return decimation > 0; }
};

struct DdsCommandSettings {
  double max_age_s = 0.5;               // a command stamped longer ago is stale
  double max_future_s = 0.05;           // ... or further in the future (clock mismatch)
  double localization_max_age_s = 1.0;  // estimates describe the past: their latency is allowed
};

struct DdsConfig {
  bool enabled = true;          // false: no Fast DDS at all (no telemetry, no DDS commands)
  std::uint32_t domain_id = 0;  // 0..232 (the RTPS port mapping's limit)
  // IPv4 addresses of the interfaces UDP may use. Only loopback by default: a fresh install talks
  // to processes on this machine and nobody else; add the robot's LAN address to be seen.
  std::vector<std::string> interfaces{"127.0.0.1"};
  bool shared_memory = true;  // same-machine data over shared memory
  // UDP sockets' send and receive buffers, bytes; 0: the kernel's defaults (net.core.rmem_default,
  // about 208 KiB). A reader that is off the CPU for a moment overflows a small receive buffer:
  // the kernel drops the datagrams, and a reliable reader waits a heartbeat for each repair. The
  // kernel caps a request at net.core.rmem_max / wmem_max (the participant warns).
  std::uint32_t socket_buffer_bytes = 0;
  // How often a reliable writer with unacknowledged samples asks its readers what they miss (and
  // so how soon a lost sample is repaired); every heartbeat costs each reader a reply.
  double heartbeat_period_s = 0.1;
  std::size_t ring_capacity = 1024;  // snapshots: 2 s at 500 Hz before the ring drops
  double history_s = 2.0;            // writer history depth, in seconds at the topic's rate
  TopicRate joint_states{}, imu{}, estimator{}, controller{}, cycle_timing{};
  TopicRate supervisor{50.0, 10};
  double comms_status_hz = 1.0;  // wall clock; 0 = off
  DdsCommandSettings commands{};
};

// The defaults for a loop at `loop_rate_hz` (every periodic topic at full rate but the
// supervisor's 50 Hz).
DdsConfig default_dds_config(double loop_rate_hz);

// Parses the section (absent: the defaults). Rates must divide the loop rate (a topic is sent
// every Nth cycle). Throws ConfigError naming the key.
DdsConfig parse_dds_config(const std::optional<YamlReader>& r, double loop_rate_hz);

}  // namespace stride::firmware
