// The simulated MIT drive on the in-process bus: impedance law, torque limit, motor-mode gating,
// the 25 ms watchdog, set-zero, direction/zero mapping, latency and faults.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "stride/hal/can_robot_hal.hpp"
#include "stride/hal/in_process_can.hpp"
#include "stride/hal/mit_protocol.hpp"
#include "stride/sim/sim_drive.hpp"

namespace stride::sim {
namespace {

constexpr double kDt = 0.0005;
constexpr std::int64_t kDtNs = 500'000;
constexpr std::uint32_t kHostId = 0x000;

hal::CanJointConfig ak80_joint(std::uint32_t id = 3) {
  hal::CanJointConfig j;
  j.name = "l_knee";
  j.drive_id = id;
  j.ranges = hal::MitRanges{};  // AK80-64 defaults: ±12.5 rad, ±8 rad/s, 0..500, 0..5, ±144 N·m
  return j;
}

// A host endpoint and a drive endpoint on one wire; tick() is one physics step of the drive.
struct Rig {
  explicit Rig(const hal::CanJointConfig& jc, double limit = 120.0, DriveSimParams p = {},
               ThermalParams th = {})
      : joint(jc), drive(jc, kHostId, limit, p, th, Rng(7, 1)) {
    replies.reserve(64);
  }

  double tick() {
    hal::CanFrame in[16];
    const std::size_t n = dev.receive(in);
    for (std::size_t i = 0; i < n; ++i) {
      if (in[i].id == joint.drive_id) drive.receive(in[i], step);
    }
    const double tau = drive.update(step, step * kDtNs, q, dq, kDt, replies);
    if (!replies.empty()) dev.send(replies);
    replies.clear();
    ++step;
    return tau;
  }
  double ticks(int n) {
    double tau = 0.0;
    for (int i = 0; i < n; ++i) tau = tick();
    return tau;
  }

  void special(hal::MitSpecial s) {
    const hal::CanFrame f = hal::mit_special_frame(joint.drive_id, s);
    host.send({&f, 1});
  }
  // Joint-side setpoint, converted as CanRobotHal does.
  void command(double q_ref, double dq_ref, double kp, double kd, double tau_ff) {
    hal::MitCommand c{hal::drive_position_from_joint(joint, q_ref),
                      hal::drive_signed_from_joint(joint, dq_ref), kp, kd,
                      hal::drive_signed_from_joint(joint, tau_ff)};
    hal::CanFrame f;
    ASSERT_NE(hal::mit_encode_command(joint.drive_id, c, joint.ranges, f),
              hal::MitEncodeStatus::kNonFinite);
    host.send({&f, 1});
  }
  std::vector<hal::MitReply> host_replies() {
    std::vector<hal::MitReply> out;
    hal::CanFrame in[16];
    for (;;) {
      const std::size_t n = host.receive(in);
      for (std::size_t i = 0; i < n; ++i) {
        EXPECT_EQ(in[i].id, kHostId);
        auto r = hal::mit_decode_reply(in[i], joint.ranges);
        EXPECT_TRUE(r.has_value());
        if (r) out.push_back(*r);
      }
      if (n < 16) break;
    }
    return out;
  }

  hal::InProcessCanWire wire{"test"};
  hal::InProcessCanBus& host = wire.open_endpoint("host");
  hal::InProcessCanBus& dev = wire.open_endpoint("drive");
  hal::CanJointConfig joint;
  SimDrive drive;
  std::vector<hal::CanFrame> replies;
  std::int64_t step = 0;
  double q = 0.0, dq = 0.0;
};

// Quantization of the MIT fields (12-bit kp over 0..500 is 0.12 N·m/rad, 16-bit p over 25 rad is
// 0.4 mrad) bounds how exactly the drive can reproduce the host's numbers.
constexpr double kTauTol = 0.5;

TEST(SimDrive, ImpedanceLawAndReply) {
  Rig rig(ak80_joint());
  rig.special(hal::MitSpecial::kEnterMotorMode);
  rig.tick();
  ASSERT_EQ(rig.host_replies().size(), 1u);  // answered, with its state
  rig.q = 0.1;
  rig.dq = -0.1;
  rig.command(0.5, 0.2, 100.0, 2.0, 3.0);
  const double tau = rig.tick();
  const double expected = 100.0 * (0.5 - 0.1) + 2.0 * (0.2 - -0.1) + 3.0;
  EXPECT_NEAR(tau, expected, kTauTol);
  const auto r = rig.host_replies();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].drive_id, 3);
  EXPECT_NEAR(r[0].p_rad, 0.1, 1e-3);
  EXPECT_NEAR(r[0].v_radps, -0.1, 0.01);
  EXPECT_NEAR(r[0].tau_Nm, expected, kTauTol);
  EXPECT_TRUE(r[0].has_temperature);
  EXPECT_TRUE(r[0].has_error);
  EXPECT_EQ(r[0].error_code, 0);
  // The setpoint stays in force between commands (inner loop at physics rate): the torque follows
  // the state.
  rig.q = 0.3;
  EXPECT_NEAR(rig.tick(), 100.0 * (0.5 - 0.3) + 2.0 * 0.3 + 3.0, kTauTol);
  EXPECT_TRUE(rig.host_replies().empty());  // no frame, no reply
}

TEST(SimDrive, DirectionAndZeroOffsetAreTheInverseOfTheHal) {
  hal::CanJointConfig jc = ak80_joint();
  jc.direction = -1;
  jc.zero_offset_rad = 0.7;
  Rig rig(jc);
  rig.special(hal::MitSpecial::kEnterMotorMode);
  rig.tick();
  rig.host_replies();
  rig.q = 0.25;
  rig.dq = 0.5;
  rig.command(0.4, 0.0, 80.0, 1.0, -2.0);
  const double tau_joint = rig.tick();
  // Joint side, whatever the drive's sign and zero.
  EXPECT_NEAR(tau_joint, 80.0 * (0.4 - 0.25) + 1.0 * (0.0 - 0.5) - 2.0, kTauTol);
  const auto r = rig.host_replies();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_NEAR(r[0].p_rad, -0.25 + 0.7, 1e-3);  // drive side
  EXPECT_NEAR(hal::joint_position_from_drive(jc, r[0].p_rad), 0.25, 1e-3);
  EXPECT_NEAR(hal::joint_signed_from_drive(jc, r[0].v_radps), 0.5, 0.01);
  EXPECT_NEAR(hal::joint_signed_from_drive(jc, r[0].tau_Nm), tau_joint, kTauTol);
}

TEST(SimDrive, TorqueIsClampedToItsLimit) {
  Rig rig(ak80_joint(), 120.0);
  rig.special(hal::MitSpecial::kEnterMotorMode);
  rig.tick();
  rig.command(2.0, 0.0, 400.0, 0.0, 0.0);  // 800 N·m asked
  EXPECT_DOUBLE_EQ(rig.tick(), 120.0);
  rig.command(-2.0, 0.0, 400.0, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(rig.tick(), -120.0);
  const auto r = rig.host_replies();
  ASSERT_EQ(r.size(), 3u);
  EXPECT_NEAR(r.back().tau_Nm, -120.0, 0.1);
}

TEST(SimDrive, NoTorqueOutsideMotorModeButEveryFrameIsAnswered) {
  Rig rig(ak80_joint());
  rig.command(1.0, 0.0, 100.0, 0.0, 5.0);
  EXPECT_EQ(rig.tick(), 0.0);
  EXPECT_FALSE(rig.drive.motor_mode());
  EXPECT_EQ(rig.host_replies().size(), 1u);

  rig.special(hal::MitSpecial::kEnterMotorMode);
  rig.tick();
  rig.command(1.0, 0.0, 100.0, 0.0, 5.0);
  EXPECT_NEAR(rig.tick(), 105.0, kTauTol);

  EXPECT_EQ(rig.drive.motor_mode_exits(), 0u);
  EXPECT_EQ(rig.drive.last_motor_mode_exit_s(), -1.0);
  rig.special(hal::MitSpecial::kExitMotorMode);
  EXPECT_EQ(rig.tick(), 0.0);
  // The drive's own witness of the exit, for reports that judge a shutdown at the drive.
  EXPECT_EQ(rig.drive.motor_mode_exits(), 1u);
  EXPECT_GT(rig.drive.last_motor_mode_exit_s(), 0.0);
  rig.command(1.0, 0.0, 100.0, 0.0, 5.0);
  EXPECT_EQ(rig.tick(), 0.0);
  EXPECT_EQ(rig.host_replies().size(), 4u);

  // A malformed frame with the drive's id is answered too (real MIT drives answer every frame).
  hal::CanFrame bad;
  bad.id = 3;
  bad.len = 5;
  rig.host.send({&bad, 1});
  rig.tick();
  EXPECT_EQ(rig.host_replies().size(), 1u);
}

TEST(SimDrive, EnteringMotorModeAgainKeepsTheSetpoint) {
  Rig rig(ak80_joint());
  rig.special(hal::MitSpecial::kEnterMotorMode);
  rig.tick();
  rig.command(0.0, 0.0, 0.0, 0.0, 10.0);
  rig.tick();
  rig.special(hal::MitSpecial::kEnterMotorMode);
  EXPECT_NEAR(rig.tick(), 10.0, kTauTol);
}

TEST(SimDrive, GoesLimp25msAfterTheLastCommand) {
  Rig rig(ak80_joint());
  rig.special(hal::MitSpecial::kEnterMotorMode);
  rig.tick();
  rig.q = 0.2;
  rig.command(0.0, 0.0, 100.0, 1.0, 4.0);
  const std::int64_t commanded_at = rig.step;
  rig.tick();
  // Still holding 24 ms later (48 steps of 0.5 ms) ...
  while (rig.step < commanded_at + 49) {
    EXPECT_NEAR(rig.tick(), -20.0 + 4.0, kTauTol) << "step " << rig.step;
  }
  EXPECT_FALSE(rig.drive.timed_out());
  // ... and limp once more than 25 ms have passed: kp = kd = tau_ff = 0 (not braking).
  rig.ticks(2);  // 24.5 and 25.0 ms
  EXPECT_FALSE(rig.drive.timed_out());
  rig.tick();  // 25.5 ms
  EXPECT_TRUE(rig.drive.timed_out());
  EXPECT_EQ(rig.tick(), 0.0);
  EXPECT_EQ(rig.drive.command().kp, 0.0);
  EXPECT_EQ(rig.drive.command().kd, 0.0);
  EXPECT_EQ(rig.drive.command().tau_ff_Nm, 0.0);
  EXPECT_TRUE(rig.drive.motor_mode());  // still in motor mode: a new command revives it
  rig.command(0.0, 0.0, 100.0, 1.0, 4.0);
  EXPECT_NEAR(rig.tick(), -16.0, kTauTol);
  // Special frames do not feed the watchdog.
  for (int i = 0; i < 60; ++i) {
    rig.special(hal::MitSpecial::kEnterMotorMode);
    rig.tick();
  }
  EXPECT_TRUE(rig.drive.timed_out());
}

TEST(SimDrive, SetZeroMakesTheCurrentReadingZero) {
  Rig rig(ak80_joint());
  rig.q = 0.3;
  rig.special(hal::MitSpecial::kSetZero);
  rig.tick();
  auto r = rig.host_replies();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_NEAR(r[0].p_rad, 0.0, 1e-3);
  rig.q = 0.5;
  rig.special(hal::MitSpecial::kEnterMotorMode);
  rig.tick();
  r = rig.host_replies();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_NEAR(r[0].p_rad, 0.2, 1e-3);
}

TEST(SimDrive, LatencyDelaysEffectAndReply) {
  DriveSimParams p;
  p.latency_steps = 3;
  Rig rig(ak80_joint(), 120.0, p);
  rig.special(hal::MitSpecial::kEnterMotorMode);
  rig.ticks(4);
  rig.host_replies();
  rig.command(0.0, 0.0, 0.0, 0.0, 7.0);
  EXPECT_EQ(rig.tick(), 0.0);
  EXPECT_EQ(rig.tick(), 0.0);
  EXPECT_EQ(rig.tick(), 0.0);
  EXPECT_TRUE(rig.host_replies().empty());
  EXPECT_NEAR(rig.tick(), 7.0, kTauTol);
  EXPECT_EQ(rig.host_replies().size(), 1u);
}

TEST(SimDrive, SilentDriveNeitherHearsNorAnswersAndTimesOut) {
  Rig rig(ak80_joint());
  rig.special(hal::MitSpecial::kEnterMotorMode);
  rig.tick();
  rig.command(0.0, 0.0, 0.0, 0.0, 6.0);
  EXPECT_NEAR(rig.tick(), 6.0, kTauTol);
  rig.host_replies();
  rig.drive.set_fault(DriveFault::kSilent);
  for (int i = 0; i < 60; ++i) {
    rig.command(0.0, 0.0, 0.0, 0.0, 6.0);
    rig.tick();
  }
  EXPECT_TRUE(rig.host_replies().empty());
  EXPECT_EQ(rig.tick(), 0.0);
}

TEST(SimDrive, LimpFaultAnswersWithItsErrorBit) {
  Rig rig(ak80_joint());
  rig.special(hal::MitSpecial::kEnterMotorMode);
  rig.tick();
  rig.drive.set_fault(DriveFault::kLimp);
  rig.command(0.0, 0.0, 0.0, 0.0, 6.0);
  EXPECT_EQ(rig.tick(), 0.0);
  const auto r = rig.host_replies();
  ASSERT_EQ(r.size(), 2u);
  EXPECT_NE(r.back().error_code & kDriveErrorFault, 0);
}

TEST(SimDrive, HeatsUpWithTorqueSquared) {
  ThermalParams th;
  th.ambient_C = 25.0;
  th.loss_W_per_Nm2 = 0.01;
  th.resistance_K_per_W = 2.0;
  th.capacitance_J_per_K = 1.0;  // fast, for the test
  th.error_above_C = 40.0;
  Rig rig(ak80_joint(), 120.0, {}, th);
  rig.special(hal::MitSpecial::kEnterMotorMode);
  rig.tick();
  rig.command(0.0, 0.0, 0.0, 0.0, 40.0);  // 16 W: steady state 25 + 32 = 57 °C, τ_th = 2 s
  rig.tick();
  for (int i = 0; i < 20000; ++i) {  // 10 s, commanded every 10 ms
    if (i % 20 == 0) rig.command(0.0, 0.0, 0.0, 0.0, 40.0);
    rig.tick();
  }
  EXPECT_NEAR(rig.drive.temperature_C(), 57.0, 0.5);
  rig.host_replies();
  rig.command(0.0, 0.0, 0.0, 0.0, 40.0);
  rig.tick();
  const auto r = rig.host_replies();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_NEAR(hal::mit_temperature_C(r[0].temperature_raw), 57.0, 1.0);
  EXPECT_NE(r[0].error_code & kDriveErrorOverTemperature, 0);
}

// Mean and standard deviation of reply fields about the true value, over n commanded ticks.
struct ReplyStats {
  double p_mean = 0.0, p_std = 0.0, v_mean = 0.0, v_std = 0.0;
};
ReplyStats reply_stats(Rig& rig, int n) {
  double sp = 0.0, spp = 0.0, sv = 0.0, svv = 0.0;
  int got = 0;
  for (int i = 0; i < n; ++i) {
    rig.command(0.0, 0.0, 0.0, 0.0, 0.0);
    rig.tick();
    for (const hal::MitReply& r : rig.host_replies()) {
      const double ep = r.p_rad - rig.q, ev = r.v_radps - rig.dq;
      sp += ep;
      spp += ep * ep;
      sv += ev;
      svv += ev * ev;
      ++got;
    }
  }
  EXPECT_EQ(got, n);
  ReplyStats s;
  s.p_mean = sp / got;
  s.v_mean = sv / got;
  // Clamped: rounding can leave a tiny negative variance for constant replies.
  s.p_std = std::sqrt(std::max(0.0, spp / got - s.p_mean * s.p_mean));
  s.v_std = std::sqrt(std::max(0.0, svv / got - s.v_mean * s.v_mean));
  return s;
}

TEST(SimDrive, EncoderNoiseHasTheConfiguredStandardDeviation) {
  // The noise sim.yaml `drives.encoder_noise_rad` / `velocity_noise_radps` (or a scenario's
  // `drives:` override) configure, measured where the host sees it: in decoded replies. Sizes
  // well above the MIT quantization (16-bit p over 25 rad: 0.38 mrad; 12-bit v over 16 rad/s:
  // 3.9 mrad/s), whose uniform error adds LSB²/12 to the variance.
  constexpr int kN = 4000;  // the std's own sampling error is σ/sqrt(2N) ≈ 1.1 %
  DriveSimParams p;
  p.encoder_noise_rad = 0.005;
  p.velocity_noise_radps = 0.05;
  Rig rig(ak80_joint(), 120.0, p);
  rig.q = 0.1234;
  rig.dq = -0.321;
  rig.special(hal::MitSpecial::kEnterMotorMode);
  rig.tick();
  rig.host_replies();
  const ReplyStats s = reply_stats(rig, kN);
  const double p_lsb = 25.0 / 65535.0, v_lsb = 16.0 / 4095.0;
  EXPECT_NEAR(s.p_std, std::hypot(0.005, p_lsb / std::sqrt(12.0)), 0.05 * 0.005);
  EXPECT_NEAR(s.v_std, std::hypot(0.05, v_lsb / std::sqrt(12.0)), 0.05 * 0.05);
  EXPECT_NEAR(s.p_mean, 0.0, 4.0 * 0.005 / std::sqrt(kN) + p_lsb);  // unbiased
  EXPECT_NEAR(s.v_mean, 0.0, 4.0 * 0.05 / std::sqrt(kN) + v_lsb);
  std::printf("encoder noise 0.005 rad, 0.05 rad/s: replies std %.5f rad, %.4f rad/s\n", s.p_std,
              s.v_std);

  // Without noise only the quantization is left: the reply is deterministic to within an LSB.
  Rig quiet(ak80_joint());
  quiet.q = 0.1234;
  quiet.dq = -0.321;
  quiet.special(hal::MitSpecial::kEnterMotorMode);
  quiet.tick();
  quiet.host_replies();
  const ReplyStats q = reply_stats(quiet, 200);
  EXPECT_LT(q.p_std, 1e-9);
  EXPECT_LT(std::abs(q.p_mean), p_lsb);
  EXPECT_LT(q.v_std, 1e-9);
  EXPECT_LT(std::abs(q.v_mean), v_lsb);
}

TEST(SimDrive, ShortReplyHasNoTemperature) {
  hal::CanJointConfig jc = ak80_joint();
  jc.reply_bytes = 6;
  Rig rig(jc);
  rig.special(hal::MitSpecial::kEnterMotorMode);
  rig.tick();
  const auto r = rig.host_replies();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_FALSE(r[0].has_temperature);
  EXPECT_FALSE(r[0].has_error);
}

}  // namespace
}  // namespace stride::sim
