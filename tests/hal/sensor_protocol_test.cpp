// IMU and F/T sensor codecs (formats: hal/PROTOCOLS.md, "Sensors"). Every frame is 8 bytes:
// B0 sequence number, B1 flags, B2..B7 three big-endian int16 with ±32767 = ± full scale.
#include "stride/hal/sensor_protocol.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <tuple>

#include "alloc_counter.hpp"

namespace stride::hal {
namespace {

constexpr std::uint32_t kImuBase = 0x100;
constexpr std::uint32_t kFtBase = 0x110;
constexpr double kPi = 3.14159265358979323846;

using Bytes = std::array<std::uint8_t, 8>;
Bytes bytes_of(const CanFrame& f) {
  Bytes b{};
  for (std::size_t i = 0; i < 8; ++i) b[i] = f.data[i];
  return b;
}

std::array<CanFrame, kImuFrameCount> imu_frames(std::uint8_t seq, const ImuSample& s) {
  std::array<CanFrame, kImuFrameCount> f;
  imu_encode(kImuBase, seq, s, f);
  return f;
}

std::array<CanFrame, kFtFrameCount> ft_frames(std::uint8_t seq, const FtSample& s) {
  std::array<CanFrame, kFtFrameCount> f;
  ft_encode(kFtBase, seq, s, f);
  return f;
}

// q and -q are the same rotation: compare |q1·q2| with 1.
double quat_distance(const std::array<double, 4>& a, const std::array<double, 4>& b) {
  const double dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
  return 1.0 - std::abs(dot);
}

TEST(ImuCodec, FrameLayoutByHand) {
  // Yaw 30° about z: q = (cos 15°, 0, 0, sin 15°) = (0.965926, 0, 0, 0.258819).
  // Largest |component| is w (index 0) -> B1 = 0x00; the three sent are x, y, z scaled by
  // √2·32767 = 46339.54: z -> 0.258819·46339.54 = 11993.55 -> 11994 = 0x2EDA.
  // Gyro (1.0, -0.5, 34.9) rad/s, full scale 34.906585 (2000 °/s):
  //   1.0·32767/34.906585 = 938.71 -> 939 = 0x03AB; -0.5 -> -469.35 -> -469 = 0xFE2B;
  //   34.9 -> 32760.8 -> 32761 = 0x7FF9.
  // Accel (0, 0, 9.80665) m/s², full scale 16 g = 156.9064: 9.80665·32767/156.9064 = 2047.94 ->
  //   2048 = 0x0800.
  ImuSample s;
  s.world_q_imu_wxyz = {std::cos(15 * kPi / 180), 0, 0, std::sin(15 * kPi / 180)};
  s.gyro_radps = {1.0, -0.5, 34.9};
  s.accel_mps2 = {0.0, 0.0, 9.80665};
  const auto f = imu_frames(0x2A, s);
  EXPECT_EQ(f[0].id, kImuBase);
  EXPECT_EQ(f[1].id, kImuBase + 1);
  EXPECT_EQ(f[2].id, kImuBase + 2);
  for (const CanFrame& fr : f) EXPECT_EQ(fr.len, 8);
  EXPECT_EQ(bytes_of(f[0]), (Bytes{0x2A, 0x00, 0x00, 0x00, 0x00, 0x00, 0x2E, 0xDA}));
  EXPECT_EQ(bytes_of(f[1]), (Bytes{0x2A, 0x00, 0x03, 0xAB, 0xFE, 0x2B, 0x7F, 0xF9}));
  EXPECT_EQ(bytes_of(f[2]), (Bytes{0x2A, 0x00, 0x00, 0x00, 0x00, 0x00, 0x08, 0x00}));

  ImuDecoder dec(kImuBase);
  for (const CanFrame& fr : f) EXPECT_TRUE(dec.accept(fr));
  const auto out = dec.take();
  ASSERT_TRUE(out.has_value());
  // z = 11994/46339.54 = 0.2588287, w = sqrt(1 - z²) = 0.9659232.
  EXPECT_NEAR(out->world_q_imu_wxyz[0], 0.9659232, 1e-6);
  EXPECT_NEAR(out->world_q_imu_wxyz[3], 0.2588287, 1e-6);
  EXPECT_NEAR(out->gyro_radps[0], 939 * 34.906585039886591 / 32767, 1e-12);
  EXPECT_NEAR(out->accel_mps2[2], 9.80665, 0.5 * 156.9064 / 32767);
  EXPECT_FALSE(out->gyro_saturated);
  EXPECT_FALSE(out->accel_saturated);
  EXPECT_EQ(dec.last_seq(), 0x2A);
  EXPECT_EQ(dec.malformed(), 0u);
}

TEST(ImuCodec, RoundTripRandomOrientations) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ImuDecoder dec(kImuBase);
  for (int i = 0; i < 2000; ++i) {
    ImuSample s;
    // Unnormalised on purpose, any sign of w (including rotations near 180°, where w ≈ 0).
    s.world_q_imu_wxyz = {n(rng), n(rng), n(rng), n(rng)};
    if (i % 10 == 0) s.world_q_imu_wxyz[0] = 1e-4 * u(rng);
    const double norm = std::sqrt(s.world_q_imu_wxyz[0] * s.world_q_imu_wxyz[0] +
                                  s.world_q_imu_wxyz[1] * s.world_q_imu_wxyz[1] +
                                  s.world_q_imu_wxyz[2] * s.world_q_imu_wxyz[2] +
                                  s.world_q_imu_wxyz[3] * s.world_q_imu_wxyz[3]);
    for (double& c : s.world_q_imu_wxyz) c /= norm;
    for (double& g : s.gyro_radps) g = u(rng) * kImuGyroFullScale_radps;
    for (double& a : s.accel_mps2) a = u(rng) * kImuAccelFullScale_mps2;
    for (const CanFrame& f : imu_frames(static_cast<std::uint8_t>(i), s))
      ASSERT_TRUE(dec.accept(f));
    const auto out = dec.take();
    ASSERT_TRUE(out.has_value()) << i;
    // 2.2e-5 per component -> angle error below 1e-4 rad; 1 - |dot| ~ angle²/8.
    EXPECT_LT(quat_distance(out->world_q_imu_wxyz, s.world_q_imu_wxyz), 1e-8) << i;
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(out->gyro_radps[k], s.gyro_radps[k],
                  0.5 * kImuGyroFullScale_radps / 32767 + 1e-12);
      EXPECT_NEAR(out->accel_mps2[k], s.accel_mps2[k],
                  0.5 * kImuAccelFullScale_mps2 / 32767 + 1e-12);
    }
  }
  EXPECT_EQ(dec.malformed(), 0u);
  EXPECT_EQ(dec.incomplete(), 0u);
}

TEST(FtCodec, FrameLayoutByHand) {
  // Force (10, -5.5, 800) N, full scale 2000 N: 10·32767/2000 = 163.84 -> 164 = 0x00A4;
  //   -5.5 -> -90.11 -> -90 = 0xFFA6; 800 -> 13106.8 -> 13107 = 0x3333.
  // Torque (1.25, -0.4, 20) N·m, full scale 200: 204.79 -> 205 = 0x00CD; -65.53 -> -66 = 0xFFBE;
  //   3276.7 -> 3277 = 0x0CCD.
  const FtSample s{.force_N = {10.0, -5.5, 800.0}, .torque_Nm = {1.25, -0.4, 20.0}};
  const auto f = ft_frames(7, s);
  EXPECT_EQ(f[0].id, kFtBase);
  EXPECT_EQ(f[1].id, kFtBase + 1);
  EXPECT_EQ(bytes_of(f[0]), (Bytes{0x07, 0x00, 0x00, 0xA4, 0xFF, 0xA6, 0x33, 0x33}));
  EXPECT_EQ(bytes_of(f[1]), (Bytes{0x07, 0x00, 0x00, 0xCD, 0xFF, 0xBE, 0x0C, 0xCD}));
  FtDecoder dec(kFtBase);
  EXPECT_TRUE(dec.accept(f[0]));
  EXPECT_FALSE(dec.take().has_value());  // half a sample is no sample
  EXPECT_TRUE(dec.accept(f[1]));
  const auto out = dec.take();
  ASSERT_TRUE(out.has_value());
  // Resolution 2000/32767 = 0.061 N and 200/32767 = 0.0061 N·m; error at most half of that.
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(out->force_N[k], s.force_N[k], 0.031);
    EXPECT_NEAR(out->torque_Nm[k], s.torque_Nm[k], 0.0031);
  }
  EXPECT_EQ(dec.last_seq(), 7);
  EXPECT_FALSE(dec.take().has_value());  // taken once
}

// The IMU says which of its two vectors it clipped: a tumble (gyro) is not a landing (accel).
TEST(ImuCodec, SaturationIsFlaggedPerVector) {
  ImuSample tumble;
  tumble.gyro_radps = {50.0, 0.0, 0.0};
  tumble.accel_mps2 = {0.0, 0.0, 9.81};
  ImuSample landing;
  landing.accel_mps2 = {0.0, -200.0, 9.81};
  for (const auto& [s, gyro, accel] : {std::tuple{tumble, true, false}, {landing, false, true}}) {
    const auto f = imu_frames(3, s);
    ImuDecoder dec(kImuBase);
    for (const CanFrame& fr : f) dec.accept(fr);
    const auto out = dec.take();
    ASSERT_TRUE(out.has_value());
    EXPECT_EQ(out->gyro_saturated, gyro);
    EXPECT_EQ(out->accel_saturated, accel);
  }
  EXPECT_EQ(imu_frames(3, tumble)[1].data[1], 0x01);  // the gyro frame's flag
  ImuDecoder dec(kImuBase);
  for (const CanFrame& fr : imu_frames(4, landing)) dec.accept(fr);
  EXPECT_DOUBLE_EQ(dec.take()->accel_mps2[1], -kImuAccelFullScale_mps2);
}

TEST(FtCodec, SaturatesAndFlags) {
  const FtSample s{.force_N = {2500.0, 0.0, -1e6}, .torque_Nm = {0.0, 0.0, 0.0}};
  const auto f = ft_frames(1, s);
  EXPECT_EQ(f[0].data[1], 0x01);  // saturation flag
  EXPECT_EQ(f[1].data[1], 0x00);
  FtDecoder dec(kFtBase);
  for (const CanFrame& fr : f) dec.accept(fr);
  const auto out = dec.take();
  ASSERT_TRUE(out.has_value());
  EXPECT_TRUE(out->saturated);
  EXPECT_DOUBLE_EQ(out->force_N[0], kFtForceFullScale_N);
  EXPECT_DOUBLE_EQ(out->force_N[2], -kFtForceFullScale_N);
}

TEST(SensorDecoders, SequenceMismatchIsNotAssembled) {
  ImuSample a;
  a.gyro_radps = {1, 1, 1};
  ImuSample b;
  b.gyro_radps = {2, 2, 2};
  const auto fa = imu_frames(5, a);
  const auto fb = imu_frames(6, b);
  ImuDecoder dec(kImuBase);
  // Orientation and rate of sample 5, acceleration of sample 6: never mixed into one sample.
  dec.accept(fa[0]);
  dec.accept(fa[1]);
  dec.accept(fb[2]);
  EXPECT_FALSE(dec.take().has_value());
  EXPECT_EQ(dec.incomplete(), 1u);
  // The rest of sample 6 completes it, with sample 6's values only.
  dec.accept(fb[0]);
  dec.accept(fb[1]);
  const auto out = dec.take();
  ASSERT_TRUE(out.has_value());
  EXPECT_NEAR(out->gyro_radps[0], 2.0, 1e-3);
  EXPECT_EQ(dec.last_seq(), 6);
  EXPECT_EQ(dec.malformed(), 0u);

  // The same part twice with different sequence numbers and nothing else: no sample.
  FtDecoder ft(kFtBase);
  const auto f1 = ft_frames(1, FtSample{});
  const auto f2 = ft_frames(2, FtSample{});
  ft.accept(f1[0]);
  ft.accept(f2[1]);
  EXPECT_FALSE(ft.take().has_value());
  ft.accept(f1[1]);  // belongs to 1, but part 0 of 1 was already dropped for 2
  EXPECT_FALSE(ft.take().has_value());
  EXPECT_EQ(ft.incomplete(), 2u);
}

TEST(SensorDecoders, PartsInAnyOrderAndSequenceWrap) {
  ImuDecoder dec(kImuBase);
  const auto f = imu_frames(255, ImuSample{});
  dec.accept(f[2]);
  dec.accept(f[0]);
  dec.accept(f[1]);
  ASSERT_TRUE(dec.take().has_value());
  const auto g = imu_frames(0, ImuSample{});  // 255 -> 0
  for (const CanFrame& fr : g) dec.accept(fr);
  ASSERT_TRUE(dec.take().has_value());
  EXPECT_EQ(dec.last_seq(), 0);
  EXPECT_EQ(dec.incomplete(), 0u);
}

TEST(SensorDecoders, MalformedCountedAndIgnored) {
  ImuDecoder dec(kImuBase);
  const auto good = imu_frames(3, ImuSample{});

  CanFrame short_frame = good[1];
  short_frame.len = 7;
  CanFrame empty = good[2];
  empty.len = 0;
  CanFrame remote = good[0];
  remote.remote = true;
  CanFrame fd = good[0];
  fd.fd = true;
  CanFrame reserved_flag = good[1];
  reserved_flag.data[1] = 0x80;
  CanFrame reserved_code = good[2];
  reserved_code.data[4] = 0x80;  // y = 0x8000 = -32768
  reserved_code.data[5] = 0x00;
  CanFrame bad_quat_bits = good[0];
  bad_quat_bits.data[1] = 0x04;
  // Smallest three (0.7, 0.7, 0) would need the dropped component to be 0.14 < 0.7: impossible.
  CanFrame impossible_quat = good[0];
  impossible_quat.data[2] = 0x7E;  // 0x7EB8 = 32440 -> 0.70
  impossible_quat.data[3] = 0xB8;
  impossible_quat.data[4] = 0x7E;
  impossible_quat.data[5] = 0xB8;
  impossible_quat.data[6] = 0x00;
  impossible_quat.data[7] = 0x00;
  const CanFrame bad[] = {short_frame,   empty,         remote,        fd,
                          reserved_flag, reserved_code, bad_quat_bits, impossible_quat};
  for (const CanFrame& f : bad) EXPECT_TRUE(dec.accept(f));
  EXPECT_EQ(dec.malformed(), 8u);
  EXPECT_FALSE(dec.take().has_value());

  // Frames of other ids are not claimed and not counted; an extended id is another id space.
  CanFrame other = good[0];
  other.id = kImuBase + 3;
  EXPECT_FALSE(dec.accept(other));
  other.id = kImuBase - 1;
  EXPECT_FALSE(dec.accept(other));
  CanFrame ext = good[0];
  ext.extended = true;
  EXPECT_FALSE(dec.accept(ext));
  EXPECT_EQ(dec.malformed(), 8u);

  // A malformed part does not disturb the sample being assembled.
  dec.accept(good[0]);
  dec.accept(good[1]);
  dec.accept(reserved_code);
  dec.accept(good[2]);
  EXPECT_TRUE(dec.take().has_value());
  EXPECT_EQ(dec.malformed(), 9u);
}

TEST(SensorEncoders, NonFiniteSentAsReservedAndRejected) {
  ImuSample s;
  s.gyro_radps[1] = std::numeric_limits<double>::quiet_NaN();
  auto f = imu_frames(1, s);
  EXPECT_EQ(f[1].data[4], 0x80);
  EXPECT_EQ(f[1].data[5], 0x00);
  ImuDecoder dec(kImuBase);
  for (const CanFrame& fr : f) dec.accept(fr);
  EXPECT_FALSE(dec.take().has_value());
  EXPECT_EQ(dec.malformed(), 1u);

  ImuSample zero_q;
  zero_q.world_q_imu_wxyz = {0, 0, 0, 0};
  f = imu_frames(2, zero_q);
  ImuDecoder dec2(kImuBase);
  for (const CanFrame& fr : f) dec2.accept(fr);
  EXPECT_FALSE(dec2.take().has_value());
  EXPECT_EQ(dec2.malformed(), 1u);

  FtSample ft;
  ft.torque_Nm[2] = std::numeric_limits<double>::infinity();
  FtDecoder fdec(kFtBase);
  for (const CanFrame& fr : ft_frames(3, ft)) fdec.accept(fr);
  EXPECT_FALSE(fdec.take().has_value());
  EXPECT_EQ(fdec.malformed(), 1u);
}

TEST(SensorCodecs, NoAllocation) {
  ImuDecoder imu(kImuBase);
  FtDecoder ft(kFtBase);
  std::array<CanFrame, kImuFrameCount> fi;
  std::array<CanFrame, kFtFrameCount> ff;
  std::size_t n = 0;
  int samples = 0;
  {
    test::AllocationCount count;
    for (int i = 0; i < 200; ++i) {
      imu_encode(kImuBase, static_cast<std::uint8_t>(i), ImuSample{}, fi);
      ft_encode(kFtBase, static_cast<std::uint8_t>(i), FtSample{}, ff);
      for (const CanFrame& f : fi) imu.accept(f);
      for (const CanFrame& f : ff) ft.accept(f);
      samples += imu.take().has_value() + ft.take().has_value();
    }
    n = count.count();
  }
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(samples, 400);
}

}  // namespace
}  // namespace stride::hal
