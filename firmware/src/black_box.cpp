#include "stride/firmware/black_box.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "stride/firmware/supervisor.hpp"

namespace stride::firmware {

BlackBox::BlackBox(double seconds, std::int64_t period_ns) {
  if (!(seconds > 0.0) || period_ns <= 0) throw std::invalid_argument("BlackBox: bad duration");
  window_ = static_cast<std::size_t>(std::ceil(seconds * 1e9 / static_cast<double>(period_ns)));
  // A quarter more: a snapshot copies the window while the cycle keeps writing; the margin is what
  // the writer may overwrite before the copy reaches it.
  slots_ = std::vector<Slot>(window_ + window_ / 4 + 16);
  // Touch every page now (with mlockall they stay resident): the cycle must not page-fault.
  for (Slot& s : slots_) std::memset(static_cast<void*>(&s.rec), 0, sizeof s.rec);
}

void BlackBox::record(std::int64_t t_ns, std::uint8_t supervisor_state, std::uint8_t issue,
                      const CycleSample& timing, const hal::RobotState& st,
                      const hal::RobotCommand& cmd) noexcept {
  const std::uint64_t cycle = head_.load(std::memory_order_relaxed);
  Slot& s = slots_[cycle % slots_.size()];
  s.seq.store(2 * cycle + 1, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_release);

  BlackBoxRecord& r = s.rec;
  r.t_ns = t_ns;
  r.cycle = cycle;
  r.supervisor_state = supervisor_state;
  r.issue = issue;
  r.deadline_missed = timing.deadline_missed ? 1 : 0;
  r.compute_ns = static_cast<std::int32_t>(std::min<std::int64_t>(timing.compute_ns, INT32_MAX));
  r.wake_latency_ns =
      static_cast<std::int32_t>(std::clamp<std::int64_t>(timing.wake_latency_ns, -1, INT32_MAX));
  const std::size_t n = std::min(st.num_joints, hal::kMaxJoints);
  r.num_joints = static_cast<std::uint8_t>(n);
  for (std::size_t j = 0; j < n; ++j) {
    const hal::JointState& js = st.joints[j];
    r.q_rad[j] = static_cast<float>(js.q_rad);
    r.dq_radps[j] = static_cast<float>(js.dq_radps);
    r.tau_Nm[j] = static_cast<float>(js.tau_Nm);
    r.missed_reads[j] = static_cast<std::uint8_t>(std::min<std::uint32_t>(js.missed_reads, 255));
    const hal::JointCommand& jc = j < cmd.num_joints ? cmd.joints[j] : hal::JointCommand{};
    r.request[j] = static_cast<std::uint8_t>(jc.request);
    r.q_cmd_rad[j] = static_cast<float>(jc.q_rad);
    r.dq_cmd_radps[j] = static_cast<float>(jc.dq_radps);
    r.kp_cmd[j] = static_cast<float>(jc.kp_Nm_per_rad);
    r.kd_cmd[j] = static_cast<float>(jc.kd_Nm_s_per_rad);
    r.tau_ff_cmd_Nm[j] = static_cast<float>(jc.tau_ff_Nm);
  }
  for (int k = 0; k < 4; ++k) r.imu_q_wxyz[k] = static_cast<float>(st.imu.world_q_imu_wxyz[k]);
  for (int k = 0; k < 3; ++k) {
    r.gyro_radps[k] = static_cast<float>(st.imu.gyro_radps[k]);
    r.accel_mps2[k] = static_cast<float>(st.imu.accel_mps2[k]);
  }
  r.num_ft = static_cast<std::uint8_t>(std::min(st.num_ft, hal::kMaxFtSensors));
  for (std::size_t i = 0; i < r.num_ft; ++i) r.ft_fz_N[i] = static_cast<float>(st.ft[i].force_N[2]);
  r.num_buses = static_cast<std::uint8_t>(std::min(st.num_buses, hal::kMaxBuses));
  for (std::size_t b = 0; b < r.num_buses; ++b) {
    r.bus_state[b] = static_cast<std::uint8_t>(st.buses[b].state);
  }

  std::atomic_thread_fence(std::memory_order_release);
  s.seq.store(2 * cycle + 2, std::memory_order_release);
  head_.store(cycle + 1, std::memory_order_release);
}

std::vector<BlackBoxRecord> BlackBox::snapshot() const {
  const std::uint64_t head = head_.load(std::memory_order_acquire);
  const std::uint64_t first = head > window_ ? head - window_ : 0;
  std::vector<BlackBoxRecord> out;
  out.reserve(static_cast<std::size_t>(head - first));
  for (std::uint64_t c = first; c < head; ++c) {
    const Slot& s = slots_[c % slots_.size()];
    const std::uint64_t before = s.seq.load(std::memory_order_acquire);
    if (before != 2 * c + 2) continue;  // being written, or already overwritten by a newer cycle
    BlackBoxRecord copy;
    std::memcpy(static_cast<void*>(&copy), static_cast<const void*>(&s.rec), sizeof copy);
    std::atomic_thread_fence(std::memory_order_acquire);
    if (s.seq.load(std::memory_order_relaxed) != before) continue;
    out.push_back(copy);
  }
  return out;
}

bool BlackBox::write_csv(const std::string& path, const std::vector<BlackBoxRecord>& records,
                         const RobotConfig& config, std::string* error) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) {
    if (error) *error = path + ": " + std::strerror(errno);
    return false;
  }
  const std::size_t n = std::min(config.joints.size(), hal::kMaxJoints);
  std::fprintf(f, "t_s,cycle,state,fault,deadline_missed,compute_us,wake_latency_us");
  static const char* kJointCols[] = {"q_rad",        "dq_radps",    "tau_Nm", "q_cmd_rad",
                                     "dq_cmd_radps", "kp_cmd",      "kd_cmd", "tau_ff_cmd_Nm",
                                     "request",      "missed_reads"};
  for (std::size_t j = 0; j < n; ++j) {
    for (const char* col : kJointCols)
      std::fprintf(f, ",%s_%s", config.joints[j].name.c_str(), col);
  }
  std::fprintf(f,
               ",imu_qw,imu_qx,imu_qy,imu_qz,gyro_x_radps,gyro_y_radps,gyro_z_radps,"
               "accel_x_mps2,accel_y_mps2,accel_z_mps2");
  for (const FtSensorConfig& ft : config.ft_sensors) std::fprintf(f, ",%s_fz_N", ft.name.c_str());
  for (const BusConfig& b : config.buses) std::fprintf(f, ",bus_%s_state", b.name.c_str());
  std::fprintf(f, "\n");
  for (const BlackBoxRecord& r : records) {
    std::fprintf(f, "%.6f,%llu,%s,%s,%u,%.1f,%.1f", 1e-9 * static_cast<double>(r.t_ns),
                 static_cast<unsigned long long>(r.cycle),
                 to_string(static_cast<SupervisorState>(r.supervisor_state)),
                 to_string(static_cast<Issue>(r.issue)), r.deadline_missed, 1e-3 * r.compute_ns,
                 1e-3 * r.wake_latency_ns);
    for (std::size_t j = 0; j < n; ++j) {
      std::fprintf(f, ",%.5f,%.4f,%.3f,%.5f,%.4f,%.2f,%.3f,%.3f,%u,%u", r.q_rad[j], r.dq_radps[j],
                   r.tau_Nm[j], r.q_cmd_rad[j], r.dq_cmd_radps[j], r.kp_cmd[j], r.kd_cmd[j],
                   r.tau_ff_cmd_Nm[j], r.request[j], r.missed_reads[j]);
    }
    std::fprintf(f, ",%.5f,%.5f,%.5f,%.5f,%.4f,%.4f,%.4f,%.3f,%.3f,%.3f", r.imu_q_wxyz[0],
                 r.imu_q_wxyz[1], r.imu_q_wxyz[2], r.imu_q_wxyz[3], r.gyro_radps[0],
                 r.gyro_radps[1], r.gyro_radps[2], r.accel_mps2[0], r.accel_mps2[1],
                 r.accel_mps2[2]);
    for (std::size_t i = 0; i < config.ft_sensors.size() && i < hal::kMaxFtSensors; ++i) {
      std::fprintf(f, ",%.2f", r.ft_fz_N[i]);
    }
    for (std::size_t b = 0; b < config.buses.size() && b < hal::kMaxBuses; ++b) {
      std::fprintf(f, ",%s", hal::to_string(static_cast<hal::CanBusState>(r.bus_state[b])));
    }
    std::fprintf(f, "\n");
  }
  const bool ok = std::fclose(f) == 0;
  if (!ok && error) *error = path + ": write failed";
  return ok;
}

}  // namespace stride::firmware
