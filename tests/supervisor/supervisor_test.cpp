// The supervisor's state machine and each of its faults, on scripted drives (no physics): what the
// drives are sent in every state, what refuses an arm command (naming the joint, bus or sensor),
// what faults and how fast, the command watchdog, and the shutdown sequence.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "alloc_counter.hpp"
#include "stride/control/minimum_jerk.hpp"
#include "stride/hal/mit_protocol.hpp"
#include "supervisor_rig.hpp"

namespace stride::firmware {
namespace {

using hal::DriveRequest;
using test::SupervisorRig;

void expect_all(const hal::RobotCommand& cmd, DriveRequest r, std::size_t n) {
  for (std::size_t j = 0; j < n; ++j) EXPECT_EQ(cmd.joints[j].request, r) << "joint " << j;
}

void expect_damping(const SupervisorRig& rig) {
  for (std::size_t j = 0; j < rig.robot.joints.size(); ++j) {
    const hal::JointCommand& c = rig.command().joints[j];
    EXPECT_EQ(c.request, DriveRequest::kCommand) << rig.robot.joints[j].name;
    EXPECT_EQ(c.kp_Nm_per_rad, 0.0) << rig.robot.joints[j].name;
    EXPECT_DOUBLE_EQ(c.kd_Nm_s_per_rad, rig.robot.supervisor.damping_kd_Nm_s_per_rad[j]);
    EXPECT_EQ(c.tau_ff_Nm, 0.0);
  }
}

const Finding& last_fault(const SupervisorRig& rig) {
  return rig.supervisor->fault_history().back();
}

// Arms with a scripted inner controller that offers tau_Nm of weight support on every joint.
void arm_with_support(SupervisorRig& rig, double tau_Nm = 5.0) {
  rig.scripted->support_Nm.fill(tau_Nm);
  rig.scripted->support = true;
  ASSERT_TRUE(rig.arm());
}

// Arms with support, then `joint`'s drive falls silent: the fault that loses it. Its index.
std::size_t arm_then_silence(SupervisorRig& rig, const char* joint) {
  arm_with_support(rig);
  const std::size_t j = rig.joint(joint);
  rig.drive(j).respond = false;
  rig.cycles(10);
  EXPECT_EQ(last_fault(rig).issue, Issue::kJointSilent);
  return j;
}

// The support fails for one cycle and could be computed again after it: damping alone from then
// on, the support not even asked.
void expect_a_lapse_not_taken_up_again(SupervisorRig& rig) {
  rig.scripted->support = false;
  rig.cycle();
  rig.scripted->support = true;
  const std::uint64_t calls = rig.scripted->support_calls;
  rig.cycles(10);
  expect_damping(rig);
  EXPECT_EQ(rig.scripted->support_calls, calls);
}

TEST(Supervisor, StartsDisarmedAndSendsNothing) {
  SupervisorRig rig;
  rig.cycles(100);
  EXPECT_EQ(rig.supervisor->state(), SupervisorState::kDisarmed);
  expect_all(rig.command(), DriveRequest::kNone, rig.robot.joints.size());
  for (std::size_t j = 0; j < rig.robot.joints.size(); ++j) {
    EXPECT_EQ(rig.drive(j).frames_received, 0u) << rig.robot.joints[j].name;
  }
  // ... but reads: the sensors are live.
  EXPECT_TRUE(rig.state().imu.valid);
  EXPECT_TRUE(rig.state().ft[0].valid);
}

TEST(Supervisor, ArmingProbesEnablesDriveByDriveRampsThenHandsOver) {
  SupervisorRig rig;
  rig.cycles(10);
  ASSERT_TRUE(rig.submit(ArmCommand{}));
  rig.cycle();
  EXPECT_EQ(rig.supervisor->state(), SupervisorState::kProbing);
  // Probing: damping setpoints (a drive out of motor mode ignores them and answers).
  expect_damping(rig);
  ASSERT_TRUE(rig.until(SupervisorState::kEnabling, 10));
  // Enabling: exactly one "enter motor mode" per cycle, in joint order; the others are damped.
  const std::size_t n = rig.robot.joints.size();
  for (std::size_t k = 0; k < n; ++k) {
    rig.cycle();
    for (std::size_t j = 0; j < n; ++j) {
      EXPECT_EQ(rig.command().joints[j].request,
                j == k ? DriveRequest::kEnterMotorMode : DriveRequest::kCommand)
          << "cycle " << k << " joint " << j;
    }
    EXPECT_EQ(rig.drive(k).last_special, hal::MitSpecial::kEnterMotorMode);
  }
  rig.cycle();
  EXPECT_EQ(rig.supervisor->state(), SupervisorState::kRamping);
  // The ramp starts where the joints are (no jump) and ends at the posture.
  const std::size_t knee = rig.joint("l_knee");
  EXPECT_NEAR(rig.command().joints[knee].q_rad, 0.05, 1e-3);
  EXPECT_DOUBLE_EQ(rig.command().joints[knee].kp_Nm_per_rad,
                   rig.robot.joints[knee].gains.kp_Nm_per_rad);
  ASSERT_TRUE(rig.until(SupervisorState::kActive));
  EXPECT_NEAR(rig.command().joints[knee].q_rad, rig.robot.posture_hold.q_rad[knee], 1e-9);
  const double ramp_s = rig.robot.supervisor.ramp_time_s;
  const auto& h = rig.supervisor->state_history();
  ASSERT_GE(h.size(), 4u);
  EXPECT_NEAR(1e-9 * static_cast<double>(h.back().t_ns - h[h.size() - 2].t_ns), ramp_s, 0.01);
  EXPECT_EQ(rig.supervisor->counters().arms_completed, 1u);
}

TEST(Supervisor, WithAGantryTheArmEndsByReleasingItAndOnlyThen) {
  RobotConfig config = test::shipped_robot();
  config.gantry = GantryConfig{0, 0x060};
  SupervisorRig rig(config, false);
  rig.cycles(10);
  ASSERT_TRUE(rig.submit(ArmCommand{}));
  int released_before_active = 0;
  for (int i = 0; i < 5000 && rig.supervisor->state() != SupervisorState::kActive; ++i) {
    rig.cycle();
    if (rig.command().gantry != hal::GantryRequest::kNone) ++released_before_active;
  }
  ASSERT_EQ(rig.supervisor->state(), SupervisorState::kActive);
  EXPECT_EQ(released_before_active, 0);  // never while the legs are limp or ramping
  int released = 0;
  for (int i = 0; i < 50; ++i) {
    rig.cycle();
    if (rig.command().gantry == hal::GantryRequest::kRelease) {
      ++released;
      EXPECT_EQ(i, released - 1) << "the release frames come on consecutive cycles";
    }
  }
  EXPECT_EQ(released, Supervisor::kGantryReleaseCycles);
  EXPECT_EQ(rig.supervisor->counters().gantry_releases, 1u);
  EXPECT_GE(rig.supervisor->counters().gantry_release_ns, 0);
}

TEST(Supervisor, WithoutAGantryNothingIsSentToOne) {
  SupervisorRig rig;
  ASSERT_FALSE(rig.robot.gantry.has_value());
  ASSERT_TRUE(rig.submit(ArmCommand{}));
  ASSERT_TRUE(rig.until(SupervisorState::kActive));
  for (int i = 0; i < 20; ++i) {
    rig.cycle();
    EXPECT_EQ(rig.command().gantry, hal::GantryRequest::kNone);
  }
  EXPECT_EQ(rig.supervisor->counters().gantry_releases, 0u);
}

TEST(Supervisor, NeverArmsByItself) {
  SupervisorRig rig;
  rig.cycles(2000);
  EXPECT_EQ(rig.supervisor->state(), SupervisorState::kDisarmed);
}

TEST(Supervisor, ArmingRefusesAJointOutsideItsLimitsNamingIt) {
  SupervisorRig rig;
  rig.set_q(rig.joint("r_knee"), -0.15);  // a knee cannot bend backwards: a calibration error
  rig.cycles(5);
  rig.submit(ArmCommand{});
  rig.cycles(20);
  EXPECT_EQ(rig.supervisor->state(), SupervisorState::kDisarmed);
  ASSERT_EQ(rig.supervisor->arm_refusals().size(), 1u);
  const Finding& f = rig.supervisor->arm_refusals().front();
  EXPECT_EQ(f.issue, Issue::kOutOfLimits);
  EXPECT_EQ(describe(f, rig.robot).rfind("r_knee: measured -0.150 rad", 0), 0u)
      << describe(f, rig.robot);
  for (std::size_t j = 0; j < rig.robot.joints.size(); ++j) {
    EXPECT_EQ(rig.drive(j).last_special, hal::MitSpecial::kNone) << "motor mode entered";
  }
}

TEST(Supervisor, ArmingRefusesImplausibleRepliesAsACalibrationProblem) {
  SupervisorRig rig;
  // Far outside the calibrated range (a wrong zero offset): the HAL rejects every reply.
  rig.set_q(rig.joint("l_ankle_roll"), 2.0);
  rig.submit(ArmCommand{});
  rig.cycles(200);
  ASSERT_EQ(rig.supervisor->arm_refusals().size(), 1u);
  const Finding& f = rig.supervisor->arm_refusals().front();
  EXPECT_EQ(f.issue, Issue::kImplausibleReplies);
  EXPECT_EQ(rig.robot.joints[static_cast<std::size_t>(f.joint)].name, "l_ankle_roll");
  EXPECT_NE(describe(f, rig.robot).find("zero_offset_rad"), std::string::npos);
}

TEST(Supervisor, ArmingRefusesASilentDrive) {
  SupervisorRig rig;
  rig.drive(rig.joint("l_hip_roll")).respond = false;
  rig.submit(ArmCommand{});
  rig.cycles(200);
  EXPECT_EQ(rig.supervisor->state(), SupervisorState::kDisarmed);
  ASSERT_EQ(rig.supervisor->arm_refusals().size(), 1u);
  const Finding& f = rig.supervisor->arm_refusals().front();
  EXPECT_EQ(f.issue, Issue::kNoReply);
  EXPECT_EQ(describe(f, rig.robot), "l_hip_roll: no reply within 200 ms");
}

TEST(Supervisor, ArmingRefusesADownBusAndStaleSensors) {
  {
    SupervisorRig rig;
    rig.wires[2]->set_down(true);
    rig.submit(ArmCommand{});
    rig.cycles(200);
    ASSERT_EQ(rig.supervisor->arm_refusals().size(), 1u);
    EXPECT_EQ(rig.supervisor->arm_refusals().front().issue, Issue::kBusError);
    EXPECT_EQ(describe(rig.supervisor->arm_refusals().front(), rig.robot),
              "bus right_hip (can2): down");
  }
  {
    SupervisorRig rig;
    rig.ft_on = false;
    rig.submit(ArmCommand{});
    rig.cycles(200);
    ASSERT_EQ(rig.supervisor->arm_refusals().size(), 1u);
    EXPECT_EQ(rig.supervisor->arm_refusals().front().issue, Issue::kFtStale);
  }
  {
    SupervisorRig rig;
    rig.drive(rig.joint("r_ankle_pitch")).error_code = 0x80;
    rig.submit(ArmCommand{});
    rig.cycles(50);
    ASSERT_EQ(rig.supervisor->arm_refusals().size(), 1u);
    EXPECT_EQ(rig.supervisor->arm_refusals().front().issue, Issue::kDriveError);
  }
}

TEST(Supervisor, SilentDriveFaultsAfterTheThresholdAndEverythingIsDamped) {
  SupervisorRig rig;
  ASSERT_TRUE(rig.arm());
  rig.cycles(50);
  const std::size_t j = rig.joint("l_knee");
  rig.drive(j).respond = false;
  const std::uint32_t max = rig.robot.thresholds.joint_missed_reads_max;
  int cycles = 0;
  while (rig.supervisor->state() == SupervisorState::kActive && cycles < 100) {
    rig.cycle();
    ++cycles;
  }
  // The first read without its reply is the cycle after it fell silent; the fault comes on the
  // read that makes it more than `max`.
  EXPECT_EQ(cycles, static_cast<int>(max) + 2);
  EXPECT_EQ(rig.supervisor->state(), SupervisorState::kFault);
  EXPECT_EQ(last_fault(rig).issue, Issue::kJointSilent);
  EXPECT_EQ(describe(last_fault(rig), rig.robot), "l_knee: no reply for 6 cycles (limit 5)");
  expect_damping(rig);
  // Stays damping (latched), and still reads and reports.
  rig.drive(j).respond = true;
  rig.cycles(200);
  EXPECT_EQ(rig.supervisor->state(), SupervisorState::kFault);
  expect_damping(rig);
  // Cleared by arming again once the drive answers.
  ASSERT_TRUE(rig.arm());
  EXPECT_EQ(rig.supervisor->counters().arms_completed, 2u);
}

TEST(Supervisor, DriveErrorByteAndTemperatureFault) {
  {
    SupervisorRig rig;
    ASSERT_TRUE(rig.arm());
    rig.drive(rig.joint("r_hip_pitch")).error_code = 0x01;
    rig.cycles(2);
    EXPECT_EQ(last_fault(rig).issue, Issue::kDriveError);
    EXPECT_EQ(describe(last_fault(rig), rig.robot), "r_hip_pitch: drive error code 0x01");
  }
  {
    SupervisorRig rig;
    ASSERT_TRUE(rig.arm());
    rig.drive(rig.joint("l_knee")).temperature_raw = 40 + 95;  // 95 °C
    rig.cycles(2);
    EXPECT_EQ(last_fault(rig).issue, Issue::kOverTemperature);
  }
}

TEST(Supervisor, StaleImuOrFtFaults) {
  {
    SupervisorRig rig;
    ASSERT_TRUE(rig.arm());
    rig.sensors_on = false;
    rig.cycles(static_cast<int>(rig.robot.thresholds.imu_missed_reads_max) + 2);
    ASSERT_FALSE(rig.supervisor->fault_history().empty());
    EXPECT_EQ(last_fault(rig).issue, Issue::kImuStale);
  }
  {
    SupervisorRig rig;
    ASSERT_TRUE(rig.arm());
    rig.ft_on = false;
    rig.cycles(static_cast<int>(rig.robot.thresholds.ft_missed_reads_max) + 2);
    ASSERT_FALSE(rig.supervisor->fault_history().empty());
    EXPECT_EQ(last_fault(rig).issue, Issue::kFtStale);
    EXPECT_EQ(describe(last_fault(rig), rig.robot).rfind("ft l_foot", 0), 0u);
  }
}

TEST(Supervisor, GarbageIsCountedIgnoredOrFaultedNeverTrusted) {
  SupervisorRig rig;
  ASSERT_TRUE(rig.arm());
  rig.cycles(20);
  const std::size_t j = rig.joint("l_hip_yaw");  // drive 1 on bus 0
  const hal::CanJointConfig& cj = rig.can.joints[j];
  const double q_before = rig.state().joints[j].q_rad;
  auto reply = [&](double q_joint, std::uint8_t len) {
    hal::MitReply r;
    r.drive_id = static_cast<std::uint8_t>(cj.drive_id);
    r.p_rad = hal::drive_position_from_joint(cj, q_joint);
    r.has_temperature = r.has_error = true;
    r.temperature_raw = 70;
    hal::CanFrame f = hal::mit_encode_reply(rig.can.buses[cj.bus].host_id, r, cj.ranges);
    f.len = len;
    return f;
  };
  // Unknown ids (another id, and a reply naming a drive that does not exist): counted, ignored.
  hal::CanFrame unknown;
  unknown.id = 0x123;
  unknown.len = 8;
  rig.port[cj.bus]->send({&unknown, 1});
  hal::CanFrame ghost = reply(0.0, 8);
  ghost.data[0] = 99;
  rig.port[cj.bus]->send({&ghost, 1});
  rig.cycle();
  EXPECT_EQ(rig.state().buses[cj.bus].unknown_id_frames, 2u);
  // One wrong length and one impossible position with the drive's valid id: rejected (counted),
  // not applied, no fault yet.
  const hal::CanFrame short_frame = reply(0.0, 3);
  const hal::CanFrame spoof = reply(0.45, 8);  // 0.45 rad away within one cycle: impossible
  rig.port[cj.bus]->send({&short_frame, 1});
  rig.cycle();
  rig.port[cj.bus]->send({&spoof, 1});
  rig.cycle();
  EXPECT_EQ(rig.state().joints[j].rejected_frames, 2u);
  EXPECT_NEAR(rig.state().joints[j].q_rad, q_before, 1e-3);  // never trusted
  EXPECT_EQ(rig.supervisor->state(), SupervisorState::kActive);
  // A burst of them: more than implausible_replies_max within the window is a fault.
  for (int k = 0; k < 4; ++k) rig.port[cj.bus]->send({&spoof, 1});
  rig.cycle();
  EXPECT_EQ(rig.supervisor->state(), SupervisorState::kFault);
  EXPECT_EQ(last_fault(rig).issue, Issue::kImplausibleReplies);
  EXPECT_EQ(rig.robot.joints[static_cast<std::size_t>(last_fault(rig).joint)].name, "l_hip_yaw");
  EXPECT_NEAR(rig.state().joints[j].q_rad, q_before, 1e-3);
}

TEST(Supervisor, RejectionsLeakOutOfTheWindow) {
  SupervisorRig rig;
  ASSERT_TRUE(rig.arm());
  const std::size_t j = rig.joint("l_hip_yaw");
  const hal::CanJointConfig& cj = rig.can.joints[j];
  hal::CanFrame bad = rig.drives[cj.bus]->make_reply(rig.drive(j));
  bad.len = 4;
  // One malformed frame every 0.5 s for 5 s: 2 per second, below 3 per second: no fault.
  for (int k = 0; k < 10; ++k) {
    rig.port[cj.bus]->send({&bad, 1});
    rig.cycles(250);
  }
  EXPECT_EQ(rig.state().joints[j].rejected_frames, 10u);
  EXPECT_EQ(rig.supervisor->state(), SupervisorState::kActive);
}

TEST(Supervisor, JointLimitsFault) {
  {
    SupervisorRig rig;
    ASSERT_TRUE(rig.arm());
    const std::size_t j = rig.joint("l_hip_roll");
    // Creep past the limit (0.8 rad + 0.1 margin) slowly enough to stay plausible.
    for (double q = 0.0; q < 1.0 && rig.supervisor->state() == SupervisorState::kActive;
         q += 0.005) {
      rig.set_q(j, q);
      rig.cycle();
    }
    EXPECT_EQ(last_fault(rig).issue, Issue::kPositionLimit);
    EXPECT_GT(last_fault(rig).value, 0.9);
  }
  {
    SupervisorRig rig;
    ASSERT_TRUE(rig.arm());
    rig.drive(rig.joint("r_knee")).v_radps = -6.5;  // limit 5.7 rad/s (direction -1)
    rig.cycles(4);
    EXPECT_EQ(last_fault(rig).issue, Issue::kVelocityLimit);
  }
  {
    SupervisorRig rig;
    ASSERT_TRUE(rig.arm());
    rig.drive(rig.joint("l_ankle_pitch")).tau_Nm = 130.0;  // limit 120 N m
    rig.cycles(4);
    EXPECT_EQ(last_fault(rig).issue, Issue::kTorqueLimit);
  }
}

// Receive-queue overflow while the drives are in motor mode is counted apart from the start-up
// backlog (sensors stream before the first cycle reads): only the former is a loss of the
// running robot's data.
TEST(Supervisor, ReceiveDropsInMotorModeAreCountedApart) {
  SupervisorRig rig;
  hal::CanFrame junk{};
  junk.id = 0x7F0;  // nobody's id: counted as unknown, never decoded
  junk.len = 8;
  const auto flood = [&] {
    for (int i = 0; i < 6000; ++i) rig.port[0]->send({&junk, 1});
  };
  flood();  // disarmed, before the first cycle
  rig.cycles(5);
  const std::uint64_t at_start = rig.host[0]->counters().rx_dropped_overflow;
  ASSERT_GT(at_start, 0u);
  EXPECT_EQ(rig.supervisor->rx_dropped_in_motor_mode(0), 0u);
  ASSERT_TRUE(rig.arm());
  flood();
  rig.cycles(5);
  const std::uint64_t armed = rig.host[0]->counters().rx_dropped_overflow - at_start;
  ASSERT_GT(armed, 0u);
  EXPECT_EQ(rig.supervisor->rx_dropped_in_motor_mode(0), armed);
  EXPECT_EQ(rig.supervisor->rx_dropped_in_motor_mode(1), 0u);
  EXPECT_EQ(rig.supervisor->rx_dropped_in_motor_mode(hal::kMaxBuses), 0u);
}

TEST(Supervisor, BusDownFaultsAndAReArmWaitsForIt) {
  SupervisorRig rig;
  ASSERT_TRUE(rig.arm());
  rig.wires[1]->set_down(true);
  rig.cycles(3);
  EXPECT_EQ(rig.supervisor->state(), SupervisorState::kFault);
  EXPECT_EQ(last_fault(rig).issue, Issue::kBusError);
  EXPECT_EQ(describe(last_fault(rig), rig.robot), "bus left_lower (can1): down");
  // While it is down, arming is refused naming the bus.
  rig.submit(ArmCommand{});
  rig.cycles(200);
  EXPECT_EQ(rig.supervisor->state(), SupervisorState::kFault);
  ASSERT_EQ(rig.supervisor->arm_refusals().size(), 1u);
  EXPECT_EQ(rig.supervisor->arm_refusals().front().issue, Issue::kBusError);
  // Back up: a clean re-arm.
  rig.wires[1]->set_down(false);
  rig.cycles(2);
  ASSERT_TRUE(rig.arm());
}

// What the controller reports from error frames: error-passive and bus-off fault as a downed
// interface does, naming the bus and the state; a warning does not; a re-arm waits for
// error-active again.
TEST(Supervisor, ErrorPassiveAndBusOffFaultNamingTheBus) {
  for (const hal::CanBusState bad : {hal::CanBusState::kErrorPassive, hal::CanBusState::kBusOff}) {
    SupervisorRig rig;
    ASSERT_TRUE(rig.arm());
    rig.wires[1]->set_controller_state(hal::CanBusState::kErrorWarning);
    rig.cycles(3);
    EXPECT_EQ(rig.supervisor->state(), SupervisorState::kActive) << hal::to_string(bad);
    rig.wires[1]->set_controller_state(bad);
    rig.cycles(3);
    EXPECT_EQ(rig.supervisor->state(), SupervisorState::kFault) << hal::to_string(bad);
    EXPECT_EQ(last_fault(rig).issue, Issue::kBusError);
    EXPECT_EQ(describe(last_fault(rig), rig.robot),
              std::string("bus left_lower (can1): ") + std::string(hal::to_string(bad)));
    expect_damping(rig);
    rig.submit(ArmCommand{});
    rig.cycles(200);
    EXPECT_EQ(rig.supervisor->state(), SupervisorState::kFault) << "re-armed on a failed bus";
    rig.wires[1]->set_controller_state(hal::CanBusState::kActive);
    rig.cycles(2);
    ASSERT_TRUE(rig.arm()) << hal::to_string(bad);
  }
}

TEST(Supervisor, DeadlineMissesFault) {
  SupervisorRig rig;
  CycleTiming timing;
  rig.supervisor->attach_timing(&timing);
  ASSERT_TRUE(rig.arm());
  CycleSample late;
  late.deadline_missed = true;
  for (std::uint32_t k = 0; k + 1 < rig.robot.thresholds.deadline_misses_consecutive_max; ++k)
    timing.record(late);
  rig.cycle();
  EXPECT_EQ(rig.supervisor->state(), SupervisorState::kActive);  // not yet
  timing.record(late);
  rig.cycle();
  EXPECT_EQ(last_fault(rig).issue, Issue::kDeadlineMisses);
}

TEST(Supervisor, InnerControllerFallNanAndGaps) {
  {
    SupervisorRig rig(true);
    ASSERT_TRUE(rig.arm());
    EXPECT_EQ(rig.scripted->engaged, 1);
    rig.scripted->fall = true;
    rig.cycle();
    EXPECT_EQ(last_fault(rig).issue, Issue::kFall);
    expect_damping(rig);  // in the very cycle the controller said so
  }
  {
    SupervisorRig rig(true);
    ASSERT_TRUE(rig.arm());
    rig.scripted->nan_joint = 4;
    rig.cycle();
    EXPECT_EQ(last_fault(rig).issue, Issue::kNonFiniteCommand);
    EXPECT_EQ(last_fault(rig).joint, 4);
    expect_damping(rig);
    EXPECT_EQ(rig.hal->tx_stats(4).refused_non_finite, 0u);  // the NaN never reached the HAL
  }
  {
    SupervisorRig rig(true);
    ASSERT_TRUE(rig.arm());
    rig.scripted->estimate_ok = false;
    rig.cycle();
    EXPECT_EQ(last_fault(rig).issue, Issue::kNonFiniteEstimate);
  }
  {
    SupervisorRig rig(true);
    ASSERT_TRUE(rig.arm());
    rig.scripted->gap_joint = 7;
    rig.cycles(3);
    EXPECT_EQ(rig.supervisor->state(), SupervisorState::kActive);
    EXPECT_EQ(rig.command().joints[7].request, DriveRequest::kCommand);
    EXPECT_EQ(rig.command().joints[7].kp_Nm_per_rad, 0.0);  // damped, not limp
    EXPECT_EQ(rig.supervisor->counters().drive_gaps, 3u);
  }
}

TEST(Supervisor, EStopDampsAtOnceAndDampIsNotAFault) {
  SupervisorRig rig;
  ASSERT_TRUE(rig.arm());
  rig.submit(DampCommand{});
  rig.cycle();
  EXPECT_EQ(rig.supervisor->state(), SupervisorState::kDamping);
  EXPECT_TRUE(rig.supervisor->fault_history().empty());
  expect_damping(rig);
  ASSERT_TRUE(rig.arm());
  rig.submit(EStopCommand{});
  rig.cycle();
  EXPECT_EQ(rig.supervisor->state(), SupervisorState::kFault);
  EXPECT_EQ(last_fault(rig).issue, Issue::kEStop);
  expect_damping(rig);
}

// An operator's tool resends an e-stop until it hears back: the copies find the robot already
// e-stopped and change nothing (no second fault, no second black box), while another fault's
// damping still takes an e-stop as the fault it is.
TEST(Supervisor, ARepeatedEStopIsNotASecondFault) {
  SupervisorRig rig;
  ASSERT_TRUE(rig.arm());
  rig.submit(EStopCommand{});
  rig.cycle();
  ASSERT_EQ(rig.supervisor->state(), SupervisorState::kFault);
  for (int i = 0; i < 3; ++i) {
    rig.submit(EStopCommand{});
    rig.cycle();
  }
  EXPECT_EQ(rig.supervisor->state(), SupervisorState::kFault);
  EXPECT_EQ(rig.supervisor->fault_history().size(), 1u);
  EXPECT_EQ(rig.supervisor->counters().faults, 1u);
  expect_damping(rig);
}

// How a robot that was up went down, as the supervisor reports it (LoweringRecord, from the IMU):
// lowered, or dropped (its pelvis faster than lowered_descent_max_mps), or tipped over.
int drain(Supervisor& s, EventType type) {
  int n = 0;
  SupervisorEvent e;
  while (s.events().pop(e)) n += e.type == type ? 1 : 0;
  return n;
}

TEST(Supervisor, ARobotLetDownGentlyIsReportedLowered) {
  SupervisorRig rig;
  ASSERT_TRUE(rig.arm());
  rig.cycles(500);  // the monitor learns the IMU while the robot stands
  EXPECT_TRUE(rig.supervisor->lowerings().empty());
  drain(*rig.supervisor, EventType::kDropped);
  rig.submit(EStopCommand{});
  rig.cycles(200);
  ASSERT_EQ(rig.supervisor->lowerings().size(), 1u);
  const LoweringRecord& lr = rig.supervisor->lowerings().back();
  EXPECT_EQ(lr.cause, Issue::kEStop);
  EXPECT_EQ(lr.state, SupervisorState::kFault);
  EXPECT_GT(lr.imu_cycles, 100u);
  EXPECT_FALSE(lr.imu_lost);
  EXPECT_LT(lr.max_descent_mps, 0.01);
  EXPECT_FALSE(lr.dropped);
  EXPECT_FALSE(lr.tipped_over);
  EXPECT_EQ(drain(*rig.supervisor, EventType::kDropped), 0);
}

TEST(Supervisor, ARobotThatFallsIsReportedDroppedOnce) {
  SupervisorRig rig;
  ASSERT_TRUE(rig.arm());
  rig.cycles(500);
  drain(*rig.supervisor, EventType::kDropped);
  rig.submit(DampCommand{});
  rig.cycle();
  ASSERT_EQ(rig.supervisor->state(), SupervisorState::kDamping);
  // Falling freely (the accelerometer reads nothing) for 0.2 s: about 2 m/s.
  rig.imu.accel_mps2 = {0.0, 0.0, 0.0};
  rig.cycles(static_cast<int>(0.2 * rig.robot.loop_rate_hz));
  rig.imu.accel_mps2 = {0.0, 0.0, 9.80665};
  rig.cycles(50);
  ASSERT_EQ(rig.supervisor->lowerings().size(), 1u);
  const LoweringRecord& lr = rig.supervisor->lowerings().back();
  EXPECT_EQ(lr.state, SupervisorState::kDamping);
  EXPECT_EQ(lr.cause, Issue::kNone);
  EXPECT_NEAR(lr.max_descent_mps, 9.80665 * 0.2, 0.1);
  EXPECT_TRUE(lr.dropped);
  EXPECT_GT(lr.dropped_ns, lr.start_ns);
  EXPECT_EQ(drain(*rig.supervisor, EventType::kDropped), 1);
  EXPECT_EQ(rig.supervisor->counters().faults, 0u);  // a report, not a fault of its own
}

TEST(Supervisor, ARobotThatTipsOverIsReportedSo) {
  SupervisorRig rig;
  ASSERT_TRUE(rig.arm());
  rig.cycles(100);
  rig.submit(EStopCommand{});
  rig.cycle();
  drain(*rig.supervisor, EventType::kTippedOver);
  // Lying on its front, at rest: tilted by 1.5 rad about y.
  const double a = 0.5 * 1.5;
  rig.imu.world_q_imu_wxyz = {std::cos(a), 0.0, std::sin(a), 0.0};
  rig.imu.accel_mps2 = {-9.80665 * std::sin(1.5), 0.0, 9.80665 * std::cos(1.5)};
  rig.cycles(20);
  const LoweringRecord& lr = rig.supervisor->lowerings().back();
  EXPECT_TRUE(lr.tipped_over);
  EXPECT_NEAR(lr.max_tilt_rad, 1.5, 1e-3);
  EXPECT_FALSE(lr.dropped);
  EXPECT_EQ(drain(*rig.supervisor, EventType::kTippedOver), 1);
}

TEST(Supervisor, ALoweringWhoseImuFallsSilentSaysItIsNotKnown) {
  SupervisorRig rig;
  ASSERT_TRUE(rig.arm());
  rig.cycles(100);
  rig.submit(EStopCommand{});
  rig.cycles(10);
  rig.imu_on = false;
  rig.cycles(100);
  const LoweringRecord& lr = rig.supervisor->lowerings().back();
  EXPECT_TRUE(lr.imu_lost);
  EXPECT_GT(lr.imu_cycles, 0u);
}

// A robot that was never up (disarmed, or damped before it stood) has nothing to be lowered from.
TEST(Supervisor, NoLoweringIsRecordedForARobotThatWasNotUp) {
  SupervisorRig rig;
  rig.cycles(50);
  rig.submit(EStopCommand{});
  rig.cycles(50);
  EXPECT_TRUE(rig.supervisor->lowerings().empty());
}

// The lowering (config: lowered_posture, lower_time_s, support_hold_s, support_fade_s): every
// damping setpoint keeps kp 0 and the configured kd; the inner controller's weight support rides
// on it as feed-forward, full while the damping's velocity reference follows the minimum-jerk path
// to the lowered posture and during the hold, then fading to nothing; joints with no lowered
// posture get no velocity reference.
TEST(Supervisor, DampingCarriesTheWeightAlongTheLoweringPathThenLetsGo) {
  // The path's own velocity (the rig's joints do not move: closing on the path's position would
  // add to it; that is the next test's).
  firmware::RobotConfig robot = test::shipped_robot();
  robot.supervisor.lowering_tracking_per_s = 0.0;
  SupervisorRig rig(std::move(robot), true);
  const SupervisorSettings& s = rig.robot.supervisor;
  ASSERT_GT(s.support_fade_s, 0.0);
  const std::size_t knee = rig.joint("l_knee"), yaw = rig.joint("l_hip_yaw");
  ASSERT_TRUE(std::isfinite(s.lowered_posture_rad[knee]));
  ASSERT_FALSE(std::isfinite(s.lowered_posture_rad[yaw]));
  for (std::size_t j = 0; j < rig.robot.joints.size(); ++j) rig.scripted->support_Nm[j] = 7.0;
  rig.scripted->support_Nm[knee] = 1e6;  // beyond the joint's effort limit: clamped
  rig.scripted->support = true;
  ASSERT_TRUE(rig.arm());
  const double knee_from = rig.state().joints[knee].q_rad;
  rig.submit(EStopCommand{});
  rig.cycle();
  const double t0 = rig.t_s() - 1e-9 * static_cast<double>(rig.robot.period_ns());
  ASSERT_EQ(rig.supervisor->state(), SupervisorState::kFault);
  const double effort = rig.robot.joints[knee].limits.effort_max_Nm;
  double path_rad = 0.0;  // the knee's velocity reference integrated
  double last_tau = 7.0;
  bool faded = false;
  while (rig.t_s() - t0 < s.lower_time_s + s.support_hold_s + s.support_fade_s + 0.5) {
    const double t = rig.t_s() - t0;
    rig.cycle();
    for (std::size_t j = 0; j < rig.robot.joints.size(); ++j) {
      const hal::JointCommand& c = rig.command().joints[j];
      ASSERT_EQ(c.request, DriveRequest::kCommand);
      ASSERT_EQ(c.kp_Nm_per_rad, 0.0);
      ASSERT_DOUBLE_EQ(c.kd_Nm_s_per_rad, s.damping_kd_Nm_s_per_rad[j]);
    }
    const hal::JointCommand& k = rig.command().joints[knee];
    const hal::JointCommand& y = rig.command().joints[yaw];
    EXPECT_EQ(y.dq_radps, 0.0) << "t " << t;
    path_rad += k.dq_radps * 1e-9 * static_cast<double>(rig.robot.period_ns());
    if (t < s.lower_time_s + s.support_hold_s) {
      EXPECT_DOUBLE_EQ(y.tau_ff_Nm, 7.0) << "t " << t;
      EXPECT_DOUBLE_EQ(k.tau_ff_Nm, effort) << "t " << t;
    } else {
      EXPECT_EQ(k.dq_radps, 0.0) << "t " << t;
      EXPECT_LE(y.tau_ff_Nm, last_tau + 1e-12) << "t " << t;  // fading, never back up
      last_tau = y.tau_ff_Nm;
      faded = faded || y.tau_ff_Nm == 0.0;
    }
  }
  EXPECT_TRUE(faded);
  EXPECT_EQ(rig.command().joints[yaw].tau_ff_Nm, 0.0);
  EXPECT_NEAR(path_rad, s.lowered_posture_rad[knee] - knee_from, 0.01);
  EXPECT_GT(rig.supervisor->counters().supported_damping_cycles, 0u);
}

// While the weight is carried, the velocity reference also closes on the lowering path's position:
// a joint left behind the path (here it does not move at all) is asked for the path's velocity
// plus lowering_tracking_per_s times its lag, that term bounded to 0.5 rad/s so that a joint held
// back is not pushed ever harder, within its velocity limit; a joint with no lowered
// posture gets none, and once the support has faded the reference is 0 (damping alone).
TEST(Supervisor, TheLoweringClosesOnThePathsPositionWhileTheWeightIsCarried) {
  SupervisorRig rig(true);
  const SupervisorSettings& s = rig.robot.supervisor;
  ASSERT_GT(s.lowering_tracking_per_s, 0.0);
  const std::size_t knee = rig.joint("l_knee"), yaw = rig.joint("l_hip_yaw");
  rig.scripted->support = true;
  ASSERT_TRUE(rig.arm());
  const double from = rig.state().joints[knee].q_rad;
  const double to = s.lowered_posture_rad[knee];
  const double dq_max = rig.robot.joints[knee].limits.velocity_max_radps;
  const control::Quintic path = control::Quintic::rest_to_rest(0.0, 1.0, s.lower_time_s);
  rig.submit(EStopCommand{});
  rig.cycle();
  const double t0 = rig.t_s() - 1e-9 * static_cast<double>(rig.robot.period_ns());
  bool clamped = false;
  while (rig.t_s() - t0 < s.lower_time_s + s.support_hold_s + s.support_fade_s + 0.5) {
    const double t = rig.t_s() - t0;
    rig.cycle();
    const hal::JointCommand& k = rig.command().joints[knee];
    EXPECT_EQ(rig.command().joints[yaw].dq_radps, 0.0) << "t " << t;
    const double q = rig.state().joints[knee].q_rad;
    if (t < s.lower_time_s + s.support_hold_s) {
      const control::ScalarState p = path.at(std::min(t, s.lower_time_s));
      const double lag_rad = from + (to - from) * p.position - q;
      const double rate = t < s.lower_time_s ? p.velocity : 0.0;
      const double track = std::clamp(s.lowering_tracking_per_s * lag_rad, -0.5, 0.5);
      const double want = std::clamp((to - from) * rate + track, -dq_max, dq_max);
      EXPECT_NEAR(k.dq_radps, want, 0.05) << "t " << t;
      clamped = clamped || std::abs(track) >= 0.5;
    } else if (t > s.lower_time_s + s.support_hold_s + s.support_fade_s + 0.1) {
      EXPECT_EQ(k.dq_radps, 0.0) << "t " << t;
    }
  }
  EXPECT_TRUE(clamped);  // the stuck joint's lag grew past the tracking term's bound
}

// The support is computed from the measured posture, attitude and loads and asks every drive for
// its share: a fault that says a measurement is stale or a drive is out of reach gets damping
// alone. Only a robot the firmware held up is let down: damping that follows a failed arm attempt
// gets no new support, and neither does an episode in which the support once failed.
// A stale sensor is left out of the support, cycle by cycle: the controller is told which ones it
// may read (and stands in for them with the leg kinematics).
TEST(Supervisor, AStaleSensorIsLeftOutOfTheWeightSupport) {
  SupervisorRig rig(true);
  arm_with_support(rig);
  EXPECT_EQ(rig.scripted->support_calls, 0u);
  rig.imu_on = false;
  rig.cycles(static_cast<int>(rig.robot.thresholds.imu_missed_reads_max) + 2);
  ASSERT_EQ(last_fault(rig).issue, Issue::kImuStale);
  rig.cycles(5);
  EXPECT_FALSE(rig.scripted->last_trust.imu);
  ASSERT_EQ(rig.can.ft_sensors.size(), 2u);
  EXPECT_EQ(rig.scripted->last_trust.ft, 0b11u);
  EXPECT_DOUBLE_EQ(rig.command().joints[0].tau_ff_Nm, 5.0);
  EXPECT_GT(rig.supervisor->counters().supported_damping_cycles, 0u);
  // Each F/T sensor is judged on its own: the other foot's still says what it carries.
  rig.ft_silent = 0;
  rig.cycles(static_cast<int>(rig.robot.thresholds.ft_missed_reads_max) + 2);
  EXPECT_EQ(rig.scripted->last_trust.ft, 0b10u);
  EXPECT_FALSE(rig.scripted->last_trust.ft_trusted(0));
  EXPECT_TRUE(rig.scripted->last_trust.ft_trusted(1));
  rig.ft_on = false;
  rig.cycles(static_cast<int>(rig.robot.thresholds.ft_missed_reads_max) + 2);
  EXPECT_FALSE(rig.scripted->last_trust.imu);
  EXPECT_EQ(rig.scripted->last_trust.ft, 0u);
  rig.imu_on = true;
  rig.cycles(3);
  EXPECT_TRUE(rig.scripted->last_trust.imu);
  EXPECT_EQ(rig.scripted->last_trust.ft, 0u);
}

TEST(Supervisor, NoWeightSupportForUnreachableDrivesOrAfterAFailedArm) {
  {
    SupervisorRig rig(true);
    arm_with_support(rig);
    rig.submit(DampCommand{});
    rig.cycles(5);
    EXPECT_DOUBLE_EQ(rig.command().joints[0].tau_ff_Nm, 5.0);
    // A knee out of its limits: a fault, then an arm attempt refused for it, back to the fault.
    rig.set_q(rig.joint("r_knee"), -0.3);
    rig.cycles(5);
    ASSERT_EQ(rig.supervisor->state(), SupervisorState::kFault);
    rig.submit(ArmCommand{});
    for (int i = 0; i < 500 && rig.supervisor->counters().arms_refused == 0; ++i) rig.cycle();
    ASSERT_EQ(rig.supervisor->counters().arms_refused, 1u);
    rig.cycle();
    ASSERT_EQ(rig.supervisor->state(), SupervisorState::kFault);
    expect_damping(rig);
  }
  {
    // A bus going down takes its drives out of reach: the support is asked to spare them, and
    // they get no share of it.
    SupervisorRig rig(true);
    arm_with_support(rig);
    rig.wires[1]->set_down(true);
    rig.cycles(5);
    ASSERT_EQ(last_fault(rig).issue, Issue::kBusError);
    std::uint64_t on_bus = 0;
    for (std::size_t j = 0; j < rig.robot.joints.size(); ++j) {
      const bool lost = rig.robot.joints[j].bus == 1;
      if (lost) on_bus |= std::uint64_t{1} << j;
      EXPECT_DOUBLE_EQ(rig.command().joints[j].tau_ff_Nm, lost ? 0.0 : 5.0)
          << rig.robot.joints[j].name;
      EXPECT_EQ(rig.command().joints[j].kp_Nm_per_rad, 0.0);
    }
    ASSERT_NE(on_bus, 0u);
    EXPECT_EQ(rig.scripted->last_trust.lost_joints, on_bus);
    EXPECT_GT(rig.supervisor->counters().supported_damping_cycles, 0u);
  }
  {
    // Support that could not be computed once is not taken up again in the same episode (no
    // drive lost: neither sensor trusted, say).
    SupervisorRig rig(true);
    arm_with_support(rig);
    rig.submit(EStopCommand{});
    rig.cycles(10);
    EXPECT_DOUBLE_EQ(rig.command().joints[0].tau_ff_Nm, 5.0);
    expect_a_lapse_not_taken_up_again(rig);
  }
}

// A drive that falls silent is spared by the support (it is named to it, its share is not
// commanded), and the support is held, not faded, while the fault lasts: the robot without it
// need not rest on its joint stops. A shutdown then fades it and ends off; re-arming clears it.
TEST(Supervisor, ADeadDriveIsSparedAndTheSupportHeldUntilShutdown) {
  SupervisorRig rig(true);
  const std::size_t knee = arm_then_silence(rig, "l_knee");
  EXPECT_EQ(rig.scripted->last_trust.lost_joints, std::uint64_t{1} << knee);
  const SupervisorSettings& s = rig.robot.supervisor;
  const double t0 = rig.t_s();
  while (rig.t_s() - t0 < s.lower_time_s + s.support_hold_s + s.support_fade_s + 1.0) rig.cycle();
  ASSERT_EQ(rig.supervisor->state(), SupervisorState::kFault);
  for (std::size_t j = 0; j < rig.robot.joints.size(); ++j) {
    EXPECT_DOUBLE_EQ(rig.command().joints[j].tau_ff_Nm, j == knee ? 0.0 : 5.0)
        << rig.robot.joints[j].name;
    EXPECT_EQ(rig.command().joints[j].kp_Nm_per_rad, 0.0);
  }
  rig.supervisor->request_shutdown();
  bool faded = false;
  for (int i = 0; i < 20000 && rig.supervisor->state() != SupervisorState::kOff; ++i) {
    rig.cycle();
    const double tau = rig.command().joints[0].tau_ff_Nm;
    if (rig.supervisor->state() == SupervisorState::kShutdownDamping && tau < 5.0) faded = true;
  }
  EXPECT_TRUE(faded);
  EXPECT_EQ(rig.supervisor->state(), SupervisorState::kOff);
}

// With a drive lost in the fault, support that lapsed is taken up again once when it can be
// computed again (the other foot landed and gives a silent joint's position back), not twice.
TEST(Supervisor, WithADeadDriveALapsedSupportIsTakenUpAgainOnce) {
  SupervisorRig rig(true);
  const std::size_t knee = arm_then_silence(rig, "l_knee");
  EXPECT_DOUBLE_EQ(rig.command().joints[0].tau_ff_Nm, 5.0);
  auto lapse_then_come_back = [&rig] {
    rig.scripted->support = false;
    rig.cycles(20);
    expect_damping(rig);
    rig.scripted->support = true;
    rig.cycles(5);
  };
  lapse_then_come_back();
  EXPECT_DOUBLE_EQ(rig.command().joints[0].tau_ff_Nm, 5.0);  // taken up again
  EXPECT_DOUBLE_EQ(rig.command().joints[knee].tau_ff_Nm, 0.0);
  lapse_then_come_back();
  const std::uint64_t calls = rig.scripted->support_calls;
  rig.cycles(10);
  expect_damping(rig);
  EXPECT_EQ(rig.scripted->support_calls, calls);  // not asked again
}

// With a bus's drives lost the support that lapsed is not taken up again (it did worse: the leg has
// three free joints).
TEST(Supervisor, WithABusLostALapsedSupportIsNotTakenUpAgain) {
  SupervisorRig rig(true);
  arm_with_support(rig);
  rig.wires[1]->set_down(true);
  rig.cycles(5);
  ASSERT_EQ(last_fault(rig).issue, Issue::kBusError);
  EXPECT_DOUBLE_EQ(rig.command().joints[0].tau_ff_Nm, 5.0);
  expect_a_lapse_not_taken_up_again(rig);
}

// While the support lets the robot down, shutdown waits: drives leave motor mode only after the
// support has gone and the joints are still.
TEST(Supervisor, ShutdownWaitsForTheLoweringToEnd) {
  SupervisorRig rig(true);
  arm_with_support(rig);
  rig.supervisor->request_shutdown();
  const double t0 = rig.t_s();
  ASSERT_TRUE(rig.until(SupervisorState::kShutdownExit, 20000));
  const SupervisorSettings& s = rig.robot.supervisor;
  EXPECT_GE(rig.t_s() - t0, s.lower_time_s + s.support_hold_s + s.support_fade_s);
  EXPECT_LE(rig.t_s() - t0,
            s.lower_time_s + s.support_hold_s + s.support_fade_s + s.still_time_s + 0.05);
}

TEST(Supervisor, EStopWhileDisarmedSendsNothing) {
  SupervisorRig rig;
  rig.submit(EStopCommand{});
  rig.cycles(5);
  EXPECT_EQ(rig.supervisor->state(), SupervisorState::kDisarmed);
  expect_all(rig.command(), DriveRequest::kNone, rig.robot.joints.size());
}

TEST(Supervisor, CommandsAreProcessedInSubmissionOrder) {
  SupervisorRig rig;
  ASSERT_TRUE(rig.arm());
  // Within one cycle: e-stop, then arm: the robot ends arming again (the operator's order).
  rig.submit(EStopCommand{});
  rig.submit(ArmCommand{});
  rig.cycle();
  const auto& h = rig.supervisor->state_history();
  // Fault, then probing, then (in the same cycle: every drive has just answered) enabling.
  ASSERT_GE(h.size(), 3u);
  EXPECT_EQ(h[h.size() - 3].to, SupervisorState::kFault);
  EXPECT_EQ(h[h.size() - 2].to, SupervisorState::kProbing);
  EXPECT_EQ(h.back().to, SupervisorState::kEnabling);
  // Arm, then e-stop: e-stopped.
  SupervisorRig rig2;
  ASSERT_TRUE(rig2.arm());
  rig2.submit(DampCommand{});
  rig2.cycle();
  rig2.submit(ArmCommand{});
  rig2.submit(EStopCommand{});
  rig2.cycle();
  EXPECT_EQ(rig2.supervisor->state(), SupervisorState::kFault);
}

TEST(Supervisor, WalkingCommandsOnlyWhenActiveAndForwarded) {
  SupervisorRig rig(true);
  rig.submit(WalkVelocityCommand{0.1, 0.0, 0.0, 0.0});
  rig.cycle();
  EXPECT_TRUE(rig.scripted->received.empty());
  EXPECT_EQ(rig.supervisor->counters().commands_rejected, 1u);
  ASSERT_TRUE(rig.arm());
  rig.submit(GoalCommand{{1.0, 0.0, 0.0}});
  rig.cycle();
  ASSERT_EQ(rig.scripted->received.size(), 1u);
  EXPECT_EQ(rig.scripted->received[0], CommandKind::kGoal);
  // The inner controller's refusal is reported.
  rig.scripted->refuse = true;
  rig.submit(GoalCommand{{9.0, 0.0, 0.0}});
  rig.cycle();
  EXPECT_EQ(rig.supervisor->counters().commands_rejected, 2u);
  // Posture hold takes no walking commands: rejected, not lost silently.
  SupervisorRig hold;
  ASSERT_TRUE(hold.arm());
  hold.submit(WalkVelocityCommand{0.1, 0.0, 0.0, 0.0});
  hold.cycle();
  EXPECT_EQ(hold.supervisor->counters().commands_rejected, 1u);
}

TEST(Supervisor, WatchdogStandsWhenVelocityCommandsStop) {
  SupervisorRig rig(true);
  ASSERT_TRUE(rig.arm());
  const double timeout = rig.robot.supervisor.command_timeout_s;
  const double period = 1e-9 * static_cast<double>(rig.robot.period_ns());
  // Renewed every 0.1 s for 2 s: no stop.
  double stopped_at = 0.0;
  for (int k = 0; k < 20; ++k) {
    rig.submit(WalkVelocityCommand{0.2, 0.0, 0.0, 0.0});
    stopped_at = rig.t_s();  // the cycle that takes it
    rig.cycles(static_cast<int>(0.1 / period));
  }
  EXPECT_EQ(rig.supervisor->counters().watchdog_stops, 0u);
  // Then nothing: a stand command after the timeout, once.
  while (rig.supervisor->counters().watchdog_stops == 0 && rig.t_s() < stopped_at + 2.0)
    rig.cycle();
  EXPECT_EQ(rig.supervisor->counters().watchdog_stops, 1u);
  EXPECT_NEAR(rig.t_s() - stopped_at, timeout, 3 * period);
  EXPECT_EQ(rig.scripted->received.back(), CommandKind::kStand);
  rig.cycles(500);
  EXPECT_EQ(rig.supervisor->counters().watchdog_stops, 1u);
  // A velocity with a duration, or a footstep plan, ends by itself: no watchdog.
  rig.submit(WalkVelocityCommand{0.2, 0.0, 0.0, 3.0});
  rig.cycles(1000);
  EXPECT_EQ(rig.supervisor->counters().watchdog_stops, 1u);
}

TEST(Supervisor, ShutdownDampsUntilStillThenExitsMotorModeThenOff) {
  SupervisorRig rig;
  ASSERT_TRUE(rig.arm());
  const std::size_t j = rig.joint("l_knee");
  rig.drive(j).v_radps = 0.5;  // still moving
  rig.supervisor->request_shutdown();
  rig.cycle();
  EXPECT_EQ(rig.supervisor->state(), SupervisorState::kShutdownDamping);
  expect_damping(rig);
  rig.cycles(200);
  EXPECT_EQ(rig.supervisor->state(), SupervisorState::kShutdownDamping);  // not still yet
  rig.drive(j).v_radps = 0.0;
  const double still_from = rig.t_s();
  ASSERT_TRUE(rig.until(SupervisorState::kShutdownExit, 1000));
  EXPECT_NEAR(rig.t_s() - still_from, rig.robot.supervisor.still_time_s, 0.02);
  for (int k = 0; k < Supervisor::kExitCycles; ++k) {
    rig.cycle();
    expect_all(rig.command(), DriveRequest::kExitMotorMode, rig.robot.joints.size());
  }
  EXPECT_TRUE(rig.supervisor->finished());
  rig.cycle();
  expect_all(rig.command(), DriveRequest::kNone, rig.robot.joints.size());
  // No re-arming after that.
  rig.submit(ArmCommand{});
  rig.cycles(10);
  EXPECT_EQ(rig.supervisor->state(), SupervisorState::kOff);
}

TEST(Supervisor, ShutdownTimesOutWhenJointsNeverSettle) {
  SupervisorRig rig;
  ASSERT_TRUE(rig.arm());
  rig.drive(rig.joint("r_hip_yaw")).v_radps = 1.0;
  rig.supervisor->request_shutdown();
  const double t0 = rig.t_s();
  ASSERT_TRUE(rig.until(SupervisorState::kOff, 5000));
  EXPECT_NEAR(rig.t_s() - t0, rig.robot.supervisor.shutdown_timeout_s, 0.05);
}

TEST(Supervisor, ShutdownWhileDisarmedEndsAtOnceWithoutAFrame) {
  SupervisorRig rig;
  rig.cycles(5);
  rig.supervisor->request_shutdown();
  rig.cycle();
  EXPECT_TRUE(rig.supervisor->finished());
  for (std::size_t j = 0; j < rig.robot.joints.size(); ++j)
    EXPECT_EQ(rig.drive(j).frames_received, 0u);
}

TEST(Supervisor, CyclesAllocateNothing) {
  SupervisorRig rig(true);
  rig.cycles(5);
  std::size_t allocations = 0;
  {
    test::AllocationCount count;
    rig.submit(ArmCommand{});  // the producer side is counted too: it allocates nothing either
    rig.until(SupervisorState::kActive);
    rig.submit(WalkVelocityCommand{0.1, 0.0, 0.0, 0.0});
    rig.cycles(400);  // watchdog stop on the way
    rig.drive(rig.joint("l_knee")).respond = false;
    rig.cycles(20);  // fault
    rig.drive(rig.joint("l_knee")).respond = true;
    rig.submit(ArmCommand{});
    rig.until(SupervisorState::kActive);
    rig.supervisor->request_shutdown();
    rig.until(SupervisorState::kOff);
    allocations = count.count();
  }
  EXPECT_EQ(rig.supervisor->state(), SupervisorState::kOff);
  EXPECT_EQ(rig.supervisor->counters().watchdog_stops, 1u);
  EXPECT_EQ(rig.supervisor->counters().faults, 1u);
  EXPECT_EQ(allocations, 0u);
}

TEST(Supervisor, RefusesAZeroDampingGain) {
  RobotConfig c = test::shipped_robot();
  c.supervisor.damping_kd_Nm_s_per_rad[3] = 0.0;
  CommandBuffer commands;
  InnerController inner = make_inner_controller("posture_hold", c);
  EXPECT_THROW(Supervisor(c, *inner.controller, nullptr, nullptr, commands), std::invalid_argument);
}

}  // namespace
}  // namespace stride::firmware
