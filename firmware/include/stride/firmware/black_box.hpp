// The flight recorder: the last seconds of cycle data (measurements, setpoints, supervisor state,
// timing) in a preallocated ring that the real-time thread writes once per cycle, and that another
// thread copies out and writes as CSV, on every fault and at exit.
//
// Concurrency: one writer (the cycle) and any number of snapshot readers. Each record carries a
// sequence word in the manner of a seqlock: odd while being written, 2 x (cycle + 1) once
// complete. A reader copies a record and keeps it only if the word was even and unchanged around
// the copy, so a record the writer overwrote meanwhile is dropped, never torn. The writer never
// waits; the ring holds a margin beyond the requested duration so that a snapshot taken while the
// writer runs on loses nothing of the window it wanted.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "stride/firmware/config.hpp"
#include "stride/firmware/cycle_timing.hpp"
#include "stride/hal/robot_hal.hpp"

namespace stride::firmware {

struct BlackBoxRecord {
  std::int64_t t_ns = 0;
  std::uint64_t cycle = 0;
  std::uint8_t supervisor_state = 0;  // SupervisorState
  std::uint8_t issue = 0;             // Issue of the latched fault (0 = none)
  std::uint8_t deadline_missed = 0;
  std::uint8_t num_joints = 0;
  std::int32_t compute_ns = 0;
  std::int32_t wake_latency_ns = 0;
  // Per joint (float: plenty for a log, half the memory of double).
  std::array<float, hal::kMaxJoints> q_rad{}, dq_radps{}, tau_Nm{};
  std::array<float, hal::kMaxJoints> q_cmd_rad{}, dq_cmd_radps{}, kp_cmd{}, kd_cmd{},
      tau_ff_cmd_Nm{};
  std::array<std::uint8_t, hal::kMaxJoints> request{};       // hal::DriveRequest
  std::array<std::uint8_t, hal::kMaxJoints> missed_reads{};  // saturated at 255
  std::array<float, 4> imu_q_wxyz{};
  std::array<float, 3> gyro_radps{}, accel_mps2{};
  std::array<float, hal::kMaxFtSensors> ft_fz_N{};
  std::uint8_t num_ft = 0;
  std::uint8_t num_buses = 0;
  std::array<std::uint8_t, hal::kMaxBuses> bus_state{};
};

class BlackBox {
 public:
  // Room for `seconds` of cycles at `period_ns`, plus a margin for snapshots taken while writing.
  BlackBox(double seconds, std::int64_t period_ns);

  // Real-time thread: one call per cycle. No allocation, no lock.
  void record(std::int64_t t_ns, std::uint8_t supervisor_state, std::uint8_t issue,
              const CycleSample& timing, const hal::RobotState& state,
              const hal::RobotCommand& command) noexcept;

  // Any other thread: the newest `window` records (or fewer) that could be copied consistently,
  // oldest first. Allocates (not for the real-time thread).
  std::vector<BlackBoxRecord> snapshot() const;

  std::uint64_t cycles() const { return head_.load(std::memory_order_acquire); }
  std::size_t window() const { return window_; }
  std::size_t capacity() const { return slots_.size(); }

  // CSV with a header row; names from the config. Returns false (and `error`) when the file
  // cannot be written. Column meaning: black_box.cpp, csv_header().
  static bool write_csv(const std::string& path, const std::vector<BlackBoxRecord>& records,
                        const RobotConfig& config, std::string* error);

 private:
  struct Slot {
    std::atomic<std::uint64_t> seq{0};
    BlackBoxRecord rec{};
  };
  std::vector<Slot> slots_;
  std::size_t window_ = 0;
  std::atomic<std::uint64_t> head_{0};  // records written
};

}  // namespace stride::firmware
