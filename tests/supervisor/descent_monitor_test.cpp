// The descent monitor (firmware/include/stride/firmware/descent_monitor.hpp): the pelvis's vertical
// velocity from the IMU alone, on synthetic samples with a known answer.
#include "stride/firmware/descent_monitor.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <limits>

namespace stride::firmware {
namespace {

constexpr double kG = 9.80665;
constexpr double kDt = 0.002;

// An IMU at attitude world_q_imu whose body accelerates at a_world: what it reads.
struct Imu {
  std::array<double, 4> q{1.0, 0.0, 0.0, 0.0};
  std::array<double, 3> f{0.0, 0.0, kG};
};
Imu imu_at(const Eigen::Quaterniond& world_q_imu, const Eigen::Vector3d& a_world,
           const Eigen::Vector3d& bias_imu = Eigen::Vector3d::Zero()) {
  const Eigen::Vector3d f =
      world_q_imu.conjugate() * (a_world + Eigen::Vector3d(0, 0, kG)) + bias_imu;
  return {{world_q_imu.w(), world_q_imu.x(), world_q_imu.y(), world_q_imu.z()},
          {f.x(), f.y(), f.z()}};
}

void run(DescentMonitor& m, const Imu& s, double seconds, bool up, bool at_rest = false) {
  for (int i = 0; i < static_cast<int>(std::lround(seconds / kDt)); ++i) {
    m.update(
        {.dt_s = kDt, .world_q_imu_wxyz = s.q, .accel_mps2 = s.f, .up = up, .at_rest = at_rest});
  }
}

const Eigen::Quaterniond kTilted(Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.6, -0.8, 0.0)));

TEST(DescentMonitor, AtRestUprightOrTiltedNothingDescends) {
  for (const Eigen::Quaterniond& q : {Eigen::Quaterniond::Identity(), kTilted}) {
    DescentMonitor m;
    const Imu s = imu_at(q, Eigen::Vector3d::Zero());
    run(m, s, 5.0, true);
    m.begin_episode();
    run(m, s, 5.0, false);
    EXPECT_NEAR(m.vertical_velocity_mps(), 0.0, 1e-9);
    EXPECT_LT(m.max_descent_mps(), 1e-9);
  }
}

TEST(DescentMonitor, AFreeFallIsMeasuredAtAnyAttitude) {
  for (const Eigen::Quaterniond& q : {Eigen::Quaterniond::Identity(), kTilted}) {
    DescentMonitor m;
    run(m, imu_at(q, Eigen::Vector3d::Zero()), 5.0, true);
    m.begin_episode();
    run(m, imu_at(q, Eigen::Vector3d(0.0, 0.0, -kG)), 0.3, false);  // reads 0: falling freely
    EXPECT_NEAR(m.max_descent_mps(), kG * 0.3, 0.01);
    EXPECT_NEAR(m.vertical_velocity_mps(), -kG * 0.3, 0.01);
  }
}

TEST(DescentMonitor, TheBiasLearntWhileUpIsTakenOff) {
  // 0.05 m/s^2 along the IMU's z: 0.25 m/s after 5 s down if it were not learnt.
  const Eigen::Vector3d bias(0.0, 0.0, 0.05);
  DescentMonitor m;
  const Imu rest = imu_at(kTilted, Eigen::Vector3d::Zero(), bias);
  run(m, rest, 20.0, true);
  EXPECT_NEAR(m.bias_mps2(), (kTilted * bias).z(), 1e-3);
  m.begin_episode();
  run(m, rest, 5.0, false);
  EXPECT_LT(m.max_descent_mps(), 0.01);
}

TEST(DescentMonitor, ABumpWhileUpIsNoBias) {
  DescentMonitor m;
  run(m, imu_at(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.0, 0.0, 30.0)), 2.0, true);
  EXPECT_LE(m.bias_mps2(), DescentMonitorParams{}.max_bias_mps2 + 1e-12);
}

TEST(DescentMonitor, WhileUpTheVelocityLeaksToZero) {
  DescentMonitor m;
  run(m, imu_at(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.0, 0.0, -2.0)), 0.2, true);
  EXPECT_LT(m.vertical_velocity_mps(), -0.2);  // a sinking pelvis is seen while up, too
  run(m, imu_at(Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero()), 5.0, true);
  EXPECT_NEAR(m.vertical_velocity_mps(), 0.0, 0.01);
}

TEST(DescentMonitor, AtRestLongEnoughTheVelocityIsZero) {
  const DescentMonitorParams p;
  DescentMonitor m(p);
  run(m, imu_at(Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero()), 1.0, true);
  m.begin_episode();
  run(m, imu_at(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.0, 0.0, -kG)), 0.05, false);
  const double v = m.vertical_velocity_mps();
  ASSERT_LT(v, -0.4);
  // Not at rest: the velocity stays where it was (nothing decelerates it).
  const Imu rest = imu_at(Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero());
  run(m, rest, 1.0, false, false);
  EXPECT_NEAR(m.vertical_velocity_mps(), v, 1e-9);
  // At rest for less than rest_time_s: still; then 0.
  run(m, rest, 0.5 * p.rest_time_s, false, true);
  EXPECT_NEAR(m.vertical_velocity_mps(), v, 1e-9);
  run(m, rest, p.rest_time_s, false, true);
  EXPECT_EQ(m.vertical_velocity_mps(), 0.0);
  EXPECT_NEAR(m.max_descent_mps(), -v, 1e-9);  // the largest descent is kept
}

TEST(DescentMonitor, ASaturatedLandingStopsThePelvis) {
  DescentMonitor m;
  run(m, imu_at(Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero()), 1.0, true);
  m.begin_episode();
  run(m, imu_at(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.0, 0.0, -kG)), 0.2, false);
  const double landing = m.max_descent_mps();
  ASSERT_GT(landing, 1.5);
  // A hard but measured deceleration is integrated like any other sample.
  DescentMonitor measured = m;
  measured.update({.dt_s = kDt, .accel_mps2 = {0.0, 0.0, 15.0 * kG}});
  EXPECT_NEAR(measured.vertical_velocity_mps(), -landing + 14.0 * kG * kDt, 1e-9);
  // One the sensor clipped says only that the pelvis hit something: it stopped.
  m.update({.dt_s = kDt, .accel_mps2 = {0.0, 0.0, 16.0 * kG}, .accel_saturated = true});
  EXPECT_EQ(m.vertical_velocity_mps(), 0.0);
  EXPECT_NEAR(m.max_descent_mps(), landing, 1e-12);
  // While the robot is up the flag changes nothing but the sample's say (bounded as any bump).
  DescentMonitor up_a, up_b;
  up_a.update({.dt_s = kDt, .accel_mps2 = {0.0, 0.0, 16.0 * kG}, .up = true});
  up_b.update(
      {.dt_s = kDt, .accel_mps2 = {0.0, 0.0, 16.0 * kG}, .accel_saturated = true, .up = true});
  EXPECT_EQ(up_a.vertical_velocity_mps(), up_b.vertical_velocity_mps());
}

TEST(DescentMonitor, AnUnnormalisedAttitudeReadsTheSame) {
  DescentMonitor a, b;
  Imu s = imu_at(kTilted, Eigen::Vector3d(0.0, 0.0, -3.0));
  Imu scaled = s;
  for (double& c : scaled.q) c *= 3.0;
  run(a, s, 0.5, false);
  run(b, scaled, 0.5, false);
  EXPECT_NEAR(a.vertical_velocity_mps(), b.vertical_velocity_mps(), 1e-9);
  EXPECT_NEAR(a.vertical_velocity_mps(), -1.5, 1e-6);
}

TEST(DescentMonitor, BadSamplesChangeNothing) {
  DescentMonitor m;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  m.update({.dt_s = kDt, .world_q_imu_wxyz = {0.0, 0.0, 0.0, 0.0}});
  m.update({.dt_s = kDt, .world_q_imu_wxyz = {nan, 0.0, 0.0, 0.0}});
  m.update({.dt_s = kDt, .accel_mps2 = {0.0, nan, 0.0}});
  m.update({.dt_s = 0.0});
  m.update({.dt_s = -kDt});
  EXPECT_EQ(m.vertical_velocity_mps(), 0.0);
  EXPECT_EQ(m.max_descent_mps(), 0.0);
  EXPECT_EQ(m.bias_mps2(), 0.0);
}

}  // namespace
}  // namespace stride::firmware
