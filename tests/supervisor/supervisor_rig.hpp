// A bench for the supervisor without physics: the shipped robot config, the real CanRobotHal and
// CycleCore (simulated time), in-process wires with scripted MIT drives (tests/firmware's
// FakeDriveBus) and an IMU and F/T sensors that send a sample every cycle, and an injection port
// per bus for the garbage a test wants on the wire. Every cycle: sensors send, the core runs
// (read -> supervisor -> write), the drives answer (read by the next cycle).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "fake_drives.hpp"
#include "stride/firmware/command_buffer.hpp"
#include "stride/firmware/config.hpp"
#include "stride/firmware/cycle_core.hpp"
#include "stride/firmware/inner_controller.hpp"
#include "stride/firmware/supervisor.hpp"
#include "stride/hal/can_robot_hal.hpp"
#include "stride/hal/in_process_can.hpp"
#include "stride/hal/sensor_protocol.hpp"

namespace stride::test {

inline firmware::RobotConfig shipped_robot() {
  return firmware::load_robot_config(std::string(STRIDE_ROBOTS_DIR) + "/stride_biped/robot.yaml");
}

// A controller that records what it is asked and does what the test says.
class ScriptedInner final : public firmware::Controller,
                            public firmware::CommandSink,
                            public firmware::SupervisedController {
 public:
  ScriptedInner() { received.reserve(1024); }  // so that the allocation test counts only ours
  void step(std::int64_t, const hal::RobotState& st, hal::RobotCommand& cmd) override {
    ++steps;
    for (std::size_t j = 0; j < cmd.num_joints; ++j) {
      hal::JointCommand& c = cmd.joints[j];
      c = {};
      if (gap_joint == static_cast<int>(j)) continue;  // leaves kNone
      c.request = hal::DriveRequest::kCommand;
      c.q_rad = st.joints[j].q_rad;
      c.kp_Nm_per_rad = 100.0;
      c.kd_Nm_s_per_rad = 2.0;
      if (nan_joint == static_cast<int>(j)) c.tau_ff_Nm = std::numeric_limits<double>::quiet_NaN();
    }
  }
  bool submit(std::int64_t, const firmware::Command& c, const char** reason) override {
    received.push_back(firmware::kind_of(c));
    if (refuse) {
      if (reason) *reason = "scripted refusal";
      return false;
    }
    return true;
  }
  bool fallen() const override { return fall; }
  bool estimate_finite() const override { return estimate_ok; }
  void engage(std::int64_t, const hal::RobotState&) override { ++engaged; }
  // support_Nm[j] for every joint while `support` is set; otherwise none (damping alone).
  bool weight_support(const hal::RobotState&, SensorTrust trust,
                      std::span<double> tau_Nm) override {
    ++support_calls;
    last_trust = trust;
    if (!support) return false;
    for (std::size_t j = 0; j < tau_Nm.size(); ++j) tau_Nm[j] = support_Nm[j];
    return true;
  }

  std::uint64_t steps = 0;
  int engaged = 0;
  bool fall = false, estimate_ok = true, refuse = false;
  int gap_joint = -1, nan_joint = -1;
  bool support = false;
  std::array<double, hal::kMaxJoints> support_Nm{};
  std::uint64_t support_calls = 0;
  SensorTrust last_trust;
  std::vector<firmware::CommandKind> received;
};

struct SupervisorRig {
  explicit SupervisorRig(bool scripted_inner = false)
      : SupervisorRig(shipped_robot(), scripted_inner) {}
  SupervisorRig(firmware::RobotConfig config, bool scripted_inner)
      : robot(std::move(config)), can(firmware::to_can_robot_config(robot)) {
    for (std::size_t b = 0; b < can.buses.size(); ++b) {
      wires.push_back(std::make_unique<hal::InProcessCanWire>(can.buses[b].name, 4096));
      host.push_back(&wires.back()->open_endpoint("host"));
      drives.push_back(std::make_unique<FakeDriveBus>(wires.back()->open_endpoint("drives"),
                                                      can.buses[b].host_id));
      drives.back()->set_logging(false);
      port.push_back(&wires.back()->open_endpoint("sensors+injection"));
    }
    for (const hal::CanJointConfig& j : can.joints) {
      drives[j.bus]->add(static_cast<std::uint8_t>(j.drive_id), j.ranges);
    }
    std::vector<hal::CanBus*> buses(host.begin(), host.end());
    hal = std::make_unique<hal::CanRobotHal>(can, buses);
    if (scripted_inner) {
      inner.name = "scripted";
      inner.controller = std::make_unique<ScriptedInner>();
      scripted = static_cast<ScriptedInner*>(inner.controller.get());
      inner.sink = scripted;
      inner.hooks = scripted;
    } else {
      inner = firmware::make_inner_controller("posture_hold", robot);
    }
    supervisor = std::make_unique<firmware::Supervisor>(robot, *inner.controller, inner.sink,
                                                        inner.hooks, commands);
    firmware::CycleCoreOptions o;
    o.period_ns = robot.period_ns();
    o.time_source = firmware::TimeSource::kSimulated;
    core = std::make_unique<firmware::CycleCore>(*hal, *supervisor, o);
    // Hanging straight-legged, as in the gantry: every joint at 0 except the knees, a little bent.
    for (std::size_t j = 0; j < can.joints.size(); ++j)
      set_q(j, robot.joints[j].name.find("knee") != std::string::npos ? 0.05 : 0.0);
  }

  FakeDrive& drive(std::size_t j) {
    return drives[can.joints[j].bus]->drive(static_cast<std::uint8_t>(can.joints[j].drive_id));
  }
  void set_q(std::size_t j, double q_rad) {
    drive(j).p_rad = hal::drive_position_from_joint(can.joints[j], q_rad);
  }
  std::size_t joint(const std::string& name) const { return *robot.joint_index(name); }

  void send_sensors() {
    if (!sensors_on) return;
    if (can.has_imu && imu_on) {
      std::array<hal::CanFrame, hal::kImuFrameCount> f;
      hal::imu_encode(can.imu.base_id, seq, imu, f);
      port[can.imu.bus]->send(f);
    }
    for (std::size_t i = 0; i < can.ft_sensors.size(); ++i) {
      const hal::CanFtConfig& ft = can.ft_sensors[i];
      if (!ft_on || static_cast<int>(i) == ft_silent) continue;
      std::array<hal::CanFrame, hal::kFtFrameCount> f;
      hal::FtSample s;
      s.force_N = {0.0, 0.0, 150.0};
      hal::ft_encode(ft.base_id, seq, s, f);
      port[ft.bus]->send(f);
    }
    ++seq;
  }

  // One control cycle; returns the core's report.
  firmware::CycleReport cycle() {
    send_sensors();
    const firmware::CycleReport r = core->run_once(t_ns);
    for (auto& d : drives) d->serve();
    t_ns += robot.period_ns();
    return r;
  }
  void cycles(int n) {
    for (int i = 0; i < n; ++i) cycle();
  }
  // Until the supervisor reaches `s` (or `max` cycles); true when it did.
  bool until(firmware::SupervisorState s, int max = 5000) {
    for (int i = 0; i < max; ++i) {
      if (supervisor->state() == s) return true;
      cycle();
    }
    return supervisor->state() == s;
  }
  bool submit(const firmware::Command& c) {
    const char* reason = nullptr;
    return commands.submit(t_ns, c, &reason);
  }
  // Arms and waits for `active`.
  bool arm() {
    submit(firmware::ArmCommand{});
    return until(firmware::SupervisorState::kActive);
  }
  const hal::RobotCommand& command() const { return core->command(); }
  const hal::RobotState& state() const { return core->state(); }
  double t_s() const { return 1e-9 * static_cast<double>(t_ns); }

  firmware::RobotConfig robot;
  hal::CanRobotConfig can;
  std::vector<std::unique_ptr<hal::InProcessCanWire>> wires;
  std::vector<hal::InProcessCanBus*> host;
  std::vector<std::unique_ptr<FakeDriveBus>> drives;
  std::vector<hal::InProcessCanBus*> port;
  std::unique_ptr<hal::CanRobotHal> hal;
  firmware::CommandBuffer commands;
  firmware::InnerController inner;
  ScriptedInner* scripted = nullptr;
  std::unique_ptr<firmware::Supervisor> supervisor;
  std::unique_ptr<firmware::CycleCore> core;
  // Level and at rest: the specific force is gravity's reaction, straight up.
  hal::ImuSample imu{{1.0, 0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, {0.0, 0.0, 9.80665}, false};
  bool sensors_on = true;
  bool imu_on = true;
  bool ft_on = true;
  int ft_silent = -1;  // that F/T sensor alone sends nothing
  std::uint8_t seq = 0;
  std::int64_t t_ns = 1'000'000'000;
};

}  // namespace stride::test
